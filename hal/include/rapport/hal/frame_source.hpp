// Where stereo frames come from: cameras, recordings, the synthetic world.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "rapport/hal/calibration.hpp"
#include "rapport/hal/counter.hpp"
#include "rapport/hal/status.hpp"
#include "rapport/hal/stereo_frame.hpp"

namespace rapport::hal {

inline constexpr std::size_t kMaxSourceCounters = 16;

enum class SourceState : std::uint8_t { Closed, Open, Running, Stopped, EndOfStream, Failed };
const char* to_string(SourceState s) noexcept;

enum class GrabStatus : std::uint8_t {
  Ok,           // `out` holds a new frame
  Timeout,      // nothing this time; try again
  EndOfStream,  // a finite source is exhausted
  Error         // the source failed; see last_error()
};

// Lifecycle: open() -> start() -> grab()* -> stop(). open() may allocate and
// do I/O; grab() runs on the camera thread and must not allocate once `out`
// has been allocated for frame_size(). state() may be read from any thread,
// so implementations keep it in an atomic. Errors are values, never exceptions.
class FrameSource {
 public:
  virtual ~FrameSource() = default;

  virtual std::string_view kind() const noexcept = 0;
  virtual Status open() = 0;
  virtual Status start() = 0;
  virtual void stop() noexcept = 0;
  virtual SourceState state() const noexcept = 0;

  virtual const StereoCalibration& calibration() const noexcept = 0;
  cv::Size frame_size() const noexcept { return calibration().image_size; }
  virtual double nominal_fps() const noexcept = 0;
  virtual bool provides_truth() const noexcept { return false; }
  // True for a source that is no clock (a recording or the synthetic world
  // run as fast as possible): the camera thread then waits for a free buffer
  // instead of dropping, and the pipeline takes every frame in order, so
  // such a run processes each frame once, deterministically.
  virtual bool paced_by_consumer() const noexcept { return false; }
  // False for a source whose failure is final, e.g. a recording with a file
  // that does not decode: reopening it could only fail again or deliver
  // frames a second time. The daemon then ends the run instead of retrying
  // (a camera that was unplugged may come back, so that is the default).
  virtual bool retryable() const noexcept { return true; }

  // Blocks at most until the next frame is due (hardware, or pacing for
  // synthetic/replay sources), then fills `out` in place.
  virtual GrabStatus grab(StereoFrame& out) noexcept = 0;

  // Why the source failed (not real-time; may allocate).
  virtual std::string last_error() const = 0;

  // Any thread, any time (STATUS asks from the status thread): the driver's
  // own counters into `out` (packets resent, buffers incomplete, ...),
  // returning how many it wrote. Must not allocate or lock.
  virtual std::size_t report_counters(std::span<Counter> out) const noexcept {
    (void)out;
    return 0;
  }
};

}  // namespace rapport::hal
