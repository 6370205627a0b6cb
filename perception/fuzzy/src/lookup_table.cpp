#include "rapport/perception/fuzzy/lookup_table.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace rapport::fuzzy {

namespace {

// The grid's extent: the RANGE, or for an unbounded input its terms' corners.
std::pair<double, double> grid_span(const InputVariable& v) {
  if (std::isfinite(v.minimum) && std::isfinite(v.maximum)) return {v.minimum, v.maximum};
  double lo = kInf, hi = -kInf;
  for (const Term& t : v.terms)
    for (double x : t.characteristic_points()) lo = std::min(lo, x), hi = std::max(hi, x);
  if (std::isfinite(v.minimum)) lo = v.minimum;
  if (std::isfinite(v.maximum)) hi = v.maximum;
  return {lo, hi};
}

}  // namespace

Result<LookupTable> LookupTable::build(const Engine& engine, int points_per_axis) {
  const std::vector<int> points(engine.inputs().size(), points_per_axis);
  return build(engine, points);
}

Result<LookupTable> LookupTable::build(const Engine& engine, std::span<const int> points_per_axis) {
  const std::size_t d = engine.inputs().size();
  if (d == 0 || d > kMaxInputs)
    return Result<LookupTable>::error("a lookup table takes 1 to 3 inputs, '" + engine.name() + "' has " +
                                      std::to_string(d));
  if (points_per_axis.size() != d) return Result<LookupTable>::error("expected " + std::to_string(d) + " axis sizes");
  LookupTable lut;
  lut.output_count_ = engine.outputs().size();
  std::size_t nodes = 1;
  for (std::size_t i = 0; i < d; ++i) {
    const int n = points_per_axis[i];
    if (n < 2 || n > 1 << 20) return Result<LookupTable>::error("points per axis must be in [2, 2^20]");
    const auto [lo, hi] = grid_span(engine.inputs()[i]);
    if (!(lo < hi)) return Result<LookupTable>::error("input '" + engine.inputs()[i].name + "' has no extent");
    const double step = (hi - lo) / (n - 1);
    lut.axes_.push_back({lo, hi, step, 1.0 / step, static_cast<std::uint32_t>(n), nodes});
    nodes *= static_cast<std::size_t>(n);
    if (nodes * lut.output_count_ > (std::size_t{1} << 27))
      return Result<LookupTable>::error("lookup table too large (over 1 GiB)");
  }
  lut.values_.resize(nodes * lut.output_count_);
  Workspace ws = engine.make_workspace();
  double in[kMaxInputs] = {};
  for (std::size_t node = 0; node < nodes; ++node) {
    for (std::size_t i = 0; i < d; ++i) {
      const Axis& a = lut.axes_[i];
      const std::size_t k = node / a.stride % a.points;
      // The last node is the maximum itself, not lo + (n-1) * step rounded.
      in[i] = k + 1 == a.points ? a.maximum : a.minimum + static_cast<double>(k) * a.step;
    }
    const EvalStatus st = engine.evaluate({in, d}, {lut.values_.data() + node * lut.output_count_, lut.output_count_},
                                          ws);
    if (st == EvalStatus::bad_arguments || st == EvalStatus::rejected_nan)
      return Result<LookupTable>::error("evaluating the engine at a grid node failed");
  }
  return lut;
}

EvalStatus LookupTable::evaluate(std::span<const double> in, std::span<double> out) const noexcept {
  const std::size_t d = axes_.size();
  if (in.size() != d || out.size() != output_count_) return EvalStatus::bad_arguments;
  std::size_t base = 0;
  double t[kMaxInputs] = {};
  std::size_t stride[kMaxInputs] = {};
  bool clamped = false;
  for (std::size_t i = 0; i < d; ++i) {
    const Axis& a = axes_[i];
    double x = in[i];
    if (!(x >= a.minimum && x <= a.maximum)) [[unlikely]] {
      if (std::isnan(x)) {
        std::fill(out.begin(), out.end(), kNaN);
        return EvalStatus::rejected_nan;
      }
      x = x < a.minimum ? a.minimum : a.maximum;
      clamped = true;
    }
    const double u = (x - a.minimum) * a.inverse_step;
    // The cell left of x; the last cell also takes x = maximum (t = 1).
    const auto k = std::min(static_cast<std::uint32_t>(u), a.points - 2);
    t[i] = std::clamp(u - static_cast<double>(k), 0.0, 1.0);
    base += k * a.stride;
    stride[i] = a.stride;
  }
  const std::size_t m = output_count_;
  const double* v = values_.data();
  std::fill(out.begin(), out.end(), 0.0);
  // Sum over the 2^d corners of the cell, each weighted by the product of
  // t or 1 - t per axis.
  for (std::size_t c = 0; c < (std::size_t{1} << d); ++c) {
    double w = 1.0;
    std::size_t node = base;
    for (std::size_t i = 0; i < d; ++i) {
      const bool hi = (c >> i) & 1u;
      w *= hi ? t[i] : 1.0 - t[i];
      node += hi ? stride[i] : 0;
    }
    const double* row = v + node * m;
    for (std::size_t o = 0; o < m; ++o) out[o] += w * row[o];
  }
  return clamped ? EvalStatus::clamped : EvalStatus::ok;
}

}  // namespace rapport::fuzzy
