// The synthetic stereo world as a frame source: the daemon's default camera
// and the ground truth of every evaluation.
//
// Conventions (see SCENARIO.md):
//  * The RIGHT image is the reference; all truth (depth_m, head_px, face_rect)
//    is in right-image pixels. The left camera sits at x = -baseline from the
//    right one, both level and rectified (hal::StereoCalibration::ideal).
//  * A point at depth Z seen at right-image column xR appears in the left image
//    at xL = xR + d with d = fx * baseline / Z > 0, on the same row. So
//    cv::StereoBM/SGBM on (left, right) yields that positive d at the LEFT
//    pixel (xL, y); truth depth_m(y, xR) = fx * baseline / d with xR = xL - d.
//  * Camera frame: x right, y down, z forward; depth_m holds Z (not range).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "rapport/drivers/camera/synthetic/scenario.hpp"
#include "rapport/hal/frame_source.hpp"

namespace rapport::drivers::synthetic {

class Renderer;

enum class Pacing : std::uint8_t { Realtime, AsFastAsPossible };

struct SyntheticOptions {
  Pacing pacing = Pacing::Realtime;
  std::optional<std::uint64_t> seed;  // overrides the scenario's seed
  std::uint32_t source_id = 0;
};

class SyntheticSource final : public hal::FrameSource {
 public:
  explicit SyntheticSource(Scenario scenario, SyntheticOptions options = {});
  // A scenario file, or the compiled-in default for "" or "default".
  static Result<std::unique_ptr<SyntheticSource>> create(const std::string& scenario_path,
                                                         SyntheticOptions options = {});
  ~SyntheticSource() override;
  SyntheticSource(const SyntheticSource&) = delete;
  SyntheticSource& operator=(const SyntheticSource&) = delete;

  std::string_view kind() const noexcept override { return "synthetic"; }
  Status open() override;  // builds textures and scratch buffers (allocates)
  Status start() override;
  void stop() noexcept override;
  hal::SourceState state() const noexcept override { return state_.load(std::memory_order_acquire); }
  const hal::StereoCalibration& calibration() const noexcept override { return calib_; }
  double nominal_fps() const noexcept override { return scenario_.fps; }
  bool provides_truth() const noexcept override { return true; }
  bool paced_by_consumer() const noexcept override { return options_.pacing == Pacing::AsFastAsPossible; }
  // Realtime pacing: sleeps until the next absolute deadline (CLOCK_MONOTONIC);
  // when more than a period late, the missed frames are skipped and counted.
  hal::GrabStatus grab(hal::StereoFrame& out) noexcept override;
  std::string last_error() const override {
    return error_.empty() && render_failed_ ? "synthetic: rendering failed" : error_;
  }

  // Renders frame `index` (scenario time index / fps) into `out` without pacing
  // or state changes; usable after open(). Deterministic in (seed, index).
  hal::GrabStatus render(std::uint64_t index, hal::StereoFrame& out) noexcept;

  const Scenario& scenario() const noexcept { return scenario_; }
  std::uint64_t seed() const noexcept { return seed_; }
  std::uint64_t frames_rendered() const noexcept { return rendered_.load(std::memory_order_relaxed); }
  std::uint64_t frames_skipped() const noexcept { return skipped_.load(std::memory_order_relaxed); }

 private:
  Scenario scenario_;
  SyntheticOptions options_;
  std::uint64_t seed_;
  hal::StereoCalibration calib_;
  std::unique_ptr<Renderer> renderer_;
  std::atomic<hal::SourceState> state_{hal::SourceState::Closed};
  std::atomic<std::uint64_t> rendered_{0}, skipped_{0};
  std::uint64_t next_index_ = 0;
  std::int64_t start_ns_ = 0;
  std::string error_;
  bool render_failed_ = false;
};

}  // namespace rapport::drivers::synthetic
