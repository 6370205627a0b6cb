#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "rapport/perception/people/projection.hpp"
#include "world.hpp"

using namespace rapport;
using namespace rapport::perception;

namespace {

// Pixels exactly on the outline may fall either way in float arithmetic.
constexpr double kEdge = 1e-5;

double radius2(const Ellipse& e, int x, int y) {
  const double dx = (x - static_cast<double>(e.centre.x)) / static_cast<double>(e.half_axes.width);
  const double dy = (y - static_cast<double>(e.centre.y)) / static_cast<double>(e.half_axes.height);
  return dx * dx + dy * dy;
}
bool inside(const Ellipse& e, int x, int y) { return radius2(e, x, y) <= 1.0 + kEdge; }
bool outside(const Ellipse& e, int x, int y) { return radius2(e, x, y) > 1.0 - kEdge; }

// Every pixel of the image, tested one by one: what the spans must reproduce.
// [clearly inside, possibly inside]
std::pair<std::int64_t, std::int64_t> brute_area(const Ellipse& e, cv::Size img) {
  std::int64_t lo = 0, hi = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      lo += !outside(e, x, y);
      hi += inside(e, x, y);
    }
  return {lo, hi};
}

}  // namespace

TEST(EllipseSpans, CoverExactlyThePixelsInside) {
  const cv::Size img(320, 240);
  for (const Ellipse& e : {Ellipse{{160.f, 120.f}, {20.f, 30.f}}, Ellipse{{10.3f, 5.7f}, {40.f, 25.f}},
                           Ellipse{{319.5f, 239.f}, {12.f, 7.f}}, Ellipse{{100.f, 100.f}, {0.4f, 0.4f}},
                           Ellipse{{-50.f, 100.f}, {10.f, 10.f}}}) {
    std::int64_t n = 0;
    int last_y = -1;
    for (Span s : EllipseSpans(e, img)) {
      EXPECT_GT(s.y, last_y);  // top to bottom, one span per row
      last_y = s.y;
      ASSERT_GE(s.x0, 0);
      ASSERT_LE(s.x1, img.width);
      for (int x = s.x0; x < s.x1; ++x) EXPECT_TRUE(inside(e, x, s.y)) << x << "," << s.y;
      if (s.x0 > 0) {
        EXPECT_TRUE(outside(e, s.x0 - 1, s.y));
      }
      if (s.x1 < img.width) {
        EXPECT_TRUE(outside(e, s.x1, s.y));
      }
      n += s.x1 - s.x0;
    }
    const auto [lo, hi] = brute_area(e, img);
    EXPECT_GE(n, lo);
    EXPECT_LE(n, hi);
    EXPECT_EQ(EllipseSpans(e, img).area(), n);
  }
  // A large ellipse well inside: close to pi a b.
  const Ellipse big{{160.f, 120.f}, {60.f, 90.f}};
  EXPECT_NEAR(static_cast<double>(EllipseSpans(big, img).area()), std::numbers::pi * 60 * 90,
              0.01 * std::numbers::pi * 60 * 90);
  // Degenerate ellipses have no pixels.
  EXPECT_EQ(EllipseSpans(Ellipse{{50.f, 50.f}, {0.f, 10.f}}, img).area(), 0);
  EXPECT_EQ(EllipseSpans(Ellipse{{NAN, 50.f}, {5.f, 10.f}}, img).area(), 0);
}

// A row step walks exactly the rows of the full walk that are multiples of
// it, with the same spans: the samplers' grid, without visiting the rest.
TEST(EllipseSpans, RowStepKeepsTheRowsOnItsGrid) {
  const cv::Size img(320, 240);
  for (const Ellipse& e : {Ellipse{{160.f, 120.f}, {20.f, 30.f}}, Ellipse{{10.3f, 5.7f}, {40.f, 25.f}},
                           Ellipse{{319.5f, 239.f}, {12.f, 7.f}}, Ellipse{{100.f, 100.f}, {0.4f, 0.4f}}}) {
    for (int step : {1, 2, 3, 7}) {
      std::vector<Span> want, got;
      for (Span s : EllipseSpans(e, img))
        if (s.y % step == 0) want.push_back(s);
      for (Span s : EllipseSpans(e, img, step)) got.push_back(s);
      ASSERT_EQ(got.size(), want.size()) << "step " << step;
      for (std::size_t i = 0; i < got.size(); ++i) {
        EXPECT_EQ(got[i].y, want[i].y);
        EXPECT_EQ(got[i].x0, want[i].x0);
        EXPECT_EQ(got[i].x1, want[i].x1);
      }
    }
  }
}

