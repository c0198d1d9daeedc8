#include "occamview/episode/recording.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "occamview/core/error.h"
#include "occamview/core/file_io.h"
#include "occamview/core/png_io.h"
#include "occamview/core/trajectory_io.h"

namespace occamview {

namespace fs = std::filesystem;

namespace {

std::string fmtG(double v, int digits = 9) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

// An image of another size than the camera, sampled at the camera's pixels (nearest pixel);
// refused when the aspect ratios differ by more than a pixel.
template <typename T>
Image<T> resampled(const Image<T>& in, int width, int height, const std::string& what) {
  if (std::abs(static_cast<double>(in.width()) * height - static_cast<double>(in.height()) * width) >
      std::max(in.width(), width)) {
    throw FormatError(what + " is " + std::to_string(in.width()) + "x" + std::to_string(in.height()) + ", the camera " +
                      std::to_string(width) + "x" + std::to_string(height) + ": another aspect ratio, not resampled");
  }
  Image<T> out(width, height, in.channels());
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const int sx = std::min(in.width() - 1, static_cast<int>((x + 0.5) * in.width() / width));
      const int sy = std::min(in.height() - 1, static_cast<int>((y + 0.5) * in.height() / height));
      for (int c = 0; c < in.channels(); ++c) out.at(x, y, c) = in.at(sx, sy, c);
    }
  return out;
}

std::string sizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

// The exact 3×4 matrices of an export (poses.txt: "t r00 r01 r02 tx r10 … tz" per line).
std::map<double, Pose> readPoseMatrices(const std::string& path) {
  std::map<double, Pose> out;
  std::istringstream in(readTextFile(path, "pose matrices"));
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream l(line);
    double t = 0;
    float m[12];
    if (!(l >> t)) throw FormatError(path + ":" + std::to_string(n) + ": expected 't r00 r01 r02 tx ... r22 tz'");
    for (float& v : m)
      if (!(l >> v) || !std::isfinite(v))
        throw FormatError(path + ":" + std::to_string(n) + ": expected 12 finite numbers after t");
    Pose p = Pose::Identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) p.matrix()(r, c) = m[r * 4 + c];
    out[t] = p;
  }
  return out;
}

}  // namespace

void writePfm(const std::string& path, const DepthImage& depth) {
  std::string bytes = "Pf\n" + std::to_string(depth.width()) + " " + std::to_string(depth.height()) + "\n-1\n";
  const std::size_t header = bytes.size(), row = static_cast<std::size_t>(depth.width()) * sizeof(float);
  bytes.resize(header + row * static_cast<std::size_t>(depth.height()));
  for (int y = 0; y < depth.height(); ++y)  // bottom row first; little-endian (x86-64)
    std::memcpy(&bytes[header + row * static_cast<std::size_t>(depth.height() - 1 - y)],
                depth.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(depth.width()), row);
  writeFileAtomically(path, bytes);
}

DepthImage readPfm(const std::string& path) {
  const std::string bytes = readTextFile(path, "PFM depth");
  std::istringstream in(bytes);
  std::string magic;
  int w = 0, h = 0;
  double scale = 0;
  if (!(in >> magic >> w >> h >> scale) || magic != "Pf" || w <= 0 || h <= 0 || w > 1 << 15 || h > 1 << 15 || scale >= 0) {
    throw FormatError(path + ": not a little-endian greyscale PFM (\"Pf\", width, height, negative scale)");
  }
  const std::size_t header = static_cast<std::size_t>(in.tellg()) + 1;  // one whitespace byte after the scale
  const std::size_t row = static_cast<std::size_t>(w) * sizeof(float);
  if (bytes.size() != header + row * static_cast<std::size_t>(h)) {
    throw FormatError(path + ": " + std::to_string(bytes.size() - header) + " bytes of pixels, expected " +
                      std::to_string(row * static_cast<std::size_t>(h)));
  }
  DepthImage d(w, h, 1);
  for (int y = 0; y < h; ++y)
    std::memcpy(d.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(w),
                &bytes[header + row * static_cast<std::size_t>(h - 1 - y)], row);
  for (float& v : d.values())
    if (!std::isfinite(v) || v < 0) v = 0;
  return d;
}

