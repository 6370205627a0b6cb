// AravisSource against arv-fake-gv-camera-0.8 on 127.0.0.1. The fake camera
// fills Mono8 images with the ramp ((x + y + block_id) % 255), which lets
// the tests check exactly how the stereo image was split.
#include <array>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string_view>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "fake_camera.hpp"
#include "rapport/drivers/camera/aravis/aravis_source.hpp"

namespace rapport::drivers {
namespace {

using Layout = AravisOptions::Layout;
using hal::GrabStatus;
using hal::SourceState;
using Clock = std::chrono::steady_clock;

class TempDir {
 public:
  TempDir() {
    std::string t = "/tmp/rapport-aravis-test-XXXXXX";
    if (mkdtemp(t.data()) != nullptr) path_ = t;
  }
  ~TempDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  std::string operator/(const std::string& rel) const { return path_ + "/" + rel; }

 private:
  std::string path_;
};

AravisOptions fake_options(Layout layout = Layout::SideBySide) {
  AravisOptions o;
  o.camera = test::FakeCamera::kAddress;
  o.layout = layout;
  o.pixel_format = "Mono8";
  o.frame_size = {320, 240};
  o.fps = 30.0;
  return o;
}

// Grabs until Ok or Error, at most `seconds`.
GrabStatus grab_within(AravisSource& src, hal::StereoFrame& out, double seconds = 5.0) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < deadline) {
    const GrabStatus g = src.grab(out);
    if (g != GrabStatus::Timeout) return g;
  }
  return GrabStatus::Timeout;
}

class FakeCameraTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string why = camera_.start();
    if (!why.empty()) GTEST_SKIP() << why;
  }
  test::FakeCamera camera_;
};

int ramp(int v) { return v % 255; }

