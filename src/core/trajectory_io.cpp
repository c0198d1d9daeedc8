#include "occamview/core/trajectory_io.h"

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "occamview/core/error.h"
#include "occamview/core/file_io.h"

namespace occamview {

std::vector<StampedPose> readTumTrajectory(const std::string& path) {
  requireRegularFile(path, "trajectory");
  std::ifstream f(path);
  if (!f) throw IoError("cannot open trajectory " + path);
  std::vector<StampedPose> out;
  std::string line;
  int n = 0;
  while (std::getline(f, line)) {
    ++n;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream in(line);
    double t;
    if (!(in >> t)) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      throw FormatError(path + ":" + std::to_string(n) + ": expected 't tx ty tz qx qy qz qw'");
    }
    std::string rest;
    std::getline(in, rest);
    out.push_back({t, parsePoseTum(rest, path + ":" + std::to_string(n))});
  }
  return out;
}

void writeTumTrajectory(const std::string& path, const std::vector<StampedPose>& poses) {
  std::ostringstream f;
  f << "# timestamp tx ty tz qx qy qz qw\n";
  for (const auto& p : poses) f << std::setprecision(12) << p.t << ' ' << formatPoseTum(p.T_W_C) << '\n';
  writeFileAtomically(path, f.str());
}

}  // namespace occamview
