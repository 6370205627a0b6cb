#include "rapport/realtime/spsc_queue.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>

#include "rapport/daemon/snapshot.hpp"

namespace rt = rapport::realtime;

TEST(SpscQueue, EmptyPopFails) {
  rt::SpscQueue<int, 4> q;
  int v = -1;
  EXPECT_FALSE(q.try_pop(v));
  EXPECT_EQ(v, -1);
  EXPECT_EQ(q.front(), nullptr);
  EXPECT_EQ(q.size_approx(), 0u);
  EXPECT_TRUE(q.empty_approx());
}

TEST(SpscQueue, UsesEverySlotThenRefusesWhenFull) {
  rt::SpscQueue<int, 8> q;
  for (int i = 0; i < 8; ++i) ASSERT_TRUE(q.try_push(i)) << i;
  EXPECT_EQ(q.size_approx(), 8u);
  EXPECT_FALSE(q.try_push(99));
  int v = 0;
  ASSERT_TRUE(q.try_pop(v));
  EXPECT_EQ(v, 0);
  EXPECT_TRUE(q.try_push(8));  // one slot freed, one push fits
  EXPECT_FALSE(q.try_push(9));
}

TEST(SpscQueue, FifoOrderAcrossManyWrapArounds) {
  rt::SpscQueue<std::uint64_t, 4> q;
  std::uint64_t next_in = 0, next_out = 0;
  // Uneven batch sizes so the head and tail cross the wrap point at
  // different phases.
  for (int round = 0; round < 1000; ++round) {
    const int n_push = 1 + round % 4;
    for (int i = 0; i < n_push; ++i)
      if (q.try_push(next_in)) ++next_in;
    const int n_pop = 1 + (round * 7) % 4;
    for (int i = 0; i < n_pop; ++i) {
      std::uint64_t v = 0;
      if (!q.try_pop(v)) break;
      ASSERT_EQ(v, next_out);
      ++next_out;
    }
    ASSERT_EQ(q.size_approx(), next_in - next_out);
  }
  std::uint64_t v = 0;
  while (q.try_pop(v)) ASSERT_EQ(v, next_out++);
  EXPECT_EQ(next_out, next_in);
  EXPECT_GT(next_in, 1000u);
}

TEST(SpscQueue, FrontReadsInPlaceAndPopAdvances) {
  rt::SpscQueue<int, 2> q;
  ASSERT_TRUE(q.try_push(7));
  ASSERT_TRUE(q.try_push(8));
  const int* f = q.front();
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(*f, 7);
  EXPECT_EQ(q.front(), f);  // front() does not consume
  q.pop();
  ASSERT_NE(q.front(), nullptr);
  EXPECT_EQ(*q.front(), 8);
  q.pop();
  EXPECT_EQ(q.front(), nullptr);
}

TEST(SpscQueue, CarriesFrameReportsByValue) {
  using rapport::daemon::FrameReport;
  auto q = std::make_unique<rt::SpscQueue<FrameReport, 16>>();
  for (std::uint64_t s = 0; s < 40; ++s) {
    FrameReport r;
    r.sequence = s;
    r.people.count = static_cast<std::int32_t>(s % 5);
    r.people.person[3].interest = static_cast<float>(s);
    ASSERT_TRUE(q->try_push(r));
    FrameReport out;
    ASSERT_TRUE(q->try_pop(out));
    EXPECT_EQ(out.sequence, s);
    EXPECT_EQ(out.people.count, r.people.count);
    EXPECT_EQ(out.people.person[3].interest, static_cast<float>(s));
  }
}

TEST(SpscQueue, LayoutKeepsTheSidesOnSeparateLines) {
  // Layout is the point of the design: check it did not silently regress.
  using Big = rt::SpscQueue<std::uint32_t, 64>;  // 256 B of slots: own lines
  static_assert(!Big::kPacked);
  EXPECT_EQ(alignof(Big), rt::kCacheLine);
  EXPECT_GE(sizeof(Big), 3 * rt::kCacheLine + 64 * sizeof(std::uint32_t));
  using Small = rt::SpscQueue<std::uint8_t, 32>;  // slots beside the producer's index
  static_assert(Small::kPacked);
  EXPECT_EQ(sizeof(Small), 2 * rt::kCacheLine);
}

TEST(SpscQueue, PackedQueueWrapsInOrder) {
  rt::SpscQueue<std::uint8_t, 32> q;
  std::uint8_t next_out = 0;
  for (int i = 0; i < 1000; ++i) {
    ASSERT_TRUE(q.try_push(static_cast<std::uint8_t>(i)));
    if (i % 3 != 0) {
      std::uint8_t v = 0;
      ASSERT_TRUE(q.try_pop(v));
      ASSERT_EQ(v, next_out++);
    }
    if (q.size_approx() == 32) {
      EXPECT_FALSE(q.try_push(0));
      std::uint8_t v = 0;
      while (q.try_pop(v)) ASSERT_EQ(v, next_out++);
    }
  }
}
