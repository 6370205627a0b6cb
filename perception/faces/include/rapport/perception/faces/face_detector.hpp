// Viola-Jones face detection (thesis 3.2.1) for the per-frame path: OpenCV's
// Haar cascades, evaluated by our own allocation-free evaluator, with the
// search gated by the distance image -- a window w px wide at depth Z spans
// w*Z/f metres, and only windows whose span is plausible for a face are
// evaluated. With the gates off it returns what cv::CascadeClassifier::
// detectMultiScale does (same pyramid, arithmetic and grouping).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>

#include <opencv2/core.hpp>

#include "rapport/hal/status.hpp"

namespace rapport::perception {

struct FaceDetectorConfig {
  std::string cascade_path = "/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml";
  // Pyramid step (>1): OpenCV's usual 1.1, the step the parity tests and
  // bench_faces give detectMultiScale. A coarser step searches fewer windows
  // but lets more faces fall between levels (rapport-eval detect on
  // tests/scenarios/detect_*.toml scores the trade).
  float scale_factor = 1.1f;
  int min_neighbours = 3;       // grouping, as in detectMultiScale: a face needs MORE than this many raw hits
  float min_distance_m = 0.5f;  // working range; with face_width_m and f it bounds face sizes in px
  float max_distance_m = 5.0f;
  // Metric width of a detection window on a face: the mean width of
  // frontalface_default's rects on synthetic GENKI faces at 0.8-2 m, which
  // tests/faces FaceWidth.MeasuredOnSyntheticFaces measures and holds this
  // default to -- wider than the 0.17 m brow-to-chin face (BodyModel::
  // face_width_m), since the cascade's box takes in the cheeks and forehead.
  float face_width_m = 0.196f;
  // Depth gate: accept when |w*Z/f - face_width_m| <= tol*face_width_m. 0.25 keeps every
  // face that 0.4 found in the detection scenarios, with fewer windows
  // (rapport-eval detect); FaceWidth.MeasuredOnSyntheticFaces checks that it
  // covers three standard deviations of the measured width.
  float width_tolerance = 0.25f;
  bool depth_gate = true;             // needs a depth image; windows whose centre depth is unknown: see below
  bool search_unknown_depth = false;  // evaluate windows whose depth is unknown (slower)
  bool upscale_small_faces =
      true;  // faces smaller than the cascade window (far people) are searched in a 2x upscaled image, only where depth says a far face could be
  int max_candidates = 16;
  // Height gate (with depth): a face centre lies between these heights above
  // the floor -- sitting to tall standing -- for a level camera mounted
  // camera_height_m high. 0 = height unknown, no gate. It spares the torsos
  // and legs, which the depth gate alone lets through (they are at the
  // face's depth).
  float camera_height_m = 0.f;
  float face_height_min_m = 1.2f;
  float face_height_max_m = 2.0f;

  // Bounded work per frame: at most this many windows are evaluated (0 = no
  // bound). When a frame runs out, the next one starts at the pyramid level
  // where it stopped, so every level is still searched within a few frames.
  int max_windows = 0;
  // With a budget smaller than a pyramid level, the level it ran out in is
  // resumed in the next frame at the row where it stopped (less a few rows
  // of overlap), so every window is searched within a cycle. Off, the next
  // frame starts past a level that alone used the budget up: its lower rows
  // wait for a frame with fewer windows elsewhere. The daemon's main search
  // (12000) is off, which rapport-eval track and detect measured better; the
  // search for people the background learnt (3000) is on.
  bool resume_rows = false;

  // Window step in pyramid-level pixels. 0 = OpenCV's rule (2 px at levels
  // scaled by < 2, 1 px above), which is also what parity needs.
  int step_px = 0;
  // Raw (pre-grouping) detections kept per frame; more are counted and dropped.
  int max_raw_detections = 2048;

  Status validate() const;
};

struct FaceCandidate {
  cv::Rect rect;        // in input-image pixels
  int neighbours = 0;   // raw detections grouped into it
  float depth_m = NAN;  // depth at the rect centre (NaN: no depth image or unknown there)
};

// Of the last detect() call.
struct FaceDetectorStats {
  std::int64_t windows_evaluated = 0;  // windows the cascade ran on
  int scales = 0;                      // pyramid levels searched
  std::int64_t windows_gated = 0;      // windows skipped by the depth / foreground gates
  int raw_detections = 0;              // before grouping
  int dropped_detections = 0;          // beyond max_raw_detections
  bool input_ok = true;                // false: wrong size or type, nothing searched
  bool budget_exhausted = false;       // max_windows reached: some levels wait for the next frame
};

class FaceDetector {
 public:
  FaceDetector();
  ~FaceDetector();
  FaceDetector(FaceDetector&&) noexcept;
  FaceDetector& operator=(FaceDetector&&) noexcept;
  FaceDetector(const FaceDetector&) = delete;
  FaceDetector& operator=(const FaceDetector&) = delete;

  // Loads the cascade, preallocates every buffer for images of `image_size`.
  // principal_y_px: the optical centre's row, for the height gate (NaN: the
  // image centre).
  Status init(const FaceDetectorConfig& config, cv::Size image_size, double focal_px,
              double principal_y_px = std::numeric_limits<double>::quiet_NaN());
  // gray: CV_8UC1 reference image of image_size. depth: CV_32F metres (NaN unknown) or empty = no depth gate.
  // foreground: CV_8UC1 (non-zero = foreground) or empty = no foreground gate (window centre must be foreground when given).
  // No heap allocation after the first call. Returns candidates sorted by size (largest first), at most max_candidates.
  // Wrong sizes or types (or no successful init) give an empty result and stats().input_ok == false.
  std::span<const FaceCandidate> detect(const cv::Mat& gray, const cv::Mat& depth, const cv::Mat& foreground);
  const FaceDetectorStats& stats() const noexcept;

  // Switches the upscaled far-face search off and on between frames without
  // re-init. Only meaningful when init() had upscale_small_faces; no
  // allocation. The daemon leaves it on and bounds the search by max_windows.
  void set_far_search(bool enabled) noexcept;
  // The window budget (max_windows) from the next detect() on; no
  // allocation. Negative values are ignored.
  void set_max_windows(int windows) noexcept;

  bool ready() const noexcept;
  const FaceDetectorConfig& config() const noexcept;
  cv::Size window_size() const noexcept;  // the cascade's training window
  int levels() const noexcept;            // pyramid levels set up by init() (upscaled ones included)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rapport::perception
