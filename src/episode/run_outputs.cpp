#include "run_outputs.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "occamview/core/aabb.h"
#include "occamview/core/file_io.h"
#include "occamview/core/ply_io.h"
#include "occamview/core/png_io.h"
#include "occamview/core/trajectory_io.h"

namespace occamview {

namespace {

// What the grid states in a run file mean.
constexpr const char* kStatesLegend = "0 unknown, 1 free, 2 free-near-surface, 3 occupied";

// The grid's geometry as planning_scene.jsonl and the planning dumps give it.
nlohmann::json gridGeometryJson(const OccupancyGrid& g) {
  return {{"dims", {g.dims().x(), g.dims().y(), g.dims().z()}},
          {"origin", {g.origin_W().x(), g.origin_W().y(), g.origin_W().z()}},
          {"voxel_size", g.voxelSize()}};
}

// The selection memory's proxies (eq. 6–8) on the grid as linear voxel indices, with each
// object's weight when `with_weight`; empty without a memory.
nlohmann::json proxyVoxelsJson(const SelectionView& sv, bool with_weight) {
  nlohmann::json pj = nlohmann::json::array();
  if (!sv.memory) return pj;
  for (const auto& p : extractProxies(*sv.memory, sv.grid, sv.proxy)) {
    std::vector<std::size_t> lin;
    lin.reserve(p.voxels.size());
    for (const auto& voxel : p.voxels) lin.push_back(sv.grid.linear(voxel));
    nlohmann::json e = {{"object", p.object}, {"voxels", lin}};
    if (with_weight) e["weight"] = p.weight;
    pj.push_back(std::move(e));
  }
  return pj;
}

nlohmann::json detectionJson(const DetectionRecord& d) {
  nlohmann::json j = {{"frame", d.frame}, {"detections", d.detections}, {"used", d.used}};
  if (!d.errors.empty()) j["errors"] = d.errors;
  return j;
}

}  // namespace

std::string planningLogLine(const PlanStepRecord& r) {
  nlohmann::json log;
  log["frame"] = r.frame;
  if (r.detection) log["detection"] = detectionJson(*r.detection);
  if (!r.path_detections.empty()) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& d : r.path_detections) a.push_back(detectionJson(d));
    log["path_detections"] = a;
  }
  if (r.objects) log["objects"] = *r.objects;
  if (!r.ig_resolution.is_null()) log["ig_resolution"] = r.ig_resolution;
  if (r.chosen) {
    const ChosenRecord& c = *r.chosen;
    const PoolCandidate& target = c.target;
    const Vec3f p = target.T_W_C.translation();
    const Vec3f dir = target.T_W_C.linear().col(2);
    log["chosen"] = {{"key", target.key},
                     {"voxel", {target.voxel.x, target.voxel.y, target.voxel.z}},
                     {"view", target.view},
                     {"stage", target.stage},
                     {"position", {p.x(), p.y(), p.z()}},
                     {"direction", {dir.x(), dir.y(), dir.z()}},
                     {"ig", target.ig},
                     {"ig_geo", c.ig_geo},
                     {"reason", toString(c.reason)}};
    nlohmann::json sc = nlohmann::json::object();
    for (const auto& [name, value] : c.scores) sc[name] = value;
    log["selection"] = sc;
    if (!c.fallback.empty()) log["fallback"] = c.fallback;
    log["changed_choice"] = c.changed_choice;
    log["geometric_choice_key"] = c.geometric_choice_key;
    nlohmann::json topj = nlohmann::json::array();
    for (const auto& t : c.top_ig_geo) {
      nlohmann::json e = {{"key", t.key}, {"ig_geo", t.ig_geo}, {"ig", t.ig}};
      if (t.ac) e["ac"] = *t.ac;
      topj.push_back(e);
    }
    log["top_ig_geo"] = topj;
    log["path_length_m"] = c.path_length_m;
    log["path_frames"] = c.path_frames;
    log["rrt_iterations"] = c.rrt_iterations;
    if (!c.credit.empty()) {
      nlohmann::json cj = nlohmann::json::array();
      for (const auto& k : c.credit) {
        cj.push_back({{"object", k.object}, {"label", k.label}, {"instances", k.instances}, {"voxels", k.voxels}, {"ac", k.ac}});
      }
      log["credit"] = cj;
    }
  }
  log["stage"] = r.stage;
  log["pool_added"] = r.pool_added;
  log["pool_size"] = r.pool_size;
  log["unreachable_dropped"] = r.unreachable_dropped;
  if (r.look_around_frames) log["look_around_frames"] = *r.look_around_frames;
  log["status"] = r.status;
  if (r.post_refine_iterations) log["post_refine_iterations"] = *r.post_refine_iterations;
  return log.dump();
}

