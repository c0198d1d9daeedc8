#include "occamview/objects/external_detector.h"
#include "occamview/objects/detector_registry.h"

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "occamview/core/error.h"
#include "occamview/core/png_io.h"

namespace occamview {

ExternalDetector::ExternalDetector(ExternalDetectorConfig config) : config_(std::move(config)) {
  if (config_.command.empty()) throw ConfigError("detector.command: empty");
  if (!(config_.timeout_s > 0)) throw ConfigError("detector.timeout_s: must be > 0");
  if (config_.image_dir.empty()) config_.image_dir = (std::filesystem::temp_directory_path() / "occamview-detector").string();
  std::filesystem::create_directories(config_.image_dir);
  // A child that dies would otherwise kill us with SIGPIPE on the next request.
  std::signal(SIGPIPE, SIG_IGN);
  start();
}

ExternalDetector::~ExternalDetector() { stop(); }

void ExternalDetector::start() {
  int in[2], out[2];
  if (pipe(in) != 0 || pipe(out) != 0) throw IoError("detector.command: cannot create pipes");
  const pid_t pid = fork();
  if (pid < 0) throw IoError("detector.command: cannot fork");
  if (pid == 0) {
    dup2(in[0], 0);
    dup2(out[1], 1);
    close(in[0]);
    close(in[1]);
    close(out[0]);
    close(out[1]);
    execl("/bin/sh", "sh", "-c", config_.command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  close(in[0]);
  close(out[1]);
  pid_ = pid;
  to_child_ = in[1];
  from_child_ = out[0];
  buffer_.clear();
}

void ExternalDetector::stop() {
  if (to_child_ >= 0) close(to_child_);
  if (from_child_ >= 0) close(from_child_);
  to_child_ = from_child_ = -1;
  if (pid_ > 0) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, &status, 0);
    }
  }
  pid_ = -1;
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
  const std::string png = (std::filesystem::path(config_.image_dir) / name).string();
  writePng8(png, frame.rgb);
  const nlohmann::json req = {{"frame", frame_index}, {"image", png}, {"width", frame.rgb.width()},
                              {"height", frame.rgb.height()}, {"queries", config_.queries}};
  const std::string line = req.dump() + "\n";
  for (std::size_t off = 0; off < line.size();) {
    const ssize_t n = write(to_child_, line.data() + off, line.size() - off);
    if (n <= 0) return fail("the process does not take requests (exited?)");
    off += static_cast<std::size_t>(n);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(config_.timeout_s);
  std::size_t nl;
  while ((nl = buffer_.find('\n')) == std::string::npos) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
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
  const std::string reply = buffer_.substr(0, nl);
  buffer_.erase(0, nl + 1);
  std::vector<Detection> out;
  try {
    const auto j = nlohmann::json::parse(reply);
    for (const auto& d : j.at("detections")) {
      const auto& b = d.at("box");
      if (!b.is_array() || b.size() != 4) throw std::runtime_error("box is not [x0, y0, x1, y1]");
      Detection det;
      det.x0 = b[0].get<float>();
      det.y0 = b[1].get<float>();
      det.x1 = b[2].get<float>();
      det.y1 = b[3].get<float>();
      det.label = d.at("label").get<std::string>();
      det.score = d.at("score").get<float>();
      if (!(det.x1 > det.x0 && det.y1 > det.y0)) throw std::runtime_error("empty box");
      if (det.score >= config_.score_threshold) out.push_back(det);
    }
  } catch (const std::exception& e) {
    const std::string shown = reply.size() > 200 ? reply.substr(0, 200) + "…" : reply;
    std::cerr << "occamview: warning: detector at frame " << frame_index << ": malformed reply '" << shown << "': " << e.what()
              << " (no detections for this update)\n";
    errors_.push_back("malformed reply at frame " + std::to_string(frame_index) + ": " + e.what());
    return {};
  }
  return out;
}

}  // namespace occamview

namespace occamview {

std::unique_ptr<Detector> makeExternalDetector(const DetectorSetup& setup);
std::unique_ptr<Detector> makeExternalDetector(const DetectorSetup& setup) {
  if (setup.command.empty()) throw ConfigError("detector.command: required for detector.type external");
  ExternalDetectorConfig ec;
  ec.command = setup.command;
  ec.timeout_s = setup.timeout_s;
  ec.queries = setup.queries;
  ec.score_threshold = setup.score_threshold;
  ec.image_dir = setup.image_dir;
  return std::make_unique<ExternalDetector>(ec);
}

}  // namespace occamview
