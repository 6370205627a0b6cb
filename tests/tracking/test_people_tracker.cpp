// The people tracker's life cycle (start on accepted faces, end without
// support, one track per person, at most max_people, nearest first) on
// synthetic frames. Detections are built from the truth faces so each test
// controls exactly what the detector "accepted"; truth depth and a truth
// foreground stand in for stereo and background subtraction.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "rapport/perception/fuzzy/fcl.hpp"
#include "rapport/perception/people/person_tests.hpp"
#include "rapport/perception/tracking/people_tracker.hpp"
#include "rapport/realtime/alloc_counter.hpp"
#include "tracking_frames.hpp"

using namespace rapport;
using namespace rapport::perception;

namespace {

fuzzy::Engine load(const char* name) {
  auto e = fuzzy::load_fcl(std::string(RAPPORT_SOURCE_DIR "/config/fuzzy/") + name + ".fcl");
  EXPECT_TRUE(e) << e.message();
  return std::move(e).value();
}

Status init_tracker(PeopleTracker& t, const hal::StereoCalibration& calib, TrackingConfig cfg = {}) {
  return t.init(cfg, calib, {load("FSRI"), load("FSFI"), load("FSC"), load("FSPPDI"), load("FSTI")});
}

// Three people side by side at 1.8, 2.6 and 3.4 m walking slowly right,
// none hiding another's face. Procedural faces: frontal, yaw 0.
const char* kThree = R"([scenario]
loop = false
duration_s = 6.0
[[person]]
id = 1
shirt_color = [190, 40, 40]
path = [[0.0, -0.45, 1.8], [6.0, -0.3, 1.8]]
[[person]]
id = 2
shirt_color = [40, 150, 70]
path = [[0.0, 0.1, 2.6], [6.0, 0.25, 2.6]]
[[person]]
id = 3
shirt_color = [40, 60, 190]
path = [[0.0, 0.75, 3.4], [6.0, 0.9, 3.4]]
)";

// One person walking right out of the image (x = 2.5 m at 2 m is outside
// the 320 px / f 400 field of view) and staying out.
const char* kLeaving = R"([scenario]
loop = false
duration_s = 8.0
[[person]]
id = 1
shirt_color = [190, 40, 40]
path = [[0.0, 0.0, 2.0], [2.0, 0.3, 2.0], [4.0, 2.5, 2.0], [8.0, 2.5, 2.0]]
)";

// A sequence with per-frame truth, the occlusion map, and detections made
// from the truth faces: what the detector would accept on a perfect day.
class World {
 public:
  explicit World(const char* toml) : seq(toml) {
    error = seq.error;
    if (error.empty() && !occlusion.init(seq.calib.image_size, {}, seq.calib)) error = "occlusion map";
    calib = seq.calib;
  }
  bool frame(int index) {
    occlusion.clear();
    return seq.render(static_cast<std::uint64_t>(index));
  }
  // Truth faces of the listed people as accepted detections, nearest first.
  DetectionFrame accept(const std::vector<int>& ids) {
    n_ = 0;
    for (int id : ids) {
      const hal::PersonTruth* p = seq.person(id);
      if (!p || !p->in_view || n_ >= reports_.size()) continue;
      FaceReport& r = reports_[n_++];
      r = FaceReport{};
      r.rect = test::detector_box(*p, seq.calib);
      r.depth_m = face_depth(p->face_rect, seq.frame.truth.depth_m);
      r.outcome = FaceOutcome::Accepted;
      r.measures.non_occluded_ratio = 1.f;
    }
    DetectionFrame d;
    d.faces = std::span<const FaceReport>(reports_.data(), n_);
    d.accepted = static_cast<int>(n_);
    d.foreground = ForegroundKind::Background;
    return d;
  }
  std::vector<cv::Rect> truth_faces() const {
    std::vector<cv::Rect> v;
    for (int i = 0; i < seq.frame.truth.count; ++i)
      if (seq.frame.truth.people[static_cast<std::size_t>(i)].in_view)
        v.push_back(test::detector_box(seq.frame.truth.people[static_cast<std::size_t>(i)], seq.calib));
    return v;
  }
  const hal::PersonTruth* person(int id) const { return seq.person(id); }
  bool begin(PeopleTracker& t, std::span<const cv::Rect> faces) {
    return t.begin_frame(seq.frame.right, seq.gray, seq.frame.truth.depth_m, seq.foreground, occlusion, faces);
  }
  // One frame of the tracker with `faces` offered to the short-cut and
  // `accepted` as the detector's new people; the steps in the order taken.
  // begin_frame() failing shows as a step with slot -2.
  std::vector<TrackStep> step(PeopleTracker& t, std::span<const cv::Rect> faces, const DetectionFrame& accepted,
                              int particles = 50) {
    std::vector<TrackStep> steps;
    steps.reserve(PeopleTracker::kMaxTracks + 1);
    if (!begin(t, faces)) {
      steps.push_back(TrackStep{-2});
      return steps;
    }
    while (t.pending() > 0) steps.push_back(t.step_next(particles));
    t.end_frame(accepted);
    return steps;
  }
  std::vector<TrackStep> step(PeopleTracker& t) { return step(t, {}, DetectionFrame{}); }

