#include "rapport/perception/head_motion/head_motion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "rapport/perception/fuzzy/fcl.hpp"

namespace rapport::perception::head_motion {

namespace {

// The grey samples behind the gradient: one pixel more on every side for
// the Sobel kernel.
constexpr int kGreyW = kGradW + 2, kGreyH = kGradH + 2;

// The track's face this frame follows its depth; smoothed, so that a noisy
// depth does not read as the face growing and shrinking between crops.
constexpr float kFaceSizeSmoothing = 0.5f;

float bilinear(const cv::Mat& g, float x, float y) noexcept {
  x = std::clamp(x, 0.f, static_cast<float>(g.cols - 1));
  y = std::clamp(y, 0.f, static_cast<float>(g.rows - 1));
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, g.cols - 1), y1 = std::min(y0 + 1, g.rows - 1);
  const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
  const std::uint8_t* r0 = g.ptr<std::uint8_t>(y0);
  const std::uint8_t* r1 = g.ptr<std::uint8_t>(y1);
  const float top = static_cast<float>(r0[x0]) + fx * static_cast<float>(r0[x1] - r0[x0]);
  const float bottom = static_cast<float>(r1[x0]) + fx * static_cast<float>(r1[x1] - r1[x0]);
  return top + fy * (bottom - top);
}

// Eq. 4.3 for `prev` shifted by (dx, dy): cur(x, y) against prev(x + dx, y + dy).
float sad(const GradientImage& prev, const GradientImage& cur, int dx, int dy) noexcept {
  float s = 0;
  for (int y = 0; y < kCropH; ++y) {
    const float* c = cur.data() + (y + kMaxShift) * kGradW + kMaxShift;
    const float* p = prev.data() + (y + kMaxShift + dy) * kGradW + kMaxShift + dx;
    for (int x = 0; x < kCropW; ++x) s += std::fabs(c[x] - p[x]);
  }
  return s;
}

Direction opposite(Direction d) noexcept {
  switch (d) {
    case Direction::Up: return Direction::Down;
    case Direction::Down: return Direction::Up;
    case Direction::Left: return Direction::Right;
    case Direction::Right: return Direction::Left;
    case Direction::Still: break;
  }
  return Direction::Still;
}

}  // namespace

