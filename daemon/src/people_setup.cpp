#include "rapport/daemon/people_setup.hpp"

#include <cstdio>

#include "rapport/perception/faces/face_detector.hpp"
#include "rapport/perception/fuzzy/fcl.hpp"
#include "rapport/perception/head_motion/head_motion.hpp"
#include "rapport/perception/learning/builtin_models.hpp"
#include "rapport/perception/learning/face_estimator.hpp"
#include "rapport/perception/scores/score_systems.hpp"
#include "rapport/perception/tracking/flpf_rule_bases.hpp"

namespace rapport::daemon {

namespace perc = rapport::perception;

perc::PeopleFrameConfig people_frame_config(const DetectionSettings& detection, const TrackingSettings& tracking) {
  perc::PeopleFrameConfig pc;
  pc.detection = detection.enabled;
  pc.detector = detection.perception;
  pc.tracking = detection.enabled && tracking.enabled;
  pc.tracker = tracking.perception;
  return pc;
}

Status init_people(perc::PeopleFrame& people, const DetectionSettings& detection, const TrackingSettings& tracking,
                   const CueSettings& cue_settings, const hal::StereoCalibration& calib,
                   std::span<const perc::cues::CueEntry> cues, double fps, perc::PeopleDetector* shared) {
  const perc::PeopleFrameConfig pc = people_frame_config(detection, tracking);
  std::optional<perc::PeopleRuleBases> rules;
  if (pc.detection) {
    auto loaded = perc::load_people_rule_bases(detection.fuzzy_dir);
    if (!loaded) return Status::error("[detection] fuzzy_dir: " + loaded.message());
    rules.emplace(std::move(loaded.value()));
  }
  perc::cues::CueSetup setup;
  setup.calib = calib;
  setup.body = detection.perception.body;
  setup.fps = fps;
  setup.fuzzy_dir = detection.fuzzy_dir;
  setup.models_dir = cue_settings.models_dir;
  setup.face_method = cue_settings.face_method;
  setup.smoothing = cue_settings.smoothing;
  setup.gate_on_interest = cue_settings.gate_on_interest;
  // Its messages name the part ("detection: ...", "tracking: ...", "cue X: ...").
  return people.init(pc, calib, std::move(rules), cues, setup, shared);
}

namespace {
constexpr const char* kDetectionRules[] = {"FST1", "FST2"};
constexpr const char* kTrackingRules[] = {"FSRI", "FSFI", "FSC", "FSPPDI", "FSTI"};
}  // namespace

std::vector<std::string> people_files(const DetectionSettings& settings, bool tracking, const CueSettings& cues) {
  std::vector<std::string> out;
  if (!settings.enabled) return out;
  for (const char* n : kDetectionRules) out.push_back(fuzzy::rule_base_origin(settings.fuzzy_dir, n));
  if (tracking) {
    for (const char* n : kTrackingRules) out.push_back(fuzzy::rule_base_origin(settings.fuzzy_dir, n));
    // The score cues' (perception/scores); they run on tracked people.
    for (const std::string_view n : perc::scores::kScoreRuleBases)
      out.push_back(fuzzy::rule_base_origin(settings.fuzzy_dir, n));
    out.push_back(fuzzy::rule_base_origin(settings.fuzzy_dir, perc::head_motion::kRuleBase));
  }
  out.push_back(settings.perception.faces.cascade_path);
  perc::learning::FaceMethod method{};
  if (tracking && perc::learning::parse_face_method(cues.face_method, method))
    for (const std::string& m : perc::learning::face_method_models(method))
      out.push_back(perc::learning::face_model_origin(cues.models_dir, m));
  return out;
}

Status check_people_files(const DetectionSettings& settings, bool tracking, const CueSettings& cues) {
  if (!settings.enabled) return Status::ok();
  for (const char* name : kDetectionRules)
    if (auto e = fuzzy::load_rule_base(settings.fuzzy_dir, name); !e)
      return Status::error("[detection] fuzzy_dir: " + e.message());
  if (tracking)
    if (auto r = perc::load_flpf_rule_bases(settings.fuzzy_dir); !r)
      return Status::error("[detection] fuzzy_dir (the tracker's rule bases): " + r.message());
  if (std::FILE* f = std::fopen(settings.perception.faces.cascade_path.c_str(), "rb")) {
    std::fclose(f);
  } else {
    return Status::error("[detection] cascade: cannot read '" + settings.perception.faces.cascade_path +
                         "' (Debian package opencv-data)");
  }
  // Loaded whole, as the detector will: a directory or a file of another
  // kind fails here, not at start-up.
  {
    perc::FaceDetector detector;
    if (Status s = detector.init(settings.perception.faces, cv::Size(320, 240), 300.0); !s)
      return Status::error("[detection] cascade: " + s.message());
  }
  // The cues run on tracked people; loading their files checks them whole.
  if (tracking) {
    perc::scores::ScoreSystems scores;
    if (Status s = scores.init(settings.fuzzy_dir); !s)
      return Status::error("[detection] fuzzy_dir (the scores' rule bases): " + s.message());
    perc::head_motion::HeadMotionCue head_motion;
    perc::cues::CueSetup setup;
    setup.fuzzy_dir = settings.fuzzy_dir;
    if (Status s = head_motion.init(setup); !s) return Status::error("[detection] fuzzy_dir: " + s.message());
  }
  perc::learning::FaceMethod method{};
  if (tracking && perc::learning::parse_face_method(cues.face_method, method)) {
    perc::learning::FaceEstimator estimator;
    if (Status s = estimator.init(cues.models_dir, method, 1); !s)
      return Status::error("[cues] models_dir: " + s.message());
  }
  return Status::ok();
}

}  // namespace rapport::daemon