std::vector<ChosenRecord::Top> topByGeoGain(const std::vector<Candidate>& cands, const std::vector<std::uint64_t>& keys,
                                            const std::vector<double>& igs, const std::vector<double>& ac) {
  std::vector<std::size_t> order(cands.size());
  for (std::size_t j = 0; j < order.size(); ++j) order[j] = j;
  const std::size_t top = std::min<std::size_t>(5, order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<long>(top), order.end(), [&](std::size_t a, std::size_t b) {
    return cands[a].geo_gain > cands[b].geo_gain || (cands[a].geo_gain == cands[b].geo_gain && a < b);
  });
  std::vector<ChosenRecord::Top> out;
  for (std::size_t j = 0; j < top; ++j) {
    ChosenRecord::Top e{keys[order[j]], cands[order[j]].geo_gain, igs[order[j]], std::nullopt};
    if (!ac.empty() && !std::isnan(ac[order[j]])) e.ac = ac[order[j]];
    out.push_back(e);
  }
  return out;
}

std::string metricsJson(const std::string& scene, const std::string& method, std::uint64_t seed,
                        const std::vector<BudgetResult>& budgets, bool complete) {
  return runMetricsJson(RunMetrics{scene, method, seed, complete, budgets});
}

std::string timingsJson(const PhaseTimes& times, const SelectionProfile& profile, int threads, CacheOutcome eval_cache) {
  nlohmann::json tj;
  tj["render_s"] = times.render;
  tj["occupancy_s"] = times.occupancy;
  tj["mapping_s"] = times.mapping;
  tj["candidates_s"] = times.candidates;
  tj["info_gain_s"] = times.info_gain;
  tj["planning_s"] = times.planning;
  tj["selection_s"] = times.selection;
  tj["detection_s"] = times.detection;
  tj["detector_s"] = times.detector;
  tj["select_proxies_s"] = profile.proxies_s;
  tj["select_bounds_s"] = profile.bounds_s;
  tj["select_exact_s"] = profile.exact_s;
  tj["evaluation_s"] = times.evaluation;
  tj["output_s"] = times.output;
  tj["setup_s"] = times.setup;
  tj["total_s"] = times.total();
  tj["threads"] = threads;
  tj["eval_cache"] = cacheOutcomeName(eval_cache);
  return tj.dump(2) + "\n";
}

namespace {
nlohmann::json entriesJson(const std::vector<ObjectEntry>& entries) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& o : entries) {
    a.push_back({{"label", o.label},
                 {"weight", o.weight},
                 {"centroid", {o.centroid_W.x(), o.centroid_W.y(), o.centroid_W.z()}},
                 {"extent_min", {o.extent_min_W.x(), o.extent_min_W.y(), o.extent_min_W.z()}},
                 {"extent_max", {o.extent_max_W.x(), o.extent_max_W.y(), o.extent_max_W.z()}},
                 {"points", o.points},
                 {"observations", o.observations},
                 {"instances", o.instances}});
  }
  return a;
}
}  // namespace

nlohmann::json memoryJson(const ObjectMemory& m) { return entriesJson(m.objects()); }

