#pragma once

#include <string>
#include <string_view>

namespace occamview {

/// Writes `bytes` to `path` through a temporary file (path + ".tmp") renamed into place, so a
/// failed or interrupted write never leaves a half-written file. Throws IoError naming the path.
void writeFileAtomically(const std::string& path, std::string_view bytes);

/// A temporary name next to `path` that no other writer uses (path + ".tmp.<pid>.<n>"), so
/// concurrent writers of one file (shards, MPI ranks) each rename their own complete copy.
std::string uniqueTempPath(const std::string& path);

}  // namespace occamview
