// A libsvm model (thesis Sec. 2.3.2; the libsvm library [CL11] trains it)
// evaluated without allocating. libsvm's own svm_predict allocates its
// kernel values on every call, which the per-frame path must not, so the
// daemon reads libsvm's model file itself and runs the same arithmetic on
// preallocated buffers: decision values, votes, Platt-scaled pairwise
// probabilities and their pairwise coupling (Wu, Lin & Weng 2004). The
// parity test holds every output to libsvm's within 1e-6.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "rapport/hal/status.hpp"

namespace rapport::perception::learning {

// Bounds the per-prediction scratch that lives on the stack.
inline constexpr int kMaxClasses = 16;

enum class SvmType { CSvc, NuSvc, EpsilonSvr, NuSvr };
enum class KernelType { Linear, Poly, Rbf, Sigmoid };

class SvmModel {
 public:
  // libsvm's text model format (what svm_save_model writes). `dims`: the
  // feature count the caller will pass; an index above it is an error.
  static Result<SvmModel> parse(std::string_view text, int dims, const std::string& origin);
  static Result<SvmModel> load(const std::string& path, int dims);

  bool is_classifier() const noexcept { return type_ == SvmType::CSvc || type_ == SvmType::NuSvc; }
  bool has_probability() const noexcept { return !prob_a_.empty(); }
  int classes() const noexcept { return classes_; }                 // 2 for a regression
  std::span<const int> labels() const noexcept { return labels_; }  // as trained; empty for a regression
  int support_vectors() const noexcept { return static_cast<int>(sv_.rows()); }
  int dims() const noexcept { return static_cast<int>(sv_.cols()); }

  // A classifier's k(k-1)/2 pairwise decision values, in libsvm's order
  // (0v1, 0v2, ..., 1v2, ...), and its predicted label by votes; for a
  // regression, the predicted value (dec gets one value). No allocation.
  double predict_values(std::span<const double> x, std::span<double> dec) const noexcept;
  // A classifier with probability estimates: the class probabilities in
  // labels() order, and the label of the largest (libsvm's
  // svm_predict_probability). No allocation.
  double predict_probability(std::span<const double> x, std::span<double> prob) const noexcept;

 private:
  void kernel_values(std::span<const double> x) const noexcept;

  SvmType type_ = SvmType::CSvc;
  KernelType kernel_ = KernelType::Rbf;
  double gamma_ = 0.0, coef0_ = 0.0;
  int degree_ = 3;
  int classes_ = 2;
  std::vector<int> labels_, counts_, starts_;
  std::vector<double> rho_, prob_a_, prob_b_;
  Eigen::MatrixXd sv_;     // one support vector per row
  Eigen::MatrixXd coef_;   // (classes-1) x support vectors
  Eigen::VectorXd sv_sq_;  // squared norms, for the RBF kernel
  // Scratch, sized at load: predictions are const but not reentrant.
  mutable Eigen::VectorXd kvalue_;
  mutable std::vector<double> pairwise_, q_, qp_;
  mutable std::vector<int> votes_;
};

}  // namespace rapport::perception::learning