void writeEndOfRunFiles(const std::string& dir, const Scene& scene, const OccupancyGrid& grid,
                        const std::vector<Pose>& trajectory, const CandidatePool& pool,
                        const std::vector<std::pair<Vec3f, Vec3f>>& targets) {
  auto at = [&dir](const std::string& name) { return (std::filesystem::path(dir) / name).string(); };
  // Occupancy at the end: a slice at the start height and a top-down summary.
  writePng8(at("occupancy_slice.png"), grid.sliceImage(scene.start_T_W_C.translation().z()));
  writePng8(at("occupancy_top.png"), grid.topDownImage());
  auto cloud = [](const std::vector<std::pair<Vec3f, Vec3f>>& pts, const std::vector<double>& extra, const char* extra_name) {
    PlyData ply;
    PlyElement v;
    v.name = "vertex";
    v.count = pts.size();
    for (const char* n : {"x", "y", "z", "nx", "ny", "nz"})
      v.properties.push_back(PlyProperty{n, PlyType::kFloat32, false, PlyType::kUint8, {}, {}});
    v.properties.push_back(PlyProperty{extra_name, PlyType::kFloat32, false, PlyType::kUint8, {}, {}});
    for (std::size_t i = 0; i < pts.size(); ++i) {
      for (int a = 0; a < 3; ++a) v.properties[static_cast<std::size_t>(a)].values.push_back(pts[i].first[a]);
      for (int a = 0; a < 3; ++a) v.properties[static_cast<std::size_t>(3 + a)].values.push_back(pts[i].second[a]);
      v.properties[6].values.push_back(extra[i]);
    }
    ply.elements.push_back(std::move(v));
    return ply;
  };
  std::vector<std::pair<Vec3f, Vec3f>> tp;
  std::vector<double> ti;
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    tp.emplace_back(trajectory[i].translation(), trajectory[i].linear().col(2));
    ti.push_back(static_cast<double>(i));
  }
  writePly(at("trajectory.ply"), cloud(tp, ti, "frame"));
  std::vector<std::pair<Vec3f, Vec3f>> cp;
  std::vector<double> ci;
  for (const auto& [k, c] : pool.candidates()) {
    cp.emplace_back(c.T_W_C.translation(), c.T_W_C.linear().col(2));
    ci.push_back(c.ig);
  }
  writePly(at("candidates.ply"), cloud(cp, ci, "ig"));
  std::vector<double> order;
  for (std::size_t i = 0; i < targets.size(); ++i) order.push_back(static_cast<double>(i));
  writePly(at("targets.ply"), cloud(targets, order, "step"));
}

