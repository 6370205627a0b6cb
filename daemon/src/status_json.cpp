#include "rapport/daemon/status_json.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "rapport/hal/frame_source.hpp"

namespace rapport::daemon {
namespace {

using ojson = nlohmann::ordered_json;
namespace key = protocol::key;
namespace cls = protocol::cls;

// Floats go out rounded to a sensible resolution: a float widened to double
// would print as 12.300000190734863. Non-finite values stay as they are and
// nlohmann writes them as null.
double rounded(float v, double scale) {
  const double d = static_cast<double>(v);
  if (!std::isfinite(d)) return d;
  return std::round(d * scale) / scale;
}
double ms(float v) { return rounded(v, 1000.0); }

// STATUS.fps's window: short enough that a stall shows within seconds, long
// enough for a steady figure at a few frames per second.
constexpr std::int64_t kFpsWindowNs = 2'000'000'000;

// A driver's own counters by name (the first `count` of `all`).
template <std::size_t N>
ojson counters_json(const std::array<hal::Counter, N>& all, std::size_t count) {
  ojson j = ojson::object();
  for (std::size_t i = 0; i < std::min(count, N); ++i)
    if (all[i].name && *all[i].name) j[all[i].name] = all[i].value;
  return j;
}

// Seconds since a CLOCK_MONOTONIC time, to the millisecond; null for "never".
ojson age_s(std::int64_t then_ns, std::int64_t now_ns) {
  if (then_ns <= 0) return nullptr;
  return std::round(static_cast<double>(std::max<std::int64_t>(now_ns - then_ns, 0)) / 1e6) / 1000.0;
}
double ns_to_ms(std::int64_t ns) { return std::round(static_cast<double>(ns) / 1e3) / 1e3; }

// Fixed-size C strings from the snapshot may lack a terminator.
template <std::size_t N>
std::string_view bounded(const char (&s)[N]) {
  return {s, strnlen(s, N)};
}

ojson stage_json(const StageStats& st, bool with_overruns) {
  ojson j = ojson::object();
  j["p50"] = ms(st.p50_ms);
  j["p99"] = ms(st.p99_ms);
  j["max"] = ms(st.max_ms);
  if (with_overruns) j["overruns"] = st.overruns;
  return j;
}

}  // namespace

std::string iso8601_utc(std::int64_t wall_ns) {
  // Floor division so times before 1970 still format sanely.
  std::int64_t secs = wall_ns / 1'000'000'000;
  std::int64_t rem = wall_ns % 1'000'000'000;
  if (rem < 0) {
    rem += 1'000'000'000;
    --secs;
  }
  const std::time_t t = static_cast<std::time_t>(secs);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[96];  // room for any int fields, so the compiler can prove no truncation
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(rem / 1'000'000));
  return buf;
}

