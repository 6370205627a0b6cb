// Face textures for the head ellipsoid's front: procedural and GENKI-4K.
//
// Layout (both kinds): the texture spans the head's 0.20 x 0.30 m front
// orthographically, s in [-1, 1] left to right, t in [1, -1] top to bottom,
// 2.1 mm texels. The head is the thesis' 20x30 cm, about 1.3x a real
// skull, so the features sit where a 1.3x real face has them: eyes at the
// head centre (t = 0) 8 cm apart, nose tip at t = -0.4, mouth at t = -0.6,
// chin at the bottom. That fills the truth face_rect (brow to chin,
// 0.17 x 0.21 m centred 4.5 cm below the head centre) the way a detector's
// box fills a real face.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "textures.hpp"

namespace rapport::drivers::synthetic {

namespace {

cv::Point P(double s, double t) {  // face coordinates -> texel
  return {static_cast<int>(std::lround((s + 1) * 0.5 * kFaceW)), static_cast<int>(std::lround((1 - t) * 0.5 * kFaceH))};
}
cv::Size S(double hs, double ht) {  // half extents in face units -> texels
  return {static_cast<int>(std::lround(hs * 0.5 * kFaceW)), static_cast<int>(std::lround(ht * 0.5 * kFaceH))};
}
cv::Scalar scaled(cv::Vec3f c, double k) { return {double{c[0]} * k, double{c[1]} * k, double{c[2]} * k}; }

}  // namespace

// A frontal face with the luminance layout of an average face under light
// from above, which is what Viola-Jones' first stages test: a dark eye band
// (sockets and irises, darker than the forehead above and the cheekbones
// below), a bright nose bridge between the eyes, a shadow under the nose, a
// darker mouth, and a face oval darker at the temples and jaw. The broad
// shading is a multiplicative map (so it holds for every skin tone), blurred
// like the soft shadows of a real face; the few crisp features go on top at
// moderate contrast (a white sclera or black brows would dominate the small
// eye band at 20-40 px faces, where the detector has to work).
cv::Mat make_procedural_face(cv::Vec3f skin, cv::Vec3f hair, bool smile, std::uint64_t seed) {
  const double jitter = (unit01(mix64(seed)) - 0.5) * 0.04;  // eye spacing varies a little
  const double ex = 0.41 + jitter, ey = 0.0;
  cv::Mat shade(kFaceH, kFaceW, CV_32F, cv::Scalar(1.0));
  auto blob = [&](double s, double t, double hs, double ht, double v) {
    cv::ellipse(shade, P(s, t), S(hs, ht), 0, 0, 360, cv::Scalar(v), cv::FILLED, cv::LINE_AA);
  };
  blob(0, -0.12, 0.98, 0.98, 0.78);  // temples and jaw turn away from the light
  blob(0, -0.12, 0.80, 0.86, 1.0);
  blob(0, 0.36, 0.62, 0.18, 1.10);  // forehead catches the light
  for (int side : {-1, 1}) {
    blob(side * ex, ey + 0.01, 0.28, 0.14, 0.50);  // eye sockets
    blob(side * 0.46, -0.27, 0.26, 0.15, 1.14);    // cheekbones
    blob(side * 0.17, -0.22, 0.07, 0.16, 0.86);    // sides of the nose
  }
  blob(0, -0.02, 0.09, 0.30, 1.18);  // nose bridge and ridge
  blob(0, -0.44, 0.16, 0.05, 0.55);  // shadow under the nose
  blob(0, -0.74, 0.26, 0.06, 0.78);  // under the lower lip
  blob(0, -0.86, 0.30, 0.09, 1.06);  // chin
  cv::GaussianBlur(shade, shade, cv::Size(0, 0), 3.0);
  cv::Mat f(kFaceH, kFaceW, CV_8UC3);
  for (int y = 0; y < kFaceH; ++y)
    for (int x = 0; x < kFaceW; ++x) {
      const float k = shade.at<float>(y, x);
      f.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(skin[0] * k), cv::saturate_cast<uchar>(skin[1] * k),
                                        cv::saturate_cast<uchar>(skin[2] * k));
    }
  // Hair around the face oval and over the top of the forehead.
  cv::Mat mask(kFaceH, kFaceW, CV_8U, cv::Scalar(255));
  cv::ellipse(mask, P(0, -0.12), S(0.90, 0.88), 0, 0, 360, cv::Scalar(0), cv::FILLED, cv::LINE_AA);
  cv::ellipse(mask, P(0, 1.02), S(1.05, 0.46), 0, 0, 360, cv::Scalar(255), cv::FILLED, cv::LINE_AA);
  f.setTo(scaled(hair, 1.0), mask);
  // Crisp features, relative to the skin so contrast holds on every tone.
  const cv::Scalar brow = cv::Scalar(scaled(skin, 0.35) + scaled(hair, 0.3));
  const cv::Scalar sclera = scaled(skin, 1.25), iris = scaled(skin, 0.22), lid = scaled(skin, 0.3);
  for (int side : {-1, 1}) {
    const double sx = side * ex;
    cv::ellipse(f, P(sx + side * 0.02, ey + 0.17), S(0.24, 0.035), side * 5, 0, 360, brow, cv::FILLED, cv::LINE_AA);
    cv::ellipse(f, P(sx, ey), S(0.17, 0.042), 0, 0, 360, sclera, cv::FILLED, cv::LINE_AA);
    cv::circle(f, P(sx, ey), S(0.075, 0.0).width, iris, cv::FILLED, cv::LINE_AA);
    cv::ellipse(f, P(sx, ey), S(0.17, 0.042), 0, 180, 360, lid, 2, cv::LINE_AA);  // upper lid and lashes
  }
  cv::ellipse(f, P(-0.08, -0.42), S(0.045, 0.022), 0, 0, 360, scaled(skin, 0.35), cv::FILLED, cv::LINE_AA);
  cv::ellipse(f, P(0.08, -0.42), S(0.045, 0.022), 0, 0, 360, scaled(skin, 0.35), cv::FILLED, cv::LINE_AA);
  const cv::Scalar lips(double{skin[0]} * 0.5, double{skin[1]} * 0.5, double{skin[2]} * 0.72);
  const cv::Scalar dark = scaled(skin, 0.25);
  if (smile) {
    cv::ellipse(f, P(0, -0.58), S(0.36, 0.15), 0, 0, 180, lips, cv::FILLED, cv::LINE_AA);
    cv::ellipse(f, P(0, -0.59), S(0.28, 0.07), 0, 0, 180, scaled(skin, 1.3), cv::FILLED, cv::LINE_AA);  // teeth
    cv::ellipse(f, P(0, -0.58), S(0.36, 0.15), 0, 0, 180, dark, 1, cv::LINE_AA);
  } else {
    cv::ellipse(f, P(0, -0.62), S(0.30, 0.06), 0, 0, 360, lips, cv::FILLED, cv::LINE_AA);
    cv::line(f, P(-0.30, -0.62), P(0.30, -0.62), dark, 1, cv::LINE_AA);
  }
  cv::GaussianBlur(f, f, cv::Size(3, 3), 0.8);
  return f;
}

