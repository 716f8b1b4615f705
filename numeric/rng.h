#pragma once

// The project's one random generator, so that the simulator and the strategies draw the same
// numbers with every standard library (std:: distributions differ between implementations):
// SplitMix64 (Steele, Lea & Flood 2014, "Fast splittable pseudorandom number generators")
// expands a 64-bit seed into the 256-bit state of xoshiro256** (Blackman & Vigna 2018,
// "Scrambled linear pseudorandom number generators"). The state is four words, so it
// serialises exactly. Doubles take the top 53 bits: k * 2^-53, in [0, 1).

#include <array>
#include <cmath>
#include <cstdint>

#include "numeric/portable_math.h"

namespace swarmgrid::numeric {

inline uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

class Rng {
 public:
  using State = std::array<uint64_t, 4>;

  // The state SplitMix64 expands from `seed` (never all zero).
  explicit Rng(uint64_t seed) {
    for (auto& word : s_) word = splitmix64(seed);
  }
  // A generator continuing from `state` (as state() gave it).
  static Rng from_state(const State& state) {
    Rng rng(0);
    rng.s_ = state;
    return rng;
  }
  const State& state() const { return s_; }

  uint64_t next() {
    const uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  // An index in [0, n): the high word of the 64 x 64-bit product of a draw and n (Lemire 2019,
  // "Fast random integer generation in an interval", without the rejection step; the bias is
  // below n / 2^64).
  uint64_t index(uint64_t n) {
    const uint64_t x = next();
    // The high 64 bits of x * n from 32-bit halves (no 128-bit type in ISO C++).
    const uint64_t x_lo = x & 0xFFFFFFFFu, x_hi = x >> 32, n_lo = n & 0xFFFFFFFFu, n_hi = n >> 32;
    const uint64_t lo_lo = x_lo * n_lo, hi_lo = x_hi * n_lo, lo_hi = x_lo * n_hi;
    const uint64_t cross = (lo_lo >> 32) + (hi_lo & 0xFFFFFFFFu) + lo_hi;
    return x_hi * n_hi + (hi_lo >> 32) + (cross >> 32);
  }

  // A standard normal deviate by Marsaglia's polar method (Marsaglia & Bray 1964); the second
  // deviate of each pair is discarded so that the whole state stays four words. sqrt is IEEE
  // (correctly rounded everywhere) and the logarithm our own.
  double normal() {
    for (;;) {
      const double u = 2.0 * uniform() - 1.0;
      const double v = 2.0 * uniform() - 1.0;
      const double s = u * u + v * v;
      if (s > 0.0 && s < 1.0) return u * std::sqrt(-2.0 * numeric::log(s) / s);
    }
  }

 private:
  static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  State s_{};
};

}  // namespace swarmgrid::numeric
