// Reading episode configs: YAML files and text, --set key=value, with every key checked (known,
// set once) and every value checked against its field.

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "config_fields.h"
#include "occamview/core/error.h"
#include "occamview/core/file_io.h"
#include "occamview/episode/episode_config.h"

namespace occamview {
namespace {

using config_fields::EnumField;
using config_fields::splitPath;
using config_fields::visitFields;

// --- YAML reading ---
struct YamlReader {
  const YAML::Node& root;
  const std::string& what;
  std::set<std::string>& known;

  // const lookups only: operator= on a yaml-cpp node rewrites the node it refers to, so walk with reset().
  std::optional<YAML::Node> find(const std::string& key) const {
    YAML::Node n;
    n.reset(root);
    for (const auto& p : splitPath(key)) {
      if (!n.IsMap()) return std::nullopt;
      const YAML::Node& cn = n;
      const YAML::Node next = cn[p];
      if (!next.IsDefined()) return std::nullopt;
      n.reset(next);
    }
    return n;
  }
  [[noreturn]] void bad(const std::string& key, const YAML::Node& n, const char* expected) const {
    std::string text;
    try {
      YAML::Emitter e;
      e << YAML::Flow << n;
      text = e.c_str();
    } catch (...) {
      text = "?";
    }
    throw ConfigError(what + ": " + key + ": '" + shownValue(text) + "' is not " + expected);
  }
  template <typename T>
  T scalar(const std::string& key, const YAML::Node& n, const char* expected) const {
    if (!n.IsScalar()) bad(key, n, expected);
    try {
      T v = n.as<T>();
      if constexpr (std::is_same_v<T, std::string>) {
        // config.json and the planning log are JSON: a string must be UTF-8 (the test is JSON's own).
        try {
          (void)nlohmann::json(v).dump();
        } catch (const nlohmann::json::exception&) {
          throw ConfigError(what + ": " + key + ": not valid UTF-8 text");
        }
      }
      return v;
    } catch (const YAML::Exception&) {
      bad(key, n, expected);
    }
  }
  void operator()(const std::string& key, int& f, const char*) {
    known.insert(key);
    if (auto n = find(key)) f = scalar<int>(key, *n, "an integer");
  }
  void operator()(const std::string& key, double& f, const char*) {
    known.insert(key);
    if (auto n = find(key)) f = scalar<double>(key, *n, "a number");
  }
  void operator()(const std::string& key, std::uint64_t& f, const char*) {
    known.insert(key);
    if (auto n = find(key)) f = scalar<std::uint64_t>(key, *n, "a non-negative integer");
  }
  void operator()(const std::string& key, bool& f, const char*) {
    known.insert(key);
    if (auto n = find(key)) f = scalar<bool>(key, *n, "true or false");
  }
  void operator()(const std::string& key, std::string& f, const char*) {
    known.insert(key);
    if (auto n = find(key)) f = scalar<std::string>(key, *n, "a string");
  }
  template <typename T>
  void list(const std::string& key, std::vector<T>& f, const char* expected) {
    known.insert(key);
    const auto found = find(key);
    if (!found) return;
    const YAML::Node& n = *found;
    if (!n.IsSequence()) bad(key, n, expected);
    std::vector<T> out;
    for (std::size_t i = 0; i < n.size(); ++i) out.push_back(scalar<T>(key + "[" + std::to_string(i) + "]", n[i], expected));
    f = out;
  }
  void operator()(const std::string& key, std::vector<int>& f, const char*) { list(key, f, "a list of integers"); }
  void operator()(const std::string& key, std::vector<double>& f, const char*) { list(key, f, "a list of numbers"); }
  void operator()(const std::string& key, std::vector<std::string>& f, const char*) { list(key, f, "a list of strings"); }
  template <typename E>
  void operator()(const std::string& key, EnumField<E> f, const char*) {
    known.insert(key);
    const auto n = find(key);
    if (!n) return;
    const auto s = scalar<std::string>(key, *n, "a string");
    std::string choices;
    for (const auto& [name, e] : f.names) {
      if (name == s) {
        f.value = e;
        return;
      }
      choices += (choices.empty() ? "" : " | ") + name;
    }
    throw ConfigError(what + ": " + key + ": '" + shownValue(s) + "' is not one of " + choices);
  }
  void operator()(const std::string& key, std::vector<CandidateStage>& f, const char*) {
    known.insert(key);
    const auto found = find(key);
    if (!found) return;
    const YAML::Node& n = *found;
    if (!n.IsSequence()) bad(key, n, "a list of stages");
    std::vector<CandidateStage> out;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string at = key + "[" + std::to_string(i) + "]";
      const YAML::Node s = n[i];
      if (!s.IsMap()) bad(at, s, "a map {lattice_m, heights_m, views}");
      CandidateStage st;
      for (const auto& kv : s) {
        const auto k = kv.first.as<std::string>();
        if (k == "lattice_m")
          st.lattice_m = scalar<double>(at + ".lattice_m", kv.second, "a number");
        else if (k == "views")
          st.views = scalar<int>(at + ".views", kv.second, "an integer");
        else if (k == "heights_m") {
          if (!kv.second.IsSequence()) bad(at + ".heights_m", kv.second, "a list of numbers");
          st.heights_m.clear();
          for (std::size_t j = 0; j < kv.second.size(); ++j)
            st.heights_m.push_back(scalar<double>(at + ".heights_m", kv.second[j], "a number"));
        } else {
          throw ConfigError(what + ": " + at + "." + k + ": unknown key (lattice_m, heights_m, views)");
        }
      }
      out.push_back(st);
    }
    f = out;
  }
};

void collectLeaves(const YAML::Node& n, const std::string& prefix, std::vector<std::string>& out) {
  if (n.IsMap()) {
    for (const auto& kv : n) {
      const auto k = kv.first.as<std::string>();
      collectLeaves(kv.second, prefix.empty() ? k : prefix + "." + k, out);
    }
  } else {
    out.push_back(prefix);
  }
}

void rejectDuplicateKeys(const YAML::Node& node, const std::string& what, const std::string& path) {
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) {
        throw FormatError(what + ": line " + std::to_string(kv.first.Mark().line + 1) + ": a key under '" + path +
                          "' is not a name (a list or a map used as a key)");
      }
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second) {
        throw FormatError(what + ": line " + std::to_string(kv.first.Mark().line + 1) + ": duplicate key '" + path + key +
                          "' (a YAML file may set each key once)");
      }
      rejectDuplicateKeys(kv.second, what, path + key + ".");
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) rejectDuplicateKeys(item, what, path);
  }
}

