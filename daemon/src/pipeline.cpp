#include "rapport/daemon/pipeline.hpp"

#include <time.h>

#include <cstring>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "link_thread.hpp"
#include "rapport/daemon/log.hpp"
#include "rapport/daemon/people_setup.hpp"
#include "rapport/drivers/recording.hpp"
#include "rapport/hal/clock.hpp"
#include "rapport/perception/cues/cue_table.hpp"
#include "rapport/perception/frame/people_frame.hpp"
#include "rapport/realtime/alloc_counter.hpp"
#include "rapport/realtime/budget_scheduler.hpp"
#include "rapport/realtime/frame_ring.hpp"
#include "rapport/realtime/rt_setup.hpp"
#include "rapport/realtime/spsc_queue.hpp"
#include "rapport/realtime/triple_buffer.hpp"
#include "scheduler_budget.hpp"

namespace rapport::daemon {

namespace rt = rapport::realtime;

namespace {

constexpr auto kIdleWait = std::chrono::milliseconds(10);
constexpr std::int64_t kIdleSnapshotNs = 100'000'000;

// A source failure travels from the camera thread to the pipeline thread as a
// fixed-size message, so the snapshot can show it without sharing a string.
struct SourceError {
  char text[sizeof(StatusSnapshot::source_error)] = {};
};

void sleep_ns(std::int64_t ns) {
  timespec ts{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
  nanosleep(&ts, nullptr);
}

StageStats to_stats(const rt::StageSummary& s) {
  return {static_cast<float>(s.p50_ns / 1e6), static_cast<float>(s.p99_ns / 1e6), static_cast<float>(s.max_ns / 1e6),
          s.overruns};
}

// The report's copy of a frame's detection: the faces as perception
// reported them, and the measures the status shows beside them.
void report_detection(const perception::FrameResult& r, const perception::PeopleDetector& det,
                      DetectionReport& out) noexcept {
  const perception::DetectionFrame& d = r.detection;
  out.foreground = d.foreground;
  out.accepted = d.accepted;
  out.background_faces = d.background_faces;
  out.unlearnt = d.unlearnt;
  const std::size_t n = std::min<std::size_t>(d.faces.size(), out.faces.size());
  std::copy_n(d.faces.begin(), n, out.faces.begin());
  out.faces_count = static_cast<std::int32_t>(n);
  out.timings = d.timings;
  out.stereo_density = r.detected ? static_cast<float>(det.stereo().density()) : 0.f;
  out.foreground_fraction = r.detected ? static_cast<float>(d.foreground_fraction) : 0.f;
}

void apply_rt(const char* name, const ThreadRt& cfg) {
  (void)rt::set_thread_name(name);
  if (cfg.priority <= 0 && cfg.cpu < 0) return;
  rt::ThreadRtConfig c;
  c.enable_fifo = cfg.priority > 0;
  c.priority = cfg.priority;
  c.cpu = cfg.cpu;
  if (auto s = rt::apply_thread_rt(c); !s)
    LOG_WARN("%s thread: real-time setup not permitted, running without it: %s", name, s.message().c_str());
}

}  // namespace

struct Pipeline::Impl {
  Config cfg;
  std::unique_ptr<hal::FrameSource> source;
  rt::FrameRing ring;
  rt::FrameRing record_ring;
  rt::BudgetScheduler sched;
  hal::RectificationMaps maps;
  hal::StereoFrame rectified;  // scratch for sources that need rectification
  perception::PeopleFrame people;
  SchedulerBudget budget{sched};
  std::span<const perception::cues::CueEntry> cue_table;
  LinkThread* link = nullptr;
  hal::LinkFrame link_frame{};
  DetectionReport last_detection{};
  hal::People last_people{};

  rt::TripleBuffer<StatusSnapshot> snapshots;
  rt::SpscQueue<FrameReport, 64> reports;
  rt::SpscQueue<SourceError, 4> source_errors;
  std::optional<drivers::RecordingWriter> recorder;

