#pragma once
// The Sweet Home 3D home XML (docs/scenes.md), parsed into plain structs in SH3D plan
// units (centimetres, y down the screen, angles in radians, colours AARRGGBB).

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace occamview::sh3d {

struct Level {
  std::string id, name;
  double elevation = 0, floor_thickness = 12, height = 250;
  int elevation_index = 0;
  bool viewable = true;
};

struct Wall {
  std::string id;
  double x_start = 0, y_start = 0, x_end = 0, y_end = 0, thickness = 10;
  std::optional<double> height, height_at_end, arc_extent;
  std::string wall_at_start, wall_at_end, level;
  std::optional<std::uint32_t> left_color, right_color, top_color;
};

struct Room {
  std::string name, level;
  std::vector<std::array<double, 2>> points;
  bool floor_visible = true, ceiling_visible = true;
  std::optional<std::uint32_t> floor_color, ceiling_color;
};

struct MaterialOverride {
  std::string name, key;
  std::optional<std::uint32_t> color;
};

enum class PieceKind { kFurniture, kLight, kDoorOrWindow };

/// One piece, furniture groups already expanded depth-first (children carry absolute values).
struct Piece {
  int index = 0;  ///< document order after group expansion (SH3D's furniture order)
  PieceKind kind = PieceKind::kFurniture;
  std::string catalog_id, name, model, level, group_name;
  double x = 0, y = 0, elevation = 0, angle = 0, width = 0, depth = 0, height = 0;
  double pitch = 0, roll = 0;
  std::optional<double> width_in_plan, depth_in_plan, height_in_plan;
  bool model_mirrored = false, model_centered_at_origin = true, visible = true;
  std::array<double, 9> model_rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};  ///< row-major
  std::optional<std::uint32_t> color;
  bool has_texture = false;
  std::vector<MaterialOverride> materials;
  bool wall_cut_out_on_both_sides = false;
  /// A staircase's hole in the floors and ceilings it crosses: an SVG path in the unit square of
  /// the footprint (x along the width, y along the depth); "" when the piece is no staircase.
  std::string staircase_cut_out;
};

struct Camera {
  std::string attribute, name;  ///< attribute: observerCamera | storedCamera | topCamera
  double x = 0, y = 0, z = 0, yaw = 0, pitch = 0, field_of_view = 1.0;
};

struct Home {
  std::string name;
  double wall_height = 250;
  std::vector<Level> levels;  ///< sorted by (elevation, elevation_index)
  std::vector<Wall> walls;
  std::vector<Room> rooms;
  std::vector<Piece> pieces;
  std::vector<Camera> cameras;
  std::string licence;

  const Level* findLevel(const std::string& id) const;
  /// Elevation of a level id ("" = no level = 0). Throws FormatError on an unknown id.
  double levelElevation(const std::string& id) const;
  bool levelViewable(const std::string& id) const;
};

/// Parses a home XML. `what` names the source in errors (file, element and attribute).
Home parseHomeXml(const std::string& xml_text, const std::string& what);

}  // namespace occamview::sh3d
