// Proves the per-frame path allocates nothing, with the counting operator
// new from rapport_alloc_hook (linked as an object library, so the
// replacement is in this executable; the positive controls show it is).
#include "rapport/realtime/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <thread>
#include <vector>

#include "rapport/realtime/budget_scheduler.hpp"
#include "rapport/realtime/frame_ring.hpp"
#include "rapport/realtime/spsc_queue.hpp"
#include "rapport/realtime/triple_buffer.hpp"

namespace rt = rapport::realtime;
using rapport::hal::StereoFrame;

namespace {
// Keeps the optimiser from eliding a new/delete pair ([expr.new] allows it).
void escape(void* p) { asm volatile("" : : "g"(p) : "memory"); }

struct alignas(128) OverAligned {
  char c[128];
};

struct Report {
  std::uint64_t seq;
  char payload[504];
};
}  // namespace

TEST(AllocHook, CountsEveryFormOfNew) {
  const std::uint64_t t0 = rt::thread_allocations();
  const std::uint64_t g0 = rt::total_allocations();
  const std::uint64_t f0 = rt::thread_deallocations();

  int* a = new int(5);
  escape(a);
  delete a;
  EXPECT_EQ(rt::thread_allocations() - t0, 1u);
  EXPECT_EQ(rt::thread_deallocations() - f0, 1u);

  int* arr = new int[16];
  escape(arr);
  delete[] arr;
  auto* over = new OverAligned;
  escape(over);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(over) % 128, 0u);
  delete over;
  int* nt = new (std::nothrow) int(1);
  escape(nt);
  delete nt;
  auto* over_nt = new (std::nothrow) OverAligned[2];
  escape(over_nt);
  delete[] over_nt;
  {
    std::vector<int> v(100);  // std::allocator -> operator new
    escape(v.data());
  }
  EXPECT_EQ(rt::thread_allocations() - t0, 6u);
  EXPECT_EQ(rt::thread_deallocations() - f0, 6u);
  EXPECT_GE(rt::total_allocations() - g0, 6u);
}

#ifndef RAPPORT_SANITIZER
// Outside sanitizers the C allocation functions count too (cv::Mat buffers
// come from them), each once, and memory from one is freed by free().
TEST(AllocHook, CountsMallocAndFriends) {
  const std::uint64_t t0 = rt::thread_allocations();
  const std::uint64_t f0 = rt::thread_deallocations();
  void* m = std::malloc(32);
  escape(m);
  void* c = std::calloc(4, 8);
  escape(c);
  EXPECT_EQ(static_cast<const char*>(c)[31], 0);
  m = std::realloc(m, 4096);
  escape(m);
  void* a = nullptr;
  ASSERT_EQ(posix_memalign(&a, 64, 100), 0);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(a) % 64, 0u);
  void* b = std::aligned_alloc(256, 512);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(b) % 256, 0u);
  void* bad = nullptr;
  EXPECT_EQ(posix_memalign(&bad, 3, 8), EINVAL);
  for (void* p : {m, c, a, b}) std::free(p);
  EXPECT_EQ(rt::thread_allocations() - t0, 6u);  // the refused posix_memalign is an attempt too
  EXPECT_EQ(rt::thread_deallocations() - f0, 4u);
  // operator new is counted once, not again by the malloc under it.
  const std::uint64_t t1 = rt::thread_allocations();
  int* n = new int(1);
  escape(n);
  delete n;
  EXPECT_EQ(rt::thread_allocations() - t1, 1u);
}
#endif

TEST(AllocHook, CountsArePerThread) {
  const std::uint64_t mine = rt::thread_allocations();
  std::uint64_t theirs = 0;
  std::thread t([&] {
    const std::uint64_t s = rt::thread_allocations();
    for (int i = 0; i < 10; ++i) {
      auto p = std::make_unique<int>(i);
      escape(p.get());
    }
    theirs = rt::thread_allocations() - s;
  });
  t.join();  // std::thread itself allocates on this thread: measure before.
  const std::uint64_t after = rt::thread_allocations();
  EXPECT_EQ(theirs, 10u);
  EXPECT_LE(after - mine, 2u);  // only the thread's own state, never the 10
}