RecordingCamera readRecordingCamera(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(readTextFile(path, "camera file"));
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(path + ": " + e.what());
  }
  const auto num = [&](const nlohmann::json& v, const std::string& field) {
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      throw FormatError(path + ": " + field + " is not a number: " + v.dump());
    return v.get<double>();
  };
  const auto field = [&](const char* name) {
    if (!j.contains(name)) throw FormatError(path + ": no \"" + std::string(name) + "\"");
    return num(j[name], name);
  };
  if (!j.is_object()) throw FormatError(path + ": not a JSON object");
  RecordingCamera c;
  c.camera.width = static_cast<int>(field("width"));
  c.camera.height = static_cast<int>(field("height"));
  if (j.contains("intrinsic_matrix")) {
    const auto& k = j["intrinsic_matrix"];
    if (!k.is_array() || k.size() != 9) throw FormatError(path + ": intrinsic_matrix is not 9 numbers (column-major 3x3)");
    c.camera.fx = static_cast<float>(num(k[0], "intrinsic_matrix[0]"));
    c.camera.fy = static_cast<float>(num(k[4], "intrinsic_matrix[4]"));
    c.camera.cx = static_cast<float>(num(k[6], "intrinsic_matrix[6]"));
    c.camera.cy = static_cast<float>(num(k[7], "intrinsic_matrix[7]"));
  } else {
    c.camera.fx = static_cast<float>(field("fx"));
    c.camera.fy = static_cast<float>(field("fy"));
    c.camera.cx = static_cast<float>(field("cx"));
    c.camera.cy = static_cast<float>(field("cy"));
  }
  if (j.contains("depth_scale")) {
    c.depth_scale = num(j["depth_scale"], "depth_scale");
    if (!(c.depth_scale > 0)) throw FormatError(path + ": depth_scale " + fmtG(c.depth_scale) + " is not > 0");
  }
  try {
    c.camera.validate(path);
  } catch (const ConfigError& e) {
    throw FormatError(e.what());
  }
  return c;
}

std::vector<StampedFile> readStampedFiles(const std::string& path) {
  std::istringstream in(readTextFile(path, "frame list"));
  std::vector<StampedFile> out;
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream l(line);
    StampedFile s;
    if (!(l >> s.t >> s.file) || !std::isfinite(s.t)) {
      throw FormatError(path + ":" + std::to_string(n) + ": expected 'timestamp filename', got '" + line + "'");
    }
    out.push_back(s);
  }
  return out;
}

std::vector<std::pair<std::size_t, std::size_t>> associateStamps(const std::vector<double>& a, const std::vector<double>& b,
                                                                 double max_difference) {
  // Every pair within reach, closest first (ties: a's then b's order), each index used once.
  std::vector<std::size_t> order_b(b.size());
  for (std::size_t j = 0; j < b.size(); ++j) order_b[j] = j;
  std::sort(order_b.begin(), order_b.end(), [&](std::size_t x, std::size_t y) { return b[x] < b[y]; });
  struct Cand {
    double d;
    std::size_t i, j;
  };
  std::vector<Cand> cands;
  for (std::size_t i = 0; i < a.size(); ++i) {
    auto lo = std::lower_bound(order_b.begin(), order_b.end(), a[i] - max_difference,
                               [&](std::size_t j, double v) { return b[j] < v; });
    for (; lo != order_b.end() && b[*lo] <= a[i] + max_difference; ++lo) {
      const double d = std::abs(a[i] - b[*lo]);
      if (d < max_difference) cands.push_back({d, i, *lo});
    }
  }
  std::stable_sort(cands.begin(), cands.end(), [](const Cand& x, const Cand& y) {
    return x.d < y.d || (x.d == y.d && (x.i < y.i || (x.i == y.i && x.j < y.j)));
  });
  std::vector<char> used_a(a.size(), 0), used_b(b.size(), 0);
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (const Cand& c : cands) {
    if (used_a[c.i] || used_b[c.j]) continue;
    used_a[c.i] = used_b[c.j] = 1;
    out.emplace_back(c.i, c.j);
  }
  std::sort(out.begin(), out.end(), [&](const auto& x, const auto& y) { return a[x.first] < a[y.first]; });
  return out;
}

