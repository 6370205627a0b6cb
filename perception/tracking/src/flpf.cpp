// The FLPF of thesis Sec. 3.2.1 (Fig. 3.8, 3.9); see flpf.hpp for the frame
// protocol and config/fuzzy/README.md for the fuzzy systems' inputs.
#include "rapport/perception/tracking/flpf.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "condensation_internal.hpp"
#include "rapport/perception/people/person_tests.hpp"
#include "silhouette_head.hpp"

namespace rapport::perception {

namespace {

constexpr float kNoFaceDistancePx = 60.f;  // FSFI FaceOpenCVDistance when no face is near
constexpr int kDepthSamples = 64;

// Looks up the input names and checks the single output, so a wrong FCL file
// fails at init rather than giving silent zeros per frame.
Status bind_engine(const fuzzy::Engine& e, std::span<const char* const> names, const char* output,
                   std::array<int, 4>& in, int& out) {
  if (e.inputs().size() != names.size())
    return Status::error(e.name() + ": expected " + std::to_string(names.size()) + " inputs");
  for (std::size_t i = 0; i < names.size(); ++i) {
    in[i] = e.input_index(names[i]);
    if (in[i] < 0) return Status::error(e.name() + ": no input variable " + names[i]);
  }
  if (e.outputs().size() != 1) return Status::error(e.name() + ": expected one output");
  out = e.output_index(output);
  if (out < 0) return Status::error(e.name() + ": no output variable " + output);
  return Status::ok();
}

// One evaluation; NaN or a refused evaluation weighs nothing.
float run(const fuzzy::Engine& e, fuzzy::Workspace& ws, const std::array<int, 4>& idx,
          std::initializer_list<float> values, int out) noexcept {
  std::array<double, 4> in{};
  std::size_t i = 0;
  for (float v : values) in[static_cast<std::size_t>(idx[i++])] = static_cast<double>(v);
  std::array<double, 1> o{};
  const fuzzy::EvalStatus st = e.evaluate(std::span<const double>(in.data(), e.inputs().size()), o, ws);
  if (st == fuzzy::EvalStatus::rejected_nan || st == fuzzy::EvalStatus::bad_arguments) return 0.f;
  // Sampled centroids of the lowest set land a rounding error off 0: that is 0.
  const auto r = static_cast<float>(o[static_cast<std::size_t>(out)]);
  return r > 1e-4f ? std::min(r, 1.f) : 0.f;
}

using condensation_detail::is_free;

}  // namespace

Status FlpfConfig::validate() const {
  if (particles < 1 || particles > kMaxParticles)
    return Status::error("flpf: particles must be in 1.." + std::to_string(kMaxParticles));
  if (!(sigma_px > 0.f) || !(beta_px >= 0.f) || !(gamma >= 0.f && gamma <= 1.f))
    return Status::error("flpf: need sigma_px > 0, beta_px >= 0, gamma in [0, 1]");
  if (histogram_stride < 1 || histogram_stride > 8) return Status::error("flpf: histogram_stride in 1..8");
  if (max_samples_per_ellipse < 16) return Status::error("flpf: max_samples_per_ellipse >= 16");
  if (!(weight_exponent > 0.f && weight_exponent <= 16.f)) return Status::error("flpf: weight_exponent in (0, 16]");
  if (!(adapt_min_rho >= 0.f && adapt_min_rho <= 1.f)) return Status::error("flpf: adapt_min_rho in [0, 1]");
  if (!(motion_gain >= 0.f && motion_gain <= 1.f)) return Status::error("flpf: motion_gain in [0, 1]");
  if (!(beta_face_widths >= 0.f && beta_face_widths <= 4.f)) return Status::error("flpf: beta_face_widths in [0, 4]");
  if (!(shortcut_max_dz_m >= 0.f)) return Status::error("flpf: shortcut_max_dz_m >= 0");
  if (!(silhouette_weight >= 0.f && silhouette_weight <= 1.f))
    return Status::error("flpf: silhouette_weight in [0, 1]");
  if (!(depth_gate_m >= 0.f)) return Status::error("flpf: depth_gate_m >= 0");
  if (Status s = bins.validate(); !s) return s;
  return body.validate();
}

Status FlpfTracker::init(const FlpfConfig& config, const hal::StereoCalibration& calib, FlpfRuleBases rules) {
  fuzzy::Engine &fsri = rules.fsri, &fsfi = rules.fsfi, &fsc = rules.fsc, &fsppdi = rules.fsppdi, &fsti = rules.fsti;
  ready_ = false;
  if (Status s = config.validate(); !s) return s;
  if (Status s = calib.validate(); !s) return s;
  static constexpr const char* kFsri[] = {"ForegroundPixels", "StereoPixels", "AverageDeviationDifference"};
  static constexpr const char* kFsfi[] = {"FaceHistogram", "FaceOpenCVDistance"};
  static constexpr const char* kFsc[] = {"PersonRegion", "PersonFace", "RatioNonOccluded", "ParticleDistance"};
  static constexpr const char* kFsppdi[] = {"ParticleDistanceToPosition"};
  static constexpr const char* kFsti[] = {"TorsoHistogram", "RatioNonOccluded", "ParticleDistance"};
  if (Status s = bind_engine(fsri, kFsri, "OutFSRI", in_fsri_, out_fsri_); !s) return s;
  if (Status s = bind_engine(fsfi, kFsfi, "OutFSFI", in_fsfi_, out_fsfi_); !s) return s;
  if (Status s = bind_engine(fsc, kFsc, "OutFSC", in_fsc_, out_fsc_); !s) return s;
  if (Status s = bind_engine(fsppdi, kFsppdi, "OutFSPPDI", in_fsppdi_, out_fsppdi_); !s) return s;
  if (Status s = bind_engine(fsti, kFsti, "OutFSTI", in_fsti_, out_fsti_); !s) return s;
  config_ = config;
  calib_ = calib;
  ws_fsri_ = fsri.make_workspace();
  ws_fsfi_ = fsfi.make_workspace();
  ws_fsc_ = fsc.make_workspace();
  ws_fsppdi_ = fsppdi.make_workspace();
  ws_fsti_ = fsti.make_workspace();
  fsri_.emplace(std::move(fsri));
  fsfi_.emplace(std::move(fsfi));
  fsc_.emplace(std::move(fsc));
  fsppdi_.emplace(std::move(fsppdi));
  fsti_.emplace(std::move(fsti));
  rng_ = Rng{};
  rng_.s = config.seed != 0 ? config.seed : 1;  // xorshift's one forbidden state
  head_obs_.reset(config.bins.size());
  torso_obs_.reset(config.bins.size());
  ready_ = true;
  return Status::ok();
}

bool FlpfTracker::inputs_ok(const FrameInputs& in) const noexcept {
  const cv::Size sz = calib_.image_size;
  if (!in.bins || !in.depth || !in.foreground) return false;
  if (in.bins->type() != CV_8UC1 || in.bins->size() != sz) return false;
  if (in.depth->type() != CV_32FC1 || in.depth->size() != sz) return false;
  if (in.foreground->type() != CV_8UC1 || in.foreground->size() != sz) return false;
  if (in.occlusion) {
    const cv::Mat& l = in.occlusion->labels();
    if (l.type() != CV_8UC1 || l.size() != sz) return false;
  }
  return true;
}

// The face centre (pixel) of a head centre: the inverse of head_from_face.
cv::Point2f FlpfTracker::face_centre(cv::Point2f head_px, float depth_m) const noexcept {
  const float zc = head_centre_depth(depth_m, config_.body);
  const cv::Point3f h = back_project(head_px, zc, calib_);
  const auto fx = static_cast<float>(calib_.fx), fy = static_cast<float>(calib_.fy);
  return {static_cast<float>(calib_.cx) + fx * h.x / depth_m,
          static_cast<float>(calib_.cy) + fy * (h.y + config_.body.detector_box_below_head_m) / depth_m};
}

// The particle's depth: the median over the central half of its face of the
// foreground pixels with stereo that nobody nearer claimed. The median, as
// the face core still catches hair and background at its border. Falls back
// to the last depth when fewer than three pixels qualify.
float FlpfTracker::measure_depth(cv::Point2f head_px, float last_depth_m, const FrameInputs& in,
                                 std::uint8_t self) const noexcept {
  const float f = static_cast<float>(calib_.fx);
  const float w = std::max(4.f, f * 0.5f * config_.body.head_width_m / last_depth_m);
  const cv::Point2f c = face_centre(head_px, last_depth_m);
  const cv::Rect core = cv::Rect(static_cast<int>(std::lround(c.x - 0.5f * w)),
                                 static_cast<int>(std::lround(c.y - 0.5f * w)), static_cast<int>(w),
                                 static_cast<int>(w)) &
                        cv::Rect(0, 0, in.depth->cols, in.depth->rows);
  if (core.empty()) return last_depth_m;
  // Only pixels near the last depth: someone nearer whom nobody tracks
  // would otherwise pull the depth, and then the track, onto themselves.
  const float gate = config_.depth_gate_m > 0.f ? config_.depth_gate_m : std::numeric_limits<float>::infinity();
  const int step = std::max(1,
                            static_cast<int>(std::ceil(std::sqrt(static_cast<double>(core.area()) / kDepthSamples))));
  std::array<float, kDepthSamples + 16> v;
  int n = 0;
  const cv::Mat* labels = in.occlusion ? &in.occlusion->labels() : nullptr;
  for (int y = core.y; y < core.y + core.height; y += step) {
    const float* d = in.depth->ptr<float>(y);
    const std::uint8_t* fg = in.foreground->ptr<std::uint8_t>(y);
    const std::uint8_t* l = labels ? labels->ptr<std::uint8_t>(y) : nullptr;
    for (int x = core.x; x < core.x + core.width && n < static_cast<int>(v.size()); x += step)
      if (fg[x] && std::isfinite(d[x]) && std::fabs(d[x] - last_depth_m) <= gate && (!l || is_free(l[x], self)))
        v[static_cast<std::size_t>(n++)] = d[x];
  }
  if (n < 3) return last_depth_m;
  std::nth_element(v.begin(), v.begin() + n / 2, v.begin() + n);
  return v[static_cast<std::size_t>(n / 2)];
}

int FlpfTracker::stride_for(const Ellipse& e) const noexcept {
  const double area = 3.14159265 * static_cast<double>(e.half_axes.width) * static_cast<double>(e.half_axes.height);
  const int s = static_cast<int>(std::ceil(std::sqrt(area / config_.max_samples_per_ellipse)));
  return std::clamp(s, config_.histogram_stride, 16);
}

ParticleObservation FlpfTracker::observe(const Track& track, const FrameInputs& in, cv::Point2f head_px,
                                         std::span<const cv::Point2f> detected_heads) noexcept {
  ParticleObservation o;
  if (!ready_ || !inputs_ok(in) || !(track.depth_m > 0.f)) return o;
  const std::uint8_t self = track.label;
  o.depth_m = measure_depth(head_px, track.depth_m, in, self);
  const PersonProjection p = project_person(head_px, o.depth_m, config_.body, calib_);
  const cv::Mat* labels = in.occlusion ? &in.occlusion->labels() : nullptr;
  const cv::Size size = in.bins->size();
  head_obs_.clear();
  torso_obs_.clear();
  head_obs_.count = torso_obs_.count = config_.bins.size();
  // One pass per ellipse gathers the FSRI ratios and the histogram; samples
  // weigh stride^2 so a coarsely read torso still counts for its area.
  // Ratios per ellipse, each pixel weighted by the kernel when configured,
  // then head and torso averaged: area-pooled, the torso (four times the
  // head) made the ratios nearly flat as the head ellipse slid off the head.
  double total = 0, free = 0, n = 0, sum = 0, sum2 = 0;
  double fg_ratio = 0, st_ratio = 0, parts = 0;
  const double z0 = static_cast<double>(o.depth_m);
  for (int k = 0; k < 2; ++k) {
    const Ellipse& e = k == 0 ? p.head : p.torso;
    ColourHistogram& h = k == 0 ? head_obs_ : torso_obs_;
    const int st = stride_for(e);
    const auto wgt = static_cast<double>(st * st);
    // Epanechnikov weights (1 - r^2) when configured: the centre is the
    // person, the border often the background, so rho peaks at the head.
    const float inv_a = 1.f / std::max(e.half_axes.width, 0.5f), inv_b = 1.f / std::max(e.half_axes.height, 0.5f);
    double w_free = 0, w_fg = 0, w_st = 0;
    for (Span s : EllipseSpans(e, size, st)) {
      const std::uint8_t* b = in.bins->ptr<std::uint8_t>(s.y);
      const std::uint8_t* f = in.foreground->ptr<std::uint8_t>(s.y);
      const float* d = in.depth->ptr<float>(s.y);
      const std::uint8_t* l = labels ? labels->ptr<std::uint8_t>(s.y) : nullptr;
      int c_all = 0, c_free = 0, c_n = 0;
      float hist_add = 0.f, r_free = 0.f, r_fg = 0.f, r_st = 0.f;
      const float ry = (static_cast<float>(s.y) - e.centre.y) * inv_b, row = 1.f - ry * ry;
      for (int x = (s.x0 + st - 1) / st * st; x < s.x1; x += st) {
        ++c_all;
        if (l && !is_free(l[x], self)) continue;
        ++c_free;
        const bool is_fg = f[x] != 0, has = std::isfinite(d[x]);
        float w = 1.f;
        if (config_.kernel) {
          const float rx = (static_cast<float>(x) - e.centre.x) * inv_a;
          w = std::max(row - rx * rx, 0.f);
        }
        r_free += w;
        r_st += has ? w : 0.f;
        if (is_fg) {
          r_fg += w;
          h.bin[b[x]] += w;
          hist_add += w;
          if (has) {
            const double dz = static_cast<double>(d[x]) - z0;
            sum += dz;
            sum2 += dz * dz;
            ++c_n;
          }
        }
      }
      h.total += hist_add;
      total += wgt * c_all;
      free += wgt * c_free;
      w_free += static_cast<double>(r_free);
      w_fg += static_cast<double>(r_fg);
      w_st += static_cast<double>(r_st);
      n += c_n;
    }
    if (w_free > 0) {
      fg_ratio += w_fg / w_free;
      st_ratio += w_st / w_free;
      ++parts;
    }
  }
  if (total > 0) o.non_occluded = static_cast<float>(free / total);
  if (parts > 0) {
    o.foreground = static_cast<float>(fg_ratio / parts);
    o.stereo = static_cast<float>(st_ratio / parts);
  }
  if (n > 0) {
    const double mean = sum / n;
    const double sd = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
    o.average_deviation_m = static_cast<float>(std::min(1.0, std::fabs(mean) + sd));
  }
  o.head_rho = head_obs_.bhattacharyya(track.head_model);
  o.torso_rho = torso_obs_.bhattacharyya(track.torso_model);
  o.face_distance_px = kNoFaceDistancePx;
  for (const cv::Point2f& q : detected_heads)
    o.face_distance_px = std::min(o.face_distance_px, static_cast<float>(cv::norm(q - head_px)));
  // From where the person is expected (the last position, plus the damped
  // motion when configured): FSPPDI then favours keeping up with a walker.
  o.position_distance_px = static_cast<float>(cv::norm(head_px - (track.head_px + track.velocity_px)));

  o.fsri = run(*fsri_, ws_fsri_, in_fsri_, {o.foreground, o.stereo, o.average_deviation_m}, out_fsri_);
  o.fsfi = run(*fsfi_, ws_fsfi_, in_fsfi_, {o.head_rho, o.face_distance_px}, out_fsfi_);
  o.fsc = run(*fsc_, ws_fsc_, in_fsc_, {o.fsri, o.fsfi, o.non_occluded, o.depth_m}, out_fsc_);
  o.fsppdi = run(*fsppdi_, ws_fsppdi_, in_fsppdi_, {o.position_distance_px}, out_fsppdi_);
  o.fsti = run(*fsti_, ws_fsti_, in_fsti_, {o.torso_rho, o.non_occluded, o.depth_m}, out_fsti_);
  o.weight = o.fsc * o.fsppdi * o.fsti;
  return o;
}

void FlpfTracker::start(Track& track, const cv::Rect& face, float face_depth_m, const FrameInputs& in,
                        std::uint8_t drawn_as) noexcept {
  track.active = false;
  if (!ready_ || !inputs_ok(in) || !std::isfinite(face_depth_m) || !(face_depth_m > 0.f) || face.area() <= 0) return;
  track.head_px = head_from_face(face, face_depth_m, config_.body, calib_);
  track.velocity_px = {};
  track.depth_m = face_depth_m;
  track.position_m = back_project(track.head_px, head_centre_depth(face_depth_m, config_.body), calib_);
  track.face_rect = face_from_head(track.head_px, face_depth_m, config_.body, calib_);
  track.head_model.reset(config_.bins.size());
  track.torso_model.reset(config_.bins.size());
  const PersonProjection p = project_person(track.head_px, face_depth_m, config_.body, calib_);
  const cv::Mat* labels = in.occlusion ? &in.occlusion->labels() : nullptr;
  AccumulateOptions opt;
  opt.kernel = config_.kernel;
  opt.stride = stride_for(p.head);
  const std::uint8_t own = drawn_as != 0 ? drawn_as : track.label;
  accumulate(track.head_model, *in.bins, p.head, labels, own, in.foreground, opt);
  opt.stride = stride_for(p.torso);
  accumulate(track.torso_model, *in.bins, p.torso, labels, own, in.foreground, opt);
  track.head_model.normalise();
  track.torso_model.normalise();
  track.confidence = 1.f;
  track.age_frames = 0;
  track.lost_frames = 0;
  track.active = !track.head_model.empty() || !track.torso_model.empty();
}

// Eq. 3.12 at the estimate, from the pixels nobody nearer claimed. A mostly
// hidden ellipse is skipped: its few pixels would be the occluder's border.
void FlpfTracker::update_models(Track& track, const FrameInputs& in) noexcept {
  const PersonProjection p = project_person(track.head_px, track.depth_m, config_.body, calib_);
  const cv::Mat* labels = in.occlusion ? &in.occlusion->labels() : nullptr;
  for (int k = 0; k < 2; ++k) {
    const Ellipse& e = k == 0 ? p.head : p.torso;
    ColourHistogram& obs = k == 0 ? head_obs_ : torso_obs_;
    AccumulateOptions opt;
    opt.kernel = config_.kernel;
    opt.stride = stride_for(e);
    obs.reset(config_.bins.size());
    const int counted = accumulate(obs, *in.bins, e, labels, track.label, in.foreground, opt);
    const std::int64_t area = EllipseSpans(e, in.bins->size()).area() / (opt.stride * opt.stride);
    ColourHistogram& model = k == 0 ? track.head_model : track.torso_model;
    if (counted > 0 && 2 * static_cast<std::int64_t>(counted) >= area &&
        model.bhattacharyya(obs) >= config_.adapt_min_rho)
      model.adapt(obs);
  }
}

StepResult FlpfTracker::step(Track& track, const FrameInputs& in, std::span<const cv::Rect> detected_faces,
                             int max_particles) noexcept {
  StepResult r;
  if (!ready_ || !track.active || !inputs_ok(in) || !(track.depth_m > 0.f)) return r;
  r.valid = true;
  const int budget = std::clamp(max_particles, 1, config_.particles);

  // Head centres of the detections, each at its own depth when it has one.
  // A face at another depth is someone else's: it is neither the short-cut
  // nor the face FSFI measures a particle's distance to, or a person passing
  // near the track draws its particles onto themselves.
  std::size_t nf = 0;
  int cdf = -1;
  float cdf_dist = 0.f;
  for (const cv::Rect& face : detected_faces) {
    if (nf == heads_.size()) break;
    const float z = face_depth(face, *in.depth);
    const bool has_z = std::isfinite(z) && z > 0.f;
    const cv::Point2f h = head_from_face(face, has_z ? z : track.depth_m, config_.body, calib_);
    const auto dist = static_cast<float>(cv::norm(h - (track.head_px + track.velocity_px)));
    const bool same_depth = config_.shortcut_max_dz_m <= 0.f || !has_z ||
                            std::fabs(z - track.depth_m) <= config_.shortcut_max_dz_m;
    if (!same_depth) continue;
    if (cdf < 0 || dist < cdf_dist) {
      cdf = static_cast<int>(nf);
      cdf_dist = dist;
    }
    heads_[nf++] = h;
  }
  const std::span<const cv::Point2f> heads(heads_.data(), nf);

  const cv::Point2f previous = track.head_px;
  // (1) The short-cut: the closest detected face, if near and convincing.
  const float face_px = static_cast<float>(calib_.fx) * config_.body.face_width_m / track.depth_m;
  const float beta = std::max(config_.beta_px, config_.beta_face_widths * face_px);
  if (cdf >= 0 && cdf_dist < beta) {
    const ParticleObservation o = observe(track, in, heads_[static_cast<std::size_t>(cdf)], heads);
    r.pi0 = o.weight;
    if (o.weight > config_.gamma) {
      r.shortcut = true;
      r.best_weight = r.mean_weight = o.weight;
      track.head_px = heads_[static_cast<std::size_t>(cdf)];
      track.depth_m = o.depth_m;
      track.confidence = o.weight;
    }
  }

  if (!r.shortcut) {
    // (2)-(3) Draw and weigh, around the predicted position.
    const cv::Point2f last = track.head_px + track.velocity_px;
    double sw = 0, sx = 0, sy = 0, sz = 0;
    for (int i = 0; i < budget; ++i) {
      const cv::Point2f s(last.x + config_.sigma_px * rng_.gaussian(), last.y + config_.sigma_px * rng_.gaussian());
      const ParticleObservation o = observe(track, in, s, heads);
      // The power sharpens what the particle sees (FSC, FSTI); FSPPDI is the
      // prior of where the person is expected and stays a plain factor:
      // raised too, it outweighs the image and the estimate lags a walker.
      const double seen = static_cast<double>(o.fsc) * static_cast<double>(o.fsti);
      const double w = static_cast<double>(o.fsppdi) * std::pow(seen, static_cast<double>(config_.weight_exponent));
      samples_[static_cast<std::size_t>(i)] = s;
      weights_[static_cast<std::size_t>(i)] = o.weight;
      depths_[static_cast<std::size_t>(i)] = o.depth_m;
      sw += w;
      sx += w * static_cast<double>(s.x);
      sy += w * static_cast<double>(s.y);
      sz += w * static_cast<double>(o.depth_m);
      r.best_weight = std::max(r.best_weight, o.weight);
    }
    r.evaluated = budget;
    drawn_ = static_cast<std::size_t>(budget);
    double plain = 0;
    for (int i = 0; i < budget; ++i) plain += static_cast<double>(weights_[static_cast<std::size_t>(i)]);
    r.mean_weight = static_cast<float>(plain / budget);
    ++track.age_frames;
    if (!(sw > 0)) {
      r.lost = true;
      track.confidence = 0.f;
      return r;
    }
    // (4) The weighted mean, depth included.
    track.head_px = {static_cast<float>(sx / sw), static_cast<float>(sy / sw)};
    track.depth_m = static_cast<float>(sz / sw);
    track.confidence = r.best_weight;
    if (config_.silhouette_weight > 0.f) {
      // A head the image's top cuts shows no row of its own, and neither do
      // the particles (the face is cut too): it keeps the height it had.
      const float height_row =
          static_cast<float>(calib_.cy + calib_.fy * static_cast<double>(track.position_m.y) /
                                             static_cast<double>(head_centre_depth(track.depth_m, config_.body)));
      if (const auto h = detail::silhouette_head(track.head_px, track.depth_m, in, track.label, config_.body, calib_,
                                                 {}, height_row))
        track.head_px += config_.silhouette_weight * (*h - track.head_px);
    }
  } else {
    ++track.age_frames;
  }
  // The motion, averaged over the last frames: one noisy estimate (a cut
  // budget, a hidden head) must not fling the next particle cloud.
  track.velocity_px = 0.5f * track.velocity_px + 0.5f * config_.motion_gain * (track.head_px - previous);
  track.position_m = back_project(track.head_px, head_centre_depth(track.depth_m, config_.body), calib_);
  // The face from the estimate and its depth, not the detector's box: a box
  // is 15% wider than the face and would make the size error the detector's.
  track.face_rect = face_from_head(track.head_px, track.depth_m, config_.body, calib_);
  // (5) The colour models; the caller updates the occlusion map.
  update_models(track, in);
  return r;
}

}  // namespace rapport::perception
