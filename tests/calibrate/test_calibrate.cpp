// Stereo calibration on the synthetic world: a chessboard at 36 poses
// (board.toml), rendered by the same ideal pair whose focal length and
// baseline the calibration must find again.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "board_views.hpp"
#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "stereo_calibration.hpp"

namespace rapport::calibrate {
namespace {

const std::string kBoardScenario = RAPPORT_SOURCE_DIR "/tests/calibrate/board.toml";
const Board kBoard{{9, 6}, 0.035};

// Offers `frames` frames of the scenario (all of them: 0) to a collector.
ViewCollector collect(const drivers::synthetic::Scenario& sc, int frames, std::uint64_t seed) {
  drivers::synthetic::SyntheticSource src(sc, {drivers::synthetic::Pacing::AsFastAsPossible, seed, 0});
  EXPECT_TRUE(src.open());
  EXPECT_TRUE(src.start());
  ViewCollector views(kBoard, src.frame_size());
  const int n = frames > 0 ? frames : sc.frame_count();
  hal::StereoFrame f;
  for (int i = 0; i < n; ++i) {
    if (src.grab(f) != hal::GrabStatus::Ok) break;
    (void)views.offer(f.left, f.right, f.sequence);
  }
  return views;
}

drivers::synthetic::Scenario board_scenario() {
  auto sc = drivers::synthetic::load_scenario(kBoardScenario);
  EXPECT_TRUE(sc) << sc.message();
  return sc.value();
}

// The renderer's ideal pair (f 400 px, baseline 120 mm at 320x240) found
// again from its images alone, with other sensor noise as well.
TEST(Calibrate, RecoversTheRenderersFocalLengthAndBaseline) {
  const drivers::synthetic::Scenario sc = board_scenario();
  const double f = sc.camera.focal(), b = sc.camera.baseline_m;
  for (const std::uint64_t seed : {3u, 11u}) {
    const ViewCollector views = collect(sc, 0, seed);
    auto r = calibrate(views.views(), kBoard, views.image_size());
    ASSERT_TRUE(r) << r.message();
    const hal::StereoCalibration& c = r->calibration;
    std::printf("[ measured ] seed %llu: %d views, RMS %.3f px, epipolar mean %.3f max %.3f px, baseline %.2f mm, "
                "f %.2f / %.2f px, rectified %.2f px\n",
                static_cast<unsigned long long>(seed), r->views, r->rms_px, r->epipolar_mean_px, r->epipolar_max_px,
                r->baseline_m * 1000, c.K_left.at<double>(0, 0), c.K_right.at<double>(0, 0), c.fx);
    EXPECT_GE(r->views, 15);
    for (const double fx : {c.K_left.at<double>(0, 0), c.K_right.at<double>(0, 0), c.K_right.at<double>(1, 1), c.fx})
      EXPECT_NEAR(fx, f, 0.01 * f) << "seed " << seed;
    EXPECT_NEAR(r->baseline_m, b, 0.001) << "seed " << seed;
    EXPECT_NEAR(c.baseline_m, b, 0.001) << "seed " << seed;
    EXPECT_LT(r->epipolar_max_px, 0.5) << "seed " << seed;
    EXPECT_LT(r->rms_px, 0.5) << "seed " << seed;

    // The file a source reads: the same model, and it rectifies.
    const std::string path = ::testing::TempDir() + "/calibration.yml";
    ASSERT_TRUE(c.write_yaml(path));
    auto back = hal::StereoCalibration::read_yaml(path);
    ASSERT_TRUE(back) << back.message();
    EXPECT_TRUE(back->has_raw_model());
    EXPECT_DOUBLE_EQ(back->fx, c.fx);
    EXPECT_DOUBLE_EQ(back->baseline_m, c.baseline_m);
    auto maps = back->rectification_maps();
    ASSERT_TRUE(maps) << maps.message();
    EXPECT_FALSE(maps->identity);
  }
}

// The corners OpenCV finds on the rendered board are where the board's
// geometry projects them: the renderer places square edges to a fraction
// of a pixel, which is what the figures above rest on.
TEST(Calibrate, RenderedCornersAreWhereTheBoardProjects) {
  auto sc =
      drivers::synthetic::parse_scenario("[camera]\nnoise_sigma = 0.0\n[[board]]\nsquares = [10, 7]\nsquare_m = 0.035\n"
                                         "pose = [[0.0, 0.03, 1.21, 1.1, 0, 0, 0]]\n",
                                         "inline", ".");
  ASSERT_TRUE(sc) << sc.message();
  drivers::synthetic::SyntheticSource src(sc.value(), {drivers::synthetic::Pacing::AsFastAsPossible, {}, 0});
  ASSERT_TRUE(src.open());
  ASSERT_TRUE(src.start());
  hal::StereoFrame f;
  ASSERT_EQ(src.grab(f), hal::GrabStatus::Ok);
  ViewCollector views(kBoard, src.frame_size());
  ASSERT_EQ(views.offer(f.left, f.right, 0), ViewCollector::Outcome::Added);
  const std::vector<cv::Point2f>& got = views.views()[0].right;
  // Inner corner (r, c) is at x = 0.03 - 4.5 sq + c sq, height 1.21 + 3 sq - r sq... in the
  // reference camera at height 1.2, 1.1 m away (f 400, centre (159.5, 119.5)).
  const double sq = 0.035, z = 1.1, fpx = sc->camera.focal();
  double worst = 0, sum = 0;
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 9; ++c) {
      const double x = 0.03 + (c - 4.0) * sq, y = 1.21 + (2.5 - r) * sq;
      const cv::Point2d want(159.5 + fpx * x / z, 119.5 - fpx * (y - 1.2) / z);
      const cv::Point2f p = got[static_cast<std::size_t>(r) * 9 + static_cast<std::size_t>(c)];
      const double e = cv::norm(cv::Point2d(static_cast<double>(p.x), static_cast<double>(p.y)) - want);
      worst = std::max(worst, e);
      sum += e;
    }
  }
  std::printf("[ measured ] corners from the board's projection: mean %.3f px, worst %.3f px\n", sum / 54, worst);
  EXPECT_LT(sum / 54, 0.1);
  EXPECT_LT(worst, 0.2);
}

