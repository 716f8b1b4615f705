// No heap allocation inside a step (docs/design.md, "Speed without allocation"): this executable
// replaces the global operator new/delete with counting versions; after a World is built, 1,000
// step() calls must not allocate at all, on the paper run, with bollards, and in dense crowds where
// the fast path's rebuild and fallback branches run.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <vector>

#include "sim/metrics.h"
#include "sim/rng.h"
#include "sim/world.h"
#include "world_fixtures.h"

namespace {

std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};

void* counted_alloc(std::size_t size, std::size_t align) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (size == 0) size = 1;
  void* p = nullptr;
  if (align <= alignof(std::max_align_t)) {
    p = std::malloc(size);
  } else {
    p = std::aligned_alloc(align, (size + align - 1) / align * align);
  }
  return p;
}

// Counts allocations made while alive (by any thread; the tests are single-threaded).
struct AllocationCounter {
  AllocationCounter() { g_allocations = 0, g_counting = true; }
  ~AllocationCounter() { g_counting = false; }
  long count() const { return g_allocations.load(); }
};

}  // namespace

void* operator new(std::size_t n) {
  if (void* p = counted_alloc(n, 0)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = counted_alloc(n, 0)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return counted_alloc(n, 0);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return counted_alloc(n, 0);
}
void* operator new(std::size_t n, std::align_val_t a) {
  if (void* p = counted_alloc(n, static_cast<std::size_t>(a))) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) {
  if (void* p = counted_alloc(n, static_cast<std::size_t>(a))) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}

namespace {

namespace sim = swarmgrid::sim;

// The counter itself works (so a zero below means something).
TEST(Allocation, CounterSeesAllocations) {
  long n = 0;
  {
    AllocationCounter c;
    void* p = ::operator new(64);  // a direct call: never elided
    ::operator delete(p);
    std::vector<double>* v = new std::vector<double>(100);
    delete v;
    n = c.count();
  }
  EXPECT_GE(n, 1);
}

long allocations_over_steps(sim::World& w, int steps) {
  AllocationCounter c;
  for (int k = 0; k < steps; ++k) w.step();
  return c.count();
}

TEST(Allocation, PaperRunStepsDoNotAllocate) {
  for (sim::Engine e : {sim::Engine::fast, sim::Engine::oracle}) {
    sim::World w(sim::Scenario{}, 1, e);
    EXPECT_EQ(allocations_over_steps(w, 1000), 0) << (e == sim::Engine::fast ? "fast" : "oracle");
  }
}

TEST(Allocation, BollardsStepsDoNotAllocate) {
  sim::Scenario s;
  s.bollards = true, s.groups = 5, s.robots_per_group = 20;
  sim::World w(s, 2);
  EXPECT_EQ(allocations_over_steps(w, 1000), 0);
}

// Dense crowds on the fast engine: the rebuild and all-pairs fallback branches run inside the
// counted steps (the counters prove it) and still do not allocate.
TEST(Allocation, DenseCrowdFastStepsDoNotAllocate) {
  sim::Scenario s;
  s.groups = 2, s.robots_per_group = 50, s.arena = 50;  // 100 robots on 1.7x their floor area
  std::vector<sim::Pose> poses;
  sim::Rng rng(77, sim::Stream::placement);
  for (int i = 0; i < 100; ++i)
    poses.push_back({rng.uniform(3.7, 46.3), rng.uniform(3.7, 46.3), rng.uniform(-3.14, 3.14)});
  sim::World w(s, 6, poses, sim::Engine::fast);
  const sim::Counters before = w.counters();
  EXPECT_EQ(allocations_over_steps(w, 1000), 0);
  EXPECT_GT(w.counters().pair_list_rebuilds, before.pair_list_rebuilds);
  EXPECT_GT(w.counters().contact_fallbacks, before.contact_fallbacks);

  sim::Scenario j = simtest::quiet_scenario(1, 144, 100);
  j.controller = simtest::constant_controller(1, 1);
  sim::World jam(j, 1, simtest::inward_lattice(12, 7.45, 100), sim::Engine::fast);
  const uint64_t rebuilds = jam.counters().pair_list_rebuilds;
  EXPECT_EQ(allocations_over_steps(jam, 1000), 0);
  EXPECT_GT(jam.counters().pair_list_rebuilds, rebuilds);
}

// d(t) is taken every step by the run loop: the tracker must not allocate either.
TEST(Allocation, DiameterTrackerDoesNotAllocate) {
  sim::World w(sim::Scenario{}, 3);
  sim::DiameterTracker tr;
  tr.init(3, 25);
  double sink = 0;
  long n = 0;
  {
    AllocationCounter c;
    for (int k = 0; k < 1000; ++k) {
      w.step();
      sink += tr.total(w.x(), w.y());
    }
    n = c.count();
  }
  EXPECT_EQ(n, 0);
  EXPECT_GT(sink, 0.0);
}

}  // namespace
