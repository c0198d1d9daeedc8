#pragma once
// Sweet Home 3D homes → Scenes (docs/scenes.md). Reads the sweethome3d.jar of the Debian
// package as a zip archive: example homes, OBJ models, the furniture catalogue and the built-in
// material table inside OBJLoader.class. No Java is needed.

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "occamview/scene/obj_model.h"
#include "occamview/scene/scene.h"
#include "occamview/scene/sh3d_home.h"
#include "occamview/scene/zip_archive.h"

namespace occamview {

struct Sh3dImportOptions {
  /// Doors are open by default: the wall opening is cut and the door model is left out, so an
  /// agent can pass. true keeps door models (a closed door blocks the opening). Door frames
  /// (catalogue ids ending in "Frame") never block and are always kept.
  bool keep_door_models = false;
  /// Non-empty: cut this room (by name; "Name#k" picks the k-th room of that name, 1-based) into
  /// its own closed scene: its floor, ceiling, the walls along it, the furniture inside it, no
  /// openings; wall gaps along the room outline are closed by synthetic walls.
  std::string room;
  /// Thickness of the synthetic walls that close a cut room where the home has no wall, metres.
  double closure_wall_thickness_m = 0.10;
};

/// What a room without a name is called in listings and in Sh3dImportOptions::room.
constexpr const char* kUnnamedRoom = "(unnamed)";
/// How each room of `home` is selected by Sh3dImportOptions::room, in order: its name, "Name#k"
/// for the k-th room of a name that occurs more than once, kUnnamedRoom for rooms without a name.
std::vector<std::string> sh3dRoomSelectors(const sh3d::Home& home);
/// The room a selector names ("Name", "Name#k", kUnnamedRoom[#k]); NotFoundError listing the
/// selectors otherwise. `name` and `index` receive the name part and k.
const sh3d::Room& findSh3dRoom(const sh3d::Home& home, const std::string& selector, std::string* name = nullptr,
                               int* index = nullptr);

/// A catalogue entry of DefaultFurnitureCatalog.properties.
struct Sh3dCatalogEntry {
  std::string id, name, category;
  bool door_or_window = false;
  bool staircase = false;         ///< has a staircaseCutOutShape
  std::string staircase_cut_out;  ///< that shape (an SVG path in the footprint's unit square)
};

/// The class of a piece as one lower-case natural-language name (docs/scenes.md, "Classes"):
/// the COCO name where COCO has the object (sofa → couch), a table of natural names
/// (clothesWasher → washing machine), else the id's words ("kitchenCabinet" → "kitchen cabinet",
/// dimensions dropped). An empty id takes the piece's name the same way. Never empty ("object").
std::string sh3dClassName(const std::string& catalog_id, const std::string& piece_name);

class Sh3dLibrary {
 public:
  /// Opens the jar. Throws IoError naming the path (and how to get it) when it is missing.
  explicit Sh3dLibrary(const std::string& jar_path);
  ~Sh3dLibrary();

  /// $OCCAMVIEW_SH3D_JAR if set, else the jar that scripts/setup unpacks under the data dir.
  static std::string defaultJarPath();

  /// Names of the example homes in the jar (e.g. "Studio"), sorted.
  std::vector<std::string> homeNames() const;
  /// Parses one example home. Throws NotFoundError listing the available names.
  sh3d::Home loadHome(const std::string& name) const;
  /// Imports an example home (or one room of it) into a Scene.
  Scene importHome(const std::string& name, const Sh3dImportOptions& options = {}) const;
  /// Imports a parsed home; models are read from the jar. `source` is recorded in the scene.
  Scene importHome(const sh3d::Home& home, const std::string& source, const Sh3dImportOptions& options = {}) const;

  const Sh3dCatalogEntry* catalog(const std::string& catalog_id) const;
  const MaterialTable& builtinMaterials() const { return builtin_materials_; }
  /// The class label of a piece (sh3d.md §7) and whether it is structural.
  std::string pieceClass(const sh3d::Piece& piece) const;
  bool pieceStructural(const sh3d::Piece& piece) const;
  bool pieceIsDoor(const sh3d::Piece& piece) const;
  /// Number of pieces SH3D shows (visible, on a viewable level): what an import without a room
  /// cut turns into instances when door models are kept.
  static int countShownPieces(const sh3d::Home& home);
  const std::string& jarPath() const { return zip_.path(); }

 private:
  const ObjModel& model(const std::string& path) const;
  const MaterialTable& mtllib(const std::string& path) const;

  ZipArchive zip_;
  MaterialTable builtin_materials_;
  std::map<std::string, Sh3dCatalogEntry> catalog_;
  mutable std::mutex cache_mutex_;
  mutable std::map<std::string, std::unique_ptr<ObjModel>> models_;
  mutable std::map<std::string, std::unique_ptr<MaterialTable>> mtllibs_;
};

}  // namespace occamview
