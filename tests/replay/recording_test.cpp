// Recording format: writer/reader round trip and every reader/writer error path.
#include <sys/resource.h>
#include <zlib.h>

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "rapport/drivers/recording.hpp"
#include "test_util.hpp"

namespace rapport {
namespace {

namespace fs = std::filesystem;
using drivers::RecordingReader;
using drivers::RecordingWriter;
using test::TempDir;

const cv::Size kSize{64, 48};

void expect_same_person(const hal::PersonTruth& a, const hal::PersonTruth& b) {
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.in_view, b.in_view);
  EXPECT_EQ(a.head_px, b.head_px);
  EXPECT_EQ(a.face_rect, b.face_rect);
  EXPECT_EQ(a.head_m, b.head_m);
  EXPECT_EQ(a.distance_m, b.distance_m);
  EXPECT_EQ(a.yaw_deg, b.yaw_deg);
  EXPECT_EQ(a.pitch_deg, b.pitch_deg);
  EXPECT_EQ(a.smile, b.smile);
  EXPECT_EQ(a.left_arm, b.left_arm);
  EXPECT_EQ(a.right_arm, b.right_arm);
  EXPECT_EQ(a.motion, b.motion);
  EXPECT_EQ(a.visible_fraction, b.visible_fraction);
}

void expect_depth_round_trip(const cv::Mat& written, const cv::Mat& read) {
  ASSERT_EQ(read.size(), written.size());
  ASSERT_EQ(read.type(), CV_32FC1);
  int unknown = 0;
  for (int y = 0; y < written.rows; ++y) {
    for (int x = 0; x < written.cols; ++x) {
      const float w = written.at<float>(y, x), r = read.at<float>(y, x);
      if (!std::isfinite(w) || !(w > 0.f)) {
        EXPECT_TRUE(std::isnan(r)) << "at " << x << "," << y << " wrote " << w << " read " << r;
        ++unknown;
      } else {
        EXPECT_NEAR(r, w, 1e-3f) << "at " << x << "," << y;
      }
    }
  }
  EXPECT_GE(unknown, 4 + written.cols - 1);  // the planted unknown pixels
}

TEST(Recording, RoundTripWithTruthIsExact) {
  TempDir tmp;
  const std::string dir = tmp / "rec";
  auto calib = test::test_calibration(kSize);
  calib.K_left = (cv::Mat_<double>(3, 3) << 80, 0, 31.5, 0, 80, 23.5, 0, 0, 1);
  calib.K_right = calib.K_left.clone();
  calib.D_left = cv::Mat::zeros(1, 5, CV_64F);
  calib.D_right = cv::Mat::zeros(1, 5, CV_64F);
  calib.R = cv::Mat::eye(3, 3, CV_64F);
  calib.T = (cv::Mat_<double>(3, 1) << -0.12, 0, 0);

  constexpr int kFrames = 6;
  std::vector<hal::StereoFrame> written(kFrames);
  {
    auto w = RecordingWriter::create(dir, calib);
    ASSERT_TRUE(w) << w.message();
    for (int i = 0; i < kFrames; ++i) {
      test::fill_frame(written[static_cast<std::size_t>(i)], kSize, i, /*with_truth=*/i != 2);
      auto s = w->write(written[static_cast<std::size_t>(i)]);
      ASSERT_TRUE(s) << s.message();
    }
    EXPECT_EQ(w->frames_written(), static_cast<std::size_t>(kFrames));
    auto s = w->close();
    ASSERT_TRUE(s) << s.message();
    EXPECT_TRUE(w->close()) << "close() is idempotent";
    EXPECT_FALSE(w->write(written[0])) << "write after close must fail";
  }

  auto r = RecordingReader::open(dir);
  ASSERT_TRUE(r) << r.message();
  EXPECT_TRUE(r->complete());
  EXPECT_TRUE(r->has_truth());
  EXPECT_EQ(r->frame_count(), static_cast<std::size_t>(kFrames));
  EXPECT_EQ(r->frame_size(), kSize);
  EXPECT_NEAR(r->recorded_fps(), 15.0, 1e-6);
  EXPECT_EQ(r->calibration().fx, calib.fx);
  EXPECT_EQ(r->calibration().baseline_m, calib.baseline_m);
  ASSERT_TRUE(r->calibration().has_raw_model());
  EXPECT_EQ(cv::norm(r->calibration().T, calib.T, cv::NORM_INF), 0.0);

  hal::StereoFrame out;
  out.allocate(kSize, true);
  for (int i = 0; i < kFrames; ++i) {
    const auto& w = written[static_cast<std::size_t>(i)];
    auto s = r->read(static_cast<std::size_t>(i), out);
    ASSERT_TRUE(s) << s.message();
    EXPECT_TRUE(test::same_image(out.left, w.left)) << "frame " << i;
    EXPECT_TRUE(test::same_image(out.right, w.right)) << "frame " << i;
    EXPECT_EQ(out.sequence, w.sequence);
    EXPECT_EQ(out.capture.mono_ns, w.capture.mono_ns);
    EXPECT_EQ(out.capture.wall_ns, w.capture.wall_ns);
    EXPECT_EQ(r->timestamp(static_cast<std::size_t>(i)).wall_ns, w.capture.wall_ns);
    EXPECT_EQ(out.source_id, w.source_id);
    EXPECT_EQ(out.truth.valid, w.truth.valid);
    EXPECT_EQ(out.truth.count, w.truth.count);
    for (int k = 0; k < w.truth.count; ++k)
      expect_same_person(out.truth.people[static_cast<std::size_t>(k)], w.truth.people[static_cast<std::size_t>(k)]);
    if (w.truth.valid) {
      EXPECT_FALSE(r->frame(static_cast<std::size_t>(i)).depth_path.empty());
      expect_depth_round_trip(w.truth.depth_m, out.truth.depth_m);
    } else {
      EXPECT_TRUE(r->frame(static_cast<std::size_t>(i)).depth_path.empty());
      EXPECT_EQ(cv::countNonZero(out.truth.depth_m == out.truth.depth_m), 0) << "all NaN";
    }
  }
}

TEST(Recording, ReadDoesNotReallocateTheCallersFrame) {
  TempDir tmp;
  test::write_recording(tmp.path(), 3, true);
  auto r = RecordingReader::open(tmp.path());
  ASSERT_TRUE(r) << r.message();
  hal::StereoFrame out;
  out.allocate(kSize, true);
  const uchar* l = out.left.data;
  const uchar* d = out.truth.depth_m.data;
  for (std::size_t i = 0; i < 3; ++i) ASSERT_TRUE(r->read(i, out));
  EXPECT_EQ(out.left.data, l);
  EXPECT_EQ(out.truth.depth_m.data, d);
}

TEST(Recording, TruthBackfilledForEarlierFramesAndOmittedWithoutTruth) {
  TempDir tmp;
  const std::string with = tmp / "with", without = tmp / "without";
  {
    auto w = RecordingWriter::create(with, test::test_calibration(kSize));
    ASSERT_TRUE(w);
    hal::StereoFrame f;
    for (int i = 0; i < 4; ++i) {
      test::fill_frame(f, kSize, i, i >= 2);
      ASSERT_TRUE(w->write(f));
    }
    ASSERT_TRUE(w->close());
  }
  auto r = RecordingReader::open(with);
  ASSERT_TRUE(r) << r.message();
  ASSERT_TRUE(r->has_truth());
  EXPECT_FALSE(r->truth(0).valid);
  EXPECT_FALSE(r->truth(1).valid);
  EXPECT_TRUE(r->truth(2).valid);
  EXPECT_EQ(r->truth(3).count, 2);

  test::write_recording(without, 2, false);
  EXPECT_FALSE(fs::exists(without + "/truth.jsonl"));
  EXPECT_FALSE(fs::exists(without + "/depth"));
  auto r2 = RecordingReader::open(without);
  ASSERT_TRUE(r2) << r2.message();
  EXPECT_FALSE(r2->has_truth());
  hal::StereoFrame out;
  ASSERT_TRUE(r2->read(1, out));
  EXPECT_FALSE(out.truth.valid);
  EXPECT_EQ(out.left.size(), kSize);
}

TEST(Recording, OptionsDisableTruthAndDepth) {
  TempDir tmp;
  auto w = RecordingWriter::create(tmp.path(), test::test_calibration(kSize),
                                   {.write_depth = false, .write_truth = false});
  ASSERT_TRUE(w);
  hal::StereoFrame f;
  test::fill_frame(f, kSize, 0, true);
  ASSERT_TRUE(w->write(f));
  ASSERT_TRUE(w->close());
  EXPECT_FALSE(fs::exists(tmp / "truth.jsonl"));
  EXPECT_FALSE(fs::exists(tmp / "depth"));
  const auto m = nlohmann::json::parse(test::slurp(tmp / "recording.json"));
  EXPECT_EQ(m.at("frame_count"), 1);
  EXPECT_EQ(m.at("truth"), false);
  EXPECT_EQ(m.at("depth"), false);
  EXPECT_EQ(m.at("complete"), true);
}

TEST(Recording, WriterIsMovableAndDestructorCloses) {
  TempDir tmp;
  {
    auto created = RecordingWriter::create(tmp.path(), test::test_calibration(kSize));
    ASSERT_TRUE(created);
    RecordingWriter w = std::move(created.value());
    hal::StereoFrame f;
    test::fill_frame(f, kSize, 0, true);
    ASSERT_TRUE(w.write(f));
    RecordingWriter w2(std::move(w));
    test::fill_frame(f, kSize, 1, true);
    ASSERT_TRUE(w2.write(f));
    EXPECT_FALSE(w.write(f)) << "moved-from writer reports, never crashes";  // NOLINT(bugprone-use-after-move)
  }                                                                          // w2 destroyed without close()
  auto r = RecordingReader::open(tmp.path());
  ASSERT_TRUE(r) << r.message();
  EXPECT_TRUE(r->complete());
  EXPECT_EQ(r->frame_count(), 2u);
}

TEST(Recording, WriterRejectsBadFramesAndStaysUsable) {
  TempDir tmp;
  auto w = RecordingWriter::create(tmp.path(), test::test_calibration(kSize));
  ASSERT_TRUE(w);
  hal::StereoFrame f;
  test::fill_frame(f, {32, 24}, 0, false);
  auto s = w->write(f);
  EXPECT_FALSE(s);
  EXPECT_NE(s.message().find("32x24"), std::string::npos) << s.message();

  test::fill_frame(f, kSize, 5, false);
  ASSERT_TRUE(w->write(f));
  test::fill_frame(f, kSize, 5, false);  // same sequence again
  s = w->write(f);
  EXPECT_FALSE(s);
  EXPECT_NE(s.message().find("sequence"), std::string::npos) << s.message();
  test::fill_frame(f, kSize, 6, false);
  f.capture.mono_ns -= 1'000'000'000;
  s = w->write(f);
  EXPECT_FALSE(s);
  EXPECT_NE(s.message().find("mono_ns"), std::string::npos) << s.message();
  test::fill_frame(f, kSize, 6, true);
  f.truth.depth_m = cv::Mat(10, 10, CV_32FC1, cv::Scalar(1.0));
  EXPECT_FALSE(w->write(f));
  test::fill_frame(f, kSize, 7, true);
  ASSERT_TRUE(w->write(f));
  ASSERT_TRUE(w->close());
  auto r = RecordingReader::open(tmp.path());
  ASSERT_TRUE(r) << r.message();
  EXPECT_EQ(r->frame_count(), 2u);
}

TEST(Recording, WriterRefusesExistingRecordingAndBadDirectory) {
  TempDir tmp;
  test::write_recording(tmp.path(), 1, false);
  auto again = RecordingWriter::create(tmp.path(), test::test_calibration(kSize));
  ASSERT_FALSE(again);
  EXPECT_NE(again.message().find("already holds a recording"), std::string::npos) << again.message();

  test::spit(tmp / "plainfile", "x");
  auto bad = RecordingWriter::create(tmp / "plainfile/rec", test::test_calibration(kSize));
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.message().find("plainfile"), std::string::npos) << bad.message();