void writeObjectFiles(const std::string& dir, const Scene& scene, const OccupancyGrid& grid, const ObjectMemory& memory,
                      const ObjectMemory& sel_mem, int detections_run, const std::string& proxy_variant,
                      const ProxyConfig& proxy) {
  auto at = [&dir](const std::string& name) { return (std::filesystem::path(dir) / name).string(); };
  nlohmann::json j;
  j["detections_run"] = detections_run;
  j["objects"] = memoryJson(memory);
  if (&sel_mem != &memory) j["selection_objects"] = memoryJson(sel_mem);
  // Confirmation across views: what was seen below η_det and not (yet) confirmed.
  if (!memory.tentative().empty()) j["tentative"] = entriesJson(memory.tentative());
  j["proxy_variant"] = proxy_variant;
  writeFileAtomically(at("objects.json"), j.dump(2) + "\n");
  // Proxies (final grid) as points and the object boxes as edges, for 3D viewers.
  const auto proxies = extractProxies(sel_mem, grid, proxy);
  PlyData ply;
  PlyElement v;
  v.name = "vertex";
  for (const char* n : {"x", "y", "z"}) v.properties.push_back(PlyProperty{n, PlyType::kFloat32, false, PlyType::kUint8, {}, {}});
  v.properties.push_back(PlyProperty{"object", PlyType::kInt32, false, PlyType::kUint8, {}, {}});
  v.properties.push_back(PlyProperty{"kind", PlyType::kUint8, false, PlyType::kUint8, {}, {}});  // 0 proxy voxel, 1 box corner
  auto addPoint = [&](const Vec3d& p, int object, int kind) {
    for (int a = 0; a < 3; ++a) v.properties[static_cast<std::size_t>(a)].values.push_back(p[a]);
    v.properties[3].values.push_back(object);
    v.properties[4].values.push_back(kind);
    ++v.count;
  };
  for (const auto& p : proxies)
    for (const auto& c : p.centers_W) addPoint(c, p.object, 0);
  PlyElement e;
  e.name = "edge";
  e.properties.push_back(PlyProperty{"vertex1", PlyType::kInt32, false, PlyType::kUint8, {}, {}});
  e.properties.push_back(PlyProperty{"vertex2", PlyType::kInt32, false, PlyType::kUint8, {}, {}});
  for (std::size_t oi = 0; oi < sel_mem.objects().size(); ++oi) {
    const auto& o = sel_mem.objects()[oi];
    const std::size_t base = v.count;
    for (int k = 0; k < 8; ++k) {
      addPoint(boxCorner(o.extent_min_W, o.extent_max_W, k), static_cast<int>(oi), 1);
    }
    for (int a = 0; a < 8; ++a)
      for (int b = a + 1; b < 8; ++b) {
        const int diff = a ^ b;
        if (diff != 1 && diff != 2 && diff != 4) continue;
        e.properties[0].values.push_back(static_cast<double>(base + static_cast<std::size_t>(a)));
        e.properties[1].values.push_back(static_cast<double>(base + static_cast<std::size_t>(b)));
        ++e.count;
      }
  }
  ply.elements.push_back(std::move(v));
  ply.elements.push_back(std::move(e));
  writePly(at("proxies.ply"), ply);
  // Figure: the occupancy slice at the start height, proxy voxels (any height) magenta, centroids yellow.
  const int ppv = 4;
  ImageRgb8 img = grid.sliceImage(scene.start_T_W_C.translation().z(), ppv);
  auto paint = [&](const Vec3d& p, std::array<std::uint8_t, 3> rgb, int r) {
    const VoxelIndex vi = grid.voxelAt(p);
    const int px = vi.x * ppv + ppv / 2, py = (grid.dims().y() - 1 - vi.y) * ppv + ppv / 2;
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const int x = px + dx, y = py + dy;
        if (x < 0 || y < 0 || x >= img.width() || y >= img.height()) continue;
        for (int c = 0; c < 3; ++c) img.at(x, y, c) = rgb[static_cast<std::size_t>(c)];
      }
  };
  for (const auto& p : proxies)
    for (const auto& c : p.centers_W) paint(c, {220, 0, 220}, 1);
  for (const auto& o : sel_mem.objects()) paint(o.centroid_W, {255, 230, 0}, 3);
  writePng8(at("occupancy_proxies.png"), img);
}

