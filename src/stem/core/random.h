#pragma once
// Seeded random generator. Every random choice in stem draws from one of these, seeded from the
// episode seed, so that the same seed gives bit-identical results. The distributions are written
// out here (not std::uniform_*_distribution) so results do not depend on the standard library.

#include <cstdint>
#include <random>

namespace stem {

class Random {
 public:
  explicit Random(std::uint64_t seed = 0) : engine_(seed) {}

  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [lo, hi] (inclusive); requires lo <= hi.
  std::int64_t uniformInt(std::int64_t lo, std::int64_t hi);
  /// Standard normal by Box-Muller (two uniforms per call, no cached state).
  double normal();
  double normal(double mean, double stddev) { return mean + stddev * normal(); }
  bool bernoulli(double p) { return uniform() < p; }
  /// Independent child generator for a named sub-stream (e.g. sensor noise vs solver).
  Random split(std::uint64_t stream) { return Random(engine_() ^ (0x9E3779B97F4A7C15ULL * (stream + 1))); }

  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace stem