  std::thread camera_thread, pipeline_thread, record_thread;
  std::atomic<bool> stop{false};
  std::atomic<bool> camera_done{false};
  std::atomic<bool> finished{false};
  std::atomic<bool> source_ended{false};  // a finite source delivered its last frame
  std::atomic<bool> source_lost{false};   // it failed for good (not retryable)
  std::atomic<bool> ended_by_failure{false};
  std::atomic<bool> moving{false};  // a flag only: no data is published with it, relaxed

  // Written by the pipeline thread, read anywhere. Relaxed: they are counters
  // for supervision, never used to publish other data.
  std::atomic<std::uint64_t> heartbeat{0};
  std::atomic<std::uint64_t> processed{0};
  std::atomic<std::uint64_t> deadline_misses{0};
  std::atomic<std::uint64_t> report_drops{0};
  std::atomic<std::uint64_t> record_drops{0};   // camera thread
  std::atomic<std::uint64_t> record_errors{0};  // recorder thread
  // Camera thread, steady state: grabs counted and the allocations they made.
  std::atomic<std::uint64_t> camera_steady_grabs{0};
  std::atomic<std::uint64_t> camera_steady_allocations{0};
  std::atomic<std::int64_t> last_capture_ns{0};  // camera thread: when its newest frame came

  // Pipeline-thread state.
  std::uint64_t steady_frames = 0, steady_allocations = 0;
  std::int64_t last_snapshot_ns = 0;
  FrameTimes frame_times{};
  char source_error[sizeof(StatusSnapshot::source_error)] = {};
  std::int64_t start_ns = 0;
  std::uint64_t last_sequence = 0;

  Impl(const Config& c, std::unique_ptr<hal::FrameSource> s, std::span<const perception::cues::CueEntry> cues)
      : cfg(c), source(std::move(s)), sched(c.pipeline.budget), cue_table(cues) {}

