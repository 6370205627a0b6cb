#include "rapport/realtime/frame_ring.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <set>
#include <vector>

#include "rapport/realtime/budget_scheduler.hpp"  // now_ns

namespace rt = rapport::realtime;
using rapport::hal::StereoFrame;

namespace {
const cv::Size kSize{8, 8};

void expect_balanced(const rt::FrameRingCounters& c) {
  EXPECT_EQ(c.produced, c.dropped + c.skipped + c.delivered)
      << "produced " << c.produced << " dropped " << c.dropped << " skipped " << c.skipped << " delivered "
      << c.delivered;
}
}  // namespace

TEST(FrameRing, InitRejectsBadArgumentsAndReinit) {
  rt::FrameRing r;
  EXPECT_FALSE(r.init(1, kSize, false));
  EXPECT_FALSE(r.init(rt::FrameRing::kMaxBuffers + 1, kSize, false));
  EXPECT_FALSE(r.init(4, cv::Size{0, 8}, false));
  EXPECT_FALSE(r.initialized());
  EXPECT_TRUE(r.init(4, kSize, true));
  EXPECT_FALSE(r.init(4, kSize, true));
  EXPECT_EQ(r.buffer_count(), 4u);
}

TEST(FrameRing, AllBuffersPreallocatedAndDistinct) {
  rt::FrameRing r(4, kSize, true);
  std::set<const uchar*> pixels;
  std::vector<StereoFrame*> got;
  while (StereoFrame* f = r.try_acquire()) {
    EXPECT_TRUE(f->allocated_for(kSize));
    EXPECT_EQ(f->truth.depth_m.size(), kSize);
    pixels.insert(f->left.data);
    got.push_back(f);
  }
  EXPECT_EQ(got.size(), 4u);
  EXPECT_EQ(pixels.size(), 4u);
  EXPECT_TRUE(r.scratch().allocated_for(kSize));
  EXPECT_EQ(r.acquire_or_scratch(), &r.scratch());
}

TEST(FrameRing, AcquireLatestSkipsOlderFramesAndRecyclesThem) {
  rt::FrameRing r(4, kSize, false);
  for (std::uint64_t s = 0; s < 3; ++s) {
    StereoFrame* f = r.try_acquire();
    ASSERT_NE(f, nullptr);
    f->sequence = s;
    r.publish(f);
  }
  std::vector<std::uint64_t> skipped;
  StereoFrame* f = r.acquire_latest([&](const StereoFrame& s) { skipped.push_back(s.sequence); });
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->sequence, 2u);
  EXPECT_EQ(skipped, (std::vector<std::uint64_t>{0, 1}));
  EXPECT_EQ(r.acquire_latest(), nullptr);
  // The two skipped buffers plus the one never used are free again; the
  // consumer still holds the fourth.
  int free_count = 0;
  std::vector<StereoFrame*> held;
  while (StereoFrame* g = r.try_acquire()) held.push_back(g), ++free_count;
  EXPECT_EQ(free_count, 3);
  for (StereoFrame* g : held) r.publish(g);
  r.release(f);
  while (StereoFrame* g = r.acquire_next()) r.release(g);
  const auto c = r.counters();
  EXPECT_EQ(c.produced, 6u);
  EXPECT_EQ(c.skipped, 2u);
  EXPECT_EQ(c.delivered, 4u);
  EXPECT_EQ(c.dropped, 0u);
  expect_balanced(c);
}

TEST(FrameRing, AcquireNextIsFifoWithoutSkipping) {
  rt::FrameRing r(8, kSize, false);
  for (std::uint64_t s = 0; s < 5; ++s) {
    StereoFrame* f = r.try_acquire();
    ASSERT_NE(f, nullptr);
    f->sequence = 100 + s;
    r.publish(f);
  }
  for (std::uint64_t s = 0; s < 5; ++s) {
    StereoFrame* f = r.acquire_next();
    ASSERT_NE(f, nullptr);
    EXPECT_EQ(f->sequence, 100 + s);
    r.release(f);
  }
  EXPECT_EQ(r.acquire_next(), nullptr);
  EXPECT_EQ(r.counters().skipped, 0u);
  EXPECT_EQ(r.counters().delivered, 5u);
}

TEST(FrameRing, ProducerNeverBlocksAndCountsDrops) {
  rt::FrameRing r(2, kSize, false);
  // The consumer never comes: after two frames every grab is a drop.
  for (int i = 0; i < 10; ++i) {
    StereoFrame* f = r.acquire_or_scratch();
    ASSERT_NE(f, nullptr);
    EXPECT_EQ(r.is_scratch(f), i >= 2);
    r.publish(f);
  }
  EXPECT_EQ(r.try_acquire(), nullptr);
  r.count_drop();  // the explicit path for a caller with its own scratch frame
  auto c = r.counters();
  EXPECT_EQ(c.produced, 11u);
  EXPECT_EQ(c.dropped, 9u);
  EXPECT_EQ(r.queued_approx(), 2u);
  StereoFrame* f = r.acquire_latest();
  ASSERT_NE(f, nullptr);
  r.release(f);
  expect_balanced(r.counters());
}

TEST(FrameRing, WaitForFrameTimesOutWhenNothingComes) {
  rt::FrameRing r(2, kSize, false);
  const auto t0 = rt::now_ns();
  EXPECT_FALSE(r.wait_for_frame(std::chrono::milliseconds(20)));
  const auto waited = rt::now_ns() - t0;
  EXPECT_GE(waited, 19'000'000);
  EXPECT_LT(waited, 2'000'000'000);  // bounded (generous: shared CI cores)
}

TEST(FrameRing, WaitForFrameReturnsAtOnceWhenReady) {
  rt::FrameRing r(2, kSize, false);
  r.publish(r.try_acquire());
  EXPECT_TRUE(r.wait_for_frame(std::chrono::seconds(10)));
  EXPECT_TRUE(r.wait_for_frame(std::chrono::nanoseconds(0)));
}
