// A boosted Haar cascade as OpenCV's new-format XML describes it, and the
// compiled form the evaluator runs. Internal to rapport_faces.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "rapport/hal/status.hpp"

namespace rapport::perception::faces {

// ---- as loaded (geometry in cascade-window pixels) -------------------------

struct HaarFeature {
  int nrects = 0;
  cv::Rect rect[3];
  float weight[3] = {0.f, 0.f, 0.f};
};

// A weak classifier is a small decision tree. Node children follow OpenCV:
// > 0 is another internal node of the same tree, <= 0 is leaf -child.
struct TreeNode {
  int feature = 0;
  float threshold = 0.f;
  int left = 0, right = 0;
};

struct Stage {
  float threshold = 0.f;  // already lowered by OpenCV's 1e-5 epsilon
  int first_weak = 0, nweak = 0;
};

struct Weak {
  int first_node = 0, nnodes = 0, first_leaf = 0;
};

struct Cascade {
  std::string path;
  cv::Size window;
  std::vector<Stage> stages;
  std::vector<Weak> weaks;
  std::vector<TreeNode> nodes;
  std::vector<float> leaves;
  std::vector<HaarFeature> features;
  int max_nodes_per_tree = 0;
};

// Reads a new-format (<cascade>, stageType BOOST, featureType HAAR) file with
// cv::FileStorage. Refuses, with a reason naming the file, anything it would
// evaluate differently from OpenCV: old-format files, LBP/HOG, categorical
// splits, tilted (45 degree) features, out-of-window rects, bad indices.
Status load_cascade(const std::string& path, Cascade& out);

// ---- compiled for one integral-image row stride -----------------------------

// One rect sum as four offsets into an integral image: p0 - p1 - p2 + p3.
struct RectOffsets {
  int p0 = 0, p1 = 0, p2 = 0, p3 = 0;
};

struct CompiledFeature {
  RectOffsets r[3];
  float w[3] = {0.f, 0.f, 0.f};  // w[2] == 0: a two-rect feature
};

// Stumps carry their feature inline: the early stages touch few, hot cache
// lines, and evaluation never chases an index.
struct Stump {
  CompiledFeature f;
  float threshold = 0.f, left = 0.f, right = 0.f;
};

struct CompiledNode {
  CompiledFeature f;
  float threshold = 0.f;
  int left = 0, right = 0;
};

// Result of one window, as OpenCV's runAt: 1 = accepted by every stage,
// -k = rejected by stage k (0 = the first, which makes OpenCV skip the next
// column), kVarianceReject = too flat to be a face.
inline constexpr int kVarianceReject = -1000000;

class CompiledCascade {
 public:
  // Allocates; `stride` is the row stride, in elements, of the integral images
  // the evaluator will read.
  void compile(const Cascade& c, int stride);

  // sum / sqsum point at the integral-image entry of the window's top-left
  // corner. sqsum wraps modulo 2^32 exactly like OpenCV's CV_32S squared sum;
  // window sums stay far below 2^32, so the differences are exact.
  int evaluate(const std::int32_t* sum, const std::uint32_t* sqsum) const noexcept;

  // Four windows of one row, at sum + k * step for k = 0..3 (vectorised for
  // steps 1 and 2, OpenCV's; other steps go one window at a time),
  // those with live[k]: out[k] is what evaluate() returns for it (others:
  // unspecified). The four run through the stages together until all are
  // rejected: four lanes cost about what one window costs alone, so this
  // pays even when only one lane is left (bench_faces times the detector,
  // gated and ungated).
  // Every window read must lie inside the integral images. Only for stump
  // cascades (batches()).
  void evaluate4(const std::int32_t* sum, const std::uint32_t* sqsum, int step, const bool live[4],
                 int out[4]) const noexcept;
  bool batches() const noexcept { return stumps_only_; }

  cv::Size window() const noexcept { return window_; }
  int stride() const noexcept { return stride_; }

 private:
  bool normalise(const std::int32_t* sum, const std::uint32_t* sqsum, float& vnf) const noexcept;
  int evaluate_stumps(const std::int32_t* sum, float vnf) const noexcept;
  template <int Step>
  void stumps4(const std::int32_t* sum, const float vnf[4], bool alive[4], int out[4]) const noexcept;
  int evaluate_trees(const std::int32_t* sum, float vnf) const noexcept;

  cv::Size window_;
  int stride_ = 0;
  RectOffsets norm_;
  double norm_area_ = 0.0;
  bool stumps_only_ = true;
  std::vector<Stage> stages_;
  std::vector<Stump> stumps_;  // stumps_only_: one per weak classifier, stage order
  std::vector<Weak> weaks_;    // otherwise: trees
  std::vector<CompiledNode> nodes_;
  std::vector<float> leaves_;
};

}  // namespace rapport::perception::faces
