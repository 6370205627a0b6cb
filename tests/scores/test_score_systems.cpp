// The scores' formulas around config/fuzzy's rule bases (perception/scores):
// Eq. 4.1-4.2 (attention), the Interest system, Eq. 5.7 (HR blended by
// distance, 0 beyond d_max), max(RAP, RAM), and the checks init() makes of a
// user's rule bases. The expected values are config/fuzzy/README.md's
// sanity table (fuzzylite 6.0's outputs for the same files).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "rapport/perception/scores/score_systems.hpp"
#include "rapport/realtime/alloc_counter.hpp"

using namespace rapport::perception::scores;
namespace fs = std::filesystem;

namespace {

ScoreSystems loaded() {
  ScoreSystems s;
  const auto st = s.init("");
  EXPECT_TRUE(st) << st.message();
  return s;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A copy of config/fuzzy in a temporary directory, for damaging one file.
fs::path fuzzy_copy(const std::string& tag) {
  fs::path dir = fs::temp_directory_path() / ("rapport-scores-" + tag);
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const auto& e : fs::directory_iterator(RAPPORT_SOURCE_DIR "/config/fuzzy"))
    if (e.path().extension() == ".fcl") fs::copy_file(e.path(), dir / e.path().filename());
  return dir;
}

}  // namespace

TEST(Attention, TheClassAsANumberAndAnUnseenFaceAsTurnedAway) {
  EXPECT_EQ(svm_out(0), 1.0);
  EXPECT_EQ(svm_out(1), 0.5);
  EXPECT_EQ(svm_out(2), 0.0);
  EXPECT_EQ(svm_out(-1), 0.0);
}

TEST(Attention, SmoothingStartsAtTheFirstValueAndForgetsGeometrically) {
  Smoothed hp;
  EXPECT_EQ(hp.value(), 0.0);
  EXPECT_EQ(hp.update(1.0, 0.8), 1.0);  // "the initial value for HP is the first value of SVMOut"
  EXPECT_NEAR(hp.update(0.0, 0.8), 0.8, 1e-12);
  EXPECT_NEAR(hp.update(0.0, 0.8), 0.64, 1e-12);
  hp.reset();
  EXPECT_EQ(hp.value(), 0.0);
  EXPECT_EQ(hp.update(0.5, 0.8), 0.5);
}

TEST(ScoreSystems, InterestIsTheRuleBaseOfSection412) {
  ScoreSystems s = loaded();
  EXPECT_NEAR(s.interest(1, 0.5, 0), 1.0, 1e-3);
  EXPECT_NEAR(s.interest(1, 0.5, 25), 0.75, 1e-3);
  EXPECT_NEAR(s.interest(1, 0.5, -25), 0.75, 1e-3);
  EXPECT_NEAR(s.interest(1, 5, 0), 0.5, 1e-3);
  EXPECT_NEAR(s.interest(0.5, 0.5, 0), 0.75, 1e-3);
  EXPECT_NEAR(s.interest(0, 0.5, 0), 0.25, 1e-3);
  EXPECT_NEAR(s.interest(0, 5, 25), 0.0, 1e-3);
  // Outside the ranges the nearest end holds (the engine clamps).
  EXPECT_NEAR(s.interest(1, 0.3, -40), s.interest(1, 0.5, -25), 1e-9);
}

TEST(ScoreSystems, HumanResponseIsFlfs2CloseFlfs1FarAndTheBlendBetween) {
  ScoreSystems s = loaded();
  // Looking, waving, unoccluded, smiling: both systems give 1.
  ResponseInputs all{1, 1, 1, 1, 3.0};
  EXPECT_NEAR(s.human_response(all).hr, 1.0, 1e-3);
  // Looking and smiling, arms down: FLFS2 (1,1) = 1, FLFS1 (1,0,0) = 0.5.
  ResponseInputs in{1, 1, 0, 1, 0.8};
  Response close = s.human_response(in);
  EXPECT_NEAR(close.hrfs2, 1.0, 1e-3);
  EXPECT_NEAR(close.hrfs1, 0.5, 1e-3);
  EXPECT_EQ(close.weight_close, 1.0);
  EXPECT_EQ(close.weight_far, 0.0);
  EXPECT_NEAR(close.hr, 1.0, 1e-3);
  in.distance_m = 3.0;
  EXPECT_NEAR(s.human_response(in).hr, 0.5, 1e-3);  // too far to see a smile
  in.distance_m = 1.5;                              // halfway between alpha and beta
  const Response mid = s.human_response(in);
  EXPECT_NEAR(mid.weight_close, 0.5, 1e-9);
  EXPECT_NEAR(mid.weight_far, 0.5, 1e-9);
  EXPECT_NEAR(mid.hr, 0.5 * mid.hrfs2 + 0.5 * mid.hrfs1, 1e-9);
  in.distance_m = 1.2;
  const Response near = s.human_response(in);
  EXPECT_NEAR(near.weight_close, 0.8, 1e-9);
  EXPECT_NEAR(near.hr, 0.8 * near.hrfs2 + 0.2 * near.hrfs1, 1e-9);
}

