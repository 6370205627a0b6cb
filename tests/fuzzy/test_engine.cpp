#include <gtest/gtest.h>

#include <thread>

#include "rapport/perception/fuzzy/fcl.hpp"
#include "test_support.hpp"

namespace rf = rapport::fuzzy;

namespace {

// One input x on [0, 1] and one output y on [0, 1], rules and terms given.
std::string system(const std::string& y_terms, const std::string& method, const std::string& ops,
                   const std::string& rules, const std::string& extra_default = "nan") {
  return "FUNCTION_BLOCK t\nVAR_INPUT x : REAL; END_VAR\nVAR_OUTPUT y : REAL; END_VAR\n"
         "FUZZIFY x RANGE := (0 .. 1); TERM lo := Ramp 1 0; TERM hi := Ramp 0 1; TERM all := Rectangle 0 1; END_FUZZIFY\n"
         "DEFUZZIFY y RANGE := (0 .. 1); " +
         y_terms + " METHOD : " + method + "; DEFAULT := " + extra_default + "; END_DEFUZZIFY\nRULEBLOCK r " + ops +
         " " + rules + " END_RULEBLOCK\nEND_FUNCTION_BLOCK\n";
}

rf::Engine make(const std::string& text, rf::Integration mode = rf::Integration::exact, int resolution = 100) {
  auto e = rf::parse_fcl(text, "test", {mode, resolution});
  EXPECT_TRUE(e) << e.message();
  return std::move(e).value();
}

double eval1(const rf::Engine& e, double x, rf::EvalStatus* st = nullptr) {
  rf::Workspace ws = e.make_workspace();
  double in[1] = {x}, out[1] = {0};
  const rf::EvalStatus s = e.evaluate(in, out, ws);
  if (st) *st = s;
  return out[0];
}

}  // namespace

TEST(Engine, ExactCentroidOfClippedRamp) {
  // y = up(y) clipped at mu_all(x) = 1: centroid of y on [0,1] is 2/3.
  const auto e = make(system("TERM up := Ramp 0 1;", "COG", "AND : MIN; ACT : MIN;",
                             "RULE 1 : IF x IS all THEN y IS up;"));
  EXPECT_NEAR(eval1(e, 0.3), 2.0 / 3.0, 1e-12);
  // Clipped at 0.5 (x = 0.5 through `hi`): min(y, 0.5) has centroid 0.229167/0.375.
  const auto c = make(system("TERM up := Ramp 0 1;", "COG", "ACT : MIN;", "RULE 1 : IF x IS hi THEN y IS up;"));
  EXPECT_NEAR(eval1(c, 0.5), (1.0 / 24 + 0.1875) / 0.375, 1e-12);
  // Product implication scales, so the centroid stays 2/3.
  const auto p = make(system("TERM up := Ramp 0 1;", "COG", "ACT : PROD;", "RULE 1 : IF x IS hi THEN y IS up;"));
  EXPECT_NEAR(eval1(p, 0.5), 2.0 / 3.0, 1e-12);
}

TEST(Engine, SampledCentroidIsMidpointSum) {
  const auto e = make(system("TERM up := Ramp 0 1;", "COG", "ACT : MIN;", "RULE 1 : IF x IS all THEN y IS up;"),
                      rf::Integration::sampled, 100);
  double num = 0, den = 0;
  for (int i = 0; i < 100; ++i) {
    const double x = (i + 0.5) / 100;
    num += x * x, den += x;
  }
  EXPECT_NEAR(eval1(e, 0.3), num / den, 1e-15);
  EXPECT_GT(std::abs(num / den - 2.0 / 3.0), 1e-5);  // the two modes really differ
}

TEST(Engine, BisectorAndMaxima) {
  const auto b = make(system("TERM up := Ramp 0 1;", "COA", "", "RULE 1 : IF x IS all THEN y IS up;"));
  EXPECT_NEAR(eval1(b, 0.2), std::sqrt(0.5), 1e-12);
  const std::string trap = "TERM t := Trapezoid 0.1 0.3 0.5 0.9;";
  // Clipped at 0.5: plateau [0.2, 0.7].
  EXPECT_NEAR(eval1(make(system(trap, "MM", "", "RULE 1 : IF x IS hi THEN y IS t;")), 0.5), 0.45, 1e-12);
  EXPECT_NEAR(eval1(make(system(trap, "LM", "", "RULE 1 : IF x IS hi THEN y IS t;")), 0.5), 0.2, 1e-12);
  EXPECT_NEAR(eval1(make(system(trap, "RM", "", "RULE 1 : IF x IS hi THEN y IS t;")), 0.5), 0.7, 1e-12);
  // Sampled maxima land on midpoints of the samples.
  const auto s = make(system(trap, "LM", "", "RULE 1 : IF x IS hi THEN y IS t;"), rf::Integration::sampled, 10);
  EXPECT_NEAR(eval1(s, 0.5), 0.25, 1e-12);
}

