#include "track_eval.hpp"
#include "truth.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include <opencv2/core/utility.hpp>

#include "detect_eval.hpp"
#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "rapport/perception/baselines/baseline_tracker.hpp"
#include "rapport/perception/fuzzy/fcl.hpp"
#include "rapport/perception/people/person_tests.hpp"
#include "rapport/perception/tracking/people_tracker.hpp"

namespace rapport::eval {

namespace syn = rapport::drivers::synthetic;
namespace perc = rapport::perception;
using ojson = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

namespace {

float ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<float, std::milli>(b - a).count();
}

ojson num(double v, double scale = 1000.0) {
  return std::isfinite(v) ? ojson(std::round(v * scale) / scale) : ojson(nullptr);
}

std::uint64_t seed_of(int s) {
  return 0x9e3779b97f4a7c15ull * static_cast<std::uint64_t>(s + 1) ^ 0x5851f42d4c957f2dull;
}

// What every instance shares on a frame: the detection stage's first half.
struct Shared {
  const hal::StereoFrame* frame;
  const cv::Mat* bgr;
  std::span<const cv::Rect> faces;
};

// Unbounded, as the instances run: every tracker gets its particles. Keeps
// each tracker step's time.
class StepTimes final : public perc::UnboundedBudget {
 public:
  explicit StepTimes(std::vector<float>& out) : out_(out) {}
  std::int64_t end(Part part, int index) noexcept override {
    const std::int64_t ns = UnboundedBudget::end(part, index);
    if (part == Part::Track) out_.push_back(static_cast<float>(static_cast<double>(ns) / 1e6));
    return ns;
  }

 private:
  std::vector<float>& out_;
};

// One seed's tracker with its own occlusion map and scorer.
class Instance {
 public:
  virtual ~Instance() = default;
  // Runs the trackers on the frame, verifies the faces against them and
  // starts new tracks; appends step times; returns the tracks.
  virtual void frame(const Shared& f, perc::PeopleDetector& det, std::vector<float>& step_ms,
                     std::vector<TrackedHead>& out) = 0;
  TrackScorer scorer;
  perc::OcclusionMap occlusion;
};

class FlpfInstance final : public Instance {
 public:
  Status init(const TrackOptions& opt, const syn::Scenario& sc, const hal::StereoCalibration& calib,
              perc::PeopleDetector& det, int seed) {
    trace_ = opt.trace_seed == seed;
    daemon::TrackingSettings tracking = opt.tracking;
    tracking.perception.flpf.seed = seed_of(seed);
    tracking.perception.probabilistic.seed = seed_of(seed);
    if (opt.tracker == "pf") tracking.perception.method = perc::TrackingConfig::Method::Probabilistic;
    auto made = make_people(sc, calib, opt.detection, tracking, &det);
    if (!made) return Status::error(made.message());
    people_ = std::move(made.value());
    return Status::ok();
  }
  void frame(const Shared& f, perc::PeopleDetector&, std::vector<float>& step_ms,
             std::vector<TrackedHead>& out) override {
    out.clear();
    StepTimes budget(step_ms);
    // What the daemon reports: the tracks this frame supported.
    const perc::FrameResult& r = people_->run_after_detection(*f.frame, f.faces, budget);
    for (const hal::Person& p : r.people.view())
      out.push_back({p.id, cv::Point2f(p.head_px[0], p.head_px[1]), static_cast<float>(p.face_rect[2])});
    if (trace_)
      for (const perc::Track& t : people_->tracker()->tracks())
        if (t.active)
          std::fprintf(stderr, "track %d head %.1f %.1f depth %.2f w %d conf %.2f lost %d faces %zu\n", t.id,
                       static_cast<double>(t.head_px.x), static_cast<double>(t.head_px.y),
                       static_cast<double>(t.depth_m), t.face_rect.width, static_cast<double>(t.confidence),
                       t.lost_frames, f.faces.size());
  }

