// Writing episode configs: config.json and the commented YAML reference of --print-config.

#include <charconv>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "config_fields.h"
#include "occamview/episode/episode_config.h"
#include "occamview/objects/onnx_detector.h"

namespace occamview {
namespace {

using config_fields::EnumField;
using config_fields::splitPath;
using config_fields::visitFields;

std::string yamlQuoted(const std::string& s) {  // a YAML double-quoted scalar
  std::string q = "\"";
  for (char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      q += '\\';
      q += ch;
    } else if (u < 0x20 || u == 0x7f) {  // control characters escaped: a raw newline would fold to a space
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\x%02x", u);
      q += esc;
    } else {
      q += ch;
    }
  }
  return q + "\"";
}

std::string numberText(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".e") == std::string::npos && s.find("inf") == std::string::npos) s += ".0";
  return s;
}

// --- JSON writing ---
struct JsonWriter {
  nlohmann::json& j;
  nlohmann::json::json_pointer ptr(const std::string& key) const {
    std::string p;
    for (const auto& part : splitPath(key)) p += "/" + part;
    return nlohmann::json::json_pointer(p);
  }
  template <typename T>
  void operator()(const std::string& key, T& f, const char*) {
    j[ptr(key)] = f;
  }
  template <typename E>
  void operator()(const std::string& key, EnumField<E> f, const char*) {
    j[ptr(key)] = f.name();
  }
  void operator()(const std::string& key, std::vector<CandidateStage>& f, const char*) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& s : f) a.push_back({{"lattice_m", s.lattice_m}, {"heights_m", s.heights_m}, {"views", s.views}});
    j[ptr(key)] = a;
  }
};

// --- commented YAML writing ---
// Collects every field, then writes each section once, in the order of first appearance (fields
// of one section need not be adjacent in visitFields).
struct YamlWriter {
  struct Entry {
    std::vector<std::string> parts;
    std::string value, doc;
  };
  std::vector<Entry> entries;
  void line(const std::string& key, const std::string& value, const char* doc) {
    entries.push_back({splitPath(key), value, doc});
  }
  /// The entries whose path starts with `prefix`, grouped by their next component.
  void write(std::ostream& out, const std::vector<std::string>& prefix) const {
    std::vector<std::string> done;  // sub-sections already written at this level
    const std::size_t depth = prefix.size();
    for (const auto& e : entries) {
      if (e.parts.size() <= depth || !std::equal(prefix.begin(), prefix.end(), e.parts.begin())) continue;
      const std::string indent(2 * depth, ' ');
      if (e.parts.size() == depth + 1) {
        out << indent << e.parts.back() << ": " << e.value << "  # " << e.doc << "\n";
        continue;
      }
      const std::string& section = e.parts[depth];
      if (std::find(done.begin(), done.end(), section) != done.end()) continue;
      done.push_back(section);
      out << indent << section << ":\n";
      std::vector<std::string> sub = prefix;
      sub.push_back(section);
      write(out, sub);
    }
  }
  void operator()(const std::string& key, int& f, const char* doc) { line(key, std::to_string(f), doc); }
  void operator()(const std::string& key, std::uint64_t& f, const char* doc) { line(key, std::to_string(f), doc); }
  void operator()(const std::string& key, double& f, const char* doc) { line(key, numberText(f), doc); }
  void operator()(const std::string& key, bool& f, const char* doc) { line(key, f ? "true" : "false", doc); }
  void operator()(const std::string& key, std::string& f, const char* doc) { line(key, yamlQuoted(f), doc); }
  template <typename T>
  void operator()(const std::string& key, std::vector<T>& f, const char* doc) {
    std::string s = "[";
    for (std::size_t i = 0; i < f.size(); ++i) {
      if constexpr (std::is_same_v<T, double>)
        s += (i ? ", " : "") + numberText(f[i]);
      else if constexpr (std::is_same_v<T, std::string>)
        s += (i ? ", " : "") + yamlQuoted(f[i]);
      else
        s += (i ? ", " : "") + std::to_string(f[i]);
    }
    line(key, s + "]", doc);
  }
  template <typename E>
  void operator()(const std::string& key, EnumField<E> f, const char* doc) {
    line(key, f.name(), doc);
  }
  void operator()(const std::string& key, std::vector<CandidateStage>& f, const char* doc) {
    std::string s = "[";
    for (std::size_t i = 0; i < f.size(); ++i) {
      s += (i ? ", " : "");
      s += "{lattice_m: " + numberText(f[i].lattice_m) + ", heights_m: [";
      for (std::size_t k = 0; k < f[i].heights_m.size(); ++k) s += (k ? ", " : "") + numberText(f[i].heights_m[k]);
      s += "], views: " + std::to_string(f[i].views) + "}";
    }
    line(key, s + "]", doc);
  }
};

}  // namespace

std::string episodeConfigJson(const EpisodeConfig& c) {
  EpisodeConfig copy = c;
  nlohmann::json j = nlohmann::json::object();
  visitFields(copy, JsonWriter{j});
  return j.dump(2);
}

std::string episodeConfigYaml(const EpisodeConfig& c) {
  EpisodeConfig copy = c;
  std::ostringstream out;
  out << "# OccamView episode config: every setting with its default and meaning.\n";
  YamlWriter w;
  visitFields(copy, w);
  // The licence of an ONNX model, next to its path: what its file's metadata states.
  if (!c.detector_model.empty() && (c.detector_type == "yolox" || c.detector_type == "yolov8")) {
    const std::string licence = onnxModelLicence(c.detector_model);
    for (auto& e : w.entries) {
      if (e.parts == std::vector<std::string>{"detector", "model"}) {
        e.doc += ". Licence (the model file's metadata): " + (licence.empty() ? std::string("not stated in the file") : licence);
      }
    }
  }
  w.write(out, {});
  return out.str();
}

}  // namespace occamview