  hal::StereoCalibration invalid = test::test_calibration(kSize);
  invalid.baseline_m = 0;
  EXPECT_FALSE(RecordingWriter::create(tmp / "other", invalid));
}

TEST(Recording, WriteFailureIsStickyNamesThePathAndLeavesAReadablePrefix) {
  TempDir tmp;
  auto w = RecordingWriter::create(tmp.path(), test::test_calibration(kSize));
  ASSERT_TRUE(w);
  hal::StereoFrame f;
  test::fill_frame(f, kSize, 0, true);
  ASSERT_TRUE(w->write(f));
  fs::create_directory(tmp / "right/000001.png");  // the next image cannot be created
  test::fill_frame(f, kSize, 1, true);
  auto s = w->write(f);
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find(tmp / "right/000001.png"), std::string::npos) << s.message();
  fs::remove(tmp / "right/000001.png");
  test::fill_frame(f, kSize, 2, true);
  auto s2 = w->write(f);
  EXPECT_FALSE(s2) << "a failed writer stays failed";
  EXPECT_EQ(s2.message(), s.message());
  EXPECT_FALSE(w->close());
  EXPECT_EQ(w->frames_written(), 1u);

  auto r = RecordingReader::open(tmp.path());
  ASSERT_TRUE(r) << r.message();
  EXPECT_FALSE(r->complete());
  EXPECT_EQ(r->frame_count(), 1u);
}

