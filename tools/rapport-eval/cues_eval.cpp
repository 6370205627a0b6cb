#include "cues_eval.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "detect_eval.hpp"
#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "rapport/perception/cues/cue_table.hpp"
#include "rapport/perception/learning/face_model.hpp"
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

constexpr double kDeg = 180.0 / 3.14159265358979323846;

// The truth's head pose as the camera sees it: relative to the line of
// sight from the head to the camera, as GENKI's labels are and as "looking
// at the camera" (class A) means. The scenario's yaw and pitch are in the
// room: a person at the side of the view who faces straight ahead shows the
// camera a face turned by their bearing.
struct SeenPose {
  double yaw_deg, pitch_deg;
};
SeenPose seen_pose(const hal::PersonTruth& t) {
  // x right, y down, z forward
  const double x = static_cast<double>(t.head_m[0]), y = static_cast<double>(t.head_m[1]),
               z = static_cast<double>(t.head_m[2]);
  // + yaw turns to the person's left, the camera's right (+x): facing the
  // camera from x > 0 takes a turn of -atan(x / z).
  const double yaw = static_cast<double>(t.yaw_deg) + std::atan2(x, z) * kDeg;
  // + pitch looks up: a head above the camera (y < 0) that looks level
  // shows the camera its face from below, as if looking up.
  const double pitch = static_cast<double>(t.pitch_deg) + std::atan2(-y, std::hypot(x, z)) * kDeg;
  return {yaw, pitch};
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
  perc::UnboundedBudget budget;
  hal::StereoFrame frame;
  frame.allocate(calib.image_size, true);
  CuesCounts c;
  c.genki_faces = sc.value().faces.source == syn::FaceSource::Genki;
  const int n = opt.max_frames > 0 ? std::min(opt.max_frames, sc.value().frame_count()) : sc.value().frame_count();
  for (int i = 0; i < n; ++i) {
    if (src.render(static_cast<std::uint64_t>(i), frame) != hal::GrabStatus::Ok)
      return R::error(path + ": rendering failed at frame " + std::to_string(i));
    const perc::FrameResult& r = people.run(frame, budget);
    if (!r.detected) return R::error(path + ": detection failed at frame " + std::to_string(i));
    score(r.people, frame.truth, calib, c);
  }
  return c;
}

ojson to_json(const CuesCounts& c) {
  ojson j = ojson::object();
  j["faces"] = c.genki_faces ? "genki" : "procedural";
  j["frames"] = c.frames;
  j["matched"] = c.matched;
  j["unseen"] = c.unseen;
  j["pose_accuracy"] = num(ratio(static_cast<double>(c.pose_right()), static_cast<double>(c.matched)));
  j["confusion"] = c.confusion;
  j["yaw_mae_deg"] = num(ratio(c.yaw_abs_sum, static_cast<double>(c.seen())), 100.0);
  j["pitch_mae_deg"] = num(ratio(c.pitch_abs_sum, static_cast<double>(c.seen())), 100.0);
  j["smile_accuracy"] = num(ratio(static_cast<double>(c.smile_right), static_cast<double>(c.seen())));
  return j;
}

void print_cues_header() {
  std::printf("%-24s %-10s %7s %7s %6s %9s %8s %8s %8s\n", "scenario", "faces", "frames", "matched", "unseen",
              "pose acc", "yaw MAE", "pitch", "smile");
}

void print_cues_row(const std::string& name, const CuesCounts& c) {
  const double seen = static_cast<double>(c.seen());
  std::printf("%-24s %-10s %7lld %7lld %6lld %9.3f %8.2f %8.2f %8.3f\n", name.c_str(),
              c.genki_faces ? "genki" : "procedural", static_cast<long long>(c.frames),
              static_cast<long long>(c.matched), static_cast<long long>(c.unseen),
              ratio(static_cast<double>(c.pose_right()), static_cast<double>(c.matched)), ratio(c.yaw_abs_sum, seen),
              ratio(c.pitch_abs_sum, seen), ratio(static_cast<double>(c.smile_right), seen));
}

}  // namespace rapport::eval
