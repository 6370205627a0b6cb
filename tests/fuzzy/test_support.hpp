// Shared by the fuzzy tests and bench_fuzzy: which FCL files to exercise and
// which input vectors to feed them.
#pragma once

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "rapport/perception/fuzzy/engine.hpp"

namespace rapport::fuzzy::testing {

// The thesis rule bases (config/fuzzy) and our fixtures, sorted.
inline std::vector<std::filesystem::path> fcl_files() {
  std::vector<std::filesystem::path> files;
  for (const char* dir : {RAPPORT_SOURCE_DIR "/config/fuzzy", RAPPORT_SOURCE_DIR "/tests/fuzzy/data"}) {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec))
      if (e.path().extension() == ".fcl") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline std::pair<double, double> input_span(const InputVariable& v) {
  if (std::isfinite(v.minimum) && std::isfinite(v.maximum)) return {v.minimum, v.maximum};
  double lo = kInf, hi = -kInf;
  for (const Term& t : v.terms)
    for (double x : t.characteristic_points()) lo = std::min(lo, x), hi = std::max(hi, x);
  if (!(lo < hi)) lo = -1.0, hi = 1.0;
  const double pad = 0.1 * (hi - lo);
  return {lo - pad, hi + pad};
}

// `n` uniform random vectors inside the input ranges, then for every input
// each term's peak and corner points (and the range ends) with the other
// inputs random.
inline std::vector<std::vector<double>> input_vectors(const Engine& e, std::size_t n, unsigned seed = 42) {
  std::mt19937_64 rng(seed);
  std::vector<std::vector<double>> vs;
  auto random_vector = [&] {
    std::vector<double> v;
    for (const InputVariable& in : e.inputs()) {
      const auto [lo, hi] = input_span(in);
      v.push_back(std::uniform_real_distribution<double>(lo, hi)(rng));
    }
    return v;
  };
  for (std::size_t k = 0; k < n; ++k) vs.push_back(random_vector());
  for (std::size_t i = 0; i < e.inputs().size(); ++i) {
    const InputVariable& in = e.inputs()[i];
    std::vector<double> points;
    const auto [lo, hi] = input_span(in);
    points.push_back(lo), points.push_back(hi);
    for (const Term& t : in.terms)
      for (double x : t.characteristic_points())
        if (x >= lo && x <= hi) points.push_back(x);
    for (double x : points)
      for (int rep = 0; rep < 4; ++rep) {
        std::vector<double> v = random_vector();
        v[i] = x;
        vs.push_back(v);
      }
  }
  // All inputs at corner points together.
  for (int rep = 0; rep < 200; ++rep) {
    std::vector<double> v;
    for (const InputVariable& in : e.inputs()) {
      std::vector<double> pts;
      for (const Term& t : in.terms)
        for (double x : t.characteristic_points()) pts.push_back(x);
      const auto [lo, hi] = input_span(in);
      pts.push_back(lo), pts.push_back(hi);
      v.push_back(std::clamp(pts[std::uniform_int_distribution<std::size_t>(0, pts.size() - 1)(rng)], lo, hi));
    }
    vs.push_back(v);
  }
  return vs;
}

}  // namespace rapport::fuzzy::testing
