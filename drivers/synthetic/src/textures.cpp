#include "textures.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace rapport::drivers::synthetic {

cv::Mat make_detail_tile(std::uint64_t seed) {
  cv::Mat acc(kTileSize, kTileSize, CV_32F, cv::Scalar(0));
  // Periods from 3 to 48 texels: the fine octaves give block matching texture
  // at any distance in the room, the coarse ones break up repetition.
  const int periods[] = {3, 6, 12, 24, 48};
  const float weights[] = {1.0f, 0.9f, 0.7f, 0.5f, 0.35f};
  for (int o = 0; o < 5; ++o) {
    const int p = periods[o];
    const int n = (kTileSize + p - 1) / p;  // grid cells; wraps at kTileSize
    auto g = [&](int i, int j) {
      const std::uint64_t h = mix64(seed ^ mix64(static_cast<std::uint64_t>(o) * 1000003u +
                                                 static_cast<std::uint64_t>((i % n) * 4099 + (j % n))));
      return static_cast<float>(unit01(h)) - 0.5f;
    };
    for (int y = 0; y < kTileSize; ++y) {
      const float fy = static_cast<float>(y) * static_cast<float>(n) / kTileSize;
      const int j0 = static_cast<int>(fy);
      float ty = fy - static_cast<float>(j0);
      ty = ty * ty * (3 - 2 * ty);
      float* row = acc.ptr<float>(y);
      for (int x = 0; x < kTileSize; ++x) {
        const float fx = static_cast<float>(x) * static_cast<float>(n) / kTileSize;
        const int i0 = static_cast<int>(fx);
        float tx = fx - static_cast<float>(i0);
        tx = tx * tx * (3 - 2 * tx);
        const float a = g(i0, j0) + (g(i0 + 1, j0) - g(i0, j0)) * tx;
        const float b = g(i0, j0 + 1) + (g(i0 + 1, j0 + 1) - g(i0, j0 + 1)) * tx;
        row[x] += weights[o] * (a + (b - a) * ty);
      }
    }
  }
  cv::Scalar mean, stddev;
  cv::meanStdDev(acc, mean, stddev);
  cv::Mat out;
  acc.convertTo(out, CV_8U, 55.0 / std::max(1e-6, stddev[0]), 128.0 - 55.0 * mean[0] / std::max(1e-6, stddev[0]));
  return out;
}

cv::Vec3f skin_bgr(int tone) noexcept {
  static const cv::Vec3f tones[6] = {{170, 190, 235}, {140, 170, 225}, {115, 150, 205},
                                     {90, 125, 175},  {70, 100, 145},  {62, 88, 130}};
  return tones[std::clamp(tone, 0, 5)];
}

namespace {

cv::Point P(double s, double t) {  // face coordinates -> texel
  return {static_cast<int>(std::lround((s + 1) * 0.5 * kFaceW)),
          static_cast<int>(std::lround((1 - t) * 0.5 * kFaceH))};
}
cv::Size S(double hs, double ht) {  // half extents in face units -> texels
  return {static_cast<int>(std::lround(hs * 0.5 * kFaceW)),
          static_cast<int>(std::lround(ht * 0.5 * kFaceH))};
}
cv::Scalar scaled(cv::Vec3f c, double k) { return {double{c[0]} * k, double{c[1]} * k, double{c[2]} * k}; }

}  // namespace

