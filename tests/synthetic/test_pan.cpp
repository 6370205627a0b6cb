// A panning camera ([camera] pan): the schedule, and the rotated rig's
// geometry against closed-form projections.
#include <cmath>
#include <numbers>
#include <string>

#include "synth_test_util.hpp"

namespace rapport::drivers::synthetic {
namespace {

using ::testing::HasSubstr;
using testing::parse_or_die;
using testing::render_frame;

constexpr double kF = 400, kCx = 159.5, kCy = 119.5, kCamH = 1.2;
constexpr double kDeg = std::numbers::pi / 180;

std::string error_of(const std::string& toml) {
  auto r = parse_scenario(toml, "bad.toml", ".");
  EXPECT_FALSE(r.is_ok());
  return r.message();
}

std::string pan_of(double deg) { return "pan = [[0.0, " + std::to_string(deg) + "]]\n"; }

// First column of row v, scanning from the left, whose depth is below zmax.
int first_column_nearer(const cv::Mat& depth, int v, float zmax) {
  for (int u = 0; u < depth.cols; ++u)
    if (depth.at<float>(v, u) < zmax) return u;
  return -1;
}

// First column of row v, from the left, whose green is below 80 (a dark box).
int first_dark_column(const cv::Mat& bgr, int v) {
  for (int u = 0; u < bgr.cols; ++u)
    if (bgr.at<cv::Vec3b>(v, u)[1] < 80) return u;
  return -1;
}

TEST(SyntheticPan, ScheduleParsesAndInterpolates) {
  const Scenario sc = parse_or_die("[camera]\npan = [[0.0, 0.0], [2.0, 30.0], [4.0, 30.0], [5.0, -10.0]]\n");
  ASSERT_EQ(sc.camera.pan_deg.size(), 4u);
  EXPECT_DOUBLE_EQ(sample(sc.camera.pan_deg, 1.0, 0.0), 15.0);
  EXPECT_DOUBLE_EQ(sample(sc.camera.pan_deg, 3.0, 0.0), 30.0);
  EXPECT_DOUBLE_EQ(sample(sc.camera.pan_deg, 4.5, 0.0), 10.0);
  EXPECT_DOUBLE_EQ(sample(sc.camera.pan_deg, 9.0, 0.0), -10.0);
  EXPECT_DOUBLE_EQ(sample_rate(sc.camera.pan_deg, 1.0), 15.0);
  EXPECT_DOUBLE_EQ(sample_rate(sc.camera.pan_deg, 3.0), 0.0);    // a hold between equal keys
  EXPECT_DOUBLE_EQ(sample_rate(sc.camera.pan_deg, 4.5), -40.0);  // turning back left
  EXPECT_DOUBLE_EQ(sample_rate(sc.camera.pan_deg, 5.0), 0.0);    // the last key: no ramp after it
  EXPECT_TRUE(parse_or_die("").camera.pan_deg.empty());          // default: no pan
}

TEST(SyntheticPan, BadScheduleNamesCameraPan) {
  EXPECT_THAT(error_of("[camera]\npan = [[0.0, 10.0], [1.0, 95.0]]\n"),
              HasSubstr("bad.toml: camera.pan[1][1]: value 95 outside [-90, 90]"));
  EXPECT_THAT(error_of("[camera]\npan = [[0.0, -90.5]]\n"), HasSubstr("camera.pan[0][1]: value -90.5 outside"));
  EXPECT_THAT(error_of("[camera]\npan = [[0.0]]\n"), HasSubstr("camera.pan[0]: expected [time, value]"));
  EXPECT_THAT(error_of("[camera]\npan = [[0.0, \"left\"]]\n"), HasSubstr("camera.pan[0][1]: expected a number"));
  EXPECT_THAT(error_of("[camera]\npan = [[1.0, 0.0], [1.0, 5.0]]\n"),
              HasSubstr("camera.pan[1]: key times must increase"));
  EXPECT_THAT(error_of("[camera]\npan = 10.0\n"), HasSubstr("camera.pan: expected an array"));
  // The limits themselves are allowed.
  EXPECT_EQ(parse_or_die("[camera]\npan = [[0.0, -90.0], [1.0, 90.0]]\n").camera.pan_deg.size(), 2u);
}

TEST(SyntheticPan, TruthReportsHeadingAndRate) {
  const Scenario sc = parse_or_die("[scenario]\nfps = 10.0\n[camera]\npan = [[1.0, 0.0], [3.0, 40.0]]\n");
  hal::StereoFrame f;
  struct Case {
    std::uint64_t frame;
    float deg, rate;
  };
  // Before the first key, at it (the ramp starts), mid-ramp, at and after the end.
  for (const Case c :
       {Case{0, 0, 0}, Case{10, 0, 20}, Case{15, 10, 20}, Case{20, 20, 20}, Case{30, 40, 0}, Case{35, 40, 0}}) {
    render_frame(sc, f, c.frame);
    EXPECT_NEAR(f.truth.camera_pan_deg, c.deg, 1e-4) << "frame " << c.frame;
    EXPECT_FLOAT_EQ(f.truth.camera_pan_rate_dps, c.rate) << "frame " << c.frame;
  }
  hal::StereoFrame level;
  render_frame(parse_or_die(""), level);
  EXPECT_EQ(level.truth.camera_pan_deg, 0.f);
  EXPECT_EQ(level.truth.camera_pan_rate_dps, 0.f);
  // copy_from carries them (recordings and queues copy frames).
  render_frame(sc, f, 15);
  hal::StereoFrame copy;
  copy.allocate(f.right.size(), true);
  copy.copy_from(f);
  EXPECT_EQ(copy.truth.camera_pan_deg, f.truth.camera_pan_deg);
  EXPECT_EQ(copy.truth.camera_pan_rate_dps, 20.f);
}

// The truth's yaw is in the camera's axes, as its positions are: someone
// who faces the room's -z is turned by the pan to a camera that has turned.
TEST(SyntheticPan, TruthYawIsInTheCamerasAxes) {
  const Scenario sc =
      parse_or_die("[camera]\npan = [[0.0, 25.0]]\n[[person]]\npath = [[0.0, 0.5, 2.5]]\nyaw = [[0.0, -10.0]]\n");
  hal::StereoFrame f;
  render_frame(sc, f);
  ASSERT_EQ(f.truth.count, 1);
  EXPECT_NEAR(f.truth.people[0].yaw_deg, 15.f, 1e-4f);
}

// The room's depth along a row against the rotated rays' nearest face.
TEST(SyntheticPan, RoomDepthFollowsTheRotatedRays) {
  for (double deg : {40.0, -40.0, 75.0}) {
    const Scenario sc = parse_or_die("[camera]\nnoise_sigma = 0.0\n" + pan_of(deg));
    hal::StereoFrame f;
    render_frame(sc, f);
    const double c = std::cos(deg * kDeg), s = std::sin(deg * kDeg);
    const int v = 118;  // just above the horizon: far to the floor and the ceiling
    const double b = -(v - kCy) / kF;
    int side = 0;
    for (int u = 0; u < 320; u += 7) {
      const double a = (u - kCx) / kF;
      const double dx = c * a + s, dz = c - s * a;
      double t = dz > 0 ? 7.0 / dz : 1e30;
      const double tx = 3.0 / std::abs(dx);
      side += tx < t ? 1 : 0;
      t = std::min({t, tx, (2.7 - kCamH) / b});
      EXPECT_NEAR(f.truth.depth_m.at<float>(v, u), t, 1e-4 * t) << deg << " deg, u " << u;
    }
    EXPECT_GT(side, 5) << "the turned camera sees a side wall";
  }
}

TEST(SyntheticPan, PanningTowardsAPersonCentresTheirHead) {
  const double x = 0.8, z = 2.5, head_y = 1.3;
  const std::string person = "[[person]]\nhead_height_m = 1.3\npath = [[0.0, 0.8, 2.5]]\n";
  hal::StereoFrame level, turned;
  render_frame(parse_or_die("[camera]\nnoise_sigma = 0.0\n" + person), level);
  const double deg = std::atan2(x, z) / kDeg;
  render_frame(parse_or_die("[camera]\nnoise_sigma = 0.0\n" + pan_of(deg) + person), turned);
  ASSERT_EQ(level.truth.count, 1);
  ASSERT_EQ(turned.truth.count, 1);
  const hal::PersonTruth& p0 = level.truth.people[0];
  const hal::PersonTruth& p = turned.truth.people[0];
  EXPECT_NEAR(p0.head_px.x, kCx + kF * x / z, 1e-3);  // off centre without pan
  EXPECT_GT(static_cast<double>(p0.head_px.x) - kCx, 100);
  // Turned: on the optical axis, at the head's range.
  const double range = std::hypot(x, z);
  EXPECT_NEAR(p.head_px.x, kCx, 0.5);
  EXPECT_NEAR(p.head_px.y, kCy + kF * (kCamH - head_y) / range, 0.05);
  EXPECT_NEAR(p.head_m[0], 0.0, 1e-4);
  EXPECT_NEAR(p.head_m[1], kCamH - head_y, 1e-5);
  EXPECT_NEAR(p.head_m[2], range, 1e-4);
  EXPECT_NEAR(p.distance_m, p0.distance_m, 1e-4);
  EXPECT_TRUE(p.in_view);
  // The ray through the head centre meets the (world-aligned) head ellipsoid
  // obliquely: the centre-to-surface distance along it is between the x and z
  // half-axes (0.10, 0.11).
  const double th = std::atan2(x, z);
  const double front = 1 / std::sqrt(std::pow(std::sin(th) / 0.10, 2) + std::pow(std::cos(th) / 0.11, 2));  // ~0.109
  const float d = turned.truth.depth_m.at<float>(static_cast<int>(std::lround(p.head_px.y)),
                                                 static_cast<int>(std::lround(p.head_px.x)));
  EXPECT_NEAR(d, range - front, 0.012);
  EXPECT_NEAR(p.face_rect.width, kF * 0.17 / (range - 0.11), 1.5);
  EXPECT_TRUE(p.face_rect.contains(cv::Point(static_cast<int>(p.head_px.x), static_cast<int>(p.head_px.y))));
  EXPECT_GT(p.visible_fraction, 0.9f);
  // Someone 45 degrees to the right is outside the level view and in the turned one.
  const std::string wide = "[[person]]\npath = [[0.0, 2.0, 2.0]]\n";
  render_frame(parse_or_die(wide), level);
  render_frame(parse_or_die("[camera]\n" + pan_of(45) + wide), turned);
  EXPECT_FALSE(level.truth.people[0].in_view);
  EXPECT_TRUE(turned.truth.people[0].in_view);
  EXPECT_NEAR(turned.truth.people[0].head_px.x, kCx, 0.5);
}

// A box whose left front edge stands on the optical axis (x = 0): panning by
// theta moves it to cx - fx tan(theta); its front face's depth follows the
// turned rays.
TEST(SyntheticPan, VerticalEdgeShiftsByFocalTimesTanPan) {
  const std::string box =
      "[room]\ntexture_contrast = 0.0\n[[furniture]]\ncenter = [0.6, 3.25]\nsize = [1.2, 1.8, 0.5]\n";
  const int v = 120;  // camera height: on the box (0..1.8 m)
  for (double deg : {0.0, 6.0, -6.0, 12.0}) {
    const Scenario sc = parse_or_die("[camera]\nnoise_sigma = 0.0\n" + pan_of(deg) + box);
    hal::StereoFrame f;
    render_frame(sc, f);
    const double edge = kCx - kF * std::tan(deg * kDeg);  // x = 0 at z = 3 from the camera at x = 0
    const int u = first_column_nearer(f.truth.depth_m, v, 4.f);
    EXPECT_GE(u, static_cast<int>(std::ceil(edge)) - 1) << deg;
    EXPECT_LE(u, static_cast<int>(std::ceil(edge)) + 1) << deg;
    // On the front face (z = 3) the depth is 3 / (cos - sin a) along the turned ray.
    const double c = std::cos(deg * kDeg), s = std::sin(deg * kDeg), a = (u + 20 - kCx) / kF;
    EXPECT_NEAR(f.truth.depth_m.at<float>(v, u + 20), 3.0 / (c - s * a), 1e-4) << deg;
    // The image agrees: the box is darker than the (untextured) back wall around it.
    EXPECT_LT(f.right.at<cv::Vec3b>(v, u + 3)[1] + 30, f.right.at<cv::Vec3b>(v, u - 3)[1]) << deg;
  }
}

// A chessboard standing square to the world at (1, 1.2, 2.5): the turned
// rig looking at it meets its plane z = 2.5 along the rotated ray.
TEST(SyntheticPan, BoardsAreHitByTheTurnedRays) {
  const double deg = std::atan2(1.0, 2.5) / kDeg;
  const Scenario sc = parse_or_die("[camera]\nnoise_sigma = 0.0\n" + pan_of(deg) +
                                   "[[board]]\nsquare_m = 0.05\npose = [[0.0, 1.0, 1.2, 2.5, 0, 0, 0]]\n");
  hal::StereoFrame f;
  render_frame(sc, f);
  const double c = std::cos(deg * kDeg), s = std::sin(deg * kDeg);
  for (int u : {150, 160, 170}) {
    const double a = (u - kCx) / kF;
    EXPECT_NEAR(f.truth.depth_m.at<float>(120, u), 2.5 / (c - s * a), 1e-4) << u;
  }
}

// The left camera turns with the rig about the reference camera: a vertical
// edge seen through a turned rig still has disparity fx * baseline / Z.
TEST(SyntheticPan, LeftCameraTurnsWithTheRig) {
  const double deg = -45, base = 0.5;
  // The box's front-left edge at (-2, 2): straight ahead of the turned rig,
  // and the left silhouette from both cameras (both are right of x = -2).
  const Scenario sc =
      parse_or_die("[camera]\nnoise_sigma = 0.0\nbaseline_m = 0.5\n" + pan_of(deg) +
                   "[room]\ntexture_contrast = 0.0\n[[furniture]]\ncenter = [-1.5, 2.25]\nsize = [1.0, 1.6, 0.5]\n"
                   "color = [20, 20, 20]\n");
  hal::StereoFrame f;
  render_frame(sc, f);
  const int v = 120;
  const int ur = first_dark_column(f.right, v), ul = first_dark_column(f.left, v);
  ASSERT_GE(ur, 0);
  ASSERT_GE(ul, 0);
  EXPECT_NEAR(ur, kCx, 1.5);               // centred: the heading points at the edge
  const double zc = 2.0 * std::sqrt(2.0);  // the edge's camera-frame depth
  const double c = std::cos(deg * kDeg), s = std::sin(deg * kDeg), a = (ur + 1 - kCx) / kF;
  EXPECT_NEAR(f.truth.depth_m.at<float>(v, ur + 1), 2.0 / (c - s * a), 1e-3);  // the front face, z = 2
  EXPECT_NEAR(ul - ur, kF * base / zc, 1.0);  // 70.7 px; an unturned baseline gives ~57
}

// The rotated path is continuous with the level one: a heading of 1e-4
// degrees renders what no pan does, up to texel-boundary flips.
TEST(SyntheticPan, TinyPanMatchesNoPan) {
  auto sc = default_scenario();
  ASSERT_TRUE(sc.is_ok());
  Scenario turned = sc.value();
  turned.camera.pan_deg = {{0.0, 1e-4}};
  hal::StereoFrame a, b;
  render_frame(sc.value(), a, 150);
  render_frame(turned, b, 150);
  EXPECT_FALSE(cv::countNonZero(a.truth.depth_m != b.truth.depth_m) == 0) << "1e-4 degrees took the level path";
  // A ray grazing a silhouette may change surface; all others move by ~1e-5 m.
  cv::Mat dz;
  cv::absdiff(a.truth.depth_m, b.truth.depth_m, dz);
  EXPECT_LT(cv::countNonZero(dz > 1e-3), 10);
  cv::Mat di;
  cv::absdiff(a.right, b.right, di);
  EXPECT_LT(cv::mean(di)[1], 0.5);
  cv::absdiff(a.left, b.left, di);
  EXPECT_LT(cv::mean(di)[1], 0.5);
  for (int i = 0; i < a.truth.count; ++i) {
    const auto si = static_cast<std::size_t>(i);
    EXPECT_NEAR(a.truth.people[si].head_px.x, b.truth.people[si].head_px.x, 0.01);
    EXPECT_NEAR(a.truth.people[si].visible_fraction, b.truth.people[si].visible_fraction, 0.01);
  }
}

}  // namespace
}  // namespace rapport::drivers::synthetic
