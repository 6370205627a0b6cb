// Loads the Middlebury pairs from ../shared (left, right, ground truth).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace rapport::test {

struct MiddleburyPair {
  std::string name;
  cv::Mat left, right;  // BGR
  cv::Mat truth;        // CV_32F disparity of the left image, 0 = unknown
};

// Files and disparity scale factors as the dataset publishes them.
inline std::vector<MiddleburyPair> load_middlebury(const std::string& root) {
  struct Spec {
    const char* name;
    const char* left;
    const char* right;
    const char* disp;
    double scale;
  };
  const Spec specs[] = {{"tsukuba", "im3.png", "im4.png", "disp3.pgm", 16.0},
                        {"venus", "im2.png", "im6.png", "disp2.pgm", 8.0},
                        {"teddy", "im2.png", "im6.png", "disp2.png", 4.0},
                        {"cones", "im2.png", "im6.png", "disp2.png", 4.0}};
  std::vector<MiddleburyPair> out;
  for (const Spec& s : specs) {
    const std::string dir = root + "/" + s.name + "/";
    MiddleburyPair p;
    p.name = s.name;
    p.left = cv::imread(dir + s.left, cv::IMREAD_COLOR);
    p.right = cv::imread(dir + s.right, cv::IMREAD_COLOR);
    cv::Mat d = cv::imread(dir + s.disp, cv::IMREAD_GRAYSCALE);
    if (p.left.empty() || p.right.empty() || d.empty()) continue;
    d.convertTo(p.truth, CV_32F, 1.0 / s.scale);
    out.push_back(std::move(p));
  }
  return out;
}

inline std::string shared_dir() {
  if (const char* e = std::getenv("RAPPORT_SHARED_DIR")) return e;
  return RAPPORT_SOURCE_DIR "/../shared";
}

}  // namespace rapport::test
