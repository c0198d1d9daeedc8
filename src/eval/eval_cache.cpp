#include "occamview/eval/eval_cache.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "occamview/core/error.h"
#include "occamview/core/file_io.h"
#include "occamview/core/rng.h"
#include "occamview/core/sha256.h"
#include "occamview/core/version.h"
#include "occamview/scene/scene.h"

namespace occamview {

namespace fs = std::filesystem;

namespace {

// Bump when the entry layout or any computation behind it (sampleSurface, reachableSpace,
// observableMask, randomViewPoses) changes: old entries then become foreign and are recomputed.
constexpr int kEvalPreparationFormat = 1;
constexpr char kMagic[16] = {'O', 'C', 'C', 'A', 'M', 'V', 'I', 'E', 'W', '-', 'E', 'V', 'A', 'L', '\n', '\0'};

std::string hexFloat(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}

template <typename T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <typename T>
void putArray(std::string& out, const T* p, std::size_t n) {
  put<std::uint64_t>(out, n);
  if (n) out.append(reinterpret_cast<const char*>(p), n * sizeof(T));
}

// Bounds-checked reading of an entry: every failure is a FormatError naming what was short.
class Reader {
 public:
  Reader(const std::string& bytes, std::size_t pos, std::size_t end) : b_(bytes), pos_(pos), end_(end) {}
  template <typename T>
  T get(const char* what) {
    if (end_ - pos_ < sizeof(T)) throw FormatError(std::string("eval cache entry: truncated at ") + what);
    T v;
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <typename T>
  std::vector<T> getArray(const char* what, std::uint64_t expect = ~0ull) {
    const auto n = get<std::uint64_t>(what);
    if (expect != ~0ull && n != expect) throw FormatError(std::string("eval cache entry: ") + what + " has the wrong length");
    if (n > (end_ - pos_) / sizeof(T)) throw FormatError(std::string("eval cache entry: truncated in ") + what);
    std::vector<T> v(n);
    if (n) std::memcpy(v.data(), b_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  std::size_t pos() const { return pos_; }
  bool atEnd() const { return pos_ == end_; }

 private:
  const std::string& b_;
  std::size_t pos_, end_;
};

std::uint64_t maxBytesFromEnvironment() {
  const char* v = std::getenv("OCCAMVIEW_CACHE_MAX_MB");
  if (!v || !*v) return kDefaultCacheMaxBytes;
  char* end = nullptr;
  const double mb = std::strtod(v, &end);
  if (end == v || *end || !(mb >= 0 && mb <= 1e9)) {
    throw ConfigError(std::string("OCCAMVIEW_CACHE_MAX_MB: '") + v + "' is not a size in MB in [0, 1e9]");
  }
  return static_cast<std::uint64_t>(mb * 1024.0 * 1024.0);
}

}  // namespace

std::string defaultCacheDir() {
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x == '/') return (fs::path(x) / "occamview").string();
  if (const char* h = std::getenv("HOME"); h && *h) return (fs::path(h) / ".cache" / "occamview").string();
  return {};
}

const char* cacheOutcomeName(CacheOutcome o) {
  switch (o) {
    case CacheOutcome::kOff:
      return "off";
    case CacheOutcome::kHit:
      return "hit";
    case CacheOutcome::kMiss:
      return "miss";
    case CacheOutcome::kRejected:
      return "rejected";
  }
  return "off";
}

std::string evalPreparationDescriptor(const Scene& scene, const EvalConfig& c) {
  const Mesh& m = scene.mesh;
  Sha256 mesh;
  const std::uint64_t nv = m.positions_W.size(), nt = m.triangles.size(), ni = m.face_instance.size();
  mesh.update(&nv, sizeof nv).update(&nt, sizeof nt).update(&ni, sizeof ni);
  mesh.update(m.positions_W.data(), nv * sizeof(Vec3f));
  mesh.update(m.triangles.data(), nt * sizeof(m.triangles[0]));
  mesh.update(m.face_instance.data(), ni * sizeof(std::int32_t));
  std::ostringstream s;
  const Vec3f start = scene.start_T_W_C.translation();
  s << "occamview eval preparation " << kEvalPreparationFormat << "\n"
    << "mesh " << mesh.hex() << "\n"
    << "bounds " << hexFloat(scene.bounds_W.min.x()) << ' ' << hexFloat(scene.bounds_W.min.y()) << ' '
    << hexFloat(scene.bounds_W.min.z()) << ' ' << hexFloat(scene.bounds_W.max.x()) << ' ' << hexFloat(scene.bounds_W.max.y())
    << ' ' << hexFloat(scene.bounds_W.max.z()) << "\n"
    << "start " << hexFloat(start.x()) << ' ' << hexFloat(start.y()) << ' ' << hexFloat(start.z()) << "\n"
    << "gt_points " << c.gt_points << "\ngt_density_per_m2 " << hexFloat(c.gt_density_per_m2) << "\ngt_seed " << c.gt_seed
    << "\nobservable_voxel_m " << hexFloat(c.observable_voxel_m) << "\nobservable_range_m " << hexFloat(c.observable_range_m)
    << "\nviewpoint_spacing_m " << hexFloat(c.viewpoint_spacing_m) << "\nviewpoint_tests " << c.viewpoint_tests
    << "\nrender_views " << c.render_views << "\nrender_seed " << c.render_seed << "\n";
  return s.str();
}

std::string encodeEvalPreparation(const std::string& descriptor, const EvalPreparation& p) {
  std::string payload;
  const std::size_t n = p.gt.points.size();
  if (p.gt.normals.size() != n || p.gt.instance.size() != n || p.observable.size() != n) {
    throw ConfigError("encodeEvalPreparation: the GT arrays differ in length");
  }
  // (Vec3f is three packed floats; an empty vector's data() may be null and is not dereferenced.)
  static_assert(sizeof(Vec3f) == 3 * sizeof(float));
  putArray(payload, reinterpret_cast<const float*>(p.gt.points.data()), 3 * n);
  putArray(payload, reinterpret_cast<const float*>(p.gt.normals.data()), 3 * n);
  putArray(payload, p.gt.instance.data(), n);
  putArray(payload, p.observable.data(), n);
  for (int a = 0; a < 3; ++a) put(payload, p.space.origin_W[a]);
  for (int a = 0; a < 3; ++a) put<std::int32_t>(payload, p.space.dims[a]);
  put(payload, p.space.voxel_m);
  put<std::uint64_t>(payload, p.space.count);
  putArray(payload, p.space.reachable.data(), p.space.reachable.size());
  std::vector<float> poses;
  for (const Pose& T : p.view_poses) {
    const Eigen::Matrix4f M = T.matrix();
    poses.insert(poses.end(), M.data(), M.data() + 16);
  }
  putArray(payload, poses.data(), poses.size());

  std::string out(kMagic, sizeof kMagic);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(descriptor.size()));
  out += descriptor;
  put<std::uint64_t>(out, payload.size());
  const auto sum = Sha256().update(payload).digest();
  out.append(reinterpret_cast<const char*>(sum.data()), sum.size());
  out += payload;
  return out;
}

EvalPreparation decodeEvalPreparation(const std::string& bytes, const std::string& descriptor) {
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    throw FormatError("eval cache entry: not an OccamView evaluation entry (bad magic)");
  }
  Reader head(bytes, sizeof kMagic, bytes.size());
  const auto dlen = head.get<std::uint32_t>("descriptor length");
  if (dlen != descriptor.size() || bytes.size() - head.pos() < dlen || bytes.compare(head.pos(), dlen, descriptor) != 0) {
    throw FormatError("eval cache entry: written for another scene, eval setting or format");
  }
  Reader rest(bytes, head.pos() + dlen, bytes.size());
  const auto plen = rest.get<std::uint64_t>("payload length");
  if (bytes.size() - rest.pos() < 32 || bytes.size() - rest.pos() - 32 != plen) {
    throw FormatError("eval cache entry: the payload length does not match the file");
  }
  const std::size_t payload_at = rest.pos() + 32;
  const auto sum = Sha256().update(bytes.data() + payload_at, plen).digest();
  if (std::memcmp(sum.data(), bytes.data() + rest.pos(), 32) != 0) throw FormatError("eval cache entry: checksum mismatch");