TEST_F(FakeCameraTest, DeliversSideBySideFramesWithIncreasingSequence) {
  TempDir tmp;
  ASSERT_TRUE(hal::StereoCalibration::ideal({320, 240}, 410.0, 0.1).write_yaml(tmp / "calib.yml"));
  AravisOptions opts = fake_options();
  opts.calibration_path = tmp / "calib.yml";
  AravisSource src(opts);
  EXPECT_EQ(src.kind(), "aravis");
  auto s = src.open();
  ASSERT_TRUE(s) << s.message();
  EXPECT_EQ(src.state(), SourceState::Open);
  EXPECT_EQ(src.sensor_region(), cv::Size(640, 240));
  EXPECT_EQ(src.frame_size(), cv::Size(320, 240));
  EXPECT_EQ(src.calibration().fx, 410.0);
  EXPECT_NEAR(src.nominal_fps(), 30.0, 0.5);
  EXPECT_FALSE(src.provides_truth());
  EXPECT_FALSE(src.device_id().empty());
  ASSERT_TRUE(src.start());
  EXPECT_EQ(src.state(), SourceState::Running);

  hal::StereoFrame out;
  out.allocate(src.frame_size(), false);
  const uchar* left_data = out.left.data;
  std::vector<std::uint64_t> seq;
  std::int64_t last_mono = 0;
  for (int i = 0; i < 10; ++i) {
    const hal::Timestamp before = hal::now();
    ASSERT_EQ(grab_within(src, out), GrabStatus::Ok) << src.last_error();
    ASSERT_EQ(out.left.size(), cv::Size(320, 240));
    ASSERT_EQ(out.right.size(), cv::Size(320, 240));
    ASSERT_EQ(out.left.type(), CV_8UC3);
    seq.push_back(out.sequence);
    EXPECT_GT(out.capture.mono_ns, last_mono);
    EXPECT_LE(out.capture.mono_ns, hal::now().mono_ns);
    EXPECT_GT(out.capture.mono_ns, before.mono_ns - 1'000'000'000);
    last_mono = out.capture.mono_ns;

    // Left is columns [0, 320) of the ramp, right columns [320, 640).
    const int v0 = out.left.at<cv::Vec3b>(0, 0)[0];
    for (int y = 0; y < 240; y += 7) {
      for (int x = 0; x < 320; x += 5) {
        ASSERT_EQ(out.left.at<cv::Vec3b>(y, x), cv::Vec3b::all(static_cast<uchar>(ramp(v0 + x + y))))
            << "left " << x << "," << y;
        ASSERT_EQ(out.right.at<cv::Vec3b>(y, x)[1], ramp(v0 + 320 + x + y)) << "right " << x << "," << y;
      }
    }
  }
  for (std::size_t i = 1; i < seq.size(); ++i) EXPECT_GT(seq[i], seq[i - 1]);
  EXPECT_EQ(seq.back() - seq.front(), seq.size() - 1 + src.missed_frames());
  EXPECT_EQ(out.left.data, left_data) << "grab() fills the frame in place";
  src.stop();
  EXPECT_EQ(src.state(), SourceState::Stopped);
  EXPECT_EQ(src.grab(out), GrabStatus::Timeout);
}

TEST_F(FakeCameraTest, RowInterleavedSplitsEvenAndOddRows) {
  AravisSource src(fake_options(Layout::RowInterleaved));
  auto s = src.open();
  ASSERT_TRUE(s) << s.message();
  EXPECT_EQ(src.sensor_region(), cv::Size(320, 480));
  ASSERT_TRUE(src.start());
  hal::StereoFrame out;
  ASSERT_EQ(grab_within(src, out), GrabStatus::Ok) << src.last_error();
  const int v0 = out.left.at<cv::Vec3b>(0, 0)[0];
  for (int y = 0; y < 240; y += 3) {
    for (int x = 0; x < 320; x += 9) {
      ASSERT_EQ(out.left.at<cv::Vec3b>(y, x)[0], ramp(v0 + x + 2 * y));
      ASSERT_EQ(out.right.at<cv::Vec3b>(y, x)[0], ramp(v0 + x + 2 * y + 1));
    }
  }
}

TEST_F(FakeCameraTest, ColourFormatsArrive) {
  for (const char* fmt : {"RGB8", "BayerRG8"}) {
    AravisOptions opts = fake_options();
    opts.pixel_format = fmt;
    opts.frame_size = {160, 120};
    AravisSource src(opts);
    auto s = src.open();
    ASSERT_TRUE(s) << fmt << ": " << s.message();
    ASSERT_TRUE(src.start());
    hal::StereoFrame out;
    ASSERT_EQ(grab_within(src, out), GrabStatus::Ok) << fmt << ": " << src.last_error();
    EXPECT_EQ(out.left.size(), cv::Size(160, 120));
    EXPECT_EQ(out.right.type(), CV_8UC3);
  }
}

TEST_F(FakeCameraTest, SequenceKeepsIncreasingAcrossBlockIdWrapAndRestart) {
  AravisOptions opts = fake_options();
  opts.frame_size = {32, 16};
  opts.fps = 200.0;  // the fake camera starts near block id 65400: wraps within a second
  AravisSource src(opts);
  auto s = src.open();
  ASSERT_TRUE(s) << s.message();
  ASSERT_TRUE(src.start());
  hal::StereoFrame out;
  std::uint64_t first = 0, last = 0;
  for (int i = 0; i < 250; ++i) {
    ASSERT_EQ(grab_within(src, out), GrabStatus::Ok) << src.last_error();
    if (i == 0) {
      first = out.sequence;
    } else {
      EXPECT_GT(out.sequence, last) << "frame " << i;
    }
    last = out.sequence;
  }
  if (first > 65000 && first < 65535 - 250) {
    EXPECT_GT(last, 65535u) << "crossed the 16-bit wrap";
  }

  src.stop();
  ASSERT_TRUE(src.start()) << "restart after stop";
  ASSERT_EQ(grab_within(src, out), GrabStatus::Ok) << src.last_error();
  EXPECT_GT(out.sequence, last);
}

TEST_F(FakeCameraTest, CameraGoneMeansErrorAndFailed) {
  AravisSource src(fake_options());
  ASSERT_TRUE(src.open());
  ASSERT_TRUE(src.start());
  hal::StereoFrame out;
  ASSERT_EQ(grab_within(src, out), GrabStatus::Ok) << src.last_error();
  camera_.stop();
  // Frames already queued still come out; then grab() times out until
  // Aravis' heartbeat notices (about 10 s) and the source fails.
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  GrabStatus g = GrabStatus::Timeout;
  int late_frames = 0;
  while (Clock::now() < deadline && (g = src.grab(out)) != GrabStatus::Error) {
    if (g == GrabStatus::Ok) ++late_frames;
  }
  EXPECT_EQ(g, GrabStatus::Error) << late_frames << " frames after the camera stopped";
  EXPECT_LE(late_frames, 8) << "at most the buffer pool's worth";
  EXPECT_EQ(src.state(), SourceState::Failed);
  EXPECT_NE(src.last_error().find("lost control"), std::string::npos) << src.last_error();
  EXPECT_EQ(src.grab(out), GrabStatus::Error);
}

std::uint64_t counter(const AravisSource& src, std::string_view name) {
  std::array<hal::Counter, hal::kMaxSourceCounters> all{};
  const std::size_t n = src.report_counters(all);
  for (std::size_t i = 0; i < n; ++i)
    if (name == all[i].name) return all[i].value;
  ADD_FAILURE() << "no counter " << name;
  return 0;
}

// Issue 16: Aravis' statistics and the stream thread's scheduling reach
// STATUS through the source's counters.
TEST_F(FakeCameraTest, CountersShowTheStreamStatisticsAndItsThread) {
  AravisSource src(fake_options());
  ASSERT_TRUE(src.open());
  ASSERT_TRUE(src.start());
  hal::StereoFrame out;
  for (int i = 0; i < 10; ++i) ASSERT_EQ(grab_within(src, out), GrabStatus::Ok) << src.last_error();
  EXPECT_GE(counter(src, "completed_buffers"), 9u);
  EXPECT_EQ(counter(src, "failures"), 0u);
  EXPECT_EQ(counter(src, "missing_packets"), 0u) << "loopback loses nothing";
  (void)counter(src, "resent_packets");
  (void)counter(src, "missed_frames");
  // The stream thread started and asked for SCHED_FIFO: granted or refused.
  EXPECT_EQ(counter(src, "stream_realtime") + counter(src, "stream_realtime_refused"), 1u);
}

// Issue 16: a GigE camera that went away comes back to frames within 2 s of
// its return, reopened as the daemon's camera thread does: [source] retry_s
// (0.5 s by default) after each failed attempt, then open, start, grab.
TEST_F(FakeCameraTest, FramesFlowAgainWithinTwoSecondsOfTheCamerasReturn) {
  AravisSource src(fake_options());
  ASSERT_TRUE(src.open());
  ASSERT_TRUE(src.start());
  hal::StereoFrame out;
  ASSERT_EQ(grab_within(src, out), GrabStatus::Ok) << src.last_error();
  const std::uint64_t before = out.sequence;
  camera_.stop();
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  GrabStatus g = GrabStatus::Timeout;
  while (Clock::now() < deadline && (g = src.grab(out)) != GrabStatus::Error) {
  }
  ASSERT_EQ(g, GrabStatus::Error) << "control-lost never came";
  src.stop();
  EXPECT_FALSE(src.open()) << "reopened with the camera away";
  ASSERT_EQ(camera_.start(), "");
  const auto back = Clock::now();
  bool flowing = false;
  while (!flowing && Clock::now() - back < std::chrono::seconds(10)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // retry_s
    src.stop();
    flowing = src.open() && src.start() && grab_within(src, out, 0.5) == GrabStatus::Ok;
  }
  const double recovery = std::chrono::duration<double>(Clock::now() - back).count();
  ASSERT_TRUE(flowing) << src.last_error();
  std::cout << "aravis: frames again " << recovery << " s after the camera came back\n";
  EXPECT_LE(recovery, 2.0);
  EXPECT_GT(out.sequence, before) << "sequence numbers keep increasing across the reopen";
}

TEST_F(FakeCameraTest, GrabBeforeStartIsAnError) {
  AravisSource src(fake_options());
  ASSERT_TRUE(src.open());
  hal::StereoFrame out;
  EXPECT_EQ(src.grab(out), GrabStatus::Error);
  EXPECT_NE(src.last_error().find("start"), std::string::npos);
}

// --- configuration errors: no camera needed ------------------------------

TEST(AravisConfig, MissingCalibrationIsNamed) {
  AravisOptions o = fake_options();
  o.calibration_path = "/tmp/rapport-no-such-dir/calib.yml";
  AravisSource src(o);
  auto s = src.open();
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("/tmp/rapport-no-such-dir/calib.yml"), std::string::npos) << s.message();
  EXPECT_EQ(src.state(), SourceState::Failed);
  EXPECT_EQ(src.last_error(), s.message());
}