// --- reader error paths --------------------------------------------------

class BrokenRecording : public ::testing::Test {
 protected:
  void SetUp() override { test::write_recording(tmp_.path(), 3, true); }
  std::string open_error() {
    auto r = RecordingReader::open(tmp_.path());
    EXPECT_FALSE(r) << "open() should have failed";
    return r ? std::string() : r.message();
  }
  std::string read_error(std::size_t i) {
    auto r = RecordingReader::open(tmp_.path());
    EXPECT_TRUE(r) << r.message();
    if (!r) return {};
    hal::StereoFrame out;
    out.allocate(kSize, true);
    auto s = r->read(i, out);
    EXPECT_FALSE(s);
    EXPECT_EQ(out.left.size(), kSize) << "a failed read leaves the frame's buffers alone";
    return s.message();
  }
  nlohmann::json line_json(const std::string& file, int line) {
    return nlohmann::json::parse(test::lines_of(test::slurp(tmp_ / file)).at(static_cast<std::size_t>(line - 1)));
  }
  void keep_lines(const std::string& file, int count) {
    const auto lines = test::lines_of(test::slurp(tmp_ / file));
    std::string out;
    for (int n = 0; n < count; ++n) out += lines.at(static_cast<std::size_t>(n)) + "\n";
    test::spit(tmp_ / file, out);
  }
  void replace_line(const std::string& file, int line, const std::string& text) {
    const auto lines = test::lines_of(test::slurp(tmp_ / file));
    std::string out;
    for (std::size_t n = 0; n < lines.size(); ++n) out += (static_cast<int>(n) + 1 == line ? text : lines[n]) + "\n";
    test::spit(tmp_ / file, out);
  }
  TempDir tmp_;
};