std::string planningSceneLine(int step, const SelectionView& sv) {
  nlohmann::json j;
  j["step"] = step;
  j["frame"] = sv.frame;
  nlohmann::json cj = nlohmann::json::array();
  for (std::size_t i = 0; i < sv.cands.size(); ++i) {
    const bool has_ac = i < sv.diagnostics.candidate_ac.size() && !std::isnan(sv.diagnostics.candidate_ac[i]);
    cj.push_back({{"key", sv.keys[i]},
                  {"pose_tum", formatPoseTum(sv.cands[i].T_W_C)},
                  {"ig_geo", sv.cands[i].geo_gain},
                  {"ac", has_ac ? nlohmann::json(sv.diagnostics.candidate_ac[i]) : nlohmann::json(nullptr)}});
  }
  j["candidates"] = cj;
  j["floor"] = sv.diagnostics.floor_set;
  j["chosen"] = sv.selection.index;
  j["geometric_choice"] = argmaxGeoGain(sv.cands);
  nlohmann::json oj = nlohmann::json::array();
  if (sv.memory) {
    for (const auto& o : sv.memory->objects()) {
      oj.push_back({{"label", o.label},
                    {"weight", o.weight},
                    {"extent_min", {o.extent_min_W.x(), o.extent_min_W.y(), o.extent_min_W.z()}},
                    {"extent_max", {o.extent_max_W.x(), o.extent_max_W.y(), o.extent_max_W.z()}}});
    }
  }
  j["objects"] = oj;
  j["proxies"] = proxyVoxelsJson(sv, false);
  j["grid"] = gridGeometryJson(sv.grid);
  // The grid's horizontal layer at the chosen view's height, run-length encoded over x fastest,
  // then y: the occupancy a top-down figure of the step draws.
  const int layer =
      std::clamp(sv.grid.voxelAt(Vec3f(sv.cands[sv.selection.index].T_W_C.translation())).z, 0, sv.grid.dims().z() - 1);
  nlohmann::json rle = nlohmann::json::array();
  int prev = -1, run = 0;
  for (int y = 0; y < sv.grid.dims().y(); ++y) {
    for (int x = 0; x < sv.grid.dims().x(); ++x) {
      const int st = static_cast<int>(sv.grid.state({x, y, layer}));
      if (st == prev) {
        ++run;
        continue;
      }
      if (run > 0) rle.push_back({prev, run});
      prev = st;
      run = 1;
    }
  }
  if (run > 0) rle.push_back({prev, run});
  j["slice"] = {{"z_index", layer},
                {"z_m", sv.grid.origin_W().z() + (layer + 0.5) * sv.grid.voxelSize()},
                {"states", kStatesLegend},
                {"states_rle", rle}};
  return j.dump();
}

std::string planningDumpJson(const SelectionView& sv, const PinholeCamera& camera, const std::string& method,
                             const nlohmann::json& occamview_config) {
  nlohmann::json j;
  j["schema"] = "occamview-planning-dump/1";
  j["frame"] = sv.frame;
  j["camera"] = {{"width", camera.width}, {"height", camera.height}, {"fx", camera.fx},
                 {"fy", camera.fy},       {"cx", camera.cx},         {"cy", camera.cy}};
  j["method"] = method;
  j["config"] = occamview_config;
  nlohmann::json cj = nlohmann::json::array();
  for (std::size_t i = 0; i < sv.cands.size(); ++i)
    cj.push_back({{"key", sv.keys[i]}, {"pose_tum", formatPoseTum(sv.cands[i].T_W_C)}, {"ig_geo", sv.cands[i].geo_gain}});
  j["candidates"] = cj;
  j["objects"] = sv.memory ? memoryJson(*sv.memory) : nlohmann::json::array();
  j["proxies"] = proxyVoxelsJson(sv, true);
  // Grid states run-length encoded over the linear order (x fastest, then y, then z).
  nlohmann::json rle = nlohmann::json::array();
  const auto& raw = sv.grid.raw();
  for (std::size_t i = 0; i < raw.size();) {
    std::size_t k = i;
    while (k < raw.size() && raw[k] == raw[i]) ++k;
    rle.push_back({raw[i], k - i});
    i = k;
  }
  j["grid"] = gridGeometryJson(sv.grid);
  j["grid"]["states"] = kStatesLegend;
  j["grid"]["states_rle"] = rle;
  nlohmann::json acj = nlohmann::json::array();  // null where pruning left AC uncomputed
  for (double a : sv.diagnostics.candidate_ac) acj.push_back(std::isnan(a) ? nlohmann::json(nullptr) : nlohmann::json(a));
  j["ac"] = acj;
  j["floor"] = sv.diagnostics.floor_set;
  j["chosen"] = sv.selection.index;
  j["geometric_choice"] = argmaxGeoGain(sv.cands);
  j["reason"] = toString(sv.selection.reason);
  j["fallback"] = sv.selection.note;
  return j.dump() + "\n";
}

}  // namespace occamview
