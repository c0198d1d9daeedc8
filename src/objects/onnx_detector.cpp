#include "occamview/objects/onnx_detector.h"
#include "occamview/objects/detector_registry.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "occamview/core/error.h"

#ifdef OCCAMVIEW_HAVE_OPENCV_DNN
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>
#endif

namespace occamview {

const std::vector<std::string>& cocoClassNames() {
  static const std::vector<std::string> names = {
      "person", "bicycle", "car", "motorcycle", "airplane", "bus", "train", "truck", "boat", "traffic light",
      "fire hydrant", "stop sign", "parking meter", "bench", "bird", "cat", "dog", "horse", "sheep", "cow",
      "elephant", "bear", "zebra", "giraffe", "backpack", "umbrella", "handbag", "tie", "suitcase", "frisbee",
      "skis", "snowboard", "sports ball", "kite", "baseball bat", "baseball glove", "skateboard", "surfboard",
      "tennis racket", "bottle", "wine glass", "cup", "fork", "knife", "spoon", "bowl", "banana", "apple",
      "sandwich", "orange", "broccoli", "carrot", "hot dog", "pizza", "donut", "cake", "chair", "couch",
      "potted plant", "bed", "dining table", "toilet", "tv", "laptop", "mouse", "remote", "keyboard", "cell phone",
      "microwave", "oven", "toaster", "sink", "refrigerator", "book", "clock", "vase", "scissors", "teddy bear",
      "hair drier", "toothbrush"};
  return names;
}

const std::vector<std::string>& defaultIndoorQueries() {
  static const std::vector<std::string> q = {
      "bench", "backpack", "umbrella", "handbag", "suitcase", "bottle", "wine glass", "cup", "bowl", "chair",
      "couch", "potted plant", "bed", "dining table", "toilet", "tv", "laptop", "mouse", "remote", "keyboard",
      "cell phone", "microwave", "oven", "toaster", "sink", "refrigerator", "book", "clock", "vase", "scissors",
      "teddy bear", "hair drier", "toothbrush"};
  return q;
}

std::vector<std::string> cocoClassesForQuery(const std::string& query) {
  std::string q = query;
  std::transform(q.begin(), q.end(), q.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const auto& n : cocoClassNames())
    if (n == q) return {n};
  static const std::map<std::string, std::vector<std::string>> synonyms = {
      {"sofa", {"couch"}}, {"armchair", {"chair", "couch"}}, {"table", {"dining table"}}, {"desk", {"dining table"}},
      {"plant", {"potted plant"}}, {"television", {"tv"}}, {"monitor", {"tv"}}, {"fridge", {"refrigerator"}},
      {"washbasin", {"sink"}}, {"stool", {"chair"}}, {"lamp", {}}, {"computer", {"laptop", "keyboard", "mouse"}}};
  const auto it = synonyms.find(q);
  return it == synonyms.end() ? std::vector<std::string>{} : it->second;
}

#ifdef OCCAMVIEW_HAVE_OPENCV_DNN
struct OnnxDetector::Impl {
  cv::dnn::Net net;
};
bool OnnxDetector::available() { return true; }
#else
struct OnnxDetector::Impl {};
bool OnnxDetector::available() { return false; }
#endif

OnnxDetector::OnnxDetector(OnnxDetectorConfig config) : impl_(std::make_unique<Impl>()), config_(std::move(config)) {
  if (!available()) throw ConfigError("detector.type yolox: this build has no OpenCV DNN (install libopencv-dnn-dev and rebuild)");
  if (!std::filesystem::exists(config_.model_path)) {
    throw NotFoundError("detector.model: " + config_.model_path +
                        " does not exist (YOLOX-Nano ONNX, see ../shared/models/README.md or the YOLOX releases)");
  }
  const auto& names = cocoClassNames();
  wanted_.assign(names.size(), 0);
  const auto& queries = config_.queries.empty() ? defaultIndoorQueries() : config_.queries;
  for (const auto& q : queries) {
    const auto classes = cocoClassesForQuery(q);
    if (classes.empty() && q != "lamp") throw ConfigError("detector.queries: '" + q + "' names no COCO class the model knows");
    for (const auto& c : classes) wanted_[static_cast<std::size_t>(std::find(names.begin(), names.end(), c) - names.begin())] = 1;
  }
#ifdef OCCAMVIEW_HAVE_OPENCV_DNN
  try {
    impl_->net = cv::dnn::readNetFromONNX(config_.model_path);
  } catch (const cv::Exception& e) {
    throw FormatError("detector.model: " + config_.model_path + " is not an ONNX model OpenCV can read: " + e.what());
  }
  if (impl_->net.empty()) throw FormatError("detector.model: " + config_.model_path + " loaded as an empty network");
  impl_->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  impl_->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  // What the decoder needs, checked now (one pass on a grey image) rather than at the first
  // detection after the whole setup: an input "images" of 3×S×S and an output [1, rows, 85] with one
  // row per anchor point of the strides 8, 16, 32 (80 COCO classes + box + objectness).
  const int S = config_.input_size;
  if (S <= 0 || S % 32 != 0) throw ConfigError("yolox: input_size " + std::to_string(S) + " is not a positive multiple of 32");
  int rows_needed = 0;
  for (int stride : {8, 16, 32}) rows_needed += (S / stride) * (S / stride);
  const int cols_needed = 5 + static_cast<int>(names.size());
  cv::Mat pred;
  try {
    const cv::Mat grey(S, S, CV_8UC3, cv::Scalar(114, 114, 114));
    impl_->net.setInput(cv::dnn::blobFromImage(grey, 1.0, cv::Size(S, S), cv::Scalar(), false, false, CV_32F), "images");
    pred = impl_->net.forward();
  } catch (const cv::Exception& e) {
    throw FormatError("detector.model: " + config_.model_path + ": a 3x" + std::to_string(S) + "x" + std::to_string(S) +
                      " input 'images' does not run through it (is it YOLOX?): " + e.what());
  }
  std::string shape;
  for (int d = 0; d < pred.dims; ++d) shape += (d ? "x" : "") + std::to_string(pred.size[d]);
  if (pred.dims != 3 || pred.size[0] != 1 || pred.size[1] != rows_needed || pred.size[2] != cols_needed) {
    throw FormatError("detector.model: " + config_.model_path + ": output is " + shape + ", the YOLOX decoder needs 1x" +
                      std::to_string(rows_needed) + "x" + std::to_string(cols_needed) + " at input size " + std::to_string(S));
  }
#endif
}

OnnxDetector::~OnnxDetector() = default;

std::vector<Detection> OnnxDetector::detect(const Frame& frame, int) {
  std::vector<Detection> out;
#ifdef OCCAMVIEW_HAVE_OPENCV_DNN
  const int w = frame.rgb.width(), h = frame.rgb.height(), S = config_.input_size;
  if (frame.rgb.channels() != 3) throw ConfigError("yolox: the frame is not RGB");
  // RGB → BGR, letterbox: resize by r at the top-left, pad with 114.
  cv::Mat rgb(h, w, CV_8UC3, const_cast<std::uint8_t*>(frame.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  const double r = std::min(static_cast<double>(S) / h, static_cast<double>(S) / w);
  cv::Mat resized;
  cv::resize(bgr, resized, cv::Size(static_cast<int>(std::lround(w * r)), static_cast<int>(std::lround(h * r))), 0, 0,
             cv::INTER_LINEAR);
  cv::Mat padded(S, S, CV_8UC3, cv::Scalar(114, 114, 114));
  resized.copyTo(padded(cv::Rect(0, 0, resized.cols, resized.rows)));
  const cv::Mat blob = cv::dnn::blobFromImage(padded, 1.0, cv::Size(S, S), cv::Scalar(), false, false, CV_32F);
  impl_->net.setInput(blob, "images");
  cv::Mat pred = impl_->net.forward();  // [1, rows, 85]
  const int rows = pred.size[1], cols = pred.size[2];
  const float* p = pred.ptr<float>();
  const int nclass = cols - 5;
  std::vector<std::vector<cv::Rect2d>> boxes(static_cast<std::size_t>(nclass));
  std::vector<std::vector<float>> scores(static_cast<std::size_t>(nclass));
  int row = 0;
  for (int stride : {8, 16, 32}) {
    const int g = S / stride;
    for (int gy = 0; gy < g; ++gy) {
      for (int gx = 0; gx < g; ++gx, ++row) {
        if (row >= rows) break;
        const float* q = p + static_cast<std::size_t>(row) * cols;
        int best = 0;
        for (int c = 1; c < nclass; ++c)
          if (q[5 + c] > q[5 + best]) best = c;
        const float score = q[4] * q[5 + best];
        if (score < config_.score_threshold || !wanted_[static_cast<std::size_t>(best)]) continue;
        const double cx = (q[0] + gx) * stride, cy = (q[1] + gy) * stride;
        const double bw = std::exp(q[2]) * stride, bh = std::exp(q[3]) * stride;
        boxes[static_cast<std::size_t>(best)].emplace_back((cx - bw / 2) / r, (cy - bh / 2) / r, bw / r, bh / r);
        scores[static_cast<std::size_t>(best)].push_back(score);
      }
    }
  }
  for (int c = 0; c < nclass; ++c) {
    const auto& b = boxes[static_cast<std::size_t>(c)];
    if (b.empty()) continue;
    std::vector<int> keep;
    cv::dnn::NMSBoxes(b, scores[static_cast<std::size_t>(c)], static_cast<float>(config_.score_threshold),
                      static_cast<float>(config_.nms_iou), keep);
    std::sort(keep.begin(), keep.end());
    for (int k : keep) {
      const cv::Rect2d& rc = b[static_cast<std::size_t>(k)];
      Detection d;
      d.x0 = static_cast<float>(std::clamp(rc.x, 0.0, static_cast<double>(w)));
      d.y0 = static_cast<float>(std::clamp(rc.y, 0.0, static_cast<double>(h)));
      d.x1 = static_cast<float>(std::clamp(rc.x + rc.width, 0.0, static_cast<double>(w)));
      d.y1 = static_cast<float>(std::clamp(rc.y + rc.height, 0.0, static_cast<double>(h)));
      d.label = cocoClassNames()[static_cast<std::size_t>(c)];
      d.score = scores[static_cast<std::size_t>(c)][static_cast<std::size_t>(k)];
      if (d.x1 > d.x0 && d.y1 > d.y0) out.push_back(d);
    }
  }
#else
  (void)frame;
#endif
  return out;
}

}  // namespace occamview

namespace occamview {

std::unique_ptr<Detector> makeYoloxDetector(const DetectorSetup& setup);
std::unique_ptr<Detector> makeYoloxDetector(const DetectorSetup& setup) {
  if (setup.model_path.empty()) {
    throw ConfigError("detector.model: required for detector.type yolox (the path of the ONNX model)");
  }
  OnnxDetectorConfig oc;
  oc.model_path = setup.model_path;
  oc.score_threshold = setup.score_threshold;
  oc.queries = setup.queries;
  return std::make_unique<OnnxDetector>(oc);
}

}  // namespace occamview