ojson person_json(const hal::Person& p) {
  ojson j = ojson::object();
  j["id"] = p.id;
  j["head_px"] = {rounded(p.head_px[0], 10.0), rounded(p.head_px[1], 10.0)};
  j["face_rect"] = {p.face_rect[0], p.face_rect[1], p.face_rect[2], p.face_rect[3]};
  j["position_m"] = {rounded(p.position_m[0], 1000.0), rounded(p.position_m[1], 1000.0),
                     rounded(p.position_m[2], 1000.0)};
  j["distance_m"] = rounded(p.distance_m, 1000.0);
  j["angle_deg"] = rounded(p.angle_deg, 10.0);
  j["confidence"] = rounded(p.confidence, 1000.0);
  j["occluded_fraction"] = rounded(p.occluded_fraction, 1000.0);
  j["age_frames"] = p.age_frames;
  static constexpr const char* kPose[] = {"A", "B", "C"};
  if (p.head_pose >= 0 && p.head_pose < 3) j["head_pose"] = kPose[p.head_pose];
  else j["head_pose"] = nullptr;
  j["head_pose_prob"] = {rounded(p.head_pose_prob[0], 1000.0), rounded(p.head_pose_prob[1], 1000.0),
                         rounded(p.head_pose_prob[2], 1000.0)};
  j["yaw_deg"] = rounded(p.yaw_deg, 10.0);
  j["pitch_deg"] = rounded(p.pitch_deg, 10.0);
  j["smile"] = rounded(p.smile, 1000.0);
  j["average_frontal_face"] = rounded(p.average_frontal_face, 1000.0);
  j["average_smile"] = rounded(p.average_smile, 1000.0);
  ojson arms = ojson::object();
  for (int a = 0; a < 2; ++a) {
    const hal::ArmReport& r = p.arms[a];
    arms[a == 0 ? "left" : "right"] = {{"state", hal::to_string(r.state)},
                                       {"raised", rounded(r.raised, 1000.0)},
                                       {"extended", rounded(r.extended, 1000.0)},
                                       {"moving", rounded(r.moving, 1000.0)}};
  }
  j["arms"] = std::move(arms);
  j["attention_demand"] = rounded(p.attention_demand, 1000.0);
  j["arms_information"] = rounded(p.arms_information, 1000.0);
  if (p.head_motion == hal::kNotAnalysed) {
    j["head_motion"] = nullptr;
  } else {
    j["head_motion"] = {{"gesture", hal::to_string(static_cast<hal::HeadGesture>(p.head_motion))},
                        {"degree", rounded(p.head_motion_degree, 1000.0)},
                        {"hm", rounded(p.head_motion_hm, 1000.0)}};
  }
  j["gestures_gated"] = p.gestures_gated;
  // Eq. 5.3's name for what the human response reads (one fact: the
  // tracker's occluded fraction).
  j["amount_non_occluded"] = rounded(1.f - p.occluded_fraction, 1000.0);
  j["attention"] = rounded(p.attention, 1000.0);
  j["interest"] = rounded(p.interest, 1000.0);
  j["engagement"] = hal::to_string(p.engagement);
  j["engagement_value"] = rounded(p.engagement_value, 1000.0);
  j["human_response"] = rounded(p.human_response, 1000.0);
  return j;
}

ojson activity_json(const perception::scores::Activity& a) {
  ojson j = ojson::object();
  j[protocol::key::kClass] = protocol::cls::kActivity;
  j["active"] = a.running();
  if (!a.started()) {
    j["name"] = nullptr;
    return j;
  }
  j["name"] = std::string(a.name());
  j["start_sequence"] = a.start_sequence();
  j["start_time"] = iso8601_utc(a.start_wall_ns());
  if (a.running()) {
    j["stop_sequence"] = nullptr;
    j["stop_time"] = nullptr;
  } else {
    j["stop_sequence"] = a.stop_sequence();
    j["stop_time"] = iso8601_utc(a.stop_wall_ns());
  }
  j["frames"] = a.frames();
  j["overflow"] = a.overflow();
  ojson people = ojson::array();
  for (const perception::scores::HrStats& s : a.people()) {
    people.push_back({{"id", s.id},
                      {"frames", s.frames},
                      {"ghr", std::round(s.ghr * 1000.0) / 1000.0},
                      {"mean", std::round(s.mean() * 1000.0) / 1000.0},
                      {"sd", std::round(s.sd() * 1000.0) / 1000.0},
                      {"max", std::round(s.max * 1000.0) / 1000.0},
                      {"min", std::round(s.min * 1000.0) / 1000.0}});
  }
  j["people"] = std::move(people);
  return j;
}

ojson people_array_json(const hal::People& people) {
  ojson arr = ojson::array();
  for (const hal::Person& p : people.view()) arr.push_back(person_json(p));
  return arr;
}

ojson version_json(std::string_view release) {
  ojson j = ojson::object();
  j[key::kClass] = cls::kVersion;
  j[key::kRelease] = release;
  j[key::kProtoMajorKey] = protocol::kProtoMajor;
  j[key::kProtoMinorKey] = protocol::kProtoMinor;
  return j;
}

