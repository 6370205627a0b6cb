// Geometry of the synthetic world against closed-form projections.
#include <cmath>
#include <fstream>

#include "synth_test_util.hpp"

namespace rapport::drivers::synthetic {
namespace {

using testing::parse_or_die;
using testing::render_frame;

constexpr double kF = 400, kCx = 159.5, kCy = 119.5, kCamH = 1.2;

TEST(SyntheticGeometry, RoomDepthMatchesRayPlaneIntersection) {
  const Scenario sc =
      parse_or_die("[room]\nwidth_m = 3.0\ndepth_m = 7.0\nheight_m = 2.7\n[camera]\nnoise_sigma = 0.0\n");
  hal::StereoFrame f;
  render_frame(sc, f);
  ASSERT_TRUE(f.truth.valid);
  ASSERT_EQ(f.truth.depth_m.type(), CV_32FC1);
  // Centre: the back wall.
  EXPECT_NEAR(f.truth.depth_m.at<float>(120, 160), 7.0, 1e-4);
  // Bottom rows: the floor, Z = h * fy / (v - cy).
  for (int v : {200, 239}) EXPECT_NEAR(f.truth.depth_m.at<float>(v, 160), kCamH * kF / (v - kCy), 1e-3) << v;
  // Top rows: the ceiling, Z = (H - h) * fy / (cy - v).
  EXPECT_NEAR(f.truth.depth_m.at<float>(0, 160), (2.7 - kCamH) * kF / kCy, 1e-3);
  // Side walls at x = -1.5 (left of the right camera) and +1.5: Z = 1.5 fx / |u - cx|.
  EXPECT_NEAR(f.truth.depth_m.at<float>(120, 0), 1.5 * kF / kCx, 1e-3);
  EXPECT_NEAR(f.truth.depth_m.at<float>(120, 319), 1.5 * kF / (319 - kCx), 1e-3);
}

TEST(SyntheticGeometry, BoxFrontFaceDepthAndPosition) {
  const Scenario sc =
      parse_or_die("[camera]\nnoise_sigma = 0.0\n[[furniture]]\ncenter = [0.5, 2.5]\nsize = [0.6, 1.6, 0.4]\n");
  hal::StereoFrame f;
  render_frame(sc, f);
  // Front face at z = 2.3 spans x in [0.2, 0.8], y in [0, 1.6].
  const double z = 2.3;
  const int u = static_cast<int>(std::lround(kCx + kF * 0.5 / z));
  const int v = static_cast<int>(std::lround(kCy + kF * (kCamH - 0.8) / z));
  EXPECT_NEAR(f.truth.depth_m.at<float>(v, u), z, 1e-4);
  // The camera (x = 0) sees the box's left side face (x = 0.2, z 2.3..2.7) too;
  // rays left of its back edge miss the box and meet the floor far behind.
  const int u_side = static_cast<int>(std::lround(kCx + kF * 0.2 / 2.5));
  const float z_side = f.truth.depth_m.at<float>(v, u_side);
  EXPECT_NEAR(z_side, 0.2 * kF / (u_side - kCx), 1e-3);
  EXPECT_GT(z_side, 2.3f);
  EXPECT_LT(z_side, 2.7f);
  const int u_out = static_cast<int>(std::floor(kCx + kF * 0.2 / 2.7)) - 1;
  EXPECT_GT(f.truth.depth_m.at<float>(v, u_out), 5.0f);
}

TEST(SyntheticGeometry, HeadTruthIsProjectionOfHeadPosition) {
  for (double x : {-0.6, 0.0, 0.4}) {
    for (double z : {1.0, 2.0, 3.5}) {
      const Scenario sc =
          parse_or_die("[camera]\nnoise_sigma = 0.0\n[[person]]\nid = 7\nhead_height_m = 1.3\npath = [[0.0, " +
                       std::to_string(x) + ", " + std::to_string(z) + "]]\n");
      hal::StereoFrame f;
      render_frame(sc, f);
      ASSERT_EQ(f.truth.count, 1);
      const hal::PersonTruth& p = f.truth.people[0];
      EXPECT_EQ(p.id, 7);
      if (std::abs(kF * x / z) > kCx) {  // beyond the 44 degree field of view
        EXPECT_FALSE(p.in_view);
        continue;
      }
      EXPECT_TRUE(p.in_view);
      // Camera frame: x right, y down, z forward; right camera at the origin.
      EXPECT_NEAR(p.head_m[0], x, 1e-5);
      EXPECT_NEAR(p.head_m[1], kCamH - 1.3, 1e-5);
      EXPECT_NEAR(p.head_m[2], z, 1e-5);
      EXPECT_NEAR(p.distance_m, std::sqrt(x * x + 0.01 + z * z), 1e-4);
      EXPECT_NEAR(p.head_px.x, kCx + kF * x / z, 1e-3);
      EXPECT_NEAR(p.head_px.y, kCy + kF * (kCamH - 1.3) / z, 1e-3);
      // The ray through the head centre meets the front of the 0.22 m deep head.
      const float d = f.truth.depth_m.at<float>(static_cast<int>(std::lround(p.head_px.y)),
                                                static_cast<int>(std::lround(p.head_px.x)));
      EXPECT_NEAR(d, z - 0.11, 0.012) << "x " << x << " z " << z;
      // The face rectangle is about 0.17 m wide at the front surface and holds the head pixel.
      EXPECT_NEAR(p.face_rect.width, kF * 0.17 / (z - 0.11), 1.5);
      EXPECT_TRUE(p.face_rect.contains(cv::Point(static_cast<int>(p.head_px.x), static_cast<int>(p.head_px.y))));
      EXPECT_GT(p.visible_fraction, 0.9f);
    }
  }
}

TEST(SyntheticGeometry, TorsoIsBelowHeadAtThesisOffsets) {
  // Torso 0.45 m below the head centre: the torso centre pixel must be at the
  // torso's front depth (0.13 m deep half-axis).
  const Scenario sc =
      parse_or_die("[camera]\nnoise_sigma = 0.0\n[[person]]\nhead_height_m = 1.62\npath = [[0.0, 0.0, 3.0]]\n");
  hal::StereoFrame f;
  render_frame(sc, f);
  const double v_torso = kCy + kF * (kCamH - (1.62 - 0.45)) / 3.0;
  EXPECT_NEAR(f.truth.depth_m.at<float>(static_cast<int>(std::lround(v_torso)), 160), 3.0 - 0.13, 0.01);
  // 0.45 m to the side is clear of the torso (half width 0.20) and the hanging arm.
  EXPECT_GT(f.truth.depth_m.at<float>(static_cast<int>(std::lround(v_torso)),
                                      static_cast<int>(std::lround(kCx + kF * 0.45 / 3.0))),
            5.0f);
}

TEST(SyntheticGeometry, SchedulesDriveTruthPoseAndCues) {
  const Scenario sc = parse_or_die(R"([scenario]
fps = 10.0
[[person]]
path = [[0.0, 0.0, 2.0], [2.0, 1.0, 4.0]]
yaw = [[0.0, 0.0], [2.0, 40.0]]
pitch = [[0.0, -10.0]]
smile = [[0.0, false], [1.0, true]]
left_arm = [[0.0, "down"], [0.5, "raised"]]
right_arm = [[0.0, "extended"]]
motion = [[0.0, "none"], [1.5, "shake"]]
)");
  hal::StereoFrame f;
  render_frame(sc, f, 10);  // t = 1.0 s
  const hal::PersonTruth& p = f.truth.people[0];
  EXPECT_NEAR(p.head_m[0], 0.5, 1e-5);
  EXPECT_NEAR(p.head_m[2], 3.0, 1e-5);
  EXPECT_NEAR(p.yaw_deg, 20.0, 1e-4);
  EXPECT_NEAR(p.pitch_deg, -10.0, 1e-4);
  EXPECT_TRUE(p.smile);
  EXPECT_EQ(p.left_arm, hal::ArmState::Raised);
  EXPECT_EQ(p.right_arm, hal::ArmState::Extended);
  EXPECT_EQ(p.motion, hal::HeadMotion::None);
  // Shaking adds a yaw oscillation around the scheduled value.
  float lo = 1e9f, hi = -1e9f;
  for (std::uint64_t i = 16; i < 20; ++i) {
    render_frame(sc, f, i);
    EXPECT_EQ(f.truth.people[0].motion, hal::HeadMotion::Shake);
    lo = std::min(lo, f.truth.people[0].yaw_deg);
    hi = std::max(hi, f.truth.people[0].yaw_deg);
  }
  EXPECT_GT(hi - lo, 10.f);
}

TEST(SyntheticGeometry, ExtendedArmComesTowardTheCamera) {
  const std::string base = "[camera]\nnoise_sigma = 0.0\n[[person]]\nhead_height_m = 1.6\npath = [[0.0, 0.0, 2.5]]\n";
  hal::StereoFrame down, ext;
  render_frame(parse_or_die(base), down);
  render_frame(parse_or_die(base + "right_arm = [[0.0, \"extended\"]]\n"), ext);
  double min_down = 1e9, min_ext = 1e9;
  cv::minMaxLoc(down.truth.depth_m, &min_down);
  cv::minMaxLoc(ext.truth.depth_m, &min_ext);
  EXPECT_NEAR(min_down, 2.5 - 0.13, 0.05);  // the torso front
  EXPECT_LT(min_ext, 2.5 - 0.4);            // the hand reaches ~0.55 m forward
}

TEST(SyntheticGeometry, FocalScalesWithWidth) {
  const Scenario sc = parse_or_die("[camera]\nwidth = 640\nheight = 480\n");
  const hal::StereoCalibration c = sc.camera.calibration();
  EXPECT_DOUBLE_EQ(c.fx, 800.0);
  EXPECT_DOUBLE_EQ(c.cx, 319.5);
  EXPECT_DOUBLE_EQ(c.baseline_m, 0.12);
  const Scenario given = parse_or_die("[camera]\nwidth = 640\nheight = 480\nfocal_px = 500.0\n");
  EXPECT_DOUBLE_EQ(given.camera.calibration().fx, 500.0);
}

}  // namespace
}  // namespace rapport::drivers::synthetic