bool gradient_crop(const cv::Mat& gray, const cv::Rect2f& face, GradientImage& out) noexcept {
  if (gray.empty() || gray.type() != CV_8UC1 || !(face.width > 0.f) || !(face.height > 0.f)) return false;
  const cv::Rect2f inside = face & cv::Rect2f(0.f, 0.f, static_cast<float>(gray.cols), static_cast<float>(gray.rows));
  if (inside.area() < 0.7f * face.area()) return false;
  std::array<float, static_cast<std::size_t>(kGreyW * kGreyH)> grey;
  const float sx = face.width / static_cast<float>(kCropW), sy = face.height / static_cast<float>(kCropH);
  // Samples per grid pixel and axis: about one per image pixel, at most 4.
  const int nx = std::clamp(static_cast<int>(std::lround(sx)), 1, 4);
  const int ny = std::clamp(static_cast<int>(std::lround(sy)), 1, 4);
  const float inv = 1.f / static_cast<float>(nx * ny);
  for (int j = 0; j < kGreyH; ++j) {
    // Grid row j covers face rows [(j - kMaxShift - 1) sy, + sy); pixel centres are at +0.5.
    const float v0 = face.y + static_cast<float>(j - kMaxShift - 1) * sy - 0.5f;
    for (int i = 0; i < kGreyW; ++i) {
      const float u0 = face.x + static_cast<float>(i - kMaxShift - 1) * sx - 0.5f;
      float sum = 0.f;
      for (int b = 0; b < ny; ++b)
        for (int a = 0; a < nx; ++a)
          sum += bilinear(gray, u0 + (static_cast<float>(a) + 0.5f) * sx / static_cast<float>(nx),
                          v0 + (static_cast<float>(b) + 0.5f) * sy / static_cast<float>(ny));
      grey[static_cast<std::size_t>(j * kGreyW + i)] = sum * inv;
    }
  }
  for (int y = 0; y < kGradH; ++y) {
    const float* a = grey.data() + y * kGreyW;
    const float* b = a + kGreyW;
    const float* c = b + kGreyW;
    float* o = out.data() + y * kGradW;
    for (int x = 0; x < kGradW; ++x) {
      const float gx = (a[x + 2] - a[x]) + 2.f * (b[x + 2] - b[x]) + (c[x + 2] - c[x]);
      const float gy = (c[x] - a[x]) + 2.f * (c[x + 1] - a[x + 1]) + (c[x + 2] - a[x + 2]);
      o[x] = std::fabs(gx) + std::fabs(gy);
    }
  }
  // Edges are a grid pixel wide: a face that moved by half a pixel already
  // matches no shift. A [1 2 1] blur each way widens the SAD's valley so a
  // fractional motion still favours the nearer shift (measured on the
  // synthetic nods: the unshifted SAD often won by a few percent without it).
  GradientImage tmp;
  for (int y = 0; y < kGradH; ++y)
    for (int x = 0; x < kGradW; ++x) {
      const float* r = out.data() + y * kGradW;
      tmp[static_cast<std::size_t>(y * kGradW + x)] = 0.25f * (r[std::max(x - 1, 0)] + 2.f * r[x] +
                                                               r[std::min(x + 1, kGradW - 1)]);
    }
  float mean = 0.f;
  for (int y = 0; y < kGradH; ++y)
    for (int x = 0; x < kGradW; ++x) {
      const auto at = [&](int yy) { return tmp[static_cast<std::size_t>(std::clamp(yy, 0, kGradH - 1) * kGradW + x)]; };
      const float v = 0.25f * (at(y - 1) + 2.f * at(y) + at(y + 1));
      out[static_cast<std::size_t>(y * kGradW + x)] = v;
      if (y >= kMaxShift && y < kMaxShift + kCropH && x >= kMaxShift && x < kMaxShift + kCropW) mean += v;
    }
  // Each crop to a mean gradient of 1 over the face: a face that the light
  // (or its turn under it) makes brighter is not a different face.
  mean /= static_cast<float>(kCropW * kCropH);
  if (mean > 1e-3f)
    for (float& v : out) v /= mean;
  return true;
}

Comparison compare(const GradientImage& prev, const GradientImage& cur) noexcept {
  Comparison r;
  float mean = 0;
  for (int y = 0; y < kCropH; ++y)
    for (int x = 0; x < kCropW; ++x) mean += cur[static_cast<std::size_t>((y + kMaxShift) * kGradW + x + kMaxShift)];
  constexpr float kPixels = static_cast<float>(kCropW * kCropH);
  mean /= kPixels;
  if (!(mean > 1e-3f)) return r;  // a flat crop: nothing moves in it
  const float norm = 1.f / (kPixels * mean);
  r.sad_still = sad(prev, cur, 0, 0) * norm;
  int best_dy = 0, best_dx = 0;
  r.sad_vertical = r.sad_horizontal = INFINITY;
  for (int d = 1; d <= kMaxShift; ++d)
    for (const int sgn : {-1, 1}) {
      const float v = sad(prev, cur, 0, sgn * d) * norm;
      if (v < r.sad_vertical) {
        r.sad_vertical = v;
        best_dy = sgn * d;
      }
      const float h = sad(prev, cur, sgn * d, 0) * norm;
      if (h < r.sad_horizontal) {
        r.sad_horizontal = h;
        best_dx = sgn * d;
      }
    }
  const float best = std::min(r.sad_vertical, r.sad_horizontal);
  if (best > (1.f - kClearWin) * r.sad_still) return r;
  // cur(x, y) = prev(x, y + d): what was d rows lower is here now, the face
  // moved up.
  if (r.sad_vertical < (1.f - kClearWin) * r.sad_horizontal) {
    r.direction = best_dy > 0 ? Direction::Up : Direction::Down;
    r.shift = std::abs(best_dy);
  } else if (r.sad_horizontal < (1.f - kClearWin) * r.sad_vertical) {
    r.direction = best_dx > 0 ? Direction::Left : Direction::Right;
    r.shift = std::abs(best_dx);
  }
  return r;
}

