// Scenario parsing: clear errors naming file, key and reason; shipped files load.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "synth_test_util.hpp"

namespace rapport::drivers::synthetic {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::string& toml) {
  auto r = parse_scenario(toml, "bad.toml", ".");
  EXPECT_FALSE(r.is_ok());
  return r.message();
}

TEST(SyntheticScenario, BadKeyTypeNamesFileKeyAndReason) {
  const std::string m = error_of("[camera]\nwidth = \"wide\"\n");
  EXPECT_THAT(m, HasSubstr("bad.toml"));
  EXPECT_THAT(m, HasSubstr("camera.width"));
  EXPECT_THAT(m, HasSubstr("expected an integer, got a string"));
  EXPECT_THAT(error_of("[scenario]\nloop = 1\n"), HasSubstr("scenario.loop: expected true or false"));
  EXPECT_THAT(error_of("[room]\nwall_color = [1, 2]\n"), HasSubstr("room.wall_color: expected an array of 3"));
  EXPECT_THAT(error_of("[camera]\nbaseline_m = -1.0\n"), HasSubstr("camera.baseline_m: value -1 outside"));
}

TEST(SyntheticScenario, UnknownArmStateIsRejected) {
  const std::string m =
      error_of("[[person]]\npath = [[0.0, 0.0, 2.0]]\nleft_arm = [[0.0, \"down\"], [1.0, \"flapping\"]]\n");
  EXPECT_THAT(m, HasSubstr("bad.toml: person[0].left_arm[1][1]: unknown value 'flapping'"));
  EXPECT_THAT(m, HasSubstr("down, raised, extended, waving"));
}

TEST(SyntheticScenario, StructuralErrors) {
  EXPECT_THAT(error_of("[camera]\nwidht = 320\n"), HasSubstr("camera.widht: unknown key"));
  EXPECT_THAT(error_of("[[person]]\nid = 1\n"), HasSubstr("person[0]: a person needs a path or a trajectory"));
  EXPECT_THAT(error_of("[[person]]\npath = [[1.0, 0.0, 2.0], [0.5, 0.0, 3.0]]\n"),
              HasSubstr("person[0].path[1]: key times must increase"));
  EXPECT_THAT(error_of("[[person]]\nid=1\npath = [[0.0, 0.0, 2.0]]\n[[person]]\nid=1\npath = [[0.0, 1.0, 2.0]]\n"),
              HasSubstr("person[1].id: duplicate id 1"));
  std::string seven;
  for (int i = 0; i < 7; ++i) seven += "[[person]]\npath = [[0.0, 0.0, 2.0]]\n";
  EXPECT_THAT(error_of(seven), HasSubstr("person[6]: at most 6 people"));
  EXPECT_THAT(error_of("[[board]]\nsquares = [10, 7]\n"), HasSubstr("board[0].pose: a board needs at least one"));
  EXPECT_THAT(error_of("[[board]]\nsquares = [9.5, 7]\npose = [[0.0, 0, 1.2, 1, 0, 0, 0]]\n"),
              HasSubstr("board[0].squares: expected whole numbers of squares"));
  EXPECT_THAT(error_of("[[board]]\npose = [[0.0, 0, 1.2, 1]]\n"),
              HasSubstr("board[0].pose[0]: expected [time, x, y, z, yaw, pitch, roll]"));
  // TOML syntax errors carry line and column.
  EXPECT_THAT(error_of("[camera\nwidth = 3\n"), HasSubstr("bad.toml:1:"));
}

