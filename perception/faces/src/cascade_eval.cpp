// Evaluation of a compiled cascade on one window, arithmetic for arithmetic as
// OpenCV's HaarEvaluator + predictOrderedStump / predictOrdered, so that the
// same integral images give the same decisions.
#include <cmath>
#include <cstring>

#include "cascade.hpp"

namespace rapport::perception::faces {
namespace {

RectOffsets offsets(const cv::Rect& r, int stride) {
  RectOffsets o;
  o.p0 = r.y * stride + r.x;
  o.p1 = r.y * stride + r.x + r.width;
  o.p2 = (r.y + r.height) * stride + r.x;
  o.p3 = (r.y + r.height) * stride + r.x + r.width;
  return o;
}

CompiledFeature compile_feature(const HaarFeature& f, int stride) {
  CompiledFeature c;
  for (int i = 0; i < f.nrects; ++i) {
    c.r[i] = offsets(f.rect[i], stride);
    c.w[i] = f.weight[i];
  }
  return c;
}

inline int rect_sum(const RectOffsets& o, const std::int32_t* p) noexcept {
  return p[o.p0] - p[o.p1] - p[o.p2] + p[o.p3];
}

// Float, in OpenCV's order: (w0*s0 + w1*s1) + w2*s2. Two-rect features have
// w2 = 0 and a zero-area third rect, so the term adds exactly +0: the same
// value as OpenCV's skipped term, without a branch that mispredicts on every
// mix of two- and three-rect features. The sums convert to float exactly
// (< 2^24 for any window that fits a 256 px cascade).
inline float feature_value(const CompiledFeature& f, const std::int32_t* p) noexcept {
  const float v = f.w[0] * static_cast<float>(rect_sum(f.r[0], p)) + f.w[1] * static_cast<float>(rect_sum(f.r[1], p));
  return v + f.w[2] * static_cast<float>(rect_sum(f.r[2], p));
}

// Four windows side by side in GCC's generic vectors (SSE2 on any x86-64,
// NEON on arm64): lane k is the window k steps right of the first. Each lane
// does the scalar path's operations in the scalar path's order (int sums,
// exact int -> float, (w0*s0 + w1*s1) + w2*s2, * vnf, leaves added in
// double), and -ffp-contract=off keeps them unfused, so a lane's decision is
// the scalar one bit for bit.
using v4si = std::int32_t __attribute__((vector_size(16)));
using v4sf = float __attribute__((vector_size(16)));

// The four lanes' values of one integral-image entry. Step 2 reads p[0..6]
// (two overlapping loads), never past the last window's own entry.
template <int Step>
inline v4si load4(const std::int32_t* p) noexcept {
  v4si a;
  std::memcpy(&a, p, sizeof a);
  if constexpr (Step == 1) {
    return a;
  } else {
    v4si b;
    std::memcpy(&b, p + 3, sizeof b);
    return __builtin_shuffle(a, b, v4si{0, 2, 5, 7});
  }
}

template <int Step>
inline v4sf rect_sum4(const RectOffsets& o, const std::int32_t* p) noexcept {
  const v4si s = load4<Step>(p + o.p0) - load4<Step>(p + o.p1) - load4<Step>(p + o.p2) + load4<Step>(p + o.p3);
  return __builtin_convertvector(s, v4sf);
}

template <int Step>
inline v4sf feature_value4(const CompiledFeature& f, const std::int32_t* p) noexcept {
  const v4sf v = f.w[0] * rect_sum4<Step>(f.r[0], p) + f.w[1] * rect_sum4<Step>(f.r[1], p);
  return v + f.w[2] * rect_sum4<Step>(f.r[2], p);
}

}  // namespace

template <int Step>
void CompiledCascade::stumps4(const std::int32_t* sum, const float vnf[4], bool alive[4], int out[4]) const noexcept {
  const v4sf norm = {vnf[0], vnf[1], vnf[2], vnf[3]};
  const Stump* st = stumps_.data();
  const int nstages = static_cast<int>(stages_.size());
  for (int si = 0; si < nstages; ++si) {
    const Stage& stage = stages_[static_cast<std::size_t>(si)];
    double acc[4] = {0.0, 0.0, 0.0, 0.0};
    for (int i = 0; i < stage.nweak; ++i) {
      const Stump& s = st[i];
      const v4sf value = feature_value4<Step>(s.f, sum) * norm;
      const v4sf leaf = value < s.threshold ? v4sf{s.left, s.left, s.left, s.left}
                                            : v4sf{s.right, s.right, s.right, s.right};
      for (int k = 0; k < 4; ++k) acc[k] += static_cast<double>(leaf[k]);
    }
    bool any = false;
    for (int k = 0; k < 4; ++k) {
      if (alive[k] && acc[k] < static_cast<double>(stage.threshold)) {
        out[k] = -si;
        alive[k] = false;
      }
      any = any || alive[k];
    }
    if (!any) return;
    st += stage.nweak;
  }
  for (int k = 0; k < 4; ++k)
    if (alive[k]) out[k] = 1;
}

void CompiledCascade::evaluate4(const std::int32_t* sum, const std::uint32_t* sqsum, int step, const bool live[4],
                                int out[4]) const noexcept {
  float vnf[4] = {0.f, 0.f, 0.f, 0.f};
  bool alive[4];
  for (int k = 0; k < 4; ++k) {
    alive[k] = live[k] && normalise(sum + k * step, sqsum + k * step, vnf[k]);
    out[k] = kVarianceReject;
  }
  if (step == 1) {
    stumps4<1>(sum, vnf, alive, out);
  } else if (step == 2) {
    stumps4<2>(sum, vnf, alive, out);
  } else {
    for (int k = 0; k < 4; ++k)
      if (alive[k]) out[k] = evaluate_stumps(sum + k * step, vnf[k]);
  }
}

void CompiledCascade::compile(const Cascade& c, int stride) {
  window_ = c.window;
  stride_ = stride;
  // OpenCV normalises by the window shrunk by one pixel on every side.
  const cv::Rect nr(1, 1, c.window.width - 2, c.window.height - 2);
  norm_ = offsets(nr, stride);
  norm_area_ = static_cast<double>(nr.area());
  stumps_only_ = c.max_nodes_per_tree == 1;
  stages_ = c.stages;
  stumps_.clear();
  weaks_.clear();
  nodes_.clear();
  leaves_.clear();
  if (stumps_only_) {
    stumps_.reserve(c.weaks.size());
    for (const Weak& w : c.weaks) {
      const TreeNode& n = c.nodes[static_cast<std::size_t>(w.first_node)];
      Stump s;
      s.f = compile_feature(c.features[static_cast<std::size_t>(n.feature)], stride);
      s.threshold = n.threshold;
      // OpenCV's stump path takes the tree's two leaves in file order.
      s.left = c.leaves[static_cast<std::size_t>(w.first_leaf)];
      s.right = c.leaves[static_cast<std::size_t>(w.first_leaf) + 1];
      stumps_.push_back(s);
    }
    return;
  }
  weaks_ = c.weaks;
  leaves_ = c.leaves;
  nodes_.reserve(c.nodes.size());
  for (const TreeNode& n : c.nodes) {
    CompiledNode cn;
    cn.f = compile_feature(c.features[static_cast<std::size_t>(n.feature)], stride);
    cn.threshold = n.threshold;
    cn.left = n.left;
    cn.right = n.right;
    nodes_.push_back(cn);
  }
}

bool CompiledCascade::normalise(const std::int32_t* sum, const std::uint32_t* sqsum, float& vnf) const noexcept {
  const int s = rect_sum(norm_, sum);
  // Unsigned wrap-around gives exactly OpenCV's int32 squared-sum difference.
  const std::uint32_t q = sqsum[norm_.p0] - sqsum[norm_.p1] - sqsum[norm_.p2] + sqsum[norm_.p3];
  double nf = norm_area_ * static_cast<double>(q) - static_cast<double>(s) * static_cast<double>(s);
  if (!(nf > 0.)) return false;
  nf = std::sqrt(nf);
  vnf = static_cast<float>(1. / nf);
  // OpenCV rejects windows whose grey-level standard deviation is below 10:
  // area * (1 / (area * sigma)) < 0.1.
  return norm_area_ * static_cast<double>(vnf) < 1e-1;
}

int CompiledCascade::evaluate(const std::int32_t* sum, const std::uint32_t* sqsum) const noexcept {
  float vnf = 0.f;
  if (!normalise(sum, sqsum, vnf)) return kVarianceReject;
  return stumps_only_ ? evaluate_stumps(sum, vnf) : evaluate_trees(sum, vnf);
}

int CompiledCascade::evaluate_stumps(const std::int32_t* sum, float vnf) const noexcept {
  const Stump* st = stumps_.data();
  const int nstages = static_cast<int>(stages_.size());
  for (int si = 0; si < nstages; ++si) {
    const Stage& stage = stages_[static_cast<std::size_t>(si)];
    double acc = 0.0;  // double, as OpenCV: the sum of float leaves rounds differently in float
    for (int i = 0; i < stage.nweak; ++i) {
      const Stump& s = st[i];
      const float value = feature_value(s.f, sum) * vnf;
      acc += static_cast<double>(value < s.threshold ? s.left : s.right);
    }
    if (acc < static_cast<double>(stage.threshold)) return -si;
    st += stage.nweak;
  }
  return 1;
}

int CompiledCascade::evaluate_trees(const std::int32_t* sum, float vnf) const noexcept {
  const int nstages = static_cast<int>(stages_.size());
  for (int si = 0; si < nstages; ++si) {
    const Stage& stage = stages_[static_cast<std::size_t>(si)];
    double acc = 0.0;
    for (int wi = 0; wi < stage.nweak; ++wi) {
      const Weak& w = weaks_[static_cast<std::size_t>(stage.first_weak + wi)];
      const CompiledNode* root = nodes_.data() + w.first_node;
      int idx = 0;
      do {  // the loader guarantees children point forwards, so this ends
        const CompiledNode& n = root[idx];
        const float value = feature_value(n.f, sum) * vnf;
        idx = value < n.threshold ? n.left : n.right;
      } while (idx > 0);
      acc += static_cast<double>(leaves_[static_cast<std::size_t>(w.first_leaf - idx)]);
    }
    if (acc < static_cast<double>(stage.threshold)) return -si;
  }
  return 1;
}

}  // namespace rapport::perception::faces
