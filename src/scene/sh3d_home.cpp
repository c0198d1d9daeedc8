#include "occamview/scene/sh3d_home.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <pugixml.hpp>
#include <sstream>

#include "occamview/core/error.h"

namespace occamview::sh3d {
namespace {

struct Ctx {
  std::string what;
  [[noreturn]] void fail(const pugi::xml_node& n, const std::string& attr, const std::string& msg) const {
    throw FormatError(what + ": <" + std::string(n.name()) + "> attribute '" + attr + "': " + msg);
  }
  double num(const pugi::xml_node& n, const char* attr) const {
    const pugi::xml_attribute a = n.attribute(attr);
    if (!a) fail(n, attr, "missing");
    return parse(n, attr, a.value());
  }
  double num(const pugi::xml_node& n, const char* attr, double dflt) const {
    const pugi::xml_attribute a = n.attribute(attr);
    return a ? parse(n, attr, a.value()) : dflt;
  }
  std::optional<double> opt(const pugi::xml_node& n, const char* attr) const {
    const pugi::xml_attribute a = n.attribute(attr);
    if (!a) return std::nullopt;
    return parse(n, attr, a.value());
  }
  double parse(const pugi::xml_node& n, const char* attr, const char* s) const {
    std::istringstream in(s);
    in.imbue(std::locale::classic());
    double v;
    if (!(in >> v) || !std::isfinite(v)) fail(n, attr, std::string("not a number: '") + s + "'");
    return v;
  }
  std::optional<std::uint32_t> color(const pugi::xml_node& n, const char* attr) const {
    const pugi::xml_attribute a = n.attribute(attr);
    if (!a) return std::nullopt;
    const std::string s = a.value();
    std::uint32_t v = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v, 16);
    if (ec != std::errc() || p != s.data() + s.size() || s.size() != 8) {
      fail(n, attr, "not an AARRGGBB colour: '" + s + "'");
    }
    return v;
  }
  /// An integer attribute (Sweet Home 3D writes `elevationIndex` as an int): a decimal integer
  /// within int's range, so a value such as 1e30 is an error instead of an undefined cast.
  int integer(const pugi::xml_node& n, const char* attr, int dflt) const {
    const pugi::xml_attribute a = n.attribute(attr);
    if (!a) return dflt;
    const std::string s = a.value();
    int v = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size()) {
      fail(n, attr, "not an integer: '" + s + "'");
    }
    return v;
  }
  bool flag(const pugi::xml_node& n, const char* attr, bool dflt) const {
    const pugi::xml_attribute a = n.attribute(attr);
    if (!a) return dflt;
    const std::string s = a.value();
    if (s == "true") return true;
    if (s == "false") return false;
    fail(n, attr, "not true/false: '" + s + "'");
  }
};

void parsePiece(const Ctx& c, const pugi::xml_node& n, const std::string& group_level, bool group_visible,
                const std::string& group_name, std::vector<Piece>& out) {
  const std::string tag = n.name();
  if (tag == "furnitureGroup") {
    const std::string lvl = n.attribute("level") ? n.attribute("level").value() : group_level;
    const bool vis = group_visible && c.flag(n, "visible", true);
    const std::string name = n.attribute("name").value();
    for (const pugi::xml_node& ch : n.children()) parsePiece(c, ch, lvl, vis, name, out);
    return;
  }
  PieceKind kind;
  if (tag == "pieceOfFurniture")
    kind = PieceKind::kFurniture;
  else if (tag == "light")
    kind = PieceKind::kLight;
  else if (tag == "doorOrWindow")
    kind = PieceKind::kDoorOrWindow;
  else
    return;
  Piece p;
  p.index = static_cast<int>(out.size());
  p.kind = kind;
  p.catalog_id = n.attribute("catalogId").value();
  p.name = n.attribute("name").value();
  p.model = n.attribute("model").value();
  if (p.model.empty()) c.fail(n, "model", "missing (piece '" + p.name + "')");
  p.level = n.attribute("level") ? n.attribute("level").value() : group_level;
  p.group_name = group_name;
  p.x = c.num(n, "x");
  p.y = c.num(n, "y");
  p.elevation = c.num(n, "elevation", 0.0);
  p.angle = c.num(n, "angle", 0.0);
  p.width = c.num(n, "width");
  p.depth = c.num(n, "depth");
  p.height = c.num(n, "height");
  p.pitch = c.num(n, "pitch", 0.0);
  p.roll = c.num(n, "roll", 0.0);
  p.width_in_plan = c.opt(n, "widthInPlan");
  p.depth_in_plan = c.opt(n, "depthInPlan");
  p.height_in_plan = c.opt(n, "heightInPlan");
  p.model_mirrored = c.flag(n, "modelMirrored", false);
  p.model_centered_at_origin = c.flag(n, "modelCenteredAtOrigin", true);
  p.visible = group_visible && c.flag(n, "visible", true);
  p.color = c.color(n, "color");
  p.wall_cut_out_on_both_sides = c.flag(n, "wallCutOutOnBothSides", false);
  p.staircase_cut_out = n.attribute("staircaseCutOutShape").value();
  if (const auto a = n.attribute("modelRotation")) {
    std::istringstream in(a.value());
    in.imbue(std::locale::classic());
    for (auto& v : p.model_rotation) {
      if (!(in >> v)) c.fail(n, "modelRotation", std::string("needs 9 numbers: '") + a.value() + "'");
    }
  }
  for (const pugi::xml_node& ch : n.children()) {
    if (std::strcmp(ch.name(), "material") == 0) {
      MaterialOverride m;
      m.name = ch.attribute("name").value();
      m.key = ch.attribute("key").value();
      m.color = c.color(ch, "color");
      p.materials.push_back(m);
    } else if (std::strcmp(ch.name(), "texture") == 0) {
      p.has_texture = true;
    }
  }
  out.push_back(std::move(p));
}

}  // namespace

