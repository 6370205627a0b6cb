// The per-face arithmetic of SvmModel, in libsvm's order of operations so
// that parity holds to rounding.
#include <algorithm>
#include <cmath>

#include "rapport/perception/learning/svm.hpp"

namespace rapport::perception::learning {

namespace {

// Platt's sigmoid, in the form that cannot overflow exp() on either side.
double sigmoid(double dec, double a, double b) noexcept {
  const double f = dec * a + b;
  return f >= 0 ? std::exp(-f) / (1.0 + std::exp(-f)) : 1.0 / (1.0 + std::exp(f));
}

// Pairwise coupling (Wu, Lin & Weng 2004, method 2): the class
// probabilities p that best explain the pairwise r[i][j] = P(i | i or j),
// by the fixed-point iteration libsvm uses, with its stopping rule.
void couple(int k, const double* r, double* q, double* qp, double* p) noexcept {
  const auto at = [k](int i, int j) { return static_cast<std::size_t>(i * k + j); };
  for (int t = 0; t < k; ++t) {
    p[t] = 1.0 / k;
    q[at(t, t)] = 0;
    for (int j = 0; j < t; ++j) {
      q[at(t, t)] += r[at(j, t)] * r[at(j, t)];
      q[at(t, j)] = q[at(j, t)];
    }
    for (int j = t + 1; j < k; ++j) {
      q[at(t, t)] += r[at(j, t)] * r[at(j, t)];
      q[at(t, j)] = -r[at(j, t)] * r[at(t, j)];
    }
  }
  const int max_iter = std::max(100, k);
  const double eps = 0.005 / k;
  for (int iter = 0; iter < max_iter; ++iter) {
    double pqp = 0;
    for (int t = 0; t < k; ++t) {
      qp[t] = 0;
      for (int j = 0; j < k; ++j) qp[t] += q[at(t, j)] * p[j];
      pqp += p[t] * qp[t];
    }
    double max_error = 0;
    for (int t = 0; t < k; ++t) max_error = std::max(max_error, std::fabs(qp[t] - pqp));
    if (max_error < eps) break;
    for (int t = 0; t < k; ++t) {
      const double diff = (-qp[t] + pqp) / q[at(t, t)];
      p[t] += diff;
      pqp = (pqp + diff * (diff * q[at(t, t)] + 2 * qp[t])) / (1 + diff) / (1 + diff);
      for (int j = 0; j < k; ++j) {
        qp[j] = (qp[j] + diff * q[at(t, j)]) / (1 + diff);
        p[j] /= (1 + diff);
      }
    }
  }
}

}  // namespace

void SvmModel::kernel_values(std::span<const double> x) const noexcept {
  const Eigen::Map<const Eigen::VectorXd> v(x.data(), sv_.cols());
  kvalue_.noalias() = sv_ * v;
  switch (kernel_) {
    case KernelType::Linear: break;
    case KernelType::Poly:
      for (Eigen::Index i = 0; i < kvalue_.size(); ++i) kvalue_(i) = std::pow(gamma_ * kvalue_(i) + coef0_, degree_);
      break;
    case KernelType::Rbf: {
      const double xx = v.squaredNorm();
      for (Eigen::Index i = 0; i < kvalue_.size(); ++i)
        kvalue_(i) = std::exp(-gamma_ * std::max(0.0, xx + sv_sq_(i) - 2.0 * kvalue_(i)));
      break;
    }
    case KernelType::Sigmoid:
      for (Eigen::Index i = 0; i < kvalue_.size(); ++i) kvalue_(i) = std::tanh(gamma_ * kvalue_(i) + coef0_);
      break;
  }
}

double SvmModel::predict_values(std::span<const double> x, std::span<double> dec) const noexcept {
  kernel_values(x);
  if (!is_classifier()) {
    const double y = coef_.row(0).dot(kvalue_) - rho_[0];
    if (!dec.empty()) dec[0] = y;
    return y;
  }
  std::fill(votes_.begin(), votes_.end(), 0);
  int p = 0;
  for (int i = 0; i < classes_; ++i) {
    for (int j = i + 1; j < classes_; ++j, ++p) {
      const auto si = static_cast<Eigen::Index>(starts_[static_cast<std::size_t>(i)]);
      const auto sj = static_cast<Eigen::Index>(starts_[static_cast<std::size_t>(j)]);
      const auto ci = static_cast<Eigen::Index>(counts_[static_cast<std::size_t>(i)]);
      const auto cj = static_cast<Eigen::Index>(counts_[static_cast<std::size_t>(j)]);
      // Class i's vectors carry their coefficient against j in row j-1,
      // class j's theirs against i in row i.
      double sum = 0;
      for (Eigen::Index k = 0; k < ci; ++k) sum += coef_(j - 1, si + k) * kvalue_(si + k);
      for (Eigen::Index k = 0; k < cj; ++k) sum += coef_(i, sj + k) * kvalue_(sj + k);
      sum -= rho_[static_cast<std::size_t>(p)];
      if (static_cast<std::size_t>(p) < dec.size()) dec[static_cast<std::size_t>(p)] = sum;
      ++votes_[static_cast<std::size_t>(sum > 0 ? i : j)];
    }
  }
  const auto best = std::max_element(votes_.begin(), votes_.end()) - votes_.begin();
  return labels_[static_cast<std::size_t>(best)];
}

double SvmModel::predict_probability(std::span<const double> x, std::span<double> prob) const noexcept {
  if (!is_classifier() || !has_probability()) {
    std::fill(prob.begin(), prob.end(), 0.0);
    return predict_values(x, {});
  }
  const int k = classes_;
  double dec_store[kMaxClasses * (kMaxClasses - 1) / 2];
  const std::span<double> dec(dec_store, static_cast<std::size_t>(k * (k - 1) / 2));
  predict_values(x, dec);
  constexpr double kMinProb = 1e-7;
  const auto at = [k](int i, int j) { return static_cast<std::size_t>(i * k + j); };
  int p = 0;
  for (int i = 0; i < k; ++i)
    for (int j = i + 1; j < k; ++j, ++p) {
      const double r = std::min(std::max(sigmoid(dec[static_cast<std::size_t>(p)], prob_a_[static_cast<std::size_t>(p)],
                                                 prob_b_[static_cast<std::size_t>(p)]),
                                         kMinProb),
                                1 - kMinProb);
      pairwise_[at(i, j)] = r;
      pairwise_[at(j, i)] = 1 - r;
    }
  double out[kMaxClasses];
  if (k == 2) {
    out[0] = pairwise_[at(0, 1)];
    out[1] = pairwise_[at(1, 0)];
  } else {
    couple(k, pairwise_.data(), q_.data(), qp_.data(), out);
  }
  int best = 0;
  for (int i = 0; i < k; ++i) {
    if (static_cast<std::size_t>(i) < prob.size()) prob[static_cast<std::size_t>(i)] = out[i];
    if (out[i] > out[best]) best = i;
  }
  return labels_[static_cast<std::size_t>(best)];
}

}  // namespace rapport::perception::learning
