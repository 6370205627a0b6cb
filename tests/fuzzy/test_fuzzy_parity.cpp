// Parity with fuzzylite 6.0 on every FCL file of config/fuzzy and on our
// fixtures: >= 10 000 random inputs plus every term's peak and corner points.
// Sampled mode must agree within 1e-3 (it is built to agree to ~1e-12); the
// exact mode is reported against fuzzylite at the same resolution and
// checked against fuzzylite at a fine resolution.
#include <gtest/gtest.h>

#include <cstdio>

#include "fuzzylite_peer.hpp"
#include "rapport/perception/fuzzy/fcl.hpp"
#include "test_support.hpp"

namespace rf = rapport::fuzzy;
namespace rt = rapport::fuzzy::testing;

namespace {

struct Stats {
  double max = 0.0, sum = 0.0;
  std::size_t n = 0, nan_mismatch = 0;
  void add(double a, double b) {
    if (std::isnan(a) || std::isnan(b)) {
      if (std::isnan(a) != std::isnan(b)) ++nan_mismatch;
      return;
    }
    const double d = std::abs(a - b);
    max = std::max(max, d), sum += d, ++n;
  }
  double mean() const { return n ? sum / static_cast<double>(n) : 0.0; }
};

// Compares `ours` (in `mode`, at `resolution`) with fuzzylite on `inputs`.
std::vector<Stats> compare(const std::string& text, const std::filesystem::path& file, rf::Integration mode,
                           int resolution, const std::vector<std::vector<double>>& inputs,
                           std::vector<std::string>* notes) {
  auto ours = rf::parse_fcl(text, file.string(), {mode, resolution});
  EXPECT_TRUE(ours) << ours.message();
  if (!ours) return {};
  std::string error;
  auto fle = rt::load_fuzzylite(rt::adapt_for_fuzzylite(text, notes), ours.value(), &error, notes);
  EXPECT_TRUE(fle) << file << ": " << error;
  if (!fle) return {};
  rf::Workspace ws = ours->make_workspace();
  std::vector<Stats> stats(ours->outputs().size());
  std::vector<double> a(ours->outputs().size()), b;
  for (const auto& in : inputs) {
    EXPECT_NE(ours->evaluate(in, a, ws), rf::EvalStatus::bad_arguments);
    rt::evaluate_fuzzylite(*fle, in, b);
    for (std::size_t o = 0; o < a.size(); ++o) stats[o].add(a[o], b[o]);
  }
  return stats;
}

}  // namespace

TEST(FuzzyliteParity, EveryFileEveryOutput) {
  const auto files = rt::fcl_files();
  ASSERT_FALSE(files.empty());
  std::printf("%-28s %-14s %-5s %12s %12s %12s %12s %12s %7s\n", "system", "output", "meth", "sampled.max",
              "sampled.mean", "exact.max", "exact.mean", "exact~fine", "n");
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    const std::string text = rt::read_text(file);
    auto ours = rf::parse_fcl(text, file.string());
    ASSERT_TRUE(ours) << ours.message();
    const auto inputs = rt::input_vectors(ours.value(), 10000);
    std::vector<std::string> notes;
    const auto sampled = compare(text, file, rf::Integration::sampled, 100, inputs, &notes);
    const auto exact = compare(text, file, rf::Integration::exact, 100, inputs, nullptr);
    // fuzzylite at a fine resolution approaches the exact integral.
    std::vector<std::vector<double>> few(inputs.begin(), inputs.begin() + 300);
    const auto fine = compare(text, file, rf::Integration::exact, 20000, few, nullptr);
    ASSERT_EQ(sampled.size(), ours->outputs().size());
    for (std::size_t o = 0; o < sampled.size(); ++o) {
      const auto& v = ours->outputs()[o];
      std::printf("%-28s %-14s %-5s %12.3g %12.3g %12.3g %12.3g %12.3g %7zu\n", file.stem().c_str(), v.name.c_str(),
                  rf::to_string(v.defuzzifier), sampled[o].max, sampled[o].mean(), exact[o].max, exact[o].mean(),
                  fine[o].max, sampled[o].n);
      EXPECT_LE(sampled[o].max, 1e-3) << v.name;
      EXPECT_EQ(sampled[o].nan_mismatch, 0u) << v.name;
      // Maxima defuzzifiers jump between plateaus; the others converge.
      const bool integral = v.defuzzifier == rf::Defuzzifier::centroid || v.defuzzifier == rf::Defuzzifier::bisector;
      if (integral) {
        EXPECT_LE(fine[o].max, 1e-3) << v.name << " (exact vs fuzzylite at resolution 20000)";
      }
    }
    for (const auto& n : notes) std::printf("  note %s: %s\n", file.stem().c_str(), n.c_str());
  }
}
