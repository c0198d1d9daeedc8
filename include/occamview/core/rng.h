#pragma once
// Seeded random streams with named ids. Every random choice of a run draws from a stream made
// here from the episode seed (or a fixed evaluation seed) and the stream's id, so that two
// consumers never share a stream by accident and a new consumer never shifts another's draws.

#include <cstdint>
#include <random>

namespace occamview {

/// The stream ids. The values are the offsets the streams have always used (kept so that results
/// stay the same); a new stream takes a new value.
enum class RngStream : std::uint64_t {
  kRrt = 0,                      ///< RRT samples; index = the planner's call number (1, 2, …)
  kEvalGtPoints = 1,             ///< GT surface points (eval.gt_seed)
  kEvalRenderViews = 7,          ///< held-out render views (eval.render_seed)
  kMapperWindow = 17,            ///< the mapper's random keyframes
  kRandomCenter = 0xC0FFEE,      ///< ablation-proxy random-center: the proxies' centres
  kRandomSelector = 0x5E1EC7ED,  ///< the `random` view selector
  kDetectViews = 0xDE7EC7,       ///< `occamview detect --random-views`
};

inline constexpr std::uint64_t kRngSeedMultiplier = 0x9E3779B97F4A7C15ull;  // 2^64 / golden ratio

/// The stream `id` (plus `index` for streams made afresh per call) of `seed`.
inline std::mt19937_64 rngStream(std::uint64_t seed, RngStream id, std::uint64_t index = 0) {
  return std::mt19937_64(seed * kRngSeedMultiplier + static_cast<std::uint64_t>(id) + index);
}

/// The oracle detector's noise stream of one frame (its own mixing of the frame index).
inline std::mt19937_64 detectorNoiseStream(std::uint64_t seed, int frame_index) {
  return std::mt19937_64((seed * kRngSeedMultiplier) ^ (static_cast<std::uint64_t>(frame_index) * 0xBF58476D1CE4E5B9ull + 3));
}

/// A uniform index in [0, n), n > 0, by rejection (no modulo bias; the same on every platform,
/// unlike std::uniform_int_distribution).
inline std::size_t uniformIndex(std::mt19937_64& rng, std::size_t n) {
  const std::uint64_t m = static_cast<std::uint64_t>(n);
  const std::uint64_t limit = UINT64_MAX - UINT64_MAX % m;  // draws at or above it are rejected
  std::uint64_t v;
  do v = rng();
  while (v >= limit);
  return static_cast<std::size_t>(v % m);
}

}  // namespace occamview
