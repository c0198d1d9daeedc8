// `detector.type: union` — the boxes of several detectors on the same frame, one list: a model
// for what it can name and `segments` for the rest. Each part is made from the same detector.*
// settings; the memory's association (memory.associate: any merges their boxes of one object
// whatever the labels) decides what becomes one object.

#include <memory>
#include <string>
#include <vector>

#include "occamview/core/error.h"
#include "occamview/objects/detector_registry.h"

namespace occamview {

namespace {

class UnionDetector : public Detector {
 public:
  explicit UnionDetector(std::vector<std::unique_ptr<Detector>> parts) : parts_(std::move(parts)) {
    for (const auto& p : parts_) name_ += (name_.empty() ? "union(" : "+") + p->name();
    name_ += ")";
  }
  std::vector<Detection> detect(const Frame& frame, int frame_index) override {
    std::vector<Detection> out;
    for (auto& p : parts_) {
      std::vector<Detection> d = p->detect(frame, frame_index);
      out.insert(out.end(), std::make_move_iterator(d.begin()), std::make_move_iterator(d.end()));
    }
    return out;
  }
  std::string name() const override { return name_; }
  std::vector<std::string> takeErrors() override {
    std::vector<std::string> all;
    for (auto& p : parts_)
      for (auto& e : p->takeErrors()) all.push_back(p->name() + ": " + e);
    return all;
  }

 private:
  std::vector<std::unique_ptr<Detector>> parts_;
  std::string name_;
};

}  // namespace

void checkUnionSetup(const DetectorSetup& setup);
void checkUnionSetup(const DetectorSetup& setup) {
  if (setup.parts.size() < 2) {
    throw ConfigError("detector.union: " + std::to_string(setup.parts.size()) +
                      " detector(s); a union needs at least two, e.g. [yolov8, segments]");
  }
  for (const auto& p : setup.parts) {
    if (p == "union") throw ConfigError("detector.union: 'union' cannot be a part of itself");
    detectorRegistry().validate(p, setup);  // unknown names list the registered ones
  }
}

std::unique_ptr<Detector> makeUnionDetector(const DetectorSetup& setup);
std::unique_ptr<Detector> makeUnionDetector(const DetectorSetup& setup) {
  checkUnionSetup(setup);
  std::vector<std::unique_ptr<Detector>> parts;
  for (std::size_t i = 0; i < setup.parts.size(); ++i) {
    DetectorSetup s = setup;
    // Two external parts would write their frames into one directory.
    if (!s.image_dir.empty()) s.image_dir += "/part" + std::to_string(i);
    parts.push_back(detectorRegistry().create(setup.parts[i], s));
  }
  return std::make_unique<UnionDetector>(std::move(parts));
}

}  // namespace occamview