namespace rapport::drivers::synthetic {
namespace {

TEST(SyntheticGeometry, DefaultScenarioDistractorsAreInView) {
  auto sc = default_scenario();
  ASSERT_TRUE(sc.is_ok());
  hal::StereoFrame f;
  testing::render_frame(sc.value(), f, 0);
  int skin = 0, face = 0;
  for (const PosterSpec& p : sc->posters) {
    ASSERT_EQ(p.wall, Wall::Back) << "side walls are outside the field of view";
    const double z = sc->room.depth_m;
    const int u = static_cast<int>(std::lround(kCx + kF * p.u / z));
    const int v = static_cast<int>(std::lround(kCy + kF * (sc->camera.height_m - p.y) / z));
    ASSERT_TRUE(cv::Rect(0, 0, 320, 240).contains({u, v})) << "poster at " << p.u;
    EXPECT_NEAR(f.truth.depth_m.at<float>(v, u), z, 1e-3);
    const cv::Vec3b c = f.right.at<cv::Vec3b>(v, u);
    if (p.kind == PosterKind::Skin) {
      ++skin;
      EXPECT_GT(c[2], c[1]);  // R > G > B
      EXPECT_GT(c[1], c[0]);
    }
    face += p.kind == PosterKind::Face ? 1 : 0;
  }
  EXPECT_EQ(skin, 1);
  EXPECT_EQ(face, 1);
}

}  // namespace
}  // namespace rapport::drivers::synthetic
