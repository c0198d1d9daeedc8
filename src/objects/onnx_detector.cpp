#include "occamview/objects/onnx_detector.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <sstream>
#include <utility>

#include "occamview/core/error.h"
#include "occamview/objects/detector_registry.h"

#ifdef OCCAMVIEW_HAVE_OPENCV_DNN
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>
#endif

namespace occamview {

const std::vector<std::string>& cocoClassNames() {
  static const std::vector<std::string> names = {
      "person",         "bicycle",    "car",           "motorcycle",    "airplane",     "bus",           "train",
      "truck",          "boat",       "traffic light", "fire hydrant",  "stop sign",    "parking meter", "bench",
      "bird",           "cat",        "dog",           "horse",         "sheep",        "cow",           "elephant",
      "bear",           "zebra",      "giraffe",       "backpack",      "umbrella",     "handbag",       "tie",
      "suitcase",       "frisbee",    "skis",          "snowboard",     "sports ball",  "kite",          "baseball bat",
      "baseball glove", "skateboard", "surfboard",     "tennis racket", "bottle",       "wine glass",    "cup",
      "fork",           "knife",      "spoon",         "bowl",          "banana",       "apple",         "sandwich",
      "orange",         "broccoli",   "carrot",        "hot dog",       "pizza",        "donut",         "cake",
      "chair",          "couch",      "potted plant",  "bed",           "dining table", "toilet",        "tv",
      "laptop",         "mouse",      "remote",        "keyboard",      "cell phone",   "microwave",     "oven",
      "toaster",        "sink",       "refrigerator",  "book",          "clock",        "vase",          "scissors",
      "teddy bear",     "hair drier", "toothbrush"};
  return names;
}

const std::vector<std::string>& defaultIndoorQueries() {
  static const std::vector<std::string> q = {
      "bench",  "backpack", "umbrella",     "handbag",    "suitcase",     "bottle",    "wine glass", "cup",          "bowl",
      "chair",  "couch",    "potted plant", "bed",        "dining table", "toilet",    "tv",         "laptop",       "mouse",
      "remote", "keyboard", "cell phone",   "microwave",  "oven",         "toaster",   "sink",       "refrigerator", "book",
      "clock",  "vase",     "scissors",     "teddy bear", "hair drier",   "toothbrush"};
  return q;
}

std::vector<std::string> cocoClassesForQuery(const std::string& query) {
  std::string q = query;
  std::transform(q.begin(), q.end(), q.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const auto& n : cocoClassNames())
    if (n == q) return {n};
  static const std::map<std::string, std::vector<std::string>> synonyms = {{"sofa", {"couch"}},
                                                                           {"armchair", {"chair", "couch"}},
                                                                           {"table", {"dining table"}},
                                                                           {"desk", {"dining table"}},
                                                                           {"plant", {"potted plant"}},
                                                                           {"television", {"tv"}},
                                                                           {"monitor", {"tv"}},
                                                                           {"fridge", {"refrigerator"}},
                                                                           {"washbasin", {"sink"}},
                                                                           {"stool", {"chair"}},
                                                                           {"lamp", {}},
                                                                           {"computer", {"laptop", "keyboard", "mouse"}}};
  const auto it = synonyms.find(q);
  return it == synonyms.end() ? std::vector<std::string>{} : it->second;
}

std::string toString(OnnxFamily family) { return family == OnnxFamily::kYolox ? "yolox" : "yolov8"; }

namespace {

// Protobuf wire format, as far as the top level of an ONNX ModelProto needs it.
bool readVarint(const std::string& b, std::size_t& i, std::uint64_t& v) {
  v = 0;
  for (int shift = 0; shift < 64 && i < b.size(); shift += 7) {
    const auto byte = static_cast<unsigned char>(b[i++]);
    v |= static_cast<std::uint64_t>(byte & 0x7f) << shift;
    if (!(byte & 0x80)) return true;
  }
  return false;
}

// The length-delimited fields of one message: (field number, bytes).
std::vector<std::pair<std::uint64_t, std::string>> lengthFields(const std::string& b) {
  std::vector<std::pair<std::uint64_t, std::string>> out;
  std::size_t i = 0;
  while (i < b.size()) {
    std::uint64_t key = 0, v = 0;
    if (!readVarint(b, i, key)) break;
    const auto wire = key & 7;
    if (wire == 0) {
      if (!readVarint(b, i, v)) break;
    } else if (wire == 1) {
      i += 8;
    } else if (wire == 5) {
      i += 4;
    } else if (wire == 2) {
      if (!readVarint(b, i, v) || v > b.size() - i) break;
      out.emplace_back(key >> 3, b.substr(i, static_cast<std::size_t>(v)));
      i += static_cast<std::size_t>(v);
    } else {
      break;  // groups are not used by ONNX
    }
  }
  return out;
}

}  // namespace

std::string onnxModelLicence(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // ModelProto field 14: metadata_props, StringStringEntryProto {1: key, 2: value}.
  for (const auto& [field, msg] : lengthFields(bytes)) {
    if (field != 14) continue;
    std::string key, value;
    for (const auto& [f, text] : lengthFields(msg)) {
      if (f == 1) key = text;
      if (f == 2) value = text;
    }
    std::string k = key;
    std::transform(k.begin(), k.end(), k.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (k == "license" || k == "licence") return value;
  }
  return "";
}

bool cocoNameable(const std::string& class_name) {
  const auto& indoor = defaultIndoorQueries();
  for (const auto& c : cocoClassesForQuery(class_name))
    if (std::find(indoor.begin(), indoor.end(), c) != indoor.end()) return true;
  return false;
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

namespace {

// Anchor points of strides 8, 16, 32 on an S×S input: the rows of both families' heads.
int anchorCount(int S) {
  int n = 0;
  for (int stride : {8, 16, 32}) n += (S / stride) * (S / stride);
  return n;
}

#ifdef OCCAMVIEW_HAVE_OPENCV_DNN
std::string shapeText(const cv::Mat& m) {
  std::string shape;
  for (int d = 0; d < m.dims; ++d) shape += (d ? "x" : "") + std::to_string(m.size[d]);
  return shape;
}

// The frame's RGB image letterboxed into S×S (area-filtered resize, pad 114): at the top-left
// (YOLOX) or centred (YOLOv8). Returns the scale r and the pad offsets.
struct Letterbox {
  cv::Mat image;  // S×S, 8-bit, 3 channels, RGB
  double r = 1;
  int pad_x = 0, pad_y = 0;
};
Letterbox letterbox(const Frame& frame, int S, bool centred) {
  const int w = frame.rgb.width(), h = frame.rgb.height();
  const cv::Mat rgb(h, w, CV_8UC3, const_cast<std::uint8_t*>(frame.rgb.data()));
  Letterbox lb;
  lb.r = std::min(static_cast<double>(S) / h, static_cast<double>(S) / w);
  const int nw = std::clamp(static_cast<int>(std::lround(w * lb.r)), 1, S);
  const int nh = std::clamp(static_cast<int>(std::lround(h * lb.r)), 1, S);
  cv::Mat resized;
  cv::resize(rgb, resized, cv::Size(nw, nh), 0, 0, cv::INTER_AREA);
  if (centred) {
    lb.pad_x = (S - nw) / 2;
    lb.pad_y = (S - nh) / 2;
  }
  lb.image = cv::Mat(S, S, CV_8UC3, cv::Scalar(114, 114, 114));
  resized.copyTo(lb.image(cv::Rect(lb.pad_x, lb.pad_y, nw, nh)));
  return lb;
}
#endif

}  // namespace

OnnxDetector::OnnxDetector(OnnxDetectorConfig config) : impl_(std::make_unique<Impl>()), config_(std::move(config)) {
  const std::string fam = toString(config_.family);
  if (!available())
    throw ConfigError("detector.type " + fam + ": this build has no OpenCV DNN (install libopencv-dnn-dev and rebuild)");
  if (!std::filesystem::exists(config_.model_path)) {
    throw NotFoundError("detector.model: " + config_.model_path + " does not exist (" +
                        (config_.family == OnnxFamily::kYolox ? "YOLOX-Nano ONNX, see the YOLOX releases"
                                                              : "YOLOv8n ONNX for OpenCV 4.6, see docs/detectors.md") +
                        ")");
  }
  if (config_.input_size == 0) config_.input_size = config_.family == OnnxFamily::kYolox ? 416 : 640;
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
  // detection after the whole setup.
  const int S = config_.input_size;
  if (S <= 0 || S % 32 != 0) throw ConfigError(fam + ": input_size " + std::to_string(S) + " is not a positive multiple of 32");
  const int rows = anchorCount(S), ncls = static_cast<int>(names.size());
  const std::vector<std::string> outs = impl_->net.getUnconnectedOutLayersNames();
  std::string out_names;
  for (const auto& o : outs) out_names += (out_names.empty() ? "" : ", ") + o;
  const cv::Mat grey(S, S, CV_8UC3, cv::Scalar(114, 114, 114));
  if (config_.family == OnnxFamily::kYolox) {
    // An input "images" of 3×S×S and an output [1, rows, 85] (80 COCO classes + box + objectness).
    cv::Mat pred;
    try {
      impl_->net.setInput(cv::dnn::blobFromImage(grey, 1.0, cv::Size(S, S), cv::Scalar(), false, false, CV_32F), "images");
      pred = impl_->net.forward();
    } catch (const cv::Exception& e) {
      throw FormatError("detector.model: " + config_.model_path + ": a 3x" + std::to_string(S) + "x" + std::to_string(S) +
                        " input 'images' does not run through it (is it YOLOX?): " + e.what());
    }
    if (pred.dims != 3 || pred.size[0] != 1 || pred.size[1] != rows || pred.size[2] != 5 + ncls) {
      throw FormatError("detector.model: " + config_.model_path + ": output is " + shapeText(pred) +
                        ", the YOLOX decoder needs 1x" + std::to_string(rows) + "x" + std::to_string(5 + ncls) +
                        " at input size " + std::to_string(S) +
                        (outs.size() == 2 ? " (two outputs: a YOLOv8 graph? detector.type yolov8)" : ""));
    }
  } else {
    // Outputs "dist" [1, 4, A] and "scores" [1, 80, A], A = the anchor points of S.
    if (std::find(outs.begin(), outs.end(), "dist") == outs.end() ||
        std::find(outs.begin(), outs.end(), "scores") == outs.end()) {
      throw FormatError(
          "detector.model: " + config_.model_path + ": outputs are " + out_names +
          "; the YOLOv8 decoder needs 'dist' and 'scores' (a graph cut before the anchor decode, docs/detectors.md)");
    }
    std::vector<cv::Mat> pred;
    try {
      impl_->net.setInput(cv::dnn::blobFromImage(grey, 1.0 / 255.0, cv::Size(S, S), cv::Scalar(), false, false, CV_32F),
                          "images");
      impl_->net.forward(pred, std::vector<std::string>{"dist", "scores"});
    } catch (const cv::Exception& e) {
      throw FormatError("detector.model: " + config_.model_path + ": a 3x" + std::to_string(S) + "x" + std::to_string(S) +
                        " input 'images' does not run through it (is it YOLOv8 at this size?): " + e.what());
    }
    auto is = [](const cv::Mat& m, int a, int b) { return m.dims == 3 && m.size[0] == 1 && m.size[1] == a && m.size[2] == b; };
    if (pred.size() != 2 || !is(pred[0], 4, rows) || !is(pred[1], ncls, rows)) {
      throw FormatError("detector.model: " + config_.model_path + ": outputs are dist " +
                        (pred.empty() ? "?" : shapeText(pred[0])) + ", scores " + (pred.size() < 2 ? "?" : shapeText(pred[1])) +
                        "; the YOLOv8 decoder needs 1x4x" + std::to_string(rows) + " and 1x" + std::to_string(ncls) + "x" +
                        std::to_string(rows) + " at input size " + std::to_string(S));
    }
  }
#endif
}

OnnxDetector::~OnnxDetector() = default;

std::vector<Detection> OnnxDetector::detect(const Frame& frame, int frame_index) {
  if (frame.rgb.channels() != 3) throw ConfigError(toString(config_.family) + ": the frame is not RGB");
  invalid_scores_ = 0;
  std::vector<Detection> out = config_.family == OnnxFamily::kYolox ? decodeYolox(frame) : decodeYolov8(frame);
  reportInvalidScores(frame_index);
  return out;
}

bool OnnxDetector::validScore(float score) {
  if (score >= 0.f && score <= 1.f) return true;
  if (invalid_scores_++ == 0) worst_score_ = score;
  return false;
}

void OnnxDetector::reportInvalidScores(int frame_index) {
  if (invalid_scores_ == 0) return;
  std::ostringstream s;
  s << toString(config_.family) << " model " << config_.model_path << " at frame " << frame_index << ": " << invalid_scores_
    << " scores outside [0, 1] (e.g. " << worst_score_
    << "): its outputs are not probabilities (a graph without its sigmoid?); those detections were dropped";
  if (errors_.empty()) std::cerr << "occamview: warning: " << s.str() << "\n";
  errors_.push_back(s.str());
}

std::vector<std::string> OnnxDetector::takeErrors() { return std::exchange(errors_, {}); }

namespace {
#ifdef OCCAMVIEW_HAVE_OPENCV_DNN
// Class-wise NMS over boxes in network-input pixels; boxes are mapped back to the frame
// ((x − pad) / r) and clipped to it. Output in class order, then NMS order sorted by index.
std::vector<Detection> classwiseNms(const std::vector<std::vector<cv::Rect2d>>& boxes,
                                    const std::vector<std::vector<float>>& scores, double score_threshold, double nms_iou,
                                    double r, int pad_x, int pad_y, int w, int h) {
  std::vector<Detection> out;
  for (std::size_t c = 0; c < boxes.size(); ++c) {
    const auto& b = boxes[c];
    if (b.empty()) continue;
    std::vector<int> keep;
    cv::dnn::NMSBoxes(b, scores[c], static_cast<float>(score_threshold), static_cast<float>(nms_iou), keep);
    std::sort(keep.begin(), keep.end());
    for (int k : keep) {
      const cv::Rect2d& rc = b[static_cast<std::size_t>(k)];
      Detection d;
      d.x0 = static_cast<float>(std::clamp((rc.x - pad_x) / r, 0.0, static_cast<double>(w)));
      d.y0 = static_cast<float>(std::clamp((rc.y - pad_y) / r, 0.0, static_cast<double>(h)));
      d.x1 = static_cast<float>(std::clamp((rc.x + rc.width - pad_x) / r, 0.0, static_cast<double>(w)));
      d.y1 = static_cast<float>(std::clamp((rc.y + rc.height - pad_y) / r, 0.0, static_cast<double>(h)));
      d.label = cocoClassNames()[c];
      d.score = scores[c][static_cast<std::size_t>(k)];
      if (d.x1 > d.x0 && d.y1 > d.y0) out.push_back(d);
    }
  }
  return out;
}
#endif
}  // namespace

std::vector<Detection> OnnxDetector::decodeYolox(const Frame& frame) {
#ifdef OCCAMVIEW_HAVE_OPENCV_DNN
  const int S = config_.input_size;
  const Letterbox lb = letterbox(frame, S, false);
  cv::Mat bgr;
  cv::cvtColor(lb.image, bgr, cv::COLOR_RGB2BGR);
  impl_->net.setInput(cv::dnn::blobFromImage(bgr, 1.0, cv::Size(S, S), cv::Scalar(), false, false, CV_32F), "images");
  const cv::Mat pred = impl_->net.forward();  // [1, rows, 85]
  const int rows = pred.size[1], cols = pred.size[2], nclass = cols - 5;
  const float* p = pred.ptr<float>();
  std::vector<std::vector<cv::Rect2d>> boxes(static_cast<std::size_t>(nclass));
  std::vector<std::vector<float>> scores(static_cast<std::size_t>(nclass));
  int row = 0;
  for (int stride : {8, 16, 32}) {
    const int g = S / stride;
    for (int gy = 0; gy < g; ++gy) {
      for (int gx = 0; gx < g && row < rows; ++gx, ++row) {
        const float* q = p + static_cast<std::size_t>(row) * cols;
        int best = 0;
        for (int c = 1; c < nclass; ++c)
          if (q[5 + c] > q[5 + best]) best = c;
        const float score = q[4] * q[5 + best];
        if (!validScore(q[4]) || !validScore(q[5 + best])) continue;
        if (score < config_.score_threshold || !wanted_[static_cast<std::size_t>(best)]) continue;
        const double cx = (q[0] + gx) * stride, cy = (q[1] + gy) * stride;
        const double bw = std::exp(q[2]) * stride, bh = std::exp(q[3]) * stride;
        boxes[static_cast<std::size_t>(best)].emplace_back(cx - bw / 2, cy - bh / 2, bw, bh);
        scores[static_cast<std::size_t>(best)].push_back(score);
      }
    }
  }
  return classwiseNms(boxes, scores, config_.score_threshold, config_.nms_iou, lb.r, 0, 0, frame.rgb.width(), frame.rgb.height());
#else
  (void)frame;
  return {};
#endif
}

std::vector<Detection> OnnxDetector::decodeYolov8(const Frame& frame) {
#ifdef OCCAMVIEW_HAVE_OPENCV_DNN
  const int S = config_.input_size;
  const Letterbox lb = letterbox(frame, S, true);
  impl_->net.setInput(cv::dnn::blobFromImage(lb.image, 1.0 / 255.0, cv::Size(S, S), cv::Scalar(), false, false, CV_32F),
                      "images");
  std::vector<cv::Mat> pred;
  impl_->net.forward(pred, std::vector<std::string>{"dist", "scores"});
  const int A = pred[0].size[2], nclass = pred[1].size[1];
  const float* dist = pred[0].ptr<float>();   // [4][A]: l, t, r, b
  const float* score = pred[1].ptr<float>();  // [80][A]
  std::vector<std::vector<cv::Rect2d>> boxes(static_cast<std::size_t>(nclass));
  std::vector<std::vector<float>> scores(static_cast<std::size_t>(nclass));
  int a = 0;
  for (int stride : {8, 16, 32}) {
    const int g = S / stride;
    for (int gy = 0; gy < g; ++gy) {
      for (int gx = 0; gx < g && a < A; ++gx, ++a) {
        int best = 0;
        for (int c = 1; c < nclass; ++c)
          if (score[static_cast<std::size_t>(c) * A + a] > score[static_cast<std::size_t>(best) * A + a]) best = c;
        const float sc = score[static_cast<std::size_t>(best) * A + a];
        if (!validScore(sc)) continue;
        if (sc < config_.score_threshold || !wanted_[static_cast<std::size_t>(best)]) continue;
        const double cx = gx + 0.5, cy = gy + 0.5;
        const double x0 = (cx - dist[a]) * stride, y0 = (cy - dist[A + a]) * stride;
        const double x1 = (cx + dist[2 * A + a]) * stride, y1 = (cy + dist[3 * A + a]) * stride;
        boxes[static_cast<std::size_t>(best)].emplace_back(x0, y0, x1 - x0, y1 - y0);
        scores[static_cast<std::size_t>(best)].push_back(sc);
      }
    }
  }
  return classwiseNms(boxes, scores, config_.score_threshold, config_.nms_iou, lb.r, lb.pad_x, lb.pad_y, frame.rgb.width(),
                      frame.rgb.height());
#else
  (void)frame;
  return {};
#endif
}

}  // namespace occamview

namespace occamview {

std::unique_ptr<Detector> makeYoloxDetector(const DetectorSetup& setup);
std::unique_ptr<Detector> makeYolov8Detector(const DetectorSetup& setup);
void checkYoloxSetup(const DetectorSetup& setup);
void checkYolov8Setup(const DetectorSetup& setup);

namespace {
void checkOnnx(const DetectorSetup& setup, OnnxFamily family) {
  if (setup.model_path.empty()) {
    throw ConfigError("detector.model: required for detector.type " + toString(family) + " (the path of the ONNX model)");
  }
}
std::unique_ptr<Detector> makeOnnx(const DetectorSetup& setup, OnnxFamily family) {
  checkOnnx(setup, family);
  OnnxDetectorConfig oc;
  oc.model_path = setup.model_path;
  oc.score_threshold = setup.score_threshold;
  oc.queries = setup.queries;
  oc.family = family;
  return std::make_unique<OnnxDetector>(oc);
}
}  // namespace

std::unique_ptr<Detector> makeYoloxDetector(const DetectorSetup& setup) { return makeOnnx(setup, OnnxFamily::kYolox); }
std::unique_ptr<Detector> makeYolov8Detector(const DetectorSetup& setup) { return makeOnnx(setup, OnnxFamily::kYolov8); }
void checkYoloxSetup(const DetectorSetup& setup) { checkOnnx(setup, OnnxFamily::kYolox); }
void checkYolov8Setup(const DetectorSetup& setup) { checkOnnx(setup, OnnxFamily::kYolov8); }

}  // namespace occamview