TEST(SyntheticScenario, ActivitiesForEvaluation) {
  auto r = parse_scenario("[[activity]]\nname = \"greeting\"\nstart_s = 2.0\nstop_s = 9.5\n"
                          "[[activity]]\nname = \"game\"\nstart_s = 9.5\nstop_s = 20\n",
                          "ok.toml", ".");
  ASSERT_TRUE(r.is_ok()) << r.message();
  ASSERT_EQ(r.value().activities.size(), 2u);
  EXPECT_EQ(r.value().activities[0].name, "greeting");
  EXPECT_EQ(r.value().activities[0].start_s, 2.0);
  EXPECT_EQ(r.value().activities[1].stop_s, 20.0);
  EXPECT_THAT(error_of("[[activity]]\nname = \"a\"\nstart_s = 3.0\nstop_s = 1.0\n"),
              HasSubstr("activity[0].stop_s: must be after start_s"));
  EXPECT_THAT(error_of("[[activity]]\nname = \"a\"\nstart_s = 3.0\n"),
              HasSubstr("activity[0]: an activity needs start_s and stop_s"));
  EXPECT_THAT(error_of("[[activity]]\nstart_s = 1.0\nstop_s = 2.0\n"),
              HasSubstr("activity[0].name: an activity needs a name"));
  EXPECT_THAT(error_of("[[activity]]\nname = \"a\"\nbegin = 1.0\n"), HasSubstr("activity[0].begin: unknown key"));
}

TEST(SyntheticScenario, MissingFileNamesThePath) {
  auto r = load_scenario("/nonexistent/dir/nothing.toml");
  ASSERT_FALSE(r.is_ok());
  EXPECT_THAT(r.message(), HasSubstr("/nonexistent/dir/nothing.toml"));
  EXPECT_THAT(r.message(), HasSubstr("cannot open"));
  // A missing trajectory file is named too.
  const std::string m = error_of("[[person]]\n[person.trajectory]\nfile = \"/nonexistent/obsmat.txt\"\nid = 3\n");
  EXPECT_THAT(m, HasSubstr("person[0].trajectory"));
  EXPECT_THAT(m, HasSubstr("/nonexistent/obsmat.txt"));
}

TEST(SyntheticScenario, DefaultIsCompiledInAndIdenticalToTestsCopy) {
  std::ifstream in(std::string(RAPPORT_SCENARIO_DIR) + "/default.toml", std::ios::binary);
  ASSERT_TRUE(in.good());
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), std::string(default_scenario_toml()));
  auto sc = default_scenario();
  ASSERT_TRUE(sc.is_ok()) << sc.message();
  EXPECT_TRUE(sc->loop);
  EXPECT_EQ(sc->camera.width, 320);
  EXPECT_DOUBLE_EQ(sc->camera.focal(), 400.0);
  EXPECT_GE(sc->people.size(), 1u);
  EXPECT_FALSE(sc->posters.empty());
}

TEST(SyntheticScenario, ShippedScenariosLoad) {
  int loaded = 0;
  for (const auto& e : std::filesystem::directory_iterator(RAPPORT_SCENARIO_DIR)) {
    if (e.path().extension() != ".toml") continue;
    auto r = load_scenario(e.path().string());
    // Trajectories and GENKI faces come from ../shared; without it those skip.
    if (!r && !testing::shared_dir_present() &&
        (r.message().find("trajectory") != std::string::npos || r.message().find("faces.dir") != std::string::npos))
      continue;
    ASSERT_TRUE(r.is_ok()) << r.message();
    hal::StereoFrame f;
    testing::render_frame(r.value(), f, 5);
    EXPECT_EQ(f.truth.count, static_cast<int>(r->people.size())) << e.path();
    ++loaded;
  }
  EXPECT_GE(loaded, 5);
}

