#include "rapport/perception/fuzzy/term.hpp"

#include <algorithm>
#include <limits>
#include <sstream>

namespace rapport::fuzzy {

const char* to_string(TermKind kind) noexcept {
  switch (kind) {
    case TermKind::triangle: return "Triangle";
    case TermKind::trapezoid: return "Trapezoid";
    case TermKind::ramp: return "Ramp";
    case TermKind::rectangle: return "Rectangle";
    case TermKind::gaussian: return "Gaussian";
    case TermKind::singleton: return "Singleton";
    case TermKind::discrete: return "Discrete";
  }
  return "?";
}

Term::Term(std::string name, TermKind kind, std::initializer_list<double> params, double height)
    : name_(std::move(name)), kind_(kind), param_count_(params.size()), height_(height) {
  std::copy(params.begin(), params.end(), params_.begin());
}

Term Term::triangle(std::string name, double a, double b, double c, double height) {
  return Term(std::move(name), TermKind::triangle, {a, b, c}, height);
}
Term Term::trapezoid(std::string name, double a, double b, double c, double d, double height) {
  return Term(std::move(name), TermKind::trapezoid, {a, b, c, d}, height);
}
Term Term::ramp(std::string name, double start, double end, double height) {
  return Term(std::move(name), TermKind::ramp, {start, end}, height);
}
Term Term::rectangle(std::string name, double start, double end, double height) {
  return Term(std::move(name), TermKind::rectangle, {start, end}, height);
}
Term Term::gaussian(std::string name, double mean, double sd, double height) {
  return Term(std::move(name), TermKind::gaussian, {mean, sd}, height);
}
Term Term::singleton(std::string name, double value, double height) {
  return Term(std::move(name), TermKind::singleton, {value}, height);
}
Term Term::discrete(std::string name, std::vector<Knot> points, double height) {
  Term t(std::move(name), TermKind::discrete, {}, height);
  t.points_ = std::move(points);
  return t;
}

bool Term::is_piecewise_linear() const noexcept { return kind_ != TermKind::gaussian && kind_ != TermKind::singleton; }

std::vector<Knot> Term::outline(int gaussian_knots) const {
  std::vector<Knot> k;
  const double h = height_;
  const double* p = params_.data();
  auto add = [&](double x, double y) {
    if (std::isfinite(x)) k.push_back({x, y});
  };
  switch (kind_) {
    case TermKind::triangle: add(p[0], 0.0), add(p[1], h), add(p[2], 0.0); break;
    case TermKind::trapezoid: add(p[0], 0.0), add(p[1], h), add(p[2], h), add(p[3], 0.0); break;
    case TermKind::ramp:
      if (p[0] == p[1]) add(p[0], 0.0);
      else if (p[0] < p[1]) add(p[0], 0.0), add(p[1], h);
      else add(p[1], h), add(p[0], 0.0);
      break;
    case TermKind::rectangle: add(p[0], 0.0), add(p[0], h), add(p[1], h), add(p[1], 0.0); break;
    case TermKind::gaussian: {
      const int n = std::max(gaussian_knots, 3);
      const double lo = p[0] - 6.0 * p[1];
      const double step = 12.0 * p[1] / (n - 1);
      add(lo - step, 0.0);  // flat zero beyond +-6 sd (membership < 1.6e-8)
      for (int i = 0; i < n; ++i) {
        const double x = lo + step * i;
        add(x, membership(x));
      }
      add(lo + step * n, 0.0);
      break;
    }
    case TermKind::singleton: break;
    case TermKind::discrete:
      for (const Knot& q : points_) add(q.x, h * q.y);
      break;
  }
  return k;
}

std::vector<double> Term::characteristic_points() const {
  std::vector<double> xs;
  if (kind_ == TermKind::discrete) {
    for (const Knot& q : points_) xs.push_back(q.x);
  } else if (kind_ == TermKind::gaussian) {
    xs = {params_[0] - params_[1], params_[0], params_[0] + params_[1]};
  } else {
    for (std::size_t i = 0; i < param_count_; ++i) xs.push_back(params_[i]);
  }
  xs.erase(std::remove_if(xs.begin(), xs.end(), [](double x) { return !std::isfinite(x); }), xs.end());
  return xs;
}

std::string Term::to_fcl() const {
  std::ostringstream os;
  os.precision(17);
  if (kind_ == TermKind::singleton) {
    os << params_[0];
    return os.str();
  }
  if (kind_ == TermKind::discrete) {
    const char* sep = "";
    for (const Knot& q : points_) os << sep << '(' << q.x << ", " << q.y << ')', sep = " ";
    return os.str();
  }
  os << to_string(kind_);
  for (std::size_t i = 0; i < param_count_; ++i) os << ' ' << params_[i];
  if (height_ != 1.0) os << ' ' << height_;
  return os.str();
}

Status check_term(const Term& t) {
  auto bad = [&](const std::string& why) { return Status::error("term '" + t.name() + "': " + why); };
  if (!(t.height() >= 0.0 && t.height() <= 1.0)) return bad("height must be in [0, 1]");
  const auto p = t.parameters();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const bool edge = (t.kind() == TermKind::triangle && (i == 0 || i == 2)) ||
                      (t.kind() == TermKind::trapezoid && (i == 0 || i == 3));
    if (std::isnan(p[i]) || (std::isinf(p[i]) && !edge)) return bad("parameters must be finite");
  }
  switch (t.kind()) {
    case TermKind::triangle:
      if (!(p[0] <= p[1] && p[1] <= p[2])) return bad("Triangle needs a <= b <= c");
      break;
    case TermKind::trapezoid:
      if (!(p[0] <= p[1] && p[1] <= p[2] && p[2] <= p[3])) return bad("Trapezoid needs a <= b <= c <= d");
      break;
    case TermKind::rectangle:
      if (!(p[0] <= p[1])) return bad("Rectangle needs start <= end");
      break;
    case TermKind::gaussian:
      if (!(p[1] > 0.0)) return bad("Gaussian needs a positive standard deviation");
      break;
    case TermKind::discrete: {
      const auto& k = t.points();
      if (k.empty()) return bad("needs at least one point");
      for (std::size_t i = 0; i < k.size(); ++i) {
        if (!std::isfinite(k[i].x) || !(k[i].y >= 0.0 && k[i].y <= 1.0))
          return bad("points need finite x and y in [0, 1]");
        if (i > 0 && k[i].x < k[i - 1].x) return bad("point x values must not decrease");
        if (i > 1 && k[i].x == k[i - 2].x) return bad("at most two points may share an x");
      }
      break;
    }
    case TermKind::ramp:
    case TermKind::singleton: break;
  }
  return Status::ok();
}

}  // namespace rapport::fuzzy