TEST(Engine, BoundedSumAggregation) {
  // Two full-height rules on the same term: bounded sum caps at 1, so the
  // set is the term itself; with MAX the same. One rule at 0.5 twice: 1.0.
  const std::string terms = "TERM a := Triangle 0 0 1; TERM b := Ramp 0.5 1;";
  const std::string two = "RULE 1 : IF x IS hi THEN y IS a; RULE 2 : IF x IS hi THEN y IS a;";
  const auto e = make(system(terms, "COG", "ACT : PROD;", two));
  const auto bsum = make(system(terms + " ACCU : BSUM;", "COG", "ACT : PROD;", two));
  // Both shapes are the same triangle (scaled), so the centroids agree: 1/3.
  EXPECT_NEAR(eval1(e, 0.5), 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(eval1(bsum, 0.5), 1.0 / 3.0, 1e-12);
  // With a and b overlapping under BSUM the overlap adds up (capped at 1).
  const std::string ab = system(terms, "COG", "ACT : MIN; ACCU : BSUM;",
                                "RULE 1 : IF x IS all THEN y IS a; RULE 2 : IF x IS all THEN y IS b;");
  const auto s = make(ab, rf::Integration::sampled, 1000);
  const auto x = make(ab, rf::Integration::exact);
  EXPECT_NEAR(eval1(s, 0.5), eval1(x, 0.5), 1e-5);
}

TEST(Engine, WeightedAverageAndDefault) {
  const std::string text =
      "FUNCTION_BLOCK t VAR_INPUT x : REAL; END_VAR VAR_OUTPUT y : REAL; END_VAR\n"
      "FUZZIFY x RANGE := (0 .. 1); TERM lo := Ramp 0.6 0; TERM hi := Ramp 0.4 1; END_FUZZIFY\n"
      "DEFUZZIFY y TERM zero := 0; TERM one := 1; METHOD : COGS; DEFAULT := 7; END_DEFUZZIFY\n"
      "RULEBLOCK r RULE 1 : IF x IS lo THEN y IS zero; RULE 2 : IF x IS hi THEN y IS one WITH 0.5; END_RULEBLOCK\n"
      "END_FUNCTION_BLOCK";
  const auto e = make(text);
  // x = 0.5: lo = 1/6, hi = 1/6 * 0.5 -> (0 * 1/6 + 1 * 1/12) / (1/4) = 1/3.
  EXPECT_NEAR(eval1(e, 0.5), 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(eval1(e, 1.0), 1.0, 1e-12);
  // Nothing fires between the two ramps' feet: DEFAULT.
  const auto gap = make(std::string(text).replace(text.find("Ramp 0.4 1"), 10, "Ramp 0.8 1"));
  EXPECT_EQ(eval1(gap, 0.7), 7.0);
  const auto nan_default = make(system("TERM a := Triangle 0 0 1;", "COG", "", "RULE 1 : IF x IS lo THEN y IS a;"));
  EXPECT_TRUE(std::isnan(eval1(nan_default, 1.0)));
}

TEST(Engine, OperatorsNotWeightAndPrecedence) {
  const std::string text =
      "FUNCTION_BLOCK t VAR_INPUT a : REAL; b : REAL; c : REAL; END_VAR VAR_OUTPUT y : REAL; END_VAR\n"
      "FUZZIFY a RANGE := (0 .. 1); TERM t := Ramp 0 1; END_FUZZIFY\n"
      "FUZZIFY b RANGE := (0 .. 1); TERM t := Ramp 0 1; END_FUZZIFY\n"
      "FUZZIFY c RANGE := (0 .. 1); TERM t := Ramp 0 1; END_FUZZIFY\n"
      "DEFUZZIFY y TERM one := 1; METHOD : COGS; END_DEFUZZIFY\n"
      "RULEBLOCK r AND : PROD; OR : ASUM;\n"
      "RULE 1 : IF a IS t OR b IS t AND c IS t THEN y IS one;\n"
      "RULE 2 : IF (a IS t OR b IS t) AND c IS NOT t THEN y IS one WITH 0.5;\n"
      "END_RULEBLOCK END_FUNCTION_BLOCK";
  const auto e = make(text);
  rf::Workspace ws = e.make_workspace();
  const double in[3] = {0.2, 0.5, 0.4};
  double out[1];
  ASSERT_EQ(e.evaluate(in, out, ws), rf::EvalStatus::ok);
  const double bc = 0.5 * 0.4;  // AND binds tighter than OR
  EXPECT_NEAR(ws.rule_strengths()[0], 0.2 + bc - 0.2 * bc, 1e-15);
  const double ab = 0.2 + 0.5 - 0.1;
  EXPECT_NEAR(ws.rule_strengths()[1], 0.5 * ab * (1 - 0.4), 1e-15);
}

TEST(Engine, NaNRejectedAndOutOfRangeClamped) {
  const auto e = make(system("TERM up := Ramp 0 1;", "COG", "", "RULE 1 : IF x IS hi THEN y IS up;"));
  rf::Workspace ws = e.make_workspace();
  double out[1] = {0};
  const double nan_in[1] = {std::nan("")};
  EXPECT_EQ(e.evaluate(nan_in, out, ws), rf::EvalStatus::rejected_nan);
  EXPECT_TRUE(std::isnan(out[0]));
  EXPECT_EQ(ws.rejected, 1u);
  const double high[1] = {3.0}, one[1] = {1.0};
  EXPECT_EQ(e.evaluate(high, out, ws), rf::EvalStatus::clamped);
  EXPECT_TRUE(ws.last_clamped);
  EXPECT_EQ(ws.clamped_inputs, 1u);
  const double clamped = out[0];
  EXPECT_EQ(e.evaluate(one, out, ws), rf::EvalStatus::ok);
  EXPECT_FALSE(ws.last_clamped);
  EXPECT_EQ(out[0], clamped);
  EXPECT_EQ(ws.evaluations, 3u);
}

TEST(Engine, BadArgumentsRefused) {
  const auto e = make(system("TERM up := Ramp 0 1;", "COG", "", "RULE 1 : IF x IS hi THEN y IS up;"));
  auto other = make(system("TERM up := Ramp 0 1;", "COG", "", "RULE 1 : IF x IS hi THEN y IS up;"));
  rf::Workspace ws = other.make_workspace();
  double in[2] = {0.5, 0.5}, out[1];
  EXPECT_EQ(e.evaluate(std::span<const double>(in, 1), out, ws), rf::EvalStatus::bad_arguments);
  rf::Workspace mine = e.make_workspace();
  EXPECT_EQ(e.evaluate(in, out, mine), rf::EvalStatus::bad_arguments);
  ASSERT_TRUE(other.set_resolution(50));
  EXPECT_EQ(other.evaluate(std::span<const double>(in, 1), out, ws), rf::EvalStatus::bad_arguments);
}

TEST(Engine, ExactAndSampledConvergeOnFixtures) {
  for (const auto& file : rapport::fuzzy::testing::fcl_files()) {
    const std::string text = rapport::fuzzy::testing::read_text(file);
    const auto exact = make(text, rf::Integration::exact);
    const auto fine = make(text, rf::Integration::sampled, 50000);
    rf::Workspace we = exact.make_workspace(), wf = fine.make_workspace();
    std::vector<double> a(exact.outputs().size()), b(a.size());
    for (const auto& in : rapport::fuzzy::testing::input_vectors(exact, 300)) {
      ASSERT_NE(exact.evaluate(in, a, we), rf::EvalStatus::bad_arguments);
      ASSERT_NE(fine.evaluate(in, b, wf), rf::EvalStatus::bad_arguments);
      for (std::size_t o = 0; o < a.size(); ++o) {
        const auto d = exact.outputs()[o].defuzzifier;
        if (d != rf::Defuzzifier::centroid && d != rf::Defuzzifier::bisector) continue;
        if (std::isnan(a[o]) && std::isnan(b[o])) continue;
        EXPECT_NEAR(a[o], b[o], 1e-4) << file << " " << exact.outputs()[o].name;
      }
    }
  }
}

TEST(Engine, ConstEngineSharedAcrossThreads) {
  const auto files = rapport::fuzzy::testing::fcl_files();
  ASSERT_FALSE(files.empty());
  const auto e = make(rapport::fuzzy::testing::read_text(files.front()), rf::Integration::sampled);
  const auto inputs = rapport::fuzzy::testing::input_vectors(e, 2000);
  auto run = [&](std::vector<double>& results) {
    rf::Workspace ws = e.make_workspace();
    std::vector<double> out(e.outputs().size());
    for (const auto& in : inputs) {
      (void)e.evaluate(in, out, ws);
      results.insert(results.end(), out.begin(), out.end());
    }
  };
  std::vector<double> serial, t1, t2;
  run(serial);
  std::thread a([&] { run(t1); }), b([&] { run(t2); });
  a.join(), b.join();
  ASSERT_EQ(serial.size(), t1.size());
  for (std::size_t i = 0; i < serial.size(); ++i) {
    if (std::isnan(serial[i])) continue;
    EXPECT_EQ(serial[i], t1[i]);
    EXPECT_EQ(serial[i], t2[i]);
  }
}
