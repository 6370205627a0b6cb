// LookupTable: exact at the grid nodes, converging under refinement, and its
// error against exact evaluation reported for every FCL file with <= 3
// inputs (the numbers bench_fuzzy prints beside its speed).
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <thread>

#include "rapport/perception/fuzzy/fcl.hpp"
#include "rapport/perception/fuzzy/lookup_table.hpp"
#include "test_support.hpp"

namespace rf = rapport::fuzzy;
namespace rt = rapport::fuzzy::testing;

namespace {

struct Error {
  double max = 0.0, mean = 0.0;
  std::size_t nan_mismatch = 0;
};

// Random inputs inside the grid; every output pooled.
Error error_of(const rf::Engine& e, const rf::LookupTable& lut, std::size_t n, unsigned seed = 7) {
  std::mt19937_64 rng(seed);
  rf::Workspace ws = e.make_workspace();
  std::vector<double> in(e.inputs().size()), a(e.outputs().size()), b(e.outputs().size());
  Error err;
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t i = 0; i < in.size(); ++i) {
      const auto [lo, hi] = rt::input_span(e.inputs()[i]);
      const auto& v = e.inputs()[i];
      in[i] = std::uniform_real_distribution<double>(std::isfinite(v.minimum) ? v.minimum : lo,
                                                     std::isfinite(v.maximum) ? v.maximum : hi)(rng);
    }
    (void)e.evaluate(in, a, ws);
    (void)lut.evaluate(in, b);
    for (std::size_t o = 0; o < a.size(); ++o) {
      if (std::isnan(a[o]) || std::isnan(b[o])) {
        err.nan_mismatch += std::isnan(a[o]) != std::isnan(b[o]);
        continue;
      }
      const double d = std::abs(a[o] - b[o]);
      err.max = std::max(err.max, d), sum += d, ++count;
    }
  }
  err.mean = count ? sum / static_cast<double>(count) : 0.0;
  return err;
}

}  // namespace

TEST(LookupTable, ErrorAgainstExactEvaluationPerFile) {
  std::printf("%-22s %3s %6s %11s %11s %11s %11s %6s\n", "system", "in", "nodes", "max@17", "mean@17", "max@33",
              "mean@33", "nan");
  std::size_t tested = 0;
  for (const auto& file : rt::fcl_files()) {
    SCOPED_TRACE(file.string());
    auto e = rf::load_fcl(file.string());
    ASSERT_TRUE(e) << e.message();
    if (e->inputs().size() > rf::LookupTable::kMaxInputs) {
      EXPECT_FALSE(rf::LookupTable::build(e.value()));
      continue;
    }
    auto coarse = rf::LookupTable::build(e.value(), 17);
    auto fine = rf::LookupTable::build(e.value(), 33);
    ASSERT_TRUE(coarse) << coarse.message();
    ASSERT_TRUE(fine) << fine.message();
    const Error ec = error_of(e.value(), coarse.value(), 10000);
    const Error ef = error_of(e.value(), fine.value(), 10000);
    std::printf("%-22s %3zu %6zu %11.3g %11.3g %11.3g %11.3g %6zu\n", file.stem().c_str(), e->inputs().size(),
                fine->node_count(), ec.max, ec.mean, ef.max, ef.mean, ef.nan_mismatch);
    // Refining the grid must not make it worse on average.
    EXPECT_LE(ef.mean, ec.mean + 1e-12);
    ++tested;
  }
  EXPECT_GE(tested, 10u);
}

TEST(LookupTable, ExactAtNodesAndClampsLikeTheEngine) {
  auto e = rf::load_fcl(RAPPORT_SOURCE_DIR "/config/fuzzy/FSFI.fcl");
  if (!e) GTEST_SKIP() << e.message();
  auto lut = rf::LookupTable::build(e.value(), std::vector<int>{5, 9});
  ASSERT_TRUE(lut) << lut.message();
  EXPECT_EQ(lut->node_count(), 45u);
  rf::Workspace ws = e->make_workspace();
  const auto& a = e->inputs()[0];
  const auto& b = e->inputs()[1];
  std::vector<double> x(1), y(1);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 9; ++j) {
      const double in[2] = {i == 4 ? a.maximum : a.minimum + i * (a.maximum - a.minimum) / 4,
                            j == 8 ? b.maximum : b.minimum + j * (b.maximum - b.minimum) / 8};
      EXPECT_EQ(e->evaluate(in, x, ws), rf::EvalStatus::ok);
      EXPECT_EQ(lut->evaluate(in, y), rf::EvalStatus::ok);
      EXPECT_NEAR(x[0], y[0], 1e-12) << i << "," << j;
    }
  // Halfway between two nodes along one axis: the mean of the two.
  const double n0[2] = {a.minimum, b.minimum}, n1[2] = {a.minimum, b.minimum + (b.maximum - b.minimum) / 8};
  const double mid[2] = {a.minimum, 0.5 * (n0[1] + n1[1])};
  std::vector<double> y0(1), y1(1);
  (void)lut->evaluate(n0, y0);
  (void)lut->evaluate(n1, y1);
  (void)lut->evaluate(mid, y);
  EXPECT_NEAR(y[0], 0.5 * (y0[0] + y1[0]), 1e-12);
  // Out of range is clamped, NaN rejected, bad sizes refused.
  const double high[2] = {a.maximum + 10, b.maximum + 10}, top[2] = {a.maximum, b.maximum};
  EXPECT_EQ(lut->evaluate(high, y), rf::EvalStatus::clamped);
  (void)lut->evaluate(top, y0);
  EXPECT_EQ(y[0], y0[0]);
  const double nan_in[2] = {std::nan(""), 0.0};
  EXPECT_EQ(lut->evaluate(nan_in, y), rf::EvalStatus::rejected_nan);
  EXPECT_TRUE(std::isnan(y[0]));
  EXPECT_EQ(lut->evaluate(std::span<const double>(high, 1), y), rf::EvalStatus::bad_arguments);
  EXPECT_FALSE(rf::LookupTable::build(e.value(), 1));
}

TEST(LookupTable, SharedAcrossThreads) {
  auto e = rf::load_fcl(RAPPORT_SOURCE_DIR "/config/fuzzy/FSRI.fcl");
  if (!e) GTEST_SKIP() << e.message();
  const auto lut = rf::LookupTable::build(e.value(), 9);
  ASSERT_TRUE(lut) << lut.message();
  const auto inputs = rt::input_vectors(e.value(), 2000);
  auto run = [&](std::vector<double>& results) {
    std::vector<double> out(lut->output_count());
    for (const auto& in : inputs) {
      (void)lut->evaluate(in, out);
      results.insert(results.end(), out.begin(), out.end());
    }
  };
  std::vector<double> serial, t1, t2;
  run(serial);
  std::thread a([&] { run(t1); }), b([&] { run(t2); });
  a.join(), b.join();
  ASSERT_EQ(serial.size(), t1.size());
  ASSERT_EQ(serial.size(), t2.size());
  for (std::size_t i = 0; i < serial.size(); ++i) {
    if (std::isnan(serial[i])) continue;
    EXPECT_EQ(serial[i], t1[i]);
    EXPECT_EQ(serial[i], t2[i]);
  }
}
