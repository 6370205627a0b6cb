// Start-up half of FaceDetector: configuration checks, the pyramid and the
// buffers. Everything that allocates lives here.
#include <algorithm>
#include <cmath>

#include "detector_impl.hpp"

namespace rapport::perception {

Status FaceDetectorConfig::validate() const {
  if (cascade_path.empty()) return Status::error("faces: cascade_path is empty");
  if (!(scale_factor > 1.001f && scale_factor <= 4.f)) return Status::error("faces: scale_factor must be in (1, 4]");
  if (min_neighbours < 0) return Status::error("faces: min_neighbours must be >= 0");
  if (!(min_distance_m > 0.f && max_distance_m > min_distance_m && std::isfinite(max_distance_m)))
    return Status::error("faces: need 0 < min_distance_m < max_distance_m");
  if (!(face_width_m > 0.f && face_width_m < 10.f)) return Status::error("faces: face_width_m must be in (0, 10) m");
  if (!(width_tolerance >= 0.f && width_tolerance < 1.f))
    return Status::error("faces: width_tolerance must be in [0, 1)");
  if (max_candidates < 1 || max_candidates > 1024) return Status::error("faces: max_candidates must be in [1, 1024]");
  if (step_px < 0 || step_px > 8) return Status::error("faces: step_px must be in [0, 8]");
  if (!(camera_height_m >= 0.f && camera_height_m <= 10.f))
    return Status::error("faces: camera_height_m must be in [0, 10] m (0: no height gate)");
  if (!(face_height_min_m < face_height_max_m) || !std::isfinite(face_height_min_m) ||
      !std::isfinite(face_height_max_m))
    return Status::error("faces: need face_height_min_m < face_height_max_m");
  if (max_windows < 0) return Status::error("faces: max_windows must be >= 0 (0: no bound)");
  if (max_raw_detections < 1 || max_raw_detections > 65536)
    return Status::error("faces: max_raw_detections must be in [1, 65536]");
  return {};
}

namespace {

// The pyramid factors CascadeClassifier uses (1, s, s^2, ... in double, kept
// as float), then below 1 the upscaled ones down to 0.5 (a window half the
// cascade's), smallest first.
std::vector<float> pyramid_factors(double step, cv::Size window, cv::Size image, bool upscale) {
  std::vector<float> f;
  if (upscale) {
    for (double k = 1.0 / step; k >= 0.5 - 1e-9; k /= step) f.push_back(static_cast<float>(k));
    std::reverse(f.begin(), f.end());
  }
  for (double k = 1.0;; k *= step) {
    if (cvRound(window.width * k) > image.width || cvRound(window.height * k) > image.height) break;
    f.push_back(static_cast<float>(k));
  }
  return f;
}

}  // namespace

Status FaceDetector::Impl::setup(const FaceDetectorConfig& config, cv::Size size, double focal_px,
                                 double principal_y_px) {
  ready = false;
  if (Status s = config.validate(); !s) return s;
  if (!(focal_px > 0.0 && std::isfinite(focal_px))) return Status::error("faces: focal_px must be > 0");
  if (Status s = faces::load_cascade(config.cascade_path, cascade); !s) return s;
  const cv::Size win = cascade.window;
  if (size.width < win.width || size.height < win.height || size.width > 8192 || size.height > 8192)
    return Status::error("faces: image size " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                         " is smaller than the cascade window or unreasonably large");
  cfg = config;
  image = size;
  focal = focal_px;
  principal_y = std::isfinite(principal_y_px) ? principal_y_px : (size.height - 1) / 2.0;

  // A level survives only if some depth in the working range makes its window
  // a plausible face: w*Z/f within tolerance of face_width_m.
  const double fw = static_cast<double>(cfg.face_width_m), tol = static_cast<double>(cfg.width_tolerance);
  const double wmin = fw * (1.0 - tol), wmax = fw * (1.0 + tol);
  levels.clear();
  int max_w = size.width, max_h = size.height;
  // The config's float 1.1f is 1.10000002: back to the decimal it was written
  // as, so the factors are the ones detectMultiScale(..., 1.1, ...) computes.
  const double step = std::round(static_cast<double>(cfg.scale_factor) * 1e6) / 1e6;
  for (float s : pyramid_factors(step, win, size, cfg.upscale_small_faces)) {
    PyramidLevel L;
    L.scale = s;
    L.upscaled = s < 1.f;
    // Float arithmetic exactly as CascadeClassifier (sizes, rects, steps).
    L.size = {cvRound(static_cast<float>(size.width) / s), cvRound(static_cast<float>(size.height) / s)};
    L.rect = {cvRound(static_cast<float>(win.width) * s), cvRound(static_cast<float>(win.height) * s)};
    if (L.size.width < win.width || L.size.height < win.height) continue;
    const double w = L.rect.width;
    L.z_near = static_cast<float>(std::max(static_cast<double>(cfg.min_distance_m), wmin * focal / w));
    L.z_far = static_cast<float>(std::min(static_cast<double>(cfg.max_distance_m), wmax * focal / w));
    if (L.z_near > L.z_far) continue;
    // OpenCV's rule: 2 px below scale 2, 1 px above. On the synthetic faces at
    // 1-5 m of tests/faces FaceDepthGate.RecallAgainstDistance (run with
    // step_px 1 or 2 to compare): 1 px everywhere finds a few more far faces
    // (upscaled levels) for several times the windows; 2 px everywhere loses
    // near faces (too few raw hits for min_neighbours) for few windows saved.
    L.step = cfg.step_px > 0 ? cfg.step_px : (s >= 2.f ? 1 : 2);
    L.ax.build(size.width, L.size.width);
    L.ay.build(size.height, L.size.height);
    const int nx = L.size.width - win.width + 1, ny = L.size.height - win.height + 1;
    L.centre_px_x.resize(static_cast<std::size_t>(nx));
    L.cell_x.resize(static_cast<std::size_t>(nx));
    for (int x = 0; x < nx; ++x) {
      const int c = std::clamp(static_cast<int>((x + 0.5 * win.width) * static_cast<double>(s)), 0, size.width - 1);
      L.centre_px_x[static_cast<std::size_t>(x)] = c;
      L.cell_x[static_cast<std::size_t>(x)] = c / kCell;
    }
    L.centre_px_y.resize(static_cast<std::size_t>(ny));
    L.cell_y.resize(static_cast<std::size_t>(ny));
    for (int y = 0; y < ny; ++y) {
      const int c = std::clamp(static_cast<int>((y + 0.5 * win.height) * static_cast<double>(s)), 0, size.height - 1);
      L.centre_px_y[static_cast<std::size_t>(y)] = c;
      L.cell_y[static_cast<std::size_t>(y)] = c / kCell;
    }
    max_w = std::max(max_w, L.size.width);
    max_h = std::max(max_h, L.size.height);
    levels.push_back(std::move(L));
  }
  if (levels.empty())
    return Status::error("faces: no pyramid level fits a face of " + std::to_string(cfg.face_width_m) + " m at " +
                         std::to_string(cfg.min_distance_m) + "-" + std::to_string(cfg.max_distance_m) + " m");
  if (levels.size() > 32000) return Status::error("faces: too many pyramid levels");

  // The integral's last entry sums every pixel of the largest level: it must
  // fit int32 (OpenCV has the same limit, CV_32S sums).
  if (255.0 * max_w * max_h >= 2147483647.0)
    return Status::error("faces: image too large for 32-bit integrals (turn upscale_small_faces off)");
  stride = max_w + 1;
  compiled.compile(cascade, stride);
  level_step = max_w;
  level_image.assign(static_cast<std::size_t>(max_w) * static_cast<std::size_t>(max_h), 0);
  lines.assign(2 * static_cast<std::size_t>(max_w), 0);
  sum.assign(static_cast<std::size_t>(stride) * static_cast<std::size_t>(max_h + 1), 0);
  sqsum.assign(sum.size(), 0u);
  cells_w = (size.width + kCell - 1) / kCell;
  cells_h = (size.height + kCell - 1) / kCell;
  const auto ncells = static_cast<std::size_t>(cells_w) * static_cast<std::size_t>(cells_h);
  cell_depth.assign(ncells, NAN);
  cell_level_lo.assign(ncells, 0);
  cell_level_hi.assign(ncells, -1);
  row_lo.assign(levels.size() * static_cast<std::size_t>(cells_h), 0);
  row_hi.assign(row_lo.size(), -1);
  raw.assign(static_cast<std::size_t>(cfg.max_raw_detections), cv::Rect());
  grouper.reserve(cfg.max_raw_detections);
  grouped.assign(static_cast<std::size_t>(cfg.max_raw_detections), faces::GroupedRect());
  result.assign(static_cast<std::size_t>(cfg.max_candidates), FaceCandidate());
  stats = {};
  far_search = cfg.upscale_small_faces;
  ready = true;
  return {};
}

FaceDetector::FaceDetector() : impl_(std::make_unique<Impl>()) {}
FaceDetector::~FaceDetector() = default;
FaceDetector::FaceDetector(FaceDetector&&) noexcept = default;
FaceDetector& FaceDetector::operator=(FaceDetector&&) noexcept = default;

Status FaceDetector::init(const FaceDetectorConfig& config, cv::Size image_size, double focal_px,
                          double principal_y_px) {
  if (!impl_) impl_ = std::make_unique<Impl>();
  return impl_->setup(config, image_size, focal_px, principal_y_px);
}

// A moved-from detector answers like one never initialised.
const FaceDetectorStats& FaceDetector::stats() const noexcept {
  static const FaceDetectorStats none{};
  return impl_ ? impl_->stats : none;
}
void FaceDetector::set_far_search(bool enabled) noexcept {
  if (impl_) impl_->far_search = enabled;
}
void FaceDetector::set_max_windows(int windows) noexcept {
  if (impl_ && windows >= 0) impl_->cfg.max_windows = windows;
}
bool FaceDetector::ready() const noexcept { return impl_ && impl_->ready; }
const FaceDetectorConfig& FaceDetector::config() const noexcept {
  static const FaceDetectorConfig defaults{};
  return impl_ ? impl_->cfg : defaults;
}
cv::Size FaceDetector::window_size() const noexcept { return impl_ ? impl_->cascade.window : cv::Size(); }
int FaceDetector::levels() const noexcept { return impl_ ? static_cast<int>(impl_->levels.size()) : 0; }

}  // namespace rapport::perception
