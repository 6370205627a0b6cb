#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "rapport/hal/calibration.hpp"
#include "rapport/hal/frame_source.hpp"
#include "rapport/hal/stereo_frame.hpp"
#include "rapport/hal/text_file.hpp"

using namespace rapport::hal;
namespace fs = std::filesystem;

namespace {
std::string temp_path(const std::string& name) {
  return (fs::temp_directory_path() / ("rapport-hal-" + std::to_string(::getpid()) + "-" + name)).string();
}
}  // namespace

TEST(StereoCalibration, IdealPairIsRectifiedAndCentred) {
  auto c = StereoCalibration::ideal({640, 480}, 800.0, 0.12);
  EXPECT_TRUE(c.validate());
  EXPECT_DOUBLE_EQ(c.cx, 319.5);
  EXPECT_DOUBLE_EQ(c.cy, 239.5);
  EXPECT_FALSE(c.has_raw_model());
  EXPECT_DOUBLE_EQ(c.depth_from_disparity(c.disparity_from_depth(2.5)), 2.5);
  EXPECT_DOUBLE_EQ(c.depth_from_disparity(48.0), 800.0 * 0.12 / 48.0);
  auto maps = c.rectification_maps();
  ASSERT_TRUE(maps);
  EXPECT_TRUE(maps->identity);
}

TEST(StereoCalibration, YamlRoundTripWithRawModel) {
  StereoCalibration c = StereoCalibration::ideal({320, 240}, 400.0, 0.12);
  c.K_left = (cv::Mat_<double>(3, 3) << 401, 0, 160, 0, 402, 121, 0, 0, 1);
  c.K_right = (cv::Mat_<double>(3, 3) << 399, 0, 158, 0, 398, 119, 0, 0, 1);
  c.D_left = (cv::Mat_<double>(1, 5) << -0.1, 0.01, 0, 0, 0);
  c.D_right = (cv::Mat_<double>(1, 5) << -0.12, 0.02, 0, 0, 0);
  c.R = cv::Mat::eye(3, 3, CV_64F);
  c.T = (cv::Mat_<double>(3, 1) << -0.12, 0, 0);
  const std::string path = temp_path("calib.yml");
  ASSERT_TRUE(c.write_yaml(path));
  auto r = StereoCalibration::read_yaml(path);
  ASSERT_TRUE(r) << r.message();
  EXPECT_EQ(r->image_size, c.image_size);
  EXPECT_DOUBLE_EQ(r->fx, c.fx);
  EXPECT_DOUBLE_EQ(r->baseline_m, c.baseline_m);
  EXPECT_EQ(cv::norm(r->K_left, c.K_left), 0.0);
  EXPECT_EQ(cv::norm(r->D_right, c.D_right), 0.0);
  EXPECT_EQ(cv::norm(r->T, c.T), 0.0);
  auto maps = r->rectification_maps();
  ASSERT_TRUE(maps) << maps.message();
  EXPECT_FALSE(maps->identity);
  EXPECT_EQ(maps->left_x.size(), c.image_size);
  fs::remove(path);
}

TEST(StereoCalibration, ReadErrorsNameTheFileAndKey) {
  auto missing = StereoCalibration::read_yaml("/nonexistent/calib.yml");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.message().find("/nonexistent/calib.yml"), std::string::npos);

  const std::string path = temp_path("partial.yml");
  std::ofstream(path)
      << "%YAML:1.0\n---\nimage_width: 320\nimage_height: 240\nfx: 400.\nfy: 400.\ncx: 160.\ncy: 120.\n";
  auto partial = StereoCalibration::read_yaml(path);
  ASSERT_FALSE(partial);
  EXPECT_NE(partial.message().find("baseline_m"), std::string::npos) << partial.message();

  std::ofstream(path) << "%YAML:1.0\n---\nimage_width: 320\nimage_height: 240\nfx: -1.\nfy: 400.\n"
                         "cx: 160.\ncy: 120.\nbaseline_m: 0.12\n";
  auto negative = StereoCalibration::read_yaml(path);
  ASSERT_FALSE(negative);
  EXPECT_NE(negative.message().find("focal"), std::string::npos) << negative.message();

  std::ofstream(path) << "not: [yaml";
  EXPECT_FALSE(StereoCalibration::read_yaml(path));
  fs::remove(path);
}

TEST(StereoCalibration, ShippedDefaultReads) {
  auto r = StereoCalibration::read_yaml(RAPPORT_SOURCE_DIR "/config/calibration.yml");
  ASSERT_TRUE(r) << r.message();
  EXPECT_EQ(r->image_size, cv::Size(320, 240));
  EXPECT_DOUBLE_EQ(r->fx, 400.0);
  EXPECT_DOUBLE_EQ(r->baseline_m, 0.12);
}

TEST(StereoFrame, CopyKeepsPreallocatedBuffers) {
  StereoFrame a, b;
  a.allocate({64, 48}, true);
  b.allocate({64, 48}, true);
  a.left.setTo(cv::Scalar(1, 2, 3));
  a.right.setTo(cv::Scalar(4, 5, 6));
  a.truth.depth_m.setTo(cv::Scalar(2.0));
  a.sequence = 42;
  a.truth.valid = true;
  a.truth.count = 1;
  a.truth.people[0].id = 7;
  const void* left = b.left.data;
  const void* depth = b.truth.depth_m.data;
  b.copy_from(a);
  EXPECT_EQ(b.left.data, left);
  EXPECT_EQ(b.truth.depth_m.data, depth);
  EXPECT_EQ(b.sequence, 42u);
  EXPECT_EQ(b.truth.people[0].id, 7);
  EXPECT_EQ(cv::norm(a.right, b.right), 0.0);
  EXPECT_TRUE(b.allocated_for({64, 48}));
  EXPECT_FALSE(b.allocated_for({32, 48}));
}

TEST(Hal, NamesAndClocks) {
  EXPECT_STREQ(to_string(SourceState::Failed), "failed");
  EXPECT_STREQ(to_string(ArmState::Waving), "waving");
  EXPECT_STREQ(to_string(HeadMotion::Nod), "nod");
  const Timestamp t1 = now(), t2 = now();
  EXPECT_GE(t2.mono_ns, t1.mono_ns);
  EXPECT_GT(t1.wall_ns, 1'600'000'000'000'000'000LL);
}

// Issue 18, defect 9: a directory given where a file belongs was read as an
// empty text (an empty config, an empty scenario) and ran.
TEST(TextFile, ADirectoryIsAnErrorNotAnEmptyFile) {
  const auto dir = rapport::hal::read_text_file(RAPPORT_SOURCE_DIR "/config");
  ASSERT_FALSE(dir);
  EXPECT_NE(dir.message().find("config: is a directory"), std::string::npos) << dir.message();
  const auto missing = rapport::hal::read_text_file(RAPPORT_SOURCE_DIR "/no/such/file.toml");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.message().find("file.toml: cannot open: No such file or directory"), std::string::npos)
      << missing.message();
  const auto file = rapport::hal::read_text_file(RAPPORT_SOURCE_DIR "/config/rapportd.toml");
  ASSERT_TRUE(file) << file.message();
  EXPECT_NE(file.value().find("[cues]"), std::string::npos);
}
