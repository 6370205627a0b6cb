// The baseline trackers on a synthetic person walking sideways, started the
// way the evaluation starts them: on the truth face rectangle and head centre.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "baseline_frames.hpp"
#include "rapport/perception/baselines/baseline_tracker.hpp"
#include "rapport/realtime/alloc_counter.hpp"

using namespace rapport;
using namespace rapport::perception;

namespace {

// Sanitizer builds run the renderer and CSRT an order of magnitude slower.
#ifdef RAPPORT_SANITIZER
constexpr int kFrames = 30;
#else
constexpr int kFrames = 60;
#endif

const test::BaselineSequence& walk() {
  static const test::BaselineSequence s = test::render_baseline_sequence(test::kSideways, kFrames);
  return s;
}

float dist(cv::Point2f a, cv::Point2f b) { return static_cast<float>(cv::norm(a - b)); }
cv::Point2f centre(const cv::Rect& r) {
  return {static_cast<float>(r.x) + 0.5f * static_cast<float>(r.width),
          static_cast<float>(r.y) + 0.5f * static_cast<float>(r.height)};
}

std::unique_ptr<BaselineTracker> make(std::string_view kind, const BaselineConfig& config = {}) {
  auto t = make_baseline_tracker(kind, config);
  EXPECT_TRUE(t) << t.message();
  return t ? std::move(t).value() : nullptr;
}

Status start_on_truth(BaselineTracker& t, const test::BaselineSequence& s, std::size_t frame) {
  const hal::PersonTruth& p = s.frames[frame].person;
  return t.start(s.inputs(frame), p.face_rect, p.head_px);
}

class EveryBaseline : public ::testing::TestWithParam<const char*> {};

}  // namespace

// Each tracker follows the head over the walk: every frame within a face
// width of the truth head centre, the rectangle's centre within a face width
// of the truth face's. The person crosses well over two face widths, so a
// tracker that stayed where it started fails.
TEST_P(EveryBaseline, FollowsAPersonWalkingSideways) {
  const test::BaselineSequence& s = walk();
  ASSERT_TRUE(s.error.empty()) << s.error;
  const hal::PersonTruth& first = s.frames.front().person;
  const hal::PersonTruth& last = s.frames.back().person;
  ASSERT_GT(dist(first.head_px, last.head_px), 1.5f * static_cast<float>(first.face_rect.width));

  auto t = make(GetParam());
  ASSERT_TRUE(t);
  EXPECT_STREQ(t->name(), GetParam());
  ASSERT_TRUE(start_on_truth(*t, s, 0));
  double se = 0, worst = 0;
  int ok = 0;
  for (std::size_t i = 1; i < s.frames.size(); ++i) {
    const hal::PersonTruth& p = s.frames[i].person;
    const BaselineEstimate e = t->update(s.inputs(i));
    ok += e.ok;
    const float face_w = static_cast<float>(p.face_rect.width);
    const float err = dist(e.head_px, p.head_px);
    EXPECT_LT(err, face_w) << GetParam() << " frame " << i;
    EXPECT_LT(dist(centre(e.face_rect), centre(p.face_rect)), face_w) << GetParam() << " frame " << i;
    se += static_cast<double>(err * err);
    worst = std::max(worst, static_cast<double>(err));
  }
  const auto n = static_cast<int>(s.frames.size()) - 1;
  std::printf("%-8s %d frames: head RMSE %.2f px, max %.1f px, ok %d/%d (face %d px wide)\n", GetParam(), n,
              std::sqrt(se / n), worst, ok, n, first.face_rect.width);
  EXPECT_GE(ok, n * 9 / 10);
}

INSTANTIATE_TEST_SUITE_P(Kinds, EveryBaseline, ::testing::Values("nummiaro", "camshift", "csrt", "kcf"),
                         [](const auto& param_info) { return std::string(param_info.param); });

TEST(Baselines, EveryKindIsMade) {
  for (std::string_view kind : baseline_kinds()) {
    auto t = make(kind);
    ASSERT_TRUE(t);
    EXPECT_EQ(std::string_view(t->name()), kind);
  }
}