TEST(Projection, SizesFollowTheBodyModelAndDepth) {
  const auto calib = hal::StereoCalibration::ideal({320, 240}, 400.0, 0.12);
  const BodyModel body;
  const PersonProjection p = project_person({160.f, 60.f}, 2.0f, body, calib);
  EXPECT_FLOAT_EQ(p.head.half_axes.width, 20.f);   // 0.10 m * 400 / 2
  EXPECT_FLOAT_EQ(p.head.half_axes.height, 30.f);  // 0.15 m * 400 / 2
  EXPECT_FLOAT_EQ(p.torso.half_axes.width, 40.f);
  EXPECT_FLOAT_EQ(p.torso.half_axes.height, 60.f);
  EXPECT_FLOAT_EQ(p.torso.centre.y - p.head.centre.y, 90.f);  // 0.45 m * 400 / 2
  EXPECT_FLOAT_EQ(p.torso.centre.x, p.head.centre.x);
  // Twice as far: half the size.
  const PersonProjection q = project_person({160.f, 60.f}, 4.0f, body, calib);
  EXPECT_FLOAT_EQ(q.torso.half_axes.width, 20.f);
  EXPECT_EQ(project_person({160.f, 60.f}, 0.f, body, calib).head.half_axes.width, 0.f);
  const cv::Rect2f b = p.bounds();
  EXPECT_FLOAT_EQ(b.y, 30.f);
  EXPECT_FLOAT_EQ(b.y + b.height, 210.f);
  EXPECT_FLOAT_EQ(b.width, 80.f);

  BodyModel bad;
  bad.torso_width_m = -1.f;
  EXPECT_FALSE(bad.validate());
  EXPECT_TRUE(body.validate());
}

// The synthetic world draws the thesis' person model: the projection of the
// truth head must land on the rendered person, and the face rectangle leads
// back to the head centre.
TEST(Projection, MatchesTheRenderedPerson) {
  const std::string toml = R"([scenario]
loop = false
duration_s = 1.0
[[person]]
path = [[0.0, 0.2, 2.0]]
[[person]]
path = [[0.0, -0.9, 3.5]]
)";
  test::WorldFrame w = test::render_world(toml);
  ASSERT_EQ(w.frame.truth.count, 2);
  const BodyModel body;
  for (int i = 0; i < 2; ++i) {
    const hal::PersonTruth& t = w.frame.truth.people[static_cast<std::size_t>(i)];
    const float z = t.head_m[2];
    const float z_face = z - 0.5f * body.head_depth_m;  // what stereo sees
    // The truth rectangle is brow to chin: a detector box centred where the
    // face is, for this check of the geometry.
    BodyModel truth_box = body;
    truth_box.detector_box_below_head_m = body.face_below_head_m;
    const cv::Point2f head = head_from_face(t.face_rect, z_face, truth_box, w.calib);
    // The face rectangle back from the head: the truth's, to the pixel.
    const cv::Rect face = face_from_head(t.head_px, z_face, body, w.calib);
    EXPECT_NEAR(face.x, t.face_rect.x, 1) << i;
    EXPECT_NEAR(face.y, t.face_rect.y, 1) << i;
    EXPECT_NEAR(face.width, t.face_rect.width, 1) << i;
    EXPECT_NEAR(face.height, t.face_rect.height, 1) << i;
    // The rectangle is rounded to whole pixels.
    EXPECT_NEAR(head.x, t.head_px.x, 0.75) << i;
    EXPECT_NEAR(head.y, t.head_px.y, 0.75) << i;
    EXPECT_FLOAT_EQ(head_centre_depth(z_face, body), z);
    const cv::Point3f p = back_project(t.head_px, z, w.calib);
    EXPECT_NEAR(p.x, t.head_m[0], 0.01);
    EXPECT_NEAR(p.y, t.head_m[1], 0.01);
    // Most of the projection is the person (foreground at their depth).
    const PersonProjection proj = project_person(t.head_px, z, body, w.calib);
    std::int64_t n = 0, on_person = 0;
    for (const Ellipse* e : {&proj.head, &proj.torso})
      for (Span s : EllipseSpans(*e, w.calib.image_size))
        for (int x = s.x0; x < s.x1; ++x) {
          ++n;
          const float d = w.frame.truth.depth_m.at<float>(s.y, x);
          on_person += w.foreground.at<std::uint8_t>(s.y, x) && std::fabs(d - z) < 0.4f;
        }
    ASSERT_GT(n, 0);
    const double frac = static_cast<double>(on_person) / static_cast<double>(n);
    std::printf("person %d at %.1f m: %.0f%% of its projection is the person\n", i, static_cast<double>(z), 100 * frac);
    EXPECT_GT(frac, 0.85) << i;
  }
}
