#include <gtest/gtest.h>

#include "rapport/perception/fuzzy/blend.hpp"
#include "rapport/perception/fuzzy/explain.hpp"
#include "rapport/perception/fuzzy/fcl.hpp"

namespace rf = rapport::fuzzy;

namespace {
rf::Engine fixture(const char* name) {
  auto e = rf::load_fcl(std::string(RAPPORT_SOURCE_DIR "/tests/fuzzy/data/") + name);
  EXPECT_TRUE(e) << e.message();
  return std::move(e).value();
}
}  // namespace

TEST(Explain, RuleStrengthsAndAggregatedSet) {
  const rf::Engine e = fixture("mamdani_min_max.fcl");
  const std::vector<double> in = {1.2, 10.0, 0.5};
  auto ex = rf::explain(e, in);
  ASSERT_TRUE(ex) << ex.message();
  ASSERT_EQ(ex->rules.size(), 6u);
  // Rule 1: close(1.2) = (2 - 1.2) / 1.5, front(10) = exp(-100 / 800).
  const double close = 0.8 / 1.5, front = std::exp(-100.0 / 800.0);
  EXPECT_NEAR(ex->rules[0].strength, std::min(close, front), 1e-12);
  EXPECT_TRUE(ex->rules[0].fired);
  EXPECT_FALSE(ex->rules[2].fired);
  EXPECT_EQ(ex->rules[0].text, "if distance is close and angle is front then interest is high");
  ASSERT_EQ(ex->outputs.size(), 1u);
  const auto& o = ex->outputs[0];
  ASSERT_EQ(o.aggregated.size(), 100u);
  // The sampled set re-integrated is the sampled centroid the engine gave.
  double num = 0, den = 0;
  for (const auto& k : o.aggregated) num += k.x * k.y, den += k.y;
  EXPECT_NEAR(num / den, o.value, 1e-12);
  rf::Workspace ws = e.make_workspace();
  double out[1];
  (void)e.evaluate(in, out, ws);
  EXPECT_EQ(out[0], o.value);
  EXPECT_FALSE(o.used_default);
  EXPECT_FALSE(rf::explain(e, std::vector<double>{1.0}));
  EXPECT_FALSE(rf::explain(e, std::vector<double>{1.0, std::nan(""), 0.0}));
}

TEST(Explain, WeightedAverageShowsSingletons) {
  const rf::Engine e = fixture("sugeno_cogs.fcl");
  auto ex = rf::explain(e, std::vector<double>{1.0, 0.9});
  ASSERT_TRUE(ex) << ex.message();
  double num = 0, den = 0;
  for (const auto& k : ex->outputs[0].aggregated) num += k.x * k.y, den += k.y;
  EXPECT_NEAR(num / den, ex->outputs[0].value, 1e-12);
}

TEST(Blend, Formulas) {
  EXPECT_DOUBLE_EQ(rf::blend(0.25, 0.8, 0.75, 0.4), 0.25 * 0.8 + 0.75 * 0.4);
  // A NaN ("no rule fired") with zero weight is ignored, with weight it shows.
  EXPECT_DOUBLE_EQ(rf::blend(0.0, std::nan(""), 1.0, 0.4), 0.4);
  EXPECT_TRUE(std::isnan(rf::blend(0.5, std::nan(""), 0.5, 0.4)));
  EXPECT_DOUBLE_EQ(rf::normalized_blend(0.2, 1.0, 0.2, 0.0), 0.5);
  EXPECT_TRUE(std::isnan(rf::normalized_blend(0.0, 1.0, 0.0, 0.0)));
  EXPECT_EQ(rf::max_defined(0.3, 0.7), 0.7);
  EXPECT_EQ(rf::max_defined(std::nan(""), 0.7), 0.7);
  EXPECT_EQ(rf::max_defined(0.3, std::nan("")), 0.3);
  EXPECT_TRUE(std::isnan(rf::max_defined(std::nan(""), std::nan(""))));
}

TEST(Blend, DistanceBlendUsesTheEnginesTerms) {
  const rf::Engine e = fixture("sugeno_cogs.fcl");
  auto b = rf::DistanceBlend::from(e, "distance", "close", "far");
  ASSERT_TRUE(b) << b.message();
  // d = 1.75: close = far = 0.5 (ramps 2.5->1 and 1->2.5).
  EXPECT_NEAR(b.value()(1.75, 0.9, 0.1), 0.5 * 0.9 + 0.5 * 0.1, 1e-12);
  EXPECT_NEAR(b.value()(0.6, 0.9, 0.1), 0.9, 1e-12);
  EXPECT_NEAR(b.value()(4.0, 0.9, 0.1), 0.1, 1e-12);
  EXPECT_FALSE(rf::DistanceBlend::from(e, "nope", "close", "far"));
  EXPECT_FALSE(rf::DistanceBlend::from(e, "distance", "close", "medium"));
}
