#pragma once
// Adam with torch.optim.Adam semantics (docs/backbone.md §2): every parameter takes a step each
// iteration (a zero gradient still moves it by its momentum); bias-corrected moments;
// p −= lr · m̂ / (√v̂ + eps).

#include <vector>

namespace occamview {

struct AdamGroup {
  std::vector<float>* params = nullptr;
  double lr = 1e-3;
};

class Adam {
 public:
  explicit Adam(std::vector<AdamGroup> groups, double beta1 = 0.9, double beta2 = 0.999, double eps = 1e-15);
  /// grads[k] has the size of group k's parameters. Throws ConfigError on a size mismatch.
  /// `threads` OpenMP threads (0 = the OpenMP default); every element is updated by the same
  /// operations, so the result does not depend on it.
  void step(const std::vector<const std::vector<float>*>& grads, int threads = 1);
  int steps() const { return t_; }

 private:
  std::vector<AdamGroup> groups_;
  std::vector<std::vector<float>> m_, v_;
  double b1_, b2_, eps_;
  int t_ = 0;
};

}  // namespace occamview
