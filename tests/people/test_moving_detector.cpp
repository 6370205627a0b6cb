// Detection while the robot turns (PeopleDetector::set_moving): the near
// field stands in for the background, a person is still found while a face
// poster on a wall within the near field's range is not (the wall is not in
// the near field, and a poster face that passes its gate does not stand out
// in depth), and the background is relearnt after the turn. Procedural
// faces: needs nothing from ../shared.
#include <gtest/gtest.h>

#include <string>

#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "rapport/perception/detection/people_detector.hpp"
#include "rapport/perception/fuzzy/fcl.hpp"

using namespace rapport;
using namespace rapport::perception;
namespace syn = rapport::drivers::synthetic;

namespace {

// The background is learnt over the first 2 s (30 frames) of an empty view;
// the person walks in and stops at 2 m, facing the camera. The camera then
// turns 20 degrees to its right at 10 degrees/s, from 3.5 s to 5.5 s. A face
// poster on the back wall, 4 m away (in the near field), is in view before
// and after the turn.
const char* kTurn = R"([scenario]
fps = 15.0
duration_s = 10.0
loop = false
seed = 5
[camera]
pan = [[0.0, 0.0], [3.5, 0.0], [5.5, 20.0]]
[room]
depth_m = 4.0
[[poster]]
wall = "back"
center = [1.0, 1.45]
size = [0.5, 0.7]
kind = "face"
[[person]]
id = 1
path = [[0.0, 2.6, 2.0], [1.8, 2.6, 2.0], [2.6, 0.2, 2.0]]
yaw = [[0.0, -6.0]]
)";

struct Phase {
  int frames = 0;
  int person = 0;       // frames the person was accepted
  int poster = 0;       // frames a face on the poster was accepted
  int poster_seen = 0;  // poster faces the detector found and the tests judged
};

}  // namespace

TEST(MovingDetector, FindsThePersonNotThePosterWhileTurningThenRelearns) {
  auto sc = syn::parse_scenario(kTurn, "turn.toml", ".");
  ASSERT_TRUE(sc) << sc.message();
  syn::SyntheticOptions so;
  so.pacing = syn::Pacing::AsFastAsPossible;
  syn::SyntheticSource src(sc.value(), so);
  ASSERT_TRUE(src.open());
  const hal::StereoCalibration calib = src.calibration();
  DetectionConfig cfg;
  cfg.faces.camera_height_m = static_cast<float>(sc.value().camera.height_m);
  auto f1 = fuzzy::load_fcl(RAPPORT_SOURCE_DIR "/config/fuzzy/FST1.fcl");
  auto f2 = fuzzy::load_fcl(RAPPORT_SOURCE_DIR "/config/fuzzy/FST2.fcl");
  ASSERT_TRUE(f1 && f2);
  PeopleDetector det;
  const Status st = det.init(cfg, calib, std::move(f1.value()), std::move(f2.value()));
  ASSERT_TRUE(st) << st.message();
  hal::StereoFrame frame;
  frame.allocate(calib.image_size, true);

  Phase still, turning, relearning, relearnt;
  ForegroundKind last = ForegroundKind::Learning;
  bool turned = false;
  for (int i = 0; i < sc.value().frame_count(); ++i) {
    ASSERT_EQ(src.render(static_cast<std::uint64_t>(i), frame), hal::GrabStatus::Ok);
    const bool moving = frame.truth.camera_pan_rate_dps != 0.f;  // what the controller knows
    turned = turned || moving;
    det.set_moving(moving);
    ASSERT_TRUE(det.prepare(frame.left, frame.right));
    const DetectionFrame& d = det.detect();
    EXPECT_EQ(d.foreground, det.foreground_kind());
    if (moving) {
      EXPECT_EQ(d.foreground, ForegroundKind::NearField) << "frame " << i;
    }
    // The near field holds from the start of the turn until the relearnt
    // model is ready, never longer than its learning frames after the stop.
    if (last == ForegroundKind::Background && d.foreground == ForegroundKind::NearField) {
      EXPECT_TRUE(moving) << "frame " << i;
    }
    last = d.foreground;
    if (d.foreground == ForegroundKind::Learning) continue;
    // The status shows the fraction of the mask the frame used.
    EXPECT_NEAR(d.foreground_fraction,
                cv::countNonZero(det.foreground()) / static_cast<double>(det.foreground().total()), 1e-9)
        << "frame " << i;
    Phase& r = !turned ? still : moving ? turning : d.foreground == ForegroundKind::NearField ? relearning : relearnt;
    ++r.frames;
    const cv::Rect truth_face = frame.truth.people[0].face_rect;
    for (const FaceReport& f : d.faces) {
      const cv::Point c(f.rect.x + f.rect.width / 2, f.rect.y + f.rect.height / 2);
      const bool person = truth_face.contains(c);  // nothing else in the room has a face
      if (!person && f.outcome != FaceOutcome::NoDepth) ++r.poster_seen;
      if (f.outcome != FaceOutcome::Accepted) continue;
      ++(person ? r.person : r.poster);
    }
  }
  // 3.5-5.5 s turning; relearning until the model has learnt its frames
  // (it is ready on the last); the rest on the new model.
  EXPECT_GE(turning.frames, 28);
  EXPECT_EQ(relearning.frames, cfg.background.learn_frames - 1);
  EXPECT_GE(relearnt.frames, 35);
  EXPECT_GE(still.person, still.frames / 2);
  EXPECT_GE(turning.person, turning.frames * 6 / 10);
  EXPECT_GE(relearning.person, relearning.frames * 6 / 10);
  // The relearnt model learnt the person standing there; the search where
  // the mask says background finds and unlearns them.
  EXPECT_GE(relearnt.person, relearnt.frames * 6 / 10);
  EXPECT_EQ(still.poster + turning.poster + relearning.poster + relearnt.poster, 0);
  // ... and not only because the poster went unseen: some of its faces
  // passed the near field's gate and faced the tests.
  EXPECT_GE(turning.poster_seen + relearning.poster_seen, 3);
}