std::optional<cv::Point2f> silhouette_anchor(const cues::CueFrame& frame, cv::Point2f guess, float face_depth_m,
                                             std::uint8_t self, const BodyModel& body,
                                             const hal::StereoCalibration& calib) noexcept {
  if (!frame.depth || !frame.foreground || frame.depth->empty() || !(face_depth_m > 0.f)) return std::nullopt;
  const cv::Mat& depth = *frame.depth;
  const cv::Mat& fg = *frame.foreground;
  const cv::Mat* labels = frame.occlusion ? &frame.occlusion->labels() : nullptr;
  const float zc = head_centre_depth(face_depth_m, body);
  const float w = static_cast<float>(calib.fx) * body.head_width_m / zc;
  const float h = static_cast<float>(calib.fy) * body.head_height_m / zc;
  // Columns: the head (one width) and some slack for the guess, but not the
  // raised arms beside it (from about 1.2 head widths out).
  const int x0 = std::max(0, static_cast<int>(std::floor(guess.x - 0.85f * w)));
  const int x1 = std::min(depth.cols - 1, static_cast<int>(std::ceil(guess.x + 0.85f * w)));
  const int y0 = std::max(0, static_cast<int>(std::floor(guess.y - 1.2f * h)));
  const int y1 = std::min(depth.rows - 1, static_cast<int>(std::ceil(guess.y + 0.4f * h)));
  if (x1 <= x0 || y1 <= y0 + 2) return std::nullopt;
  const float z_ref = face_depth_m + 0.05f;
  constexpr float kMaxDz = 0.3f;
  const auto person = [&](int x, int y) {
    if (!fg.ptr<std::uint8_t>(y)[x]) return false;
    const float d = depth.ptr<float>(y)[x];
    if (std::isfinite(d) && std::fabs(d - z_ref) > kMaxDz) return false;
    if (!labels) return true;
    const std::uint8_t l = labels->ptr<std::uint8_t>(y)[x];
    return l == 0 || l == self;
  };
  const auto row = [&](int y, float& sum_x) {
    int n = 0;
    for (int x = x0; x <= x1; ++x)
      if (person(x, y)) {
        ++n;
        sum_x += static_cast<float>(x);
      }
    return n;
  };
  // The crown: the first row, and the next, at least half a head wide;
  // sub-pixel where the count crosses that between it and the row above.
  const float need = 0.5f * w;
  float unused = 0.f;
  int above = row(y0, unused);
  float crown = -1.f;
  if (static_cast<float>(above) >= need) {
    // The head starts above the search: above the image (a near person, a
    // low camera), or the guess is far too low. The image's top edge is no
    // crown; the columns still centre the head, the row is left unknown (NaN).
    if (y0 > 0) return std::nullopt;
    float sum_x = 0.f;
    int n = 0;
    const int r1 = std::min(y1, static_cast<int>(guess.y + 0.3f * h));
    for (int y = 0; y <= r1; ++y) n += row(y, sum_x);
    if (static_cast<float>(n) < 0.35f * w * static_cast<float>(r1 + 1)) return std::nullopt;
    const float x = sum_x / static_cast<float>(n);
    if (std::fabs(x - guess.x) > 0.5f * w) return std::nullopt;
    return cv::Point2f(x, std::numeric_limits<float>::quiet_NaN());
  }
  for (int y = y0 + 1; y < y1; ++y) {
    const int n = row(y, unused);
    if (static_cast<float>(n) >= need) {
      float dummy = 0.f;
      if (static_cast<float>(row(y + 1, dummy)) < need) {
        above = n;
        continue;
      }
      crown = static_cast<float>(y) - 1.f + (need - static_cast<float>(above)) / static_cast<float>(n - above);
      break;
    }
    above = n;
  }
  if (crown < 0.f) return std::nullopt;
  // The head's rows down to just above the chin, before the shoulders.
  float sum_x = 0.f;
  int n = 0;
  const int r0 = static_cast<int>(std::ceil(crown));
  const int r1 = std::min(y1, static_cast<int>(crown + 0.8f * h));
  for (int y = r0; y <= r1; ++y) n += row(y, sum_x);
  const float expected = 0.7f * w * static_cast<float>(r1 - r0 + 1);
  if (static_cast<float>(n) < 0.5f * expected) return std::nullopt;
  const cv::Point2f head(sum_x / static_cast<float>(n), crown + 0.5f * h);
  // Far from the tracker's head is someone else's outline, or a torso.
  if (std::fabs(head.x - guess.x) > 0.5f * w || std::fabs(head.y - guess.y) > 0.5f * h) return std::nullopt;
  return head;
}

