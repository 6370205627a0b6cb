#include "rapport/drivers/camera/replay/replay_source.hpp"

#include <cerrno>
#include <ctime>
#include <exception>

#include "rapport/hal/clock.hpp"

namespace rapport::drivers {

namespace {

void sleep_until(std::int64_t t_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000);
  // Absolute deadline: a signal just restarts the same wait, no drift.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

ReplaySource::ReplaySource(ReplayOptions opts) : opts_(std::move(opts)) {}
ReplaySource::~ReplaySource() = default;

Status ReplaySource::open() {
  // Reopening after a bad frame would start over at frame 0, and every retry
  // would deliver frames 0..k-1 again before failing at k once more.
  if (grab_failed_.load(std::memory_order_acquire))
    return Status::error(last_error() + " (a recording's failure is final; it is not replayed again)");
  auto r = RecordingReader::open(opts_.dir);
  if (!r) {
    (void)health_.fail(r.message());
    return r.status();
  }
  reader_.emplace(std::move(r.value()));
  calib_ = reader_->calibration();
  const std::size_t n = reader_->frame_count();
  frame_period_ns_ = static_cast<std::int64_t>(1e9 / reader_->recorded_fps());
  if (n > 0) {
    const RecordedFrame& first = reader_->frame(0);
    const RecordedFrame& last = reader_->frame(n - 1);
    sequence_span_ = last.sequence - first.sequence + 1;
    loop_period_ns_ = last.capture.mono_ns - first.capture.mono_ns + frame_period_ns_;
  }
  next_ = 0;
  loops_ = 0;
  late_ = 0;
  schedule_valid_ = false;
  health_.clear_error();
  health_.set(hal::SourceState::Open);
  return Status::ok();
}

Status ReplaySource::start() {
  const hal::SourceState s = state();
  if (s == hal::SourceState::Running) return Status::ok();
  if (s != hal::SourceState::Open && s != hal::SourceState::Stopped)
    return Status::error(std::string("replay '") + opts_.dir + "' cannot start while " + hal::to_string(s) +
                         (s == hal::SourceState::Failed ? ": " + last_error() : ""));
  schedule_valid_ = false;  // resume with the next frame due immediately
  health_.set(hal::SourceState::Running);
  return Status::ok();
}

void ReplaySource::stop() noexcept {
  // Only a running or open source becomes Stopped; Failed and EndOfStream
  // stay visible.
  if (!health_.change(hal::SourceState::Running, hal::SourceState::Stopped))
    (void)health_.change(hal::SourceState::Open, hal::SourceState::Stopped);
}

double ReplaySource::nominal_fps() const noexcept { return reader_ ? reader_->recorded_fps() : 15.0; }

bool ReplaySource::provides_truth() const noexcept { return reader_ && reader_->has_truth(); }

std::string ReplaySource::last_error() const { return health_.last_error(); }

hal::GrabStatus ReplaySource::fail(std::string message, bool final) noexcept {
  if (final) grab_failed_.store(true, std::memory_order_release);
  return health_.fail(std::move(message));
}

hal::GrabStatus ReplaySource::wait_until_due() noexcept {
  if (opts_.pace == ReplayOptions::Pace::Fast) return hal::GrabStatus::Ok;
  const RecordedFrame& f = reader_->frame(next_);
  const std::int64_t offset = f.capture.mono_ns - reader_->frame(0).capture.mono_ns +
                              static_cast<std::int64_t>(loops_) * loop_period_ns_;
  std::int64_t now = hal::mono_ns();
  if (!schedule_valid_) {
    schedule_base_ns_ = now - offset;
    schedule_valid_ = true;
  }
  const std::int64_t due = schedule_base_ns_ + offset;
  if (due > now) {
    const bool capped = due - now > kMaxBlockNs;
    sleep_until(capped ? now + kMaxBlockNs : due);
    if (capped) return hal::GrabStatus::Timeout;
  } else if (now - due > frame_period_ns_) {
    // More than a frame behind (slow consumer, debugger): re-anchor rather
    // than replay the backlog in a burst.
    schedule_base_ns_ = now - offset;
    ++late_;
  }
  return hal::GrabStatus::Ok;
}

hal::GrabStatus ReplaySource::grab(hal::StereoFrame& out) noexcept {
  switch (state()) {
    case hal::SourceState::Running: break;
    case hal::SourceState::EndOfStream: return hal::GrabStatus::EndOfStream;
    case hal::SourceState::Failed: return hal::GrabStatus::Error;
    case hal::SourceState::Stopped: return hal::GrabStatus::Timeout;
    case hal::SourceState::Closed:
    case hal::SourceState::Open: return fail("replay: grab() before start()", false);
  }
  try {
    const std::size_t n = reader_->frame_count();
    if (next_ >= n) {
      if (!opts_.loop || n == 0) {
        health_.set(hal::SourceState::EndOfStream);
        return hal::GrabStatus::EndOfStream;
      }
      next_ = 0;
      ++loops_;
    }
    if (const auto w = wait_until_due(); w != hal::GrabStatus::Ok) return w;
    if (state() != hal::SourceState::Running) return hal::GrabStatus::Timeout;  // stopped meanwhile

    const hal::Timestamp captured = hal::now();
    if (auto s = reader_->read(next_, out); !s) return fail("replay: " + s.message(), true);
    out.sequence += loops_ * sequence_span_;
    out.capture = captured;
    ++next_;
    return hal::GrabStatus::Ok;
  } catch (const std::exception& e) {
    return fail(std::string("replay: ") + e.what(), true);
  } catch (...) {
    return fail("replay: unknown exception", true);
  }
}

}  // namespace rapport::drivers
