#pragma once
// The version of the OccamView library a program runs with (find_package(OccamView) checks it at
// configure time; this says it at run time).

namespace occamview {

/// "MAJOR.MINOR.PATCH" of the library (the project's version in CMakeLists.txt).
const char* libraryVersion();

}  // namespace occamview
