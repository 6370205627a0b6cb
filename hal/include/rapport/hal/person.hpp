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

// A cue that has not run on the person yet (e.g. no face to compare).
inline constexpr std::int8_t kNotAnalysed = -1;

// An arm's state as the arms cue sees it (thesis Sec. 4.2.1): the state with
// the largest degree, and the degrees (0 down has no degree of its own: it
// is the absence of the others).
enum class ArmPose : std::uint8_t { Down, Raised, Extended, Moving };
struct ArmReport {
  ArmPose state = ArmPose::Down;
  float raised = 0.f, extended = 0.f, moving = 0.f;  // [0, 1]
};

// HeadMotion.fcl's labels (Sec. 4.2.2, Fig. 4.6).
enum class HeadGesture : std::int8_t { Shaking, Still, Nodding };

// The engagement level of REP-155 / ROS4HRI (hri_msgs/EngagementLevel's
// values), derived from the interest with hysteresis.
enum class Engagement : std::uint8_t { Unknown, Disengaged, Engaging, Engaged, Disengaging };

// The protocol's names: "down", "raised", ...; "shaking", "still",
// "nodding"; "UNKNOWN", "DISENGAGED", ... as ROS4HRI spells them.
const char* to_string(ArmPose a) noexcept;
const char* to_string(HeadGesture g) noexcept;
const char* to_string(Engagement e) noexcept;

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
  // Arms (Sec. 4.2.1, 5.1.1), [0] the person's own left arm, [1] the right.
  ArmReport arms[2] = {};
  // RAfuzzy = max(RAP, RAM), smoothed (Sec. 4.2.1): chapter 4's attention
  // demand, 0 while gestures are gated; and chapter 5's AI (Eq. 5.4), the
  // same arms never gated, which the human response reads. [0, 1].
  float attention_demand = 0.f;
  float arms_information = 0.f;
  // Head nod/shake (Sec. 4.2.2): HM(t) of Eq. 4.5 (0 shaking .. 1 nodding)
  // and the HeadMotion label with the largest degree.
  std::int8_t head_motion = kNotAnalysed;  // HeadGesture, or kNotAnalysed
  float head_motion_degree = 0.f;          // that label's membership, [0, 1]
  float head_motion_hm = 0.f;              // HM(t)
  // [cues] gate_on_interest and interest below High: the thesis (Sec. 4.3)
  // does not analyse arms and head motion then. The cues are still reported;
  // attention_demand is 0.
  bool gestures_gated = false;
  // Scores (Sec. 4.1, chapter 5).
  float attention = 0.f;  // HP, the smoothed head-pose class (Eq. 4.2), [0, 1]
  float interest = 0.f;   // [0, 1]
  // Beyond the thesis: the engagement level and the windowed mean of the
  // +-1 votes it moves on, [-1, 1] (perception/engagement).
  Engagement engagement = Engagement::Unknown;
  float engagement_value = 0.f;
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