double hm_curr(Direction d) noexcept {
  switch (d) {
    case Direction::Up:
    case Direction::Down: return 1.0;
    case Direction::Left:
    case Direction::Right: return 0.0;
    case Direction::Still: break;
  }
  return 0.5;
}

Status HeadMotionCue::init(const cues::CueSetup& setup) {
  setup_ = setup;
  auto e = fuzzy::load_rule_base(setup.fuzzy_dir, kRuleBase);
  if (!e) return Status::error(e.message());
  engine_.emplace(std::move(e.value()));
  const std::string origin = fuzzy::rule_base_origin(setup.fuzzy_dir, kRuleBase);
  if (engine_->inputs().size() != 1) return Status::error(origin + ": expected the one input variable HeadMotion");
  input_ = engine_->input_index("HeadMotion");
  if (input_ < 0) return Status::error(origin + ": no input variable HeadMotion");
  constexpr std::array<std::string_view, 3> kOutputs = {"ShakingDegree", "StillDegree", "NoddingDegree"};
  for (std::size_t k = 0; k < kOutputs.size(); ++k) {
    output_[k] = engine_->output_index(kOutputs[k]);
    if (output_[k] < 0) return Status::error(origin + ": no output variable " + std::string(kOutputs[k]));
  }
  if (engine_->outputs().size() > 8) return Status::error(origin + ": more than 8 output variables");
  ws_ = engine_->make_workspace();
  for (int s = 0; s < hal::kMaxPeople; ++s) start(s);
  return Status::ok();
}

void HeadMotionCue::start(int slot) noexcept {
  State& s = state_[static_cast<std::size_t>(slot)];
  s.have_prev = false;
  s.analysed = false;
  s.last_direction = Direction::Still;
  s.hm = 0;
  s.face_px = 0;
  s.degree = {};
  s.label = hal::HeadGesture::Still;
  s.steady_frames = 0;
  s.missed = 0;
  s.since.fill(kReversalFrames + 1);
}

cv::Rect2f HeadMotionCue::crop_rect(cv::Point2f head, float face_px) const noexcept {
  const BodyModel& b = setup_.body;
  const float below = face_px * b.face_below_head_m / b.face_width_m;
  const float w = kCentreWidth * face_px, h = kCentreHeight * face_px * b.face_height_m / b.face_width_m;
  const cv::Point2f c = head + cv::Point2f(0.f, below);
  return {c.x - 0.5f * w, c.y - 0.5f * h, w, h};
}

void HeadMotionCue::update(State& s, double hm_curr) noexcept {
  const double alpha = setup_.smoothing.head_motion_alpha;
  const bool was_analysed = s.analysed;
  s.hm = s.analysed ? alpha * s.hm + (1.0 - alpha) * hm_curr : hm_curr;  // Eq. 4.5
  s.analysed = true;
  std::array<double, 8> out{};
  const double in = s.hm;
  const auto st = engine_->evaluate(std::span<const double>(&in, 1),
                                    std::span<double>(out.data(), engine_->outputs().size()), ws_);
  const bool ok = st == fuzzy::EvalStatus::ok || st == fuzzy::EvalStatus::clamped;
  for (std::size_t k = 0; k < 3; ++k) s.degree[k] = ok ? out[static_cast<std::size_t>(output_[k])] : 0.0;
  if (!was_analysed) s.label = hal::HeadGesture::Still;
  // The largest degree, once it beats the published label's by the margin.
  std::size_t best = 1;
  for (const std::size_t k : {std::size_t{2}, std::size_t{0}})
    if (s.degree[k] > s.degree[best]) best = k;
  const auto held = static_cast<std::size_t>(s.label);
  if (s.degree[best] > s.degree[held] + (was_analysed ? kLabelHysteresis : 0.0))
    s.label = static_cast<hal::HeadGesture>(best);
}

