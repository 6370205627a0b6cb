// A tracked person as rapport publishes it: to the status socket, the robot
// link and the logs. One type for all of them, fixed-size and trivially
// copyable, so it crosses the pipeline's lock-free queues by value.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <type_traits>

namespace rapport::hal {

// The most people rapport follows and publishes at once (the thesis' four):
// the tracker's slots, the pipeline's tracker stages and the reports.
inline constexpr int kMaxPeople = 4;

struct Person {
  std::int32_t id = 0;
  float head_px[2] = {0.f, 0.f};             // head-ellipse centre, reference image
  std::int32_t face_rect[4] = {0, 0, 0, 0};  // x, y, w, h
  float position_m[3] = {0.f, 0.f, 0.f};     // head centre, camera frame: x right, y down, z forward
  float distance_m = 0.f;
  float angle_deg = 0.f;          // bearing in the floor plane, + to the right
  float confidence = 0.f;         // the tracker's weight of its estimate, [0, 1]
  float occluded_fraction = 0.f;  // of the projection, hidden by nearer people
  std::uint32_t age_frames = 0;
  // Face cues (thesis Sec. 4.1.1 and 5.1.1). head_pose: -1 not seen, else
  // 0 A (frontal), 1 B (slightly turned), 2 C (turned away).
  std::int8_t head_pose = -1;
  float head_pose_prob[3] = {0.f, 0.f, 0.f};  // A, B, C
  float yaw_deg = 0.f;                        // + the person's left (camera's right)
  float pitch_deg = 0.f;                      // + up
  float smile = 0.f;                          // P(smiling), [0, 1]
  float average_frontal_face = 0.f;           // Eq. 5.2: a frontal face found, over 10 frames
  float average_smile = 0.f;                  // Eq. 5.6: a smile seen, over 10 frames
  // Arms (Sec. 4.2.1, 5.1.1): AI, max(RAP, RAM) smoothed (Eq. 5.4), [0, 1].
  float arms_information = 0.f;
  // Scores (Sec. 4.1, chapter 5).
  float attention = 0.f;       // HP, the smoothed head-pose class (Eq. 4.2), [0, 1]
  float interest = 0.f;        // [0, 1]
  float human_response = 0.f;  // HR, [0, 1]
};

// One frame's people, nearest first.
struct People {
  std::int32_t count = 0;
  std::array<Person, kMaxPeople> person{};

  std::span<const Person> view() const noexcept {
    const int n = count < 0 ? 0 : (count > kMaxPeople ? kMaxPeople : count);
    return {person.data(), static_cast<std::size_t>(n)};
  }
};

static_assert(std::is_trivially_copyable_v<People>);

}  // namespace rapport::hal
