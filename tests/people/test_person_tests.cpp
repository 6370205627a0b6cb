#include <gtest/gtest.h>

#include <cmath>

#include "rapport/perception/fuzzy/fcl.hpp"
#include "rapport/perception/people/person_tests.hpp"
#include "rapport/realtime/alloc_counter.hpp"
#include "world.hpp"

using namespace rapport;
using namespace rapport::perception;

namespace {

double D(float v) { return static_cast<double>(v); }

PersonTests load_tests() {
  PersonTests t;
  auto f1 = fuzzy::load_fcl(RAPPORT_SOURCE_DIR "/config/fuzzy/FST1.fcl");
  auto f2 = fuzzy::load_fcl(RAPPORT_SOURCE_DIR "/config/fuzzy/FST2.fcl");
  EXPECT_TRUE(f1) << f1.message();
  EXPECT_TRUE(f2) << f2.message();
  if (f1 && f2) {
    EXPECT_TRUE(t.init(std::move(f1.value()), std::move(f2.value())));
  }
  return t;
}

// The projection of a person for a face rectangle at depth z.
PersonProjection project_face(const cv::Rect& face, float z, const hal::StereoCalibration& calib) {
  const BodyModel body;
  return project_person(head_from_face(face, z, body, calib), z, body, calib);
}

// One person at 2.5 m, a face poster on the back wall at 4.5 m.
const char* kPersonAndPoster = R"([scenario]
loop = false
duration_s = 1.0
[room]
depth_m = 4.5
[[poster]]
wall = "back"
center = [-1.0, 1.4]
size = [0.35, 0.5]
kind = "face"
[[person]]
path = [[0.0, 0.4, 2.5]]
)";

}  // namespace

TEST(FaceDepth, MedianOfTheCoreElseNearestMatched) {
  cv::Mat depth(100, 100, CV_32FC1, cv::Scalar(3.0));
  const cv::Rect face(40, 40, 20, 20);
  depth(cv::Rect(50, 50, 2, 2)).setTo(9.0);  // an outlier in the core
  EXPECT_FLOAT_EQ(face_depth(face, depth), 3.0f);
  depth.setTo(std::numeric_limits<double>::quiet_NaN());
  depth.at<float>(50, 30) = 2.0f;  // 20 px from the centre, within one face size
  depth.at<float>(50, 75) = 2.5f;  // 25 px: farther from the centre
  EXPECT_FLOAT_EQ(face_depth(face, depth), 2.0f);
  depth.at<float>(50, 30) = NAN;
  depth.at<float>(50, 75) = NAN;
  EXPECT_TRUE(std::isnan(face_depth(face, depth)));
  EXPECT_TRUE(std::isnan(face_depth(face, cv::Mat())));
}

TEST(PersonTests, RealPersonPassesBothPosterFailsFst1) {
  test::WorldFrame w = test::render_world(kPersonAndPoster);
  ASSERT_EQ(w.frame.truth.count, 1);
  PersonTests tests = load_tests();
  OcclusionMap occ;
  ASSERT_TRUE(occ.init(w.calib.image_size, SilhouetteConfig{}, w.calib));
  const cv::Mat& depth = w.frame.truth.depth_m;

  const hal::PersonTruth& t = w.frame.truth.people[0];
  const float z = face_depth(t.face_rect, depth);
  EXPECT_NEAR(z, t.head_m[2] - 0.1f, 0.05f);  // the face's front surface
  const PersonProjection p = project_face(t.face_rect, z, w.calib);
  const ProjectionMeasures m = measure_projection(p, z, w.foreground, depth, occ);
  const TestVerdict v = tests.evaluate(m);
  std::printf("person: fg %.2f stereo %.2f free %.2f -> VisiblePerson %.2f; diff %.2f sd %.2f -> SimilarDepth %.2f\n",
              D(m.foreground_ratio), D(m.stereo_ratio), D(m.non_occluded_ratio), D(v.visible_person),
              D(m.average_difference_m), D(m.depth_sd_m), D(v.similar_depth));
  EXPECT_TRUE(v.passed_fst1);
  EXPECT_TRUE(v.passed_fst2);

  // The poster: a face-sized rectangle on the wall; its projection is background.
  // The poster centre: wall point x = -1.0, height 1.4 (camera at 1.2 m).
  const double Z = 4.5, X = -1.0, Y = -(1.4 - 1.2);
  const int px = static_cast<int>(w.calib.cx + w.calib.fx * X / Z);
  const int py = static_cast<int>(w.calib.cy + w.calib.fy * Y / Z);
  const int fw = static_cast<int>(w.calib.fx * 0.17 / Z);
  const cv::Rect pf(px - fw / 2, py - fw / 2, fw, fw);
  const float zp = face_depth(pf, depth);
  EXPECT_NEAR(zp, 4.5f, 0.05f);
  const PersonProjection pp = project_face(pf, zp, w.calib);
  const ProjectionMeasures mp = measure_projection(pp, zp, w.foreground, depth, occ);
  const TestVerdict vp = tests.evaluate(mp);
  std::printf("poster: fg %.2f stereo %.2f free %.2f -> VisiblePerson %.2f\n", D(mp.foreground_ratio),
              D(mp.stereo_ratio), D(mp.non_occluded_ratio), D(vp.visible_person));
  EXPECT_FALSE(vp.passed_fst1);
  EXPECT_FALSE(vp.passed());

  // Occluded: once the person is drawn, the same projection is hidden.
  (void)occ.draw(1, p, w.foreground, depth);
  const ProjectionMeasures mo = measure_projection(p, z, w.foreground, depth, occ);
  EXPECT_LT(mo.non_occluded_ratio, 0.3f);

  const auto before = realtime::thread_allocations();
  for (int i = 0; i < 10; ++i) (void)tests.evaluate(measure_projection(p, z, w.foreground, depth, occ));
  EXPECT_EQ(realtime::thread_allocations() - before, 0u);
}

