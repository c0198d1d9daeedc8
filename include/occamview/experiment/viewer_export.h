#pragma once
// `occamview view`: a static web page that shows episode run directories in a browser, opened
// from file:// with no server. The page is index.html, the bundled viewer script (three.js and the
// Spark splat renderer, built from viewer/ with esbuild) and data scripts converted here from the
// run directories, so nothing is read from elsewhere at view time. Layout of the output and what
// each colour means: docs/viewer.md.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "occamview/scene/mesh.h"
#include "occamview/splat/gaussian_map.h"

namespace occamview {

struct ViewerOptions {
  /// The GT scene directory for every run; empty: the one each run's config.json names (looked up
  /// as written, then under the run's ancestors, then as <ancestor>/scenes/<name>).
  std::string scene_dir;
  /// GT meshes with more triangles are simplified by vertex clustering for the page.
  std::size_t max_mesh_triangles = 150000;
  /// The viewer script; empty: $OCCAMVIEW_VIEWER_BUNDLE, else the one this build made.
  std::string bundle_path;
};

struct ViewerSummary {
  std::string index_html;          ///< absolute path of the page
  std::uintmax_t bytes = 0;        ///< total size of what was written
  std::vector<std::string> files;  ///< relative to the output directory, with sizes in `file_bytes`
  std::vector<std::uintmax_t> file_bytes;
  std::vector<std::string> warnings;  ///< what the page lacks (no planning_scene.jsonl, no GT mesh…)
};

/// Writes the viewer of `runs` (episode run directories: metrics.json, config.json,
/// trajectory.txt, planning.jsonl, planning_scene.jsonl, map_fB.ply, coverage_fB.ply) to
/// `out_dir`. The directory is built next to its destination and renamed into place; an existing
/// `out_dir` is replaced only when it is a viewer this program wrote (its occamview-viewer.json),
/// an empty directory is filled, anything else is refused with ConfigError and left as it is.
/// Throws IoError / FormatError naming the file at fault.
ViewerSummary writeViewer(const std::vector<std::string>& runs, const std::string& out_dir, const ViewerOptions& options = {});

/// The viewer script: share/occamview/viewer/viewer.js of an installation (beside the lib/ or bin/ of
/// the code, or in a Python package), else the one this build made (empty when built without Node.js).
std::string builtViewerBundle();

/// Standard base64 (RFC 4648, with padding).
std::string base64Encode(std::string_view bytes);

/// The map in the 32-byte ".splat" layout the splat renderer reads: centre (3 float32), standard
/// deviations (3 float32, exp of the log-scales), colour and opacity (4 uint8: rgb·255,
/// sigmoid(logit)·255, rounded and clamped), rotation (4 uint8: the unit quaternion w, x, y, z as
/// q·128 + 128, rounded and clamped). Little-endian.
std::string splatBytes(const GaussianMap& map);

/// Vertex clustering: vertices snapped to the cells of a grid of `cell_m`, each cell's vertices
/// merged into their mean (colour: their mean colour), triangles that collapse dropped. Keeps the
/// mesh's bounds within one cell and its face colours and instances.
Mesh simplifyByClustering(const Mesh& mesh, double cell_m);

}  // namespace occamview
