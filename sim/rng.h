#pragma once

#include <cstdint>

// Our own documented RNG, so a job's trajectory is the same with every standard library:
// SplitMix64 (Steele, Lea & Flood 2014) expands a 64-bit seed into the 256-bit state of
// xoshiro256** (Blackman & Vigna 2018). Doubles take the top 53 bits: k * 2^-53, in [0, 1).
namespace swarmgrid::sim {

inline uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Independent streams of one job: each is seeded from (seed, stream) so that, e.g., drawing
// more motor noise never shifts the initial placement.
enum class Stream : uint64_t { placement = 1, motor_noise = 2 };

class Rng {
 public:
  Rng(uint64_t seed, Stream stream) {
    uint64_t sm = seed ^ (static_cast<uint64_t>(stream) * 0xD1B54A32D192ED03ull);
    for (auto& word : s_) word = splitmix64(sm);
  }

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

 private:
  static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

}  // namespace swarmgrid::sim
