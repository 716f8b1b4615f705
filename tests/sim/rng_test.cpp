// sim::Rng: a job's streams of the project's generator (numeric/rng.h, tested in
// tests/numeric/rng_test.cpp), reproducible, independent, and uniforms in [0, 1) built from 53
// bits.

#include "sim/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <set>
#include <vector>

namespace {

using swarmgrid::sim::Rng;
using swarmgrid::sim::Stream;

// Expected words computed by an independent Python implementation of the rng.h recipe
// (SplitMix64 over seed ^ stream * 0xD1B54A32D192ED03, then xoshiro256**), itself checked
// against the xoshiro256** reference outputs for state {1, 2, 3, 4}: 11520, 0, 1509978240,
// 1215971899390074240.
TEST(Rng, StreamsMatchIndependentImplementation) {
  Rng a(1, Stream::placement);
  EXPECT_EQ(a.next(), 0xbaa24e21d05c2935ull);
  EXPECT_EQ(a.next(), 0x19ac350577648864ull);
  EXPECT_EQ(a.next(), 0x7ef054b7f95a306aull);
  EXPECT_EQ(a.next(), 0x1d26476ef9005c9bull);
  Rng b(1, Stream::motor_noise);
  EXPECT_EQ(b.next(), 0x03a4a0e00f93a567ull);
  EXPECT_EQ(b.next(), 0xfb0b7893ceccaffbull);
  Rng c(12345, Stream::motor_noise);
  EXPECT_EQ(c.next(), 0xfbcb2ad843871032ull);
  EXPECT_EQ(c.next(), 0x3ac30d235edec4afull);
}

TEST(Rng, SameSeedSameSequence) {
  Rng a(42, Stream::placement), b(42, Stream::placement);
  for (int k = 0; k < 10000; ++k) ASSERT_EQ(a.next(), b.next()) << "draw " << k;
  Rng c(42, Stream::motor_noise), d(42, Stream::motor_noise);
  for (int k = 0; k < 10000; ++k) ASSERT_EQ(c.uniform(), d.uniform()) << "draw " << k;
}

TEST(Rng, SeedsAndStreamsGiveDifferentSequences) {
  // Among the first 1000 words of 4 streams (seeds 1, 2 x both streams), no word repeats: for
  // 64-bit outputs a collision by chance has probability ~1e-13.
  std::set<uint64_t> seen;
  for (uint64_t seed : {1ull, 2ull}) {
    for (Stream s : {Stream::placement, Stream::motor_noise}) {
      Rng r(seed, s);
      for (int k = 0; k < 1000; ++k) seen.insert(r.next());
    }
  }
  EXPECT_EQ(seen.size(), 4000u);
  // Seed 0 is a valid seed (SplitMix64 never leaves xoshiro's state all zero).
  Rng z(0, Stream::placement);
  EXPECT_NE(z.next() | z.next() | z.next(), 0u);
}

TEST(Rng, UniformIsTop53BitsInUnitInterval) {
  Rng a(7, Stream::motor_noise);
  Rng b = a;  // a copy continues the same sequence
  for (int k = 0; k < 1000; ++k) {
    const double u = a.uniform();
    const uint64_t w = b.next();
    ASSERT_EQ(u, static_cast<double>(w >> 11) * 0x1.0p-53);
    ASSERT_EQ(std::ldexp(u, 53), std::floor(std::ldexp(u, 53)));  // an exact multiple of 2^-53
  }
}

TEST(Rng, UniformMomentsAreSane) {
  // 1e6 draws: mean 1/2 with standard error sqrt(1/12/1e6) = 2.9e-4, tolerance 2e-3 (~7 sigma);
  // variance 1/12 = 0.08333 with standard error ~sqrt(1/180/1e6) = 7.5e-5, tolerance 1e-3.
  Rng r(3, Stream::placement);
  const int n = 1'000'000;
  double sum = 0, sum2 = 0, lo = 1, hi = 0;
  int buckets[10] = {};
  for (int k = 0; k < n; ++k) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    ++buckets[static_cast<int>(u * 10)];
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  std::printf("[measured] uniform mean=%.6f var=%.6f min=%.3g max=%.9f\n", mean, var, lo, hi);
  EXPECT_NEAR(mean, 0.5, 2e-3);
  EXPECT_NEAR(var, 1.0 / 12, 1e-3);
  EXPECT_LT(lo, 1e-5);
  EXPECT_GT(hi, 1 - 1e-5);
  // Each tenth holds 1e5 +- 300 (sigma); allow 2000.
  for (int b = 0; b < 10; ++b) EXPECT_NEAR(buckets[b], n / 10, 2000) << "bucket " << b;
}

TEST(Rng, UniformRangeStaysInHalfOpenInterval) {
  Rng r(5, Stream::motor_noise);
  double lo = 2, hi = 0, sum = 0;
  const int n = 200'000;
  for (int k = 0; k < n; ++k) {
    const double f = r.uniform(0.95, 1.05);
    ASSERT_GE(f, 0.95);
    ASSERT_LT(f, 1.05);
    lo = std::min(lo, f), hi = std::max(hi, f), sum += f;
  }
  EXPECT_NEAR(sum / n, 1.0, 1e-3);  // standard error 0.1/sqrt(12 n) = 6.5e-5
  EXPECT_LT(lo, 0.9501);
  EXPECT_GT(hi, 1.0499);
}

}  // namespace
