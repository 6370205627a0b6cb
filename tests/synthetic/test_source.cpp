// SyntheticSource as a hal::FrameSource: lifecycle, pacing, end of stream.
#include <ctime>

#include "synth_test_util.hpp"

namespace rapport::drivers::synthetic {
namespace {

using testing::parse_or_die;

TEST(SyntheticSource, IdentityAndCalibration) {
  SyntheticSource s(parse_or_die("[camera]\nwidth = 640\nheight = 480\n"));
  EXPECT_EQ(s.kind(), "synthetic");
  EXPECT_TRUE(s.provides_truth());
  EXPECT_EQ(s.state(), hal::SourceState::Closed);
  EXPECT_EQ(s.frame_size(), cv::Size(640, 480));
  EXPECT_DOUBLE_EQ(s.calibration().fx, 800.0);
  EXPECT_FALSE(s.calibration().has_raw_model());  // ideal, already rectified
  EXPECT_DOUBLE_EQ(s.nominal_fps(), 15.0);
  ASSERT_TRUE(s.open().is_ok());
  ASSERT_TRUE(s.start().is_ok());
  hal::StereoFrame f;
  ASSERT_EQ(s.grab(f), hal::GrabStatus::Ok);
  EXPECT_EQ(f.right.size(), cv::Size(640, 480));
  EXPECT_EQ(f.truth.depth_m.size(), cv::Size(640, 480));
  EXPECT_TRUE(f.truth.valid);
  s.stop();
  EXPECT_EQ(s.state(), hal::SourceState::Stopped);
  EXPECT_EQ(s.grab(f), hal::GrabStatus::Error);
}

TEST(SyntheticSource, FiniteScenarioEnds) {
  SyntheticSource s(parse_or_die("[scenario]\nloop = false\nframes = 4\n"), {Pacing::AsFastAsPossible, {}, 3});
  ASSERT_TRUE(s.open().is_ok());
  ASSERT_TRUE(s.start().is_ok());
  hal::StereoFrame f;
  for (std::uint64_t i = 0; i < 4; ++i) {
    ASSERT_EQ(s.grab(f), hal::GrabStatus::Ok);
    EXPECT_EQ(f.sequence, i);
    EXPECT_EQ(f.source_id, 3u);
  }
  EXPECT_EQ(s.grab(f), hal::GrabStatus::EndOfStream);
  EXPECT_EQ(s.state(), hal::SourceState::EndOfStream);
  EXPECT_EQ(s.frames_rendered(), 4u);
}

TEST(SyntheticSource, LoopingScenarioKeepsGoing) {
  SyntheticSource s(parse_or_die("[scenario]\nloop = true\nframes = 3\n"), {Pacing::AsFastAsPossible, {}, 0});
  ASSERT_TRUE(s.open().is_ok());
  ASSERT_TRUE(s.start().is_ok());
  hal::StereoFrame f, first;
  ASSERT_EQ(s.grab(first), hal::GrabStatus::Ok);
  for (int i = 1; i < 7; ++i) ASSERT_EQ(s.grab(f), hal::GrabStatus::Ok);
  EXPECT_EQ(f.sequence, 6u);  // sequence keeps counting; scenario time wrapped to frame 0
}

TEST(SyntheticSource, RealtimePacingHoldsAbsoluteDeadlines) {
  SyntheticSource s(parse_or_die("[scenario]\nfps = 20.0\n"), {Pacing::Realtime, {}, 0});
  ASSERT_TRUE(s.open().is_ok());
  ASSERT_TRUE(s.start().is_ok());
  hal::StereoFrame f;
  std::int64_t prev = 0;
  const hal::Timestamp t0 = hal::now();
  for (int i = 0; i < 5; ++i) {
    ASSERT_EQ(s.grab(f), hal::GrabStatus::Ok);
    if (i > 0 && s.frames_skipped() == 0) {
      EXPECT_EQ(f.capture.mono_ns - prev, 50'000'000);  // nominal instants
    }
    prev = f.capture.mono_ns;
  }
  // Frames 0..4 are due at 0, 50, ..., 200 ms: grab can never return early.
  EXPECT_GE(hal::now().mono_ns - t0.mono_ns, 195'000'000);
  EXPECT_GE(f.sequence + 1, 5u);
}

TEST(SyntheticSource, LateConsumerSkipsAndCounts) {
  SyntheticSource s(parse_or_die("[scenario]\nfps = 50.0\n"), {Pacing::Realtime, {}, 0});
  ASSERT_TRUE(s.open().is_ok());
  ASSERT_TRUE(s.start().is_ok());
  hal::StereoFrame f;
  ASSERT_EQ(s.grab(f), hal::GrabStatus::Ok);
  timespec nap{0, 200'000'000};  // 10 periods
  nanosleep(&nap, nullptr);
  ASSERT_EQ(s.grab(f), hal::GrabStatus::Ok);
  EXPECT_GE(s.frames_skipped(), 8u);
  EXPECT_EQ(f.sequence, s.frames_skipped() + 1);
}

TEST(SyntheticSource, GrabBeforeStartFails) {
  SyntheticSource s(parse_or_die(""));
  hal::StereoFrame f;
  EXPECT_EQ(s.grab(f), hal::GrabStatus::Error);
  EXPECT_FALSE(s.start().is_ok());
}

}  // namespace
}  // namespace rapport::drivers::synthetic

namespace rapport::drivers::synthetic {
namespace {

TEST(SyntheticSource, CreateFromFileOrDefault) {
  auto d = SyntheticSource::create("default");
  ASSERT_TRUE(d.is_ok()) << d.message();
  EXPECT_EQ(d.value()->scenario().name, "default");
  auto f = SyntheticSource::create(std::string(RAPPORT_SCENARIO_DIR) + "/two_crossing.toml");
  ASSERT_TRUE(f.is_ok()) << f.message();
  EXPECT_EQ(f.value()->scenario().people.size(), 2u);
  EXPECT_FALSE(SyntheticSource::create("/nonexistent.toml").is_ok());
}

}  // namespace
}  // namespace rapport::drivers::synthetic
