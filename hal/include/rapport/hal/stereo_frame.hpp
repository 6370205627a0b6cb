// The unit of data that flows from a camera thread to the pipeline.
#pragma once

#include <array>
#include <cstdint>

#include <opencv2/core.hpp>

namespace rapport::hal {

// Both clocks: monotonic for latency and deadlines, wall for logs and recordings.
struct Timestamp {
  std::int64_t mono_ns = 0;
  std::int64_t wall_ns = 0;
};

Timestamp now() noexcept;
// A frame a driver or the kernel stamped on CLOCK_REALTIME when it arrived
// (Aravis, libdc1394): the wall stamp kept, the monotonic one back-dated by
// the frame's age. An age outside [0, 1 s) (the wall clock stepped) gives now().
Timestamp arrived_at_wall(std::int64_t wall_ns) noexcept;

inline constexpr int kMaxTruthPeople = 6;

enum class ArmState : std::uint8_t { Down, Raised, Extended, Waving };
enum class HeadMotion : std::uint8_t { None, Nod, Shake };

const char* to_string(ArmState s) noexcept;
const char* to_string(HeadMotion m) noexcept;

// What the synthetic world knows about one person in one frame. Pixel values
// are in the reference (right) image. Camera frame: x right, y down, z forward
// (OpenCV convention); the robot heading is +z.
struct PersonTruth {
  int id = 0;
  bool in_view = false;    // head centre projects inside the image
  cv::Point2f head_px{};   // head-centre pixel
  cv::Rect face_rect{};    // projected face rectangle
  cv::Vec3f head_m{};      // 3D head centre, metres
  float distance_m = 0.f;  // |head_m|
  float yaw_deg = 0.f;     // + turns to the person's left (camera's right)
  float pitch_deg = 0.f;   // + looks up
  bool smile = false;
  ArmState left_arm = ArmState::Down;
  ArmState right_arm = ArmState::Down;
  HeadMotion motion = HeadMotion::None;
  float visible_fraction = 0.f;  // visible / projected pixels of head+torso
};

// Ground truth attached to synthetic and replayed frames; `valid` is false for
// real cameras. Fixed size so frames stay allocation-free after start.
struct FrameTruth {
  bool valid = false;
  int count = 0;
  std::array<PersonTruth, kMaxTruthPeople> people{};
  cv::Mat depth_m;                  // CV_32FC1 in the reference image; NaN where nothing was hit
  float camera_pan_deg = 0.f;       // rig heading at the frame's time, + = turned right (towards world +x)
  float camera_pan_rate_dps = 0.f;  // heading's rate of change then, degrees/s (0 when not turning)
};

// One stereo pair. The buffers are allocated once (allocate()) and then only
// written in place; cv::Mat::create with the same size and type is a no-op.
struct StereoFrame {
  cv::Mat left;   // CV_8UC3 BGR
  cv::Mat right;  // CV_8UC3 BGR, the reference image
  std::uint64_t sequence = 0;
  Timestamp capture{};
  std::uint32_t source_id = 0;
  FrameTruth truth{};

  void allocate(cv::Size size, bool with_truth);
  bool allocated_for(cv::Size size) const noexcept;
  // Copies content into this frame's existing buffers (no allocation when the
  // sizes match, which allocate() guarantees).
  void copy_from(const StereoFrame& other);
};

}  // namespace rapport::hal