TEST(Baselines, UnknownKindNamesTheKnownOnes) {
  auto t = make_baseline_tracker("meanshift", {});
  ASSERT_FALSE(t);
  EXPECT_NE(t.message().find("meanshift"), std::string::npos) << t.message();
  for (std::string_view kind : baseline_kinds()) EXPECT_NE(t.message().find(kind), std::string::npos) << t.message();
}

TEST(Baselines, InvalidConfigurationIsRefused) {
  BaselineConfig c;
  c.nummiaro.particles = 0;
  EXPECT_FALSE(make_baseline_tracker("nummiaro", c));
  c = {};
  c.nummiaro.particles = NummiaroConfig::kMaxParticles + 1;
  EXPECT_FALSE(make_baseline_tracker("nummiaro", c));
  c = {};
  c.nummiaro.sigma = 0.f;
  EXPECT_FALSE(make_baseline_tracker("nummiaro", c));
  c = {};
  c.camshift.hue_bins = 0;
  EXPECT_FALSE(make_baseline_tracker("camshift", c));
  c = {};
  c.camshift.v_min = 200;
  c.camshift.v_max = 100;
  EXPECT_FALSE(make_baseline_tracker("camshift", c));
}

// Unusable inputs are errors at start and "no estimate" at update, never a
// crash or an exception; the estimate stays the last good one.
TEST_P(EveryBaseline, BadInputsGiveADefinedResult) {
  const test::BaselineSequence& s = walk();
  ASSERT_TRUE(s.error.empty()) << s.error;
  auto t = make(GetParam());
  ASSERT_TRUE(t);
  EXPECT_FALSE(t->update(s.inputs(0)).ok);  // not started
  const hal::PersonTruth& p = s.frames[0].person;
  const cv::Mat small_bgr(120, 160, CV_8UC3, cv::Scalar(0, 0, 0)), small_bins(120, 160, CV_8UC1, cv::Scalar(0));
  const cv::Mat deep(240, 320, CV_16UC3, cv::Scalar(0, 0, 0)), deep_bins(240, 320, CV_16UC1, cv::Scalar(0));
  EXPECT_FALSE(t->start({}, p.face_rect, p.head_px));
  EXPECT_FALSE(t->start(s.inputs(0), cv::Rect(), p.head_px));
  EXPECT_FALSE(t->start(s.inputs(0), cv::Rect(1000, 1000, 30, 30), p.head_px));
  EXPECT_FALSE(t->update(s.inputs(1)).ok);  // a failed start leaves it stopped
  ASSERT_TRUE(start_on_truth(*t, s, 0));
  const BaselineEstimate good = t->update(s.inputs(1));
  ASSERT_TRUE(good.ok);
  const BaselineInputs bad[] = {{}, {&small_bgr, &small_bins}, {&deep, &deep_bins}};
  for (const BaselineInputs& in : bad) {
    const BaselineEstimate e = t->update(in);
    EXPECT_FALSE(e.ok);
    EXPECT_EQ(e.head_px, good.head_px);
    EXPECT_EQ(e.face_rect, good.face_rect);
  }
  EXPECT_TRUE(t->update(s.inputs(2)).ok);  // and carries on
}

// Same seed, same estimates, also after a restart; another seed differs.
TEST(Nummiaro, DeterministicForASeed) {
  const test::BaselineSequence& s = walk();
  ASSERT_TRUE(s.error.empty()) << s.error;
  BaselineConfig other;
  other.nummiaro.seed = 12345;
  auto a = make("nummiaro"), b = make("nummiaro"), c = make("nummiaro", other);
  ASSERT_TRUE(a && b && c);
  for (int run = 0; run < 2; ++run) {
    ASSERT_TRUE(start_on_truth(*a, s, 0));
    ASSERT_TRUE(start_on_truth(*b, s, 0));
    ASSERT_TRUE(start_on_truth(*c, s, 0));
    int differ = 0;
    for (std::size_t i = 1; i < std::min<std::size_t>(20, s.frames.size()); ++i) {
      const BaselineEstimate ea = a->update(s.inputs(i)), eb = b->update(s.inputs(i)), ec = c->update(s.inputs(i));
      EXPECT_EQ(ea.head_px, eb.head_px) << "run " << run << " frame " << i;
      EXPECT_EQ(ea.face_rect, eb.face_rect);
      differ += ea.head_px != ec.head_px;
    }
    EXPECT_GT(differ, 0);
  }
}