// A frontal face with the contrasts Viola-Jones keys on: a dark eye band
// (sockets, brows, irises) above bright cheeks, a bright nose bridge between
// the eyes, a dark mouth, shaded temples and jaw. Soft shading is drawn into
// a multiplicative map and blurred; crisp features go on top.
cv::Mat make_procedural_face(cv::Vec3f skin, cv::Vec3f hair, bool smile, std::uint64_t seed) {
  const double jitter = (unit01(mix64(seed)) - 0.5) * 0.04;
  cv::Mat shade(kFaceH, kFaceW, CV_32F, cv::Scalar(1.0));
  auto blob = [&](double s, double t, double hs, double ht, double v) {
    cv::ellipse(shade, P(s, t), S(hs, ht), 0, 0, 360, cv::Scalar(v), cv::FILLED, cv::LINE_AA);
  };
  blob(0, -0.05, 0.95, 1.0, 0.82);   // face edge falls off
  blob(0, -0.05, 0.80, 0.90, 1.0);
  for (int side : {-1, 1}) {
    blob(side * (0.40 + jitter), 0.10, 0.32, 0.17, 0.42);  // eye sockets
    blob(side * 0.45, -0.22, 0.24, 0.14, 1.12);            // cheeks
  }
  blob(0, -0.02, 0.11, 0.24, 1.15);   // nose bridge and ridge
  blob(0, -0.27, 0.17, 0.05, 0.55);   // shadow under the nose
  blob(0, -0.60, 0.30, 0.07, 0.80);   // under the lower lip
  cv::GaussianBlur(shade, shade, cv::Size(0, 0), 3.0);
  cv::Mat f(kFaceH, kFaceW, CV_8UC3);
  for (int y = 0; y < kFaceH; ++y)
    for (int x = 0; x < kFaceW; ++x) {
      const float k = shade.at<float>(y, x);
      f.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(skin[0] * k), cv::saturate_cast<uchar>(skin[1] * k),
                                        cv::saturate_cast<uchar>(skin[2] * k));
    }
  cv::Mat mask(kFaceH, kFaceW, CV_8U, cv::Scalar(255));
  cv::ellipse(mask, P(0, -0.08), S(0.94, 0.92), 0, 0, 360, cv::Scalar(0), cv::FILLED, cv::LINE_AA);
  cv::ellipse(mask, P(0, 0.98), S(1.05, 0.42), 0, 0, 360, cv::Scalar(255), cv::FILLED, cv::LINE_AA);
  f.setTo(scaled(hair, 1.0), mask);  // hair around the face oval and over the forehead top
  const cv::Scalar brow = scaled(hair, 0.7);
  const cv::Scalar dark(20, 20, 25);
  for (int side : {-1, 1}) {
    const double sx = side * (0.40 + jitter);
    cv::ellipse(f, P(sx, 0.29), S(0.28, 0.075), side * 6, 0, 360, brow, cv::FILLED, cv::LINE_AA);
    cv::ellipse(f, P(sx, 0.10), S(0.18, 0.06), 0, 0, 360, cv::Scalar(200, 200, 205), cv::FILLED, cv::LINE_AA);
    cv::circle(f, P(sx, 0.10), S(0.09, 0.0).width, dark, cv::FILLED, cv::LINE_AA);
    cv::ellipse(f, P(sx, 0.10), S(0.18, 0.06), 0, 180, 360, dark, 1, cv::LINE_AA);  // upper lid
  }
  cv::ellipse(f, P(-0.09, -0.24), S(0.05, 0.025), 0, 0, 360, scaled(skin, 0.35), cv::FILLED, cv::LINE_AA);
  cv::ellipse(f, P(0.09, -0.24), S(0.05, 0.025), 0, 0, 360, scaled(skin, 0.35), cv::FILLED, cv::LINE_AA);
  const cv::Scalar lips = cv::Scalar(scaled(skin, 0.45)[0], scaled(skin, 0.45)[1], scaled(skin, 0.75)[2]);
  if (smile) {
    cv::ellipse(f, P(0, -0.40), S(0.40, 0.17), 0, 0, 180, lips, cv::FILLED, cv::LINE_AA);
    cv::ellipse(f, P(0, -0.41), S(0.31, 0.08), 0, 0, 180, cv::Scalar(225, 225, 230), cv::FILLED, cv::LINE_AA);
    cv::ellipse(f, P(0, -0.40), S(0.40, 0.17), 0, 0, 180, dark, 2, cv::LINE_AA);
  } else {
    cv::ellipse(f, P(0, -0.45), S(0.32, 0.065), 0, 0, 360, lips, cv::FILLED, cv::LINE_AA);
    cv::line(f, P(-0.32, -0.45), P(0.32, -0.45), dark, 2, cv::LINE_AA);
  }
  cv::GaussianBlur(f, f, cv::Size(3, 3), 0.8);
  return f;
}

Result<cv::Mat> make_genki_face(const std::string& dir, bool smile, cv::Vec3f hair,
                                std::uint64_t seed) {
  const std::string labels = dir + "/labels.csv";
  std::ifstream in(labels);
  if (!in) return Result<cv::Mat>::error("cannot open face labels '" + labels + "'");
  std::string line;
  std::vector<std::string> picks;
  std::getline(in, line);  // header: file,smile,yaw,pitch,roll
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string file, f_smile, f_yaw, f_pitch;
    if (!std::getline(ss, file, ',') || !std::getline(ss, f_smile, ',') ||
        !std::getline(ss, f_yaw, ',') || !std::getline(ss, f_pitch, ','))
      continue;
    const bool s = f_smile == "1";
    const double yaw = std::atof(f_yaw.c_str()), pitch = std::atof(f_pitch.c_str());
    if (s == smile && std::abs(yaw) < 0.15 && std::abs(pitch) < 0.15) picks.push_back(file);
  }
  if (picks.empty())
    return Result<cv::Mat>::error(labels + ": no near-frontal " + (smile ? "smiling" : "neutral") + " faces");
  const std::string path = dir + "/images/" + picks[mix64(seed) % picks.size()];
  cv::Mat crop = cv::imread(path, cv::IMREAD_COLOR);
  if (crop.empty()) return Result<cv::Mat>::error("cannot read face image '" + path + "'");
  cv::Mat f(kFaceH, kFaceW, CV_8UC3, scaled(hair, 1.0));
  // The crop covers roughly brow-to-chin; put it on the face oval.
  const cv::Rect roi(P(-0.92, 0.62), P(0.92, -1.0));
  cv::Mat resized;
  cv::resize(crop, resized, roi.size(), 0, 0, cv::INTER_LINEAR);
  cv::Mat mask(roi.size(), CV_8U, cv::Scalar(0));
  cv::ellipse(mask, cv::Point(roi.width / 2, roi.height / 2), cv::Size(roi.width / 2, roi.height / 2), 0, 0,
              360, cv::Scalar(255), cv::FILLED, cv::LINE_AA);
  resized.copyTo(f(roi), mask);
  return f;
}

}  // namespace rapport::drivers::synthetic
