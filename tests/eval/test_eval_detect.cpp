// rapport-eval detect end to end on the detection scenarios (GENKI faces from
// ../shared): the JSON shape, and issue 4's targets on the synthetic truth.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "eval_run.hpp"

namespace {

using namespace rapport::test;

// Sanitizer builds are many times slower: the first 10 s of each scenario.
#ifdef RAPPORT_SANITIZER
constexpr const char* kFrames = " --frames 150";
#else
constexpr const char* kFrames = "";
#endif

const std::string kEval = std::string(RAPPORT_EVAL) + " detect --fuzzy-dir " RAPPORT_SOURCE_DIR "/config/fuzzy";

}  // namespace

TEST(EvalDetect, MeetsTheTargetsOnTheDetectionScenarios) {
  if (!have_genki()) GTEST_SKIP() << "../shared/data/faces/genki4k not present";
  const std::string cmd = kEval + kFrames + " --json " + kScenarios + "detect_range.toml " + kScenarios +
                          "detect_group.toml " + kScenarios + "detect_occlusion.toml " + kScenarios +
                          "detect_distractors.toml";
  const EvalRun r = run(cmd);
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["scenarios"].size(), 4u);
  for (const auto& s : j["scenarios"])
    for (const char* k :
         {"name", "precision", "recall", "raw_precision", "raw_recall", "bands", "poster_rejection", "stage_ms_p99"})
      EXPECT_TRUE(s.contains(k)) << k;
  const auto& o = j["overall"];
  std::printf("overall: precision %s recall %s raw_recall %s recall 0.7-3 m / raw %s poster rejection %s\n",
              o["precision"].dump().c_str(), o["recall"].dump().c_str(), o["raw_recall"].dump().c_str(),
              o["recall_ratio_07_3m"].dump().c_str(), o["poster_rejection"].dump().c_str());
  EXPECT_GE(o["precision"].get<double>(), 0.98) << o.dump();
  EXPECT_GE(o["recall_ratio_07_3m"].get<double>(), 0.9) << o.dump();
  // The face posters are detected by the cascade alone, and rejected.
  const auto& d = j["scenarios"][3];
  EXPECT_EQ(d["name"], "detect_distractors");
  EXPECT_GT(d["poster_detections"].get<int>(), 20) << d.dump();
  EXPECT_GE(d["poster_rejection"].get<double>(), 0.95) << d.dump();
  EXPECT_LT(d["raw_precision"].get<double>(), 0.9) << "the detector alone is fooled by the posters";
  ASSERT_EQ(o["bands"].size(), 5u);
}

// Issue 17: people in view while the background learns, and people who
// stand still for a minute. The stage must find them as the detector alone
// does (it would find none of them if the learnt background kept them),
// without accepting the face poster beside them.
TEST(EvalDetect, FindsPeoplePresentAtStartAndPeopleStandingStill) {
  if (!have_genki()) GTEST_SKIP() << "../shared/data/faces/genki4k not present";
  const EvalRun r = run(kEval + kFrames + " --json " + kScenarios + "startup_present.toml " + kScenarios +
                        "poster_distractors.toml " + kScenarios + "stand_still_leave.toml");
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["scenarios"].size(), 3u);
  for (const auto& s : j["scenarios"]) {
    const double ratio = s["recall"].get<double>() / s["raw_recall"].get<double>();
    std::printf("%s: precision %s recall %s raw %s (ratio %.3f)\n", s["name"].get<std::string>().c_str(),
                s["precision"].dump().c_str(), s["recall"].dump().c_str(), s["raw_recall"].dump().c_str(), ratio);
    EXPECT_GE(s["precision"].get<double>(), 0.98) << s.dump();
    EXPECT_GE(ratio, 0.9) << s.dump();
  }
}

TEST(EvalDetect, TableAndErrors) {
  // The built-in default scenario needs no ../shared.
  EvalRun r = run(kEval + " --frames 40 " + kScenarios + "default.toml");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("scenario"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("default"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("overall"), std::string::npos) << r.out;
  r = run(kEval + " " + kScenarios + "no-such-scenario.toml 2>&1");
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.out.find("no-such-scenario.toml"), std::string::npos) << r.out;
  r = run(std::string(RAPPORT_EVAL) + " detect --fuzzy-dir /nonexistent " + kScenarios + "default.toml 2>&1");
  EXPECT_NE(r.rc, 0);
}
