// Ray-cast stereo renderer of a scenario (private to rapport_synthetic).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "mip.hpp"
#include "rapport/drivers/camera/synthetic/scenario.hpp"
#include "rapport/hal/stereo_frame.hpp"

namespace rapport::drivers::synthetic {

// Where one person is at one instant (world frame: x right, y up, z forward).
struct PersonPose {
  cv::Vec3f head{}, torso{};
  float yaw_deg = 0, pitch_deg = 0;  // instantaneous, nod/shake included
  bool smile = false;
  hal::ArmState left = hal::ArmState::Down, right = hal::ArmState::Down;
  hal::HeadMotion motion = hal::HeadMotion::None;
};
PersonPose evaluate_pose(const PersonSpec& p, double t) noexcept;

// What a pixel's nearest hit is (id buffer): a room face, a box from
// kBoxBase on, a board from kBoardBase on, an ellipsoid from kEllBase on.
inline constexpr std::uint16_t kBoxBase = 16, kBoardBase = 128, kEllBase = 256;
enum RoomFace : std::uint16_t { kFloor = 0, kCeiling, kBack, kLeftWall, kRightWall };

// Body measurements (metres) from the thesis' person model: a 20x30 cm head
// over a 40x60 cm torso, centres 45 cm apart.
inline constexpr float kHeadR[3] = {0.10f, 0.15f, 0.11f};
inline constexpr float kTorsoR[3] = {0.20f, 0.30f, 0.13f};
inline constexpr float kHeadToTorso = 0.45f;

class Renderer {
 public:
  static Result<std::unique_ptr<Renderer>> create(const Scenario& sc, std::uint64_t seed);
  // Renders scenario time t; `index` keys the sensor noise. `out` must be
  // allocated for the calibration's size (with truth). Allocation-free.
  void render(double t, std::uint64_t index, hal::StereoFrame& out) noexcept;

  enum class Part : std::uint8_t { Head, Torso, ArmL, ArmR, LegL, LegR };
  struct Ellipsoid {
    cv::Vec3f c{}, r{};
    cv::Matx33f R{};  // local -> world (columns are the local axes)
    cv::Matx33f M{};  // world -> unit sphere: diag(1/r) R^T
    int person = 0;
    Part part = Part::Head;
  };
  struct Box {
    cv::Vec3f lo{}, hi{};
    cv::Vec3f bgr{};
  };
  // A chessboard as placed at the frame's time: centre, in-plane axes (ex
  // along its rows, ey up its columns) and the normal towards the viewer.
  struct Board {
    cv::Vec3f c{}, ex{}, ey{}, n{};
    float half_w = 0, half_h = 0;  // margin included
    float square = 0;
    int cols = 0, rows = 0;
  };

 private:
  Renderer() = default;
  void build_scene(double t) noexcept;
  // The rig's heading for this frame: R and the rays' world x and z per
  // column (rig.cpp). At 0 the rays stay exactly (a, b, 1), so a level
  // camera renders bit for bit as before pan existed.
  void set_pan(double deg) noexcept;
  // World offset -> the camera's axes (x right, y up, z forward): R^T w.
  cv::Vec3f to_camera(const cv::Vec3f& w) const noexcept {
    if (!panned_) return w;
    return {pan_c_ * w[0] - pan_s_ * w[2], w[1], pan_s_ * w[0] + pan_c_ * w[2]};
  }
  void render_view(const cv::Vec3f& origin, cv::Mat& bgr, bool reference, float gain, std::uint64_t noise_key) noexcept;
  // Boards nearer than what zbuf_ holds go into zbuf_ and idbuf_ (boards.cpp).
  void trace_boards(const cv::Vec3f& origin) noexcept;
  // The pixels a world box can cover seen from `o` (rig.cpp).
  cv::Rect project_bounds(const cv::Vec3f& lo, const cv::Vec3f& hi, const cv::Vec3f& o) const noexcept;
  // Albedo of a room point; px_m is the pixel's size at its depth (Z / fx)
  // and a the ray's component along the wall's normal (world x for a side
  // wall, z for the back wall; the ray has unit camera z): a wall seen
  // obliquely stretches the footprint by 1 / |a|.
  cv::Vec3f shade_room(int face, const cv::Vec3f& p, float px_m, float a) const noexcept;
  // Albedo at unit-sphere point `local` hit along dp = M * ray (unnormalised,
  // unit z in the camera frame); px_m as above. May bend `n` (the face's shading).
  cv::Vec3f shade_ellipsoid(const Ellipsoid& e, const cv::Vec3f& local, const cv::Vec3f& dp, float px_m,
                            cv::Vec3f& n) const noexcept;
  float detail(float x_m, float y_m, float texel_m, int salt) const noexcept;
  // The board's albedo at in-plane point (s, q) metres from its centre,
  // averaged over a pixel footprint of fp metres (a box filter across the
  // square edges, so corners are placed to a fraction of a pixel).
  static float board_albedo(const Board& b, float s, float q, float fp) noexcept;

  const Scenario* sc_ = nullptr;
  int w_ = 0, h_ = 0;
  float fx_ = 0, fy_ = 0, cx_ = 0, cy_ = 0, cam_h_ = 0, baseline_ = 0;
  std::vector<float> ray_a_, ray_b_;        // ray direction (a[u], b[v], 1), camera frame (y up)
  std::vector<float> ray_x_, ray_z_;        // this frame's world ray R (a, b, 1) is (x[u], b[v], z[u])
  bool panned_ = false;                     // R is not the identity
  float pan_c_ = 1, pan_s_ = 0;             // cos, sin of the heading
  cv::Matx33f pan_R_ = cv::Matx33f::eye();  // camera -> world, about the vertical
  cv::Mat zbuf_, idbuf_, maskbuf_;          // CV_32F, CV_16U, CV_8U scratch (one view at a time)
  std::array<cv::Vec3f, 64> op_{};          // per ellipsoid: view origin in unit-sphere coords
  cv::Mat tile_;                            // CV_8U detail tile
  std::vector<float> noise_;                // Gaussian sensor noise table, power-of-two size
  std::vector<MipTexture> faces_;           // per person: [2i] neutral, [2i+1] smiling
  std::vector<MipTexture> poster_faces_;    // per poster (empty unless a face poster)
  cv::Vec3f light_{};
  std::uint64_t noise_seed_ = 0;

  static constexpr int kMaxEllipsoids = hal::kMaxTruthPeople * 6;
  std::array<Ellipsoid, kMaxEllipsoids> ell_{};
  int n_ell_ = 0;
  std::array<PersonPose, hal::kMaxTruthPeople> poses_{};
  std::array<int, hal::kMaxTruthPeople> head_index_{};
  std::array<cv::Rect, hal::kMaxTruthPeople> body_rect_{};
  std::vector<Box> boxes_;
  std::vector<Board> boards_;  // one per scenario board, placed by build_scene()
};

}  // namespace rapport::drivers::synthetic
