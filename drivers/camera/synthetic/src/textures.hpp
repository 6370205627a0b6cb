// Deterministic procedural textures: stereo-matchable detail tiles and faces.
#pragma once

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "rapport/hal/status.hpp"

namespace rapport::drivers::synthetic {

// splitmix64: the one hash behind every "random" choice, so output depends
// only on the seed (not on the standard library's distributions).
constexpr std::uint64_t mix64(std::uint64_t x) noexcept {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
inline double unit01(std::uint64_t h) noexcept { return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0); }

inline constexpr int kTileSize = 256;  // power of two: coordinates wrap with a mask

// Multi-octave value noise in [0, 255], mean ~128, wrapping, CV_8UC1.
cv::Mat make_detail_tile(std::uint64_t seed);

cv::Vec3f skin_bgr(int tone) noexcept;  // tone 0 (light) .. 5 (dark)

// Face texture (faces.cpp): the front view of the head ellipsoid, s in
// [-1, 1] left to right (as seen by the camera), t in [1, -1] top to bottom,
// kFaceW x kFaceH (even sides, so mip levels halve exactly), features laid
// out to fill the truth face_rect.
inline constexpr int kFaceW = 96, kFaceH = 144;
cv::Mat make_procedural_face(cv::Vec3f skin, cv::Vec3f hair, bool smile, std::uint64_t seed);

// A GENKI-4K crop (smiling or neutral by label, near-frontal, plausibly a
// face) composed into a face texture. The pick depends only on seed.
Result<cv::Mat> make_genki_face(const std::string& dir, bool smile, cv::Vec3f hair, std::uint64_t seed);

}  // namespace rapport::drivers::synthetic
