#include "rapport/perception/learning/svm.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "rapport/hal/text_file.hpp"

namespace rapport::perception::learning {

namespace {

// One whitespace-separated token at a time, with the line it came from.
struct Lines {
  std::string_view text;
  int line = 0;
  bool next(std::string_view& out) {
    if (text.empty()) return false;
    const std::size_t nl = text.find('\n');
    out = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view{} : text.substr(nl + 1);
    if (!out.empty() && out.back() == '\r') out.remove_suffix(1);
    ++line;
    return true;
  }
};

std::string_view token(std::string_view& s) {
  const std::size_t b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) {
    s = {};
    return {};
  }
  s.remove_prefix(b);
  const std::size_t e = std::min(s.find_first_of(" \t"), s.size());
  const std::string_view t = s.substr(0, e);
  s.remove_prefix(e);
  return t;
}

template <typename T>
bool number(std::string_view t, T& v) {
  if (t.empty()) return false;
  if (t.front() == '+') t.remove_prefix(1);
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  return r.ec == std::errc{} && r.ptr == t.data() + t.size();
}

template <typename T>
bool numbers(std::string_view rest, std::vector<T>& out, std::size_t n) {
  out.clear();
  for (std::string_view t = token(rest); !t.empty(); t = token(rest)) {
    T v{};
    if (!number(t, v)) return false;
    out.push_back(v);
  }
  return out.size() == n;
}

}  // namespace