namespace {

ojson last_ack_json(const LinkReport& l, std::int64_t now_mono_ns) {
  if (!l.has_last_ack) return nullptr;
  const hal::LinkAck& a = l.last_ack;
  const double age = now_mono_ns > a.sent_mono_ns ? static_cast<double>(now_mono_ns - a.sent_mono_ns) / 1e9 : 0.0;
  return {{"request", hal::to_string(a.request)},
          {"tag", a.tag},
          {"result", hal::to_string(a.result)},
          {"age_s", std::round(age * 1000.0) / 1000.0}};
}

ojson link_json(const LinkReport& l, std::int64_t now_mono_ns) {
  const std::string_view kind = bounded(l.kind);
  if (kind.empty()) return {{"kind", "none"}};
  ojson j = {{"kind", kind},
             {"state", bounded(l.state)},
             {"offered", l.offered},
             {"published", l.published},
             {"dropped", l.dropped},
             {"errors", l.errors},
             {"reconnects", l.opens > 0 ? l.opens - 1 : 0},
             {"activity",
              {{"requests", l.requests},
               {"busy", l.requests_busy},
               {"answers_lost", l.answers_lost},
               {"summaries_sent", l.summaries_sent},
               {"summaries_lost", l.summaries_lost}}},
             {"latency_ms",
              {{"p50", ns_to_ms(l.latency_p50_ns)},
               {"p99", ns_to_ms(l.latency_p99_ns)},
               {"max", ns_to_ms(l.latency_max_ns)},
               {"samples", l.latency_samples}}},
             {"last_ack", last_ack_json(l, now_mono_ns)}};
  j["counters"] = counters_json(l.driver, l.driver_count);
  return j;
}

}  // namespace

double recent_fps(const FrameTimes& t, std::int64_t now_ns, std::int64_t window_ns) noexcept {
  const std::int64_t newest = t.newest();
  if (t.count == 0 || window_ns <= 0 || now_ns - newest >= window_ns) return 0.0;
  const std::uint64_t held = std::min<std::uint64_t>(t.count, kFrameTimes);
  std::uint64_t m = 1;  // frames in the window, the newest included
  std::int64_t oldest = newest;
  while (m < held) {
    const std::int64_t prev = t.ns[(t.count - 1 - m) % kFrameTimes];
    if (now_ns - prev >= window_ns) break;
    oldest = prev;
    ++m;
  }
  if (m >= 2 && newest > oldest) {
    const double period = static_cast<double>(newest - oldest) / static_cast<double>(m - 1);
    if (static_cast<double>(now_ns - newest) <= kStalledPeriods * period) return 1e9 / period;
  }
  return static_cast<double>(m) * 1e9 / static_cast<double>(window_ns);
}