  test::Sequence seq;
  std::string error;
  hal::StereoCalibration calib;
  OcclusionMap occlusion;

 private:
  std::array<FaceReport, 8> reports_{};
  std::size_t n_ = 0;
};

int count_active(const PeopleTracker& t) { return t.active_count(); }

const Track* track_with_id(const PeopleTracker& t, int id) {
  for (const Track& k : t.tracks())
    if (k.active && k.id == id) return &k;
  return nullptr;
}

}  // namespace

TEST(PeopleTracker, ConfigValidation) {
  TrackingConfig c;
  EXPECT_TRUE(c.validate());
  c.max_people = 0;
  EXPECT_FALSE(c.validate());
  c = {};
  c.max_people = TrackingConfig::kMaxTracks + 1;
  EXPECT_FALSE(c.validate());
  c = {};
  c.lose_after_frames = 0;
  EXPECT_FALSE(c.validate());
  c = {};
  c.displace_margin = 0.5f;
  EXPECT_FALSE(c.validate());
  c = {};
  c.flpf.particles = 0;
  EXPECT_FALSE(c.validate()) << "the FLPF's settings are checked too";
}

// Accepted faces start tracks with fresh ids; the tracks follow their people
// with stable ids, stepped nearest first, and each is drawn into the
// occlusion map with its own label.
TEST(PeopleTracker, StartsOnAcceptedFacesAndKeepsIds) {
  World w(kThree);
  ASSERT_TRUE(w.error.empty()) << w.error;
  PeopleTracker t;
  ASSERT_TRUE(init_tracker(t, w.calib));
  ASSERT_TRUE(w.frame(0));
  ASSERT_TRUE(w.step(t, {}, w.accept({1, 2, 3})).empty());
  ASSERT_EQ(count_active(t), 3);
  std::vector<int> ids;
  for (const Track& k : t.tracks())
    if (k.active) ids.push_back(k.id);
  EXPECT_EQ(ids, (std::vector<int>{1, 2, 3}));
  double worst = 0.0;
  for (int f = 1; f <= 30; ++f) {
    ASSERT_TRUE(w.frame(f));
    const std::vector<cv::Rect> faces = w.truth_faces();
    const std::vector<TrackStep> steps = w.step(t, faces, DetectionFrame{});
    ASSERT_EQ(steps.size(), 3u);
    for (std::size_t i = 0; i < steps.size(); ++i) EXPECT_EQ(steps[i].id, static_cast<int>(i) + 1) << "nearest first";
    // Each track claimed pixels under its own label.
    for (const TrackStep& st : steps) {
      const Track& k = t.tracks()[static_cast<std::size_t>(st.slot)];
      EXPECT_GT(cv::countNonZero(w.occlusion.labels() == k.label), 200) << "track " << k.id;
    }
    for (int id = 1; id <= 3; ++id) {
      const Track* k = track_with_id(t, id);
      ASSERT_NE(k, nullptr) << "track " << id << " lost at frame " << f;
      worst = std::max(worst, cv::norm(k->head_px - w.person(id)->head_px));
    }
  }
  std::printf("worst head error over 30 frames, 3 people: %.1f px\n", worst);
  EXPECT_LT(worst, 10.0);
  EXPECT_EQ(t.totals().started, 3u);
  EXPECT_EQ(t.totals().ended, 0u);
}

