// rapportd over damaged and short recordings (issue 18, defects 1-3): the
// run always ends, by itself and within a bound; a frame that cannot be read
// ends it with EX_DATAERR and the file named, after exactly the frames before
// it, each processed once (no stale pixels, no rewind); a fast replay
// processes every frame even with the cores busy.
#include <sysexits.h>

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "harness.hpp"
#include "rapport/drivers/recording.hpp"

using namespace rapport;
using namespace rapport::test;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

const char* const RAPPORTD = std::getenv("RAPPORTD_BIN") ? std::getenv("RAPPORTD_BIN") : RAPPORTD_BIN;
const std::string kRules = "[detection]\nfuzzy_dir = \"" RAPPORT_SOURCE_DIR "/config/fuzzy\"\n";
// Generous: a run of 60 small frames takes a few seconds even under ASan.
constexpr auto kBound = 90s;

// A recording of `n` frames at 320x240 with a moving pattern (small PNGs).
void write_recording(const std::string& dir, int n) {
  const cv::Size size{320, 240};
  auto w = drivers::RecordingWriter::create(dir, hal::StereoCalibration::ideal(size, 300.0, 0.12));
  ASSERT_TRUE(w) << w.message();
  hal::StereoFrame f;
  f.allocate(size, false);
  for (int i = 0; i < n; ++i) {
    f.left.setTo(cv::Scalar(40 + i, 90, 160));
    cv::rectangle(f.left, cv::Rect(20 + 3 * i, 60, 40, 80), cv::Scalar(200, 180, 30), cv::FILLED);
    f.left.copyTo(f.right);
    f.sequence = 1000 + static_cast<std::uint64_t>(i);
    f.capture.mono_ns = 1'000'000'000 + static_cast<std::int64_t>(i) * 66'666'667;
    f.capture.wall_ns = f.capture.mono_ns;
    auto s = w->write(f);
    ASSERT_TRUE(s) << s.message();
  }
  auto s = w->close();
  ASSERT_TRUE(s) << s.message();
}

std::string junk(std::size_t n) {
  std::string s(n, '\0');
  cv::RNG rng(18);
  for (char& c : s) c = static_cast<char>(rng.uniform(0, 256));
  return s;
}

void spit(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// Runs `rapportd --config CFG --source replay:DIR --fast ...` with a source
// retry period, so a retry would have time to happen.
std::pair<int, std::string> replay(const std::string& work, const std::string& rec, bool loop,
                                   std::vector<std::string> extra = {}) {
  const std::string cfg = work + "/replay.toml";
  std::ofstream(cfg) << kRules << "[source]\nretry_s = 0.05\n[source.replay]\nloop = " << (loop ? "true" : "false")
                     << "\n";
  std::vector<std::string> args = {RAPPORTD,          "--config",      cfg, "--source", "replay:" + rec, "--fast",
                                   "--status-socket", work + "/s.sock"};
  args.insert(args.end(), extra.begin(), extra.end());
  return run_command(args, kBound);
}

bool has(const std::string& log, const std::string& what) { return log.find(what) != std::string::npos; }

}  // namespace

// Defect 1: frame 7's file is random bytes. It used to replay frame 6's
// pixels as frame 7 and the run exited 0 after all 20 frames.
// Issue 18, defect 12: libpng printed "libpng error: ..." on stderr, beside
// the log and without a priority. Every line the daemon writes is the
// logger's, "<N>" first.
std::string unprefixed_lines(const std::string& log) {
  std::string bad;
  std::size_t at = 0;
  while (at < log.size()) {
    const std::size_t nl = std::min(log.find('\n', at), log.size());
    if (nl > at && log[at] != '<') bad += log.substr(at, nl - at) + "\n";
    at = nl + 1;
  }
  return bad;
}

