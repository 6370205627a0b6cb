// The head from the depth silhouette (perception/tracking internal): a
// drawn person at a known depth, found from a guess off by up to half a head;
// refused where a head cannot be told (shoulders under a hidden head, two
// people merged, nobody there); unmatched columns at the image's side;
// hair without depth; a head cut by the image's top.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "rapport/perception/people/occlusion_map.hpp"
#include "silhouette_head.hpp"

namespace {

using rapport::perception::BodyModel;
using rapport::perception::FrameInputs;
using rapport::perception::head_centre_depth;
using rapport::perception::detail::silhouette_head;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();  // cv::Scalar's type

// A person whose face is at `face_z`: head and torso ellipses as the body
// model projects them, drawn into the foreground and the depth image.
struct Scene {
  rapport::hal::StereoCalibration calib;
  BodyModel body;
  cv::Mat depth{240, 320, CV_32FC1, cv::Scalar(6.0)};  // the room's back wall
  cv::Mat fg{240, 320, CV_8UC1, cv::Scalar(0)};
  cv::Mat bins{240, 320, CV_8UC1, cv::Scalar(0)};

  cv::Point2f person(cv::Point2f head, float face_z) {
    const float zc = head_centre_depth(face_z, body);
    const auto f = static_cast<float>(calib.fx);
    const cv::Size head_axes(static_cast<int>(f * body.head_width_m / zc / 2),
                             static_cast<int>(f * body.head_height_m / zc / 2));
    const cv::Point torso(static_cast<int>(head.x), static_cast<int>(head.y + f * 0.45f / zc));
    const cv::Size torso_axes(static_cast<int>(f * 0.2f / zc), static_cast<int>(f * 0.3f / zc));
    for (cv::Mat* m : {&fg}) {
      cv::ellipse(*m, cv::Point(static_cast<int>(head.x), static_cast<int>(head.y)), head_axes, 0, 0, 360, 255, -1);
      cv::ellipse(*m, torso, torso_axes, 0, 0, 360, 255, -1);
    }
    cv::ellipse(depth, cv::Point(static_cast<int>(head.x), static_cast<int>(head.y)), head_axes, 0, 0, 360,
                static_cast<double>(face_z + 0.05f), -1);
    cv::ellipse(depth, torso, torso_axes, 0, 0, 360, static_cast<double>(face_z + 0.1f), -1);
    return head;
  }
  FrameInputs inputs(const rapport::perception::OcclusionMap* occ = nullptr) const { return {&bins, &depth, &fg, occ}; }
};

TEST(SilhouetteHead, FindsTheHeadFromAGuessOffByHalfAHead) {
  Scene s;
  const cv::Point2f truth = s.person({160.f, 90.f}, 1.5f);
  for (const cv::Point2f off :
       {cv::Point2f(25.f, 0.f), cv::Point2f(-25.f, 10.f), cv::Point2f(0.f, -25.f), cv::Point2f(0.f, 0.f)}) {
    const auto h = silhouette_head(truth + off, 1.5f, s.inputs(), 1, s.body, s.calib);
    ASSERT_TRUE(h.has_value()) << off;
    EXPECT_NEAR(h->x, truth.x, 2.f) << off;
    EXPECT_NEAR(h->y, truth.y, 2.f) << off;
  }
}

TEST(SilhouetteHead, AnotherDepthIsNotThePerson) {
  Scene s;
  // Someone 0.6 m farther, whose head is where the guess is: nothing at the
  // track's depth there but the near person's shoulder, out of reach.
  s.person({220.f, 90.f}, 2.1f);
  const cv::Point2f near = s.person({150.f, 90.f}, 1.5f);
  const auto h = silhouette_head({215.f, 90.f}, 2.1f, s.inputs(), 1, s.body, s.calib);
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(h->x, 220.f, 2.f);
  // From the near person's depth the far one's head is not a crown.
  const auto n = silhouette_head(near + cv::Point2f(20.f, 0.f), 1.5f, s.inputs(), 1, s.body, s.calib);
  ASSERT_TRUE(n.has_value());
  EXPECT_NEAR(n->x, near.x, 2.f);
}

TEST(SilhouetteHead, RefusesWhatIsNoHead) {
  Scene s;
  EXPECT_FALSE(silhouette_head({160.f, 90.f}, 1.5f, s.inputs(), 1, s.body, s.calib).has_value()) << "nobody";
  // Two heads side by side at one depth make a band two heads wide.
  s.person({140.f, 90.f}, 1.5f);
  s.person({185.f, 90.f}, 1.5f);
  EXPECT_FALSE(silhouette_head({162.f, 90.f}, 1.5f, s.inputs(), 1, s.body, s.calib).has_value()) << "two heads";

  // A head hidden by a nearer person (claimed in the occlusion map): the
  // shoulders' line is below reach and wider than a head.
  Scene t;
  const cv::Point2f head = t.person({160.f, 90.f}, 2.0f);
  rapport::perception::OcclusionMap occ;
  ASSERT_TRUE(occ.init(t.fg.size(), {}, t.calib));
  cv::Mat labels = occ.labels();  // a header on the map's buffer: stands in for a nearer person's draw()
  cv::rectangle(labels, cv::Rect(100, 0, 120, 110), cv::Scalar(1), -1);
  EXPECT_FALSE(silhouette_head(head, 2.0f, t.inputs(&occ), 2, t.body, t.calib).has_value()) << "hidden head";
  // The same pixels are the track's own when it is the one drawn there.
  EXPECT_TRUE(silhouette_head(head, 2.0f, t.inputs(&occ), 1, t.body, t.calib).has_value()) << "own label";
}

TEST(SilhouetteHead, ColumnsWithoutAnyDepthUseTheForeground) {
  Scene s;
  const cv::Point2f truth = s.person({270.f, 90.f}, 1.5f);
  // The band only one camera sees: no depth in these columns at all.
  s.depth.colRange(240, 320).setTo(kNaN);
  const auto h = silhouette_head(truth + cv::Point2f(-20.f, 0.f), 1.5f, s.inputs(), 1, s.body, s.calib);
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(h->x, truth.x, 3.f);
  EXPECT_NEAR(h->y, truth.y, 2.f);
  // Where a column has depth, an unmatched pixel is not the person.
  Scene u;
  u.person({160.f, 90.f}, 1.5f);
  u.depth.setTo(kNaN, u.fg);  // the wall behind still has depth in every column
  EXPECT_FALSE(silhouette_head({160.f, 90.f}, 1.5f, u.inputs(), 1, u.body, u.calib).has_value());
}

// Plain hair matches nothing in stereo: foreground without depth straight
// above the person is still the person, so the crown is the hair's top.
TEST(SilhouetteHead, HairWithoutDepthIsStillTheHead) {
  Scene s;
  const cv::Point2f truth = s.person({160.f, 90.f}, 1.5f);
  const auto b = static_cast<int>(static_cast<float>(s.calib.fy) * s.body.head_height_m /
                                  head_centre_depth(1.5f, s.body) / 2);
  const int crown = static_cast<int>(truth.y) - b;
  s.depth.rowRange(crown, crown + b / 2).setTo(kNaN, s.fg.rowRange(crown, crown + b / 2));
  const auto h = silhouette_head(truth + cv::Point2f(0.f, 10.f), 1.5f, s.inputs(), 1, s.body, s.calib);
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(h->x, truth.x, 2.f);
  EXPECT_NEAR(h->y, truth.y, 2.f);
}

// Someone close whose head the image's top cuts, with the rows the stereo
// window cannot reach there without depth: the centre comes from the
// outline where it re-enters the image, not from the first rows with depth.
TEST(SilhouetteHead, AHeadCutByTheImagesTopIsPlacedFromItsOutline) {
  Scene s;
  const cv::Point2f truth = s.person({160.f, 22.f}, 1.4f);
  s.depth.rowRange(0, 6).setTo(kNaN);
  for (const cv::Point2f off : {cv::Point2f(0.f, 0.f), cv::Point2f(12.f, 15.f), cv::Point2f(-12.f, -10.f)}) {
    const auto h = silhouette_head(truth + off, 1.4f, s.inputs(), 1, s.body, s.calib);
    ASSERT_TRUE(h.has_value()) << off;
    EXPECT_NEAR(h->x, truth.x, 2.f) << off;
    EXPECT_NEAR(h->y, truth.y, 3.f) << off;
  }
  // Cut at its widest, with holes in the face's depth: the outline never
  // re-enters the image beside the cut, so only the column is found and the
  // row stays the guess's.
  Scene w;
  const cv::Point2f top = w.person({160.f, 2.f}, 1.4f);
  w.depth(cv::Rect(150, 10, 8, 20)).setTo(kNaN);
  const cv::Point2f guess = top + cv::Point2f(12.f, 20.f);
  const auto h = silhouette_head(guess, 1.4f, w.inputs(), 1, w.body, w.calib);
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(h->x, top.x, 2.f);
  EXPECT_EQ(h->y, guess.y);
  // The row the caller knows (the height seen before the cut) is taken, on
  // either head; the column is still the cut's.
  const auto known = silhouette_head(guess, 1.4f, w.inputs(), 1, w.body, w.calib, {}, top.y);
  ASSERT_TRUE(known.has_value());
  EXPECT_NEAR(known->x, top.x, 2.f);
  EXPECT_EQ(known->y, top.y);
  const auto held = silhouette_head(truth + cv::Point2f(12.f, 15.f), 1.4f, s.inputs(), 1, s.body, s.calib, {}, 30.f);
  ASSERT_TRUE(held.has_value());
  EXPECT_NEAR(held->x, truth.x, 2.f);
  EXPECT_EQ(held->y, 30.f);
  // A whole head is placed from its crown, whatever the caller says.
  Scene u;
  const cv::Point2f whole = u.person({160.f, 90.f}, 1.5f);
  const auto crowned = silhouette_head(whole, 1.5f, u.inputs(), 1, u.body, u.calib, {}, whole.y + 30.f);
  ASSERT_TRUE(crowned.has_value());
  EXPECT_NEAR(crowned->y, whole.y, 2.f);
}

}  // namespace