// The limits of a settings file's shape, checked on the parser's events before a node tree is
// built: no setting of the schema nests more than a few levels, and a whole protocol is a few
// thousand nodes. Aliases are allowed (a protocol may share a block), but each one counts the
// nodes of what it repeats, so an alias bomb ("billion laughs": ten aliases of ten aliases of ...)
// is refused at its first line over the limit instead of being walked for hours.
constexpr int kMaxYamlDepth = 64;
constexpr std::size_t kMaxYamlNodes = 100000;

class YamlShapeCheck : public YAML::EventHandler {
 public:
  explicit YamlShapeCheck(std::string what) : what_(std::move(what)) {}
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { leaf(mark, anchor, 1); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    // An alias inside the node it names would make the tree infinite (a reader walking it never
    // returns): refused, as is an alias of nothing.
    for (const Open& o : stack_) {
      if (o.anchor == anchor) throw FormatError(line(mark) + ": an alias inside the node it repeats (a recursive alias)");
    }
    const auto it = sizes_.find(anchor);
    if (it == sizes_.end()) throw FormatError(line(mark) + ": an alias of no anchor");
    leaf(mark, 0, it->second);
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor, const std::string&) override {
    leaf(mark, anchor, 1);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor, YAML::EmitterStyle::value) override {
    open(mark, anchor);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor, YAML::EmitterStyle::value) override {
    open(mark, anchor);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Open {
    YAML::anchor_t anchor;
    std::size_t nodes;
  };
  std::string line(const YAML::Mark& m) const { return what_ + ": line " + std::to_string(m.line + 1); }
  void add(const YAML::Mark& mark, std::size_t n) {
    total_ += n;
    if (!stack_.empty()) stack_.back().nodes += n;
    if (total_ > kMaxYamlNodes) {
      throw FormatError(line(mark) + ": the document expands to more than " + std::to_string(kMaxYamlNodes) +
                        " nodes (aliases count what they repeat); a settings file is far smaller");
    }
  }
  void leaf(const YAML::Mark& mark, YAML::anchor_t anchor, std::size_t n) {
    if (anchor) sizes_[anchor] = n;
    add(mark, n);
  }
  void open(const YAML::Mark& mark, YAML::anchor_t anchor) {
    if (static_cast<int>(stack_.size()) >= kMaxYamlDepth) {
      throw FormatError(line(mark) + ": nested deeper than " + std::to_string(kMaxYamlDepth) +
                        " levels; no setting nests that deep");
    }
    add(mark, 1);
    stack_.push_back({anchor, 1});
  }
  void close() {
    const Open o = stack_.back();
    stack_.pop_back();
    if (o.anchor) sizes_[o.anchor] = o.nodes;
    if (!stack_.empty()) {
      stack_.back().nodes += o.nodes - 1;  // its own node was added when it opened
    }
  }
  std::string what_;
  std::vector<Open> stack_;
  std::map<YAML::anchor_t, std::size_t> sizes_;
  std::size_t total_ = 0;
};

void checkYamlShape(const std::string& yaml_text, const std::string& what) {
  std::istringstream in(yaml_text);
  YamlShapeCheck check(what);
  try {
    YAML::Parser parser(in);
    while (parser.HandleNextDocument(check)) {
    }
  } catch (const YAML::Exception& e) {
    throw FormatError(what + ": not valid YAML: " + e.what());
  }
}

/// The YAML text parsed, its keys checked (rejectDuplicateKeys); FormatError naming `what`.
YAML::Node loadCheckedYaml(const std::string& yaml_text, const std::string& what) {
  checkYamlShape(yaml_text, what);
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw FormatError(what + ": not valid YAML: " + e.what());
  }
  rejectDuplicateKeys(root, what, "");
  return root;
}

}  // namespace

