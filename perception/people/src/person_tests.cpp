#include "rapport/perception/people/person_tests.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "rapport/hal/calibration.hpp"

namespace rapport::perception {

namespace {

// Median of up to kMaxSamples depths; bigger regions are subsampled on a grid.
constexpr int kMaxSamples = 512;

}  // namespace

float face_depth(const cv::Rect& face, const cv::Mat& depth) noexcept {
  if (depth.type() != CV_32FC1 || face.width <= 0 || face.height <= 0) return NAN;
  const cv::Rect img(0, 0, depth.cols, depth.rows);
  const cv::Rect core = cv::Rect(face.x + face.width / 4, face.y + face.height / 4, std::max(1, face.width / 2),
                                 std::max(1, face.height / 2)) &
                        img;
  std::array<float, kMaxSamples> v;
  int n = 0;
  if (!core.empty()) {
    const int step = std::max(1,
                              static_cast<int>(std::ceil(std::sqrt(static_cast<double>(core.area()) / kMaxSamples))));
    for (int y = core.y; y < core.y + core.height; y += step) {
      const float* row = depth.ptr<float>(y);
      for (int x = core.x; x < core.x + core.width && n < kMaxSamples; x += step)
        if (std::isfinite(row[x]) && row[x] > 0.f) v[static_cast<std::size_t>(n++)] = row[x];
    }
  }
  if (n > 0) {
    auto mid = v.begin() + n / 2;
    std::nth_element(v.begin(), mid, v.begin() + n);
    return *mid;
  }
  // Rings of growing radius around the centre, up to one face size.
  const int cx = face.x + face.width / 2, cy = face.y + face.height / 2;
  const int rmax = std::max(face.width, face.height);
  for (int r = 1; r <= rmax; ++r) {
    float best = NAN;
    for (int dy = -r; dy <= r; ++dy) {
      const int y = cy + dy;
      if (y < 0 || y >= depth.rows) continue;
      const float* row = depth.ptr<float>(y);
      const int step = (dy == -r || dy == r) ? 1 : 2 * r;  // the ring only
      for (int dx = -r; dx <= r; dx += step) {
        const int x = cx + dx;
        if (x < 0 || x >= depth.cols || !std::isfinite(row[x])) continue;
        if (!(best <= row[x])) best = row[x];  // the nearest surface on the ring
      }
    }
    if (std::isfinite(best)) return best;
  }
  return NAN;
}

ProjectionMeasures measure_projection(const PersonProjection& p, float face_depth_m, const cv::Mat& foreground,
                                      const cv::Mat& depth, const OcclusionMap& occlusion,
                                      std::uint8_t first_depth_checked_label, cv::Range stereo_columns) noexcept {
  ProjectionMeasures m;
  m.face_depth_m = face_depth_m;
  const cv::Mat& labels = occlusion.labels();
  if (foreground.type() != CV_8UC1 || depth.type() != CV_32FC1 || foreground.size() != depth.size() ||
      labels.size() != depth.size())
    return m;
  std::int64_t total = 0, fg = 0, stereo = 0, seen = 0, free = 0, n = 0;
  double sum = 0.0, sum2 = 0.0;
  const double z0 = std::isfinite(face_depth_m) ? static_cast<double>(face_depth_m) : 0.0;
  // A pixel a just-accepted nearer person's silhouette took hides this one
  // only if it is in front of the face: one at the face's depth or behind it
  // is this person's own body, which that silhouette (whose depth tolerance
  // grows as Z^2, to most of a metre at 4-5 m) took in. The margin is a body's
  // front-to-back plus one stereo error.
  // The trackers' silhouettes hide whatever they cover: a track is followed
  // over time, and a face under it is most likely the tracked person's own
  // (rapport-eval track: the depth rule for them too started new tracks on
  // people a track had briefly lost, and switched identities).
  const float in_front = std::isfinite(face_depth_m) ? face_depth_m - (0.2f + hal::stereo_error_m(face_depth_m)) : -1.f;
  // A body reaches about 0.6 m in front of its face (an extended arm); a
  // pixel nearer than that by two stereo errors is something in front that
  // the map does not hold (a person not accepted yet, an object), and no
  // evidence on this person's depth either way.
  const float reach = std::isfinite(face_depth_m) ? face_depth_m - (0.6f + 2.f * hal::stereo_error_m(face_depth_m))
                                                  : -1.f;
  for (const Ellipse* e : {&p.head, &p.torso}) {
    for (Span s : EllipseSpans(*e, depth.size())) {
      const std::uint8_t* f = foreground.ptr<std::uint8_t>(s.y);
      const std::uint8_t* l = labels.ptr<std::uint8_t>(s.y);
      const float* d = depth.ptr<float>(s.y);
      total += s.x1 - s.x0;
      seen += std::max(0, std::min(s.x1, stereo_columns.end) - std::max(s.x0, stereo_columns.start));
      for (int x = s.x0; x < s.x1; ++x) {
        const bool has_depth = std::isfinite(d[x]);
        const bool hidden = l[x] != 0 && (l[x] < first_depth_checked_label || !(has_depth && d[x] >= in_front));
        fg += f[x] != 0;
        stereo += has_depth && x >= stereo_columns.start && x < stereo_columns.end;
        free += !hidden;
        if (has_depth && f[x] != 0 && !hidden && d[x] >= reach) {
          // Relative to the face depth, so the sums stay well conditioned.
          const double dz = static_cast<double>(d[x]) - z0;
          sum += dz;
          sum2 += dz * dz;
          ++n;
        }
      }
    }
  }
  m.pixels = static_cast<std::int32_t>(total);
  if (total == 0) return m;
  const auto t = static_cast<float>(total);
  m.foreground_ratio = static_cast<float>(fg) / t;
  m.stereo_ratio = seen > 0 ? static_cast<float>(stereo) / static_cast<float>(seen) : 0.f;
  m.non_occluded_ratio = static_cast<float>(free) / t;
  if (n > 0 && std::isfinite(face_depth_m)) {
    const double mean = sum / static_cast<double>(n);
    m.average_difference_m = static_cast<float>(std::fabs(mean));
    m.depth_sd_m = static_cast<float>(std::sqrt(std::max(0.0, sum2 / static_cast<double>(n) - mean * mean)));
  }
  return m;
}

Status PersonTests::init(fuzzy::Engine fst1, fuzzy::Engine fst2, float alpha1, float alpha2) {
  if (!(alpha1 > 0.f && alpha1 < 1.f) || !(alpha2 > 0.f && alpha2 < 1.f))
    return Status::error("FST alphas must lie in (0, 1)");
  const char* names1[] = {"ForegroundPixels", "StereoPixels", "NonOccludedPixels"};
  const char* names2[] = {"AverageDifference", "StandardDeviation", "Depth"};
  for (int i = 0; i < 3; ++i) {
    in1_[i] = fst1.input_index(names1[i]);
    in2_[i] = fst2.input_index(names2[i]);
    if (in1_[i] < 0) return Status::error(fst1.name() + ": no input variable " + names1[i]);
    if (in2_[i] < 0) return Status::error(fst2.name() + ": no input variable " + names2[i]);
  }
  if (fst1.inputs().size() != 3 || fst2.inputs().size() != 3)
    return Status::error("FST1 and FST2 take exactly three inputs");
  if (fst1.outputs().size() > 4 || fst2.outputs().size() > 4)
    return Status::error("FST1 and FST2 have at most four outputs");
  out1_ = fst1.output_index("VisiblePerson");
  out2_ = fst2.output_index("SimilarDepth");
  if (out1_ < 0) return Status::error(fst1.name() + ": no output variable VisiblePerson");
  if (out2_ < 0) return Status::error(fst2.name() + ": no output variable SimilarDepth");
  ws1_ = fst1.make_workspace();
  ws2_ = fst2.make_workspace();
  fst1_.emplace(std::move(fst1));
  fst2_.emplace(std::move(fst2));
  alpha1_ = alpha1;
  alpha2_ = alpha2;
  return Status::ok();
}

TestVerdict PersonTests::evaluate(const ProjectionMeasures& m) noexcept {
  TestVerdict v;
  if (!fst1_ || m.pixels == 0) return v;
  std::array<double, 3> in{};
  std::array<double, 4> out{};  // the FST files have one output; room for a few
  in[static_cast<std::size_t>(in1_[0])] = static_cast<double>(m.foreground_ratio);
  in[static_cast<std::size_t>(in1_[1])] = static_cast<double>(m.stereo_ratio);
  in[static_cast<std::size_t>(in1_[2])] = static_cast<double>(m.non_occluded_ratio);
  const std::size_t n1 = std::min(out.size(), fst1_->outputs().size());
  const std::size_t n2 = std::min(out.size(), fst2_->outputs().size());
  if (fst1_->evaluate(in, std::span(out.data(), n1), ws1_) > fuzzy::EvalStatus::clamped) return v;
  v.visible_person = static_cast<float>(out[static_cast<std::size_t>(out1_)]);
  v.passed_fst1 = v.visible_person > alpha1_;
  if (!v.passed_fst1 || !std::isfinite(m.face_depth_m)) return v;
  in[static_cast<std::size_t>(in2_[0])] = static_cast<double>(m.average_difference_m);
  in[static_cast<std::size_t>(in2_[1])] = static_cast<double>(m.depth_sd_m);
  in[static_cast<std::size_t>(in2_[2])] = static_cast<double>(m.face_depth_m);
  if (fst2_->evaluate(in, std::span(out.data(), n2), ws2_) > fuzzy::EvalStatus::clamped) return v;
  v.similar_depth = static_cast<float>(out[static_cast<std::size_t>(out2_)]);
  v.passed_fst2 = v.similar_depth > alpha2_;
  return v;
}

}  // namespace rapport::perception
