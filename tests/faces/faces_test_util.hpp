// Helpers shared by the face-detector tests.
#pragma once

#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "rapport/perception/faces/face_detector.hpp"

namespace rapport::test {

inline std::string shared_dir() {
  if (const char* e = std::getenv("RAPPORT_SHARED_DIR")) return e;
  return RAPPORT_SOURCE_DIR "/../shared";
}
inline std::string genki_dir() { return shared_dir() + "/data/faces/genki4k"; }
inline std::string cmu_dir() { return shared_dir() + "/data/faces/cmu"; }
inline bool genki_present() { return std::ifstream(genki_dir() + "/labels.csv").good(); }

inline std::string haar(const std::string& name) { return "/usr/share/opencv4/haarcascades/" + name; }
inline bool cascade_present() { return std::ifstream(haar("haarcascade_frontalface_default.xml")).good(); }

inline double iou(const cv::Rect& a, const cv::Rect& b) {
  const double inter = (a & b).area();
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

// The synthetic evaluation's rule (tests/synthetic): Haar boxes are square and
// larger than the brow-to-chin truth, so IoU > 0.3 or centred inside it.
inline bool matches_truth(const cv::Rect& det, const cv::Rect& truth) {
  const cv::Point c(det.x + det.width / 2, det.y + det.height / 2);
  return iou(det, truth) > 0.3 || truth.contains(c);
}

// Gates off: what detectMultiScale(gray, out, 1.1, 3) searches.
inline perception::FaceDetectorConfig ungated_config() {
  perception::FaceDetectorConfig c;
  c.min_distance_m = 0.01f;  // every pyramid level plausible
  c.max_distance_m = 1000.f;
  c.upscale_small_faces = false;
  c.depth_gate = false;
  return c;
}

// One synthetic render: the grey reference image, truth depth and faces.
struct SyntheticFrame {
  cv::Mat gray, depth;
  cv::Mat foreground;            // with_foreground: people vs the empty room (a perfect background model)
  std::vector<cv::Rect> faces;   // truth face rects of people in view
  std::vector<float> distances;  // their head distances
  double focal = 0.0;
};

inline drivers::synthetic::Scenario parse_or_fail(const std::string& toml) {
  auto r = drivers::synthetic::parse_scenario(toml, "faces_test.toml", ".");
  EXPECT_TRUE(r.is_ok()) << r.message();
  return r ? r.value() : drivers::synthetic::Scenario{};
}

// People facing the camera at (x, z) floor positions, GENKI faces, the camera
// raised to 1.5 m so heads at 1.5-1.65 m stay in view from 0.8 m.
inline std::string genki_scenario(const std::vector<std::pair<double, double>>& people, int seed, int width = 320) {
  std::string t = "[scenario]\nseed = " + std::to_string(seed) +
                  "\n[camera]\nheight_m = 1.5\nwidth = " + std::to_string(width) +
                  "\nheight = " + std::to_string(width * 3 / 4) + "\n[faces]\nsource = \"genki\"\ndir = \"" +
                  genki_dir() + "\"\n";
  int id = 1;
  for (const auto& [x, z] : people) {
    const int v = seed + id;
    const char* hair = v % 3 == 0 ? "[20, 20, 25]" : v % 3 == 1 ? "[60, 45, 30]" : "[120, 90, 60]";
    t += "[[person]]\nid = " + std::to_string(id) + "\nhead_height_m = " + std::to_string(1.5 + 0.05 * (v % 4)) +
         "\nskin_tone = " + std::to_string(v % 6) + "\nhair_color = " + hair + "\nsmile = [[0.0, " +
         (v % 2 ? "true" : "false") + "]]\npath = [[0.0, " + std::to_string(x) + ", " + std::to_string(z) + "]]\n";
    ++id;
  }
  return t;
}

inline bool render(const std::string& toml, SyntheticFrame& out, bool with_foreground = false) {
  using namespace drivers::synthetic;
  const Scenario sc = parse_or_fail(toml);
  SyntheticSource src(sc, {Pacing::AsFastAsPossible, {}, 0});
  if (!src.open()) return false;
  hal::StereoFrame f;
  if (src.render(0, f) != hal::GrabStatus::Ok) return false;
  if (with_foreground) {
    Scenario room = sc;
    room.people.clear();
    SyntheticSource empty(room, {Pacing::AsFastAsPossible, {}, 0});
    hal::StereoFrame e;
    if (!empty.open() || empty.render(0, e) != hal::GrabStatus::Ok) return false;
    cv::Mat diff;
    cv::absdiff(f.truth.depth_m, e.truth.depth_m, diff);
    out.foreground = diff > 0.05;
  }
  cv::cvtColor(f.right, out.gray, cv::COLOR_BGR2GRAY);
  out.depth = f.truth.depth_m.clone();
  out.focal = src.calibration().fx;
  out.faces.clear();
  out.distances.clear();
  for (int i = 0; i < f.truth.count; ++i) {
    const hal::PersonTruth& p = f.truth.people[static_cast<std::size_t>(i)];
    if (!p.in_view || p.face_rect.area() == 0) continue;
    out.faces.push_back(p.face_rect);
    out.distances.push_back(p.distance_m);
  }
  return true;
}

}  // namespace rapport::test
