// Replay under random damage (issue 18): 1000 recordings, each with one to
// three corruptions of its PNG files, frames.jsonl, truth.jsonl, the
// manifest or the calibration, replayed by ReplaySource as rapportd does.
// Every case ends, within a bounded time, either with every frame delivered
// intact or with an error naming a file of the recording; a delivered frame
// is what its file holds (an independent decoder, OpenCV's, reads it too),
// never the pixels of an earlier one; sequences never go back.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "rapport/drivers/camera/replay/replay_source.hpp"
#include "rapport/drivers/recording.hpp"
#include "test_util.hpp"

namespace rapport {
namespace {

namespace fs = std::filesystem;
using drivers::RecordingReader;
using drivers::ReplayOptions;
using drivers::ReplaySource;
using hal::GrabStatus;

constexpr int kFrames = 4;

// One random change to one file: bytes flipped, cut short, garbage put in,
// a line dropped, or the file removed.
std::string damage(const std::string& dir, std::mt19937& rng) {
  static const std::vector<std::string> files = {"left/000000.png",  "left/000001.png",  "left/000002.png",
                                                 "left/000003.png",  "right/000001.png", "right/000003.png",
                                                 "depth/000002.png", "frames.jsonl",     "truth.jsonl",
                                                 "recording.json",   "calibration.yml"};
  const std::string rel = files[std::uniform_int_distribution<std::size_t>(0, files.size() - 1)(rng)];
  const std::string path = dir + "/" + rel;
  std::string bytes = test::slurp(path);
  const auto at = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n ? n - 1 : 0)(rng); };
  const int kind = std::uniform_int_distribution<int>(0, 5)(rng);
  if (kind == 5) {
    fs::remove(path);
    return rel + " removed";
  }
  if (bytes.empty()) return rel + " (empty already)";
  switch (kind) {
    case 0: {  // a few bytes flipped
      const int n = std::uniform_int_distribution<int>(1, 8)(rng);
      for (int i = 0; i < n; ++i) bytes[at(bytes.size())] ^= static_cast<char>(1 + at(255));
      break;
    }
    case 1:  // cut short
      bytes.resize(at(bytes.size()));
      break;
    case 2: {  // garbage inserted
      std::string junk(1 + at(64), '\0');
      for (char& c : junk) c = static_cast<char>(at(256));
      bytes.insert(at(bytes.size()), junk);
      break;
    }
    case 3: {  // a line dropped, or a byte where a digit was
      const auto nl = bytes.find('\n', at(bytes.size()));
      if (nl != std::string::npos) bytes.erase(nl, std::min<std::size_t>(bytes.size() - nl, 1 + at(40)));
      break;
    }
    default: {  // a digit changed: numbers that still parse
      for (int tries = 0; tries < 50; ++tries) {
        char& c = bytes[at(bytes.size())];
        if (c >= '0' && c <= '9') {
          c = static_cast<char>('0' + at(10));
          break;
        }
      }
    }
  }
  test::spit(path, bytes);
  return rel + " damaged (" + std::to_string(kind) + ")";
}

// A delivered image is what its file holds, as OpenCV reads it; where
// OpenCV refuses the file over damage past the image data (a broken chunk
// after the last IDAT, which libpng's reader never reaches), the pixels are
// the file's own as recorded. The previous frame's pixels are neither.
bool holds_its_file(const cv::Mat& delivered, const std::string& file, const std::string& original_dir) {
  const cv::Mat decoded = cv::imread(file, cv::IMREAD_COLOR);
  if (!decoded.empty()) return test::same_image(delivered, decoded);
  const std::string rel = fs::path(file).parent_path().filename() / fs::path(file).filename();
  return test::same_image(delivered, cv::imread(original_dir + "/" + rel, cv::IMREAD_COLOR));
}

TEST(ReplayFuzz, ADamagedRecordingIsDeliveredIntactOrRefusedNamingTheFile) {
  test::TempDir base;
  test::write_recording(base.path(), kFrames, true);
  std::mt19937 rng(18);
  int delivered_whole = 0, refused_at_open = 0, failed_mid_run = 0;
  const auto t_all = std::chrono::steady_clock::now();
  for (int c = 0; c < 1000; ++c) {
    test::TempDir tmp;
    fs::copy(base.path(), tmp.path(), fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    std::string what;
    const int n = std::uniform_int_distribution<int>(1, 3)(rng);
    for (int k = 0; k < n; ++k) what += damage(tmp.path(), rng) + "; ";
    SCOPED_TRACE("case " + std::to_string(c) + ": " + what);

    const auto t0 = std::chrono::steady_clock::now();
    ReplaySource src(ReplayOptions{tmp.path(), ReplayOptions::Pace::Fast, false});
    if (Status s = src.open(); !s) {
      EXPECT_NE(s.message().find(tmp.path()), std::string::npos) << "the error names no file: " << s.message();
      ++refused_at_open;
      continue;
    }
    ASSERT_TRUE(src.start());
    // The index as the source read it, for what each frame must hold.
    auto index = RecordingReader::open(tmp.path());
    ASSERT_TRUE(index) << index.message();
    hal::StereoFrame out;
    out.allocate(src.frame_size(), src.provides_truth());
    std::size_t got = 0;
    bool ended = false;
    std::uint64_t last_sequence = 0;
    while (!ended) {
      ASSERT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5)) << "the case does not end";
      const GrabStatus g = src.grab(out);
      if (g == GrabStatus::Timeout) continue;
      if (g == GrabStatus::EndOfStream) {
        EXPECT_EQ(got, index->frame_count());
        ++delivered_whole;
        ended = true;
      } else if (g == GrabStatus::Error) {
        EXPECT_NE(src.last_error().find(tmp.path()), std::string::npos) << "names no file: " << src.last_error();
        EXPECT_FALSE(src.open()) << "a failed recording must not start over";
        ++failed_mid_run;
        ended = true;
      } else {
        ASSERT_LT(got, index->frame_count()) << "more frames than the index holds: a rewind";
        const drivers::RecordedFrame& f = index->frame(got);
        EXPECT_EQ(out.sequence, f.sequence);
        if (got > 0) {
          EXPECT_GT(out.sequence, last_sequence) << "the sequence went back";
        }
        last_sequence = out.sequence;
        EXPECT_TRUE(holds_its_file(out.left, f.left_path, base.path())) << f.left_path;
        EXPECT_TRUE(holds_its_file(out.right, f.right_path, base.path())) << f.right_path;
        ++got;
      }
    }
    if (HasFailure()) break;
  }
  std::cout << "replay fuzz: 1000 cases, " << delivered_whole << " delivered whole, " << refused_at_open
            << " refused at open, " << failed_mid_run << " failed at a frame, in "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t_all).count() << " s\n";
  EXPECT_GT(refused_at_open, 100);
  EXPECT_GT(failed_mid_run, 100);
  EXPECT_GT(delivered_whole, 20);
}

}  // namespace
}  // namespace rapport
