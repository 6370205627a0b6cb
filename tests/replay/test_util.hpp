// Helpers for the recording and replay tests: a scratch directory under /tmp
// and deterministic frames with truth.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "rapport/drivers/recording.hpp"
#include "rapport/hal/stereo_frame.hpp"

namespace rapport::test {

class TempDir {
 public:
  TempDir() {
    std::string tmpl = "/tmp/rapport-replay-test-XXXXXX";
    if (mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& rel) const { return path_ + "/" + rel; }

 private:
  std::string path_;
};

inline hal::StereoCalibration test_calibration(cv::Size size = {64, 48}) {
  return hal::StereoCalibration::ideal(size, 80.0, 0.12);
}

inline hal::PersonTruth test_person(int id, int frame) {
  hal::PersonTruth p;
  p.id = id;
  p.in_view = (frame + id) % 3 != 0;
  p.head_px = {10.25f + static_cast<float>(frame), 20.1f * static_cast<float>(id)};
  p.face_rect = {3 + frame, 4 + id, 11, 13};
  p.head_m = {0.1f * static_cast<float>(id), -0.3f, 1.7f + 0.01f * static_cast<float>(frame)};
  p.distance_m = 1.7345678f;
  p.yaw_deg = -12.5f + static_cast<float>(frame);
  p.pitch_deg = 3.3333333f;
  p.smile = (frame % 2) == 1;
  p.left_arm = static_cast<hal::ArmState>(frame % 4);
  p.right_arm = static_cast<hal::ArmState>((frame + 1) % 4);
  p.motion = static_cast<hal::HeadMotion>((frame + id) % 3);
  p.visible_fraction = 0.1f * static_cast<float>(frame % 10);
  return p;
}

// Frame `i` of a test recording: noise images, two people, depth with
// unknown (NaN, inf, 0, negative) pixels. `period_ns` spaces mono_ns.
inline void fill_frame(hal::StereoFrame& f, cv::Size size, int i, bool with_truth, std::int64_t period_ns = 66'666'667,
                       std::uint64_t first_sequence = 100) {
  f.allocate(size, with_truth);
  cv::RNG rng(static_cast<std::uint64_t>(1234 + i));
  rng.fill(f.left, cv::RNG::UNIFORM, 0, 256);
  rng.fill(f.right, cv::RNG::UNIFORM, 0, 256);
  f.sequence = first_sequence + static_cast<std::uint64_t>(i);
  f.capture.mono_ns = 5'000'000'000 + static_cast<std::int64_t>(i) * period_ns;
  f.capture.wall_ns = 1'700'000'000'000'000'000 + static_cast<std::int64_t>(i) * period_ns;
  f.source_id = 7;
  f.truth.valid = with_truth;
  f.truth.count = with_truth ? 2 : 0;
  if (!with_truth) return;
  f.truth.people[0] = test_person(1, i);
  f.truth.people[1] = test_person(2, i);
  rng.fill(f.truth.depth_m, cv::RNG::UNIFORM, 0.3, 20.0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  f.truth.depth_m.at<float>(0, 0) = nan;
  f.truth.depth_m.at<float>(0, 1) = std::numeric_limits<float>::infinity();
  f.truth.depth_m.at<float>(0, 2) = 0.f;
  f.truth.depth_m.at<float>(0, 3) = -1.f;
  f.truth.depth_m.row(size.height - 1).setTo(cv::Scalar::all(static_cast<double>(nan)));
}

// Writes `n` frames (with truth when asked) and closes the recording.
inline void write_recording(const std::string& dir, int n, bool with_truth, std::int64_t period_ns = 66'666'667,
                            cv::Size size = {64, 48}) {
  auto w = drivers::RecordingWriter::create(dir, test_calibration(size));
  ASSERT_TRUE(w) << w.message();
  hal::StereoFrame f;
  for (int i = 0; i < n; ++i) {
    fill_frame(f, size, i, with_truth, period_ns);
    auto s = w->write(f);
    ASSERT_TRUE(s) << s.message();
  }
  auto s = w->close();
  ASSERT_TRUE(s) << s.message();
}

// stdio rather than iostreams: GCC 12's -Wnull-dereference trips on
// istreambuf_iterator at -O2.
inline std::string slurp(const std::string& path) {
  std::string text;
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
    std::fclose(f);
  }
  return text;
}

inline void spit(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr) << path;
  std::fwrite(text.data(), 1, text.size(), f);
  std::fclose(f);
}

inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    out.push_back(text.substr(pos, nl - pos));
    pos = nl + 1;
  }
  return out;
}

inline bool same_image(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

}  // namespace rapport::test