TEST(AravisConfig, CalibrationOfAnotherSizeIsRejected) {
  TempDir tmp;
  ASSERT_TRUE(hal::StereoCalibration::ideal({640, 480}, 400, 0.1).write_yaml(tmp / "c.yml"));
  AravisOptions o = fake_options();
  o.calibration_path = tmp / "c.yml";
  AravisSource src(o);
  auto s = src.open();
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("640x480"), std::string::npos) << s.message();
}

TEST(AravisConfig, UnsupportedFormatsAndLayouts) {
  AravisOptions o = fake_options();
  o.pixel_format = "Mono16";
  EXPECT_FALSE(AravisSource(o).open());
  o = fake_options(Layout::RowInterleaved);
  o.pixel_format = "BayerRG8";
  auto s = AravisSource(o).open();
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("Bayer"), std::string::npos) << s.message();
}

TEST(AravisConfig, NoCameraAtTheAddress) {
  if (test::gvcp_port_bound()) GTEST_SKIP() << "a GigE Vision device is listening on loopback";
  AravisOptions o = fake_options();
  o.camera = "127.0.0.1";  // nothing listens there now
  AravisSource src(o);
  auto s = src.open();
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("127.0.0.1"), std::string::npos) << s.message();
  EXPECT_EQ(src.state(), SourceState::Failed);
}

}  // namespace
}  // namespace rapport::drivers
