// Defuzzification of one output from the activations left in the workspace.
//
// Sampled mode reproduces fuzzylite 6.0 bit for bit where it can: the same
// midpoint abscissae, memberships pre-sampled there at load, the aggregate
// folded in activation order, and the same tolerant comparisons. Only the
// samples inside the active terms' support are visited; the rest are exact
// zeros and contribute nothing to fuzzylite's sums either.
//
// Exact mode integrates the aggregated set analytically: between consecutive
// breakpoints (knots, clip crossings, crossings of two clipped terms) it is
// linear, so area and moment are sums of trapezoids.
#include <algorithm>
#include <cmath>

#include "norms.hpp"
#include "rapport/perception/fuzzy/engine.hpp"

namespace rapport::fuzzy {

namespace {

// One contribution to the aggregate: a term (by its outline) and a degree.
struct Contribution {
  const Knot* k;
  std::uint32_t n;
  double degree;
};

// Membership just right of p (p inside or outside the outline). `j` is a
// cursor: p only grows along the axis sweep, so the scan resumes.
double right_limit(const Contribution& c, double p, std::uint32_t& j) noexcept {
  if (p < c.k[0].x) return c.k[0].y;
  while (j + 1 < c.n && c.k[j + 1].x <= p) ++j;
  if (j + 1 == c.n) return c.k[j].y;
  const Knot& a = c.k[j];
  const Knot& b = c.k[j + 1];
  return a.y + (b.y - a.y) * (p - a.x) / (b.x - a.x);
}

// Membership just left of q; `j` a cursor as above.
double left_limit(const Contribution& c, double q, std::uint32_t& j) noexcept {
  while (j < c.n && c.k[j].x < q) ++j;
  if (j == c.n) return c.k[c.n - 1].y;
  if (j == 0) return c.k[0].y;
  const Knot& a = c.k[j - 1];
  const Knot& b = c.k[j];
  return a.y + (b.y - a.y) * (q - a.x) / (b.x - a.x);
}

struct Piece {
  double u, v, yu, yv;
};

double centroid(const Piece* pc, std::size_t n) noexcept {
  double area = 0.0, moment = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Piece& p = pc[i];
    const double w = p.v - p.u;
    area += w * (p.yu + p.yv);
    moment += w * (p.u * (2.0 * p.yu + p.yv) + p.v * (p.yu + 2.0 * p.yv));
  }
  return area > 0.0 ? moment / (3.0 * area) : kNaN;
}

double bisector(const Piece* pc, std::size_t n) noexcept {
  double area = 0.0;
  for (std::size_t i = 0; i < n; ++i) area += 0.5 * (pc[i].v - pc[i].u) * (pc[i].yu + pc[i].yv);
  if (!(area > 0.0)) return kNaN;
  double rem = 0.5 * area;
  for (std::size_t i = 0; i < n; ++i) {
    const Piece& p = pc[i];
    const double w = p.v - p.u;
    const double a = 0.5 * w * (p.yu + p.yv);
    if (a < rem && i + 1 < n) {
      rem -= a;
      continue;
    }
    // Solve yu t + (yv - yu) t^2 / (2w) = rem for t in [0, w], stably.
    const double disc = std::max(0.0, p.yu * p.yu + 2.0 * (p.yv - p.yu) * rem / w);
    const double den = p.yu + std::sqrt(disc);
    const double t = den > 0.0 ? 2.0 * rem / den : 0.0;
    return p.u + std::min(t, w);
  }
  return kNaN;
}

double maximum_of(const Piece* pc, std::size_t n, Defuzzifier d) noexcept {
  double h = 0.0;
  for (std::size_t i = 0; i < n; ++i) h = std::max({h, pc[i].yu, pc[i].yv});
  if (!(h > 0.0)) return kNaN;
  const double lim = h - 1e-9;
  if (d == Defuzzifier::largest_of_maximum) {
    for (std::size_t i = n; i-- > 0;) {
      if (pc[i].yv >= lim) return pc[i].v;
      if (pc[i].yu >= lim) return pc[i].u;
    }
    return kNaN;
  }
  // First plateau at the maximum: its start is the smallest of maximum.
  bool in = false;
  double s = 0.0, e = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const bool hu = pc[i].yu >= lim, hv = pc[i].yv >= lim;
    if (!in) {
      if (hu) {
        in = true, s = e = pc[i].u;
        if (!hv) break;
        e = pc[i].v;
      } else if (hv) {
        in = true, s = e = pc[i].v;
      }
    } else if (hu && hv) {
      e = pc[i].v;
    } else {
      break;
    }
  }
  if (d == Defuzzifier::smallest_of_maximum) return s;
  return 0.5 * (s + e);
}

}  // namespace

