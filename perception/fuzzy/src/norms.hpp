// The norms, inline for the rule loop. Formulas as fuzzylite's Minimum,
// AlgebraicProduct, Maximum, AlgebraicSum and BoundedSum.
#pragma once

#include <algorithm>

#include "rapport/perception/fuzzy/engine.hpp"

namespace rapport::fuzzy::detail {

inline double tnorm(TNorm n, double a, double b) noexcept { return n == TNorm::minimum ? std::min(a, b) : a * b; }

inline double snorm(SNorm n, double a, double b) noexcept {
  switch (n) {
    case SNorm::maximum: return std::max(a, b);
    case SNorm::probabilistic_sum: return a + b - (a * b);
    case SNorm::bounded_sum: return std::min(1.0, a + b);
  }
  return a;
}

// fuzzylite's Op::isEq / isGt / isLE with its 1e-6 tolerance, used where the
// sampled defuzzifiers compare memberships so plateaus are found alike.
inline constexpr double kMachEps = 1e-6;
inline bool fl_eq(double a, double b) noexcept { return a == b || std::abs(a - b) < kMachEps; }
inline bool fl_gt(double a, double b) noexcept { return !fl_eq(a, b) && a > b; }
inline bool fl_lt(double a, double b) noexcept { return !fl_eq(a, b) && a < b; }
inline bool fl_le(double a, double b) noexcept { return fl_eq(a, b) || a < b; }

}  // namespace rapport::fuzzy::detail
