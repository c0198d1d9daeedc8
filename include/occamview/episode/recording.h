#pragma once
// Recorded RGB-D sequences (docs/replay.md): the TUM RGB-D layout read (rgb.txt, depth.txt, a
// trajectory, a camera file) and written (an episode's frames), and the frame source an episode
// replays instead of rendering.

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "occamview/core/aabb.h"
#include "occamview/core/camera.h"
#include "occamview/core/frame.h"
#include "occamview/core/image.h"
#include "occamview/core/pose.h"

namespace occamview {

/// The frames an episode takes in order instead of rendering them (Episode's replay constructor):
/// every frame carries its pose and the source's camera; planningFrame(t) says where the
/// recorded agent planned (the episode runs its planning step there and records what it would
/// choose, without moving).
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual const PinholeCamera& camera() const = 0;
  virtual int size() const = 0;
  /// Frame t (0 ≤ t < size()), read when asked; IoError / FormatError naming the file.
  virtual Frame frame(int t) = 0;
  virtual bool planningFrame(int t) const = 0;
  /// Whether a planning frame that is the last one also gets its planning step (an episode's last
  /// frame has none: there is nowhere left to go; a recording's last look is still worth one).
  virtual bool stepAtLastFrame() const { return true; }
};

/// A camera file: Open3D's PinholeCameraIntrinsic JSON ({"width", "height", "intrinsic_matrix":
/// 9 numbers, column-major}) or {"width", "height", "fx", "fy", "cx", "cy"}; either may add
/// "depth_scale" (depth PNG units per metre). FormatError naming the file and field.
struct RecordingCamera {
  PinholeCamera camera;
  double depth_scale = 0;  ///< 0: the file gives none
};
RecordingCamera readRecordingCamera(const std::string& path);

/// One line of rgb.txt / depth.txt: "timestamp filename" ('#' starts a comment).
struct StampedFile {
  double t = 0;
  std::string file;
};
/// FormatError naming the file and line.
std::vector<StampedFile> readStampedFiles(const std::string& path);

/// TUM's associate.py: the pairs (i, j) with |a[i] − b[j]| < max_difference, taken closest first,
/// each index at most once, returned in increasing a[i].
std::vector<std::pair<std::size_t, std::size_t>> associateStamps(const std::vector<double>& a, const std::vector<double>& b,
                                                                 double max_difference);

struct RecordingOptions {
  std::string camera_file;       ///< empty: DIR/camera.json
  std::string trajectory_file;   ///< empty: DIR/groundtruth.txt
  double max_difference = 0.02;  ///< s, the association's largest stamp difference (TUM's default)
  double depth_scale = 0;        ///< depth PNG units per metre; 0: the camera file's, else 5000 (TUM)
  int every = 0;                 ///< a planning step every N frames; 0: the export's own steps, else 10
  int max_frames = 0;            ///< 0: all
};

/// A TUM-layout recording: colour and depth associated by timestamp, each pair given the pose of
/// the trajectory's closest stamp (within max_difference); pairs without a pose are left out.
/// Depth 0 (and NaN in PFM) is no depth. Colour or depth of another size than the camera is
/// resampled to it (nearest pixel) when the aspect ratio agrees, and refused otherwise. What was
/// left out or resampled is in notes(). An export's exact twins (occamview_frames.json: the
/// planning frames, poses.txt's matrices, the depth's .pfm beside each PNG) are used when present.
class Recording : public FrameSource {
 public:
  Recording(const std::string& dir, const RecordingOptions& options);
  /// One colour + depth pair with no trajectory: the camera at the origin looking along +x, z up.
  Recording(const std::string& color_file, const std::string& depth_file, const RecordingOptions& options);

  const PinholeCamera& camera() const override { return camera_; }
  int size() const override { return static_cast<int>(items_.size()); }
  Frame frame(int t) override;
  bool planningFrame(int t) const override;
  /// An export's replay reproduces the episode, which planned nothing at its last frame.
  bool stepAtLastFrame() const override { return planning_.empty(); }

  /// What the reader left out, resampled or assumed, one sentence each.
  const std::vector<std::string>& notes() const { return notes_; }
  double depthScale() const { return depth_scale_; }
  /// The recording's timestamps (frame order) and the frames' bounds: every valid depth pixel
  /// (every 4th row and column) and camera position, for the grid of a replay without a scene.
  double stamp(int t) const { return items_.at(static_cast<std::size_t>(t)).t; }
  const Pose& pose(int t) const { return items_.at(static_cast<std::size_t>(t)).T_W_C; }
  Aabb pointBounds();

 private:
  struct Item {
    double t = 0;
    std::string rgb, depth;
    Pose T_W_C = Pose::Identity();
  };
  /// An image at the camera's size: as it is, or resampled and said once per kind (`said`).
  template <typename T>
  Image<T> toCameraSize(Image<T> image, const std::string& file, const char* what, bool& said);
  ImageRgb8 colourOf(const Item& it);  ///< 3 channels, grey expanded
  DepthImage depthOf(const Item& it);  ///< metres, 0 = none

  PinholeCamera camera_;
  double depth_scale_ = 5000;
  std::vector<Item> items_;
  std::vector<int> planning_;  // the export's planning frames (sorted); empty: every_
  int every_ = 10;
  std::vector<std::string> notes_;
  bool said_rgb_size_ = false, said_depth_size_ = false;
};

/// Writes an episode's frames in the TUM layout (Episode::setFrameExport): rgb/NNNNNN.png,
/// depth/NNNNNN.png (16 bit, 5000 per metre) with the exact float depth beside it as
/// depth/NNNNNN.pfm, rgb.txt, depth.txt, groundtruth.txt (TUM quaternions), poses.txt (the exact
/// 3×4 matrices), camera.json, and occamview_frames.json (the planning frames). Frame t is stamped
/// t / 30 s. The directory must not exist or be empty (ConfigError otherwise).
class FrameExporter {
 public:
  FrameExporter(std::string dir, const PinholeCamera& camera);
  void add(const Frame& frame, int t, bool planning);
  /// The lists and side files, each written atomically.
  void finish();

 private:
  std::string dir_;
  PinholeCamera camera_;
  std::vector<std::pair<int, Pose>> frames_;
  std::vector<int> planning_;
};

/// Portable float maps (greyscale "Pf", little-endian): the exact depth of an export.
void writePfm(const std::string& path, const DepthImage& depth);
DepthImage readPfm(const std::string& path);

}  // namespace occamview