TEST(Calibrate, RefusesTooFewViews) {
  const ViewCollector views = collect(board_scenario(), 40, 3);
  auto r = calibrate(views.views(), kBoard, views.image_size());
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("distinct views, at least 15 are needed"), std::string::npos) << r.message();
}

// Twenty places across the view, near and far, but the board always square
// to the camera: the views say nothing of the focal length.
TEST(Calibrate, RefusesBoardsThatAreNeverTilted) {
  std::string poses;
  for (int i = 0; i < 20; ++i) {
    // Four distances, five places across and three up and down at each,
    // as far out as the board stays in view.
    // (The left camera sees the board fx b / z pixels further right.)
    const int ring = i / 5;
    const double z = 1.1 + 0.35 * ring, across = -1 + 0.5 * (i % 5), down = (i % 3) - 1.0;
    const double x = -0.06 + across * (0.4 * z - 0.29), y = 1.2 + down * (0.3 * z - 0.19);
    char key[96];
    std::snprintf(key, sizeof key, "[%.1f, %.3f, %.3f, %.3f, 0, 0, 0],", 0.5 * i, x, y, z);
    poses += key;
  }
  auto sc = drivers::synthetic::parse_scenario("[scenario]\nduration_s = 10\n[[board]]\nsquares = [10, 7]\n"
                                               "square_m = 0.035\npose = [" +
                                                   poses + "]\n",
                                               "inline", ".");
  ASSERT_TRUE(sc) << sc.message();
  const ViewCollector views = collect(sc.value(), 0, 3);
  ASSERT_GE(views.views().size(), 15u) << views.count(ViewCollector::Outcome::Similar) << " similar, "
                                       << views.count(ViewCollector::Outcome::OneEye) << " in one eye, "
                                       << views.count(ViewCollector::Outcome::NoBoard) << " without the board";
  auto r = calibrate(views.views(), kBoard, views.image_size());
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("coverage too poor"), std::string::npos) << r.message();
  EXPECT_NE(r.message().find("skew spans"), std::string::npos) << r.message();
  EXPECT_NE(r.message().find("tilt the board"), std::string::npos) << r.message();
}

struct ToolRun {
  int exit_code = -1;
  std::string out;
};

ToolRun run(const std::string& command) {
  ToolRun r;
  FILE* p = popen(command.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), p) != nullptr) r.out += buf.data();
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// The tool on a recording (rapport-synth writes rapportd --record's format),
// as a user runs it: a file and a report, or a refusal and exit 1.
TEST(Calibrate, TheToolCalibratesFromARecording) {
  const std::string dir = ::testing::TempDir() + "/calibrate_recording";
  std::filesystem::remove_all(dir);
  ASSERT_EQ(run(std::string(RAPPORT_SYNTH_BIN) + " -q " + kBoardScenario + " " + dir).exit_code, 0);
  const std::string out = ::testing::TempDir() + "/calibrate_out.yml";
  std::filesystem::remove(out);
  const std::string tool = std::string(RAPPORT_CALIBRATE_BIN) + " --config /dev/null --source replay:" + dir +
                           " --fast --board 9x6 --square 0.035 --out " + out;
  const ToolRun ok = run(tool + " --json 2>/dev/null");
  ASSERT_EQ(ok.exit_code, 0) << ok.out;
  const auto j = nlohmann::json::parse(ok.out);
  EXPECT_NEAR(j["fx_right"].get<double>(), 400.0, 4.0);
  EXPECT_NEAR(j["baseline_m"].get<double>(), 0.12, 0.001);
  EXPECT_LT(j["epipolar_max_px"].get<double>(), 0.5);
  auto c = hal::StereoCalibration::read_yaml(out);
  ASSERT_TRUE(c) << c.message();
  EXPECT_TRUE(c->has_raw_model());

  // --views stops as soon as there are enough.
  const ToolRun early = run(tool + " --views 16 --json 2>/dev/null");
  ASSERT_EQ(early.exit_code, 0) << early.out;
  const auto je = nlohmann::json::parse(early.out);
  EXPECT_EQ(je["views"].get<int>(), 16);
  EXPECT_LT(je["frames"].get<int>(), j["frames"].get<int>());

  const ToolRun refused = run(tool + " --frames 30 2>&1");
  EXPECT_EQ(refused.exit_code, 1) << refused.out;
  EXPECT_NE(refused.out.find("refused after 30 frames"), std::string::npos) << refused.out;
}

}  // namespace
}  // namespace rapport::calibrate