#define EXPECT_MENTIONS(msg, what) EXPECT_NE((msg).find(what), std::string::npos) << "message: " << (msg)

TEST_F(BrokenRecording, MissingDirectory) {
  auto r = RecordingReader::open(tmp_ / "nope");
  ASSERT_FALSE(r);
  EXPECT_MENTIONS(r.message(), tmp_ / "nope");
}

TEST_F(BrokenRecording, MissingManifest) {
  fs::remove(tmp_ / "recording.json");
  EXPECT_MENTIONS(open_error(), "recording.json");
}

TEST_F(BrokenRecording, MalformedManifest) {
  test::spit(tmp_ / "recording.json", "{ not json");
  EXPECT_MENTIONS(open_error(), "recording.json: malformed JSON");
}

TEST_F(BrokenRecording, NewerFormatVersion) {
  auto m = nlohmann::json::parse(test::slurp(tmp_ / "recording.json"));
  m["version"] = 99;
  test::spit(tmp_ / "recording.json", m.dump());
  EXPECT_MENTIONS(open_error(), "version 99");
}

TEST_F(BrokenRecording, MissingCalibration) {
  fs::remove(tmp_ / "calibration.yml");
  EXPECT_MENTIONS(open_error(), "calibration.yml");
}

TEST_F(BrokenRecording, CalibrationSizeDisagreesWithManifest) {
  ASSERT_TRUE(test::test_calibration({320, 240}).write_yaml(tmp_ / "calibration.yml"));
  EXPECT_MENTIONS(open_error(), "320x240");
}

TEST_F(BrokenRecording, MissingFrameFile) {
  fs::remove(tmp_ / "left/000001.png");
  const std::string e = open_error();
  EXPECT_MENTIONS(e, "left/000001.png");
  EXPECT_MENTIONS(e, "frames.jsonl:2");
}