ojson status_json(const StatusSnapshot& s, std::int64_t now_mono_ns, const ClientCounters& clients) {
  ojson j = ojson::object();
  j[key::kClass] = cls::kStatus;
  const double uptime = (s.start_mono_ns > 0 && now_mono_ns > s.start_mono_ns)
                            ? static_cast<double>(now_mono_ns - s.start_mono_ns) / 1e9
                            : 0.0;
  j["uptime_s"] = std::round(uptime * 1000.0) / 1000.0;
  j[key::kSequence] = s.sequence;

  ojson src = ojson::object();
  src["kind"] = bounded(s.source_kind);
  // The source's own state says nothing of a camera that went quiet (a GigE
  // camera is "running" until Aravis misses its heartbeats).
  const double period_ns = static_cast<double>(s.budget_ms) * 1e6;
  const std::int64_t quiet_since = s.last_capture_mono_ns ? s.last_capture_mono_ns : s.start_mono_ns;
  const bool stalled = s.source_state == hal::SourceState::Running && quiet_since > 0 && period_ns > 0 &&
                       static_cast<double>(now_mono_ns - quiet_since) > kStalledPeriods * period_ns;
  src["state"] = stalled ? "stalled" : hal::to_string(s.source_state);
  src["last_capture_age_s"] = age_s(s.last_capture_mono_ns, now_mono_ns);
  src["counters"] = counters_json(s.source_counters, s.source_counter_count);
  if (const auto err = bounded(s.source_error); !err.empty()) src["error"] = err;
  j["source"] = std::move(src);

  j["frames"] = {{"captured", s.captured}, {"processed", s.processed}, {"dropped", s.dropped}, {"skipped", s.skipped}};
  j["fps"] = std::round(recent_fps(s.frame_times, now_mono_ns, kFpsWindowNs) * 100.0) / 100.0;
  j["last_frame_age_s"] = age_s(s.frame_times.newest(), now_mono_ns);
  j["budget_ms"] = ms(s.budget_ms);
  j["frame_ms"] = stage_json(s.frame, false);
  j["deadline_misses"] = s.deadline_misses;

  ojson stages = ojson::object();
  for (std::size_t i = 0; i < realtime::kStageNames.size(); ++i)
    stages[realtime::kStageNames[i]] = stage_json(s.stages[i], true);
  j["stages"] = std::move(stages);

  const auto per_frame = [](double v) { return std::isfinite(v) ? std::round(v * 1000.0) / 1000.0 : v; };
  j["allocations_per_frame"] = per_frame(s.allocations_per_frame);
  j["camera_allocations_per_frame"] = per_frame(s.camera_allocations_per_frame);
  j["tracker_budget_cuts"] = s.tracker_budget_cuts;
  j[key::kPeople] = s.people.view().size();
  j["clients"] = {{"connected", clients.connected},
                  {"max", clients.max},
                  {"dropped_updates", clients.dropped_updates},
                  {"reports_dropped", s.reports_dropped},
                  {"refused", clients.refused},
                  {"evicted", clients.evicted},
                  {"idle_closed", clients.idle_closed},
                  {"no_descriptor", clients.no_descriptor}};
  j["record"] = {{"dropped", s.record_dropped}, {"errors", s.record_errors}};
  j["link"] = link_json(s.link, now_mono_ns);
  j["detection"] = detection_summary_json(s);
  j["cues"] = {{"count", s.cues}, {"runs", s.totals.cue_runs}, {"skips", s.totals.cue_skips}};
  const perception::TrackingTotals& t = s.totals.tracking;
  j["tracking"] = {{"enabled", s.tracking_enabled},
                   {"started", t.started},
                   {"ended", t.ended},
                   {"merged", t.merged},
                   {"displaced", t.displaced},
                   {"left_view", t.left_view},
                   {"steps", t.steps},
                   {"shortcuts", t.shortcuts},
                   {"unsupported", t.lost_steps},
                   {"budget_cuts", s.totals.particle_cuts}};
  return j;
}

namespace {

ojson face_json(const perception::FaceReport& f) {
  using perception::FaceOutcome;
  const auto r3 = [](float v) { return rounded(v, 1000.0); };
  ojson j = ojson::object();
  j["rect"] = {f.rect.x, f.rect.y, f.rect.width, f.rect.height};
  j["depth_m"] = r3(f.depth_m);
  j["position_m"] = {r3(f.position_m.x), r3(f.position_m.y), r3(f.position_m.z)};
  j["outcome"] = perception::to_string(f.outcome);
  // The tests' inputs are only measured for faces that reached them.
  const FaceOutcome o = f.outcome;
  if (o == FaceOutcome::Accepted || o == FaceOutcome::FailedFst1 || o == FaceOutcome::FailedFst2) {
    const perception::ProjectionMeasures& m = f.measures;
    j["fst1"] = {{"foreground", r3(m.foreground_ratio)},
                 {"stereo", r3(m.stereo_ratio)},
                 {"non_occluded", r3(m.non_occluded_ratio)},
                 {"visible_person", r3(f.verdict.visible_person)}};
    if (o != FaceOutcome::FailedFst1)
      j["fst2"] = {{"average_difference_m", r3(m.average_difference_m)},
                   {"standard_deviation_m", r3(m.depth_sd_m)},
                   {"similar_depth", r3(f.verdict.similar_depth)}};
  }
  return j;
}

int face_count(const DetectionReport& d) {
  return d.faces_count < 0 ? 0 : (d.faces_count > kMaxFaces ? kMaxFaces : d.faces_count);
}

ojson totals_json(const perception::FrameTotals& t) {
  ojson j = ojson::object();
  j["frames"] = t.frames;
  j["faces"] = t.faces;
  for (std::size_t i = 0; i < perception::kFaceOutcomeNames.size(); ++i)
    j[perception::kFaceOutcomeNames[i]] = t.outcomes[i];
  j["unlearnt"] = t.unlearnt;
  j["errors"] = t.errors;
  return j;
}

}  // namespace

ojson motion_json(bool moving, perception::ForegroundKind last_frame) {
  ojson j = ojson::object();
  j[key::kClass] = cls::kMotion;
  j["moving"] = moving;
  j["foreground"] = perception::to_string(last_frame);
  return j;
}