// A person at 3.2 m, half behind a nearer one at 1.8 m.
const char* kBehindANearerPerson = R"([scenario]
loop = false
duration_s = 1.0
[room]
depth_m = 5.0
[[person]]
path = [[0.0, -0.05, 1.8]]
[[person]]
path = [[0.0, 0.45, 3.2]]
)";

TEST(PersonTests, ANearerPersonInTheMapIsNoDepthEvidence) {
  test::WorldFrame w = test::render_world(kBehindANearerPerson);
  ASSERT_EQ(w.frame.truth.count, 2);
  PersonTests tests = load_tests();
  OcclusionMap occ;
  ASSERT_TRUE(occ.init(w.calib.image_size, SilhouetteConfig{}, w.calib));
  const cv::Mat& depth = w.frame.truth.depth_m;
  const hal::PersonTruth& near = w.frame.truth.people[0];
  const hal::PersonTruth& far = w.frame.truth.people[1];
  const float z_near = face_depth(near.face_rect, depth), z_far = face_depth(far.face_rect, depth);
  ASSERT_NEAR(z_far, far.head_m[2] - 0.1f, 0.05f);  // its face is in view
  const PersonProjection pf = project_face(far.face_rect, z_far, w.calib);

  const ProjectionMeasures before = measure_projection(pf, z_far, w.foreground, depth, occ);
  (void)occ.draw(1, project_face(near.face_rect, z_near, w.calib), w.foreground, depth);
  const ProjectionMeasures m = measure_projection(pf, z_far, w.foreground, depth, occ);
  const TestVerdict v = tests.evaluate(m);
  std::printf("behind: free %.2f; diff %.2f sd %.2f (%.2f %.2f with nobody in the map) -> SimilarDepth %.2f\n",
              D(m.non_occluded_ratio), D(m.average_difference_m), D(m.depth_sd_m), D(before.average_difference_m),
              D(before.depth_sd_m), D(v.similar_depth));
  // The nearer person covers a good part of the projection: 1.4 m in front,
  // beyond any body's reach, it is no evidence on the far one's depth, known
  // or not; once in the map it also hides what it covers.
  EXPECT_GT(before.non_occluded_ratio, 0.99f);
  EXPECT_LT(m.non_occluded_ratio, 0.85f);
  for (const ProjectionMeasures& x : {before, m}) {
    EXPECT_LT(x.depth_sd_m, 0.15f);
    EXPECT_LT(x.average_difference_m, 0.1f);
  }
  EXPECT_TRUE(v.passed_fst2);
}

// Within an arm's reach in front of the face a surface is taken for the
// person's own (an extended arm) and weighs on FST2; farther in front it is
// something before them, which says nothing of their depth.
TEST(PersonTests, OnlyWhatIsWithinReachInFrontWeighsOnTheDepth) {
  const hal::StereoCalibration calib = hal::StereoCalibration::ideal(cv::Size(320, 240), 400.0, 0.12);
  OcclusionMap occ;
  ASSERT_TRUE(occ.init(calib.image_size, SilhouetteConfig{}, calib));
  const float z = 4.0f;
  const cv::Rect face(150, 80, 17, 17);
  const PersonProjection p = project_face(face, z, calib);
  const cv::Mat fg(calib.image_size, CV_8UC1, cv::Scalar(255));
  const cv::Rect lower(0, calib.image_size.height / 2, calib.image_size.width, calib.image_size.height / 2);
  auto sd_with_lower_half_at = [&](float dz) {
    cv::Mat depth(calib.image_size, CV_32FC1, cv::Scalar(static_cast<double>(z)));
    depth(lower).setTo(static_cast<double>(z + dz));
    return measure_projection(p, z, fg, depth, occ);
  };
  const ProjectionMeasures flat = sd_with_lower_half_at(0.f);
  EXPECT_LT(flat.depth_sd_m, 1e-4f);
  const ProjectionMeasures arm = sd_with_lower_half_at(-0.5f);  // within reach
  EXPECT_GT(arm.depth_sd_m, 0.2f);
  EXPECT_GT(arm.average_difference_m, 0.1f);
  const ProjectionMeasures before = sd_with_lower_half_at(-1.3f);  // beyond 0.6 m + two stereo errors at 4 m
  EXPECT_LT(before.depth_sd_m, 1e-4f);
  EXPECT_LT(before.average_difference_m, 1e-4f);
  EXPECT_GT(before.non_occluded_ratio, 0.99f) << "not in the map: FST1 still counts it";
  const ProjectionMeasures behind = sd_with_lower_half_at(1.3f);  // behind the face: evidence against
  EXPECT_GT(behind.depth_sd_m, 0.5f);
}