TEST_F(BrokenRecording, MalformedFramesLineGivesLineNumber) {
  replace_line("frames.jsonl", 3, "{\"index\": 2, oops");
  EXPECT_MENTIONS(open_error(), "frames.jsonl:3: malformed JSON");
}

TEST_F(BrokenRecording, FramesLineWithWrongField) {
  auto j = line_json("frames.jsonl", 1);
  j["mono_ns"] = "soon";
  replace_line("frames.jsonl", 1, j.dump());
  EXPECT_MENTIONS(open_error(), "frames.jsonl:1: bad or missing 'mono_ns'");
}

TEST_F(BrokenRecording, FileNameEscapingTheRecording) {
  auto j = line_json("frames.jsonl", 1);
  j["right"] = "../elsewhere.png";
  replace_line("frames.jsonl", 1, j.dump());
  EXPECT_MENTIONS(open_error(), "'right' file name");
}

TEST_F(BrokenRecording, FrameCountDisagreesWithManifest) {
  keep_lines("frames.jsonl", 2);
  keep_lines("truth.jsonl", 2);
  EXPECT_MENTIONS(open_error(), "the manifest says 3");
}

TEST_F(BrokenRecording, MalformedTruthLine) {
  replace_line("truth.jsonl", 2, "[1,2");
  EXPECT_MENTIONS(open_error(), "truth.jsonl:2: malformed JSON");
}

TEST_F(BrokenRecording, BadTruthFieldIsNamed) {
  auto j = line_json("truth.jsonl", 1);
  j["people"][1]["left_arm"] = "flapping";
  replace_line("truth.jsonl", 1, j.dump());
  const std::string e = open_error();
  EXPECT_MENTIONS(e, "truth.jsonl:1: person 1");
  EXPECT_MENTIONS(e, "left_arm");
}

TEST_F(BrokenRecording, TruthLineCountMismatch) {
  test::spit(tmp_ / "truth.jsonl", test::slurp(tmp_ / "truth.jsonl") + "{\"index\":3,\"valid\":false,\"people\":[]}\n");
  EXPECT_MENTIONS(open_error(), "4 lines for 3 frames");
}

TEST_F(BrokenRecording, ImageOfWrongSizeFailsReadNamingTheFile) {
  ASSERT_TRUE(cv::imwrite(tmp_ / "left/000001.png", cv::Mat(10, 12, CV_8UC3, cv::Scalar(1, 2, 3))));
  const std::string e = read_error(1);
  EXPECT_MENTIONS(e, "left/000001.png");
  EXPECT_MENTIONS(e, "12x10");
}

TEST_F(BrokenRecording, CorruptPngFailsRead) {
  test::spit(tmp_ / "right/000002.png", "definitely not a png");
  EXPECT_MENTIONS(read_error(2), "right/000002.png");
}

// Issue 18, defect 1: after a good frame the reader's decode buffer holds
// pixels, and a file no decoder takes (or whose header does not parse) used
// to leave them there, so the bad frame came back as the previous one. Each
// kind of damage is read right after a good frame, through one reader.
TEST_F(BrokenRecording, UndecodableImageAfterAGoodOneFailsInsteadOfRepeatingIt) {
  cv::RNG rng(18);
  std::string random(5000, '\0');
  for (char& c : random) c = static_cast<char>(rng.uniform(0, 256));
  const std::string png = test::slurp(tmp_ / "left/000001.png");
  ASSERT_GT(png.size(), 64u);
  const std::vector<std::pair<std::string, std::string>> damage = {
      {"5000 random bytes", random},
      {"PNG signature, garbage header", png.substr(0, 8) + random.substr(0, 100)},
      {"truncated", png.substr(0, png.size() / 2)},
      {"empty", ""},
  };
  for (const auto& [what, bytes] : damage) {
    SCOPED_TRACE(what);
    test::spit(tmp_ / "left/000001.png", bytes);
    auto r = RecordingReader::open(tmp_.path());
    ASSERT_TRUE(r) << r.message();
    hal::StereoFrame out;
    out.allocate(kSize, true);
    ASSERT_TRUE(r->read(0, out));
    const cv::Mat frame0 = out.left.clone();
    const std::uint64_t seq0 = out.sequence;
    const auto s = r->read(1, out);
    EXPECT_FALSE(s) << "frame 1 was delivered from a damaged file";
    EXPECT_MENTIONS(s.message(), tmp_ / "left/000001.png");
    EXPECT_TRUE(test::same_image(out.left, frame0)) << "a failed read leaves the caller's frame alone";
    EXPECT_EQ(out.sequence, seq0);
    ASSERT_TRUE(r->read(2, out)) << "the reader itself stays usable";
    hal::StereoFrame expected;
    test::fill_frame(expected, kSize, 2, true);
    EXPECT_TRUE(test::same_image(out.left, expected.left));
  }
}

