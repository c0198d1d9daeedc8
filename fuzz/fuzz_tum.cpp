// TUM trajectories (render --poses, trajectory.txt).
#include "fuzz_util.h"
#include "occamview/core/error.h"
#include "occamview/core/trajectory_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = occamview::fuzz::writeScratch("traj.txt", data, size);
  try {
    occamview::readTumTrajectory(path);
  } catch (const occamview::Error&) {
  }
  return 0;
}
