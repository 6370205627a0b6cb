// rapport-synth writes a recording that reads back as the frames it rendered.
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include <unistd.h>

#include <gtest/gtest.h>

#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "rapport/drivers/recording.hpp"

namespace rapport::drivers::synthetic {
namespace {

TEST(RapportSynth, RecordingRoundTrip) {
  const auto dir = std::filesystem::temp_directory_path() / ("rapport-synth-test-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const std::string scenario = std::string(RAPPORT_SCENARIO_DIR) + "/two_crossing.toml";
  const std::string cmd = std::string(RAPPORT_SYNTH_TOOL) + " -q " + scenario + " " + dir.string() +
                          " --frames 6 --seed 9";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;

  auto rec = RecordingReader::open(dir.string());
  ASSERT_TRUE(rec.is_ok()) << rec.message();
  EXPECT_TRUE(rec->complete());
  EXPECT_TRUE(rec->has_truth());
  ASSERT_EQ(rec->frame_count(), 6u);
  EXPECT_NEAR(rec->recorded_fps(), 15.0, 1e-3);
  EXPECT_DOUBLE_EQ(rec->calibration().fx, 400.0);
  EXPECT_DOUBLE_EQ(rec->calibration().baseline_m, 0.12);

  auto sc = load_scenario(scenario);
  ASSERT_TRUE(sc.is_ok());
  SyntheticSource src(sc.value(), {Pacing::AsFastAsPossible, 9, 0});
  ASSERT_TRUE(src.open().is_ok());
  hal::StereoFrame want, got;
  for (std::size_t i : {0u, 5u}) {
    ASSERT_EQ(src.render(i, want), hal::GrabStatus::Ok);
    ASSERT_TRUE(rec->read(i, got).is_ok());
    EXPECT_EQ(got.sequence, i);
    EXPECT_EQ(cv::norm(want.left, got.left, cv::NORM_INF), 0.0);  // PNG is lossless
    EXPECT_EQ(cv::norm(want.right, got.right, cv::NORM_INF), 0.0);
    ASSERT_TRUE(got.truth.valid);
    ASSERT_EQ(got.truth.count, 2);
    for (int k = 0; k < 2; ++k) {
      const auto& a = want.truth.people[static_cast<std::size_t>(k)];
      const auto& b = got.truth.people[static_cast<std::size_t>(k)];
      EXPECT_EQ(a.id, b.id);
      EXPECT_NEAR(a.head_px.x, b.head_px.x, 1e-3);
      EXPECT_EQ(a.face_rect, b.face_rect);
      EXPECT_NEAR(a.visible_fraction, b.visible_fraction, 1e-4);
    }
    // Depth comes back to the recording's precision.
    const float d_want = want.truth.depth_m.at<float>(120, 160), d_got = got.truth.depth_m.at<float>(120, 160);
    EXPECT_NEAR(d_want, d_got, 2e-3);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rapport::drivers::synthetic