// Without detections the particles alone follow the three people.
TEST(PeopleTracker, FollowsWithoutDetections) {
  World w(kThree);
  ASSERT_TRUE(w.error.empty()) << w.error;
  PeopleTracker t;
  ASSERT_TRUE(init_tracker(t, w.calib));
  ASSERT_TRUE(w.frame(0));
  (void)w.step(t, {}, w.accept({1, 2, 3}));
  double worst = 0.0;
  for (int f = 1; f <= 20; ++f) {
    ASSERT_TRUE(w.frame(f));
    ASSERT_EQ(w.step(t).size(), 3u);
    for (int id = 1; id <= 3; ++id) {
      const Track* k = track_with_id(t, id);
      ASSERT_NE(k, nullptr);
      worst = std::max(worst, cv::norm(k->head_px - w.person(id)->head_px));
    }
  }
  std::printf("worst head error, no detections: %.1f px\n", worst);
  EXPECT_LT(worst, 15.0);
  EXPECT_EQ(t.totals().shortcuts, 0u);
}

// A face accepted on someone already tracked (the detector's distNewFace
// test should prevent it; the life cycle must not rely on that) starts
// nothing, in the same frame or later.
TEST(PeopleTracker, OnePersonOneTrack) {
  World w(kThree);
  ASSERT_TRUE(w.error.empty()) << w.error;
  PeopleTracker t;
  ASSERT_TRUE(init_tracker(t, w.calib));
  ASSERT_TRUE(w.frame(0));
  (void)w.step(t, {}, w.accept({1, 1}));
  EXPECT_EQ(count_active(t), 1);
  ASSERT_TRUE(w.frame(1));
  (void)w.step(t, w.truth_faces(), w.accept({2, 1}));
  EXPECT_EQ(count_active(t), 2);
  EXPECT_EQ(t.totals().merged, 2u);
  EXPECT_NE(track_with_id(t, 1), nullptr);
  EXPECT_NE(track_with_id(t, 2), nullptr);
}

// max_people = 2 with three accepted: the two nearest. Then with one slot,
// a much nearer newcomer displaces a far track; a farther one does not.
TEST(PeopleTracker, MaxPeoplePrefersTheNearest) {
  World w(kThree);
  ASSERT_TRUE(w.error.empty()) << w.error;
  TrackingConfig cfg;
  cfg.max_people = 2;
  PeopleTracker t;
  ASSERT_TRUE(init_tracker(t, w.calib, cfg));
  ASSERT_TRUE(w.frame(0));
  (void)w.step(t, {}, w.accept({1, 2, 3}));
  ASSERT_EQ(count_active(t), 2);
  for (const Track& k : t.tracks())
    if (k.active) {
      EXPECT_LT(k.depth_m, 3.0f) << "the 3.4 m person is the one left out";
    }

  cfg.max_people = 1;
  PeopleTracker one;
  ASSERT_TRUE(init_tracker(one, w.calib, cfg));
  (void)w.step(one, {}, w.accept({3}));
  ASSERT_EQ(count_active(one), 1);
  ASSERT_TRUE(w.frame(1));
  (void)w.step(one, w.truth_faces(), w.accept({2}));  // 2.6 vs 3.4 m: under the margin
  EXPECT_EQ(one.totals().displaced, 0u);
  ASSERT_TRUE(w.frame(2));
  (void)w.step(one, w.truth_faces(), w.accept({1}));  // 1.8 vs 3.4 m
  EXPECT_EQ(one.totals().displaced, 1u);
  ASSERT_EQ(count_active(one), 1);
  const Track* k = track_with_id(one, 2);
  ASSERT_NE(k, nullptr) << "the newcomer gets the next id";
  EXPECT_LT(cv::norm(k->head_px - w.person(1)->head_px), 5.0);
}

// A person walking out of the image: the track ends soon after, and nothing
// is tracked while the room is empty.
TEST(PeopleTracker, EndsWhenThePersonLeaves) {
  World w(kLeaving);
  ASSERT_TRUE(w.error.empty()) << w.error;
  PeopleTracker t;
  ASSERT_TRUE(init_tracker(t, w.calib));
  ASSERT_TRUE(w.frame(0));
  (void)w.step(t, {}, w.accept({1}));
  ASSERT_EQ(count_active(t), 1);
  int left_at = -1, ended_at = -1;
  for (int f = 1; f < 100 && ended_at < 0; f += 1) {
    ASSERT_TRUE(w.frame(f));
    if (left_at < 0 && !w.person(1)->in_view) left_at = f;
    (void)w.step(t);
    if (count_active(t) == 0) ended_at = f;
  }
  std::printf("head left the image at frame %d, track ended at frame %d\n", left_at, ended_at);
  ASSERT_GT(left_at, 0);
  ASSERT_GT(ended_at, 0) << "the track never ended";
  EXPECT_LE(ended_at, left_at + t.config().lose_after_frames + 1);
  EXPECT_EQ(t.totals().ended, 1u);
}