  Reader r(bytes, payload_at, bytes.size());
  EvalPreparation p;
  const std::vector<float> pts = r.getArray<float>("GT points");
  if (pts.size() % 3) throw FormatError("eval cache entry: GT points not in triples");
  const std::size_t n = pts.size() / 3;
  const std::vector<float> nrm = r.getArray<float>("GT normals", 3 * n);
  p.gt.instance = r.getArray<std::int32_t>("GT instances", n);
  p.observable = r.getArray<std::uint8_t>("observable mask", n);
  p.gt.points.resize(n);
  p.gt.normals.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    p.gt.points[i] = Vec3f(pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]);
    p.gt.normals[i] = Vec3f(nrm[3 * i], nrm[3 * i + 1], nrm[3 * i + 2]);
  }
  for (int a = 0; a < 3; ++a) p.space.origin_W[a] = r.get<double>("space origin");
  for (int a = 0; a < 3; ++a) p.space.dims[a] = r.get<std::int32_t>("space dims");
  p.space.voxel_m = r.get<double>("space voxel");
  p.space.count = r.get<std::uint64_t>("space count");
  // (Bounded so that their product cannot wrap around to the stored length.)
  if ((p.space.dims.array() < 1).any() || (p.space.dims.array() > (1 << 20)).any()) {
    throw FormatError("eval cache entry: space dims out of range");
  }
  if (!(p.space.voxel_m > 0 && std::isfinite(p.space.voxel_m)) || !p.space.origin_W.allFinite()) {
    throw FormatError("eval cache entry: space voxel or origin not finite");
  }
  const std::uint64_t voxels = static_cast<std::uint64_t>(p.space.dims.x()) * static_cast<std::uint64_t>(p.space.dims.y()) *
                               static_cast<std::uint64_t>(p.space.dims.z());
  p.space.reachable = r.getArray<std::uint8_t>("reachable voxels", voxels);
  const std::vector<float> poses = r.getArray<float>("view poses");
  if (poses.size() % 16) throw FormatError("eval cache entry: view poses not 4x4");
  for (std::size_t k = 0; k < poses.size(); k += 16) {
    Pose T;
    T.matrix() = Eigen::Map<const Eigen::Matrix4f>(poses.data() + k);
    p.view_poses.push_back(T);
  }
  if (!r.atEnd()) throw FormatError("eval cache entry: bytes after the payload");
  return p;
}

