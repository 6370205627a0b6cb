// Principal component analysis (thesis Sec. 2.3.1): the eigenfaces the
// head-pose and smile SVMs classify in (PCA-50 and PCA-100, Sec. 4.1.1 and
// 5.1.1). Fitted offline by rapport-train; projected per face in the daemon
// without allocating.
#pragma once

#include <span>
#include <string>

#include <Eigen/Core>

#include "rapport/hal/status.hpp"

namespace rapport::perception::learning {

struct Pca {
  Eigen::VectorXd mean;   // d
  Eigen::MatrixXd basis;  // k x d, one component per row, largest variance first
  // Whitened: each row is divided by the square root of its eigenvalue, so
  // every projected feature has unit variance on the training set (an RBF
  // kernel then weighs the components alike).
  bool whitened = false;
  Eigen::VectorXd eigenvalues;  // k, of the training set's covariance

  int dims() const noexcept { return static_cast<int>(mean.size()); }
  int components() const noexcept { return static_cast<int>(basis.rows()); }

  // out = basis * (x - mean). x has dims() values, out components();
  // scratch has dims() values. No allocation.
  void project(std::span<const float> x, std::span<double> scratch, std::span<double> out) const noexcept;

  // OpenCV FileStorage (YAML, the matrices base64-encoded to keep the file small).
  Status save(const std::string& path) const;
  static Result<Pca> load(const std::string& path);
  // The same from the file's text; `origin` names it in messages.
  static Result<Pca> parse(const std::string& text, const std::string& origin);
};

// Fits `components` components to the rows of `samples` (n x d). Deterministic:
// each component's sign is fixed so that its largest-magnitude entry is positive.
Result<Pca> fit_pca(const Eigen::MatrixXd& samples, int components, bool whiten);

}  // namespace rapport::perception::learning