// With nothing to support it (an empty foreground: every particle weighs
// nothing), a track ends after exactly lose_after_frames frames, in place.
TEST(PeopleTracker, EndsAfterLoseAfterFramesWithoutSupport) {
  World w(kThree);
  ASSERT_TRUE(w.error.empty()) << w.error;
  TrackingConfig cfg;
  cfg.lose_after_frames = 5;
  PeopleTracker t;
  ASSERT_TRUE(init_tracker(t, w.calib, cfg));
  ASSERT_TRUE(w.frame(0));
  (void)w.step(t, {}, w.accept({2}));
  ASSERT_EQ(count_active(t), 1);
  for (int f = 1; f <= 5; ++f) {
    ASSERT_TRUE(w.frame(f));
    w.seq.foreground.setTo(0);
    const std::vector<TrackStep> steps = w.step(t);
    ASSERT_EQ(steps.size(), 1u) << "frame " << f;
    EXPECT_EQ(t.tracks()[static_cast<std::size_t>(steps[0].slot)].lost_frames, f) << "counted across frames";
    EXPECT_EQ(count_active(t), f < 5 ? 1 : 0) << "frame " << f;
  }
  EXPECT_EQ(t.totals().ended, 1u);
  EXPECT_EQ(t.totals().left_view, 0u);
  EXPECT_EQ(t.totals().lost_steps, 5u);
}

TEST(PeopleTracker, BadFramesAreRefused) {
  World w(kThree);
  ASSERT_TRUE(w.error.empty()) << w.error;
  PeopleTracker t;
  ASSERT_TRUE(init_tracker(t, w.calib));
  ASSERT_TRUE(w.frame(0));
  const cv::Mat small(120, 160, CV_8UC3, cv::Scalar::all(0));
  EXPECT_FALSE(t.begin_frame(small, w.seq.gray, w.seq.frame.truth.depth_m, w.seq.foreground, w.occlusion, {}));
  const cv::Mat wrong_depth(w.calib.image_size, CV_8UC1, cv::Scalar::all(0));
  EXPECT_FALSE(t.begin_frame(w.seq.frame.right, w.seq.gray, wrong_depth, w.seq.foreground, w.occlusion, {}));
  EXPECT_EQ(t.pending(), 0);
  EXPECT_EQ(t.step_next(50).slot, -1);
  PeopleTracker never_initialised;
  EXPECT_FALSE(never_initialised.begin_frame(w.seq.frame.right, w.seq.gray, w.seq.frame.truth.depth_m, w.seq.foreground,
                                             w.occlusion, {}));
}

// After the first frames, a whole frame of the life cycle (begin, steps, end
// with new people) allocates nothing.
TEST(PeopleTracker, FrameDoesNotAllocate) {
  World w(kThree);
  ASSERT_TRUE(w.error.empty()) << w.error;
  PeopleTracker t;
  ASSERT_TRUE(init_tracker(t, w.calib));
  ASSERT_TRUE(w.frame(0));
  const DetectionFrame three = w.accept({1, 2, 3});
  const std::vector<cv::Rect> faces = w.truth_faces();
  for (int i = 0; i < 3; ++i) {
    (void)w.begin(t, faces);
    while (t.pending() > 0) (void)t.step_next(50);
    t.end_frame(i == 0 ? three : DetectionFrame{});
    w.occlusion.clear();
  }
  std::uint64_t allocs = 0;
  for (int i = 0; i < 5; ++i) {
    realtime::AllocationScope scope;
    w.occlusion.clear();
    ASSERT_TRUE(w.begin(t, faces));
    while (t.pending() > 0) (void)t.step_next(50);
    t.end_frame(three);  // the same people accepted again: merged away within the frame
    allocs += scope.count();
  }
  EXPECT_EQ(allocs, 0u);
  EXPECT_EQ(count_active(t), 3);
}
