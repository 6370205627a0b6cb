#include "rapport/perception/learning/pca.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "rapport/hal/opencv_error.hpp"
#include "rapport/hal/text_file.hpp"

namespace rapport::perception::learning {

void Pca::project(std::span<const float> x, std::span<double> scratch, std::span<double> out) const noexcept {
  const Eigen::Index d = mean.size();
  Eigen::Map<Eigen::VectorXd> centred(scratch.data(), d);
  centred = Eigen::Map<const Eigen::VectorXf>(x.data(), d).cast<double>() - mean;
  Eigen::Map<Eigen::VectorXd>(out.data(), basis.rows()).noalias() = basis * centred;
}

Status Pca::save(const std::string& path) const {
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::BASE64);
    if (!fs.isOpened()) return Status::error(path + ": cannot write");
    // Single precision: the crops are 8-bit, and it halves the file.
    cv::Mat m, b, e;
    cv::eigen2cv(mean, m);
    cv::eigen2cv(basis, b);
    cv::eigen2cv(eigenvalues, e);
    m.convertTo(m, CV_32F);
    b.convertTo(b, CV_32F);
    fs << "dims" << dims() << "components" << components() << "whitened" << (whitened ? 1 : 0);
    fs << "mean" << m << "basis" << b << "eigenvalues" << e;
  } catch (const cv::Exception& ex) {
    return Status::error(path + ": " + hal::opencv_error(ex));
  }
  return Status::ok();
}

Result<Pca> Pca::load(const std::string& path) {
  auto text = hal::read_text_file(path);
  if (!text) return text.status();
  return parse(text.value(), path);
}

Result<Pca> Pca::parse(const std::string& text, const std::string& path) {
  Pca p;
  try {
    cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    if (!fs.isOpened()) return Result<Pca>::error(path + ": cannot read (OpenCV FileStorage)");
    cv::Mat m, b, e;
    fs["mean"] >> m;
    fs["basis"] >> b;
    fs["eigenvalues"] >> e;
    const int dims = static_cast<int>(fs["dims"]), k = static_cast<int>(fs["components"]);
    if (m.empty() || b.empty() || (m.type() != CV_32F && m.type() != CV_64F) ||
        (b.type() != CV_32F && b.type() != CV_64F))
      return Result<Pca>::error(path + ": mean and basis must be float or double matrices");
    m.convertTo(m, CV_64F);
    b.convertTo(b, CV_64F);
    if (!e.empty()) e.convertTo(e, CV_64F);
    if (m.total() != static_cast<std::size_t>(dims) || b.rows != k || b.cols != dims || k <= 0 || k > dims)
      return Result<Pca>::error(path + ": basis is " + std::to_string(b.rows) + "x" + std::to_string(b.cols) +
                                ", mean " + std::to_string(m.total()) + "; expected " + std::to_string(k) + "x" +
                                std::to_string(dims));
    cv::cv2eigen(m.reshape(1, dims), p.mean);
    cv::cv2eigen(b, p.basis);
    if (!e.empty()) cv::cv2eigen(e.reshape(1, static_cast<int>(e.total())), p.eigenvalues);
    p.whitened = static_cast<int>(fs["whitened"]) != 0;
  } catch (const cv::Exception& ex) {
    return Result<Pca>::error(path + ": " + hal::opencv_error(ex));
  }
  if (!p.mean.allFinite() || !p.basis.allFinite()) return Result<Pca>::error(path + ": non-finite values");
  return p;
}

Result<Pca> fit_pca(const Eigen::MatrixXd& samples, int components, bool whiten) {
  const Eigen::Index n = samples.rows(), d = samples.cols();
  if (n < 2 || components <= 0 || components > d || components >= n)
    return Result<Pca>::error("pca: " + std::to_string(components) + " components from " + std::to_string(n) +
                              " samples of " + std::to_string(d) + " values");
  Pca p;
  p.mean = samples.colwise().mean().transpose();
  const Eigen::MatrixXd centred = samples.rowwise() - p.mean.transpose();
  const Eigen::MatrixXd cov = (centred.transpose() * centred) / static_cast<double>(n - 1);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);
  if (eig.info() != Eigen::Success) return Result<Pca>::error("pca: the eigen-decomposition did not converge");
  // Eigen sorts eigenvalues ascending.
  p.basis.resize(components, d);
  p.eigenvalues.resize(components);
  for (int c = 0; c < components; ++c) {
    const Eigen::Index col = d - 1 - c;
    Eigen::VectorXd v = eig.eigenvectors().col(col);
    Eigen::Index at = 0;
    v.cwiseAbs().maxCoeff(&at);
    if (v(at) < 0) v = -v;
    const double lambda = std::max(eig.eigenvalues()(col), 0.0);
    p.eigenvalues(c) = lambda;
    if (whiten) {
      if (lambda <= 1e-12) return Result<Pca>::error("pca: component " + std::to_string(c) + " has no variance");
      v /= std::sqrt(lambda);
    }
    p.basis.row(c) = v.transpose();
  }
  p.whitened = whiten;
  // Rounded as save() stores them, so that a model behaves the same before
  // and after it is written.
  p.mean = p.mean.cast<float>().cast<double>();
  p.basis = p.basis.cast<float>().cast<double>();
  return p;
}

}  // namespace rapport::perception::learning
