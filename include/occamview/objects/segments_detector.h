#pragma once
// `detector.type: segments` — class-agnostic object proposals from one RGB-D frame, without a
// model or ground truth (docs/detectors.md, "Objects without a model"). The room's structure
// (floor, ceiling, walls: large horizontal or vertical planes with nothing measured beyond them) is
// found by plane fitting on the back-projected depth and taken out; what remains is split into
// segments of 4-connected pixels continuous in depth and colour, and each segment of plausible
// size becomes a box labelled `object` whose score says how completely the frame shows it.

#include <cstdint>
#include <vector>

#include "occamview/core/frame.h"
#include "occamview/objects/detector.h"

namespace occamview {

/// Every parameter of the segments detector. The values were chosen on views of the development
/// rooms (protocols/dev.yaml), never on evaluation scenes; docs/detectors.md gives each reason.
struct SegmentsConfig {
  // Structure.
  /// At most this many planes are fitted per frame (a room corner shows floor, ceiling and two or
  /// three walls; the rest is for furniture faces, fitted and kept, and walls seen through doorways).
  int max_planes = 10;
  /// Plane hypotheses per fitted plane: one per this many evenly spread unassigned pixels' normals.
  int hypotheses = 48;
  /// Hypotheses are scored on every `sample_step`-th pixel in x and y (a 300×170 frame: 3.2k).
  int sample_step = 4;
  /// A pixel lies on a plane when its distance is ≤ plane_distance_m + plane_distance_rel · depth
  /// (a Kinect's depth noise grows with depth, ~1 % at 3 m) and its normal is within
  /// plane_normal_deg of the plane's.
  double plane_distance_m = 0.02;
  double plane_distance_rel = 0.01;
  double plane_normal_deg = 25;
  /// Structure is horizontal (floor, ceiling) or vertical (walls) within this angle of gravity.
  double axis_tolerance_deg = 8;
  /// A structure plane holds at least this share of the frame's valid pixels…
  double min_plane_share = 0.01;
  /// … and at most this share of them lies beyond it (seen through it: a doorway or a window; a
  /// table top or a cabinet front has the floor or the wall beyond it, a wall has nothing).
  double max_beyond_share = 0.03;
  /// "Beyond" starts this far behind the plane.
  double beyond_margin_m = 0.10;
  // Segments.
  /// 4-neighbours join when their depths differ by ≤ connect_distance_m + connect_distance_rel · depth.
  double connect_distance_m = 0.03;
  double connect_distance_rel = 0.03;
  /// … and, when > 0, their colours differ by ≤ this in every channel (0–255): a chair against
  /// the table it stands at, a box on a shelf. 0: colour is not read.
  double connect_color = 15;
  /// A segment needs this many pixels (0.1 % of a 300×170 frame is 51).
  int min_pixels = 80;
  /// Neighbouring segments (in the image) whose world boxes come within this distance join: the
  /// parts of one object that a depth step separates (a chair's back legs below its seat).
  double merge_gap_m = 0.05;
  /// … and, when > 0, whose mean colours differ by ≤ this in every channel (0: not read).
  double merge_color = 0;
  /// Segments are neighbours across up to this many pixels without depth (a real sensor's holes).
  int hole_bridge_px = 4;
  /// Its world-frame extent (largest side) must lie in [min_size_m, max_size_m]: smaller is noise
  /// or a sliver of a leg, larger is left-over structure (a curved wall, a wall cut by a doorway).
  double min_size_m = 0.12;
  double max_size_m = 2.0;
  /// Score = (1 − exp(−pixels / area_scale_px)) · (1 − border_penalty · b) · (1 − hole_penalty · h),
  /// b = share of the segment's outline on the image border, h = share next to missing depth: a
  /// segment cut by the frame or by a depth hole is less surely a whole object.
  double area_scale_px = 500;
  double border_penalty = 0.3;
  double hole_penalty = 0.5;
  /// Checks every value; ConfigError naming detector.segments.<field> and the value.
  void validate() const;
};

/// What segment() found in one frame (for tests, figures and detect's images).
struct SegmentsResult {
  struct Plane {
    Vec3f normal_W = Vec3f::Zero();  ///< unit, towards the camera
    float offset = 0;                ///< n · p + offset = 0 on the plane (world frame)
    std::size_t pixels = 0;          ///< pixels assigned to it
    std::size_t beyond = 0;          ///< valid pixels measured beyond it
    bool structure = false;          ///< taken out as floor, ceiling or wall
  };
  int width = 0, height = 0;
  std::vector<Plane> planes;
  /// Per pixel: −1 no depth, −2 structure, −3 rejected (too small, too large), ≥ 0 the index of
  /// its detection.
  std::vector<std::int32_t> label;
  std::vector<Detection> detections;
};

class SegmentsDetector : public Detector {
 public:
  explicit SegmentsDetector(SegmentsConfig config = {}, double score_threshold = 0.25);
  std::vector<Detection> detect(const Frame& frame, int frame_index) override;
  std::string name() const override { return "segments"; }
  /// The whole computation on one frame; detect() returns its detections with score ≥ η_det.
  SegmentsResult segment(const Frame& frame) const;

 private:
  SegmentsConfig config_;
  double score_threshold_;
};

}  // namespace occamview
