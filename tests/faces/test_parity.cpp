// With the gates off, FaceDetector returns what cv::CascadeClassifier::
// detectMultiScale(gray, faces, 1.1, 3) does, on real faces: CMU face images
// and GENKI-4K crops pasted into textured 320x240 and 640x480 scenes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "faces_test_util.hpp"

using namespace rapport;
using namespace rapport::perception;

namespace {

// Frontal, eyes-open CMU images at full resolution (128x120), one list per
// person, in name order.
std::vector<cv::Mat> load_cmu() {
  std::vector<cv::Mat> out;
  std::vector<std::filesystem::path> dirs;
  for (const auto& e : std::filesystem::directory_iterator(test::cmu_dir()))
    if (e.is_directory()) dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  for (const auto& d : dirs) {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(d)) {
      const std::string n = e.path().filename().string();
      if ((n.find("_straight_") != std::string::npos || n.find("_up_") != std::string::npos) &&
          n.ends_with("_open.pgm"))
        names.push_back(e.path().string());
    }
    std::sort(names.begin(), names.end());
    for (std::size_t i = 0; i < names.size() && i < 2; ++i) {
      cv::Mat m = cv::imread(names[i], cv::IMREAD_GRAYSCALE);
      if (!m.empty()) out.push_back(m);
    }
  }
  return out;
}

// Near-frontal GENKI crops (64x64), in file order.
std::vector<cv::Mat> load_genki(std::size_t n) {
  std::vector<cv::Mat> out;
  std::ifstream in(test::genki_dir() + "/labels.csv");
  std::string line;
  std::getline(in, line);
  while (out.size() < n && std::getline(in, line)) {
    std::istringstream ss(line);
    std::string file, smile, yaw, pitch;
    std::getline(ss, file, ',');
    std::getline(ss, smile, ',');
    std::getline(ss, yaw, ',');
    std::getline(ss, pitch, ',');
    if (std::abs(std::atof(yaw.c_str())) > 0.2 || std::abs(std::atof(pitch.c_str())) > 0.2) continue;
    cv::Mat m = cv::imread(test::genki_dir() + "/images/" + file, cv::IMREAD_GRAYSCALE);
    if (!m.empty()) out.push_back(m);
  }
  return out;
}

// Faces pasted at random non-overlapping places and sizes on a textured
// background (smoothed noise over a lighting gradient).
cv::Mat compose(cv::Size size, const std::vector<cv::Mat>& faces, cv::RNG& rng) {
  cv::Mat noise(size, CV_8U), img;
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, img, {0, 0}, 2.0);
  cv::Mat grad(size, CV_8U);
  for (int y = 0; y < size.height; ++y) {
    const int level = 60 + 120 * y / size.height;  // integer steps, as 8-bit rows
    grad.row(y).setTo(level);
  }
  cv::addWeighted(img, 0.6, grad, 0.5, 0, img);
  std::vector<cv::Rect> used;
  for (const cv::Mat& f : faces) {
    for (int attempt = 0; attempt < 50; ++attempt) {
      const double k = rng.uniform(0.7, 1.6) * size.width / 320.0;
      const cv::Size fs(cvRound(f.cols * k), cvRound(f.rows * k));
      if (fs.width >= size.width || fs.height >= size.height) continue;
      const cv::Rect r(rng.uniform(0, size.width - fs.width), rng.uniform(0, size.height - fs.height), fs.width,
                       fs.height);
      if (std::any_of(used.begin(), used.end(), [&](const cv::Rect& u) { return (u & r).area() > 0; })) continue;
      cv::resize(f, img(r), fs, 0, 0, cv::INTER_AREA);
      used.push_back(r);
      break;
    }
  }
  return img;
}

struct Parity {
  int ref = 0, ours = 0, ref_matched = 0, ours_matched = 0, identical = 0;
};

