#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>

#include <opencv2/imgcodecs.hpp>

#include "rapport/perception/people/occlusion_map.hpp"
#include "rapport/realtime/alloc_counter.hpp"
#include "world.hpp"

using namespace rapport;
using namespace rapport::perception;

namespace {

// Person 1 at 2 m stands in front of person 2 at 3.5 m, slightly to the side;
// person 1 raises their right arm (camera's left).
const char* kTwoPeople = R"([scenario]
loop = false
duration_s = 1.0
[[person]]
id = 1
path = [[0.0, 0.0, 2.0]]
right_arm = [[0.0, "raised"]]
[[person]]
id = 2
path = [[0.0, 0.25, 3.5]]
)";

struct Drawn {
  test::WorldFrame w;
  OcclusionMap map;
  PersonProjection near, far;
};

void setup(Drawn& d) {
  d.w = test::render_world(kTwoPeople);
  ASSERT_TRUE(d.map.init(d.w.calib.image_size, SilhouetteConfig{}, d.w.calib));
  const BodyModel body;
  const auto& t = d.w.frame.truth.people;
  d.near = project_person(t[0].head_px, t[0].head_m[2], body, d.w.calib);
  d.far = project_person(t[1].head_px, t[1].head_m[2], body, d.w.calib);
}

}  // namespace

TEST(OcclusionMap, WhoeverStandsInFrontHidesAPersonTrackedOrNot) {
  Drawn d;
  setup(d);
  // Nobody drawn (the nearer person untracked): the labels alone see nothing
  // in front, the depth sees the nearer person.
  const float by_labels = d.map.non_occluded_ratio(d.far);
  const float by_depth = d.map.visibility(d.far, d.w.frame.truth.depth_m).unhidden;
  const float truth = d.w.frame.truth.people[1].visible_fraction;
  std::printf("farther person, nearer one untracked: labels %.2f, depth %.2f, rendered %.2f\n",
              static_cast<double>(by_labels), static_cast<double>(by_depth), static_cast<double>(truth));
  EXPECT_FLOAT_EQ(by_labels, 1.f);
  EXPECT_NEAR(by_depth, truth, 0.15f);
  // Drawing the nearer person changes nothing: it was counted already.
  (void)d.map.draw(1, d.near, d.w.foreground, d.w.frame.truth.depth_m);
  EXPECT_NEAR(d.map.visibility(d.far, d.w.frame.truth.depth_m).unhidden, by_depth, 0.02f);
  // The nearer person's own body is not in front of them, nor is a pixel
  // without depth.
  cv::Mat holes = d.w.frame.truth.depth_m.clone();
  holes.setTo(std::numeric_limits<double>::quiet_NaN());
  EXPECT_FLOAT_EQ(d.map.visibility(d.far, holes).unhidden, d.map.non_occluded_ratio(d.far));
  OcclusionMap fresh;
  ASSERT_TRUE(fresh.init(d.w.calib.image_size, SilhouetteConfig{}, d.w.calib));
  EXPECT_GT(fresh.visibility(d.near, d.w.frame.truth.depth_m).unhidden, 0.97f);
}

TEST(OcclusionMap, NearestFirstGivesTheFartherPersonItsVisibleFraction) {
  Drawn d;
  setup(d);
  EXPECT_FLOAT_EQ(d.map.non_occluded_ratio(d.far), 1.f);  // nobody drawn yet
  const Silhouette s1 = d.map.draw(1, d.near, d.w.foreground, d.w.frame.truth.depth_m);
  ASSERT_GT(s1.pixels, 0);
  const float free = d.map.non_occluded_ratio(d.far);
  const float truth = d.w.frame.truth.people[1].visible_fraction;
  std::printf("farther person: non-occluded ratio %.2f, rendered visible fraction %.2f\n", static_cast<double>(free),
              static_cast<double>(truth));
  EXPECT_LT(free, 0.9f);
  EXPECT_NEAR(free, truth, 0.15f);

  // The farther person's silhouette never takes the nearer one's pixels.
  const Silhouette s2 = d.map.draw(2, d.far, d.w.foreground, d.w.frame.truth.depth_m);
  ASSERT_GT(s2.pixels, 0);
  int ones = 0, twos = 0;
  for (int y = 0; y < d.map.labels().rows; ++y)
    for (int x = 0; x < d.map.labels().cols; ++x) {
      const std::uint8_t l = d.map.labels().at<std::uint8_t>(y, x);
      ones += l == 1;
      twos += l == 2;
      if (l) {
        EXPECT_TRUE(d.w.foreground.at<std::uint8_t>(y, x)) << "silhouettes lie on the foreground";
      }
    }
  EXPECT_EQ(ones, s1.pixels);
  EXPECT_EQ(twos, s2.pixels);
  ASSERT_EQ(d.map.silhouettes().size(), 2u);
  EXPECT_EQ(d.map.silhouettes()[1].label, 2);
  // The raised arm belongs to the silhouette: pixels beside the head, above
  // the torso, on the camera's left.
  int arm = 0;
  const float torso_top = d.near.torso.centre.y - d.near.torso.half_axes.height;
  for (int y = 0; y < static_cast<int>(torso_top); ++y)
    for (int x = 0; x < static_cast<int>(d.near.head.centre.x - d.near.head.half_axes.width); ++x)
      arm += d.map.labels().at<std::uint8_t>(y, x) == 1;
  EXPECT_GT(arm, 100) << "raised-arm pixels in the silhouette";
}

