// The two fuzzy tests that reject false faces (thesis Sec. 3.2.1): FST1 asks
// whether the projection of a person at the face holds a visible person
// (foreground, stereo, non-occluded pixel ratios); FST2 whether its depths
// agree with the face's (Eq. 3.11).
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>

#include <opencv2/core.hpp>

#include "rapport/hal/status.hpp"
#include "rapport/perception/fuzzy/engine.hpp"
#include "rapport/perception/people/occlusion_map.hpp"
#include "rapport/perception/people/projection.hpp"

namespace rapport::perception {

// What the tests read from RP_ri(DF) / RP_di(DF) (the same pixels here).
struct ProjectionMeasures {
  std::int32_t pixels = 0;       // in-image pixels of the head and torso ellipses
  float foreground_ratio = 0.f;  // FST1 ForegroundPixels
  // FST1 StereoPixels, of the pixels in the columns the stereo can match at
  // the face's depth (measure_projection's stereo_columns): the thesis'
  // ratio over the whole projection reads a person at the image's side,
  // where the other camera does not see them, as one without stereo.
  float stereo_ratio = 0.f;
  // FST1 NonOccludedPixels: not in the occlusion map, or (labels from
  // first_depth_checked_label) in it at the face's depth or behind.
  float non_occluded_ratio = 0.f;
  float face_depth_m = NAN;  // FST2 Depth: Z(DF)
  // Eq. 3.11 and the spread, over the foreground pixels with a depth that no
  // nearer person hides and that are not farther in front of the face than
  // a body reaches: the distance image the thesis reads is
  // background-subtracted (its Fig. 3.4e), the background around a person is
  // no evidence against them, and neither is whatever stands in front, in
  // the map or not yet (FST1 weighs how much the map hides). With no such
  // pixel both are 1 m, the top of their ranges.
  float average_difference_m = 1.f;  // FST2 AverageDifference
  float depth_sd_m = 1.f;            // FST2 StandardDeviation
};

// Z(DF): the median depth of the central half of the face rectangle, or, when
// none of it matched, of the nearest matched pixel within one face size
// (the thesis: the face centre, else the closest pixel with stereo). NaN when
// nothing nearby matched.
float face_depth(const cv::Rect& face, const cv::Mat& depth) noexcept;

// Occlusion-map labels from first_depth_checked_label up hide a pixel only
// when it is in front of the face (person_tests.cpp says why); lower labels
// hide whatever they cover. stereo_columns: StereoMatcher::columns_seen at
// the face's depth.
ProjectionMeasures measure_projection(const PersonProjection& p, float face_depth_m, const cv::Mat& foreground,
                                      const cv::Mat& depth, const OcclusionMap& occlusion,
                                      std::uint8_t first_depth_checked_label = 255,
                                      cv::Range stereo_columns = cv::Range::all()) noexcept;

struct TestVerdict {
  float visible_person = 0.f;  // FST1 output
  float similar_depth = 0.f;   // FST2 output (0 when FST1 failed and FST2 was skipped)
  bool passed_fst1 = false;
  bool passed_fst2 = false;
  bool passed() const noexcept { return passed_fst1 && passed_fst2; }
};

class PersonTests {
 public:
  // fst1: inputs ForegroundPixels, StereoPixels, NonOccludedPixels, output
  // VisiblePerson; fst2: AverageDifference, StandardDeviation, Depth ->
  // SimilarDepth (config/fuzzy/FST1.fcl, FST2.fcl). A face passes a test when
  // the output exceeds its alpha (thesis: 0.6 both).
  Status init(fuzzy::Engine fst1, fuzzy::Engine fst2, float alpha1 = 0.6f, float alpha2 = 0.6f);

  // Runs FST1, then FST2 only if FST1 passed, as the thesis does. No allocation.
  TestVerdict evaluate(const ProjectionMeasures& m) noexcept;

  float alpha1() const noexcept { return alpha1_; }
  float alpha2() const noexcept { return alpha2_; }

 private:
  std::optional<fuzzy::Engine> fst1_, fst2_;  // Engine has no empty state
  fuzzy::Workspace ws1_, ws2_;
  int in1_[3] = {}, in2_[3] = {}, out1_ = 0, out2_ = 0;
  float alpha1_ = 0.6f, alpha2_ = 0.6f;
};

}  // namespace rapport::perception
