// What the trackers' source files share (not public): the probabilistic
// tracker's two, and the FLPF's for the occlusion-map test.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace rapport::perception::condensation_detail {

// Hypotheses whose face would be nearer than this are not people in front of
// a robot's camera (and would project to ellipses larger than the image).
inline constexpr float kMinFaceDepthM = 0.25f;

inline bool is_free(std::uint8_t label, std::uint8_t self) noexcept { return label == 0 || label == self; }
inline bool finite_positive(float v) noexcept { return std::isfinite(v) && v > 0.f; }

// exp(-d^2 / 2 sigma^2) of the Bhattacharyya distance d = sqrt(1 - rho),
// the colour factor of Eq. 3.7 without its constant (common to all particles).
inline float colour_term(float rho, float sigma) noexcept {
  const float d2 = 1.f - std::clamp(rho, 0.f, 1.f);
  return std::exp(-0.5f * d2 / (sigma * sigma));
}

}  // namespace rapport::perception::condensation_detail
