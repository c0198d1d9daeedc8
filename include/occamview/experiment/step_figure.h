#pragma once
// A top-down figure of one planning step from its planning_scene.jsonl record: the occupancy layer
// at the chosen view's height, the object boxes with labels, the proxy voxels, every candidate as
// a view wedge coloured by IG_geo, the floor set ringed, the geometric choice (blue) and the
// chosen view (orange). Used by `occamview compare --figures` and scripts/demo.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace occamview {

/// Writes base.png (and base.svg). `hfov_deg` is the camera's horizontal field of view (the
/// wedges' opening). Throws FormatError naming `what` when the record lacks a field.
void stepFigure(const nlohmann::json& scene_step, double hfov_deg, const std::string& title, const std::filesystem::path& base,
                const std::string& what);

}  // namespace occamview
