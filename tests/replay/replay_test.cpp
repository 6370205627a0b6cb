// ReplaySource: pacing, fast mode, looping, truth pass-through and failure
// while running. Timing bounds are deliberately loose (shared CI machines).
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "rapport/drivers/camera/replay/replay_source.hpp"
#include "test_util.hpp"

namespace rapport {
namespace {

namespace fs = std::filesystem;
using drivers::ReplayOptions;
using drivers::ReplaySource;
using hal::GrabStatus;
using hal::SourceState;
using test::TempDir;
using Clock = std::chrono::steady_clock;

const cv::Size kSize{64, 48};

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Grabs until Ok, EndOfStream or Error (Timeout just retries).
GrabStatus grab_next(ReplaySource& src, hal::StereoFrame& out) {
  for (;;) {
    const GrabStatus g = src.grab(out);
    if (g != GrabStatus::Timeout) return g;
  }
}

std::unique_ptr<ReplaySource> started(const std::string& dir, ReplayOptions::Pace pace, bool loop = false) {
  auto src = std::make_unique<ReplaySource>(ReplayOptions{dir, pace, loop});
  auto s = src->open();
  EXPECT_TRUE(s) << s.message();
  EXPECT_EQ(src->state(), SourceState::Open);
  s = src->start();
  EXPECT_TRUE(s) << s.message();
  return src;
}

TEST(Replay, FastModePlaysEveryFrameThenEndOfStream) {
  TempDir tmp;
  test::write_recording(tmp.path(), 5, true);
  auto src = started(tmp.path(), ReplayOptions::Pace::Fast);
  EXPECT_EQ(src->kind(), "replay");
  EXPECT_TRUE(src->provides_truth());
  EXPECT_EQ(src->frame_size(), kSize);
  EXPECT_NEAR(src->nominal_fps(), 15.0, 1e-6);
  EXPECT_EQ(src->state(), SourceState::Running);

  hal::StereoFrame out, expected;
  out.allocate(src->frame_size(), src->provides_truth());
  for (int i = 0; i < 5; ++i) {
    const hal::Timestamp before = hal::now();
    ASSERT_EQ(src->grab(out), GrabStatus::Ok) << src->last_error();
    test::fill_frame(expected, kSize, i, true);
    EXPECT_TRUE(test::same_image(out.left, expected.left));
    EXPECT_TRUE(test::same_image(out.right, expected.right));
    EXPECT_EQ(out.sequence, expected.sequence);
    EXPECT_EQ(out.source_id, expected.source_id);
    EXPECT_GE(out.capture.mono_ns, before.mono_ns) << "capture time is the replay's clock";
    EXPECT_TRUE(out.truth.valid);
    EXPECT_EQ(out.truth.count, 2);
    EXPECT_EQ(out.truth.people[1].face_rect, expected.truth.people[1].face_rect);
    EXPECT_EQ(src->recording()->timestamp(src->position() - 1).mono_ns, expected.capture.mono_ns);
  }
  EXPECT_EQ(src->grab(out), GrabStatus::EndOfStream);
  EXPECT_EQ(src->state(), SourceState::EndOfStream);
  EXPECT_EQ(src->grab(out), GrabStatus::EndOfStream);
}

TEST(Replay, RecordedPaceFollowsTheRecordedTimestamps) {
  TempDir tmp;
  constexpr int kFrames = 9;  // 8 intervals at 15 fps: 0.533 s
  test::write_recording(tmp.path(), kFrames, false);
  auto src = started(tmp.path(), ReplayOptions::Pace::Recorded);
  hal::StereoFrame out;
  out.allocate(kSize, false);
  ASSERT_EQ(grab_next(*src, out), GrabStatus::Ok);
  const std::int64_t first_mono = out.capture.mono_ns;
  const auto t0 = Clock::now();
  for (int i = 1; i < kFrames; ++i) ASSERT_EQ(grab_next(*src, out), GrabStatus::Ok);
  const double took = seconds_since(t0);
  EXPECT_GT(took, 0.45);
  EXPECT_LT(took, 1.5);
  EXPECT_GT(static_cast<double>(out.capture.mono_ns - first_mono) * 1e-9, 0.45);
}

TEST(Replay, FastModeIgnoresRecordedGaps) {
  TempDir tmp;
  test::write_recording(tmp.path(), 5, false, /*period_ns=*/1'000'000'000);  // 4 s recorded
  auto src = started(tmp.path(), ReplayOptions::Pace::Fast);
  hal::StereoFrame out;
  const auto t0 = Clock::now();
  for (int i = 0; i < 5; ++i) ASSERT_EQ(src->grab(out), GrabStatus::Ok) << src->last_error();
  EXPECT_LT(seconds_since(t0), 2.0);
  EXPECT_NEAR(src->nominal_fps(), 1.0, 1e-9);
}

TEST(Replay, LongGapYieldsTimeoutsAndStopInterruptsThem) {
  TempDir tmp;
  test::write_recording(tmp.path(), 2, false, /*period_ns=*/3'000'000'000);
  auto src = started(tmp.path(), ReplayOptions::Pace::Recorded);
  hal::StereoFrame out;
  ASSERT_EQ(src->grab(out), GrabStatus::Ok);
  const auto t0 = Clock::now();
  EXPECT_EQ(src->grab(out), GrabStatus::Timeout) << "a 3 s gap is not slept in one grab()";
  EXPECT_LT(seconds_since(t0), 1.0);

  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
    src->stop();
  });
  const auto t1 = Clock::now();
  GrabStatus g = GrabStatus::Ok;
  while ((g = src->grab(out)) == GrabStatus::Timeout && src->state() == SourceState::Running) {
  }
  stopper.join();
  EXPECT_EQ(g, GrabStatus::Timeout);
  EXPECT_EQ(src->state(), SourceState::Stopped);
  EXPECT_LT(seconds_since(t1), 1.5) << "stop() is noticed within kMaxBlockNs, not after the gap";
  EXPECT_EQ(src->grab(out), GrabStatus::Timeout) << "stopped: nothing";

  // Restarting resumes with the next frame, due immediately.
  ASSERT_TRUE(src->start());
  const auto t2 = Clock::now();
  ASSERT_EQ(src->grab(out), GrabStatus::Ok) << src->last_error();
  EXPECT_LT(seconds_since(t2), 1.0);
  EXPECT_EQ(out.sequence, 101u);
}

TEST(Replay, LoopingKeepsSequenceIncreasingAndBuffersInPlace) {
  TempDir tmp;
  test::write_recording(tmp.path(), 3, true);  // sequences 100..102
  auto src = started(tmp.path(), ReplayOptions::Pace::Fast, /*loop=*/true);
  hal::StereoFrame out, first;
  out.allocate(kSize, true);
  const uchar* left = out.left.data;
  const uchar* right = out.right.data;
  const uchar* depth = out.truth.depth_m.data;
  std::uint64_t last = 0;
  for (int i = 0; i < 10; ++i) {
    ASSERT_EQ(src->grab(out), GrabStatus::Ok) << src->last_error();
    EXPECT_EQ(out.sequence, 100u + static_cast<std::uint64_t>(i)) << "span 3, no gaps";
    if (i > 0) {
      EXPECT_GT(out.sequence, last);
    }
    last = out.sequence;
    if (i == 0) first.copy_from(out);
    if (i == 6) {
      EXPECT_TRUE(test::same_image(out.left, first.left)) << "frame 6 is frame 0 again";
    }
  }
  EXPECT_EQ(src->loops(), 3u);
  EXPECT_EQ(src->state(), SourceState::Running);
  EXPECT_EQ(out.left.data, left);
  EXPECT_EQ(out.right.data, right);
  EXPECT_EQ(out.truth.depth_m.data, depth);
}

TEST(Replay, LoopingPreservesRecordedSequenceGaps) {
  TempDir tmp;
  {
    auto w = drivers::RecordingWriter::create(tmp.path(), test::test_calibration(kSize));
    ASSERT_TRUE(w);
    hal::StereoFrame f;
    for (int i : {0, 1, 3}) {  // frame 2 was dropped while recording
      test::fill_frame(f, kSize, i, false);
      ASSERT_TRUE(w->write(f));
    }
    ASSERT_TRUE(w->close());
  }
  auto src = started(tmp.path(), ReplayOptions::Pace::Fast, true);
  hal::StereoFrame out;
  std::vector<std::uint64_t> seq;
  for (int i = 0; i < 6; ++i) {
    ASSERT_EQ(src->grab(out), GrabStatus::Ok);
    seq.push_back(out.sequence);
  }
  EXPECT_EQ(seq, (std::vector<std::uint64_t>{100, 101, 103, 104, 105, 107}));
}

TEST(Replay, RecordedPaceLoopsWithoutBurst) {
  TempDir tmp;
  test::write_recording(tmp.path(), 3, false, /*period_ns=*/100'000'000);  // loop period 0.3 s
  auto src = started(tmp.path(), ReplayOptions::Pace::Recorded, true);
  hal::StereoFrame out;
  const auto t0 = Clock::now();
  for (int i = 0; i < 7; ++i) ASSERT_EQ(grab_next(*src, out), GrabStatus::Ok);
  const double took = seconds_since(t0);  // frame 6 due at 0.6 s
  EXPECT_GT(took, 0.5);
  EXPECT_LT(took, 1.6);
}

TEST(Replay, DirectoryDeletedWhileRunningFailsCleanly) {
  TempDir tmp;
  const std::string dir = tmp / "rec";
  test::write_recording(dir, 5, true);
  auto src = started(dir, ReplayOptions::Pace::Fast);
  hal::StereoFrame out;
  out.allocate(kSize, true);
  ASSERT_EQ(src->grab(out), GrabStatus::Ok);
  ASSERT_EQ(src->grab(out), GrabStatus::Ok);
  fs::remove_all(dir);
  EXPECT_EQ(src->grab(out), GrabStatus::Error);
  EXPECT_EQ(src->state(), SourceState::Failed);
  const std::string e = src->last_error();
  EXPECT_NE(e.find(dir + "/left/000002.png"), std::string::npos) << e;
  EXPECT_EQ(src->grab(out), GrabStatus::Error) << "stays failed";
  EXPECT_EQ(out.left.size(), kSize);
  auto s = src->start();
  EXPECT_FALSE(s);
  EXPECT_NE(s.message().find("failed"), std::string::npos) << s.message();
}

TEST(Replay, SingleMissingFileMidRunFails) {
  TempDir tmp;
  test::write_recording(tmp.path(), 4, true);
  auto src = started(tmp.path(), ReplayOptions::Pace::Fast);
  hal::StereoFrame out;
  ASSERT_EQ(src->grab(out), GrabStatus::Ok);
  fs::remove(tmp / "depth/000001.png");
  EXPECT_EQ(src->grab(out), GrabStatus::Error);
  EXPECT_EQ(src->state(), SourceState::Failed);
  EXPECT_NE(src->last_error().find("depth/000001.png"), std::string::npos) << src->last_error();
}

// Issue 18, defects 1 and 2: a frame that cannot be decoded is a final
// failure naming the file. Its pixels (or the previous frame's) are never
// delivered, and neither a retry (the daemon's stop(), open(), start()) nor
// looping brings back frames already delivered.
TEST(Replay, CorruptFrameIsAFinalFailureNeverARewind) {
  for (const bool truncate : {false, true})
    for (const bool loop : {false, true}) {
      SCOPED_TRACE(std::string(truncate ? "truncated" : "random bytes") + (loop ? ", loop" : ", no loop"));
      TempDir tmp;
      test::write_recording(tmp.path(), 6, true);  // sequences 100..105
      const std::string png = test::slurp(tmp / "left/000003.png");
      cv::RNG rng(7);
      std::string junk(5000, '\0');
      for (char& c : junk) c = static_cast<char>(rng.uniform(0, 256));
      test::spit(tmp / "left/000003.png", truncate ? png.substr(0, png.size() / 2) : junk);
      auto src = started(tmp.path(), ReplayOptions::Pace::Fast, loop);
      hal::StereoFrame out;
      out.allocate(kSize, true);
      std::vector<std::uint64_t> delivered;
      GrabStatus g = GrabStatus::Ok;
      hal::StereoFrame last_good;
      for (int i = 0; i < 20 && (g = src->grab(out)) == GrabStatus::Ok; ++i) {
        delivered.push_back(out.sequence);
        last_good.copy_from(out);
      }
      EXPECT_EQ(delivered, (std::vector<std::uint64_t>{100, 101, 102}));
      EXPECT_EQ(g, GrabStatus::Error);
      EXPECT_TRUE(test::same_image(out.left, last_good.left)) << "the failed grab left the frame alone";
      EXPECT_EQ(src->state(), SourceState::Failed);
      EXPECT_NE(src->last_error().find(tmp / "left/000003.png"), std::string::npos) << src->last_error();

      // What the daemon's retry does.
      src->stop();
      const Status reopened = src->open();
      if (reopened) (void)src->start();
      for (int i = 0; i < 20 && src->grab(out) == GrabStatus::Ok; ++i) delivered.push_back(out.sequence);
      EXPECT_EQ(delivered, (std::vector<std::uint64_t>{100, 101, 102})) << "a retry re-delivered frames";
      EXPECT_EQ(src->state(), SourceState::Failed);
      EXPECT_NE(src->last_error().find(tmp / "left/000003.png"), std::string::npos) << src->last_error();
    }
}

TEST(Replay, OpenFailureIsReported) {
  TempDir tmp;
  ReplaySource src(ReplayOptions{tmp / "missing", ReplayOptions::Pace::Fast, false});
  auto s = src.open();
  ASSERT_FALSE(s);
  EXPECT_EQ(src.state(), SourceState::Failed);
  EXPECT_NE(src.last_error().find(tmp / "missing"), std::string::npos) << src.last_error();
  EXPECT_FALSE(src.provides_truth());
  EXPECT_FALSE(src.start());
}

TEST(Replay, GrabBeforeStartIsAnError) {
  TempDir tmp;
  test::write_recording(tmp.path(), 1, false);
  ReplaySource src(ReplayOptions{tmp.path(), ReplayOptions::Pace::Fast, false});
  ASSERT_TRUE(src.open());
  EXPECT_FALSE(src.provides_truth());
  hal::StereoFrame out;
  EXPECT_EQ(src.grab(out), GrabStatus::Error);
  EXPECT_NE(src.last_error().find("start"), std::string::npos);
  ASSERT_TRUE(src.open()) << "open() again recovers";
  ASSERT_TRUE(src.start());
  EXPECT_EQ(src.grab(out), GrabStatus::Ok) << src.last_error();
  EXPECT_FALSE(out.truth.valid);
}

TEST(Replay, EmptyRecordingEndsImmediatelyEvenWhenLooping) {
  TempDir tmp;
  test::write_recording(tmp.path(), 0, false);
  auto src = started(tmp.path(), ReplayOptions::Pace::Recorded, true);
  hal::StereoFrame out;
  EXPECT_EQ(src->grab(out), GrabStatus::EndOfStream);
}

}  // namespace
}  // namespace rapport