 private:
  std::unique_ptr<perc::PeopleFrame> people_;
  bool trace_ = false;
};

class BaselineInstance final : public Instance {
 public:
  Status init(const TrackOptions& opt, const hal::StereoCalibration& calib, int seed) {
    kind_ = opt.tracker;
    calib_ = calib;
    body_ = opt.detection.perception.body;
    max_people_ = opt.tracking.perception.max_people;
    config_.nummiaro.seed = seed_of(seed);
    if (Status s = quantiser_.init(calib.image_size, config_.nummiaro.bins); !s) return s;
    return occlusion.init(calib.image_size, opt.detection.perception.silhouette, calib);
  }
  void frame(const Shared& f, perc::PeopleDetector& det, std::vector<float>& step_ms,
             std::vector<TrackedHead>& out) override {
    occlusion.clear();
    out.clear();
    if (kind_ == "nummiaro") (void)quantiser_.quantise(*f.bgr);
    const perc::BaselineInputs in{f.bgr, &quantiser_.bins()};
    const cv::Size size = calib_.image_size;
    positions_.clear();
    for (Slot& s : slots_) {
      if (!s.tracker) continue;
      const Clock::time_point t0 = Clock::now();
      const perc::BaselineEstimate e = s.tracker->update(in);
      step_ms.push_back(ms_between(t0, Clock::now()));
      if (e.ok) s.estimate = e;
      const float m = 0.5f * static_cast<float>(s.estimate.face_rect.width);
      const cv::Point2f h = s.estimate.head_px;
      if (h.x < -m || h.y < -m || h.x > static_cast<float>(size.width) + m ||
          h.y > static_cast<float>(size.height) + m) {
        s.tracker.reset();  // left the image: the only end a baseline has
        continue;
      }
      // Its 3D head, for distNewFace: the baselines know no depth, the stage does.
      const float z = perc::face_depth(s.estimate.face_rect, det.depth());
      if (std::isfinite(z)) positions_.push_back(perc::back_project(h, perc::head_centre_depth(z, body_), calib_));
    }
    const perc::DetectionFrame& d = det.verify(f.faces, det.depth(), det.foreground(), det.foreground_kind(), occlusion,
                                               positions_);
    for (const perc::FaceReport& r : d.faces) {
      if (r.outcome != perc::FaceOutcome::Accepted) continue;
      const auto live = std::count_if(slots_.begin(), slots_.end(), [](const Slot& s) { return s.tracker != nullptr; });
      if (live >= max_people_) break;
      auto t = perc::make_baseline_tracker(kind_, config_);
      if (!t) continue;
      if (!t.value()->start(in, r.rect, r.head_px)) continue;
      auto free_slot = std::find_if(slots_.begin(), slots_.end(), [](const Slot& s) { return s.tracker == nullptr; });
      if (free_slot == slots_.end()) free_slot = slots_.insert(slots_.end(), Slot{});
      free_slot->tracker = std::move(t.value());
      free_slot->id = next_id_++;
      free_slot->estimate = {true, r.rect, r.head_px};
    }
    for (const Slot& s : slots_)
      if (s.tracker) out.push_back({s.id, s.estimate.head_px, static_cast<float>(s.estimate.face_rect.width)});
  }

 private:
  struct Slot {
    std::unique_ptr<perc::BaselineTracker> tracker;
    int id = 0;
    perc::BaselineEstimate estimate{};
  };
  std::string kind_;
  hal::StereoCalibration calib_;
  perc::BodyModel body_;
  perc::BaselineConfig config_;
  perc::HsvQuantiser quantiser_;
  std::vector<Slot> slots_;
  std::vector<cv::Point3f> positions_;
  int max_people_ = 4;
  int next_id_ = 1;
};

}  // namespace

bool is_stochastic(const std::string& tracker) noexcept {
  return tracker == "flpf" || tracker == "pf" || tracker == "nummiaro";
}

void TrackRun::add(const TrackRun& o) {
  if (per_seed.size() < o.per_seed.size()) per_seed.resize(o.per_seed.size());
  for (std::size_t i = 0; i < o.per_seed.size(); ++i) {
    per_seed[i].add(o.per_seed[i]);
    per_seed[i].update_rmse();
  }
  step_ms.insert(step_ms.end(), o.step_ms.begin(), o.step_ms.end());
  frame_ms.insert(frame_ms.end(), o.frame_ms.begin(), o.frame_ms.end());
  frames += o.frames;
}

