// Rendered faces are faces to Viola-Jones across the working range, as a
// real camera's are: OpenCV's frontal Haar cascade (scale 1.1, 3 neighbours,
// the daemon's settings) finds the truth face at 1-2 m in the 320x240 image
// and at 2.5-3 m once the image is upscaled 2x (a 3 m face is ~24 px wide,
// the cascade's window), for procedural and GENKI faces alike.
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "synth_test_util.hpp"

namespace rapport::drivers::synthetic {
namespace {

using testing::parse_or_die;

constexpr double kDistances[] = {1.0, 1.5, 2.0, 2.5, 3.0};
constexpr int kVariants = 8;  // people per distance: skin, hair, smile, offset, seed

std::string cascade_path() { return std::string(RAPPORT_HAAR_DIR) + "/haarcascade_frontalface_default.xml"; }
std::string genki_dir() { return std::string(RAPPORT_SHARED_DIR) + "/data/faces/genki4k"; }

// The evaluation's match rule: IoU > 0.3, or the detection centred inside the
// truth (Haar boxes are square and larger than the brow-to-chin truth).
bool matches(const cv::Rect& det, const cv::Rect& truth) {
  const double inter = (det & truth).area();
  const double iou = inter / (det.area() + truth.area() - inter);
  const cv::Point c(det.x + det.width / 2, det.y + det.height / 2);
  return iou > 0.3 || truth.contains(c);
}

// Runs the cascade on the neighbourhood of the truth face only (3x its size):
// every window that could match lies inside it, so this is a full-image scan
// restricted to where the face is (up to the pyramid's resampling grid), at
// a fraction of the cost.
bool found(cv::CascadeClassifier& cc, const cv::Mat& grey, const cv::Rect& truth, int scale) {
  const cv::Rect around = cv::Rect(truth.x - truth.width, truth.y - truth.height, 3 * truth.width, 3 * truth.height) &
                          cv::Rect(0, 0, grey.cols / scale, grey.rows / scale);
  const cv::Rect roi(around.x * scale, around.y * scale, around.width * scale, around.height * scale);
  std::vector<cv::Rect> faces;
  cc.detectMultiScale(grey(roi), faces, 1.1, 3);
  for (const cv::Rect& r : faces)
    if (matches(cv::Rect((roi.x + r.x) / scale, (roi.y + r.y) / scale, r.width / scale, r.height / scale), truth))
      return true;
  return false;
}

struct Rates {
  int hits1x[5] = {}, hits2x[5] = {};
};

// One frontal person per render at each distance; the camera is raised to
// 1.5 m so a head at 1.5-1.65 m stays in view at 1 m.
Rates measure(cv::CascadeClassifier& cc, const std::string& faces_toml) {
  Rates r;
  for (int di = 0; di < 5; ++di)
    for (int v = 0; v < kVariants; ++v) {
      // Across the middle of the view, the face wholly inside it even at 1 m.
      const double x = (-0.2 + 0.4 * v / (kVariants - 1)) * kDistances[di];
      const std::string hair = v % 3 == 0 ? "[20, 20, 25]" : v % 3 == 1 ? "[60, 45, 30]" : "[120, 90, 60]";
      const Scenario sc = parse_or_die("[scenario]\nseed = " + std::to_string(100 + 17 * v + di) +
                                       "\n[camera]\nheight_m = 1.5\n" + faces_toml +
                                       "[[person]]\nhead_height_m = " + std::to_string(1.5 + 0.05 * (v % 4)) +
                                       "\nskin_tone = " + std::to_string(v % 6) + "\nhair_color = " + hair +
                                       "\nsmile = [[0.0, " + (v % 2 ? "true" : "false") + "]]\npath = [[0.0, " +
                                       std::to_string(x) + ", " + std::to_string(kDistances[di]) + "]]\n");
      hal::StereoFrame f;
      testing::render_frame(sc, f);
      const cv::Rect truth = f.truth.people[0].face_rect;
      cv::Mat g, up;
      cv::cvtColor(f.right, g, cv::COLOR_BGR2GRAY);
      cv::resize(g, up, {}, 2, 2, cv::INTER_LINEAR);
      r.hits1x[di] += found(cc, g, truth, 1) ? 1 : 0;
      r.hits2x[di] += found(cc, up, truth, 2) ? 1 : 0;
    }
  return r;
}

void report_and_check(const char* what, const Rates& r) {
  std::printf("%-10s distance   1x    2x   (of %d)\n", what, kVariants);
  for (int di = 0; di < 5; ++di)
    std::printf("%-10s %5.1f m  %4.0f%% %4.0f%%\n", what, kDistances[di], 100.0 * r.hits1x[di] / kVariants,
                100.0 * r.hits2x[di] / kVariants);
  for (int di = 0; di < 5; ++di) {
    // Like a real face: found at <= 2 m natively, at 2.5-3 m upscaled; one
    // miss in eight is allowed (the cascade misses some real faces too).
    const int hits = kDistances[di] <= 2.0 ? r.hits1x[di] : r.hits2x[di];
    EXPECT_GE(hits, kVariants - 1) << what << " at " << kDistances[di] << " m ("
                                   << (kDistances[di] <= 2.0 ? "1x" : "2x upscaled") << ")";
  }
}

TEST(SyntheticFaceDetection, ProceduralFacesFoundAcrossTheRange) {
  if (!std::ifstream(cascade_path()).good()) GTEST_SKIP() << "no Haar cascade at " << cascade_path();
  cv::CascadeClassifier cc(cascade_path());
  ASSERT_FALSE(cc.empty());
  report_and_check("procedural", measure(cc, ""));
}

TEST(SyntheticFaceDetection, GenkiFacesFoundAcrossTheRange) {
  if (!std::ifstream(cascade_path()).good()) GTEST_SKIP() << "no Haar cascade at " << cascade_path();
  if (!std::ifstream(genki_dir() + "/labels.csv").good()) GTEST_SKIP() << "no " << genki_dir();
  cv::CascadeClassifier cc(cascade_path());
  ASSERT_FALSE(cc.empty());
  report_and_check("genki", measure(cc, "[faces]\nsource = \"genki\"\ndir = \"" + genki_dir() + "\"\n"));
}

}  // namespace
}  // namespace rapport::drivers::synthetic
