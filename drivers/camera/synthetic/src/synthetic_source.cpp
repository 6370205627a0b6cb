#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"

#include <cerrno>
#include <ctime>

#include "rapport/hal/clock.hpp"
#include "renderer.hpp"

namespace rapport::drivers::synthetic {

using hal::mono_ns;

SyntheticSource::SyntheticSource(Scenario scenario, SyntheticOptions options)
    : scenario_(std::move(scenario)),
      options_(options),
      seed_(options.seed.value_or(scenario_.seed)),
      calib_(scenario_.camera.calibration()) {}

SyntheticSource::~SyntheticSource() = default;

Result<std::unique_ptr<SyntheticSource>> SyntheticSource::create(const std::string& scenario_path,
                                                                 SyntheticOptions options) {
  auto sc = scenario_path.empty() || scenario_path == "default" ? default_scenario() : load_scenario(scenario_path);
  if (!sc) return sc.status();
  return std::make_unique<SyntheticSource>(std::move(sc.value()), options);
}

Status SyntheticSource::open() {
  if (auto s = calib_.validate(); !s) {
    error_ = "synthetic: " + s.message();
    state_.store(hal::SourceState::Failed, std::memory_order_release);
    return Status::error(error_);
  }
  // The renderer keeps a pointer to scenario_, which lives as long as we do.
  auto r = Renderer::create(scenario_, seed_);
  if (!r) {
    error_ = "synthetic: " + r.message();
    state_.store(hal::SourceState::Failed, std::memory_order_release);
    return Status::error(error_);
  }
  renderer_ = std::move(r.value());
  next_index_ = 0;
  state_.store(hal::SourceState::Open, std::memory_order_release);
  return Status::ok();
}

Status SyntheticSource::start() {
  const auto s = state_.load(std::memory_order_acquire);
  if (s != hal::SourceState::Open && s != hal::SourceState::Stopped)
    return Status::error(std::string("synthetic: cannot start from state ") + hal::to_string(s));
  start_ns_ = mono_ns();
  // Restarting resumes the timeline where it stopped.
  start_ns_ -= static_cast<std::int64_t>(static_cast<double>(next_index_) * 1e9 / scenario_.fps);
  state_.store(hal::SourceState::Running, std::memory_order_release);
  return Status::ok();
}

void SyntheticSource::stop() noexcept {
  if (state_.load(std::memory_order_acquire) == hal::SourceState::Running)
    state_.store(hal::SourceState::Stopped, std::memory_order_release);
}

hal::GrabStatus SyntheticSource::render(std::uint64_t index, hal::StereoFrame& out) noexcept {
  if (!renderer_) return hal::GrabStatus::Error;
  try {
    const cv::Size size = calib_.image_size;
    // Only the first frame into a given buffer allocates.
    if (!out.allocated_for(size) || out.truth.depth_m.size() != size || out.truth.depth_m.type() != CV_32FC1)
      out.allocate(size, true);
    renderer_->render(scenario_.time_of(index), index, out);
    out.sequence = index;
    out.source_id = options_.source_id;
    rendered_.fetch_add(1, std::memory_order_relaxed);
    return hal::GrabStatus::Ok;
  } catch (...) {  // cv::Exception, std::bad_alloc: never across the camera thread
    return hal::GrabStatus::Error;
  }
}

hal::GrabStatus SyntheticSource::grab(hal::StereoFrame& out) noexcept {
  const auto s = state_.load(std::memory_order_acquire);
  if (s == hal::SourceState::EndOfStream) return hal::GrabStatus::EndOfStream;
  if (s != hal::SourceState::Running) return hal::GrabStatus::Error;
  if (!scenario_.loop && next_index_ >= static_cast<std::uint64_t>(scenario_.frame_count())) {
    state_.store(hal::SourceState::EndOfStream, std::memory_order_release);
    return hal::GrabStatus::EndOfStream;
  }
  std::int64_t capture_mono = 0;
  if (options_.pacing == Pacing::Realtime) {
    const double period_ns = 1e9 / scenario_.fps;
    auto deadline = start_ns_ + static_cast<std::int64_t>(static_cast<double>(next_index_) * period_ns);
    const std::int64_t now = mono_ns();
    if (now > deadline + static_cast<std::int64_t>(period_ns)) {
      // More than a period late (consumer stalled, machine busy): jump to the
      // frame due now instead of bursting, and count what we skipped.
      const auto due = static_cast<std::uint64_t>(static_cast<double>(now - start_ns_) / period_ns);
      skipped_.fetch_add(due - next_index_, std::memory_order_relaxed);
      next_index_ = due;
      deadline = start_ns_ + static_cast<std::int64_t>(static_cast<double>(next_index_) * period_ns);
    } else {
      timespec ts{static_cast<time_t>(deadline / 1'000'000'000), static_cast<long>(deadline % 1'000'000'000)};
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      }
    }
    capture_mono = deadline;
  }
  const hal::GrabStatus g = render(next_index_, out);
  if (g != hal::GrabStatus::Ok) {
    render_failed_ = true;  // last_error() builds the message later, off the camera thread
    state_.store(hal::SourceState::Failed, std::memory_order_release);
    return g;
  }
  out.capture = hal::now();
  if (capture_mono != 0) out.capture.mono_ns = capture_mono;  // the nominal exposure instant
  ++next_index_;
  return hal::GrabStatus::Ok;
}

}  // namespace rapport::drivers::synthetic