Result<TrackRun> evaluate_track(const std::string& path, const TrackOptions& opt) {
  using R = Result<TrackRun>;
  if (std::find_if(std::begin(kTrackers), std::end(kTrackers), [&](const char* k) { return opt.tracker == k; }) ==
      std::end(kTrackers))
    return R::error("unknown tracker '" + opt.tracker + "' (flpf, pf, nummiaro, camshift, csrt, kcf)");
  auto sc = syn::load_scenario(path);
  if (!sc) return R::error(sc.message());
  syn::SyntheticOptions so;
  so.pacing = syn::Pacing::AsFastAsPossible;
  so.seed = opt.scene_seed;
  syn::SyntheticSource src(sc.value(), so);
  if (Status s = src.open(); !s) return R::error(path + ": " + s.message());
  const hal::StereoCalibration& calib = src.calibration();
  daemon::TrackingSettings no_tracking;
  no_tracking.enabled = false;  // the front: the detection stage's first half, shared
  auto made = make_people(sc.value(), calib, opt.detection, no_tracking);
  if (!made) return R::error(path + ": " + made.message());
  perc::PeopleDetector& det = made.value()->detector();
  cv::setNumThreads(1);  // as the pipeline runs: one core, and timings per tracker mean that

  const int seeds = is_stochastic(opt.tracker) ? std::max(opt.seeds, 1) : 1;
  std::vector<std::unique_ptr<Instance>> inst;
  for (int s = 0; s < seeds; ++s) {
    if (opt.tracker == "flpf" || opt.tracker == "pf") {
      auto i = std::make_unique<FlpfInstance>();
      if (Status st = i->init(opt, sc.value(), calib, det, s); !st) return R::error(path + ": " + st.message());
      inst.push_back(std::move(i));
    } else {
      auto i = std::make_unique<BaselineInstance>();
      if (Status st = i->init(opt, calib, s); !st) return R::error(path + ": " + st.message());
      inst.push_back(std::move(i));
    }
  }

  hal::StereoFrame frame;
  frame.allocate(calib.image_size, true);
  std::vector<cv::Rect> faces;
  std::vector<TruthHead> truth;
  std::vector<TrackedHead> tracks;
  TrackRun run;
  const int n = opt.max_frames > 0 ? std::min(opt.max_frames, sc.value().frame_count()) : sc.value().frame_count();
  for (int i = 0; i < n; ++i) {
    if (src.render(static_cast<std::uint64_t>(i), frame) != hal::GrabStatus::Ok)
      return R::error(path + ": rendering failed at frame " + std::to_string(i));
    play_controller(frame.truth, det);
    if (Status s = det.prepare(frame.left, frame.right); !s) return R::error(s.message());
    const std::span<const cv::Rect> found = det.find_faces();
    faces.assign(found.begin(), found.end());  // verify() below reuses the detector's own arrays
    truth.clear();
    for (int p = 0; p < frame.truth.count; ++p) {
      const hal::PersonTruth& t = frame.truth.people[static_cast<std::size_t>(p)];
      truth.push_back({t.id, t.head_px, static_cast<float>(t.face_rect.width),
                       t.in_view && t.visible_fraction >= 0.3f});
    }
    ++run.frames;
    if (opt.trace_seed >= 0) {
      for (const cv::Rect& r : faces)
        std::fprintf(stderr, "frame %d face %d %d %d %d\n", i, r.x, r.y, r.width, r.height);
      for (int p = 0; p < frame.truth.count; ++p) {
        const cv::Rect& r = frame.truth.people[static_cast<std::size_t>(p)].face_rect;
        std::fprintf(stderr, "frame %d truthface %d %d %d %d\n", i, r.x, r.y, r.width, r.height);
      }
    }
    if (opt.trace_seed >= 0)
      for (const TruthHead& t : truth)
        std::fprintf(stderr, "frame %d truth %d head %.1f %.1f w %.0f vis %d\n", i, t.person,
                     static_cast<double>(t.head_px.x), static_cast<double>(t.head_px.y),
                     static_cast<double>(t.face_width_px), t.visible);
    const Shared shared{&frame, &frame.right, faces};
    for (auto& k : inst) {
      const std::size_t before = run.step_ms.size();
      k->frame(shared, det, run.step_ms, tracks);
      float sum = 0.f;
      for (std::size_t j = before; j < run.step_ms.size(); ++j) sum += run.step_ms[j];
      if (run.step_ms.size() > before) run.frame_ms.push_back(sum);
      k->scorer.add_frame(truth, tracks);
    }
  }
  for (auto& k : inst) run.per_seed.push_back(k->scorer.result());
  return run;
}

ojson to_json(const TrackRun& run) {
  const SeedSummary s = summarize_seeds(run.per_seed);
  ojson j = ojson::object();
  const auto mean = [&](const char* key) {
    for (const auto& [k, v] : s.metrics)
      if (k == key) return v.mean;
    return std::nan("");
  };
  j["rmse_px"] = num(mean("rmse_px"));
  j["size_rmse_px"] = num(mean("size_rmse_px"));
  j["id_switches"] = num(mean("id_switches"));
  j["lost_frames"] = num(mean("lost_frames"));
  j["ms_per_tracker_p50"] = num(static_cast<double>(percentile(run.step_ms, 0.5)));
  j["ms_per_tracker_p99"] = num(static_cast<double>(percentile(run.step_ms, 0.99)));
  j["ms_all_trackers_p99"] = num(static_cast<double>(percentile(run.frame_ms, 0.99)));
  j["frames"] = run.frames;
  j["seeds"] = to_json(s);
  return j;
}

void print_track_header(const std::string& tracker) {
  std::printf("tracker %s\n%-26s %7s %9s %8s %9s %8s %8s %8s %9s\n", tracker.c_str(), "scenario", "frames", "rmse_px",
              "size_px", "switches", "lost", "ms_p50", "ms_p99", "all_p99");
}

void print_track_row(const std::string& name, const TrackRun& run) {
  const ojson j = to_json(run);
  const auto v = [&](const char* k) { return j[k].is_null() ? std::nan("") : j[k].get<double>(); };
  std::printf("%-26s %7lld %9.2f %8.2f %9.2f %8.1f %8.3f %8.3f %9.3f\n", name.c_str(),
              static_cast<long long>(run.frames), v("rmse_px"), v("size_rmse_px"), v("id_switches"), v("lost_frames"),
              v("ms_per_tracker_p50"), v("ms_per_tracker_p99"), v("ms_all_trackers_p99"));
}

}  // namespace rapport::eval