void rejectDuplicateYamlKeys(const std::string& yaml_text, const std::string& what) { loadCheckedYaml(yaml_text, what); }

EpisodeConfig parseEpisodeConfig(const std::string& text, const std::string& what, EpisodeConfig base) {
  const YAML::Node root = loadCheckedYaml(text, what);
  if (root.IsNull()) return base;
  if (!root.IsMap()) throw FormatError(what + ": the top level is not a map of settings");
  std::set<std::string> known;
  YamlReader reader{root, what, known};
  std::vector<std::string> leaves;
  try {
    visitFields(base, reader);
    collectLeaves(root, "", leaves);
  } catch (const YAML::Exception& e) {  // anything the checks above did not name
    throw FormatError(what + ": " + e.what());
  }
  for (const auto& k : leaves) {
    if (!known.count(k))
      throw ConfigError(what + ": " + shownValue(k) + ": unknown setting (occamview run --print-config lists them)");
  }
  return base;
}

EpisodeConfig loadEpisodeConfig(const std::string& path, EpisodeConfig base) {
  return parseEpisodeConfig(readTextFile(path, "config file"), path, std::move(base));
}

namespace {

// "a.b.c=value" → "a: {b: {c: value}}"
std::string setToYaml(const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos || eq == 0) throw ConfigError("--set: '" + shownValue(kv) + "' is not key=value");
  std::string key = kv.substr(0, eq), yaml;
  const std::string value = kv.substr(eq + 1);
  int depth = 0;
  for (std::size_t pos; (pos = key.find('.')) != std::string::npos; ++depth) {
    yaml += key.substr(0, pos) + ": {";
    key = key.substr(pos + 1);
  }
  yaml += key + ": " + value + std::string(static_cast<std::size_t>(depth), '}');
  return yaml;
}

}  // namespace

EpisodeConfig applySetting(const std::string& key_value, EpisodeConfig base) {
  return parseEpisodeConfig(setToYaml(key_value), "--set " + shownValue(key_value), std::move(base));
}

}  // namespace occamview
