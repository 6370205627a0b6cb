#include "cues_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "detect_eval.hpp"
#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "rapport/perception/cues/cue_table.hpp"
#include "rapport/perception/learning/face_model.hpp"
#include "score_oracle.hpp"
#include "truth.hpp"

namespace rapport::eval {

namespace syn = rapport::drivers::synthetic;
namespace perc = rapport::perception;
using ojson = nlohmann::ordered_json;

void CuesCounts::add(const CuesCounts& o) {
  frames += o.frames;
  matched += o.matched;
  unseen += o.unseen;
  for (std::size_t t = 0; t < 3; ++t)
    for (std::size_t c = 0; c < 3; ++c) confusion[t][c] += o.confusion[t][c];
  yaw_abs_sum += o.yaw_abs_sum;
  pitch_abs_sum += o.pitch_abs_sum;
  smile_right += o.smile_right;
  scored += o.scored;
  interest_abs_sum += o.interest_abs_sum;
  hr_abs_sum += o.hr_abs_sum;
  non_occluded_abs_sum += o.non_occluded_abs_sum;
  top_frames += o.top_frames;
  top_agree += o.top_agree;
  ghr_pairs += o.ghr_pairs;
  ghr_abs_sum += o.ghr_abs_sum;
  arms.add(o.arms);
  cues_ms.insert(cues_ms.end(), o.cues_ms.begin(), o.cues_ms.end());
  head_motion.add(o.head_motion);
}

std::int64_t CuesCounts::pose_right() const noexcept { return confusion[0][0] + confusion[1][1] + confusion[2][2]; }

namespace {

// The scored truth face nearest the person's head, or nullptr.
const FaceTruth* match(const hal::Person& p, const hal::FrameTruth& truth, const std::vector<FaceTruth>& faces) {
  const FaceTruth* best = nullptr;
  float best_d = 0.f;
  for (const FaceTruth& f : faces) {
    const hal::PersonTruth& t = truth.people[static_cast<std::size_t>(f.person)];
    const float d = std::hypot(p.head_px[0] - t.head_px.x, p.head_px[1] - t.head_px.y);
    if (d <= 0.5f * static_cast<float>(f.rect.width) && (!best || d < best_d)) {
      best = &f;
      best_d = d;
    }
  }
  return best;
}

void score(const hal::People& people, const hal::FrameTruth& truth, const hal::StereoCalibration& calib,
           CuesCounts& c) {
  std::vector<FaceTruth> faces;
  for (const FaceTruth& f : faces_in(truth, calib))
    if (f.rect.width >= kMinFacePx && f.face_visible >= 0.7f && f.in_image >= 0.7f) faces.push_back(f);
  bool any = false;
  for (const hal::Person& p : people.view()) {
    const FaceTruth* f = match(p, truth, faces);
    if (!f) continue;
    any = true;
    const hal::PersonTruth& t = truth.people[static_cast<std::size_t>(f->person)];
    ++c.matched;
    if (p.head_pose < 0) {
      ++c.unseen;
      continue;
    }
    const SeenPose seen = seen_pose(t);
    const int bin = perc::learning::pose_class(seen.yaw_deg, seen.pitch_deg);
    ++c.confusion[static_cast<std::size_t>(bin)][static_cast<std::size_t>(p.head_pose)];
    c.yaw_abs_sum += std::fabs(static_cast<double>(p.yaw_deg) - seen.yaw_deg);
    c.pitch_abs_sum += std::fabs(static_cast<double>(p.pitch_deg) - seen.pitch_deg);
    c.smile_right += (p.smile > 0.5f) == t.smile ? 1 : 0;
  }
  c.frames += any ? 1 : 0;
}

// One frame whose top person by HR is not the oracle's, for --explain: per
// person, track id, truth index, distance, HR published / oracle, the
// published AverageFrontalFace, AmountNonOccluded and AI against the truth's,
// and each arm's degrees (raised, extended, moving raised, moving extended).
void explain_top(const hal::People& people, const hal::FrameTruth& truth, const ScoreOracle& oracle, int frame) {
  std::fprintf(stderr, "top person differs, frame %d:", frame);
  for (const hal::Person& p : people.view()) {
    const int t = person_at({p.head_px[0], p.head_px[1]}, truth);
    if (t < 0 || !oracle.at(t).valid) continue;
    const OracleScores& o = oracle.at(t);
    std::fprintf(stderr,
                 "\n  id %d (truth %d) %.1f m: HR %.2f / %.2f, AFF %.1f, non-occluded %.2f / %.2f, AI %.2f / %.2f",
                 p.id, t, static_cast<double>(p.distance_m), static_cast<double>(p.human_response), o.response.hr,
                 static_cast<double>(p.average_frontal_face), 1.0 - static_cast<double>(p.occluded_fraction),
                 static_cast<double>(truth.people[static_cast<std::size_t>(t)].visible_fraction),
                 static_cast<double>(p.arms_information), o.arms);
    for (const hal::ArmReport& a : p.arms)
      std::fprintf(stderr, " [%.2f %.2f %.2f %.2f]", static_cast<double>(a.raised), static_cast<double>(a.extended),
                   static_cast<double>(a.moving_raised), static_cast<double>(a.moving_extended));
  }
  std::fprintf(stderr, "\n");
}

void score_scores(const hal::People& people, const hal::FrameTruth& truth, const ScoreOracle& oracle, int frame,
                  bool explain, CuesCounts& c) {
  struct Pair {
    double published, oracle;
  };
  std::array<Pair, hal::kMaxPeople> pairs{};
  std::size_t n = 0;
  for (const hal::Person& p : people.view()) {
    const int t = person_at({p.head_px[0], p.head_px[1]}, truth);
    if (t < 0 || !oracle.at(t).valid) continue;
    const OracleScores& o = oracle.at(t);
    ++c.scored;
    c.interest_abs_sum += std::fabs(static_cast<double>(p.interest) - o.interest);
    c.hr_abs_sum += std::fabs(static_cast<double>(p.human_response) - o.response.hr);
    c.non_occluded_abs_sum +=
        std::fabs(1.0 - static_cast<double>(p.occluded_fraction) -
                  static_cast<double>(truth.people[static_cast<std::size_t>(t)].visible_fraction));
    pairs[n++] = {static_cast<double>(p.human_response), o.response.hr};
  }
  if (n < 2) return;
  std::size_t top = 0, mine = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (pairs[i].oracle > pairs[top].oracle) top = i;
    if (pairs[i].published > pairs[mine].published) mine = i;
  }
  double second = -1.0;
  for (std::size_t i = 0; i < n; ++i)
    if (i != top) second = std::max(second, pairs[i].oracle);
  if (pairs[top].oracle - second <= kTopGap) return;
  if (explain && mine != top) explain_top(people, truth, oracle, frame);
  ++c.top_frames;
  c.top_agree += mine == top ? 1 : 0;
}

double p99(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(0.99 * static_cast<double>(v.size() - 1))];
}

