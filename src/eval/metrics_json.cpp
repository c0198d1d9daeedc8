#include "occamview/eval/metrics_json.h"

#include <charconv>
#include <cmath>
#include <filesystem>

#include "occamview/core/error.h"
#include "occamview/core/json_io.h"

namespace occamview {
namespace {

using nlohmann::json;

json pointJson(const PointMetrics& p, bool accuracy) {
  json j;
  if (accuracy) j["accuracy_cm"] = p.accuracy_cm;
  if (accuracy) j["accuracy_samples_cm"] = p.accuracy_samples_cm;
  j["completion_cm"] = p.completion_cm;
  j["completion_ratio_pct"] = p.completion_ratio_pct;
  j["gt_points"] = p.gt_points;
  return j;
}

// A number or null (NaN); absent reads as `absent`.
double number(const json& j, const char* key, double absent, const std::string& what) {
  if (!j.contains(key)) return absent;
  const json& v = j.at(key);
  if (v.is_null()) return std::nan("");
  if (!v.is_number()) throw FormatError(what + "." + key + ": not a number (" + v.dump() + ")");
  return v.get<double>();
}

// A count (a number >= 0; absent reads as 0).
std::size_t count(const json& j, const char* key, const std::string& what) {
  const double n = number(j, key, 0, what);
  if (!(n >= 0)) throw FormatError(what + "." + key + ": not a count");
  return static_cast<std::size_t>(n);
}

PointMetrics pointFromJson(const json& j, const std::string& what) {
  PointMetrics p;
  if (j.is_null()) return p;
  if (!j.is_object()) throw FormatError(what + ": not an object");
  // The object groups carry no accuracy: NaN, not a measured 0.
  p.accuracy_cm = number(j, "accuracy_cm", std::nan(""), what);
  p.accuracy_samples_cm = number(j, "accuracy_samples_cm", std::nan(""), what);
  p.completion_cm = number(j, "completion_cm", 0, what);
  p.completion_ratio_pct = number(j, "completion_ratio_pct", 0, what);
  p.gt_points = count(j, "gt_points", what);
  return p;
}

json member(const json& j, const char* key) { return j.contains(key) ? j.at(key) : json(nullptr); }

}  // namespace

const BudgetRecord* RunMetrics::at(int budget) const {
  for (const auto& b : budgets)
    if (b.budget == budget) return &b;
  return nullptr;
}

json evalMetricsJson(const EvalMetrics& m) {
  json e;
  e["gaussians"] = m.gaussians;
  e["recon_points"] = m.recon_points;
  e["observable"] = pointJson(m.observable, true);
  e["all"] = pointJson(m.all, true);
  e["object_observable"] = pointJson(m.objects_observable, false);
  e["object_all"] = pointJson(m.objects_all, false);
  json cls = json::object();
  for (const auto& [name, pm] : m.objects_by_class) cls[name] = pointJson(pm, false);
  e["object_observable_by_class"] = cls;
  json inst = json::object();
  for (const auto& [id, im] : m.objects_by_instance) {
    json o = pointJson(im.points, false);
    o["class"] = im.class_name;
    inst[std::to_string(id)] = o;
  }
  e["object_observable_by_instance"] = inst;
  e["render"] = {{"views", m.render_views}, {"psnr_db", m.psnr_db}, {"ssim", m.ssim}, {"depth_l1_cm", m.depth_l1_cm}};
  return e;
}

EvalMetrics evalMetricsFromJson(const json& j, const std::string& what) {
  EvalMetrics m;
  m.gaussians = count(j, "gaussians", what);
  m.recon_points = count(j, "recon_points", what);
  m.observable = pointFromJson(member(j, "observable"), what + ".observable");
  m.all = pointFromJson(member(j, "all"), what + ".all");
  m.objects_observable = pointFromJson(member(j, "object_observable"), what + ".object_observable");
  m.objects_all = pointFromJson(member(j, "object_all"), what + ".object_all");
  if (const json cls = member(j, "object_observable_by_class"); cls.is_object()) {
    for (const auto& [name, pm] : cls.items()) {
      m.objects_by_class[name] = pointFromJson(pm, what + ".object_observable_by_class." + name);
    }
  }
  if (const json inst = member(j, "object_observable_by_instance"); inst.is_object()) {
    for (const auto& [key, o] : inst.items()) {
      const std::string at = what + ".object_observable_by_instance." + key;
      std::int32_t id = -1;
      const auto [end, ec] = std::from_chars(key.data(), key.data() + key.size(), id);
      if (ec != std::errc() || end != key.data() + key.size() || id < 0) {
        throw FormatError(at + ": the key is not an instance id (an integer >= 0)");
      }
      if (!o.is_object() || !o.contains("class") || !o.at("class").is_string()) throw FormatError(at + ".class: not a string");
      m.objects_by_instance[id] = {o.at("class").get<std::string>(), pointFromJson(o, at)};
    }
  }
  if (const json r = member(j, "render"); r.is_object()) {
    m.render_views = static_cast<int>(number(r, "views", 0, what + ".render"));
    m.psnr_db = number(r, "psnr_db", std::nan(""), what + ".render");
    m.ssim = number(r, "ssim", std::nan(""), what + ".render");
    m.depth_l1_cm = number(r, "depth_l1_cm", std::nan(""), what + ".render");
  }
  return m;
}

std::string runMetricsJson(const RunMetrics& run) {
  json j;
  j["scene"] = run.scene;
  j["method"] = run.method;
  j["seed"] = run.seed;
  j["complete"] = run.complete;
  j["budgets"] = json::array();
  for (const auto& b : run.budgets) {
    json e = evalMetricsJson(b.metrics);
    e["budget"] = b.budget;
    e["frames"] = b.frames;
    e["travelled_m"] = b.travelled_m;
    e["turned_deg"] = b.turned_deg;
    e["planning_steps"] = b.planning_steps;
    j["budgets"].push_back(e);
  }
  return j.dump(2) + "\n";
}

RunMetrics runMetricsFromJson(const json& j, const std::string& what) {
  if (!j.is_object()) throw FormatError(what + ": not a JSON object");
  RunMetrics r;
  try {
    r.scene = j.value("scene", "");
    r.method = j.value("method", "");
    r.seed = j.value("seed", std::uint64_t{0});
    r.complete = j.value("complete", false);
    if (!j.contains("budgets") || !j["budgets"].is_array()) throw FormatError(what + ": budgets: not a list");
    for (std::size_t i = 0; i < j["budgets"].size(); ++i) {
      const json& e = j["budgets"][i];
      const std::string at = what + ": budgets[" + std::to_string(i) + "]";
      if (!e.is_object()) throw FormatError(at + ": not an object");
      BudgetRecord b;
      b.metrics = evalMetricsFromJson(e, at);
      b.budget = static_cast<int>(number(e, "budget", -1, at));
      if (b.budget < 0) throw FormatError(at + ".budget: missing or negative");
      b.frames = static_cast<int>(number(e, "frames", 0, at));
      b.travelled_m = number(e, "travelled_m", 0, at);
      b.turned_deg = number(e, "turned_deg", 0, at);
      b.planning_steps = static_cast<int>(number(e, "planning_steps", 0, at));
      r.budgets.push_back(std::move(b));
    }
  } catch (const json::exception& e) {
    throw FormatError(what + ": a field has the wrong type: " + e.what());
  }
  return r;
}

RunMetrics parseRunMetrics(const std::string& text, const std::string& what) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) throw FormatError(what + ": not a JSON object");
  return runMetricsFromJson(j, what);
}

RunMetrics readRunMetrics(const std::string& run_dir) {
  const std::string path = (std::filesystem::path(run_dir) / "metrics.json").string();
  return runMetricsFromJson(readJsonFile(path), path);
}

}  // namespace occamview