ojson detection_summary_json(const StatusSnapshot& s) {
  const DetectionReport& d = s.detection;
  ojson j = ojson::object();
  j["enabled"] = s.detection_enabled;
  j["background_ready"] = d.foreground == perception::ForegroundKind::Background;
  j["foreground"] = perception::to_string(d.foreground);
  j["moving"] = s.moving;
  j["faces"] = face_count(d);
  j["accepted"] = d.accepted;
  j["totals"] = totals_json(s.totals);
  return j;
}

ojson detections_json(const StatusSnapshot& s) {
  const DetectionReport& d = s.detection;
  ojson j = ojson::object();
  j[key::kClass] = cls::kDetections;
  j[key::kSequence] = s.sequence;
  j["enabled"] = s.detection_enabled;
  j["background_ready"] = d.foreground == perception::ForegroundKind::Background;
  j["foreground"] = perception::to_string(d.foreground);
  j["moving"] = s.moving;
  const perception::DetectionTimings& t = d.timings;
  j["timings_ms"] = {{"convert", ms(t.convert_ms)},       {"stereo", ms(t.stereo_ms)},
                     {"background", ms(t.background_ms)}, {"background_faces", ms(t.background_faces_ms)},
                     {"faces", ms(t.faces_ms)},           {"tests", ms(t.tests_ms)}};
  j["stereo_density"] = rounded(d.stereo_density, 1000.0);
  j["foreground_fraction"] = rounded(d.foreground_fraction, 1000.0);
  j["accepted"] = d.accepted;
  j["background_faces"] = d.background_faces;
  j["unlearnt"] = d.unlearnt;
  ojson faces = ojson::array();
  for (int i = 0; i < face_count(d); ++i) faces.push_back(face_json(d.faces[static_cast<std::size_t>(i)]));
  j["faces"] = std::move(faces);
  j["totals"] = totals_json(s.totals);
  return j;
}

std::string detection_log_line(std::uint64_t sequence, const DetectionReport& d) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "frame %llu: %d face(s), %d accepted", static_cast<unsigned long long>(sequence),
                face_count(d), d.accepted);
  std::string out = buf;
  for (int i = 0; i < face_count(d); ++i) {
    const perception::FaceReport& f = d.faces[static_cast<std::size_t>(i)];
    std::snprintf(buf, sizeof buf, "; [%d,%d,%d,%d] %.2f m %s (VisiblePerson %.2f, SimilarDepth %.2f)", f.rect.x,
                  f.rect.y, f.rect.width, f.rect.height, static_cast<double>(f.depth_m),
                  perception::to_string(f.outcome), static_cast<double>(f.verdict.visible_person),
                  static_cast<double>(f.verdict.similar_depth));
    out += buf;
  }
  return out;
}

ojson people_json(const StatusSnapshot& s) {
  ojson j = ojson::object();
  j[key::kClass] = cls::kPeople;
  j[key::kSequence] = s.sequence;
  j[key::kPeople] = people_array_json(s.people);
  return j;
}

ojson frame_json(const FrameReport& r) {
  ojson j = ojson::object();
  j[key::kClass] = cls::kFrame;
  j[key::kSequence] = r.sequence;
  j["time"] = iso8601_utc(r.capture_wall_ns);
  j["frame_ms"] = ms(r.frame_ms);
  j["latency_ms"] = ms(r.latency_ms);
  j[key::kPeople] = people_array_json(r.people);
  return j;
}

ojson watch_json(bool enable, double max_hz) {
  ojson j = ojson::object();
  j[key::kClass] = cls::kWatch;
  j[key::kEnable] = enable;
  j[key::kMaxHz] = max_hz;
  return j;
}

ojson error_json(std::string_view message) {
  ojson j = ojson::object();
  j[key::kClass] = cls::kError;
  j[key::kMessage] = message;
  return j;
}

void append_line(std::string& out, const ojson& j) {
  out += j.dump(-1, ' ', false, ojson::error_handler_t::replace);
  out += "\r\n";
}

std::string to_line(const ojson& j) {
  std::string s;
  append_line(s, j);
  return s;
}

}  // namespace rapport::daemon
