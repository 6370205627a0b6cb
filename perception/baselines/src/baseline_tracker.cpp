// The factory and the configurations' checks.
#include "rapport/perception/baselines/baseline_tracker.hpp"

#include <array>
#include <cmath>
#include <string>

#include "baselines_internal.hpp"

namespace rapport::perception {

namespace {

constexpr std::array<std::string_view, 4> kKinds = {"nummiaro", "camshift", "csrt", "kcf"};

bool positive(float v) noexcept { return std::isfinite(v) && v > 0.f; }
bool non_negative(float v) noexcept { return std::isfinite(v) && v >= 0.f; }

}  // namespace

BaselineTracker::~BaselineTracker() = default;

Status NummiaroConfig::validate() const {
  if (particles < 1 || particles > kMaxParticles)
    return Status::error("nummiaro: particles must be in [1, " + std::to_string(kMaxParticles) + "]");
  if (!positive(sigma)) return Status::error("nummiaro: sigma must be > 0");
  if (!non_negative(position_noise) || !non_negative(velocity_noise) || !non_negative(scale_noise))
    return Status::error("nummiaro: noise levels must be >= 0");
  if (!positive(min_scale) || !(std::isfinite(max_scale) && max_scale >= min_scale))
    return Status::error("nummiaro: need 0 < min_scale <= max_scale");
  if (!positive(head_half_width_per_face) || !positive(head_half_height_per_face))
    return Status::error("nummiaro: head half-axes per face must be > 0");
  if (!(adapt_alpha >= 0.f && adapt_alpha <= 1.f)) return Status::error("nummiaro: adapt_alpha must be in [0, 1]");
  if (!(adapt_min_rho >= 0.f && adapt_min_rho <= 1.f))
    return Status::error("nummiaro: adapt_min_rho must be in [0, 1]");
  if (max_samples_per_ellipse < 1) return Status::error("nummiaro: max_samples_per_ellipse must be >= 1");
  if (Status s = bins.validate(); !s) return Status::error("nummiaro: " + s.message());
  return Status::ok();
}

Status CamShiftConfig::validate() const {
  if (hue_bins < 1 || hue_bins > 180) return Status::error("camshift: hue_bins must be in [1, 180]");
  if (saturation_bins < 1 || saturation_bins > 256)
    return Status::error("camshift: saturation_bins must be in [1, 256]");
  if (s_min < 0 || s_min > 255 || v_min < 0 || v_max > 255 || v_min > v_max)
    return Status::error("camshift: need 0 <= s_min <= 255 and 0 <= v_min <= v_max <= 255");
  if (max_iterations < 1 || !(epsilon_px > 0.0))
    return Status::error("camshift: max_iterations must be >= 1 and epsilon_px > 0");
  return Status::ok();
}

std::span<const std::string_view> baseline_kinds() noexcept { return kKinds; }

Result<std::unique_ptr<BaselineTracker>> make_baseline_tracker(std::string_view kind, const BaselineConfig& config) {
  if (kind == "nummiaro") {
    if (Status s = config.nummiaro.validate(); !s) return s;
    return baselines::make_nummiaro(config.nummiaro);
  }
  if (kind == "camshift") {
    if (Status s = config.camshift.validate(); !s) return s;
    return baselines::make_camshift(config.camshift);
  }
  if (kind == "csrt") return baselines::make_csrt();
  if (kind == "kcf") return baselines::make_kcf();
  std::string known;
  for (std::string_view k : kKinds) known += (known.empty() ? "" : ", ") + std::string(k);
  return Result<std::unique_ptr<BaselineTracker>>::error("unknown baseline tracker '" + std::string(kind) +
                                                         "' (known: " + known + ")");
}

}  // namespace rapport::perception