const Level* Home::findLevel(const std::string& id) const {
  for (const auto& l : levels) {
    if (l.id == id) return &l;
  }
  return nullptr;
}

double Home::levelElevation(const std::string& id) const {
  if (id.empty()) return 0.0;
  const Level* l = findLevel(id);
  if (!l) throw FormatError(name + ": reference to unknown level '" + id + "'");
  return l->elevation;
}

bool Home::levelViewable(const std::string& id) const {
  if (id.empty()) return true;
  const Level* l = findLevel(id);
  return l && l->viewable;
}

Home parseHomeXml(const std::string& xml_text, const std::string& what) {
  pugi::xml_document doc;
  const pugi::xml_parse_result r = doc.load_buffer(xml_text.data(), xml_text.size());
  if (!r) {
    throw FormatError(what + ": malformed XML at byte " + std::to_string(r.offset) + ": " + r.description());
  }
  const pugi::xml_node root = doc.child("home");
  if (!root) throw FormatError(what + ": no <home> root element");
  Ctx c{what};
  Home h;
  h.name = root.attribute("name").value();
  h.wall_height = c.num(root, "wallHeight", 250.0);
  for (const pugi::xml_node& n : root.children()) {
    const std::string tag = n.name();
    if (tag == "property" && std::string(n.attribute("name").value()) == "License") {
      h.licence = n.attribute("value").value();
    } else if (tag == "level") {
      Level l;
      l.id = n.attribute("id").value();
      l.name = n.attribute("name").value();
      l.elevation = c.num(n, "elevation");
      l.floor_thickness = c.num(n, "floorThickness");
      l.height = c.num(n, "height");
      l.elevation_index = c.integer(n, "elevationIndex", 0);
      l.viewable = c.flag(n, "viewable", true);
      h.levels.push_back(l);
    } else if (tag == "wall") {
      Wall w;
      w.id = n.attribute("id").value();
      w.x_start = c.num(n, "xStart");
      w.y_start = c.num(n, "yStart");
      w.x_end = c.num(n, "xEnd");
      w.y_end = c.num(n, "yEnd");
      w.thickness = c.num(n, "thickness");
      w.height = c.opt(n, "height");
      w.height_at_end = c.opt(n, "heightAtEnd");
      w.arc_extent = c.opt(n, "arcExtent");
      w.wall_at_start = n.attribute("wallAtStart").value();
      w.wall_at_end = n.attribute("wallAtEnd").value();
      w.level = n.attribute("level").value();
      w.left_color = c.color(n, "leftSideColor");
      w.right_color = c.color(n, "rightSideColor");
      w.top_color = c.color(n, "topColor");
      h.walls.push_back(w);
    } else if (tag == "room") {
      Room rm;
      rm.name = n.attribute("name").value();
      rm.level = n.attribute("level").value();
      rm.floor_visible = c.flag(n, "floorVisible", true);
      rm.ceiling_visible = c.flag(n, "ceilingVisible", true);
      rm.floor_color = c.color(n, "floorColor");
      rm.ceiling_color = c.color(n, "ceilingColor");
      for (const pugi::xml_node& p : n.children("point")) {
        rm.points.push_back({c.num(p, "x"), c.num(p, "y")});
      }
      h.rooms.push_back(rm);
    } else if (tag == "observerCamera" || tag == "camera") {
      Camera cam;
      cam.attribute = n.attribute("attribute").value();
      cam.name = n.attribute("name").value();
      cam.x = c.num(n, "x");
      cam.y = c.num(n, "y");
      cam.z = c.num(n, "z");
      cam.yaw = c.num(n, "yaw");
      cam.pitch = c.num(n, "pitch");
      cam.field_of_view = c.num(n, "fieldOfView");
      h.cameras.push_back(cam);
    } else {
      parsePiece(c, n, "", true, "", h.pieces);
    }
  }
  std::stable_sort(h.levels.begin(), h.levels.end(), [](const Level& a, const Level& b) {
    return a.elevation != b.elevation ? a.elevation < b.elevation : a.elevation_index < b.elevation_index;
  });
  // Every level reference must resolve.
  auto checkLevel = [&](const std::string& id, const std::string& who) {
    if (!id.empty() && !h.findLevel(id)) {
      throw FormatError(what + ": " + who + " refers to unknown level '" + id + "'");
    }
  };
  for (const auto& w : h.walls) checkLevel(w.level, "wall '" + w.id + "'");
  for (const auto& rm : h.rooms) checkLevel(rm.level, "room '" + rm.name + "'");
  for (const auto& p : h.pieces) checkLevel(p.level, "piece '" + p.name + "'");
  return h;
}

}  // namespace occamview::sh3d