// Sums of HR per activity and truth person, published and oracle, over the
// frames the person was published and matched in.
struct GhrSums {
  std::array<double, hal::kMaxTruthPeople> published{}, oracle{};
  std::array<std::int64_t, hal::kMaxTruthPeople> frames{};
};

void add_ghr(const hal::People& people, const hal::FrameTruth& truth, const ScoreOracle& oracle, GhrSums& g) {
  for (const hal::Person& p : people.view()) {
    const int t = person_at({p.head_px[0], p.head_px[1]}, truth);
    if (t < 0 || !oracle.at(t).valid) continue;
    const auto k = static_cast<std::size_t>(t);
    g.published[k] += static_cast<double>(p.human_response);
    g.oracle[k] += oracle.at(t).response.hr;
    ++g.frames[k];
  }
}

ojson num(double v, double scale = 1000.0) {
  return std::isfinite(v) ? ojson(std::round(v * scale) / scale) : ojson(nullptr);
}

double ratio(double a, double b) { return b > 0 ? a / b : std::numeric_limits<double>::quiet_NaN(); }

}  // namespace

Result<CuesCounts> evaluate_cues(const std::string& path, const CuesOptions& opt) {
  using R = Result<CuesCounts>;
  auto sc = syn::load_scenario(path);
  if (!sc) return R::error(sc.message());
  syn::SyntheticOptions so;
  so.pacing = syn::Pacing::AsFastAsPossible;
  so.seed = opt.seed;
  syn::SyntheticSource src(sc.value(), so);
  if (Status s = src.open(); !s) return R::error(path + ": " + s.message());
  const hal::StereoCalibration& calib = src.calibration();
  const daemon::Config& cfg = opt.config;
  auto made = make_people(sc.value(), calib, cfg.detection, cfg.tracking, nullptr, &cfg.cues);
  if (!made) return R::error(path + ": " + made.message());
  perc::PeopleFrame& people = *made.value();
  ScoreOracle oracle;
  if (Status s = oracle.init(cfg.detection.fuzzy_dir, cfg.cues.smoothing); !s)
    return R::error(path + ": the oracle: " + s.message());
  perc::UnboundedBudget budget;
  hal::StereoFrame frame;
  frame.allocate(calib.image_size, true);
  CuesCounts c;
  HeadMotionScorer head_motion(sc.value().fps);
  c.genki_faces = sc.value().faces.source == syn::FaceSource::Genki;
  const int n = opt.max_frames > 0 ? std::min(opt.max_frames, sc.value().frame_count()) : sc.value().frame_count();
  std::vector<GhrSums> ghr(sc.value().activities.size());
  for (int i = 0; i < n; ++i) {
    if (src.render(static_cast<std::uint64_t>(i), frame) != hal::GrabStatus::Ok)
      return R::error(path + ": rendering failed at frame " + std::to_string(i));
    play_controller(frame.truth, people.detector());
    const perc::FrameResult& r = people.run(frame, budget);
    if (!r.detected) return R::error(path + ": detection failed at frame " + std::to_string(i));
    score(r.people, frame.truth, calib, c);
    oracle.update(frame.truth, calib);
    score_scores(r.people, frame.truth, oracle, i, opt.explain, c);
    head_motion.update(r.people, frame.truth);
    score_arms(r.people, frame.truth, calib, c.arms);
    if (r.people.count > 0)
      c.cues_ms.push_back(static_cast<double>(budget.last_ns(perc::FrameBudget::Part::Cues)) / 1e6);
    const double t = sc.value().time_of(static_cast<std::uint64_t>(i));
    for (std::size_t a = 0; a < ghr.size(); ++a) {
      const syn::ActivitySpec& act = sc.value().activities[a];
      if (t >= act.start_s && t < act.stop_s) add_ghr(r.people, frame.truth, oracle, ghr[a]);
    }
  }
  for (const GhrSums& g : ghr) {
    for (std::size_t k = 0; k < g.frames.size(); ++k) {
      if (g.frames[k] == 0) continue;
      const double f = static_cast<double>(g.frames[k]);
      c.ghr_abs_sum += std::fabs(g.published[k] / f - g.oracle[k] / f);
      ++c.ghr_pairs;
    }
  }
  c.head_motion = head_motion.counts();
  return c;
}

