// People the background learnt (issue: people present at start-up). The
// model learns whatever stands in view in its first seconds, and a person
// who stood there is background from then on: no foreground, so the face
// gate never searches them and FST1 could not pass them anyway. A second
// face search looks where the mask says background, and a face there whose
// person stands out in depth from what is beside them (a flat poster does
// not) and passes FST1/FST2 on a depth-only foreground is unlearnt: the
// model's depth at the person becomes the surface found beside them, so
// from the next frame they are foreground, nearer than it.
#include <algorithm>
#include <cmath>

#include "rapport/perception/detection/people_detector.hpp"

namespace rapport::perception {

namespace {

// A person whose projection is less foreground than this is one the model
// learnt (FST1 alone would need more than it).
constexpr float kLearntBelow = 0.5f;

}  // namespace

// Samples two strips beside the head (at head height the shoulders are
// below) and two beside the torso, clear of hanging arms. A person stands
// out when the samples farther than them outnumber those at their depth
// twice over: a flat poster is at the wall's depth all round. Returns the
// median depth of the farther samples, NaN when the person does not stand
// out.
float PeopleDetector::surface_behind(const PersonProjection& p, float face_z, const cv::Mat& depth) noexcept {
  const float margin = PeopleDetector::behind_margin(face_z);
  const cv::Size size = depth.size();
  struct Strip {
    float x0, x1, y0, y1;
  };
  const Ellipse& h = p.head;
  const Ellipse& t = p.torso;
  const float hw = h.half_axes.width, tw = t.half_axes.width;
  const Strip strips[2][2] = {{{h.centre.x - 2.4f * hw, h.centre.x - 1.5f * hw, h.centre.y - 0.6f * h.half_axes.height,
                                h.centre.y + 0.3f * h.half_axes.height},
                               {t.centre.x - 2.2f * tw, t.centre.x - 1.6f * tw, t.centre.y - 0.5f * t.half_axes.height,
                                t.centre.y + 0.5f * t.half_axes.height}},
                              {{h.centre.x + 1.5f * hw, h.centre.x + 2.4f * hw, h.centre.y - 0.6f * h.half_axes.height,
                                h.centre.y + 0.3f * h.half_axes.height},
                               {t.centre.x + 1.6f * tw, t.centre.x + 2.2f * tw, t.centre.y - 0.5f * t.half_axes.height,
                                t.centre.y + 0.5f * t.half_axes.height}}};
  std::size_t n_far = 0;
  int same = 0;
  for (const auto& side : strips) {
    for (const Strip& s : side) {
      const int x0 = std::max(0, static_cast<int>(std::lround(s.x0)));
      const int x1 = std::min(size.width, static_cast<int>(std::lround(s.x1)));
      const int y0 = std::max(0, static_cast<int>(std::lround(s.y0)));
      const int y1 = std::min(size.height, static_cast<int>(std::lround(s.y1)));
      // Every other pixel both ways is plenty and bounds the work at 0.5 m.
      for (int y = y0; y < y1; y += 2) {
        const float* d = depth.ptr<float>(y);
        for (int x = x0; x < x1; x += 2) {
          if (!(d[x] > 0.f) || !std::isfinite(d[x])) continue;
          if (d[x] > face_z + margin) {
            if (n_far < behind_.size()) behind_[n_far++] = d[x];
          } else if (d[x] > face_z - margin) {
            ++same;
          }
        }
      }
    }
  }
  // Nearer samples (someone in front, beside them) and unmatched ones (a
  // textureless wall) say nothing; samples at the face's own depth are what
  // a flat poster shows all round.
  constexpr std::size_t kMinSamples = 8;
  if (n_far < kMinSamples || n_far <= 2 * static_cast<std::size_t>(same)) return NAN;
  const auto mid = behind_.begin() + static_cast<std::ptrdiff_t>(n_far / 2);
  std::nth_element(behind_.begin(), mid, behind_.begin() + static_cast<std::ptrdiff_t>(n_far));
  return *mid;
}

void PeopleDetector::unlearn_background_people() noexcept {
  frame_.background_faces = 0;
  frame_.unlearnt = 0;
  if (config_.background_face_windows <= 0 || foreground_kind() != ForegroundKind::Background) return;
  const cv::Mat& depth = stereo_.depth();
  // Its own budget, or what the main search left of max_windows if that is
  // more: in the first seconds, when the mask is nearly empty, the main
  // search has little to do and the people the model learnt are found at
  // once. A frame evaluates at most max(max_windows, main + own) windows.
  const std::int64_t main = faces_.stats().windows_evaluated;
  const std::int64_t spare = config_.faces.max_windows > 0 ? config_.faces.max_windows - main : 0;
  background_faces_.set_max_windows(static_cast<int>(std::max<std::int64_t>(config_.background_face_windows, spare)));
  cv::bitwise_not(background_.foreground(), not_foreground_);
  const std::span<const FaceCandidate> found = background_faces_.detect(gray_right_, depth, not_foreground_);
  frame_.background_faces = static_cast<int>(found.size());
  const cv::Rect image(0, 0, depth.cols, depth.rows);
  for (const FaceCandidate& c : found) {
    const float z = face_depth(c.rect, depth);
    if (!std::isfinite(z)) continue;
    const cv::Point2f head = head_from_face(c.rect, z, config_.body, calib_);
    const PersonProjection p = project_person(head, z, config_.body, calib_);
    const float far_z = surface_behind(p, z, depth);
    if (!std::isfinite(far_z)) continue;
    // Depth-only foreground, inside the projection's ellipses: at the
    // person's depth, in front of the surface behind; an unmatched pixel (a
    // plain shirt) says nothing against it, and the colour model, which
    // learnt the person, cannot speak for it.
    const cv::Rect box = cv::Rect(p.bounds()) & image;
    const float near_limit = far_z - PeopleDetector::behind_margin(far_z);
    const float tol = config_.silhouette.depth_tolerance_m;
    for (int y = box.y; y < box.y + box.height; ++y)
      std::fill_n(depth_foreground_.ptr<std::uint8_t>(y) + box.x, box.width, std::uint8_t{0});
    for (const Ellipse* e : {&p.head, &p.torso}) {
      for (Span s : EllipseSpans(*e, depth.size())) {
        const float* d = depth.ptr<float>(s.y);
        std::uint8_t* m = depth_foreground_.ptr<std::uint8_t>(s.y);
        for (int x = s.x0; x < s.x1; ++x)
          m[x] = !std::isfinite(d[x]) || (std::fabs(d[x] - z) <= tol && d[x] < near_limit) ? 255 : 0;
      }
    }
    const ProjectionMeasures measures = measure_projection(p, z, depth_foreground_, depth, occlusion_, kFirstNewLabel,
                                                           stereo_.columns_seen(static_cast<double>(z)));
    if (!tests_.evaluate(measures).passed()) continue;
    // Only a person the mask mostly misses is one the model learnt. Someone
    // it sees (a face with a hole in the mask) is left to the usual path:
    // forgetting there would turn whatever stands at their depth beside them
    // (a desk, a shelf) into foreground for good.
    if (measure_projection(p, z, background_.foreground(), depth, occlusion_, kFirstNewLabel).foreground_ratio >=
        kLearntBelow)
      continue;
    background_.forget(depth_foreground_, box, far_z);
    ++frame_.unlearnt;
  }
}

// A forgotten person found again keeps the hold on their pixels that have
// no depth (BackgroundModel::renew), so a plain shirt or a face the stereo
// misses stays foreground while they stand there.
void PeopleDetector::hold_forgotten(const PersonProjection& p) noexcept {
  const cv::Rect box = cv::Rect(p.bounds()) & cv::Rect(0, 0, depth_foreground_.cols, depth_foreground_.rows);
  for (int y = box.y; y < box.y + box.height; ++y)
    std::fill_n(depth_foreground_.ptr<std::uint8_t>(y) + box.x, box.width, std::uint8_t{0});
  for (const Ellipse* e : {&p.head, &p.torso})
    for (Span s : EllipseSpans(*e, depth_foreground_.size()))
      std::fill_n(depth_foreground_.ptr<std::uint8_t>(s.y) + s.x0, s.x1 - s.x0, std::uint8_t{255});
  background_.renew(depth_foreground_, box);
}

}  // namespace rapport::perception
