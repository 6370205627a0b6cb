// What the pipeline publishes for the status thread. Both types are trivially
// copyable and fixed-size, so publishing them never allocates: the pipeline
// writes a StatusSnapshot into a triple buffer and pushes one FrameReport per
// processed frame into an SPSC queue; the status thread only reads.
#pragma once

#include <array>
#include <cstdint>
#include <type_traits>

#include "rapport/hal/frame_source.hpp"
#include "rapport/hal/person.hpp"
#include "rapport/hal/robot_link.hpp"
#include "rapport/perception/detection/detection_frame.hpp"
#include "rapport/perception/frame/people_frame.hpp"
#include "rapport/realtime/budget_scheduler.hpp"

namespace rapport::daemon {

inline constexpr int kMaxPeople = hal::kMaxPeople;
inline constexpr std::size_t kStageCount = realtime::kStageCount;

struct StageStats {
  float p50_ms = 0.f;
  float p99_ms = 0.f;
  float max_ms = 0.f;
  std::uint64_t overruns = 0;  // times the stage exceeded its budget
};

// Detection (thesis Sec. 3.2.1) of one frame: every face the detector found
// and what FST1/FST2 made of it, as perception reported it.
inline constexpr int kMaxFaces = perception::kMaxFaces;

struct DetectionReport {
  perception::ForegroundKind foreground = perception::ForegroundKind::Learning;
  std::int32_t faces_count = 0;
  std::int32_t accepted = 0;
  std::int32_t background_faces = 0, unlearnt = 0;  // DetectionFrame's
  std::array<perception::FaceReport, kMaxFaces> faces{};
  perception::DetectionTimings timings{};
  float stereo_density = 0.f;       // matched pixels / pixels
  float foreground_fraction = 0.f;  // of the mask `foreground` names
};

// The robot link ([link]): the link thread's counters and the driver's own.
struct LinkReport {
  char kind[16] = {};   // "" when there is no link
  char state[12] = {};  // idle, opening, up, down, stopped
  std::uint64_t offered = 0, published = 0, dropped = 0, errors = 0, opens = 0;
  // The controller's activity requests (LinkCounters has the meanings).
  std::uint64_t requests = 0, requests_busy = 0, answers_lost = 0, summaries_sent = 0, summaries_lost = 0;
  std::int64_t latency_p50_ns = 0, latency_p99_ns = 0, latency_max_ns = 0;  // capture -> last byte written
  std::uint64_t latency_samples = 0;
  bool has_last_ack = false;
  hal::LinkAck last_ack{};
  std::uint32_t driver_count = 0;
  std::array<hal::LinkCounter, hal::kMaxLinkCounters> driver{};
};

// When the pipeline finished its recent frames (CLOCK_MONOTONIC), so the
// status thread computes the frame rate over a wall-clock window at the time
// it is asked: frames that stop show as a rate that falls, not a frozen one.
inline constexpr std::size_t kFrameTimes = 64;

struct FrameTimes {
  std::array<std::int64_t, kFrameTimes> ns{};
  std::uint64_t count = 0;  // frames ever added; the newest is ns[(count - 1) % kFrameTimes]

  void add(std::int64_t t) noexcept {
    ns[count % kFrameTimes] = t;
    ++count;
  }
  std::int64_t newest() const noexcept { return count ? ns[(count - 1) % kFrameTimes] : 0; }
};

// Frames per second over the `window_ns` before `now_ns`. While frames keep
// coming (none missing for 3 of their own periods) it is exact, frames over
// the time between the first and last in the window; once they stop it is the
// count left in the window over the window, which reaches 0 one window later.
double recent_fps(const FrameTimes& t, std::int64_t now_ns, std::int64_t window_ns) noexcept;

// A running source that delivered nothing for this many frame periods is
// reported `stalled`.
inline constexpr double kStalledPeriods = 3.0;

struct StatusSnapshot {
  std::uint64_t sequence = 0;        // last processed frame's sequence number
  std::int64_t start_mono_ns = 0;    // daemon start, CLOCK_MONOTONIC
  std::int64_t updated_mono_ns = 0;  // when this snapshot was written
  char source_kind[16] = {};
  hal::SourceState source_state = hal::SourceState::Closed;
  char source_error[160] = {};  // empty unless the source failed
  std::uint64_t captured = 0;
  std::uint64_t processed = 0;
  std::uint64_t dropped = 0;               // camera found no free buffer
  std::uint64_t skipped = 0;               // pipeline passed over an older frame
  FrameTimes frame_times{};                // processed frames, for STATUS.fps and last_frame_age_s
  std::int64_t last_capture_mono_ns = 0;   // the camera's newest frame (0: none yet)
  std::uint32_t source_counter_count = 0;  // the source driver's own counters
  std::array<hal::Counter, hal::kMaxSourceCounters> source_counters{};
  float budget_ms = 0.f;  // the frame budget, 1/fps
  StageStats frame{};
  std::array<StageStats, kStageCount> stages{};  // by realtime::Stage
  std::uint64_t deadline_misses = 0;
  double allocations_per_frame = 0.0;         // pipeline thread, steady state (after warm-up)
  double camera_allocations_per_frame = 0.0;  // camera thread's grab(), steady state
  std::uint64_t tracker_budget_cuts = 0;
  std::uint64_t reports_dropped = 0;  // FRAME reports the status thread had no room for
  std::uint64_t record_dropped = 0;   // frames the recorder could not keep up with
  std::uint64_t record_errors = 0;    // frames the recorder failed to write
  hal::People people;
  bool detection_enabled = false;
  bool moving = false;  // the robot moves, as ?MOTION or the controller last said
  bool tracking_enabled = false;
  std::uint32_t cues = 0;            // cues in the table that runs
  perception::FrameTotals totals{};  // detection, tracking and cues since start
  DetectionReport detection{};       // of frame `sequence`
  LinkReport link{};
};

struct FrameReport {
  std::uint64_t sequence = 0;
  std::int64_t capture_wall_ns = 0;
  float frame_ms = 0.f;    // pipeline time for this frame
  float latency_ms = 0.f;  // capture to end of processing
  hal::People people;
  DetectionReport detection{};
};

static_assert(std::is_trivially_copyable_v<StatusSnapshot>);
static_assert(std::is_trivially_copyable_v<FrameReport>);

}  // namespace rapport::daemon