// A person at the image's right edge, where the other camera does not see
// them: the columns it cannot match have no stereo, and FST1's stereo ratio
// counts only the columns it can.
TEST(PersonTests, TheStereoRatioCountsOnlyTheColumnsTheStereoCanMatch) {
  const hal::StereoCalibration calib = hal::StereoCalibration::ideal(cv::Size(320, 240), 400.0, 0.12);
  OcclusionMap occ;
  ASSERT_TRUE(occ.init(calib.image_size, SilhouetteConfig{}, calib));
  const float z = 2.5f;
  const PersonProjection p = project_face(cv::Rect(270, 80, 26, 26), z, calib);
  const cv::Mat fg(calib.image_size, CV_8UC1, cv::Scalar(255));
  cv::Mat depth(calib.image_size, CV_32FC1, cv::Scalar(static_cast<double>(z)));
  const cv::Range seen(4, 290);
  depth.colRange(seen.end, depth.cols).setTo(std::nan(""));
  const ProjectionMeasures all = measure_projection(p, z, fg, depth, occ);
  const ProjectionMeasures within = measure_projection(p, z, fg, depth, occ, 255, seen);
  EXPECT_LT(all.stereo_ratio, 0.8f) << "the thesis' ratio: the unseen columns count as no stereo";
  EXPECT_GT(within.stereo_ratio, 0.99f);
  EXPECT_EQ(within.foreground_ratio, all.foreground_ratio);
  EXPECT_EQ(within.non_occluded_ratio, all.non_occluded_ratio);
  // With stereo missing inside the columns too, the ratio drops again.
  depth.colRange(seen).setTo(std::nan(""));
  EXPECT_LT(measure_projection(p, z, fg, depth, occ, 255, seen).stereo_ratio, 0.01f);
  EXPECT_EQ(measure_projection(p, z, fg, depth, occ, 255, cv::Range(300, 300)).stereo_ratio, 0.f)
      << "no column seen: no stereo evidence";
}

TEST(PersonTests, InconsistentDepthFailsFst2) {
  PersonTests tests = load_tests();
  ProjectionMeasures m;
  m.pixels = 1000;
  m.foreground_ratio = m.stereo_ratio = m.non_occluded_ratio = 1.f;
  m.face_depth_m = 2.f;
  m.average_difference_m = 0.02f;
  m.depth_sd_m = 0.05f;
  TestVerdict v = tests.evaluate(m);
  EXPECT_TRUE(v.passed());
  m.average_difference_m = 0.8f;  // the region is mostly at another depth
  m.depth_sd_m = 0.7f;
  v = tests.evaluate(m);
  EXPECT_TRUE(v.passed_fst1);
  EXPECT_FALSE(v.passed_fst2);
  // FST2 is not run when FST1 fails.
  m.foreground_ratio = m.stereo_ratio = 0.f;
  v = tests.evaluate(m);
  EXPECT_FALSE(v.passed_fst1);
  EXPECT_EQ(v.similar_depth, 0.f);
  // No depth at the face: FST2 cannot pass.
  m = ProjectionMeasures{};
  m.pixels = 10;
  m.foreground_ratio = m.stereo_ratio = m.non_occluded_ratio = 1.f;
  EXPECT_FALSE(tests.evaluate(m).passed());
}

TEST(PersonTests, InitChecksTheRuleBases) {
  auto f1 = fuzzy::load_fcl(RAPPORT_SOURCE_DIR "/config/fuzzy/FST1.fcl");
  auto f2 = fuzzy::load_fcl(RAPPORT_SOURCE_DIR "/config/fuzzy/FST2.fcl");
  ASSERT_TRUE(f1 && f2);
  PersonTests t;
  const Status swapped = t.init(f2.value(), f1.value());
  ASSERT_FALSE(swapped);
  EXPECT_NE(swapped.message().find("ForegroundPixels"), std::string::npos) << swapped.message();
  EXPECT_FALSE(t.init(f1.value(), f2.value(), 1.5f, 0.6f));
  EXPECT_TRUE(t.init(f1.value(), f2.value()));
}