// The detection-evaluation scenarios: finite, nobody in view while the
// background model learns (first 2 s), GENKI faces, posters following them.
TEST(SyntheticScenario, DetectionScenariosAreFiniteAndStartEmpty) {
  if (!testing::shared_dir_present()) GTEST_SKIP() << "no " << RAPPORT_SHARED_DIR;
  for (const char* name : {"detect_range", "detect_group", "detect_occlusion", "detect_distractors"}) {
    auto sc = load_scenario(std::string(RAPPORT_SCENARIO_DIR) + "/" + name + ".toml");
    ASSERT_TRUE(sc.is_ok()) << sc.message();
    EXPECT_FALSE(sc->loop) << name;
    EXPECT_EQ(sc->frame_count(), 450) << name;
    EXPECT_EQ(sc->faces.source, FaceSource::Genki) << name;
    SyntheticSource src(sc.value(), {Pacing::AsFastAsPossible, {}, 0});
    ASSERT_TRUE(src.open().is_ok()) << src.last_error();
    hal::StereoFrame f;
    for (std::uint64_t i : {0ull, 15ull, 29ull}) {  // t = 0, 1, 1.93 s
      ASSERT_EQ(src.render(i, f), hal::GrabStatus::Ok);
      for (int p = 0; p < f.truth.count; ++p)
        EXPECT_LT(f.truth.people[static_cast<std::size_t>(p)].visible_fraction, 0.05f)
            << name << " person " << p << " frame " << i;
    }
    // ... and people in view later on.
    int seen = 0;
    for (std::uint64_t i = 60; i < 450; i += 30) {
      ASSERT_EQ(src.render(i, f), hal::GrabStatus::Ok);
      for (int p = 0; p < f.truth.count; ++p) seen += f.truth.people[static_cast<std::size_t>(p)].in_view ? 1 : 0;
    }
    EXPECT_GT(seen, 10) << name;
  }
}

TEST(SyntheticScenario, TimeWrapsWhenLooping) {
  Scenario sc;
  sc.fps = 10;
  sc.duration_s = 2;
  sc.loop = true;
  EXPECT_DOUBLE_EQ(sc.time_of(5), 0.5);
  EXPECT_DOUBLE_EQ(sc.time_of(25), 0.5);
  sc.loop = false;
  EXPECT_DOUBLE_EQ(sc.time_of(25), 2.5);
  EXPECT_EQ(sc.frame_count(), 20);
}

TEST(SyntheticTrajectory, LoadsUcyPedestrianIntoTheRoom) {
  if (!testing::shared_dir_present()) GTEST_SKIP() << "no " << RAPPORT_SHARED_DIR;
  TrajectorySpec spec;
  spec.file = std::string(RAPPORT_SHARED_DIR) + "/data/trajectories/ucy_students03/obsmat.txt";
  spec.pedestrian = 2;
  spec.origin_x = 0.5;
  spec.origin_z = 3.0;
  spec.scale = 0.5;
  auto path = load_trajectory(spec);
  ASSERT_TRUE(path.is_ok()) << path.message();
  ASSERT_GE(path->size(), 2u);
  EXPECT_DOUBLE_EQ(path->front().t, 0.0);
  // Annotated every 10 video frames at 25 fps: 0.4 s apart.
  EXPECT_NEAR(path.value()[1].t - path.value()[0].t, 0.4, 1e-9);
  double mx = 0, mz = 0;
  for (const auto& k : path.value()) {
    mx += k.v.x;
    mz += k.v.y;
  }
  EXPECT_NEAR(mx / static_cast<double>(path->size()), 0.5, 1e-9);  // the mean goes to origin
  EXPECT_NEAR(mz / static_cast<double>(path->size()), 3.0, 1e-9);
  spec.pedestrian = 999999;
  EXPECT_FALSE(load_trajectory(spec).is_ok());
}

TEST(SyntheticTrajectory, UcyScenarioMovesPeople) {
  if (!testing::shared_dir_present()) GTEST_SKIP() << "no " << RAPPORT_SHARED_DIR;
  auto sc = load_scenario(std::string(RAPPORT_SCENARIO_DIR) + "/ucy_students.toml");
  ASSERT_TRUE(sc.is_ok()) << sc.message();
  ASSERT_GE(sc->people.size(), 2u);
  for (const auto& p : sc->people) {
    ASSERT_TRUE(p.trajectory.has_value());
    ASSERT_GE(p.path.size(), 10u);
    for (const auto& k : p.path) {
      EXPECT_GT(k.v.y, 0.5);  // in front of the robot, inside the room
      EXPECT_LT(k.v.y, sc->room.depth_m);
      EXPECT_LT(std::abs(k.v.x), sc->room.width_m / 2);
    }
  }
}

}  // namespace
}  // namespace rapport::drivers::synthetic
