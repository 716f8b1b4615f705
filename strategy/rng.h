#pragma once

// The strategies' own random numbers, so that a search proposes the same candidates with every
// standard library (std:: distributions differ between implementations): SplitMix64 (Steele,
// Lea & Flood 2014, "Fast splittable pseudorandom number generators") expands a 64-bit seed
// into the 256-bit state of xoshiro256** (Blackman & Vigna 2018, "Scrambled linear
// pseudorandom number generators"). The state is four words, so it serialises exactly.
// This header is deliberately separate from sim/rng.h: strategy/ depends on no other module.

#include <array>
#include <cmath>
#include <cstdint>

namespace swarmgrid::strategy {

inline uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

struct Rng {
  std::array<uint64_t, 4> s{};
};

inline Rng make_rng(uint64_t seed) {
  Rng rng;
  uint64_t sm = seed;
  for (auto& word : rng.s) word = splitmix64(sm);
  return rng;
}

inline uint64_t next_u64(Rng& rng) {
  auto rotl = [](uint64_t x, int k) { return (x << k) | (x >> (64 - k)); };
  auto& s = rng.s;
  const uint64_t result = rotl(s[1] * 5, 7) * 9;
  const uint64_t t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = rotl(s[3], 45);
  return result;
}

// Uniform in [0, 1) with 53 random bits: k * 2^-53.
inline double uniform01(Rng& rng) {
  return static_cast<double>(next_u64(rng) >> 11) * 0x1.0p-53;
}

inline double uniform(Rng& rng, double lo, double hi) {
  return lo + (hi - lo) * uniform01(rng);
}

// An index in [0, n): the high word of a 64x64-bit product (Lemire 2019, "Fast random integer
// generation in an interval", without the rejection step; the bias is below n / 2^64).
inline uint64_t uniform_index(Rng& rng, uint64_t n) {
  const uint64_t x = next_u64(rng);
  // The high 64 bits of x * n from 32-bit halves (no 128-bit type in ISO C++).
  const uint64_t x_lo = x & 0xFFFFFFFFu, x_hi = x >> 32, n_lo = n & 0xFFFFFFFFu, n_hi = n >> 32;
  const uint64_t lo_lo = x_lo * n_lo, hi_lo = x_hi * n_lo, lo_hi = x_lo * n_hi;
  const uint64_t cross = (lo_lo >> 32) + (hi_lo & 0xFFFFFFFFu) + lo_hi;
  return x_hi * n_hi + (hi_lo >> 32) + (cross >> 32);
}

// A standard normal deviate by Marsaglia's polar method (Marsaglia & Bray 1964); the second
// deviate of each pair is discarded so that the generator's whole state stays four words.
inline double normal01(Rng& rng) {
  for (;;) {
    const double u = 2.0 * uniform01(rng) - 1.0;
    const double v = 2.0 * uniform01(rng) - 1.0;
    const double s = u * u + v * v;
    if (s > 0.0 && s < 1.0) return u * std::sqrt(-2.0 * std::log(s) / s);
  }
}

}  // namespace swarmgrid::strategy