void HeadMotionCue::process(const cues::CueFrame& frame, const cues::CuePerson& person) noexcept {
  State& s = state_[static_cast<std::size_t>(person.slot)];
  const Track& t = *person.track;
  const float now = t.depth_m > 0.f ? static_cast<float>(setup_.calib.fx) * setup_.body.face_width_m / t.depth_m : 0.f;
  s.face_px = s.face_px > 0.f ? kFaceSizeSmoothing * s.face_px + (1.f - kFaceSizeSmoothing) * now : now;
  const int next = 1 - s.current;
  GradientImage& cur = s.grad[static_cast<std::size_t>(next)];
  std::optional<cv::Point2f> outline = silhouette_anchor(frame, t.head_px, t.depth_m, t.label, setup_.body,
                                                         setup_.calib);
  if (outline && std::isnan(outline->y)) {
    // The crown is above the image: the head keeps last frame's row while it
    // stands (a standing head does not rise or sink), and takes the tracker's
    // (which follows the face, so a nod would move it) when it walks, when
    // gestures are not read anyway.
    const bool steady = s.have_prev && std::fabs(outline->x - s.prev_anchor.x) <= kWalkingFaceWidths * s.face_px &&
                        std::fabs(s.face_px - s.prev_face_px) <= kWalkingScale * s.face_px;
    outline->y = steady ? s.prev_anchor.y : t.head_px.y;
  }
  if (!outline || !frame.gray || !(now >= kMinFacePx) ||
      !gradient_crop(*frame.gray, crop_rect(*outline, s.face_px), cur)) {
    s.have_prev = false;  // the next crop starts over rather than compare across the gap
    s.last_direction = Direction::Still;
    // A face out of reach for longer than a moment is no motion seen: the
    // gesture fades rather than being published for as long as it stays so.
    if (s.analysed && ++s.missed > kMaxMissedFrames) update(s, hm_curr(Direction::Still));
    return;
  }
  s.missed = 0;
  if (s.have_prev) {
    const Comparison c = compare(s.grad[static_cast<std::size_t>(s.current)], cur);
    // A one-pixel move that the last frame did not make too is the anchor's
    // jitter (the silhouette's crown moves by a pixel or so from frame to
    // frame, most of all while walking), not a gesture: a nod or shake moves
    // the face the same way for several frames in a row, or by more.
    const Direction seen = c.direction;
    Direction dir = c.shift >= 2 || seen == s.last_direction ? seen : Direction::Still;
    s.last_direction = seen;
    // The thesis looks for gestures while the person stands (chapter 5:
    // "whenever the person was standing still"): a walking head's silhouette
    // lags its face by a varying pixel or two, always the same way, which
    // reads as a shake. While the head moves in the image or changes size,
    // and for a few frames after, every frame is S.
    const float moved = std::hypot(outline->x - s.prev_anchor.x, outline->y - s.prev_anchor.y) / s.face_px;
    const float grown = std::fabs(s.face_px - s.prev_face_px) / s.face_px;
    s.steady_frames = moved > kWalkingFaceWidths || grown > kWalkingScale ? 0 : s.steady_frames + 1;
    if (s.steady_frames < kSteadyFrames) dir = Direction::Still;
    // A nod and a shake go back and forth; a head that turns away (or looks
    // down) goes one way. A move counts once the opposite move on its axis
    // was seen within the last kReversalFrames comparisons.
    for (auto& age : s.since) age = std::min(age + 1, kReversalFrames + 1);
    if (seen != Direction::Still) s.since[static_cast<std::size_t>(seen)] = 0;
    if (dir != Direction::Still && s.since[static_cast<std::size_t>(opposite(dir))] > kReversalFrames)
      dir = Direction::Still;
    update(s, hm_curr(dir));
  }
  s.current = next;
  s.have_prev = true;
  s.prev_anchor = *outline;
  s.prev_face_px = s.face_px;
}

void HeadMotionCue::report(int slot, hal::Person& out) const noexcept {
  const State& s = state_[static_cast<std::size_t>(slot)];
  out.gestures_gated = cues::gestures_gated(setup_, out);
  if (!s.analysed) {
    out.head_motion = hal::kNotAnalysed;
    out.head_motion_degree = 0.f;
    out.head_motion_hm = 0.f;
    return;
  }
  out.head_motion = static_cast<std::int8_t>(s.label);
  out.head_motion_degree = static_cast<float>(s.degree[static_cast<std::size_t>(s.label)]);
  out.head_motion_hm = static_cast<float>(s.hm);
}

}  // namespace rapport::perception::head_motion