// The filter's per-frame path allocates nothing (fixed particle arrays).
TEST(Nummiaro, UpdateDoesNotAllocate) {
  const test::BaselineSequence& s = walk();
  ASSERT_TRUE(s.error.empty()) << s.error;
  BaselineConfig c;
  c.nummiaro.particles = NummiaroConfig::kMaxParticles;
  auto t = make("nummiaro", c);
  ASSERT_TRUE(t);
  ASSERT_TRUE(start_on_truth(*t, s, 0));
  std::uint64_t allocs = 0;
  for (std::size_t i = 1; i < std::min<std::size_t>(20, s.frames.size()); ++i) {
    realtime::AllocationScope scope;
    const BaselineEstimate e = t->update(s.inputs(i));
    allocs += scope.count();
    EXPECT_TRUE(e.ok);
  }
  EXPECT_EQ(allocs, 0u);
}

// More particles describe the posterior better: over the walk the 200-particle
// filter's error is not worse than the 10-particle one's (averaged over seeds,
// so one lucky run cannot decide it).
TEST(Nummiaro, MoreParticlesTrackAtLeastAsWell) {
  const test::BaselineSequence& s = walk();
  ASSERT_TRUE(s.error.empty()) << s.error;
  auto rmse = [&](int particles) {
    double se = 0;
    int n = 0;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      BaselineConfig c;
      c.nummiaro.particles = particles;
      c.nummiaro.seed = seed;
      auto t = make("nummiaro", c);
      if (!t || !start_on_truth(*t, s, 0)) return 1e9;
      for (std::size_t i = 1; i < s.frames.size(); ++i) {
        const double e = dist(t->update(s.inputs(i)).head_px, s.frames[i].person.head_px);
        se += e * e;
        ++n;
      }
    }
    return std::sqrt(se / n);
  };
  const double few = rmse(10), many = rmse(200);
  std::printf("nummiaro RMSE: 10 particles %.2f px, 200 particles %.2f px\n", few, many);
  EXPECT_LE(many, few * 1.1);
}

// Why CamShift's default histogram has saturation bins: with hue only (OpenCV's
// sample) the skin-hued wall behind the person captures the window within a
// few frames, the thesis' "background similar to the face colour" failure.
TEST(CamShift, HueOnlySpreadsOntoTheWall) {
  const test::BaselineSequence& s = walk();
  ASSERT_TRUE(s.error.empty()) << s.error;
  BaselineConfig hue_only;
  hue_only.camshift.saturation_bins = 1;
  auto a = make("camshift", hue_only), b = make("camshift");
  ASSERT_TRUE(a && b);
  ASSERT_TRUE(start_on_truth(*a, s, 0));
  ASSERT_TRUE(start_on_truth(*b, s, 0));
  float worst_a = 0.f, worst_b = 0.f, widest_a = 0.f;
  for (std::size_t i = 1; i < std::min<std::size_t>(10, s.frames.size()); ++i) {
    const BaselineEstimate ea = a->update(s.inputs(i)), eb = b->update(s.inputs(i));
    worst_a = std::max(worst_a, dist(ea.head_px, s.frames[i].person.head_px));
    worst_b = std::max(worst_b, dist(eb.head_px, s.frames[i].person.head_px));
    widest_a = std::max(widest_a, static_cast<float>(ea.face_rect.width));
  }
  const auto face_w = static_cast<float>(s.frames[0].person.face_rect.width);
  std::printf("camshift over 10 frames: hue only max error %.1f px (box up to %.0f px wide), hue-saturation %.1f px\n",
              static_cast<double>(worst_a), static_cast<double>(widest_a), static_cast<double>(worst_b));
  EXPECT_GT(widest_a, 4.f * face_w);
  EXPECT_LT(worst_b, 0.5f * face_w);
}
