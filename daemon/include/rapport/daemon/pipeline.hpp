// The daemon's data path: camera thread -> FrameRing -> pipeline thread ->
// (snapshot, frame reports) -> status thread; optionally camera -> recorder.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <thread>

#include "rapport/daemon/config.hpp"
#include "rapport/daemon/snapshot.hpp"
#include "rapport/hal/frame_source.hpp"
#include "rapport/perception/cues/cue.hpp"

namespace rapport::daemon {

class LinkThread;

class Pipeline {
 public:
  // Runs the cues of perception's table (cue_table.hpp) ...
  Pipeline(const Config& config, std::unique_ptr<hal::FrameSource> source);
  // ... or those of `cues` (a test's table).
  Pipeline(const Config& config, std::unique_ptr<hal::FrameSource> source,
           std::span<const perception::cues::CueEntry> cues);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  // The link thread each processed frame is offered to (before start();
  // null: no link).
  void set_link(LinkThread* link) noexcept;

  // Opens the source, preallocates every buffer and starts the threads.
  Status start();
  void request_stop() noexcept;
  void join();

  // The robot turns or drives (?MOTION, the controller's MOTION): the
  // detector's degraded mode while true, relearning after (PeopleDetector::
  // set_moving). Any thread; the next frame takes it.
  void set_moving(bool moving) noexcept;
  bool moving() const noexcept;

  // Readable from any thread.
  std::uint64_t heartbeat() const noexcept;  // advances while the pipeline loop runs
  std::uint64_t processed() const noexcept;
  std::uint64_t deadline_misses() const noexcept;
  // --frames reached, a finite source ended, or a source that cannot be
  // retried failed; the frames delivered before are processed first.
  bool finished() const noexcept;
  bool source_lost() const noexcept;  // finished because of that failure
  hal::SourceState source_state() const noexcept;

  // For the status thread only (single reader each).
  void read_snapshot(StatusSnapshot& out);
  bool pop_report(FrameReport& out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Builds the configured frame source (not started).
Result<std::unique_ptr<hal::FrameSource>> make_source(const Config& config);

}  // namespace rapport::daemon
