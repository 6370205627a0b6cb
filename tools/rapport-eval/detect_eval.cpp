#include "detect_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "rapport/daemon/people_setup.hpp"
#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "rapport/perception/cues/cue_table.hpp"

namespace rapport::eval {

namespace syn = rapport::drivers::synthetic;
namespace perc = rapport::perception;
using ojson = nlohmann::ordered_json;

namespace {

double ratio(std::int64_t a, std::int64_t b) {
  return b > 0 ? static_cast<double>(a) / static_cast<double>(b) : std::nan("");
}

template <std::size_t N>
std::int64_t sum(const std::array<std::int64_t, N>& a) {
  std::int64_t s = 0;
  for (auto v : a) s += v;
  return s;
}

// JSON has no NaN: an undefined ratio (no cases) is null.
ojson num(double v) { return std::isfinite(v) ? ojson(std::round(v * 10000.0) / 10000.0) : ojson(nullptr); }

bool in_07_3(float d) { return d >= 0.7f && d < 3.0f; }

}  // namespace

float percentile(std::vector<float> v, double q) {
  if (v.empty()) return NAN;
  const auto k = static_cast<std::size_t>(std::min<double>(static_cast<double>(v.size()) - 1,
                                                           std::ceil(q * static_cast<double>(v.size())) - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

void PhaseCounts::add(const PhaseCounts& o) {
  frames += o.frames;
  expected += o.expected;
  found += o.found;
  raw_found += o.raw_found;
  accepted += o.accepted;
  accepted_true += o.accepted_true;
}

void DetectCounts::add(const DetectCounts& o) {
  frames += o.frames;
  learning_frames += o.learning_frames;
  for (std::size_t i = 0; i < kBands.size(); ++i) {
    expected[i] += o.expected[i];
    found[i] += o.found[i];
    raw_found[i] += o.raw_found[i];
    accepted[i] += o.accepted[i];
    accepted_true[i] += o.accepted_true[i];
    raw[i] += o.raw[i];
    raw_true[i] += o.raw_true[i];
  }
  expected_07_3 += o.expected_07_3;
  found_07_3 += o.found_07_3;
  raw_found_07_3 += o.raw_found_07_3;
  poster_raw += o.poster_raw;
  poster_accepted += o.poster_accepted;
  near_field.add(o.near_field);
  after_motion.add(o.after_motion);
  stage_ms.insert(stage_ms.end(), o.stage_ms.begin(), o.stage_ms.end());
  stereo_ms.insert(stereo_ms.end(), o.stereo_ms.begin(), o.stereo_ms.end());
  background_ms.insert(background_ms.end(), o.background_ms.begin(), o.background_ms.end());
  background_faces_ms.insert(background_faces_ms.end(), o.background_faces_ms.begin(), o.background_faces_ms.end());
  faces_ms.insert(faces_ms.end(), o.faces_ms.begin(), o.faces_ms.end());
  tests_ms.insert(tests_ms.end(), o.tests_ms.begin(), o.tests_ms.end());
}

Result<std::unique_ptr<perc::PeopleFrame>> make_people(const syn::Scenario& sc, const hal::StereoCalibration& calib,
                                                       const daemon::DetectionSettings& detection,
                                                       const daemon::TrackingSettings& tracking,
                                                       perc::PeopleDetector* shared, const daemon::CueSettings* cues) {
  using R = Result<std::unique_ptr<perc::PeopleFrame>>;
  // The scenario knows the camera's mount height; a robot's config would.
  daemon::DetectionSettings d = detection;
  perc::FaceDetectorConfig& faces = d.perception.faces;
  if (faces.camera_height_m > 0.f) faces.camera_height_m = static_cast<float>(sc.camera.height_m);
  auto people = std::make_unique<perc::PeopleFrame>();
  // The cues only when asked for: the detection and tracking scores do not need them.
  const auto table = cues ? perc::cues::cue_table() : std::span<const perc::cues::CueEntry>{};
  if (Status s = daemon::init_people(*people, d, tracking, cues ? *cues : daemon::CueSettings{}, calib, table, sc.fps,
                                     shared);
      !s)
    return R::error(s.message());
  return R(std::move(people));
}

namespace {

// The raw detector runs on a block of frames after the stage has run on all
// of them. Interleaved, its unbounded search evicted the stage's cascade and
// models from the cache before every frame, which inflated the stage's p99
// on detect_*: a cost the daemon, which runs no second detector, never pays.
// A block bounds the images held.
constexpr int kBlock = 256;

// What scoring the raw detector needs of a frame the stage has run on.
struct StagedFrame {
  hal::FrameTruth truth;  // the people; depth_m dropped (the renderer reuses it)
  std::vector<FaceTruth> faces;
  std::vector<cv::Rect> accepted;
  std::array<bool, hal::kMaxTruthPeople> accepted_person{};
  cv::Mat gray, depth;  // the stage's, the raw detector's input
  // For --explain: the stage's foreground and whether its window budget ran out.
  cv::Mat foreground;
  bool budget_exhausted = false;
  std::array<bool, hal::kMaxTruthPeople> candidate{};  // the stage's detector found a face there
  int frame = 0;
  std::array<std::array<float, 4>, hal::kMaxTruthPeople> learnt{};  // depth now, learnt z, sigma, validity
  PhaseCounts* phase = nullptr;                                     // the motion phase it counts in, if any
  std::vector<cv::Rect> posters;  // the face posters' image rectangles (the camera may pan)
};

void explain_rejections(int frame, const perc::DetectionFrame& d, const hal::FrameTruth& truth) {
  for (const perc::FaceReport& f : d.faces) {
    const int who = match_person(f.rect, truth);
    if (who < 0 || f.outcome == perc::FaceOutcome::Accepted || f.outcome == perc::FaceOutcome::Known) continue;
    const hal::PersonTruth& p = truth.people[static_cast<std::size_t>(who)];
    const perc::ProjectionMeasures& m = f.measures;
    std::fprintf(stderr,
                 "frame %d person %d at %.2f m (visible %.2f): %s, Z %.2f; fg %.2f stereo %.2f free %.2f -> %.2f; "
                 "diff %.2f sd %.2f -> %.2f\n",
                 frame, p.id, static_cast<double>(p.distance_m), static_cast<double>(p.visible_fraction),
                 perc::to_string(f.outcome), static_cast<double>(f.depth_m), static_cast<double>(m.foreground_ratio),
                 static_cast<double>(m.stereo_ratio), static_cast<double>(m.non_occluded_ratio),
                 static_cast<double>(f.verdict.visible_person), static_cast<double>(m.average_difference_m),
                 static_cast<double>(m.depth_sd_m), static_cast<double>(f.verdict.similar_depth));
  }
}

// Scores the accepted people and keeps what score_raw needs. A second
// acceptance of the same person is a false positive. No depth: counted in the
// nearest band.
StagedFrame stage_frame(const perc::DetectionFrame& d, const hal::FrameTruth& truth,
                        const hal::StereoCalibration& calib, const perc::PeopleDetector& det, PhaseCounts* phase,
                        DetectCounts& c) {
  StagedFrame f;
  f.phase = phase;
  f.truth = truth;
  f.truth.depth_m = cv::Mat();
  f.faces = faces_in(truth, calib);
  for (const perc::FaceReport& r : d.faces) {
    if (r.outcome != perc::FaceOutcome::Accepted) continue;
    f.accepted.push_back(r.rect);
    const int who = match_person(r.rect, truth);
    const auto band = static_cast<std::size_t>(std::max(0, band_of(r.depth_m)));
    ++c.accepted[band];
    if (f.phase) ++f.phase->accepted;
    if (who >= 0 && !f.accepted_person[static_cast<std::size_t>(who)]) {
      f.accepted_person[static_cast<std::size_t>(who)] = true;
      ++c.accepted_true[band];
      if (f.phase) ++f.phase->accepted_true;
    }
  }
  for (const perc::FaceReport& r : d.faces)
    if (const int who = match_person(r.rect, truth); who >= 0) f.candidate[static_cast<std::size_t>(who)] = true;
  f.gray = det.gray().clone();
  f.depth = det.depth().clone();
  f.foreground = det.foreground().clone();
  f.budget_exhausted = det.faces().stats().budget_exhausted;
  // The learnt depth at each true face's centre, for --explain.
  for (const FaceTruth& ft : f.faces) {
    const cv::Point centre(ft.rect.x + ft.rect.width / 2, ft.rect.y + ft.rect.height / 2);
    const auto b = det.background().depth_at(centre.x, centre.y);
    const bool inside = centre.x >= 0 && centre.y >= 0 && centre.x < det.depth().cols && centre.y < det.depth().rows;
    const float z = inside ? det.depth().at<float>(centre) : NAN;
    f.learnt[static_cast<std::size_t>(ft.person)] = {z, b.z, b.sigma, b.validity};
  }
  return f;
}

// The raw detector on one staged frame, the face posters, and recall.
void score_raw(const StagedFrame& f, perc::FaceDetector& raw_detector, bool explain, DetectCounts& c) {
  std::array<bool, hal::kMaxTruthPeople> raw_person{};
  for (const perc::FaceCandidate& r : raw_detector.detect(f.gray, f.depth, cv::Mat())) {
    const int who = match_person(r.rect, f.truth);
    const auto band = static_cast<std::size_t>(std::max(0, band_of(perc::face_depth(r.rect, f.depth))));
    ++c.raw[band];
    if (who >= 0 && !raw_person[static_cast<std::size_t>(who)]) {
      raw_person[static_cast<std::size_t>(who)] = true;
      ++c.raw_true[band];
    }
    if (who >= 0) continue;
    // A face on a poster: rejected unless the stage accepted a face there.
    const cv::Point centre(r.rect.x + r.rect.width / 2, r.rect.y + r.rect.height / 2);
    for (const cv::Rect& p : f.posters) {
      if (!p.contains(centre)) continue;
      ++c.poster_raw;
      for (const cv::Rect& a : f.accepted)
        if (iou(a, r.rect) > 0.3) {
          ++c.poster_accepted;
          break;
        }
      break;
    }
  }
  for (const FaceTruth& ft : f.faces) {
    if (!ft.expected()) continue;
    const int band = band_of(ft.distance_m);
    if (band < 0) continue;
    const auto b = static_cast<std::size_t>(band);
    const bool found = f.accepted_person[static_cast<std::size_t>(ft.person)];
    const bool raw_found = raw_person[static_cast<std::size_t>(ft.person)];
    ++c.expected[b];
    c.found[b] += found;
    c.raw_found[b] += raw_found;
    if (explain && raw_found && !found && !f.candidate[static_cast<std::size_t>(ft.person)]) {
      const cv::Rect r = ft.rect & cv::Rect(0, 0, f.foreground.cols, f.foreground.rows);
      const double fg = r.area() ? static_cast<double>(cv::countNonZero(f.foreground(r))) / r.area() : 0.0;
      const auto& l = f.learnt[static_cast<std::size_t>(ft.person)];
      std::fprintf(stderr,
                   "frame %d person %d at %.2f m: no candidate; foreground %.2f of the face; at its centre depth %.2f, "
                   "learnt %.2f sd %.2f valid %.2f%s\n",
                   f.frame, f.truth.people[static_cast<std::size_t>(ft.person)].id, static_cast<double>(ft.distance_m),
                   fg, static_cast<double>(l[0]), static_cast<double>(l[1]), static_cast<double>(l[2]),
                   static_cast<double>(l[3]), f.budget_exhausted ? ", window budget exhausted" : "");
    }
    if (f.phase) {
      ++f.phase->expected;
      f.phase->found += found;
      f.phase->raw_found += raw_found;
    }
    if (in_07_3(ft.distance_m)) {
      ++c.expected_07_3;
      c.found_07_3 += found;
      c.raw_found_07_3 += raw_found;
    }
  }
}

}  // namespace

Result<DetectCounts> evaluate_detect(const std::string& path, const DetectOptions& opt) {
  auto sc = syn::load_scenario(path);
  if (!sc) return Result<DetectCounts>::error(sc.message());
  syn::SyntheticOptions so;
  so.pacing = syn::Pacing::AsFastAsPossible;
  so.seed = opt.seed;
  syn::SyntheticSource src(sc.value(), so);
  if (Status s = src.open(); !s) return Result<DetectCounts>::error(path + ": " + s.message());
  const hal::StereoCalibration& calib = src.calibration();

  daemon::TrackingSettings no_tracking;
  no_tracking.enabled = false;  // the stage alone: every face is new
  auto made = make_people(sc.value(), calib, opt.settings, no_tracking);
  if (!made) return Result<DetectCounts>::error(path + ": " + made.message());
  perc::PeopleFrame& people = *made.value();
  const perc::PeopleDetector& det = people.detector();
  const perc::DetectionConfig& dc = det.config();
  perc::UnboundedBudget budget;

  // "Raw": the face detector alone, as the thesis' OpenCV detector ran --
  // the same cascade and depth/height gates, but no foreground gate and no
  // FST1/FST2. What it finds and the stage rejects is what the tests earn.
  // Nor the window budget: the detector alone searches every window.
  perc::FaceDetectorConfig raw_cfg = dc.faces;
  raw_cfg.max_windows = 0;
  perc::FaceDetector raw_detector;
  if (Status s = raw_detector.init(raw_cfg, calib.image_size, calib.fx, calib.cy); !s)
    return Result<DetectCounts>::error(path + ": " + s.message());
  hal::StereoFrame frame;
  frame.allocate(calib.image_size, true);
  DetectCounts c;
  const int n = opt.max_frames > 0 ? std::min(opt.max_frames, sc.value().frame_count()) : sc.value().frame_count();
  std::vector<StagedFrame> block;
  block.reserve(static_cast<std::size_t>(std::min(n, kBlock)));
  bool moved = false;
  for (int i = 0; i < n; ++i) {
    if (src.render(static_cast<std::uint64_t>(i), frame) != hal::GrabStatus::Ok)
      return Result<DetectCounts>::error(path + ": rendering failed at frame " + std::to_string(i));
    play_controller(frame.truth, people.detector());
    const perc::FrameResult& r = people.run(frame, budget);
    if (!r.detected) return Result<DetectCounts>::error(path + ": detection failed at frame " + std::to_string(i));
    const perc::DetectionFrame& d = r.detection;
    PhaseCounts* phase = nullptr;
    if (d.foreground == perc::ForegroundKind::NearField) {
      moved = true;
      phase = &c.near_field;
    } else if (moved) {
      phase = &c.after_motion;
    }
    if (phase && d.foreground != perc::ForegroundKind::Learning) ++phase->frames;
    if (d.foreground != perc::ForegroundKind::Learning) {
      ++c.frames;
      const perc::DetectionTimings& t = d.timings;
      c.stage_ms.push_back(t.convert_ms + t.stereo_ms + t.background_ms + t.background_faces_ms + t.faces_ms +
                           t.tests_ms);
      c.stereo_ms.push_back(t.stereo_ms);
      c.background_ms.push_back(t.background_ms);
      c.background_faces_ms.push_back(t.background_faces_ms);
      c.faces_ms.push_back(t.faces_ms);
      c.tests_ms.push_back(t.tests_ms);
      if (opt.explain) explain_rejections(i, d, frame.truth);
      if (opt.explain && d.background_faces > 0)
        std::fprintf(stderr, "frame %d: %d of %d faces in the background unlearnt\n", i, d.unlearnt,
                     d.background_faces);
      block.push_back(stage_frame(d, frame.truth, calib, det, phase, c));
      block.back().posters = face_poster_rects(sc.value(), calib, frame.truth.camera_pan_deg);
      block.back().frame = i;
    } else {
      ++c.learning_frames;
    }
    if (static_cast<int>(block.size()) == kBlock || (i + 1 == n && !block.empty())) {
      for (const StagedFrame& f : block) score_raw(f, raw_detector, opt.explain, c);
      block.clear();
    }
  }
  return c;
}

ojson to_json(const DetectCounts& c) {
  ojson j = ojson::object();
  j["frames"] = c.frames;
  j["learning_frames"] = c.learning_frames;
  j["precision"] = num(ratio(sum(c.accepted_true), sum(c.accepted)));
  j["recall"] = num(ratio(sum(c.found), sum(c.expected)));
  j["raw_precision"] = num(ratio(sum(c.raw_true), sum(c.raw)));
  j["raw_recall"] = num(ratio(sum(c.raw_found), sum(c.expected)));
  j["recall_07_3m"] = num(ratio(c.found_07_3, c.expected_07_3));
  j["raw_recall_07_3m"] = num(ratio(c.raw_found_07_3, c.expected_07_3));
  j["recall_ratio_07_3m"] = num(ratio(c.found_07_3, c.raw_found_07_3));
  ojson bands = ojson::array();
  for (std::size_t i = 0; i < kBands.size(); ++i) {
    ojson b = ojson::object();
    b["band_m"] = kBands[i].name;
    b["faces"] = c.expected[i];
    b["precision"] = num(ratio(c.accepted_true[i], c.accepted[i]));
    b["recall"] = num(ratio(c.found[i], c.expected[i]));
    b["raw_precision"] = num(ratio(c.raw_true[i], c.raw[i]));
    b["raw_recall"] = num(ratio(c.raw_found[i], c.expected[i]));
    bands.push_back(std::move(b));
  }
  j["bands"] = std::move(bands);
  auto phase = [](const PhaseCounts& p) {
    return ojson{{"frames", p.frames},
                 {"faces", p.expected},
                 {"precision", num(ratio(p.accepted_true, p.accepted))},
                 {"recall", num(ratio(p.found, p.expected))},
                 {"raw_recall", num(ratio(p.raw_found, p.expected))}};
  };
  j["motion"] = {{"near_field", phase(c.near_field)}, {"after", phase(c.after_motion)}};
  j["poster_detections"] = c.poster_raw;
  j["poster_rejection"] = num(ratio(c.poster_raw - c.poster_accepted, c.poster_raw));
  j["accepted"] = sum(c.accepted);
  j["raw_detections"] = sum(c.raw);
  j["stage_ms_p50"] = num(static_cast<double>(percentile(c.stage_ms, 0.50)));
  j["stage_ms_p99"] = num(static_cast<double>(percentile(c.stage_ms, 0.99)));
  j["stage_ms_p99_parts"] = {{"stereo", num(static_cast<double>(percentile(c.stereo_ms, 0.99)))},
                             {"background", num(static_cast<double>(percentile(c.background_ms, 0.99)))},
                             {"background_faces", num(static_cast<double>(percentile(c.background_faces_ms, 0.99)))},
                             {"faces", num(static_cast<double>(percentile(c.faces_ms, 0.99)))},
                             {"tests", num(static_cast<double>(percentile(c.tests_ms, 0.99)))}};
  return j;
}

void print_header() {
  std::printf("%-26s %6s %6s %6s %6s %6s %9s %7s %7s\n", "scenario", "frames", "prec", "recall", "rawP", "rawR",
              "R/raw0.7-3", "poster", "p99 ms");
}

void print_table(const std::string& name, const DetectCounts& c) {
  const double poster = ratio(c.poster_raw - c.poster_accepted, c.poster_raw);
  std::printf("%-26s %6lld %6.3f %6.3f %6.3f %6.3f %9.3f %7.3f %7.2f\n", name.c_str(), static_cast<long long>(c.frames),
              ratio(sum(c.accepted_true), sum(c.accepted)), ratio(sum(c.found), sum(c.expected)),
              ratio(sum(c.raw_true), sum(c.raw)), ratio(sum(c.raw_found), sum(c.expected)),
              ratio(c.found_07_3, c.raw_found_07_3), poster, static_cast<double>(percentile(c.stage_ms, 0.99)));
}

}  // namespace rapport::eval
