#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "rapport/daemon/status_json.hpp"

using namespace rapport::daemon;
using ojson = nlohmann::ordered_json;

namespace {

std::vector<std::string> keys(const ojson& j) {
  std::vector<std::string> k;
  for (const auto& [key, v] : j.items()) k.push_back(key);
  return k;
}

StatusSnapshot sample_snapshot() {
  StatusSnapshot s;
  s.sequence = 1234;
  s.start_mono_ns = 1'000'000'000;
  std::strcpy(s.source_kind, "synthetic");
  s.source_state = rapport::hal::SourceState::Running;
  s.captured = 1240;
  s.processed = 1230;
  s.dropped = 4;
  s.skipped = 6;
  // 15 fps until 11.45 s (STATUS is asked at 11.5 s).
  for (int i = 0; i < 40; ++i) s.frame_times.add(11'450'000'000LL - (39 - i) * 66'666'667LL);
  s.last_capture_mono_ns = 11'460'000'000LL;
  s.source_counters[0] = {"resent_packets", 12};
  s.source_counters[1] = {"missing_packets", 3};
  s.source_counter_count = 2;
  s.budget_ms = 66.6667f;
  s.frame = {8.1f, 12.3f, 15.0f, 0};
  for (std::size_t i = 0; i < kStageCount; ++i)
    s.stages[i] = {0.5f * static_cast<float>(i + 1), 1.f, 2.f, static_cast<std::uint64_t>(i)};
  s.deadline_misses = 3;
  s.allocations_per_frame = 0.0;
  s.tracker_budget_cuts = 2;
  s.people.count = 1;
  s.people.person[0].id = 7;
  return s;
}

}  // namespace

TEST(StatusJson, Iso8601IsUtcWithMilliseconds) {
  EXPECT_EQ(iso8601_utc(0), "1970-01-01T00:00:00.000Z");
  // 2026-12-12T20:17:49.123Z
  EXPECT_EQ(iso8601_utc(1'797'106'669'123'456'789LL), "2026-12-12T20:17:49.123Z");
  EXPECT_EQ(iso8601_utc(-1'000'000), "1969-12-31T23:59:59.999Z");
}

TEST(StatusJson, VersionShape) {
  const ojson v = version_json("1.2.3");
  EXPECT_EQ(keys(v), (std::vector<std::string>{"class", "release", "proto_major", "proto_minor"}));
  EXPECT_EQ(v["class"], "VERSION");
  EXPECT_EQ(v["release"], "1.2.3");
  EXPECT_EQ(v["proto_major"], 1);
  EXPECT_EQ(v["proto_minor"], rapport::protocol::kProtoMinor);
  EXPECT_EQ(v["proto_minor"], 10);
}

TEST(StatusJson, StatusHasEveryKeyInOrder) {
  const StatusSnapshot s = sample_snapshot();
  const ojson j = status_json(s, 11'500'000'000LL, {.connected = 3, .dropped_updates = 42});
  EXPECT_EQ(keys(j), (std::vector<std::string>{"class",
                                               "uptime_s",
                                               "sequence",
                                               "source",
                                               "frames",
                                               "fps",
                                               "last_frame_age_s",
                                               "budget_ms",
                                               "frame_ms",
                                               "deadline_misses",
                                               "stages",
                                               "allocations_per_frame",
                                               "camera_allocations_per_frame",
                                               "tracker_budget_cuts",
                                               "people",
                                               "clients",
                                               "record",
                                               "link",
                                               "detection",
                                               "cues",
                                               "tracking"}));
  EXPECT_EQ(keys(j["tracking"]),
            (std::vector<std::string>{"enabled", "started", "ended", "merged", "displaced", "left_view", "steps",
                                      "shortcuts", "unsupported", "budget_cuts"}));
  EXPECT_EQ(j["class"], "STATUS");
  EXPECT_DOUBLE_EQ(j["uptime_s"].get<double>(), 10.5);
  EXPECT_EQ(j["source"]["kind"], "synthetic");
  EXPECT_EQ(j["source"]["state"], "running");
  EXPECT_FALSE(j["source"].contains("error"));
  EXPECT_EQ(keys(j["frames"]), (std::vector<std::string>{"captured", "processed", "dropped", "skipped"}));
  EXPECT_EQ(j["frames"]["processed"], 1230);
  EXPECT_EQ(j["frames"]["skipped"], 6);
  EXPECT_DOUBLE_EQ(j["fps"].get<double>(), 15.0);
  EXPECT_DOUBLE_EQ(j["last_frame_age_s"].get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(j["source"]["last_capture_age_s"].get<double>(), 0.04);
  EXPECT_EQ(j["source"]["counters"], ojson({{"resent_packets", 12}, {"missing_packets", 3}}));
  EXPECT_DOUBLE_EQ(j["budget_ms"].get<double>(), 66.667);
  EXPECT_EQ(keys(j["frame_ms"]), (std::vector<std::string>{"p50", "p99", "max"}));
  EXPECT_DOUBLE_EQ(j["frame_ms"]["p99"].get<double>(), 12.3);
  EXPECT_EQ(j["deadline_misses"], 3);
  std::vector<std::string> names(rapport::realtime::kStageNames.begin(), rapport::realtime::kStageNames.end());
  EXPECT_EQ(keys(j["stages"]), names);
  EXPECT_EQ(keys(j["stages"]["acquire"]), (std::vector<std::string>{"p50", "p99", "max", "overruns"}));
  EXPECT_DOUBLE_EQ(j["stages"]["detect"]["p50"].get<double>(), 1.0);
  EXPECT_EQ(j["stages"]["publish"]["overruns"], 7);
  EXPECT_EQ(j["tracker_budget_cuts"], 2);
  EXPECT_EQ(j["people"], 1);
  EXPECT_EQ(j["clients"]["connected"], 3);
  EXPECT_EQ(j["clients"]["dropped_updates"], 42);
  EXPECT_EQ(keys(j["clients"]), (std::vector<std::string>{"connected", "max", "dropped_updates", "reports_dropped",
                                                          "refused", "evicted", "idle_closed", "no_descriptor"}));
  // Floats are rounded, not widened: "12.3", not "12.300000190734863".
  EXPECT_NE(j.dump().find("\"p99\":12.3,"), std::string::npos) << j.dump();
}

// Issue 18, defect 5: a stalled pipeline kept STATUS at 14.99 fps for 6 s.
TEST(StatusJson, FpsFallsToZeroOnceFramesStop) {
  FrameTimes t;
  const std::int64_t period = 100'000'000;  // 10 fps
  for (int i = 0; i < 100; ++i) t.add(1'000'000'000LL + i * period);
  const std::int64_t last = t.newest();
  constexpr std::int64_t kWindow = 2'000'000'000;
  EXPECT_NEAR(recent_fps(t, last + 10'000'000, kWindow), 10.0, 1e-9) << "exact while frames come";
  EXPECT_NEAR(recent_fps(t, last + 3 * period, kWindow), 10.0, 1e-9) << "three periods late is not a stall yet";
  const double half = recent_fps(t, last + kWindow / 2, kWindow);
  EXPECT_GT(half, 0.0);
  EXPECT_LT(half, 6.0) << "a second without frames halves the rate or more";
  EXPECT_EQ(recent_fps(t, last + kWindow, kWindow), 0.0);
  EXPECT_EQ(recent_fps(t, last + 6'000'000'000LL, kWindow), 0.0);
  EXPECT_EQ(recent_fps(FrameTimes{}, last, kWindow), 0.0) << "no frame yet";

  StatusSnapshot s = sample_snapshot();
  const std::int64_t stopped = s.frame_times.newest();
  EXPECT_DOUBLE_EQ(status_json(s, stopped + 6'000'000'000LL, {})["fps"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(status_json(s, stopped + 6'000'000'000LL, {})["last_frame_age_s"].get<double>(), 6.0);
  EXPECT_TRUE(status_json(StatusSnapshot{}, stopped, {})["last_frame_age_s"].is_null()) << "null before any frame";
}

TEST(StatusJson, FpsIsExactWhateverTheRateAndAtStartUp) {
  for (const double fps : {2.0, 7.5, 15.0, 30.0, 60.0}) {
    FrameTimes t;
    const auto period = static_cast<std::int64_t>(1e9 / fps);
    for (int i = 0; i < 3; ++i) t.add(5'000'000'000LL + i * period);  // the first three frames
    EXPECT_NEAR(recent_fps(t, t.newest() + period / 2, 2'000'000'000), 1e9 / static_cast<double>(period), 1e-6) << fps;
    for (int i = 3; i < 200; ++i) t.add(5'000'000'000LL + i * period);  // the ring wrapped
    EXPECT_NEAR(recent_fps(t, t.newest() + period / 2, 2'000'000'000), 1e9 / static_cast<double>(period), 1e-6) << fps;
  }
}

// Issue 18, defect 5: a killed GigE camera was "running" at 15 fps for 3.6 s.
TEST(StatusJson, ARunningSourceWithoutFramesForThreePeriodsIsStalled) {
  StatusSnapshot s = sample_snapshot();  // 15 fps: a period of 66.7 ms
  const std::int64_t cap = s.last_capture_mono_ns;
  EXPECT_EQ(status_json(s, cap + 150'000'000, {})["source"]["state"], "running");
  EXPECT_EQ(status_json(s, cap + 250'000'000, {})["source"]["state"], "stalled");
  EXPECT_DOUBLE_EQ(status_json(s, cap + 250'000'000, {})["source"]["last_capture_age_s"].get<double>(), 0.25);
  s.source_state = rapport::hal::SourceState::Failed;
  EXPECT_EQ(status_json(s, cap + 250'000'000, {})["source"]["state"], "failed") << "a failure says more";
  s.source_state = rapport::hal::SourceState::Running;
  s.last_capture_mono_ns = 0;  // running, nothing ever delivered
  EXPECT_EQ(status_json(s, s.start_mono_ns + 100'000'000, {})["source"]["state"], "running");
  EXPECT_EQ(status_json(s, s.start_mono_ns + 300'000'000, {})["source"]["state"], "stalled");
  EXPECT_TRUE(status_json(s, s.start_mono_ns + 300'000'000, {})["source"]["last_capture_age_s"].is_null());
}

TEST(StatusJson, StatusShowsTheLinkAndItsDriversCounters) {
  StatusSnapshot s = sample_snapshot();
  EXPECT_EQ(status_json(s, 0, {})["link"], ojson({{"kind", "none"}}));
  std::snprintf(s.link.kind, sizeof s.link.kind, "serial");
  std::snprintf(s.link.state, sizeof s.link.state, "up");
  s.link.offered = 100;
  s.link.published = 97;
  s.link.dropped = 3;
  s.link.errors = 2;
  s.link.opens = 3;
  s.link.requests = 4;
  s.link.requests_busy = 1;
  s.link.summaries_sent = 2;
  s.link.summaries_lost = 1;
  s.link.latency_p99_ns = 14'567'890;
  s.link.latency_samples = 97;
  s.link.driver_count = 2;
  s.link.driver[0] = {"scores_sent", 97};
  s.link.driver[1] = {"rx_bad_checksum", 5};
  s.link.driver[2] = {"not_reported", 9};  // past driver_count
  const ojson l = status_json(s, 0, {})["link"];
  EXPECT_EQ(keys(l), (std::vector<std::string>{"kind", "state", "offered", "published", "dropped", "errors",
                                               "reconnects", "activity", "latency_ms", "last_ack", "counters"}));
  EXPECT_EQ(l["kind"], "serial");
  EXPECT_EQ(l["state"], "up");
  EXPECT_EQ(l["published"], 97);
  EXPECT_EQ(l["reconnects"], 2);  // the opens after the first
  EXPECT_EQ(l["activity"].dump(), R"({"requests":4,"busy":1,"answers_lost":0,"summaries_sent":2,"summaries_lost":1})");
  EXPECT_EQ(l["latency_ms"].dump(), R"({"p50":0.0,"p99":14.568,"max":0.0,"samples":97})");
  EXPECT_TRUE(l["last_ack"].is_null());
  s.link.has_last_ack = true;
  s.link.last_ack = {rapport::hal::LinkAck::Request::ActivityStart, 7, rapport::hal::RequestResult::Refused,
                     1'000'000'000};
  EXPECT_EQ(status_json(s, 3'500'000'000, {})["link"]["last_ack"].dump(),
            R"({"request":"activity_start","tag":7,"result":"refused","age_s":2.5})");
  EXPECT_EQ(l["counters"], ojson({{"scores_sent", 97}, {"rx_bad_checksum", 5}}));
  s.link.driver_count = 1000;  // a count past the array is bounded; unnamed entries are not keys
  EXPECT_EQ(status_json(s, 0, {})["link"]["counters"].size(), 3u);
}

TEST(StatusJson, StatusShowsTrackingTotals) {
  StatusSnapshot s = sample_snapshot();
  s.tracking_enabled = true;
  s.totals.tracking.started = 7;
  s.totals.tracking.ended = 5;
  s.totals.tracking.shortcuts = 1234;
  s.totals.particle_cuts = 2;
  const ojson t = status_json(s, 0, {})["tracking"];
  EXPECT_EQ(t["enabled"], true);
  EXPECT_EQ(t["started"], 7);
  EXPECT_EQ(t["ended"], 5);
  EXPECT_EQ(t["shortcuts"], 1234);
  EXPECT_EQ(t["budget_cuts"], 2);
  EXPECT_EQ(t["merged"], 0);
}

namespace {

// Two faces: one accepted, one failing FST1 (a poster), one with no depth.
StatusSnapshot detection_snapshot() {
  StatusSnapshot s = sample_snapshot();
  s.detection_enabled = true;
  s.totals.frames = 100;
  s.totals.faces = 150;
  s.totals.outcomes = {90, 10, 5, 40, 5};
  DetectionReport& d = s.detection;
  d.foreground = rapport::perception::ForegroundKind::NearField;  // the robot turns
  s.moving = true;
  d.faces_count = 3;
  d.accepted = 1;
  d.background_faces = 2;
  d.unlearnt = 1;
  d.timings.stereo_ms = 1.23456f;
  d.stereo_density = 0.8123f;
  rapport::perception::FaceReport& a = d.faces[0];
  a.rect = cv::Rect(148, 52, 30, 31);
  a.depth_m = 1.98f;
  a.outcome = rapport::perception::FaceOutcome::Accepted;
  a.verdict.visible_person = 0.91f;
  a.verdict.similar_depth = 0.96f;
  a.measures.average_difference_m = 0.03f;
  rapport::perception::FaceReport& p = d.faces[1];
  p.depth_m = 4.5f;
  p.outcome = rapport::perception::FaceOutcome::FailedFst1;
  p.measures.foreground_ratio = 0.f;
  p.verdict.visible_person = 0.25f;
  d.faces[2].depth_m = std::numeric_limits<float>::quiet_NaN();
  d.faces[2].outcome = rapport::perception::FaceOutcome::NoDepth;
  d.faces[3].outcome = rapport::perception::FaceOutcome::Accepted;  // beyond faces_count: never shown
  return s;
}

}  // namespace

TEST(StatusJson, DetectionsShape) {
  const StatusSnapshot s = detection_snapshot();
  const ojson j = detections_json(s);
  EXPECT_EQ(keys(j), (std::vector<std::string>{"class", "sequence", "enabled", "background_ready", "foreground",
                                               "moving", "timings_ms", "stereo_density", "foreground_fraction",
                                               "accepted", "background_faces", "unlearnt", "faces", "totals"}));
  EXPECT_EQ(j["foreground"], "near_field");
  EXPECT_EQ(j["background_ready"], false) << "the near field is not the learnt model";
  EXPECT_EQ(j["moving"], true);
  EXPECT_EQ(j["background_faces"], 2);
  EXPECT_EQ(j["unlearnt"], 1);
  EXPECT_EQ(j["class"], "DETECTIONS");
  EXPECT_EQ(j["sequence"], 1234);
  EXPECT_EQ(keys(j["timings_ms"]),
            (std::vector<std::string>{"convert", "stereo", "background", "background_faces", "faces", "tests"}));
  EXPECT_DOUBLE_EQ(j["timings_ms"]["stereo"].get<double>(), 1.235);
  EXPECT_DOUBLE_EQ(j["stereo_density"].get<double>(), 0.812);
  ASSERT_EQ(j["faces"].size(), 3u);
  const ojson& a = j["faces"][0];
  EXPECT_EQ(a["rect"], ojson::parse("[148,52,30,31]"));
  EXPECT_EQ(a["outcome"], "accepted");
  EXPECT_DOUBLE_EQ(a["fst1"]["visible_person"].get<double>(), 0.91);
  EXPECT_DOUBLE_EQ(a["fst2"]["similar_depth"].get<double>(), 0.96);
  EXPECT_EQ(keys(a["fst2"]),
            (std::vector<std::string>{"average_difference_m", "standard_deviation_m", "similar_depth"}));
  // A face that failed FST1 never reached FST2.
  EXPECT_EQ(j["faces"][1]["outcome"], "fst1");
  EXPECT_TRUE(j["faces"][1].contains("fst1"));
  EXPECT_FALSE(j["faces"][1].contains("fst2"));
  // No depth: null, and neither test ran.
  EXPECT_TRUE(ojson::parse(j.dump())["faces"][2]["depth_m"].is_null());  // NaN goes out as null
  EXPECT_FALSE(j["faces"][2].contains("fst1"));
  EXPECT_EQ(
      j["totals"],
      ojson::parse(
          R"({"frames":100,"faces":150,"accepted":90,"known":10,"no_depth":5,"fst1":40,"fst2":5,"unlearnt":0,"errors":0})"));

  const ojson st = status_json(s, 0, {});
  EXPECT_EQ(st["detection"]["faces"], 3);
  EXPECT_EQ(st["detection"]["accepted"], 1);
  EXPECT_EQ(st["detection"]["enabled"], true);
  EXPECT_EQ(st["detection"]["totals"], j["totals"]);

  StatusSnapshot bad = s;
  bad.detection.faces_count = 1000;  // clamped to the array
  bad.detection.faces[0].outcome =
      static_cast<rapport::perception::FaceOutcome>(200);  // an unknown outcome is "?", never out of bounds
  const ojson jb = detections_json(bad);
  EXPECT_EQ(jb["faces"].size(), static_cast<std::size_t>(kMaxFaces));
  EXPECT_EQ(jb["faces"][0]["outcome"], "?");
}

TEST(StatusJson, DetectionLogLine) {
  const StatusSnapshot s = detection_snapshot();
  const std::string line = detection_log_line(812, s.detection);
  EXPECT_EQ(
      line.rfind(
          "frame 812: 3 face(s), 1 accepted; [148,52,30,31] 1.98 m accepted (VisiblePerson 0.91, SimilarDepth 0.96)",
          0),
      0u)
      << line;
  EXPECT_NE(line.find("4.50 m fst1 (VisiblePerson 0.25"), std::string::npos) << line;
  EXPECT_NE(line.find("nan m no_depth"), std::string::npos) << line;
}

TEST(StatusJson, StatusErrorAndUptimeBeforeFirstSnapshot) {
  StatusSnapshot s;
  s.source_state = rapport::hal::SourceState::Failed;
  std::strcpy(s.source_error, "camera unplugged");
  const ojson j = status_json(s, 5'000'000'000LL, {});
  EXPECT_EQ(j["source"]["state"], "failed");
  EXPECT_EQ(j["source"]["error"], "camera unplugged");
  EXPECT_EQ(j["uptime_s"], 0.0);
}

TEST(StatusJson, UnterminatedAndInvalidUtf8StringsAreSafe) {
  StatusSnapshot s;
  std::memset(s.source_kind, 'k', sizeof s.source_kind);  // no terminator
  std::strcpy(s.source_error, "bad \xff\xfe bytes");
  const std::string line = to_line(status_json(s, 0, {}));
  ASSERT_GE(line.size(), 2u);
  EXPECT_EQ(line.substr(line.size() - 2), "\r\n");
  const ojson j = ojson::parse(line);
  EXPECT_EQ(j["source"]["kind"].get<std::string>(), std::string(sizeof s.source_kind, 'k'));
  EXPECT_NE(j["source"]["error"].get<std::string>().find("bad "), std::string::npos);
}

TEST(StatusJson, PersonShape) {
  rapport::hal::Person p;
  p.id = 3;
  p.head_px[0] = 160.25f;
  p.head_px[1] = 80.f;
  p.face_rect[0] = 150;
  p.face_rect[1] = 70;
  p.face_rect[2] = 20;
  p.face_rect[3] = 24;
  p.position_m[0] = 0.1f;
  p.position_m[1] = -0.2f;
  p.position_m[2] = 2.5f;
  p.distance_m = 2.51f;
  p.angle_deg = 2.3f;
  p.confidence = 0.9f;
  p.occluded_fraction = 0.25f;
  p.age_frames = 45;
  p.interest = 0.8f;
  p.human_response = 0.6f;
  const ojson j = person_json(p);
  EXPECT_EQ(keys(j), (std::vector<std::string>{"id",
                                               "head_px",
                                               "face_rect",
                                               "position_m",
                                               "distance_m",
                                               "angle_deg",
                                               "confidence",
                                               "occluded_fraction",
                                               "age_frames",
                                               "head_pose",
                                               "head_pose_prob",
                                               "yaw_deg",
                                               "pitch_deg",
                                               "smile",
                                               "average_frontal_face",
                                               "average_smile",
                                               "arms",
                                               "attention_demand",
                                               "arms_information",
                                               "head_motion",
                                               "gestures_gated",
                                               "amount_non_occluded",
                                               "attention",
                                               "interest",
                                               "engagement",
                                               "engagement_value",
                                               "human_response"}));
  EXPECT_EQ(j["face_rect"], ojson({150, 70, 20, 24}));
  EXPECT_DOUBLE_EQ(j["position_m"][2].get<double>(), 2.5);
  EXPECT_DOUBLE_EQ(j["distance_m"].get<double>(), 2.51);
  EXPECT_EQ(j["age_frames"], 45);
  EXPECT_DOUBLE_EQ(j["human_response"].get<double>(), 0.6);
  EXPECT_DOUBLE_EQ(j["amount_non_occluded"].get<double>(), 0.75);  // 1 - occluded_fraction
  // Not seen: head_pose is null; seen, the class letter and its probabilities.
  EXPECT_TRUE(j["head_pose"].is_null());
  p.head_pose = 2;
  p.head_pose_prob[2] = 0.7f;
  p.yaw_deg = -41.26f;
  p.smile = 0.25f;
  const ojson k = person_json(p);
  EXPECT_EQ(k["head_pose"], "C");
  EXPECT_DOUBLE_EQ(k["head_pose_prob"][2].get<double>(), 0.7);
  EXPECT_DOUBLE_EQ(k["yaw_deg"].get<double>(), -41.3);
  EXPECT_DOUBLE_EQ(k["smile"].get<double>(), 0.25);
  // Gestures: both arms always, by the person's own side; head motion null
  // until analysed, then its label, degree and HM.
  EXPECT_EQ(j["arms"]["left"], ojson::parse(R"({"state":"down","raised":0.0,"extended":0.0,"moving":0.0})"));
  EXPECT_TRUE(j["head_motion"].is_null());
  EXPECT_EQ(j["gestures_gated"], false);
  EXPECT_EQ(j["engagement"], "UNKNOWN");
  p.arms[1].state = rapport::hal::ArmPose::Moving;
  p.arms[1].raised = 0.9f;
  p.arms[1].moving = 0.8f;
  p.head_motion = static_cast<std::int8_t>(rapport::hal::HeadGesture::Shaking);
  p.head_motion_degree = 0.7f;
  p.head_motion_hm = 0.15f;
  const ojson g = person_json(p);
  EXPECT_EQ(g["arms"]["right"]["state"], "moving");
  EXPECT_DOUBLE_EQ(g["arms"]["right"]["raised"].get<double>(), 0.9);
  EXPECT_EQ(g["arms"]["left"]["state"], "down");
  EXPECT_EQ(g["head_motion"], ojson::parse(R"({"gesture":"shaking","degree":0.7,"hm":0.15})"));
}

TEST(StatusJson, PeopleCountIsClamped) {
  StatusSnapshot s;
  s.people.count = 9;
  EXPECT_EQ(people_json(s)["people"].size(), static_cast<std::size_t>(kMaxPeople));
  EXPECT_EQ(status_json(s, 0, {})["people"], kMaxPeople);
  s.people.count = -2;
  EXPECT_TRUE(people_json(s)["people"].empty());
  EXPECT_TRUE(people_json(s)["people"].is_array());
}

TEST(StatusJson, FrameShape) {
  FrameReport r;
  r.sequence = 99;
  r.capture_wall_ns = 1'797'106'669'500'000'000LL;
  r.frame_ms = 7.5f;
  r.latency_ms = std::numeric_limits<float>::quiet_NaN();
  r.people.count = 2;
  const ojson j = frame_json(r);
  EXPECT_EQ(keys(j), (std::vector<std::string>{"class", "sequence", "time", "frame_ms", "latency_ms", "people"}));
  EXPECT_EQ(j["class"], "FRAME");
  EXPECT_EQ(j["time"], "2026-12-12T20:17:49.500Z");
  EXPECT_EQ(j["people"].size(), 2u);
  // NaN cannot be JSON: it goes out as null.
  EXPECT_NE(to_line(j).find("\"latency_ms\":null"), std::string::npos);
}
