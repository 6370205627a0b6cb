// rapport-eval track end to end: the JSON shape, our trackers and a baseline
// on a crossing (GENKI faces from ../shared), and bad input.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "eval_run.hpp"

namespace {

using namespace rapport::test;

// track_crossing.toml crosses at 5.9-6.5 s and 12.2-13.1 s; sanitizer
// builds run only the first crossing, with one seed.
#ifdef RAPPORT_SANITIZER
constexpr const char* kRun = " --frames 120 --seeds 1";
#else
constexpr const char* kRun = " --seeds 3";
#endif

const std::string kEval = std::string(RAPPORT_EVAL) + " track --fuzzy-dir " RAPPORT_SOURCE_DIR "/config/fuzzy";

nlohmann::json track(const std::string& tracker, const std::string& scenario, EvalRun& r) {
  r = run(kEval + kRun + " --json --tracker " + tracker + " " + kScenarios + scenario);
  if (r.rc != 0) return {};
  return nlohmann::json::parse(r.out);
}

}  // namespace

// Through the crossings the FLPF keeps both identities; both trackers stay
// near their people (a track that jumped to the other person or stayed on
// the background would be tens to hundreds of pixels off for the rest of
// the run); the JSON carries every metric, over the seeds. The bounds sit
// over what was measured (printed): regressions show, noise does not.
TEST(EvalTrack, OurTrackersThroughACrossing) {
  if (!have_genki()) GTEST_SKIP() << "../shared/data/faces/genki4k not present";
  struct Bound {
    const char* tracker;
    double rmse_px, size_px, switches;
  };
  // Measured (3 seeds, 300 frames): flpf 3.4 px, size 1.0 px, 0 switches;
  // pf 6.1 px, 1.6 px, 0 switches. The first 120 frames with one seed (the
  // sanitizer builds' run): flpf 4.0 px; pf up to 23.5 px with 1 switch.
  for (const Bound& b : {Bound{"flpf", 8.0, 3.0, 0.0}, Bound{"pf", 30.0, 3.0, 1.0}}) {
    EvalRun r;
    const nlohmann::json j = track(b.tracker, "track_crossing.toml", r);
    ASSERT_EQ(r.rc, 0) << r.out;
    EXPECT_EQ(j["tracker"], b.tracker);
    ASSERT_EQ(j["scenarios"].size(), 1u);
    const auto& o = j["overall"];
    for (const char* k : {"rmse_px", "size_rmse_px", "id_switches", "lost_frames", "ms_per_tracker_p50",
                          "ms_per_tracker_p99", "ms_all_trackers_p99", "frames", "seeds"})
      EXPECT_TRUE(o.contains(k)) << b.tracker << ": " << k;
    std::printf("%s: rmse %s px, size %s px, switches %s, lost %s, ms/tracker p99 %s\n", b.tracker,
                o["rmse_px"].dump().c_str(), o["size_rmse_px"].dump().c_str(), o["id_switches"].dump().c_str(),
                o["lost_frames"].dump().c_str(), o["ms_per_tracker_p99"].dump().c_str());
    EXPECT_LE(o["id_switches"].get<double>(), b.switches) << b.tracker << " " << o.dump();
    EXPECT_LT(o["rmse_px"].get<double>(), b.rmse_px) << b.tracker << " " << o.dump();
    EXPECT_LT(o["size_rmse_px"].get<double>(), b.size_px) << b.tracker << " " << o.dump();
    EXPECT_GT(o["seeds"]["seeds"].get<int>(), 0) << o.dump();
  }
}

// A deterministic baseline runs once whatever --seeds says, on the same
// frames and starts.
TEST(EvalTrack, ABaselineOnTheSameFrames) {
  if (!have_genki()) GTEST_SKIP() << "../shared/data/faces/genki4k not present";
  EvalRun r;
  const nlohmann::json j = track("camshift", "track_crossing.toml", r);
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_EQ(j["overall"]["seeds"]["seeds"], 1) << j["overall"].dump();
  EXPECT_TRUE(j["overall"]["rmse_px"].is_number()) << j["overall"].dump();
}

TEST(EvalTrack, TableAndErrors) {
  // The built-in default scenario needs no ../shared.
  EvalRun r = run(kEval + " --frames 40 --seeds 1 " + kScenarios + "default.toml");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("rmse_px"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("overall"), std::string::npos) << r.out;
  // --trace K: per frame, on stderr, the truth (and seed K's tracks).
  r = run(kEval + " --frames 5 --seeds 1 --trace 0 " + kScenarios + "default.toml 2>&1 >/dev/null");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("frame 4 truth "), std::string::npos) << r.out;
  r = run(kEval + " --tracker meanshift " + kScenarios + "default.toml 2>&1");
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.out.find("meanshift"), std::string::npos) << r.out;
  r = run(kEval + " --seeds 0 " + kScenarios + "default.toml 2>&1");
  EXPECT_NE(r.rc, 0) << "no seeds is no evaluation";
  r = run(kEval + " " + kScenarios + "no-such-scenario.toml 2>&1");
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.out.find("no-such-scenario.toml"), std::string::npos) << r.out;
}