EvalPreparation prepareEvaluation(const Scene& scene, const Raycaster& rays, const EvalConfig& config) {
  EvalPreparation p;
  p.gt = sampleSurface(scene.mesh, gtSampleCount(scene.mesh, config), config.gt_seed);
  const Vec3d start = scene.start_T_W_C.translation().cast<double>();
  p.space = reachableSpace(rays, scene.bounds_W, start, config.observable_voxel_m, config.num_threads);
  p.observable = observableMask(rays, p.space, p.gt, config);
  std::mt19937_64 rng = rngStream(config.render_seed, RngStream::kEvalRenderViews);
  p.view_poses = randomViewPoses(p.space, config.render_views, rng);
  return p;
}

EvalCache::EvalCache(std::string dir, std::uint64_t max_bytes)
    : dir_(std::move(dir)), max_bytes_(max_bytes ? max_bytes : maxBytesFromEnvironment()) {
  if (dir_.empty()) throw ConfigError("EvalCache: the cache directory is empty");
}

std::optional<EvalCache> EvalCache::open(const CacheOptions& o) {
  if (!o.enabled) return std::nullopt;
  std::string dir = o.dir.empty() ? defaultCacheDir() : o.dir;
  if (dir.empty()) return std::nullopt;  // no HOME, no XDG_CACHE_HOME: nowhere to keep it
  return EvalCache(std::move(dir), o.max_bytes);
}

std::string EvalCache::entryPath(const std::string& descriptor) const {
  return (fs::path(dir_) / ("eval-" + sha256Hex(descriptor) + ".bin")).string();
}

std::optional<EvalPreparation> EvalCache::load(const std::string& descriptor, CacheOutcome* outcome) const {
  const std::string path = entryPath(descriptor);
  auto say = [&](CacheOutcome o) {
    if (outcome) *outcome = o;
  };
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    say(CacheOutcome::kMiss);
    return std::nullopt;
  }
  try {
    const std::string bytes = readTextFile(path, "eval cache entry");
    EvalPreparation p = decodeEvalPreparation(bytes, descriptor);
    fs::last_write_time(path, fs::file_time_type::clock::now(), ec);  // recently used: evicted last
    say(CacheOutcome::kHit);
    return p;
  } catch (const Error&) {
    say(CacheOutcome::kRejected);  // recomputed; store() then replaces it
    return std::nullopt;
  }
}

bool EvalCache::store(const std::string& descriptor, const EvalPreparation& prep, std::string* why) const {
  try {
    std::error_code ec;
    fs::create_directories(dir_, ec);
    if (ec) throw IoError("cannot create the cache directory " + dir_ + ": " + ec.message());
    writeFileAtomically(entryPath(descriptor), encodeEvalPreparation(descriptor, prep));
    evict();
    return true;
  } catch (const Error& e) {
    if (why) *why = e.what();
    return false;
  } catch (const fs::filesystem_error& e) {
    if (why) *why = e.what();
    return false;
  }
}

int EvalCache::evict() const {
  struct Entry {
    fs::path path;
    fs::file_time_type time;
    std::uintmax_t size;
  };
  std::vector<Entry> entries;
  std::error_code ec;
  std::uint64_t total = 0;
  for (fs::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind("eval-", 0) != 0 || name.size() < 4 || name.compare(name.size() - 4, 4, ".bin") != 0) continue;
    std::error_code e2;
    const auto size = it->file_size(e2);
    const auto time = it->last_write_time(e2);
    if (e2) continue;  // removed by another process meanwhile
    entries.push_back({it->path(), time, size});
    total += size;
  }
  std::sort(entries.begin(), entries.end(),
            [](const Entry& a, const Entry& b) { return a.time != b.time ? a.time < b.time : a.path < b.path; });
  int removed = 0;
  for (std::size_t i = 0; i + 1 < entries.size() && total > max_bytes_; ++i) {
    std::error_code e2;
    if (fs::remove(entries[i].path, e2)) ++removed;
    total -= entries[i].size;
  }
  return removed;
}

}  // namespace occamview
