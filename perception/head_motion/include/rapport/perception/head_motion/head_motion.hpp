// The head nod/shake cue (thesis Sec. 4.2.2):
//   the face crop's Sobel gradient, resampled to a fixed grid;
//   Eq. 4.3: the sum of absolute differences between it and the previous
//     frame's, shifted by 1..kMaxShift px up, down, left and right;
//   Eq. 4.4: the smallest gives HMcurr = 1 (U/D), 0.5 (S: no shift better
//     than none, or no clear winner), 0 (L/R);
//   Eq. 4.5: HM = alpha HM + (1 - alpha) HMcurr, the first value as it is;
//   HeadMotion.fcl: the degrees of Shaking, Still and Nodding; published is
//     the label with the largest degree.
//
// What would defeat the thesis' comparison, and what the cue does about it:
//   walking: the face translates, which Eq. 4.3 cannot tell from a turn.
//     The crop is anchored on the head's silhouette (silhouette_anchor()):
//     the crown of the person's foreground at their depth, and the centre of
//     the head's rows. A turning head keeps its outline, a walking one takes
//     it along, so only the face's motion within the head remains;
//   the tracker's head and the detector's face follow the face's features,
//     so a crop anchored on them nods with the face and hides the gesture,
//     and a new track's lags a walking head: they only say where to look
//     for the silhouette. Without a silhouette nothing is compared;
//   approaching or leaving: the crop is resampled to a fixed size from the
//     track's depth (smoothed), so the face keeps its size in the grid;
//   a track that loses its face (too small, off the image) compares nothing,
//     and the next crop is not compared across the gap;
//   what still moves the face within the silhouette without a gesture, each
//     a rule on the winning direction before Eq. 4.4 (else it is S): the
//     anchor's jitter (a one-pixel move not repeated), a walking head's lag
//     behind its silhouette (no gestures until the head has stood for
//     kSteadyFrames, as the thesis analyses people standing still), a head
//     turning away or looking down (a move counts only once the opposite
//     move was seen within kReversalFrames);
//   HM hovering at a label's border: the label is held by a margin.
#pragma once

#include <array>
#include <optional>
#include <string_view>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "rapport/perception/cues/cue.hpp"
#include "rapport/perception/fuzzy/engine.hpp"

