// A synthetic-world scenario: camera, room, distractors and scripted people.
// Parsed from TOML (format in drivers/camera/synthetic/SCENARIO.md). World frame used
// by scenarios: x right, y up (height above the floor), z forward, origin on
// the floor below the reference (right) camera.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "rapport/hal/calibration.hpp"
#include "rapport/hal/status.hpp"
#include "rapport/hal/stereo_frame.hpp"

namespace rapport::drivers::synthetic {

// One keyframe of a schedule. Numeric schedules interpolate linearly; enum and
// bool schedules hold each value until the next key (step). Before the first
// key the first value holds, after the last the last.
template <typename T>
struct Key {
  double t = 0.0;  // seconds of scenario time
  T v{};
};

struct CameraSpec {
  int width = 320, height = 240;
  double focal_px = 0.0;  // 0: 400 * width / 320
  double baseline_m = 0.12;
  double height_m = 1.2;     // above the floor, looking level along +z at heading 0
  double noise_sigma = 2.0;  // grey levels, per channel
  // Heading over time, degrees in [-90, 90]: + turns the rig to its right
  // (towards world +x) about the vertical through the reference camera.
  // Empty: 0 (looking along +z).
  std::vector<Key<double>> pan_deg;
  double focal() const noexcept { return focal_px > 0 ? focal_px : 400.0 * width / 320.0; }
  hal::StereoCalibration calibration() const;
};

struct RoomSpec {
  double width_m = 6.0, depth_m = 7.0, height_m = 2.7;  // walls at x = +-width/2, z = depth
  cv::Vec3f wall_bgr{170, 190, 205}, floor_bgr{90, 110, 130}, ceiling_bgr{215, 215, 215};
  double texture_contrast = 0.6;  // amplitude of the stereo-matchable pattern
};

struct BoxSpec {  // axis-aligned furniture box standing on the floor
  double x = 0, z = 3, width = 1, height = 0.8, depth = 0.5, bottom = 0;
  cv::Vec3f bgr{60, 90, 130};
};

enum class Wall : std::uint8_t { Back, Left, Right };
enum class PosterKind : std::uint8_t { Skin, Face, Pattern };
enum class FaceSource : std::uint8_t { Procedural, Genki };

struct PosterSpec {  // flat, zero-thickness rectangle on a wall
  Wall wall = Wall::Back;
  double u = 0;    // centre along the wall: x for the back wall, z for side walls
  double y = 1.5;  // centre height
  double width = 0.6, height = 0.8;
  PosterKind kind = PosterKind::Pattern;
  int skin_tone = 1;  // Skin and Face posters
  bool smile = false;
  // Face posters: where the printed face comes from; unset follows [faces]
  // (so with GENKI people the posters are real-face distractors too).
  std::optional<FaceSource> face_source;
  cv::Vec3f bgr{40, 160, 220};
};

// A chessboard held up in the room (camera calibration): `cols` x `rows`
// squares of `square_m`, the top-left one black, in a white margin of one
// square. Its pose holds from key to key (a board held still at each).
struct BoardPose {
  cv::Vec3d centre{0, 1.2, 1.5};  // world frame: x right, y up, z forward
  // Degrees: yaw about the vertical (+ turns its face to the camera's
  // right), pitch about its horizontal axis (+ tilts its top away), roll
  // about its normal.
  double yaw = 0, pitch = 0, roll = 0;
};
struct BoardSpec {
  int cols = 10, rows = 7;
  double square_m = 0.05;
  std::vector<Key<BoardPose>> pose;  // at least one key
};

struct LightingSpec {
  double ambient = 0.6, diffuse = 0.5;
  std::vector<Key<double>> gain;  // global image gain over time; empty: 1
};

struct FacesSpec {
  FaceSource source = FaceSource::Procedural;
  std::string dir;  // genki4k root (images/ + labels.csv), resolved
};

struct TrajectorySpec {  // a pedestrian from an ETH/UCY obsmat.txt file
  std::string file;      // resolved path
  int pedestrian = 0;
  double origin_x = 0, origin_z = 2.5;  // where the track's mean point goes
  double scale = 1.0, rotate_deg = 0.0, time_offset_s = 0.0;
  double frame_rate = 25.0;  // video frames per second of the `frame` column
};

struct PersonSpec {
  int id = 1;
  double head_height_m = 1.62;  // head centre above the floor
  int skin_tone = 1;            // 0 (light) .. 5 (dark)
  cv::Vec3f hair_bgr{30, 40, 55}, shirt_bgr{150, 70, 40}, trousers_bgr{60, 50, 45};
  std::vector<Key<cv::Point2d>> path;        // (x, z) floor position, linear
  std::optional<TrajectorySpec> trajectory;  // when set, `path` was loaded from it
  std::vector<Key<double>> yaw_deg, pitch_deg;
  std::vector<Key<hal::HeadMotion>> motion;
  std::vector<Key<bool>> smile;
  std::vector<Key<hal::ArmState>> left_arm, right_arm;  // the person's own left / right
};

// An activity for evaluation ([[activity]]): rapport-eval sums each person's
// human response over it into GHR, as ?ACTIVITY does in the daemon.
struct ActivitySpec {
  std::string name;
  double start_s = 0, stop_s = 0;  // scenario time, stop > start
};

struct Scenario {
  std::string name = "unnamed";
  std::string source;  // file it came from ("<default>" when compiled in)
  double fps = 15.0;
  double duration_s = 60.0;  // frames = round(duration * fps) unless `frames` given
  int frames = 0;
  bool loop = true;  // wrap scenario time; the source never ends
  std::uint64_t seed = 1;
  CameraSpec camera;
  RoomSpec room;
  LightingSpec lighting;
  FacesSpec faces;
  std::vector<BoxSpec> furniture;
  std::vector<PosterSpec> posters;
  std::vector<BoardSpec> boards;
  std::vector<PersonSpec> people;
  std::vector<ActivitySpec> activities;