Recording::Recording(const std::string& dir, const RecordingOptions& o) {
  if (!fs::is_directory(dir)) throw IoError("replay: " + dir + " is not a directory");
  const fs::path d(dir);
  const RecordingCamera cam = readRecordingCamera(o.camera_file.empty() ? (d / "camera.json").string() : o.camera_file);
  camera_ = cam.camera;
  depth_scale_ = o.depth_scale > 0 ? o.depth_scale : cam.depth_scale > 0 ? cam.depth_scale : 5000.0;
  const auto rgb = readStampedFiles((d / "rgb.txt").string());
  const auto depth = readStampedFiles((d / "depth.txt").string());
  std::vector<double> ta, tb;
  for (const auto& s : rgb) ta.push_back(s.t);
  for (const auto& s : depth) tb.push_back(s.t);
  const auto pairs = associateStamps(ta, tb, o.max_difference);
  if (pairs.size() < rgb.size() || pairs.size() < depth.size()) {
    notes_.push_back(std::to_string(rgb.size() - pairs.size()) + " of " + std::to_string(rgb.size()) + " colour and " +
                     std::to_string(depth.size() - pairs.size()) + " of " + std::to_string(depth.size()) +
                     " depth images have no partner within " + fmtG(o.max_difference, 4) + " s: left out");
  }
  // The poses: an export's exact matrices, else the TUM trajectory, associated by stamp.
  const std::string exact = (d / "poses.txt").string();
  const bool use_exact = o.trajectory_file.empty() && fs::is_regular_file(exact);
  std::vector<StampedPose> poses;
  if (use_exact) {
    for (const auto& [t, p] : readPoseMatrices(exact)) poses.push_back({t, p});
  } else {
    const std::string traj = o.trajectory_file.empty() ? (d / "groundtruth.txt").string() : o.trajectory_file;
    if (!fs::exists(traj)) throw IoError("replay: no trajectory: " + traj + " does not exist (give one with --trajectory)");
    poses = readTumTrajectory(traj);
  }
  std::vector<double> tr, tp;
  for (const auto& [i, j] : pairs) tr.push_back(ta[i]);
  for (const auto& p : poses) tp.push_back(p.t);
  std::vector<int> pose_of(pairs.size(), -1);
  for (const auto& [k, m] : associateStamps(tr, tp, o.max_difference)) pose_of[k] = static_cast<int>(m);
  std::size_t no_pose = 0;
  std::string first_missing;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (pose_of[k] < 0) {
      if (no_pose++ == 0) first_missing = fmtG(tr[k], 16);
      continue;
    }
    if (o.max_frames > 0 && static_cast<int>(items_.size()) >= o.max_frames) break;
    const auto [i, j] = pairs[k];
    items_.push_back(
        {ta[i], (d / rgb[i].file).string(), (d / depth[j].file).string(), poses[static_cast<std::size_t>(pose_of[k])].T_W_C});
  }
  if (no_pose > 0) {
    notes_.push_back(std::to_string(no_pose) + " frames have no pose within " + fmtG(o.max_difference, 4) +
                     " s in the trajectory (the first at t = " + first_missing + "): left out");
  }
  if (items_.empty()) throw FormatError("replay: " + dir + ": no frame has colour, depth and a pose");
  // An export's planning frames, unless --every says otherwise.
  const std::string frames_file = (d / "occamview_frames.json").string();
  if (o.every <= 0 && fs::is_regular_file(frames_file)) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(readTextFile(frames_file, "export description"));
      for (const auto& v : j.at("planning_frames")) planning_.push_back(v.get<int>());
    } catch (const nlohmann::json::exception& e) {
      throw FormatError(frames_file + ": planning_frames: " + e.what());
    }
    std::sort(planning_.begin(), planning_.end());
  }
  every_ = o.every > 0 ? o.every : 10;
}

Recording::Recording(const std::string& color_file, const std::string& depth_file, const RecordingOptions& o) {
  if (o.camera_file.empty()) throw ConfigError("replay: a single colour and depth image need --camera");
  const RecordingCamera cam = readRecordingCamera(o.camera_file);
  camera_ = cam.camera;
  depth_scale_ = o.depth_scale > 0 ? o.depth_scale : cam.depth_scale > 0 ? cam.depth_scale : 5000.0;
  items_.push_back({0.0, color_file, depth_file, lookAt(Vec3f::Zero(), Vec3f::UnitX())});
  notes_.push_back("one frame without a trajectory: the camera is at the origin, looking along +x with z up");
  every_ = o.every > 0 ? o.every : 10;
}

bool Recording::planningFrame(int t) const {
  if (!planning_.empty()) return std::binary_search(planning_.begin(), planning_.end(), t);
  return t % every_ == 0;
}

template <typename T>
Image<T> Recording::toCameraSize(Image<T> image, const std::string& file, const char* what, bool& said) {
  if (image.width() == camera_.width && image.height() == camera_.height) return image;
  const int w0 = image.width(), h0 = image.height();
  image = resampled(image, camera_.width, camera_.height, file);
  if (!said) {
    notes_.push_back(std::string(what) + " images of " + sizeText(w0, h0) + " resampled to the camera's " +
                     sizeText(camera_.width, camera_.height) + " (nearest pixel)");
    said = true;
  }
  return image;
}

ImageRgb8 Recording::colourOf(const Item& it) {
  ImageRgb8 rgb = readPng8(it.rgb);
  if (rgb.channels() == 1) {
    ImageRgb8 c(rgb.width(), rgb.height(), 3);
    for (int y = 0; y < rgb.height(); ++y)
      for (int x = 0; x < rgb.width(); ++x)
        for (int k = 0; k < 3; ++k) c.at(x, y, k) = rgb.at(x, y);
    rgb = std::move(c);
  }
  return toCameraSize(std::move(rgb), it.rgb, "colour", said_rgb_size_);
}

