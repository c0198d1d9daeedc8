#include "occamview/splat/adam.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "occamview/core/error.h"
#include "occamview/core/threads.h"

namespace occamview {

Adam::Adam(std::vector<AdamGroup> groups, double beta1, double beta2, double eps)
    : groups_(std::move(groups)), b1_(beta1), b2_(beta2), eps_(eps) {
  for (const auto& g : groups_) {
    if (!g.params) throw ConfigError("Adam: a parameter group has no parameters");
    m_.emplace_back(g.params->size(), 0.f);
    v_.emplace_back(g.params->size(), 0.f);
  }
}

void Adam::step(const std::vector<const std::vector<float>*>& grads, int threads) {
  if (grads.size() != groups_.size()) throw ConfigError("Adam: gradient groups do not match the parameter groups");
  ++t_;
  const double bc1 = 1.0 - std::pow(b1_, t_), bc2 = 1.0 - std::pow(b2_, t_);
  for (std::size_t k = 0; k < groups_.size(); ++k) {
    std::vector<float>& p = *groups_[k].params;
    const std::vector<float>& g = *grads[k];
    if (g.size() != p.size() || m_[k].size() != p.size()) {
      throw ConfigError("Adam: group " + std::to_string(k) + " has " + std::to_string(p.size()) + " parameters but " +
                        std::to_string(g.size()) + " gradients");
    }
    const float b1 = static_cast<float>(b1_), b2 = static_cast<float>(b2_);
    const float step = static_cast<float>(groups_[k].lr / bc1);
    const float ibc2 = static_cast<float>(1.0 / std::sqrt(bc2));
    const float eps = static_cast<float>(eps_);
    float* m = m_[k].data();
    float* v = v_[k].data();
    float* pp = p.data();
    const float* gg = g.data();
    const std::size_t n = p.size();
    auto update = [=](std::size_t i0, std::size_t i1) {
#pragma omp simd
      for (std::size_t i = i0; i < i1; ++i) {
        m[i] = b1 * m[i] + (1 - b1) * gg[i];
        v[i] = b2 * v[i] + (1 - b2) * gg[i] * gg[i];
        pp[i] -= step * m[i] / (std::sqrt(v[i]) * ibc2 + eps);
      }
    };
    const int nth = resolveThreads(threads);
    constexpr std::size_t kChunk = 16384;
    if (nth == 1 || n < 4 * kChunk) {
      update(0, n);
      continue;
    }
    const std::size_t chunks = (n + kChunk - 1) / kChunk;
#pragma omp parallel for schedule(static) num_threads(nth)
    for (std::size_t c = 0; c < chunks; ++c) update(c * kChunk, std::min(n, (c + 1) * kChunk));
  }
}

}  // namespace occamview