TEST(RapportdReplay, UndecodableFrameEndsTheRunNamingTheFile) {
  const std::string work = temp_dir("replay-corrupt");
  const std::string rec = work + "/rec";
  write_recording(rec, 20);
  spit(rec + "/left/000007.png", junk(5000));
  for (const bool loop : {false, true}) {
    SCOPED_TRACE(loop ? "loop" : "no loop");
    auto [rc, log] = replay(work, rec, loop);
    EXPECT_EQ(rc, EX_DATAERR) << log;
    EXPECT_TRUE(has(log, rec + "/left/000007.png")) << log;
    EXPECT_TRUE(has(log, "stopped after 7 frames")) << log;
    EXPECT_EQ(unprefixed_lines(log), "") << log;
  }
  fs::remove_all(work);
}

// Defect 2: a truncated frame 10 used to fail the source, and the retry
// reopened the recording at frame 0: frames 0-9 three times, then exit 0.
TEST(RapportdReplay, FailedFrameIsNeverFollowedByARewind) {
  const std::string work = temp_dir("replay-truncated");
  const std::string rec = work + "/rec";
  write_recording(rec, 20);
  const std::string png = read_file(rec + "/left/000010.png");
  spit(rec + "/left/000010.png", png.substr(0, png.size() / 2));
  for (const bool loop : {false, true}) {
    SCOPED_TRACE(loop ? "loop" : "no loop");
    auto [rc, log] = replay(work, rec, loop, {"--frames", "30"});
    EXPECT_EQ(rc, EX_DATAERR) << log;
    EXPECT_TRUE(has(log, rec + "/left/000010.png")) << log;
    EXPECT_TRUE(has(log, "stopped after 10 frames")) << log;
    EXPECT_FALSE(has(log, "recovered")) << log;
    EXPECT_EQ(unprefixed_lines(log), "") << log;
  }
  fs::remove_all(work);
}

// Defect 3: end of stream ends the run short of --frames, a fast replay
// processes every frame with both cores busy beside it, and a torn
// recording (what a crash leaves) plays its whole frames and ends.
TEST(RapportdReplay, FastReplayProcessesEveryFrameAndEndsAtEndOfStream) {
  const std::string work = temp_dir("replay-eos");
  const std::string rec = work + "/rec";
  write_recording(rec, 59);
  std::atomic<bool> busy{true};
  std::vector<std::thread> burners;
  burners.reserve(2);
  for (int i = 0; i < 2; ++i)
    burners.emplace_back([&busy] {
      volatile std::uint64_t x = 0;
      while (busy.load(std::memory_order_relaxed)) x = x + 1;
    });
  for (int run = 0; run < 3; ++run) {
    auto [rc, log] = replay(work, rec, false, {"--frames", "60"});
    EXPECT_EQ(rc, 0) << log;
    EXPECT_TRUE(has(log, "processed 59 frames")) << log;
  }
  busy = false;
  for (auto& t : burners) t.join();

  // Torn: never closed, and the last index line cut short.
  auto manifest = nlohmann::json::parse(read_file(rec + "/recording.json"));
  manifest["complete"] = false;
  manifest["frame_count"] = 0;
  spit(rec + "/recording.json", manifest.dump());
  const std::string index = read_file(rec + "/frames.jsonl");
  const std::size_t last = index.rfind('\n', index.size() - 2);
  spit(rec + "/frames.jsonl", index.substr(0, last + 1 + 20));
  auto [rc, log] = replay(work, rec, false);
  EXPECT_EQ(rc, 0) << log;
  EXPECT_TRUE(has(log, "processed 58 frames")) << log;
  // Torn inside an image as well: bounded, and the file is named.
  const std::string png = read_file(rec + "/right/000057.png");
  spit(rec + "/right/000057.png", png.substr(0, png.size() / 3));
  auto [rc2, log2] = replay(work, rec, false, {"--frames", "100"});
  EXPECT_EQ(rc2, EX_DATAERR) << log2;
  EXPECT_TRUE(has(log2, rec + "/right/000057.png")) << log2;
  EXPECT_TRUE(has(log2, "stopped after 57 frames")) << log2;
  fs::remove_all(work);
}
