#include "occamview/experiment/protocol.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "occamview/core/error.h"
#include "occamview/core/file_io.h"
#include "occamview/episode/episode_config.h"

namespace occamview {

namespace {

std::string dumpYaml(const YAML::Node& n) {
  YAML::Emitter e;
  e << n;
  return e.c_str();
}

}  // namespace

std::string EpisodeSpec::relativeDir(const Protocol& p) const {
  return "episodes/" + p.scenes[scene].name + "/" + p.methods[method].name + "/s" + std::to_string(seed);
}

namespace {

// The file parsed, its keys checked: each set once, every top-level key known.
YAML::Node readProtocolYaml(const std::string& path) {
  const std::string text = readTextFile(path, "protocol");
  rejectDuplicateYamlKeys(text, path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw FormatError(path + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) throw FormatError(path + ": the top level is not a map");
  const std::set<std::string> known = {"name",   "description", "scenes",   "budgets", "seeds",
                                       "config", "methods",     "baseline", "kind"};
  try {
    for (const auto& kv : root) {
      const auto k = kv.first.as<std::string>();
      if (!known.count(k))
        throw ConfigError(path + ": " + k +
                          ": unknown key (name, description, scenes, budgets, seeds, config, methods, baseline, kind)");
    }
  } catch (const YAML::Exception& e) {
    throw FormatError(path + ": " + e.what());
  }
  return root;
}

ProtocolScene parseScene(const YAML::Node& s, const std::string& path) {
  ProtocolScene sc;
  for (const auto& kv : s) {
    const auto k = kv.first.as<std::string>();
    if (k == "name")
      sc.name = kv.second.as<std::string>();
    else if (k == "home")
      sc.home = kv.second.as<std::string>();
    else if (k == "room")
      sc.room = kv.second.as<std::string>();
    else if (k == "dir")
      sc.dir = kv.second.as<std::string>();
    else
      throw ConfigError(path + ": scenes: " + k + ": unknown key (name, home, room, dir)");
  }
  if (sc.name.empty()) throw ConfigError(path + ": scenes: every scene needs a name");
  if (sc.home.empty() == sc.dir.empty()) throw ConfigError(path + ": scenes: " + sc.name + ": give exactly one of home, dir");
  return sc;
}

ProtocolMethod parseMethod(const YAML::Node& m, const std::string& path) {
  ProtocolMethod pm;
  if (!m.IsMap() || !m["name"].IsDefined()) throw ConfigError(path + ": methods: every method needs a name");
  for (const auto& kv : m) {
    const auto k = kv.first.as<std::string>();
    if (k == "name")
      pm.name = kv.second.as<std::string>();
    else if (k == "config")
      pm.config_yaml = dumpYaml(kv.second);
    else if (k == "baseline")
      pm.baseline = kv.second.as<std::string>();
    else
      throw ConfigError(path + ": methods: " + k + ": unknown key (name, config, baseline)");
  }
  return pm;
}

// Names that become path components of the results (episodes/SCENE/METHOD/sSEED) are safe and
// unique, seeds unique, baselines other methods of the protocol, and no list empty.
void checkProtocol(const Protocol& p, const std::string& path) {
  auto safeName = [&](const std::string& what, const std::string& n) {
    const bool ok = !n.empty() && n.size() <= 100 && n[0] != '.' && n[0] != '-' &&
                    n.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789._-") == std::string::npos;
    if (!ok) {
      throw ConfigError(path + ": " + what + ": name '" + n +
                        "' may hold only letters, digits, '.', '_' and '-' (not first: '.', '-'); it names a results directory");
    }
  };
  if (p.name.empty()) throw ConfigError(path + ": name: empty");
  for (const auto& s : p.scenes) safeName("scenes", s.name);
  for (const auto& m : p.methods) safeName("methods", m.name);
  std::set<std::uint64_t> seen_seeds;
  for (const auto seed : p.seeds) {
    if (!seen_seeds.insert(seed).second) throw ConfigError(path + ": seeds: " + std::to_string(seed) + " twice");
  }
  std::set<std::string> names;
  for (const auto& s : p.scenes)
    if (!names.insert("s/" + s.name).second) throw ConfigError(path + ": scenes: '" + s.name + "' twice");
  for (const auto& m : p.methods)
    if (!names.insert("m/" + m.name).second) throw ConfigError(path + ": methods: '" + m.name + "' twice");
  for (const auto& m : p.methods) {
    if (m.baseline.empty()) continue;
    if (m.baseline == m.name || !names.count("m/" + m.baseline)) {
      throw ConfigError(path + ": methods." + m.name + ".baseline: '" + m.baseline + "' is not another method of this protocol");
    }
  }
  if (p.scenes.empty() || p.methods.empty() || p.seeds.empty() || p.budgets.empty()) {
    throw ConfigError(path + ": scenes, methods, seeds and budgets must not be empty");
  }
}

}  // namespace

Protocol loadProtocol(const std::string& path) {
  const YAML::Node root = readProtocolYaml(path);
  Protocol p;
  p.path = path;
  auto need = [&](const char* key) {
    const YAML::Node n = root[key];
    if (!n.IsDefined()) throw ConfigError(path + ": " + key + ": required");
    return n;
  };
  try {
    p.name = need("name").as<std::string>();
    for (const auto& s : need("scenes")) p.scenes.push_back(parseScene(s, path));
    for (const auto& b : need("budgets")) p.budgets.push_back(b.as<int>());
    for (const auto& s : need("seeds")) p.seeds.push_back(s.as<std::uint64_t>());
    if (root["config"].IsDefined()) p.config_yaml = dumpYaml(root["config"]);
    for (const auto& m : need("methods")) p.methods.push_back(parseMethod(m, path));
    p.kind = p.budgets.size() == 1 ? Protocol::Kind::kAblation : Protocol::Kind::kMain;
    if (root["kind"].IsDefined()) {
      const std::string kind = root["kind"].as<std::string>();
      if (kind != "main" && kind != "ablation")
        throw ConfigError(path + ": kind: '" + shownValue(kind) + "' is not main or ablation");
      p.kind = kind == "main" ? Protocol::Kind::kMain : Protocol::Kind::kAblation;
    }
    if (!p.methods.empty()) p.baseline = p.methods.front().name;
    if (root["baseline"].IsDefined()) p.baseline = root["baseline"].as<std::string>();
  } catch (const YAML::Exception& e) {
    throw FormatError(path + ": " + e.what());
  }
  if (std::none_of(p.methods.begin(), p.methods.end(), [&](const ProtocolMethod& m) { return m.name == p.baseline; })) {
    throw ConfigError(path + ": baseline: '" + shownValue(p.baseline) + "' is not one of the methods");
  }
  checkProtocol(p, path);
  // Every episode config must parse and validate now, not hours into a sweep.
  for (const auto& e : expandGrid(p)) {
    if (e.seed != p.seeds.front()) continue;
    (void)episodeConfig(p, e);
  }
  return p;
}

std::vector<EpisodeSpec> expandGrid(const Protocol& p) {
  std::vector<EpisodeSpec> g;
  for (std::size_t s = 0; s < p.scenes.size(); ++s)
    for (std::size_t m = 0; m < p.methods.size(); ++m)
      for (std::uint64_t seed : p.seeds) g.push_back({g.size(), s, m, seed});
  return g;
}

EpisodeConfig episodeConfig(const Protocol& p, const EpisodeSpec& e) {
  EpisodeConfig c;
  if (!p.config_yaml.empty()) c = parseEpisodeConfig(p.config_yaml, p.path + " config", c);
  const auto& m = p.methods[e.method];
  if (!m.config_yaml.empty()) c = parseEpisodeConfig(m.config_yaml, p.path + " methods." + m.name + ".config", c);
  c.budgets = p.budgets;
  c.seed = e.seed;
  c.validate();
  return c;
}

}  // namespace occamview
