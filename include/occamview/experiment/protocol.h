#pragma once
// Experiment protocols (YAML under protocols/): a scene set, budgets, seeds and methods with every
// parameter; expanded into a fixed, ordered grid of episodes.

#include <cstdint>
#include <string>
#include <vector>

#include "occamview/episode/episode_config.h"

namespace occamview {

struct ProtocolScene {
  std::string name;  ///< directory name in the results, e.g. "studio_bedroom"
  std::string home;  ///< Sweet Home 3D example home
  std::string room;  ///< empty: the whole home
  std::string dir;   ///< or an existing scene directory (Replica / MP3D imports); then home is empty
};

struct ProtocolMethod {
  std::string name;         ///< e.g. "occamview-yolox"
  std::string config_yaml;  ///< settings applied on top of the protocol's (YAML text)
  /// Another method of the protocol this one is also paired against in the report's statistics
  /// (e.g. `occamview-resolve` against `geometric-resolve`); empty: only the protocol's baseline
  /// (`geometric`, else the first method).
  std::string baseline;
};

struct Protocol {
  std::string name;
  std::string path;  ///< the file it came from
  std::vector<ProtocolScene> scenes;
  std::vector<int> budgets;
  std::vector<std::uint64_t> seeds;
  std::string config_yaml;  ///< settings shared by every method
  std::vector<ProtocolMethod> methods;
  /// The method every other is compared with in the report (`baseline:`; default: the first).
  std::string baseline;
  /// What the report makes of it (`kind:`): kMain, the per-budget tables and figures; kAblation,
  /// one table of each variant against the baseline. Default: kAblation for one budget, else kMain.
  enum class Kind { kMain, kAblation } kind = Kind::kMain;
};

struct EpisodeSpec {
  std::size_t index = 0;  ///< position in the grid (scene-major, then method, then seed)
  std::size_t scene = 0, method = 0;
  std::uint64_t seed = 0;
  /// results/<...>/episodes/<scene>/<method>/s<seed>
  std::string relativeDir(const Protocol& p) const;
};

/// Reads a protocol; every error names the file and the key.
Protocol loadProtocol(const std::string& path);
/// The grid in its fixed order.
std::vector<EpisodeSpec> expandGrid(const Protocol& p);
/// The episode's full config: defaults, the protocol's settings, the method's, then budgets and seed.
EpisodeConfig episodeConfig(const Protocol& p, const EpisodeSpec& e);

}  // namespace occamview