namespace {

// GENKI-4K has a few crops that are no face (a wall, foliage, a tie) or
// are washed out. Keep a crop only if it has contrast, a skin-like (not
// blue or green) middle, and an upright face's coarsest structure: the eye
// band (rows 30-45 %, where the crops put the eyes) darker than the cheek
// band below it.
bool plausible_face(const cv::Mat& crop) {
  cv::Mat g;
  cv::cvtColor(crop, g, cv::COLOR_BGR2GRAY);
  const auto R = [&](double x0, double y0, double x1, double y1) {
    return cv::Rect(cv::Point(static_cast<int>(x0 * g.cols), static_cast<int>(y0 * g.rows)),
                    cv::Point(static_cast<int>(x1 * g.cols), static_cast<int>(y1 * g.rows)));
  };
  cv::Scalar mean, sd;
  cv::meanStdDev(g(R(0.15, 0.15, 0.85, 0.95)), mean, sd);
  const cv::Scalar mid = cv::mean(crop(R(0.25, 0.35, 0.75, 0.75)));  // B, G, R
  const double eyes = cv::mean(g(R(0.15, 0.30, 0.85, 0.45)))[0];
  const double cheeks = cv::mean(g(R(0.15, 0.50, 0.85, 0.65)))[0];
  return sd[0] >= 14 && mean[0] >= 35 && mean[0] <= 225 && mid[0] - mid[2] <= 12 && mid[1] - mid[2] <= 12 &&
         cheeks - eyes >= 3;
}

}  // namespace

