#pragma once

#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>

namespace occamview {

/// Writes `bytes` to `path` through a temporary file (path + ".tmp") renamed into place, so a
/// failed or interrupted write never leaves a half-written file. Throws IoError naming the path.
void writeFileAtomically(const std::string& path, std::string_view bytes);
/// The same for content produced piece by piece: `write` streams it into the temporary file (a
/// large file needs no buffer of its whole size).
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

/// A temporary name next to `path` that no other writer uses (path + ".tmp.<pid>.<n>"), so
/// concurrent writers of one file (shards, MPI ranks) each rename their own complete copy.
std::string uniqueTempPath(const std::string& path);

/// Throws IoError unless `path` names a regular file (symbolic links followed): a missing path, a
/// directory, a FIFO, a socket or a device, and a symbolic-link loop are each named, so that no
/// reader blocks in open() on a FIFO or reads a terminal. `what` names the file's role in the
/// message ("config file", "mesh"). Call it before opening any input file.
void requireRegularFile(const std::string& path, const std::string& what);

/// The whole content of the regular file `path` (requireRegularFile first); IoError naming it.
std::string readTextFile(const std::string& path, const std::string& what);

}  // namespace occamview