// Integral outputs only: evaluate() forms weighted averages (COGS) inline.
double Engine::defuzzify(std::size_t o, Workspace& ws) const noexcept {
  const OutputVariable& v = outputs_[o];
  const OutputPlan& p = plans_[o];
  const std::uint32_t count = ws.act_count_[o];
  if (count == 0) return v.default_value;
  return integration_ == Integration::sampled ? defuzzify_sampled(o, p, ws) : defuzzify_exact(o, p, ws);
}

double Engine::defuzzify_sampled(std::size_t o, const OutputPlan& p, Workspace& ws) const noexcept {
  const OutputVariable& v = outputs_[o];
  const std::size_t n = static_cast<std::size_t>(v.resolution);
  const double* x = sample_x_.data() + p.sample_offset;
  const double* table = samples_.data() + p.table_offset;
  double* y = ws.y_.data();
  // Gather the contributions and the window of samples they can touch.
  std::uint32_t* ct = ws.contrib_term_.data();
  double* cd = ws.contrib_degree_.data();
  std::size_t k = 0;
  if (p.merge) {
    for (std::uint32_t t = 0; t < v.terms.size(); ++t)
      if (ws.degree_[p.degree_offset + t] > 0.0) ct[k] = t, cd[k++] = ws.degree_[p.degree_offset + t];
  } else {
    for (std::uint32_t j = 0; j < ws.act_count_[o]; ++j)
      ct[k] = ws.act_term_[p.act_offset + j], cd[k++] = ws.act_degree_[p.act_offset + j];
  }
  std::size_t lo = n, hi = 0;
  for (std::size_t c = 0; c < k; ++c) {
    if (p.support_first[ct[c]] > p.support_last[ct[c]]) continue;
    lo = std::min<std::size_t>(lo, p.support_first[ct[c]]);
    hi = std::max<std::size_t>(hi, p.support_last[ct[c]]);
  }
  if (lo <= hi) std::fill(y + lo, y + hi + 1, 0.0);
  for (std::size_t c = 0; c < k; ++c) {
    const std::size_t first = p.support_first[ct[c]], last = p.support_last[ct[c]];
    const double* s = table + static_cast<std::size_t>(ct[c]) * n;
    const double d = cd[c];
    if (v.aggregation == SNorm::maximum) {
      if (p.implication == TNorm::minimum)
        for (std::size_t i = first; i <= last; ++i) y[i] = std::max(y[i], std::min(s[i], d));
      else
        for (std::size_t i = first; i <= last; ++i) y[i] = std::max(y[i], s[i] * d);
    } else {
      for (std::size_t i = first; i <= last; ++i) y[i] = std::min(1.0, y[i] + detail::tnorm(p.implication, s[i], d));
    }
  }
  auto at = [&](std::size_t i) { return (i >= lo && i <= hi) ? y[i] : 0.0; };
  const double dx = (v.maximum - v.minimum) / static_cast<double>(n);
  switch (v.defuzzifier) {
    case Defuzzifier::centroid: {
      // Four partial sums break the add latency chain; the reordering moves
      // the result by ~1e-16 against fuzzylite's single running sum.
      double xc[4] = {0, 0, 0, 0}, area[4] = {0, 0, 0, 0};
      std::size_t i = lo;
      if (lo <= hi)
        for (; i + 3 <= hi; i += 4)
          for (std::size_t j = 0; j < 4; ++j) xc[j] += y[i + j] * x[i + j], area[j] += y[i + j];
      for (; i <= hi && lo <= hi; ++i) xc[0] += y[i] * x[i], area[0] += y[i];
      // 0/0 = NaN when every sample is zero, as fuzzylite.
      return ((xc[0] + xc[1]) + (xc[2] + xc[3])) / ((area[0] + area[1]) + (area[2] + area[3]));
    }
    case Defuzzifier::bisector: {
      std::size_t left = 0, right = 0;
      double left_area = 0.0, right_area = 0.0, x_left = v.minimum, x_right = v.maximum;
      for (std::size_t c = 0; c < n; ++c) {
        if (detail::fl_le(left_area, right_area)) {
          x_left = x[left];
          left_area += at(left++);
        } else {
          x_right = v.maximum - (static_cast<double>(right) + 0.5) * dx;
          right_area += at(n - 1 - right++);
        }
      }
      return (left_area * x_right + right_area * x_left) / (left_area + right_area);
    }
    // The maxima scans visit only the window; the zeros outside it are
    // folded in as fuzzylite's full scan would leave its state.
    case Defuzzifier::mean_of_maximum: {
      if (lo > hi) return 0.5 * (x[0] + x[n - 1]);  // all zero: one plateau
      double ymax = -1.0, xs = v.minimum, xl = v.maximum;
      bool same = false;
      if (lo > 0) ymax = 0.0, xs = x[0], xl = x[lo - 1], same = true;
      for (std::size_t i = lo; i <= hi; ++i) {
        const double yi = y[i];
        if (detail::fl_gt(yi, ymax)) ymax = yi, xs = xl = x[i], same = true;
        else if (detail::fl_eq(yi, ymax) && same) xl = x[i];
        else if (detail::fl_lt(yi, ymax)) same = false;
      }
      if (hi + 1 < n && detail::fl_eq(0.0, ymax) && same) xl = x[n - 1];
      return 0.5 * (xl + xs);
    }
    case Defuzzifier::smallest_of_maximum: {
      if (lo > hi) return x[0];
      double ymax = -1.0, xs = v.minimum;
      if (lo > 0) ymax = 0.0, xs = x[0];
      for (std::size_t i = lo; i <= hi; ++i)
        if (detail::fl_gt(y[i], ymax)) ymax = y[i], xs = x[i];
      return xs;
    }
    case Defuzzifier::largest_of_maximum: {
      // fuzzylite scans from the right with x = max - (i + 0.5) dx.
      auto xr = [&](std::size_t idx) { return v.maximum - (static_cast<double>(n - 1 - idx) + 0.5) * dx; };
      if (lo > hi) return xr(n - 1);
      double ymax = -1.0, xl = v.maximum;
      if (hi + 1 < n) ymax = 0.0, xl = xr(n - 1);
      for (std::size_t i = hi + 1; i-- > lo;)
        if (detail::fl_gt(y[i], ymax)) ymax = y[i], xl = xr(i);
      return xl;
    }
    case Defuzzifier::weighted_average: break;
  }
  return kNaN;
}