void compare(const std::vector<cv::Rect>& ref, std::span<const FaceCandidate> ours, Parity& p) {
  p.ref += static_cast<int>(ref.size());
  p.ours += static_cast<int>(ours.size());
  for (const cv::Rect& r : ref) {
    double best = 0;
    for (const FaceCandidate& c : ours) best = std::max(best, test::iou(r, c.rect));
    p.ref_matched += best > 0.6 ? 1 : 0;
    p.identical += std::any_of(ours.begin(), ours.end(), [&](const FaceCandidate& c) { return c.rect == r; }) ? 1 : 0;
  }
  for (const FaceCandidate& c : ours) {
    double best = 0;
    for (const cv::Rect& r : ref) best = std::max(best, test::iou(r, c.rect));
    p.ours_matched += best > 0.6 ? 1 : 0;
  }
}

void run_parity(const std::string& cascade) {
  if (!std::ifstream(test::cmu_dir() + "/an2i/an2i_straight_neutral_open.pgm").good() || !test::genki_present())
    GTEST_SKIP() << "../shared/data/faces not present";
  if (!std::ifstream(test::haar(cascade)).good()) GTEST_SKIP() << "no " << cascade;
  const std::vector<cv::Mat> cmu = load_cmu();
  const std::vector<cv::Mat> genki = load_genki(60);
  ASSERT_GE(cmu.size(), 20u);
  ASSERT_GE(genki.size(), 40u);

  cv::CascadeClassifier cc(test::haar(cascade));
  ASSERT_FALSE(cc.empty());
  FaceDetectorConfig cfg = test::ungated_config();
  cfg.cascade_path = test::haar(cascade);
  FaceDetector small, large;
  ASSERT_TRUE(small.init(cfg, {320, 240}, 400));
  ASSERT_TRUE(large.init(cfg, {640, 480}, 800));

  cv::RNG rng(2024);
  Parity p;
  int images = 0;
  std::size_t gi = 0;
  // 320x240: one CMU face and two GENKI crops each; 640x480: four faces each.
  for (std::size_t ci = 0; ci < cmu.size(); ++ci, ++images) {
    const bool big = ci % 4 == 3;
    std::vector<cv::Mat> faces{cmu[ci]};
    for (int k = 0; k < (big ? 3 : 2); ++k) faces.push_back(genki[gi++ % genki.size()]);
    const cv::Mat img = compose(big ? cv::Size(640, 480) : cv::Size(320, 240), faces, rng);
    std::vector<cv::Rect> ref;
    cc.detectMultiScale(img, ref, 1.1, 3);
    compare(ref, (big ? large : small).detect(img, {}, {}), p);
  }
  // And the CMU images as they are (128x120, the face filling the frame).
  FaceDetector tiny;
  ASSERT_TRUE(tiny.init(cfg, {128, 120}, 160));
  for (const cv::Mat& m : cmu) {
    std::vector<cv::Rect> ref;
    cc.detectMultiScale(m, ref, 1.1, 3);
    compare(ref, tiny.detect(m, {}, {}), p);
    ++images;
  }
  const double r1 = p.ref ? static_cast<double>(p.ref_matched) / p.ref : 0.0;
  const double r2 = p.ours ? static_cast<double>(p.ours_matched) / p.ours : 0.0;
  std::printf("%s parity on %d images: OpenCV %d detections, ours %d; OpenCV's matched by ours (IoU > 0.6) "
              "%d = %.1f%%, ours matched by OpenCV's %d = %.1f%%, pixel-identical %d\n",
              cascade.c_str(), images, p.ref, p.ours, p.ref_matched, 100 * r1, p.ours_matched, 100 * r2, p.identical);
  EXPECT_GE(p.ref, 30) << "too few detections to judge parity";
  EXPECT_GE(r1, 0.95);
  EXPECT_GE(r2, 0.95);
}

}  // namespace

TEST(FaceParity, FrontalDefaultMatchesCascadeClassifier) { run_parity("haarcascade_frontalface_default.xml"); }

// Two-split trees (and a 20x20 window) go through the tree evaluator.
TEST(FaceParity, FrontalAlt2TreesMatchCascadeClassifier) { run_parity("haarcascade_frontalface_alt2.xml"); }
