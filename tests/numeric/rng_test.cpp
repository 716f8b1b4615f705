// numeric::Rng, the one generator: SplitMix64 and xoshiro256** against their reference outputs,
// the values the strategies drew before the generator moved here (they must not change: the
// stored method searches depend on them), and the index and normal distributions.

#include "numeric/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

namespace swarmgrid::numeric {
namespace {

// Published first outputs of SplitMix64 from state 0 (Vigna's reference splitmix64.c).
TEST(Rng, SplitMix64MatchesReferenceVector) {
  uint64_t state = 0;
  EXPECT_EQ(splitmix64(state), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(splitmix64(state), 0x6E789E6AA1B965F4ull);
  EXPECT_EQ(splitmix64(state), 0x06C45D188009454Full);
}

// Outputs of the xoshiro256** reference implementation (xoshiro256starstar.c) from the state
// {1, 2, 3, 4}.
TEST(Rng, XoshiroMatchesReferenceOutputs) {
  Rng r = Rng::from_state({1, 2, 3, 4});
  EXPECT_EQ(r.next(), 11520u);
  EXPECT_EQ(r.next(), 0u);
  EXPECT_EQ(r.next(), 1509978240u);
  EXPECT_EQ(r.next(), 1215971899390074240u);
}

// What the strategies' own generator (the former strategy/rng.h, its normal deviates computed
// with glibc's log) drew from these seeds, bit for bit.
TEST(Rng, DrawsWhatTheStrategiesDrewBefore) {
  Rng r(1);
  EXPECT_EQ(r.next(), 0xb3f2af6d0fc710c5ull);
  EXPECT_EQ(r.next(), 0x853b559647364ceaull);
  EXPECT_EQ(r.next(), 0x92f89756082a4514ull);
  EXPECT_EQ(r.next(), 0x642e1c7bc266a3a7ull);
  Rng n(20261215);
  const std::vector<double> normals{0x1.ed5ba68f8a61cp-2,  -0x1.3923ad0e48488p+0,
                                    -0x1.09e72d5d2d2d7p-1, 0x1.2242345ae6aa1p-2,
                                    -0x1.f6875340e5153p-2, 0x1.10ecb4f688c38p-2};
  for (double expected : normals) EXPECT_EQ(n.normal(), expected);
  Rng u(3);
  for (uint64_t expected : {690u, 640u, 218u, 533u}) EXPECT_EQ(u.index(1000), expected);
}

TEST(Rng, StateRoundTripsAndContinuesTheSequence) {
  Rng a(42);
  for (int k = 0; k < 10; ++k) a.next();
  Rng b = Rng::from_state(a.state());
  for (int k = 0; k < 1000; ++k) ASSERT_EQ(a.next(), b.next()) << "draw " << k;
}

TEST(Rng, UniformIsTop53Bits) {
  Rng a(7);
  Rng b = a;
  for (int k = 0; k < 1000; ++k) {
    const double u = a.uniform();
    ASSERT_EQ(u, static_cast<double>(b.next() >> 11) * 0x1.0p-53);
  }
}

// index(n) is the high word of the 128-bit product of a draw and n.
TEST(Rng, IndexIsTheHighWordOfTheProduct) {
  __extension__ using u128 = unsigned __int128;
  Rng a(11);
  Rng b = a;
  for (uint64_t n : {1ull, 2ull, 3ull, 1000ull, 0xFFFFFFFFull, 0x100000001ull, ~0ull}) {
    for (int k = 0; k < 200; ++k) {
      const uint64_t i = a.index(n);
      ASSERT_EQ(i, static_cast<uint64_t>((static_cast<u128>(b.next()) * n) >> 64));
      ASSERT_LT(i, n);
    }
  }
}

TEST(Rng, NormalMomentsAreSane) {
  // 200,000 deviates: mean 0 (standard error 0.0022, tolerance 0.01), variance 1 (standard
  // error 0.0032, tolerance 0.015), fourth moment 3 (standard error ~0.022, tolerance 0.1).
  Rng r(5);
  const int n = 200'000;
  double sum = 0, sum2 = 0, sum4 = 0;
  for (int k = 0; k < n; ++k) {
    const double z = r.normal();
    sum += z;
    sum2 += z * z;
    sum4 += z * z * z * z;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.015);
  EXPECT_NEAR(sum4 / n, 3.0, 0.1);
}

}  // namespace
}  // namespace swarmgrid::numeric