TEST(AllocHook, FrameRingCycleAllocatesNothingInSteadyState) {
  rt::FrameRing ring(4, cv::Size{64, 48}, true);
  // Warm-up: touch every path once.
  for (int i = 0; i < 16; ++i) {
    StereoFrame* f = ring.acquire_or_scratch();
    f->sequence = static_cast<std::uint64_t>(i);
    ring.publish(f);
    if (StereoFrame* g = ring.acquire_latest()) ring.release(g);
  }
  rt::AllocationScope scope;
  std::uint64_t delivered = 0;
  for (std::uint64_t s = 0; s < 10'000; ++s) {
    // Producer side, with a drop now and then (two grabs before a consume).
    StereoFrame* f = ring.acquire_or_scratch();
    f->sequence = s;
    f->left.data[0] = static_cast<uchar>(s);
    ring.publish(f);
    if (s % 5 == 0) ring.publish(ring.acquire_or_scratch());
    if (s % 7 == 0) ring.count_drop();
    // Consumer side, both modes.
    StereoFrame* g = (s % 3 == 0) ? ring.acquire_next() : ring.acquire_latest();
    if (g != nullptr) {
      ++delivered;
      ring.release(g);
    }
    if (s % 100 == 0) (void)ring.wait_for_frame(std::chrono::nanoseconds(0));
    (void)ring.counters();
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_GT(delivered, 0u);
}

TEST(AllocHook, TwoThreadFrameRingAllocatesNothingInSteadyState) {
  rt::FrameRing ring(4, cv::Size{8, 8}, false);
  constexpr std::uint64_t kN = 100'000;
  std::atomic<std::uint64_t> producer_allocs{~0ull};
  std::atomic<bool> go{false};
  std::thread producer([&] {
    while (!go.load(std::memory_order_acquire)) std::this_thread::yield();
    rt::AllocationScope scope;
    for (std::uint64_t s = 0; s < kN; ++s) {
      StereoFrame* f = ring.acquire_or_scratch();
      f->sequence = s;
      ring.publish(f);
    }
    producer_allocs.store(scope.count(), std::memory_order_release);
  });
  rt::AllocationScope scope;
  go.store(true, std::memory_order_release);
  while (producer_allocs.load(std::memory_order_acquire) == ~0ull || ring.queued_approx() != 0) {
    if (StereoFrame* f = ring.acquire_latest()) ring.release(f);
    else (void)ring.wait_for_frame(std::chrono::microseconds(100));
  }
  const std::uint64_t consumer_allocs = scope.count();
  producer.join();
  EXPECT_EQ(producer_allocs.load(), 0u);
  EXPECT_EQ(consumer_allocs, 0u);
  EXPECT_EQ(ring.counters().produced, kN);
}

TEST(AllocHook, SchedulerCycleAllocatesNothing) {
  rt::BudgetScheduler sched;
  rt::TripleBuffer<rt::StageSummary> status;
  auto reports = std::make_unique<rt::SpscQueue<Report, 16>>();
  sched.begin_frame();  // warm-up
  sched.end_frame();
  rt::AllocationScope scope;
  std::int64_t particles = 0;
  for (int frame = 0; frame < 5'000; ++frame) {
    sched.begin_frame();
    { auto t = sched.stage(rt::Stage::Acquire); }
    { auto t = sched.stage(rt::Stage::Detect); }
    for (int slot = 0; slot < rt::kTrackerSlots; ++slot) {
      auto t = sched.stage(rt::tracker_stage(slot));
      auto a = sched.tracker_slot(slot);
      particles += a.units_affordable(20'000);
      if (a.exhausted()) a.note_cut();
    }
    {
      auto t = sched.stage(rt::Stage::Publish);
      status.write(sched.stage_summary(rt::Stage::Detect));
      Report r{};
      r.seq = static_cast<std::uint64_t>(frame);
      (void)reports->try_push(r);
      Report out{};
      (void)reports->try_pop(out);
    }
    sched.end_frame();
    (void)sched.frame_summary();
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(sched.frames(), 5'001u);
  EXPECT_GT(particles, 0);
}