TEST(OcclusionMap, SilhouetteIsTheWholeBodyAndStaysOnIt) {
  Drawn d;
  setup(d);
  const Silhouette s = d.map.draw(1, d.near, d.w.foreground, d.w.frame.truth.depth_m);
  // Pixels of person 1: foreground within 0.6 m of their depth, connected or
  // not. The silhouette should hold nearly all of those inside its reach.
  int person = 0, labelled = 0;
  const float z = d.near.depth_m;
  for (int y = 0; y < d.w.foreground.rows; ++y)
    for (int x = 0; x < d.w.foreground.cols; ++x) {
      const float dz = std::fabs(d.w.frame.truth.depth_m.at<float>(y, x) - z);
      const bool mine = d.w.foreground.at<std::uint8_t>(y, x) && dz < 0.6f;
      person += mine;
      labelled += mine && d.map.labels().at<std::uint8_t>(y, x) == 1;
    }
  if (const char* dump = std::getenv("RAPPORT_TEST_DUMP")) {
    cv::Mat vis;
    cv::merge(std::vector<cv::Mat>{d.w.foreground, d.map.labels() * 120,
                                   cv::Mat::zeros(d.w.foreground.size(), CV_8UC1)},
              vis);
    cv::imwrite(dump, vis);
  }
  std::printf("silhouette: %d px, %d of %d person pixels\n", s.pixels, labelled, person);
  EXPECT_GT(static_cast<double>(labelled), 0.9 * person);
}

TEST(OcclusionMap, ClearRefusesBadInputAndDoesNotAllocate) {
  Drawn d;
  setup(d);
  const cv::Mat& fg = d.w.foreground;
  const cv::Mat& depth = d.w.frame.truth.depth_m;
  (void)d.map.draw(1, d.near, fg, depth);
  d.map.clear();
  EXPECT_EQ(cv::countNonZero(d.map.labels()), 0);
  EXPECT_TRUE(d.map.silhouettes().empty());

  const auto before = realtime::thread_allocations();
  for (int i = 0; i < 5; ++i) {
    d.map.clear();
    (void)d.map.draw(1, d.near, fg, depth);
    (void)d.map.draw(2, d.far, fg, depth);
    (void)d.map.non_occluded_ratio(d.far);
  }
  EXPECT_EQ(realtime::thread_allocations() - before, 0u);

  d.map.clear();
  EXPECT_EQ(d.map.draw(0, d.near, fg, depth).pixels, 0);  // label 0 means nobody
  EXPECT_EQ(d.map.draw(OcclusionMap::kMaxLabels + 1, d.near, fg, depth).pixels, 0);
  EXPECT_GT(d.map.draw(3, d.near, fg, depth).pixels, 0);
  EXPECT_EQ(d.map.draw(3, d.far, fg, depth).pixels, 0);  // a label is drawn once a frame
  EXPECT_EQ(d.map.draw(4, d.far, cv::Mat(), depth).pixels, 0);
  cv::Mat small(10, 10, CV_8UC1, cv::Scalar(255));
  EXPECT_EQ(d.map.draw(5, d.far, small, depth).pixels, 0);
  // Unmatched pixels never join a silhouette.
  cv::Mat holes = depth.clone();
  holes.setTo(std::numeric_limits<double>::quiet_NaN());
  d.map.clear();
  EXPECT_EQ(d.map.draw(1, d.near, fg, holes).pixels, 0);

  SilhouetteConfig bad;
  bad.depth_tolerance_m = -1.f;
  OcclusionMap m;
  EXPECT_FALSE(m.init({320, 240}, bad, d.w.calib));
}