  void camera_loop();
  void pipeline_loop();
  void record_loop();
  void process(hal::StereoFrame& frame, FrameReport& report);
  void rectify(hal::StereoFrame& frame);
  void publish(const perception::FrameResult& r, const hal::StereoFrame& frame, FrameReport& report);
  void write_snapshot(std::int64_t now);
  void post_source_error(const std::string& text);
};

void Pipeline::Impl::post_source_error(const std::string& text) {
  SourceError e;
  std::snprintf(e.text, sizeof e.text, "%s", text.c_str());
  (void)source_errors.try_push(e);  // a full queue keeps the earlier messages
}

void Pipeline::Impl::camera_loop() {
  apply_rt("rapport-camera", cfg.realtime.camera);
  rt::prefault_stack();
  hal::StereoFrame* held = nullptr;  // a free buffer kept until a grab fills it
  std::uint64_t grabs = 0;
  const cv::Size size = source->frame_size();
  const bool lossless = source->paced_by_consumer();
  while (!stop.load(std::memory_order_relaxed)) {
    const hal::SourceState st = source->state();
    if (st == hal::SourceState::EndOfStream) {
      // Release: the frames published before are visible to the pipeline
      // once it sees the flag.
      source_ended.store(true, std::memory_order_release);
      sleep_ns(10'000'000);
      continue;
    }
    if (st == hal::SourceState::Failed) {
      if (!source->retryable()) {
        // No frame will come again, and a retry could only repeat earlier
        // ones (a recording reopened at frame 0): end the run as at end of
        // stream. Release: as above.
        source_lost.store(true, std::memory_order_release);
        sleep_ns(10'000'000);
        continue;
      }
      if (cfg.source.retry_s <= 0) {
        sleep_ns(10'000'000);
        continue;
      }
      // Wait out the retry period in small steps so a stop request is seen.
      for (std::int64_t t = 0;
           t < static_cast<std::int64_t>(cfg.source.retry_s * 1e9) && !stop.load(std::memory_order_relaxed);
           t += 10'000'000)
        sleep_ns(10'000'000);
      if (stop.load(std::memory_order_relaxed)) break;
      source->stop();
      Status s = source->open();
      if (s && source->frame_size() != size) s = Status::error("the source came back with another frame size");
      if (s) s = source->start();
      if (s) {
        LOG_NOTICE("source %.*s: recovered", static_cast<int>(source->kind().size()), source->kind().data());
        post_source_error("");
      } else {
        post_source_error(s.message());
      }
      continue;
    }
    if (!held) {
      held = lossless ? ring.try_acquire() : ring.acquire_or_scratch();
      if (!held) {  // lossless: the pipeline holds every buffer; it releases one per frame
        sleep_ns(200'000);
        continue;
      }
    }
    const std::uint64_t allocs_before = rt::thread_allocations();
    const hal::GrabStatus g = source->grab(*held);
    if (g == hal::GrabStatus::Ok) {
      last_capture_ns.store(hal::mono_ns(), std::memory_order_relaxed);
      if (++grabs > static_cast<std::uint64_t>(cfg.pipeline.warmup_frames)) {
        camera_steady_allocations.fetch_add(rt::thread_allocations() - allocs_before, std::memory_order_relaxed);
        camera_steady_grabs.fetch_add(1, std::memory_order_relaxed);
      }
      if (!cfg.record.dir.empty()) {
        if (hal::StereoFrame* r = record_ring.try_acquire()) {
          r->copy_from(*held);
          record_ring.publish(r);
        } else {
          record_drops.fetch_add(1, std::memory_order_relaxed);
        }
      }
      if (ring.is_scratch(held)) ring.count_drop();
      else ring.publish(held);
      held = nullptr;
    } else if (g == hal::GrabStatus::EndOfStream) {
      LOG_NOTICE("source %.*s: end of stream", static_cast<int>(source->kind().size()), source->kind().data());
    } else if (g == hal::GrabStatus::Error) {
      const std::string why = source->last_error();
      LOG_ERROR("source %.*s failed: %s", static_cast<int>(source->kind().size()), source->kind().data(), why.c_str());
      post_source_error(why);
    }
  }
  // The held buffer is simply not published; the ring owns it.
  camera_done.store(true, std::memory_order_release);
}

// Read, update, write (ros2_control's loop): the rectified pair, one frame
// of perception in the thesis' order, the results out.
void Pipeline::Impl::process(hal::StereoFrame& frame, FrameReport& report) {
  rectify(frame);
  if (people.enabled()) people.detector().set_moving(moving.load(std::memory_order_relaxed));
  const perception::FrameResult& r = people.run(frame, budget);
  budget.finish_frame(people.enabled());
  publish(r, frame, report);
}

void Pipeline::Impl::rectify(hal::StereoFrame& frame) {
  auto t = sched.stage(rt::Stage::Acquire);
  if (maps.identity) return;
  cv::remap(frame.left, rectified.left, maps.left_x, maps.left_y, cv::INTER_LINEAR);
  cv::remap(frame.right, rectified.right, maps.right_x, maps.right_y, cv::INTER_LINEAR);
  std::swap(frame.left, rectified.left);  // swaps headers: both stay preallocated
  std::swap(frame.right, rectified.right);
}

void Pipeline::Impl::publish(const perception::FrameResult& r, const hal::StereoFrame& frame, FrameReport& report) {
  auto t = sched.stage(rt::Stage::Publish);
  report.sequence = frame.sequence;
  report.capture_wall_ns = frame.capture.wall_ns;
  report.people = r.people;
  if (people.enabled()) report_detection(r, people.detector(), report.detection);
  else report.detection = DetectionReport{};
  last_detection = report.detection;
  last_people = report.people;
  if (link) {
    link_frame.sequence = frame.sequence;
    link_frame.capture_wall_ns = frame.capture.wall_ns;
    link_frame.people = r.people;
    (void)link->offer(link_frame);  // never blocks: a full queue is counted by the link
  }
}

void Pipeline::Impl::write_snapshot(std::int64_t now) {
  // The newest error text first, so a failed state rarely shows without it.
  SourceError err;
  while (source_errors.try_pop(err)) std::memcpy(source_error, err.text, sizeof source_error);
  StatusSnapshot& s = snapshots.write_buffer();
  s.sequence = last_sequence;
  s.start_mono_ns = start_ns;
  s.updated_mono_ns = now;
  std::snprintf(s.source_kind, sizeof s.source_kind, "%.*s", static_cast<int>(source->kind().size()),
                source->kind().data());
  s.source_state = source->state();
  std::memcpy(s.source_error, source_error, sizeof s.source_error);
  const rt::FrameRingCounters c = ring.counters();
  s.captured = c.produced;
  s.dropped = c.dropped;
  s.skipped = c.skipped;
  s.processed = processed.load(std::memory_order_relaxed);
  s.frame_times = frame_times;
  s.last_capture_mono_ns = last_capture_ns.load(std::memory_order_relaxed);
  s.budget_ms = static_cast<float>(sched.frame_budget_ns() / 1e6);
  s.frame = to_stats(sched.frame_summary());
  for (std::size_t i = 0; i < rt::kStageCount; ++i)
    s.stages[i] = to_stats(sched.stage_summary(static_cast<rt::Stage>(i)));
  s.deadline_misses = sched.deadline_misses();
  s.allocations_per_frame = steady_frames ? static_cast<double>(steady_allocations) / static_cast<double>(steady_frames)
                                          : 0.0;
  const std::uint64_t cam_grabs = camera_steady_grabs.load(std::memory_order_relaxed);
  s.camera_allocations_per_frame =
      cam_grabs ? static_cast<double>(camera_steady_allocations.load(std::memory_order_relaxed)) /
                      static_cast<double>(cam_grabs)
                : 0.0;
  s.tracker_budget_cuts = sched.tracker_budget_cuts();
  s.reports_dropped = report_drops.load(std::memory_order_relaxed);
  s.record_dropped = record_drops.load(std::memory_order_relaxed);
  s.record_errors = record_errors.load(std::memory_order_relaxed);
  s.detection_enabled = people.enabled();
  s.moving = moving.load(std::memory_order_relaxed);
  s.tracking_enabled = people.tracker() != nullptr;
  s.cues = static_cast<std::uint32_t>(people.cue_instances().size());
  s.totals = people.totals();
  s.detection = last_detection;
  s.people = last_people;
  s.link = {};
  if (link) {
    // Atomic loads and string literals only: nothing here allocates.
    std::snprintf(s.link.kind, sizeof s.link.kind, "%.*s", static_cast<int>(link->kind().size()), link->kind().data());
    const LinkCounters k = link->counters();
    std::snprintf(s.link.state, sizeof s.link.state, "%s", to_string(k.state));
    s.link.offered = k.offered;
    s.link.published = k.published;
    s.link.dropped = k.dropped;
    s.link.errors = k.errors;
    s.link.opens = k.opens;
    s.link.requests = k.requests;
    s.link.requests_busy = k.requests_busy;
    s.link.answers_lost = k.answers_lost;
    s.link.summaries_sent = k.summaries_sent;
    s.link.summaries_lost = k.summaries_lost;
    s.link.latency_p50_ns = k.latency_p50_ns;
    s.link.latency_p99_ns = k.latency_p99_ns;
    s.link.latency_max_ns = k.latency_max_ns;
    s.link.latency_samples = k.latency_samples;
    s.link.has_last_ack = link->last_ack(s.link.last_ack);
    s.link.driver_count = static_cast<std::uint32_t>(link->driver_counters(s.link.driver));
  }
  snapshots.publish();
  last_snapshot_ns = now;
}

void Pipeline::Impl::pipeline_loop() {
  apply_rt("rapport-pipe", cfg.realtime.pipeline);
  rt::prefault_stack();
  FrameReport report;
  const bool lossless = source->paced_by_consumer();
  const std::int64_t stall_after = cfg.fault.stall_pipeline_after;
  while (!stop.load(std::memory_order_relaxed)) {
    heartbeat.fetch_add(1, std::memory_order_relaxed);
    if (stall_after >= 0 && processed.load(std::memory_order_relaxed) >= static_cast<std::uint64_t>(stall_after)) {
      // Fault injection: stop making progress (no heartbeat), stay stoppable.
      while (!stop.load(std::memory_order_relaxed)) sleep_ns(10'000'000);
      break;
    }

    // Read before the ring: acquire pairs with the camera's release, so a
    // set flag and an empty ring mean every frame was processed.
    const bool lost = source_lost.load(std::memory_order_acquire);
    const bool ended = lost || source_ended.load(std::memory_order_acquire);
    hal::StereoFrame* frame = nullptr;
    if (ring.wait_for_frame(kIdleWait)) frame = lossless ? ring.acquire_next() : ring.acquire_latest();
    if (!frame) {
      const std::int64_t now = hal::mono_ns();
      if (ended) {  // end of stream, or a source lost for good, ends the run
        write_snapshot(now);
        ended_by_failure.store(lost, std::memory_order_relaxed);  // published by `finished`
        finished.store(true, std::memory_order_release);
        break;
      }
      if (now - last_snapshot_ns > kIdleSnapshotNs) write_snapshot(now);
      continue;
    }

    const std::uint64_t allocs_before = rt::thread_allocations();
    sched.begin_frame();
    process(*frame, report);
    const std::int64_t frame_ns = sched.end_frame();
    const std::int64_t capture_mono = frame->capture.mono_ns;
    last_sequence = frame->sequence;
    ring.release(frame);

    const std::int64_t now = hal::mono_ns();
    report.frame_ms = static_cast<float>(frame_ns / 1e6);
    report.latency_ms = static_cast<float>((now - capture_mono) / 1e6);
    if (!reports.try_push(report)) report_drops.fetch_add(1, std::memory_order_relaxed);

    const std::uint64_t n = processed.fetch_add(1, std::memory_order_relaxed) + 1;
    deadline_misses.store(sched.deadline_misses(), std::memory_order_relaxed);
    frame_times.add(now);
    write_snapshot(now);
    // Counted after the snapshot so its cost is included in the frame's.
    if (n > static_cast<std::uint64_t>(cfg.pipeline.warmup_frames)) {
      steady_allocations += rt::thread_allocations() - allocs_before;
      ++steady_frames;
    }
    if (cfg.max_frames > 0 && n >= static_cast<std::uint64_t>(cfg.max_frames)) {
      finished.store(true, std::memory_order_release);
      break;
    }
  }
}

void Pipeline::Impl::record_loop() {
  (void)rt::set_thread_name("rapport-record");
  // Drain everything before leaving: a stopped daemon loses no recorded frame.
  for (;;) {
    const bool camera_stopped = camera_done.load(std::memory_order_acquire);
    hal::StereoFrame* f = record_ring.acquire_next();
    if (!f) {
      if (camera_stopped) break;
      (void)record_ring.wait_for_frame(kIdleWait);
      continue;
    }
    if (Status s = recorder->write(*f); !s) {
      if (record_errors.fetch_add(1, std::memory_order_relaxed) == 0) LOG_ERROR("recording: %s", s.message().c_str());
    }
    record_ring.release(f);
  }
  if (Status s = recorder->close(); !s) LOG_ERROR("recording: %s", s.message().c_str());
  LOG_INFO("recording: %zu frames written to %s, %llu dropped", recorder->frames_written(), recorder->dir().c_str(),
           static_cast<unsigned long long>(record_drops.load(std::memory_order_relaxed)));
}

Pipeline::Pipeline(const Config& config, std::unique_ptr<hal::FrameSource> source)
    : Pipeline(config, std::move(source), perception::cues::cue_table()) {}

Pipeline::Pipeline(const Config& config, std::unique_ptr<hal::FrameSource> source,
                   std::span<const perception::cues::CueEntry> cues)
    : impl_(std::make_unique<Impl>(config, std::move(source), cues)) {}

Pipeline::~Pipeline() {
  request_stop();
  join();
}

Status Pipeline::start() {
  Impl& m = *impl_;
  m.start_ns = hal::mono_ns();
  if (!m.sched.config_was_valid()) return Status::error("[pipeline] stage budgets do not fit the frame budget");
  if (Status s = m.source->open(); !s) return Status::error("source: " + s.message());
  const hal::StereoCalibration& calib = m.source->calibration();
  auto maps = calib.rectification_maps();
  if (!maps) return Status::error("calibration: " + maps.message());
  m.maps = std::move(maps.value());
  const cv::Size size = m.source->frame_size();
  const bool truth = m.source->provides_truth();
  if (!m.maps.identity) m.rectified.allocate(size, false);
  if (Status s = init_people(m.people, m.cfg, calib, m.cue_table); !s) return s;
  if (!m.ring.init(static_cast<std::uint32_t>(m.cfg.pipeline.ring_buffers), size, truth))
    return Status::error("cannot allocate the frame ring");
  if (!m.cfg.record.dir.empty()) {
    auto w = drivers::RecordingWriter::create(m.cfg.record.dir, calib);
    if (!w) return Status::error("recording: " + w.message());
    m.recorder.emplace(std::move(w.value()));
    if (!m.record_ring.init(static_cast<std::uint32_t>(m.cfg.record.buffers), size, truth))
      return Status::error("cannot allocate the recorder ring");
  }
  if (Status s = m.source->start(); !s) return Status::error("source: " + s.message());
  m.write_snapshot(hal::mono_ns());  // STATUS answers before the first frame

  m.pipeline_thread = std::thread([&m] { m.pipeline_loop(); });
  if (m.recorder) m.record_thread = std::thread([&m] { m.record_loop(); });
  m.camera_thread = std::thread([&m] { m.camera_loop(); });
  return Status::ok();
}

void Pipeline::set_link(LinkThread* link) noexcept { impl_->link = link; }

void Pipeline::request_stop() noexcept { impl_->stop.store(true, std::memory_order_relaxed); }
void Pipeline::set_moving(bool moving) noexcept { impl_->moving.store(moving, std::memory_order_relaxed); }
bool Pipeline::moving() const noexcept { return impl_->moving.load(std::memory_order_relaxed); }

void Pipeline::join() {
  Impl& m = *impl_;
  if (m.camera_thread.joinable()) m.camera_thread.join();
  if (m.pipeline_thread.joinable()) m.pipeline_thread.join();
  if (m.record_thread.joinable()) m.record_thread.join();
  m.source->stop();
}

std::uint64_t Pipeline::heartbeat() const noexcept { return impl_->heartbeat.load(std::memory_order_relaxed); }
std::uint64_t Pipeline::processed() const noexcept { return impl_->processed.load(std::memory_order_relaxed); }
std::uint64_t Pipeline::deadline_misses() const noexcept {
  return impl_->deadline_misses.load(std::memory_order_relaxed);
}
bool Pipeline::finished() const noexcept { return impl_->finished.load(std::memory_order_acquire); }
bool Pipeline::source_lost() const noexcept {
  return finished() && impl_->ended_by_failure.load(std::memory_order_relaxed);
}
hal::SourceState Pipeline::source_state() const noexcept { return impl_->source->state(); }

void Pipeline::read_snapshot(StatusSnapshot& out) {
  out = impl_->snapshots.read();
  // What other threads keep is refreshed now, so a stalled pipeline (which
  // writes no snapshot) still shows a camera that runs, or one that stopped.
  Impl& m = *impl_;
  out.source_state = m.source->state();
  out.last_capture_mono_ns = m.last_capture_ns.load(std::memory_order_relaxed);
  const rt::FrameRingCounters c = m.ring.counters();
  out.captured = c.produced;
  out.dropped = c.dropped;
  out.skipped = c.skipped;
  out.processed = m.processed.load(std::memory_order_relaxed);
  out.source_counter_count = static_cast<std::uint32_t>(m.source->report_counters(out.source_counters));
}
bool Pipeline::pop_report(FrameReport& out) { return impl_->reports.try_pop(out); }

}  // namespace rapport::daemon