double Engine::defuzzify_exact(std::size_t o, const OutputPlan& p, Workspace& ws) const noexcept {
  const OutputVariable& v = outputs_[o];
  const double a = v.minimum, b = v.maximum;
  std::uint32_t* ct = ws.contrib_term_.data();
  double* cd = ws.contrib_degree_.data();
  std::size_t k = 0;
  if (p.merge) {
    for (std::uint32_t t = 0; t < v.terms.size(); ++t)
      if (ws.degree_[p.degree_offset + t] > 0.0) ct[k] = t, cd[k++] = ws.degree_[p.degree_offset + t];
  } else {
    for (std::uint32_t j = 0; j < ws.act_count_[o]; ++j)
      ct[k] = ws.act_term_[p.act_offset + j], cd[k++] = ws.act_degree_[p.act_offset + j];
  }
  auto contribution = [&](std::size_t c) {
    return Contribution{knots_.data() + p.knot_begin[ct[c]], p.knot_end[ct[c]] - p.knot_begin[ct[c]], cd[c]};
  };
  const bool clip = p.implication == TNorm::minimum;
  // 1. Breakpoints.
  double* pts = ws.points_.data();
  std::size_t np = 0;
  pts[np++] = a;
  pts[np++] = b;
  for (std::size_t c = 0; c < k; ++c) {
    const Contribution q = contribution(c);
    for (std::uint32_t j = 0; j < q.n; ++j) {
      if (q.k[j].x > a && q.k[j].x < b) pts[np++] = q.k[j].x;
      if (clip && j + 1 < q.n && q.k[j].x < q.k[j + 1].x && (q.k[j].y - q.degree) * (q.k[j + 1].y - q.degree) < 0.0) {
        const double xc = q.k[j].x + (q.degree - q.k[j].y) * (q.k[j + 1].x - q.k[j].x) / (q.k[j + 1].y - q.k[j].y);
        if (xc > a && xc < b) pts[np++] = xc;
      }
    }
  }
  std::sort(pts, pts + np);
  np = static_cast<std::size_t>(std::unique(pts, pts + np) - pts);
  std::uint32_t* cur = ws.cursor_.data();
  std::fill(cur, cur + 2 * k, 0u);
  // 2. Pieces on which the aggregate is linear.
  Piece* pieces = reinterpret_cast<Piece*>(ws.pieces_.data());
  std::size_t npc = 0;
  double* l = ws.line_.data();
  double* r = l + k;
  double* sub = ws.sub_.data();
  const bool maxagg = v.aggregation == SNorm::maximum;
  for (std::size_t i = 0; i + 1 < np; ++i) {
    const double u0 = pts[i], v0 = pts[i + 1], w = v0 - u0;
    double sl = 0.0, sr = 0.0;
    for (std::size_t c = 0; c < k; ++c) {
      const Contribution q = contribution(c);
      l[c] = detail::tnorm(p.implication, right_limit(q, u0, cur[2 * c]), q.degree);
      r[c] = detail::tnorm(p.implication, left_limit(q, v0, cur[2 * c + 1]), q.degree);
      sl += l[c], sr += r[c];
    }
    std::size_t ns = 0;
    sub[ns++] = u0;
    if (maxagg) {
      for (std::size_t c1 = 0; c1 < k; ++c1)
        for (std::size_t c2 = c1 + 1; c2 < k; ++c2) {
          const double d1 = l[c1] - l[c2], d2 = r[c1] - r[c2];
          if (d1 * d2 < 0.0) sub[ns++] = u0 + w * d1 / (d1 - d2);
        }
    } else if ((sl - 1.0) * (sr - 1.0) < 0.0) {
      sub[ns++] = u0 + w * (1.0 - sl) / (sr - sl);
    }
    sub[ns++] = v0;
    std::sort(sub + 1, sub + ns - 1);
    auto value = [&](double x) {
      const double t = (x - u0) / w;
      if (maxagg) {
        double m = 0.0;
        for (std::size_t c = 0; c < k; ++c) m = std::max(m, l[c] + (r[c] - l[c]) * t);
        return m;
      }
      return std::min(1.0, sl + (sr - sl) * t);
    };
    double yprev = maxagg ? *std::max_element(l, l + std::max<std::size_t>(k, 1)) : std::min(1.0, sl);
    if (k == 0) yprev = 0.0;
    for (std::size_t j = 0; j + 1 < ns; ++j) {
      const double yn = j + 2 == ns ? (k == 0   ? 0.0
                                       : maxagg ? *std::max_element(r, r + k)
                                                : std::min(1.0, sr))
                                    : value(sub[j + 1]);
      if (sub[j + 1] > sub[j]) pieces[npc++] = {sub[j], sub[j + 1], yprev, yn};
      yprev = yn;
    }
  }
  switch (v.defuzzifier) {
    case Defuzzifier::centroid: return centroid(pieces, npc);
    case Defuzzifier::bisector: return bisector(pieces, npc);
    default: return maximum_of(pieces, npc, v.defuzzifier);
  }
}

}  // namespace rapport::fuzzy