ojson to_json(const CuesCounts& c) {
  ojson j = ojson::object();
  j["faces"] = c.genki_faces ? "genki" : "procedural";
  j["frames"] = c.frames;
  j["matched"] = c.matched;
  j["unseen"] = c.unseen;
  j["head_pose_accuracy"] = num(ratio(static_cast<double>(c.pose_right()), static_cast<double>(c.matched)));
  j["confusion"] = c.confusion;
  j["yaw_mae_deg"] = num(ratio(c.yaw_abs_sum, static_cast<double>(c.seen())), 100.0);
  j["pitch_mae_deg"] = num(ratio(c.pitch_abs_sum, static_cast<double>(c.seen())), 100.0);
  j["smile_accuracy"] = num(ratio(static_cast<double>(c.smile_right), static_cast<double>(c.seen())));
  const double scored = static_cast<double>(c.scored);
  j["scored"] = c.scored;
  j["non_occluded_mae"] = num(ratio(c.non_occluded_abs_sum, scored));
  j["interest_mae"] = num(ratio(c.interest_abs_sum, scored));
  j["hr_mae"] = num(ratio(c.hr_abs_sum, scored));
  j["top_person_frames"] = c.top_frames;
  j["top_person_agreement"] = num(ratio(static_cast<double>(c.top_agree), static_cast<double>(c.top_frames)));
  add_json(c.arms, j);
  j["ghr_pairs"] = c.ghr_pairs;
  j["ghr_abs_error"] = num(ratio(c.ghr_abs_sum, static_cast<double>(c.ghr_pairs)));
  j["cues_ms_p99"] = num(p99(c.cues_ms));
  head_motion_json(c.head_motion, j);
  return j;
}

void print_cues_header() {
  std::printf("%-24s %-10s %7s %7s %6s %9s %8s %8s %8s %8s %8s %8s %9s %9s", "scenario", "faces", "frames", "matched",
              "unseen", "pose acc", "yaw MAE", "pitch", "smile", "nonocc", "interest", "HR MAE", "top (n)", "arms (n)");
  print_head_motion_header();
}

void print_cues_row(const std::string& name, const CuesCounts& c) {
  const double seen = static_cast<double>(c.seen());
  const double scored = static_cast<double>(c.scored);
  std::printf(
      "%-24s %-10s %7lld %7lld %6lld %9.3f %8.2f %8.2f %8.3f %8.3f %8.3f %8.3f %5.3f (%lld) %5.3f (%lld)", name.c_str(),
      c.genki_faces ? "genki" : "procedural", static_cast<long long>(c.frames), static_cast<long long>(c.matched),
      static_cast<long long>(c.unseen), ratio(static_cast<double>(c.pose_right()), static_cast<double>(c.matched)),
      ratio(c.yaw_abs_sum, seen), ratio(c.pitch_abs_sum, seen), ratio(static_cast<double>(c.smile_right), seen),
      ratio(c.non_occluded_abs_sum, scored), ratio(c.interest_abs_sum, scored), ratio(c.hr_abs_sum, scored),
      ratio(static_cast<double>(c.top_agree), static_cast<double>(c.top_frames)), static_cast<long long>(c.top_frames),
      ratio(static_cast<double>(c.arms.right), static_cast<double>(c.arms.arms)), static_cast<long long>(c.arms.arms));
  print_head_motion_columns(c.head_motion);
}

}  // namespace rapport::eval
