#include "rapport/realtime/latency_histogram.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

namespace rt = rapport::realtime;
using H = rt::LatencyHistogram;

TEST(LatencyHistogram, EmptyReportsZero) {
  H h;
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.p50_ns(), 0);
  EXPECT_EQ(h.p99_ns(), 0);
  EXPECT_EQ(h.max_ns(), 0);
}

TEST(LatencyHistogram, BinsAreMonotonicAndContiguous) {
  for (int b = 1; b < H::kBins; ++b) ASSERT_LT(H::bin_lower(b - 1), H::bin_lower(b)) << b;
  for (int b = 0; b < H::kBins; ++b) ASSERT_EQ(H::bin_of(H::bin_lower(b)), b) << b;
  for (int b = 1; b < H::kBins - 1; ++b) ASSERT_EQ(H::bin_of(H::bin_lower(b + 1) - 1), b) << b;
  EXPECT_EQ(H::bin_of(0), 0);
  EXPECT_EQ(H::bin_of(999), 0);
  EXPECT_EQ(H::bin_of(std::int64_t{20} * 1'000'000'000), H::kBins - 1);
  // Relative bin width never exceeds 1/16 above 1 us.
  for (int b = 1; b < H::kBins - 1; ++b) {
    const double lo = static_cast<double>(H::bin_lower(b));
    const double w = static_cast<double>(H::bin_lower(b + 1)) - lo;
    ASSERT_LE(w / lo, 1.0 / 16.0 + 1e-12) << b;
  }
}

TEST(LatencyHistogram, PercentilesOfUniformMilliseconds) {
  H h;
  // 1, 2, ..., 1000 ms: p50 = 500 ms, p99 = 990 ms.
  for (int ms = 1; ms <= 1000; ++ms) h.record(std::int64_t{ms} * 1'000'000);
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_NEAR(static_cast<double>(h.p50_ns()), 500e6, 500e6 * 0.035);
  EXPECT_NEAR(static_cast<double>(h.p99_ns()), 990e6, 990e6 * 0.035);
  EXPECT_EQ(h.max_ns(), 1'000'000'000);
  EXPECT_EQ(h.min_ns(), 1'000'000);
  EXPECT_NEAR(h.mean_ns(), 500.5e6, 1.0);
}

TEST(LatencyHistogram, TailIsSeenNotAveragedAway) {
  H h;
  for (int i = 0; i < 980; ++i) h.record(2'000'000);  // 2 ms
  for (int i = 0; i < 20; ++i) h.record(80'000'000);  // 80 ms
  EXPECT_NEAR(static_cast<double>(h.p50_ns()), 2e6, 2e6 * 0.035);
  EXPECT_NEAR(static_cast<double>(h.p99_ns()), 80e6, 80e6 * 0.035);
  EXPECT_EQ(h.max_ns(), 80'000'000);
}

TEST(LatencyHistogram, SingleValueIsExact) {
  H h;
  h.record(12'345'678);
  EXPECT_EQ(h.p50_ns(), 12'345'678);  // clamped to [min, max]
  EXPECT_EQ(h.p99_ns(), 12'345'678);
}

TEST(LatencyHistogram, OverflowAndNegativeAreClamped) {
  H h;
  h.record(-5);
  h.record(std::int64_t{60} * 1'000'000'000);
  EXPECT_EQ(h.count(), 2u);
  EXPECT_EQ(h.min_ns(), 0);
  EXPECT_EQ(h.max_ns(), std::int64_t{60} * 1'000'000'000);
  EXPECT_EQ(h.percentile_ns(1.0), std::int64_t{60} * 1'000'000'000);
}

TEST(LatencyHistogram, MergeAndReset) {
  H a, b;
  for (int i = 0; i < 100; ++i) a.record(1'000'000);
  for (int i = 0; i < 100; ++i) b.record(9'000'000);
  a.merge(b);
  EXPECT_EQ(a.count(), 200u);
  EXPECT_EQ(a.min_ns(), 1'000'000);
  EXPECT_EQ(a.max_ns(), 9'000'000);
  EXPECT_NEAR(static_cast<double>(a.percentile_ns(0.75)), 9e6, 9e6 * 0.035);
  a.reset();
  EXPECT_EQ(a.count(), 0u);
  EXPECT_EQ(a.max_ns(), 0);
}