Result<cv::Mat> make_genki_face(const std::string& dir, bool smile, cv::Vec3f hair, std::uint64_t seed) {
  const std::string labels = dir + "/labels.csv";
  std::ifstream in(labels);
  if (!in) return Result<cv::Mat>::error("cannot open face labels '" + labels + "'");
  std::string line;
  std::vector<std::string> picks;
  std::getline(in, line);  // header: file,smile,yaw,pitch,roll
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string file, f_smile, f_yaw, f_pitch;
    if (!std::getline(ss, file, ',') || !std::getline(ss, f_smile, ',') || !std::getline(ss, f_yaw, ',') ||
        !std::getline(ss, f_pitch, ','))
      continue;
    const bool s = f_smile == "1";
    const double yaw = std::atof(f_yaw.c_str()), pitch = std::atof(f_pitch.c_str());
    if (s == smile && std::abs(yaw) < 0.15 && std::abs(pitch) < 0.15) picks.push_back(file);
  }
  if (picks.empty())
    return Result<cv::Mat>::error(labels + ": no near-frontal " + (smile ? "smiling" : "neutral") + " faces");
  // The pick depends only on the seed: the first plausible crop of a
  // seeded sequence (nearly always the first one tried).
  cv::Mat crop;
  std::string path;
  std::uint64_t h = seed;
  for (int tries = 0; tries < 16; ++tries) {
    h = mix64(h);
    path = dir + "/images/" + picks[h % picks.size()];
    cv::Mat c = cv::imread(path, cv::IMREAD_COLOR);
    if (c.empty()) return Result<cv::Mat>::error("cannot read face image '" + path + "'");
    if (tries == 0) crop = c;  // fallback: the first, if none of 16 passes
    if (plausible_face(c)) {
      crop = c;
      break;
    }
  }
  cv::Mat f(kFaceH, kFaceW, CV_8UC3, scaled(hair, 1.0));
  // A crop spans mid-forehead to chin and cheek to cheek, eyes at 38 % of
  // its height and 44 % of its width apart, mouth at 77 % (the mean of the
  // near-frontal crops): squarer than a real face, so it is stretched to
  // 0.184 x 0.243 m, which puts eyes (t = 0), mouth (t = -0.63) and chin
  // where the layout above wants them, at a real face's proportions.
  const cv::Rect roi(P(-0.92, 0.62), P(0.92, -1.0));
  cv::Mat resized;
  cv::resize(crop, resized, roi.size(), 0, 0, cv::INTER_LINEAR);
  // Feathered oval: the crop's corners (background, the subject's own hair)
  // fade into this head's hair instead of ending in a hard edge.
  cv::Mat mask(roi.size(), CV_32F, cv::Scalar(0));
  cv::ellipse(mask, cv::Point(roi.width / 2, roi.height / 2), cv::Size(roi.width / 2 - 2, roi.height / 2 - 2), 0, 0,
              360, cv::Scalar(1), cv::FILLED, cv::LINE_AA);
  cv::GaussianBlur(mask, mask, cv::Size(0, 0), 2.0);
  cv::Mat dst = f(roi);
  for (int y = 0; y < roi.height; ++y)
    for (int x = 0; x < roi.width; ++x) {
      const float w = mask.at<float>(y, x);
      const cv::Vec3b a = resized.at<cv::Vec3b>(y, x), b = dst.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) dst.at<cv::Vec3b>(y, x)[c] = cv::saturate_cast<uchar>(w * a[c] + (1 - w) * b[c]);
    }
  return f;
}

}  // namespace rapport::drivers::synthetic
