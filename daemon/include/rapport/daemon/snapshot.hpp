// What the pipeline publishes for the status thread. Both types are trivially
// copyable and fixed-size, so publishing them never allocates: the pipeline
// writes a StatusSnapshot into a triple buffer and pushes one FrameReport per
// processed frame into an SPSC queue; the status thread only reads.
#pragma once

#include <array>
#include <cstdint>
#include <type_traits>

#include "rapport/hal/frame_source.hpp"

namespace rapport::daemon {

inline constexpr int kMaxPeople = 4;

// Stage names as they appear in STATUS: index i is stage i of the scheduler.
inline constexpr int kStageCount = 8;
inline constexpr std::array<const char*, kStageCount> kStageNames = {
    "acquire", "detect", "track0", "track1", "track2", "track3", "cues", "publish"};

struct StageStats {
  float p50_ms = 0.f;
  float p99_ms = 0.f;
  float max_ms = 0.f;
  std::uint64_t overruns = 0;  // times the stage exceeded its budget
};

// One tracked person as the protocol shows it; interest and human_response
// stay 0 until the cues stage fills them.
struct PersonReport {
  std::int32_t id = 0;
  float head_px[2] = {0.f, 0.f};
  std::int32_t face_rect[4] = {0, 0, 0, 0};  // x, y, w, h
  float position_m[3] = {0.f, 0.f, 0.f};     // camera frame: x right, y down, z forward
  float distance_m = 0.f;
  float angle_deg = 0.f;
  float confidence = 0.f;
  float occluded_fraction = 0.f;
  std::uint32_t age_frames = 0;
  float interest = 0.f;
  float human_response = 0.f;
};

// Detection (thesis Sec. 3.2.1): every face the detector found in a frame and
// what FST1/FST2 made of it.
inline constexpr int kMaxFaces = 16;
// Indexed by perception::FaceOutcome (the pipeline checks the order).
inline constexpr std::array<const char*, 5> kFaceOutcomeNames = {"accepted", "known", "no_depth", "fst1",
                                                                  "fst2"};

struct FaceVerdictReport {
  std::int32_t rect[4] = {0, 0, 0, 0};  // x, y, w, h
  float depth_m = 0.f;                  // Z(DF), NaN when no stereo near the face
  float position_m[3] = {0.f, 0.f, 0.f};
  std::uint8_t outcome = 0;             // index into kFaceOutcomeNames
  // FST1 inputs and output
  float foreground = 0.f, stereo = 0.f, non_occluded = 0.f, visible_person = 0.f;
  // FST2 inputs (with depth_m) and output
  float average_difference_m = 0.f, depth_sd_m = 0.f, similar_depth = 0.f;
};

struct DetectionReport {
  bool background_ready = false;
  std::int32_t faces_count = 0;
  std::int32_t accepted = 0;
  std::array<FaceVerdictReport, kMaxFaces> faces{};
  float convert_ms = 0.f, stereo_ms = 0.f, background_ms = 0.f, faces_ms = 0.f, tests_ms = 0.f;
  float stereo_density = 0.f;       // matched pixels / pixels
  float foreground_fraction = 0.f;
};

// Since start.
struct DetectionTotals {
  bool enabled = false;
  std::uint64_t frames = 0, faces = 0, errors = 0;
  std::array<std::uint64_t, kFaceOutcomeNames.size()> outcomes{};  // by kFaceOutcomeNames
};

// Tracking since start (thesis Sec. 3.2.1): the life cycle's counts.
struct TrackingTotalsReport {
  bool enabled = false;
  std::uint64_t started = 0, ended = 0, merged = 0, displaced = 0, left_view = 0;
  std::uint64_t steps = 0, shortcuts = 0, unsupported = 0, budget_cuts = 0;
};

struct StatusSnapshot {
  std::uint64_t sequence = 0;         // last processed frame's sequence number
  std::int64_t start_mono_ns = 0;     // daemon start, CLOCK_MONOTONIC
  std::int64_t updated_mono_ns = 0;   // when this snapshot was written
  char source_kind[16] = {};
  hal::SourceState source_state = hal::SourceState::Closed;
  char source_error[160] = {};        // empty unless the source failed
  std::uint64_t captured = 0;
  std::uint64_t processed = 0;
  std::uint64_t dropped = 0;          // camera found no free buffer
  std::uint64_t skipped = 0;          // pipeline passed over an older frame
  float fps = 0.f;                    // processed frames per second, recent
  float budget_ms = 0.f;              // the frame budget, 1/fps
  StageStats frame{};
  std::array<StageStats, kStageCount> stages{};
  std::uint64_t deadline_misses = 0;
  double allocations_per_frame = 0.0;  // pipeline thread, steady state (after warm-up)
  double camera_allocations_per_frame = 0.0;  // camera thread's grab(), steady state
  std::uint64_t tracker_budget_cuts = 0;
  std::uint64_t reports_dropped = 0;  // FRAME reports the status thread had no room for
  std::uint64_t record_dropped = 0;   // frames the recorder could not keep up with
  std::uint64_t record_errors = 0;    // frames the recorder failed to write
  std::int32_t people_count = 0;
  std::array<PersonReport, kMaxPeople> people{};
  DetectionTotals detection_totals{};
  DetectionReport detection{};  // of frame `sequence`
  TrackingTotalsReport tracking{};
};

struct FrameReport {
  std::uint64_t sequence = 0;
  std::int64_t capture_wall_ns = 0;
  float frame_ms = 0.f;               // pipeline time for this frame
  float latency_ms = 0.f;             // capture to end of processing
  std::int32_t people_count = 0;
  std::array<PersonReport, kMaxPeople> people{};
  DetectionReport detection{};
};

static_assert(std::is_trivially_copyable_v<StatusSnapshot>);
static_assert(std::is_trivially_copyable_v<FrameReport>);

}  // namespace rapport::daemon
