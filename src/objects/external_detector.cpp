#include "occamview/objects/external_detector.h"

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "occamview/core/error.h"
#include "occamview/core/file_io.h"
#include "occamview/core/png_io.h"
#include "occamview/objects/detector_registry.h"

namespace occamview {

ExternalDetector::ExternalDetector(ExternalDetectorConfig config) : config_(std::move(config)) {
  if (config_.command.empty()) throw ConfigError("detector.command: empty");
  if (!(config_.timeout_s > 0)) throw ConfigError("detector.timeout_s: must be > 0");
  // A child that dies would otherwise kill us with SIGPIPE on the next request.
  std::signal(SIGPIPE, SIG_IGN);
  start();
}

ExternalDetector::~ExternalDetector() {
  stop();
  if (!temp_dir_.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(temp_dir_, ec);
  }
}

const std::string& ExternalDetector::imageDir() {
  if (config_.image_dir.empty()) {
    std::string tmpl = (std::filesystem::temp_directory_path() / "occamview-detector.XXXXXX").string();
    if (!mkdtemp(tmpl.data()))
      throw IoError("detector: cannot create a temporary directory " + tmpl + ": " + std::strerror(errno));
    temp_dir_ = config_.image_dir = tmpl;
  }
  std::error_code ec;
  std::filesystem::create_directories(config_.image_dir, ec);
  if (ec) throw IoError("detector: cannot create " + config_.image_dir + ": " + ec.message());
  return config_.image_dir;
}

void ExternalDetector::start() {
  int in[2], out[2];
  if (pipe(in) != 0 || pipe(out) != 0) throw IoError("detector.command: cannot create pipes");
  const pid_t pid = fork();
  if (pid < 0) throw IoError("detector.command: cannot fork");
  if (pid == 0) {
    // Its own process group, so that stop() reaches whatever the command starts (sh -c's children).
    setpgid(0, 0);
    dup2(in[0], 0);
    dup2(out[1], 1);
    close(in[0]);
    close(in[1]);
    close(out[0]);
    close(out[1]);
    execl("/bin/sh", "sh", "-c", config_.command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  setpgid(pid, pid);  // also here: whichever of parent and child runs first, the group exists
  close(in[0]);
  close(out[1]);
  pid_ = pid;
  to_child_ = in[1];
  from_child_ = out[0];
  buffer_.clear();
}

namespace {

std::string shorten(const std::string& s) { return s.size() > 200 ? s.substr(0, 200) + "…" : s; }

/// Reaps `pid` if it has exited, waiting up to `wait_s`. True once it is reaped.
bool reapWithin(pid_t pid, double wait_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  while (true) {
    int status = 0;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid || (r < 0 && errno == ECHILD)) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

/// Whether a process of group `pgid` is still running. Zombies count as gone: a child reparented
/// to an init that is slow to reap (or never does, in a bare container) cannot run any more.
bool groupAlive(pid_t pgid) {
  if (kill(-pgid, 0) != 0 && errno != EPERM) return false;  // the fast answer: nothing in the group
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(e.path() / "stat");
    std::string stat;
    if (!std::getline(in, stat)) continue;
    const auto paren = stat.rfind(')');
    if (paren == std::string::npos) continue;
    std::istringstream rest(stat.substr(paren + 2));
    char state = 0;
    long ppid = 0, pgrp = 0;
    if (rest >> state >> ppid >> pgrp && pgrp == pgid && state != 'Z' && state != 'X') return true;
  }
  return false;
}

}  // namespace

void ExternalDetector::stop() {
  // Closing stdin asks a well-behaved detector to finish; then SIGTERM to its whole process group,
  // a bounded wait, and SIGKILL for whatever is left. Nothing the command started outlives this.
  if (to_child_ >= 0) close(to_child_);
  if (from_child_ >= 0) close(from_child_);
  to_child_ = from_child_ = -1;
  if (pid_ <= 0) return;
  const pid_t pgid = pid_;
  bool reaped = reapWithin(pid_, kStopGraceS);
  if (groupAlive(pgid)) {
    kill(-pgid, SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(kStopTermS);
    while (std::chrono::steady_clock::now() < deadline) {
      reaped = reaped || reapWithin(pid_, 0);
      if (reaped && !groupAlive(pgid)) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (groupAlive(pgid)) {
      kill(-pgid, SIGKILL);
      // SIGKILL takes effect when each process is next scheduled: wait (bounded) until none runs.
      const auto kill_deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(kStopTermS);
      while (groupAlive(pgid) && std::chrono::steady_clock::now() < kill_deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    }
  }
  if (!reaped) waitpid(pid_, nullptr, 0);  // SIGKILL cannot be ignored
  pid_ = -1;
}

void ExternalDetector::warn(int frame_index, const std::string& what) {
  const std::string msg = "detector '" + config_.command + "' at frame " + std::to_string(frame_index) + ": " + what;
  std::cerr << "occamview: warning: " << msg << "\n";
  errors_.push_back(msg);
}

std::vector<std::string> ExternalDetector::takeErrors() {
  std::vector<std::string> e;
  e.swap(errors_);
  return e;
}

std::vector<Detection> ExternalDetector::detect(const Frame& frame, int frame_index) {
  auto fail = [&](const std::string& why) {
    const std::string msg = "detector '" + config_.command + "' at frame " + std::to_string(frame_index) + ": " + why +
                            " (no detections for this update)";
    std::cerr << "occamview: warning: " << msg << "\n";
    errors_.push_back(msg);
    stop();
    return std::vector<Detection>{};
  };
  if (pid_ < 0) start();
  char name[64];
  std::snprintf(name, sizeof name, "frame_%06d.png", frame_index);
  const std::string png = (std::filesystem::path(imageDir()) / name).string();
  writePng8(png, frame.rgb);
  // Depth for detectors that use it: 16-bit millimetres (0 where there is none).
  std::snprintf(name, sizeof name, "frame_%06d_depth.png", frame_index);
  const bool has_depth = frame.depth.width() > 0 && frame.depth.height() > 0;
  const std::string depth_png = (std::filesystem::path(imageDir()) / name).string();
  if (has_depth) writePng16(depth_png, depthToMillimetres(frame.depth));
  // Lines that arrived since the last update answer no pending request (a late reply, an extra
  // line): drop them now, or every later update would read the previous one's reply.
  for (char buf[4096];;) {
    pollfd pfd{from_child_, POLLIN, 0};
    if (poll(&pfd, 1, 0) <= 0 || !(pfd.revents & POLLIN)) break;
    const ssize_t n = read(from_child_, buf, sizeof buf);
    if (n <= 0) break;
    buffer_.append(buf, static_cast<std::size_t>(n));
  }
  for (std::size_t nl; (nl = buffer_.find('\n')) != std::string::npos; buffer_.erase(0, nl + 1)) {
    warn(frame_index, "discarded a stale reply line '" + shorten(buffer_.substr(0, nl)) + "'");
  }
  nlohmann::json pose = nlohmann::json::array();
  const Eigen::Matrix4f T = frame.T_W_C.matrix();
  for (int r = 0; r < 4; ++r) pose.push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
  const nlohmann::json req = {
      {"protocol", 2},
      {"frame", frame_index},
      {"image", png},
      {"width", frame.rgb.width()},
      {"height", frame.rgb.height()},
      {"queries", config_.queries},
      {"depth", has_depth ? nlohmann::json(depth_png) : nlohmann::json()},
      {"depth_scale", 1000},
      {"intrinsics", {{"fx", frame.camera.fx}, {"fy", frame.camera.fy}, {"cx", frame.camera.cx}, {"cy", frame.camera.cy}}},
      {"T_W_C", pose}};
  const std::string line = req.dump() + "\n";
  for (std::size_t off = 0; off < line.size();) {
    const ssize_t n = write(to_child_, line.data() + off, line.size() - off);
    if (n <= 0) return fail("the process does not take requests (exited?)");
    off += static_cast<std::size_t>(n);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(config_.timeout_s);
  std::string reply;
  while (true) {
    std::size_t nl;
    while ((nl = buffer_.find('\n')) == std::string::npos) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
      if (left <= 0) return fail("no reply within " + std::to_string(config_.timeout_s) + " s");
      pollfd pfd{from_child_, POLLIN, 0};
      const int r = poll(&pfd, 1, static_cast<int>(left));
      if (r == 0) continue;
      if (r < 0) return fail("poll failed");
      char buf[4096];
      const ssize_t n = read(from_child_, buf, sizeof buf);
      if (n <= 0) return fail("the process exited without a reply");
      buffer_.append(buf, static_cast<std::size_t>(n));
    }
    reply = buffer_.substr(0, nl);
    buffer_.erase(0, nl + 1);
    // A reply that names its frame must name this one; one without (the older protocol) is taken
    // as the answer, which is unambiguous now that stale lines are gone.
    const auto j = nlohmann::json::parse(reply, nullptr, false);
    if (!j.is_discarded() && j.is_object() && j.contains("frame") &&
        !(j["frame"].is_number_integer() && j["frame"].get<std::int64_t>() == frame_index)) {
      warn(frame_index, "discarded a reply for frame " + j["frame"].dump() + " (stale)");
      continue;
    }
    break;
  }
  try {
    std::vector<std::string> dropped;
    auto out = parseDetectorReply(reply, config_.score_threshold, &dropped, frame.rgb.width(), frame.rgb.height());
    for (const auto& d : dropped) warn(frame_index, d);
    return out;
  } catch (const FormatError& e) {
    warn(frame_index, "malformed reply '" + shorten(reply) + "': " + e.what() + " (no detections for this update)");
    return {};
  }
}

namespace {

// A reply's "mask": {"png": PATH, "id": k} or {"rle": [runs]}, as a width × height 0/1 image.
std::vector<std::uint8_t> parseMask(const nlohmann::json& m, int width, int height) {
  if (width <= 0 || height <= 0) throw FormatError("mask: this request has no frame size");
  const auto n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  std::vector<std::uint8_t> mask(n, 0);
  if (!m.is_object()) throw FormatError("mask is not an object with \"png\" or \"rle\"");
  if (m.contains("rle")) {
    const auto& runs = m["rle"];
    if (!runs.is_array()) throw FormatError("mask.rle is not an array of run lengths");
    std::size_t at = 0;
    bool inside = false;
    for (const auto& r : runs) {
      if (!r.is_number_integer() || r.get<std::int64_t>() < 0) throw FormatError("mask.rle: run " + r.dump() + " is not a count");
      const auto len = static_cast<std::size_t>(r.get<std::int64_t>());
      if (len > n - at) throw FormatError("mask.rle: the runs cover more than the " + std::to_string(n) + " pixels of the frame");
      if (inside) std::fill_n(mask.begin() + static_cast<std::ptrdiff_t>(at), len, std::uint8_t{1});
      at += len;
      inside = !inside;
    }
    if (at != n) throw FormatError("mask.rle: the runs cover " + std::to_string(at) + " of the " + std::to_string(n) + " pixels");
    return mask;
  }
  if (!m.contains("png") || !m["png"].is_string()) throw FormatError("mask has neither \"png\" nor \"rle\"");
  const std::string path = m["png"].get<std::string>();
  try {
    requireRegularFile(path, "mask PNG");  // never a FIFO or a device the reply names
  } catch (const Error& e) {
    throw FormatError(std::string("mask: ") + e.what());
  }
  const std::int64_t id = m.value("id", std::int64_t{1});
  Image<std::uint16_t> ids;
  try {
    ids = readPng16(path);
  } catch (const Error&) {
    Image<std::uint8_t> ids8;
    try {
      ids8 = readPng8(path);  // an 8-bit id image
    } catch (const Error& e) {
      throw FormatError(std::string("mask: ") + e.what());  // the reply's fault, not the run's
    }
    if (ids8.channels() != 1)
      throw FormatError("mask " + path + " has " + std::to_string(ids8.channels()) + " channels, expected 1 (instance ids)");
    ids = Image<std::uint16_t>(ids8.width(), ids8.height(), 1, 0);
    for (int y = 0; y < ids8.height(); ++y)
      for (int x = 0; x < ids8.width(); ++x) ids.at(x, y) = ids8.at(x, y, 0);
  }
  if (ids.width() != width || ids.height() != height) {
    throw FormatError("mask " + path + " is " + std::to_string(ids.width()) + "x" + std::to_string(ids.height()) +
                      ", the frame " + std::to_string(width) + "x" + std::to_string(height));
  }
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      mask[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)] = ids.at(x, y, 0) == id;
  return mask;
}

}  // namespace

std::vector<Detection> parseDetectorReply(const std::string& line, double score_threshold, std::vector<std::string>* dropped,
                                          int width, int height) {
  std::vector<Detection> out;
  try {
    const auto j = nlohmann::json::parse(line);
    for (const auto& d : j.at("detections")) {
      Detection det;
      if (d.contains("mask")) {
        det.mask = parseMask(d["mask"], width, height);
        det.mask_width = width;
        det.mask_height = height;
      }
      if (d.contains("box") || det.mask.empty()) {
        const auto& b = d.at("box");
        if (!b.is_array() || b.size() != 4) throw FormatError("box is not [x0, y0, x1, y1]");
        double v[4];
        for (std::size_t k = 0; k < 4; ++k) {
          v[k] = b[k].get<double>();
          if (!(std::abs(v[k]) < 1e9)) throw FormatError("box coordinate " + b[k].dump() + " is not a pixel position");
        }
        det.x0 = static_cast<float>(v[0]);
        det.y0 = static_cast<float>(v[1]);
        det.x1 = static_cast<float>(v[2]);
        det.y1 = static_cast<float>(v[3]);
      } else {  // the mask's bounds
        int x0 = width, y0 = height, x1 = -1, y1 = -1;
        for (int y = 0; y < height; ++y)
          for (int x = 0; x < width; ++x)
            if (det.mask[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)]) {
              x0 = std::min(x0, x);
              x1 = std::max(x1, x);
              y0 = std::min(y0, y);
              y1 = std::max(y1, y);
            }
        if (x1 < 0) throw FormatError("empty mask");
        det.x0 = static_cast<float>(x0);
        det.y0 = static_cast<float>(y0);
        det.x1 = static_cast<float>(x1 + 1);
        det.y1 = static_cast<float>(y1 + 1);
      }
      det.label = d.at("label").get<std::string>();
      const double score = d.at("score").get<double>();
      if (!(det.x1 > det.x0 && det.y1 > det.y0)) throw FormatError("empty box");
      // A score is a confidence in [0, 1]: it becomes the object's weight w_j (eq. 9), so 7 would
      // count seven times and 1e308 swamp every other object. Such a detection is dropped.
      if (!(score >= 0.0 && score <= 1.0)) {
        if (dropped)
          dropped->push_back("detection '" + det.label + "' with score " + d.at("score").dump() + " (not in [0, 1]) dropped");
        continue;
      }
      det.score = static_cast<float>(score);
      if (det.score >= score_threshold) out.push_back(std::move(det));
    }
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(e.what());
  }
  return out;
}

}  // namespace occamview

namespace occamview {

std::unique_ptr<Detector> makeExternalDetector(const DetectorSetup& setup);
void checkExternalSetup(const DetectorSetup& setup);
void checkExternalSetup(const DetectorSetup& setup) {
  if (setup.command.empty()) throw ConfigError("detector.command: required for detector.type external");
  if (!(setup.timeout_s > 0)) throw ConfigError("detector.timeout_s: " + std::to_string(setup.timeout_s) + " is not > 0");
}
std::unique_ptr<Detector> makeExternalDetector(const DetectorSetup& setup) {
  checkExternalSetup(setup);
  ExternalDetectorConfig ec;
  ec.command = setup.command;
  ec.timeout_s = setup.timeout_s;
  ec.queries = setup.queries;
  ec.score_threshold = setup.score_threshold;
  ec.image_dir = setup.image_dir;
  return std::make_unique<ExternalDetector>(ec);
}

}  // namespace occamview