Result<SvmModel> SvmModel::parse(std::string_view text, int dims, const std::string& origin) {
  SvmModel m;
  Lines lines{text};
  auto bad = [&](const std::string& what) {
    return Result<SvmModel>::error(origin + ":" + std::to_string(lines.line) + ": " + what);
  };
  int total_sv = -1;
  std::vector<double> rho, prob_a, prob_b;
  std::vector<int> labels, counts;
  std::string_view line;
  bool have_type = false, have_kernel = false, sv_section = false;
  while (!sv_section && lines.next(line)) {
    std::string_view rest = line;
    const std::string_view key = token(rest);
    if (key.empty()) continue;
    std::string_view value = rest;
    if (key == "SV") {
      sv_section = true;
    } else if (key == "svm_type") {
      const std::string_view v = token(value);
      if (v == "c_svc") m.type_ = SvmType::CSvc;
      else if (v == "nu_svc") m.type_ = SvmType::NuSvc;
      else if (v == "epsilon_svr") m.type_ = SvmType::EpsilonSvr;
      else if (v == "nu_svr") m.type_ = SvmType::NuSvr;
      else return bad("svm_type " + std::string(v) + " is not supported (c_svc, nu_svc, epsilon_svr, nu_svr)");
      have_type = true;
    } else if (key == "kernel_type") {
      const std::string_view v = token(value);
      if (v == "linear") m.kernel_ = KernelType::Linear;
      else if (v == "polynomial") m.kernel_ = KernelType::Poly;
      else if (v == "rbf") m.kernel_ = KernelType::Rbf;
      else if (v == "sigmoid") m.kernel_ = KernelType::Sigmoid;
      else return bad("kernel_type " + std::string(v) + " is not supported (linear, polynomial, rbf, sigmoid)");
      have_kernel = true;
    } else if (key == "degree") {
      if (!number(token(value), m.degree_)) return bad("degree: not an integer");
    } else if (key == "gamma") {
      if (!number(token(value), m.gamma_)) return bad("gamma: not a number");
    } else if (key == "coef0") {
      if (!number(token(value), m.coef0_)) return bad("coef0: not a number");
    } else if (key == "nr_class") {
      if (!number(token(value), m.classes_) || m.classes_ < 2 || m.classes_ > kMaxClasses)
        return bad("nr_class: an integer in [2, " + std::to_string(kMaxClasses) + "]");
    } else if (key == "total_sv") {
      if (!number(token(value), total_sv) || total_sv < 1 || total_sv > 1'000'000)
        return bad("total_sv: an integer in [1, 1000000]");
    } else if (key == "rho" || key == "probA" || key == "probB") {
      std::vector<double>& v = key == "rho" ? rho : key == "probA" ? prob_a : prob_b;
      const bool svr = m.type_ == SvmType::EpsilonSvr || m.type_ == SvmType::NuSvr;
      const std::size_t want = key == "rho" || !svr ? static_cast<std::size_t>(m.classes_ * (m.classes_ - 1) / 2) : 1;
      if (!numbers(value, v, want)) return bad(std::string(key) + ": " + std::to_string(want) + " numbers expected");
    } else if (key == "label") {
      if (!numbers(value, labels, static_cast<std::size_t>(m.classes_)))
        return bad("label: " + std::to_string(m.classes_) + " integers expected");
    } else if (key == "nr_sv") {
      if (!numbers(value, counts, static_cast<std::size_t>(m.classes_)))
        return bad("nr_sv: " + std::to_string(m.classes_) + " integers expected");
    } else {
      return bad("unknown key '" + std::string(key) + "'");
    }
  }
  if (!sv_section) return bad("no SV section");
  if (!have_type || !have_kernel || total_sv < 0 || rho.empty())
    return bad("svm_type, kernel_type, total_sv and rho are required");
  const bool classifier = m.is_classifier();
  if (classifier) {
    if (labels.empty() || counts.empty()) return bad("a classifier needs label and nr_sv");
    int sum = 0;
    for (int c : counts) {
      if (c < 0) return bad("nr_sv: negative");
      sum += c;
    }
    if (sum != total_sv)
      return bad("nr_sv adds up to " + std::to_string(sum) + ", total_sv is " + std::to_string(total_sv));
  }
  if (prob_a.size() != prob_b.size() && classifier) return bad("probA without probB");
  if (!classifier && m.classes_ != 2) return bad("a regression has nr_class 2");
  const int ncoef = classifier ? m.classes_ - 1 : 1;
  m.sv_ = Eigen::MatrixXd::Zero(total_sv, dims);
  m.coef_.resize(ncoef, total_sv);
  for (int i = 0; i < total_sv; ++i) {
    if (!lines.next(line))
      return bad("the file ends after " + std::to_string(i) + " of " + std::to_string(total_sv) + " support vectors");
    std::string_view rest = line;
    for (int c = 0; c < ncoef; ++c)
      if (!number(token(rest), m.coef_(c, i))) return bad("support vector " + std::to_string(i) + ": bad coefficient");
    int last = 0;
    for (std::string_view t = token(rest); !t.empty(); t = token(rest)) {
      const std::size_t colon = t.find(':');
      int index = 0;
      double v = 0.0;
      if (colon == std::string_view::npos || !number(t.substr(0, colon), index) || !number(t.substr(colon + 1), v))
        return bad("support vector " + std::to_string(i) + ": '" + std::string(t) + "' is not index:value");
      if (index <= last) return bad("support vector " + std::to_string(i) + ": indices must ascend from 1");
      if (index > dims)
        return bad("support vector " + std::to_string(i) + ": index " + std::to_string(index) + " beyond the " +
                   std::to_string(dims) + " features");
      m.sv_(i, index - 1) = v;
      last = index;
    }
  }
  if (!m.sv_.allFinite() || !m.coef_.allFinite()) return bad("non-finite support vectors or coefficients");
  m.rho_ = std::move(rho);
  m.prob_a_ = std::move(prob_a);
  m.prob_b_ = std::move(prob_b);
  m.labels_ = std::move(labels);
  m.counts_ = std::move(counts);
  m.starts_.assign(m.counts_.size(), 0);
  for (std::size_t c = 1; c < m.counts_.size(); ++c) m.starts_[c] = m.starts_[c - 1] + m.counts_[c - 1];
  m.sv_sq_ = m.sv_.rowwise().squaredNorm();
  m.kvalue_.resize(total_sv);
  const auto k = static_cast<std::size_t>(m.classes_);
  m.pairwise_.assign(k * k, 0.0);
  m.q_.assign(k * k, 0.0);
  m.qp_.assign(k, 0.0);
  m.votes_.assign(k, 0);
  return m;
}

Result<SvmModel> SvmModel::load(const std::string& path, int dims) {
  auto text = hal::read_text_file(path);
  if (!text) return text.status();
  return parse(text.value(), dims, path);
}

}  // namespace rapport::perception::learning