  int frame_count() const noexcept;
  // Scenario time of frame `index` (wrapped when looping).
  double time_of(std::uint64_t index) const noexcept;
};

// Parse errors name the file, the key and the reason ("f.toml: person[0].left_arm[1]: ...").
Result<Scenario> load_scenario(const std::string& path);
// base_dir resolves relative paths (trajectory files, face directories).
Result<Scenario> parse_scenario(std::string_view toml_text, const std::string& source_name,
                                const std::string& base_dir);
std::string_view default_scenario_toml() noexcept;
Result<Scenario> default_scenario();

// Loads one pedestrian of an obsmat.txt (columns: frame, id, x, z, y, vx, vz, vy;
// the ground plane is (x, y)) mapped into the room as a (t, x, z) path.
Result<std::vector<Key<cv::Point2d>>> load_trajectory(const TrajectorySpec& spec);

// Schedule evaluation (binary search; no allocation).
double sample(const std::vector<Key<double>>& keys, double t, double fallback) noexcept;
// The slope of sample(keys, t) per second: that of the segment holding t
// (a key time starts its segment), 0 before the first key and from the last on.
double sample_rate(const std::vector<Key<double>>& keys, double t) noexcept;
cv::Point2d sample(const std::vector<Key<cv::Point2d>>& keys, double t, cv::Point2d fallback) noexcept;
template <typename T>
T sample_step(const std::vector<Key<T>>& keys, double t, T fallback) noexcept {
  if (keys.empty()) return fallback;
  std::size_t lo = 0, hi = keys.size();
  while (hi - lo > 1) {  // last key with keys[i].t <= t
    const std::size_t mid = (lo + hi) / 2;
    if (keys[mid].t <= t) lo = mid;
    else hi = mid;
  }
  return keys[lo].v;
}

}  // namespace rapport::drivers::synthetic
