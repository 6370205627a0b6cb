// Replays a recording (drivers/recording/FORMAT.md) as a FrameSource.
//
// Frames carry the replay's own capture timestamps (hal::now() when the frame
// becomes due) and sequence numbers `recorded + loop * span`, where span =
// last - first recorded sequence + 1: gaps in the recording are kept and
// numbers keep increasing across loops. The recorded timestamps are not put
// in the frame; recording()->timestamp(position() - 1) gives them. Truth
// (people and depth) is passed through when the recording has truth.jsonl.
//
// A frame that cannot be read (missing, undecodable, wrong size) is a final
// failure: grab() returns Error, the source is Failed with the file named in
// last_error(), and it stays so. Each frame is delivered at most once per
// pass: no later open() or start() rewinds it, and retryable() is false so
// the daemon ends the run (drivers/recording/FORMAT.md, "Replay semantics").
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "rapport/drivers/recording.hpp"
#include "rapport/hal/frame_source.hpp"
#include "rapport/hal/source_health.hpp"

namespace rapport::drivers {

struct ReplayOptions {
  enum class Pace : std::uint8_t {
    Recorded,  // frame i is due at start + (mono_ns[i] - mono_ns[0])
    Fast       // as fast as the decoder goes
  };
  std::string dir;
  Pace pace = Pace::Recorded;
  bool loop = false;  // start over after the last frame instead of EndOfStream
};

class ReplaySource final : public hal::FrameSource {
 public:
  // Longest a single grab() sleeps; a longer recorded gap yields Timeout so
  // the camera thread can notice stop requests.
  static constexpr std::int64_t kMaxBlockNs = 100'000'000;

  explicit ReplaySource(ReplayOptions opts);
  ~ReplaySource() override;

  std::string_view kind() const noexcept override { return "replay"; }
  // Reads calibration and indexes (allocates, does I/O); rewinds to frame 0.
  // After a failed grab() it refuses with that failure instead: the frames
  // before it were delivered, and rewinding would deliver them again.
  Status open() override;
  Status start() override;
  void stop() noexcept override;
  hal::SourceState state() const noexcept override { return health_.state(); }

  const hal::StereoCalibration& calibration() const noexcept override { return calib_; }
  double nominal_fps() const noexcept override;  // of the recording
  bool provides_truth() const noexcept override;
  bool paced_by_consumer() const noexcept override { return opts_.pace == ReplayOptions::Pace::Fast; }
  bool retryable() const noexcept override { return false; }

  // Decodes the next frame (file I/O and PNG decoding on the calling thread;
  // `out`'s buffers are only copied into, never reallocated once allocated
  // for frame_size() - with truth when provides_truth()). A missing or bad
  // file makes it return Error and the source Failed for good, `out` left
  // as it was.
  hal::GrabStatus grab(hal::StereoFrame& out) noexcept override;
  std::string last_error() const override;

  // Camera-thread accessors.
  std::size_t position() const noexcept { return next_; }       // next recorded index
  std::uint64_t loops() const noexcept { return loops_; }       // completed passes
  std::uint64_t late_frames() const noexcept { return late_; }  // schedule re-anchored
  const RecordingReader* recording() const noexcept { return reader_ ? &*reader_ : nullptr; }

 private:
  // `final`: a frame could not be read (see open()).
  hal::GrabStatus fail(std::string message, bool final) noexcept;
  hal::GrabStatus wait_until_due() noexcept;  // Ok when due, Timeout otherwise

  ReplayOptions opts_;
  std::optional<RecordingReader> reader_;
  hal::StereoCalibration calib_{};
  hal::SourceHealth health_;
  // A grab() failed: final, open() refuses (written on the camera thread;
  // atomic because open() may be called from another thread).
  std::atomic<bool> grab_failed_{false};

  // Camera thread only.
  std::size_t next_ = 0;
  std::uint64_t loops_ = 0;
  std::uint64_t late_ = 0;
  std::uint64_t sequence_span_ = 1;
  std::int64_t loop_period_ns_ = 0;  // recorded duration plus one frame interval
  std::int64_t frame_period_ns_ = 0;
  bool schedule_valid_ = false;
  std::int64_t schedule_base_ns_ = 0;  // CLOCK_MONOTONIC time of recorded offset 0
};

}  // namespace rapport::drivers