TEST(ScoreSystems, OcclusionLowersTheFarResponse) {
  ScoreSystems s = loaded();
  ResponseInputs in{1, 0, 1, 1, 3.0};
  const double clear = s.human_response(in).hr;
  in.non_occluded = 0.0;  // Table 5.1: High, High, High occlusion -> H
  const double hidden = s.human_response(in).hr;
  EXPECT_NEAR(clear, 1.0, 1e-3);
  EXPECT_NEAR(hidden, 0.75, 1e-3);
}

TEST(ScoreSystems, NoResponseBeyondDmaxOrWithoutADistance) {
  ScoreSystems s = loaded();
  EXPECT_EQ(s.d_max_m(), 5.0);  // SLFS' DistancePerson range end, the thesis' d_max
  ResponseInputs in{1, 1, 1, 1, 4.99};
  EXPECT_GT(s.human_response(in).hr, 0.9);
  in.distance_m = 5.01;
  EXPECT_EQ(s.human_response(in).hr, 0.0);
  in.distance_m = 0.0;
  EXPECT_EQ(s.human_response(in).hr, 0.0);
  in.distance_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(s.human_response(in).hr, 0.0);
}

TEST(ScoreSystems, ArmsAreTheLargerOfRapAndRam) {
  ScoreSystems s = loaded();
  EXPECT_NEAR(s.arms_fuzzy({0, 0, 0, 0}), 0.0, 1e-3);
  EXPECT_NEAR(s.arms_fuzzy({1, 0, 0, 0}), 0.5, 1e-3);   // RAP (1,0)
  EXPECT_NEAR(s.arms_fuzzy({1, 1, 0, 0}), 0.75, 1e-3);  // RAP (1,1)
  EXPECT_NEAR(s.arms_fuzzy({0, 0, 1, 0}), 0.75, 1e-3);  // RAM (1,0)
  EXPECT_NEAR(s.arms_fuzzy({2, 2, 0, 0}), 1.0, 1e-3);
  EXPECT_NEAR(s.arms_fuzzy({1, 0, 1, 0}), 0.75, 1e-3);  // max(0.5, 0.75)
}

TEST(ScoreSystems, EvaluatingAllocatesNothing) {
  ScoreSystems s = loaded();
  rapport::realtime::AllocationScope scope;
  double sum = 0;
  for (int i = 0; i < 100; ++i) {
    const double d = 0.5 + 0.05 * i;
    sum += s.interest(0.01 * i, d, i - 50.0);
    sum += s.human_response({0.01 * i, 1 - 0.01 * i, 0.5, 0.7, d}).hr;
    sum += s.arms_fuzzy({0.02 * i, 0, 0, 0.02 * i});
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_GT(sum, 0.0);
}

TEST(ScoreSystems, AUsersRuleBasesAreCheckedByName) {
  {  // a missing file
    const fs::path dir = fuzzy_copy("missing");
    fs::remove(dir / "FLFS2.fcl");
    ScoreSystems s;
    const auto st = s.init(dir.string());
    ASSERT_FALSE(st);
    EXPECT_NE(st.message().find("FLFS2.fcl"), std::string::npos) << st.message();
    fs::remove_all(dir);
  }
  {  // an input renamed
    const fs::path dir = fuzzy_copy("renamed");
    std::string text = read(dir / "Interest.fcl");
    for (std::size_t at; (at = text.find("Attention")) != std::string::npos;) text.replace(at, 9, "Gaze");
    std::ofstream(dir / "Interest.fcl") << text;
    ScoreSystems s;
    const auto st = s.init(dir.string());
    ASSERT_FALSE(st);
    EXPECT_NE(st.message().find("Interest.fcl: no input variable Attention"), std::string::npos) << st.message();
    fs::remove_all(dir);
  }
  {  // the inputs in another order are read by name
    const fs::path dir = fuzzy_copy("reordered");
    std::string text = read(dir / "Interest.fcl");
    const std::string a = "  Attention : REAL; // HP(t) [0,1], Eq. 4.2\n";
    const auto at = text.find(a);
    ASSERT_NE(at, std::string::npos);
    text.erase(at, a.size());
    text.insert(text.find("END_VAR"), a);
    std::ofstream(dir / "Interest.fcl") << text;
    ScoreSystems s;
    ASSERT_TRUE(s.init(dir.string()));
    EXPECT_NEAR(s.interest(1, 0.5, 0), 1.0, 1e-3);
    EXPECT_NEAR(s.interest(0, 0.5, 0), 0.25, 1e-3);
    fs::remove_all(dir);
  }
}