TEST_F(BrokenRecording, EightBitDepthFailsRead) {
  ASSERT_TRUE(cv::imwrite(tmp_ / "depth/000000.png", cv::Mat(kSize, CV_8UC1, cv::Scalar(9))));
  EXPECT_MENTIONS(read_error(0), "depth/000000.png");
}

// Issue 18, defect 11: a 12000x12000 PNG in a recording pushed peak RSS
// from 256 MB to 668 MB, decoded before its size was checked. Its header
// alone is here (a valid IHDR with its CRC, then no image data): refused on
// the header, nothing decoded.
TEST_F(BrokenRecording, AHugeImageIsRefusedOnItsHeader) {
  std::string png = test::slurp(tmp_ / "left/000001.png");
  ASSERT_EQ(png.substr(12, 4), "IHDR");
  std::string ihdr = png.substr(12, 17);  // type, then 13 bytes of data
  const auto put32 = [](std::string& s, std::size_t at, std::uint32_t v) {
    for (int k = 0; k < 4; ++k) s[at + static_cast<std::size_t>(k)] = static_cast<char>(v >> (24 - 8 * k));
  };
  put32(ihdr, 4, 12000);  // width
  put32(ihdr, 8, 12000);  // height
  const auto crc = static_cast<std::uint32_t>(::crc32(0, reinterpret_cast<const Bytef*>(ihdr.data()),
                                                      static_cast<uInt>(ihdr.size())));
  std::string huge = png.substr(0, 12) + ihdr + std::string(4, '\0') + png.substr(33);
  put32(huge, 29, crc);
  test::spit(tmp_ / "left/000001.png", huge);
  rusage before{};
  ::getrusage(RUSAGE_SELF, &before);
  const std::string e = read_error(1);
  rusage after{};
  ::getrusage(RUSAGE_SELF, &after);
  EXPECT_MENTIONS(e, "left/000001.png");
  EXPECT_MENTIONS(e, "12000x12000");
  EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 100 * 1024)
      << "peak RSS grew by " << after.ru_maxrss - before.ru_maxrss << " KiB: the image was decoded";
}

TEST_F(BrokenRecording, IndexPastTheEnd) { EXPECT_MENTIONS(read_error(3), "past the end"); }

TEST_F(BrokenRecording, UnclosedRecordingToleratesATornLastLine) {
  // What a crash leaves: manifest from create(), a torn final index line.
  auto m = nlohmann::json::parse(test::slurp(tmp_ / "recording.json"));
  m["complete"] = false;
  m["frame_count"] = 0;
  test::spit(tmp_ / "recording.json", m.dump());
  test::spit(tmp_ / "frames.jsonl", test::slurp(tmp_ / "frames.jsonl") + "{\"index\":3,\"seq");
  auto r = RecordingReader::open(tmp_.path());
  ASSERT_TRUE(r) << r.message();
  EXPECT_FALSE(r->complete());
  EXPECT_EQ(r->frame_count(), 3u);

  keep_lines("truth.jsonl", 2);  // a truth write failed: frame 2 has no truth
  auto r2 = RecordingReader::open(tmp_.path());
  ASSERT_TRUE(r2) << r2.message();
  EXPECT_TRUE(r2->truth(1).valid);
  EXPECT_FALSE(r2->truth(2).valid);

  m["complete"] = true;  // the same torn line in a closed recording is an error
  m["frame_count"] = 3;
  test::spit(tmp_ / "recording.json", m.dump());
  EXPECT_MENTIONS(open_error(), "frames.jsonl:4: malformed JSON");
  keep_lines("frames.jsonl", 3);
  EXPECT_MENTIONS(open_error(), "truth.jsonl: 2 lines for 3 frames");
}

}  // namespace
}  // namespace rapport