namespace rapport::perception::head_motion {

inline constexpr std::string_view kRuleBase = "HeadMotion";

// The fixed grid of the face (brow to chin, 0.17 x 0.21 m: 16 x 20 keeps its
// aspect), and the thesis' largest shift, in grid pixels. Measured: at 32 x 40
// the gradient's fine detail changes more from one frame of a nod to the
// next (the face turns up to 10 degrees a frame) than a shift explains, and
// the shifted SADs barely beat the unshifted one; at 16 x 20 a nod or shake
// moves the face 1-2 grid pixels a frame at any distance.
inline constexpr int kCropW = 16, kCropH = 20, kMaxShift = 5;
// The part of the face compared: its centre, eyes to mouth. A turning head
// moves its face's centre most and foreshortens its sides, which no shift
// matches (measured: with the whole face rectangle, the best horizontal
// shift of a synthetic shake barely beat the unshifted SAD).
inline constexpr float kCentreWidth = 0.6f, kCentreHeight = 0.6f;
// The gradient image keeps kMaxShift of context on every side, so that every
// shift compares the whole face: the overlap is the same for all shifts.
inline constexpr int kGradW = kCropW + 2 * kMaxShift, kGradH = kCropH + 2 * kMaxShift;
using GradientImage = std::array<float, static_cast<std::size_t>(kGradW* kGradH)>;

// Faces narrower than this in the image are not compared (beyond ~2.8 m at
// 320x240): the cascade's smallest face. Measured: people walking at 3.2 m
// (20 px faces) gave a false gesture on a third of their tracks' first
// comparisons.
inline constexpr float kMinFacePx = 24.f;

// A head that moved more than this between two frames (in face widths, or
// in size) walks; gestures are looked for once it has stood for
// kSteadyFrames. 0.05 face widths a frame is 0.13 m/s at 15 fps; a nod
// moves the silhouette's anchor by under 0.03 (measured at 0.9 m).
inline constexpr float kWalkingFaceWidths = 0.05f, kWalkingScale = 0.015f;
inline constexpr int kSteadyFrames = 3;

// Frames without a crop (no silhouette, face too small or off the image)
// after which each frame counts as S, so a gesture is not published stale.
inline constexpr int kMaxMissedFrames = 5;

// A move counts when the opposite move was seen at most this many
// comparisons before: a nod (1.6 Hz) or shake (1.3 Hz) turns back within 5-6
// frames at 15 fps; a head turning away does not.
inline constexpr int kReversalFrames = 10;

// A published label gives way to another only when that one's degree is
// this much larger (beyond the thesis, which publishes the largest degree):
// HM hovering at 0.75 would otherwise flicker between Still and Nodding,
// and each flicker is a new gesture to the robot.
inline constexpr double kLabelHysteresis = 0.1;

// Samples the grey image over `face` (its rectangle, sub-pixel) onto the grid
// with its margin, each grid pixel the mean of up to 4 x 4 bilinear samples
// over its footprint (no aliasing when the face is several times the grid),
// and writes the Sobel gradient magnitude (|gx| + |gy|).
// False if less than 70% of the rectangle lies in the image.
bool gradient_crop(const cv::Mat& gray, const cv::Rect2f& face, GradientImage& out) noexcept;

enum class Direction : std::uint8_t { Still, Up, Down, Left, Right };

struct Comparison {
  Direction direction = Direction::Still;
  int shift = 0;             // grid pixels of the winner, 0 for Still
  float sad_still = 0;       // Eq. 4.3 unshifted, per pixel
  float sad_vertical = 0;    // the best vertical shift's
  float sad_horizontal = 0;  // the best horizontal shift's
};

// A shift wins when its SAD is at least this fraction below the unshifted
// one's and below the best of the other axis (else S).
inline constexpr float kClearWin = 0.10f;

// Eq. 4.3 over the inner kCropW x kCropH, `prev` shifted; per pixel and
// relative to the current gradient's mean, so lighting does not matter.
Comparison compare(const GradientImage& prev, const GradientImage& cur) noexcept;

// Eq. 4.4.
double hm_curr(Direction d) noexcept;

// The head centre from the person's silhouette near `guess` (the tracker's
// head): the crown (the first row, sub-pixel, where the person's pixels
// span half a head width) half a head height above it, and the mean column
// of the person's pixels in the head's rows. A person's pixel is foreground,
// at the face's depth (or unmatched) and not another person's in the
// occlusion map (label 0 or `self`). Empty when the silhouette is not a head;
// y is NaN when the head reaches above the image (no crown to see).
std::optional<cv::Point2f> silhouette_anchor(const cues::CueFrame& frame, cv::Point2f guess, float face_depth_m,
                                             std::uint8_t self, const BodyModel& body,
                                             const hal::StereoCalibration& calib) noexcept;

class HeadMotionCue final : public cues::Cue {
 public:
  Status init(const cues::CueSetup& setup) override;
  void start(int slot) noexcept override;
  void process(const cues::CueFrame& frame, const cues::CuePerson& person) noexcept override;
  void report(int slot, hal::Person& out) const noexcept override;

  // The face rectangle below the head centre `head` (for tests and tools).
  cv::Rect2f crop_rect(cv::Point2f head, float face_px) const noexcept;

 private:
  struct State {
    std::array<GradientImage, 2> grad{};  // the previous and the current crop
    int current = 0;                      // index of the last crop in grad
    bool have_prev = false;               // grad[current] is last frame's
    bool analysed = false;                // HM has a value
    double hm = 0;
    float face_px = 0;               // smoothed face width in the image
    std::array<double, 3> degree{};  // Shaking, Still, Nodding
    hal::HeadGesture label = hal::HeadGesture::Still;
    Direction last_direction = Direction::Still;  // the last comparison's winner
    cv::Point2f prev_anchor{};                    // the last crop's head centre
    float prev_face_px = 0;
    int steady_frames = 0;       // comparisons since the head last moved in the image
    int missed = 0;              // frames in a row without a crop
    std::array<int, 5> since{};  // comparisons since each Direction was last seen
  };
  // Eq. 4.5 with this frame's HMcurr, HeadMotion.fcl, the published label.
  void update(State& s, double hm_curr) noexcept;
  cues::CueSetup setup_;
  std::optional<fuzzy::Engine> engine_;
  fuzzy::Workspace ws_;
  int input_ = 0;
  std::array<int, 3> output_{};  // ShakingDegree, StillDegree, NoddingDegree
  std::array<State, hal::kMaxPeople> state_{};
};

}  // namespace rapport::perception::head_motion
