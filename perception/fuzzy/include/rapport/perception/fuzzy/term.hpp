// Linguistic terms (membership functions), named and parameterised as in
// fuzzylite 6.0 so FCL files mean the same thing in both engines.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "rapport/hal/status.hpp"

namespace rapport::fuzzy {

enum class TermKind : std::uint8_t {
  triangle,   // a b c: 0 at a, 1 at b, 0 at c (a may be -inf, c +inf)
  trapezoid,  // a b c d
  ramp,       // start end: 0 at start, 1 at end (a shoulder; start > end falls)
  rectangle,  // start end: 1 on [start, end]
  gaussian,   // mean sd
  singleton,  // value: a crisp output level, for weighted average (COGS) only
  discrete,   // FCL points (x1,y1) (x2,y2) ...: linear between, flat outside
};

const char* to_string(TermKind kind) noexcept;

// A knot of a piecewise-linear outline. Equal x on consecutive knots is a jump.
struct Knot {
  double x;
  double y;
};

class Term {
 public:
  static Term triangle(std::string name, double a, double b, double c, double height = 1.0);
  static Term trapezoid(std::string name, double a, double b, double c, double d, double height = 1.0);
  static Term ramp(std::string name, double start, double end, double height = 1.0);
  static Term rectangle(std::string name, double start, double end, double height = 1.0);
  static Term gaussian(std::string name, double mean, double sd, double height = 1.0);
  static Term singleton(std::string name, double value, double height = 1.0);
  static Term discrete(std::string name, std::vector<Knot> points, double height = 1.0);

  // Degree of membership of x, in [0, height]. Same closed/open boundaries as
  // fuzzylite (e.g. a rectangle includes both ends); NaN in, NaN out.
  double membership(double x) const noexcept;

  const std::string& name() const noexcept { return name_; }
  TermKind kind() const noexcept { return kind_; }
  double height() const noexcept { return height_; }
  // Shape parameters in FCL order (not including height); for discrete terms
  // use points().
  std::span<const double> parameters() const noexcept { return {params_.data(), param_count_}; }
  const std::vector<Knot>& points() const noexcept { return points_; }
  // The x of a singleton.
  double value() const noexcept { return params_[0]; }

  // True for every kind but gaussian and singleton.
  bool is_piecewise_linear() const noexcept;
  // The term as knots with flat extension beyond the first and last knot.
  // Gaussians are approximated by `gaussian_knots` knots over mean +- 6 sd
  // (max membership error ~7e-5 at 513 knots); singletons have none.
  std::vector<Knot> outline(int gaussian_knots = 513) const;
  // x values where the term changes shape (vertices, plus mean for gaussian):
  // the peak and corner points the parity tests probe.
  std::vector<double> characteristic_points() const;

  // FCL text of the shape, e.g. "Triangle 0 0.5 1".
  std::string to_fcl() const;

 private:
  Term(std::string name, TermKind kind, std::initializer_list<double> params, double height);
  std::string name_;
  TermKind kind_ = TermKind::triangle;
  std::array<double, 4> params_{};
  std::size_t param_count_ = 0;
  double height_ = 1.0;
  std::vector<Knot> points_;  // discrete only
};

// Checks parameters (ordering, finiteness, sd > 0, height in [0, 1], ...).
Status check_term(const Term& term);

// Inline: it is the innermost call of every evaluation.
inline double Term::membership(double x) const noexcept {
  if (std::isnan(x)) return x;
  const double* p = params_.data();
  double mu = 0.0;
  switch (kind_) {
    case TermKind::triangle:
      if (x < p[0] || x > p[2]) mu = 0.0;
      else if (x == p[1]) mu = 1.0;
      else if (x < p[1]) mu = std::isinf(p[0]) ? 1.0 : (x - p[0]) / (p[1] - p[0]);
      else mu = std::isinf(p[2]) ? 1.0 : (p[2] - x) / (p[2] - p[1]);
      break;
    case TermKind::trapezoid:
      if (x < p[0] || x > p[3]) mu = 0.0;
      else if (x < p[1]) mu = std::isinf(p[0]) ? 1.0 : (x - p[0]) / (p[1] - p[0]);
      else if (x <= p[2]) mu = 1.0;
      else if (x < p[3]) mu = std::isinf(p[3]) ? 1.0 : (p[3] - x) / (p[3] - p[2]);
      else mu = std::isinf(p[3]) ? 1.0 : 0.0;
      break;
    case TermKind::ramp:
      if (p[0] == p[1]) mu = 0.0;
      else if (p[0] < p[1]) mu = x <= p[0] ? 0.0 : x >= p[1] ? 1.0 : (x - p[0]) / (p[1] - p[0]);
      else mu = x >= p[0] ? 0.0 : x <= p[1] ? 1.0 : (p[0] - x) / (p[0] - p[1]);
      break;
    case TermKind::rectangle: mu = (x >= p[0] && x <= p[1]) ? 1.0 : 0.0; break;
    case TermKind::gaussian: {
      const double d = x - p[0];
      mu = std::exp(-(d * d) / (2.0 * p[1] * p[1]));
      break;
    }
    case TermKind::singleton: mu = x == p[0] ? 1.0 : 0.0; break;
    case TermKind::discrete: {
      const std::size_t n = points_.size();
      if (x <= points_[0].x) {
        mu = points_[0].y;
        break;
      }
      if (x >= points_[n - 1].x) {
        mu = points_[n - 1].y;
        break;
      }
      std::size_t i = 1;
      while (points_[i].x <= x) ++i;  // first knot right of x (exists: x < last)
      const Knot& a = points_[i - 1];
      const Knot& b = points_[i];
      mu = a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x);
      break;
    }
  }
  return height_ * mu;
}

}  // namespace rapport::fuzzy
