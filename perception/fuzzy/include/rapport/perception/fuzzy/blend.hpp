// Output formulas the thesis writes outside the rule bases, e.g.
//   HR = mu_close(D) * HRFS2 + mu_far(D) * HRFS1      (distance blend)
//   RAfuzzy = max(RAP, RAM)
// NaN stands for "no rule fired" (FCL DEFAULT := NAN) throughout.
#pragma once

#include <cmath>
#include <string_view>

#include "rapport/perception/fuzzy/engine.hpp"

namespace rapport::fuzzy {

// mu_a * a + mu_b * b. A value whose weight is 0 is ignored (so a NaN there
// does not poison the result); a NaN with a positive weight gives NaN.
inline double blend(double mu_a, double a, double mu_b, double b) noexcept {
  const double ta = mu_a > 0.0 ? mu_a * a : 0.0;
  const double tb = mu_b > 0.0 ? mu_b * b : 0.0;
  return ta + tb;
}

// (mu_a a + mu_b b) / (mu_a + mu_b); NaN when both weights are 0.
inline double normalized_blend(double mu_a, double a, double mu_b, double b) noexcept {
  const double w = (mu_a > 0.0 ? mu_a : 0.0) + (mu_b > 0.0 ? mu_b : 0.0);
  return w > 0.0 ? blend(mu_a, a, mu_b, b) / w : kNaN;
}

// max(a, b) where NaN means "no conclusion": the other value wins; NaN only
// if both are NaN.
inline double max_defined(double a, double b) noexcept {
  if (std::isnan(a)) return b;
  if (std::isnan(b)) return a;
  return a > b ? a : b;
}

// The distance blend with its two memberships taken from an engine's input
// term set, so the FCL file stays the single definition of "close"/"far".
class DistanceBlend {
 public:
  static Result<DistanceBlend> from(const Engine& engine, std::string_view input, std::string_view near_term,
                                    std::string_view far_term, bool normalized = false);
  // mu_near(d) * near_value + mu_far(d) * far_value (or normalised).
  double operator()(double distance, double near_value, double far_value) const noexcept {
    const double mn = near_.membership(distance), mf = far_.membership(distance);
    return normalized_ ? normalized_blend(mn, near_value, mf, far_value) : blend(mn, near_value, mf, far_value);
  }
  const Term& near_term() const noexcept { return near_; }
  const Term& far_term() const noexcept { return far_; }

 private:
  DistanceBlend(Term n, Term f, bool normalized) : near_(std::move(n)), far_(std::move(f)), normalized_(normalized) {}
  Term near_, far_;
  bool normalized_ = false;
};

}  // namespace rapport::fuzzy
