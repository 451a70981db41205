#pragma once
// Portable randomness for the sample generator (internal to samples/). std::mt19937_64 is
// specified bit for bit, the standard distributions are not, so the variates are made here and
// the same seed gives the same data with every standard library.

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace glovebake::sample_random {

/// An independent generator per purpose, so that e.g. the long take does not shift the examples.
inline std::mt19937_64 stream(std::uint64_t seed, std::uint64_t stream_id) {
  // splitmix64 of the pair (Steele et al. 2014) as the mt19937_64 seed.
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream_id + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return std::mt19937_64(z);
}

/// Uniform in [0, 1) from the top 53 bits.
inline double uniform(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}

inline double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * uniform(rng);
}

/// Standard normal by Box-Muller (one variate per call; no cached state, so call order alone
/// fixes the sequence).
inline double normal(std::mt19937_64& rng) {
  const double u1 = 1.0 - uniform(rng);  // (0, 1]
  const double u2 = uniform(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

/// Normal with standard deviation `sd`, redrawn until within `limit_sd` deviations.
inline double truncated_normal(std::mt19937_64& rng, double sd, double limit_sd) {
  for (;;) {
    const double z = normal(rng);
    if (std::abs(z) <= limit_sd) return sd * z;
  }
}

inline int uniform_index(std::mt19937_64& rng, int count) {
  int i = static_cast<int>(uniform(rng) * count);
  return i < count ? i : count - 1;
}

}  // namespace glovebake::sample_random
