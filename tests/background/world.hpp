// Synthetic-world harness for the background model: scenarios, ground-truth
// foreground, depth with holes, and scoring against cv::BackgroundSubtractorMOG2.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "rapport/drivers/camera/synthetic/scenario.hpp"
#include "rapport/perception/background/background.hpp"

namespace rapport::test {

using drivers::synthetic::Scenario;

inline constexpr double kFps = 15.0;
inline constexpr double kEnterS = 2.0;  // people start walking in after 30 frames

// The default room (furniture, posters), constant lighting, and two people
// who start walking in at kEnterS. Person 1 (a beige shirt of the wall's
// colour) walks to (-0.2, 2.5), stands still from 4.5 s to 16.5 s, then leaves
// to the right; person 2 crosses behind her at z = 4.2 m from 10 s to 22 s.
// After 23 s the room is empty again.
Scenario walk_in_scenario(double duration_s);
// The same room with other people ([[person]] tables), constant lighting.
Scenario room_with(const std::string& people_toml, const std::string& name, double duration_s);
constexpr double kStandFromS = 4.5, kStandToS = 16.5;
constexpr float kPerson1MaxDepthM = 3.2f;  // person 1's pixels, in depth
constexpr int kAwayPx = 8;

Scenario without_people(Scenario s);

// 255 where the truth depth differs from the empty room's by more than tol.
void truth_foreground(const cv::Mat& depth, const cv::Mat& empty_depth, cv::Mat& out, float tol_m = 0.05f);

// Unmatched-pixel holes in blobs: a fixed pattern (a stand-in for textureless
// surfaces, never matched, also while learning) plus one that moves every
// frame; together about `fraction` of the image.
class Holes {
 public:
  Holes(cv::Size size, double fraction, std::uint64_t seed);
  // out = depth with NaN in the holes of frame i.
  void apply(const cv::Mat& depth, std::uint64_t frame, cv::Mat& out) const;
  const cv::Mat& fixed() const noexcept { return fixed_; }

 private:
  cv::Mat fixed_;
  std::vector<cv::Mat> moving_;
};
cv::Mat blob_mask(cv::Size size, double fraction, std::uint64_t seed);

struct Score {
  std::int64_t tp = 0, fp = 0, fn = 0, tn = 0;
  double precision() const { return tp + fp ? static_cast<double>(tp) / static_cast<double>(tp + fp) : 1.0; }
  double recall() const { return tp + fn ? static_cast<double>(tp) / static_cast<double>(tp + fn) : 1.0; }
  // False foreground as a fraction of the true background.
  double false_rate() const { return fp + tn ? static_cast<double>(fp) / static_cast<double>(fp + tn) : 0.0; }
  Score& operator+=(const Score& o) {
    tp += o.tp;
    fp += o.fp;
    fn += o.fn;
    tn += o.tn;
    return *this;
  }
};
// fg: 255 = foreground (other values background); truth: nonzero = foreground.
// Only pixels where roi is nonzero count, when roi is given.
Score score(const cv::Mat& fg, const cv::Mat& truth, const cv::Mat* roi = nullptr);

// Mog2: OpenCV's defaults (history 500, automatic rate, shadows detected and
// counted as background). Mog2Slow: configured like ours: learning rate
// 1/(n+1) over the learning frames, then our adapt_rate; no shadow detection.
enum Method : int { OursTruthHoles, OursStereo, OursColour, Mog2, Mog2Slow, kMethods };
const char* method_name(int m);

struct FrameRecord {
  std::uint64_t frame = 0;
  double t = 0.0, truth_fraction = 0.0, gain = 1.0;
  bool standing = false;                         // person 1 standing still
  std::array<Score, kMethods> all{}, person1{};  // person1: truth and depth < kPerson1MaxDepthM
  // Background more than kAwayPx from any true foreground: false foreground
  // there is not the stereo window's overhang at people's edges.
  std::array<Score, kMethods> away{};
};

struct WorldRun {
  std::vector<FrameRecord> frames;  // every scored frame (after learning)
  double stereo_density = 0.0;      // mean over the run
  double learning_truth = 0.0;      // largest true-foreground fraction while learning
};

// Renders frames [0, frames) of `sc`, feeds every method every frame and
// scores each frame from learn_frames on against the truth mask.
WorldRun run_world(const Scenario& sc, int frames, const perception::BackgroundConfig& config);

// Per-frame precision / recall summaries over frames whose truth foreground
// covers at least min_fraction of the image.
struct Summary {
  int frames = 0;
  double mean_precision = 0, mean_recall = 0, min_precision = 1, min_recall = 1;
  double p10_precision = 1, p10_recall = 1;  // 10th percentiles
  Score pooled{};
};
Summary summarise(const WorldRun& run, int method, double min_fraction = 0.01, bool person1 = false,
                  double t_from = 0.0, double t_to = 1e9);
void print_summary(const char* title, const Summary& s);

}  // namespace rapport::test