DepthImage Recording::depthOf(const Item& it) {
  // The exact float twin of an export when it lies beside the PNG, else the 16-bit PNG.
  fs::path pfm(it.depth);
  pfm.replace_extension(".pfm");
  DepthImage depth;
  if (fs::path(it.depth).extension() == ".pfm" || fs::is_regular_file(pfm)) {
    depth = readPfm(pfm.string());
  } else {
    const Image<std::uint16_t> raw = readPng16(it.depth);
    depth = DepthImage(raw.width(), raw.height(), 1, 0.f);
    for (std::size_t i = 0; i < raw.size(); ++i)
      depth.data()[i] = raw.data()[i] == 0 ? 0.f : static_cast<float>(raw.data()[i] / depth_scale_);
  }
  return toCameraSize(std::move(depth), it.depth, "depth", said_depth_size_);
}

Frame Recording::frame(int t) {
  const Item& it = items_.at(static_cast<std::size_t>(t));
  Frame f;
  f.camera = camera_;
  f.T_W_C = it.T_W_C;
  f.rgb = colourOf(it);
  f.depth = depthOf(it);
  f.instance = InstanceImage(camera_.width, camera_.height, 1, -1);
  return f;
}

Aabb Recording::pointBounds() {
  Aabb b;
  // Whole frames, colour included: a file that cannot be read stops the replay here, before any
  // output is written.
  for (int t = 0; t < size(); ++t) {
    const Frame f = frame(t);
    b.extend(f.T_W_C.translation());
    for (int y = 0; y < f.depth.height(); y += 4)
      for (int x = 0; x < f.depth.width(); x += 4) {
        const float z = f.depth.at(x, y);
        if (z > 0) b.extend(f.T_W_C * camera_.unproject(Vec2f(static_cast<float>(x), static_cast<float>(y)), z));
      }
  }
  return b;
}

FrameExporter::FrameExporter(std::string dir, const PinholeCamera& camera) : dir_(std::move(dir)), camera_(camera) {
  if (fs::exists(dir_) && !(fs::is_directory(dir_) && fs::is_empty(dir_))) {
    throw ConfigError("--export-frames: " + dir_ + " exists and is not an empty directory (nothing is overwritten)");
  }
  fs::create_directories(fs::path(dir_) / "rgb");
  fs::create_directories(fs::path(dir_) / "depth");
}

void FrameExporter::add(const Frame& f, int t, bool planning) {
  char name[32];
  std::snprintf(name, sizeof name, "%06d", t);
  const fs::path d(dir_);
  writePng8((d / "rgb" / (std::string(name) + ".png")).string(), f.rgb);
  writePng16((d / "depth" / (std::string(name) + ".png")).string(), depthToUnits(f.depth, 5000.0));
  writePfm((d / "depth" / (std::string(name) + ".pfm")).string(), f.depth);
  frames_.emplace_back(t, f.T_W_C);
  if (planning) planning_.push_back(t);
}

void FrameExporter::finish() {
  std::string rgb = "# color images\n# timestamp filename\n",
              depth = "# depth images (16 bit, 5000 per metre)\n# timestamp filename\n";
  std::string poses = "# timestamp r00 r01 r02 tx r10 r11 r12 ty r20 r21 r22 tz (exact camera-to-world matrices)\n";
  std::vector<StampedPose> gt;
  for (const auto& [t, T] : frames_) {
    char stamp[32], name[32];
    std::snprintf(stamp, sizeof stamp, "%.6f", t / 30.0);
    std::snprintf(name, sizeof name, "%06d.png", t);
    rgb += std::string(stamp) + " rgb/" + name + "\n";
    depth += std::string(stamp) + " depth/" + name + "\n";
    poses += stamp;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) poses += " " + fmtG(T.matrix()(r, c));
    poses += "\n";
    gt.push_back({std::stod(stamp), T});
  }
  const fs::path d(dir_);
  writeFileAtomically((d / "rgb.txt").string(), rgb);
  writeFileAtomically((d / "depth.txt").string(), depth);
  writeFileAtomically((d / "poses.txt").string(), poses);
  writeTumTrajectory((d / "groundtruth.txt").string(), gt);
  const nlohmann::json cam = {{"width", camera_.width},
                              {"height", camera_.height},
                              {"intrinsic_matrix", {camera_.fx, 0, 0, 0, camera_.fy, 0, camera_.cx, camera_.cy, 1}},
                              {"depth_scale", 5000}};
  writeFileAtomically((d / "camera.json").string(), cam.dump(2) + "\n");
  const nlohmann::json frames = {{"planning_frames", planning_},
                                 {"frames", frames_.size()},
                                 {"stamp_hz", 30},
                                 {"exact", "poses.txt holds the exact poses, depth/*.pfm the exact float depth"}};
  writeFileAtomically((d / "occamview_frames.json").string(), frames.dump(2) + "\n");
}

}  // namespace occamview
