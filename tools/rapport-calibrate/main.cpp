// rapport-calibrate --board COLSxROWS --square METRES --out FILE
//                   [--config FILE] [--source NAME[:ARG]] [--fast] [--views N] [--frames N] [--json]
//
// Stereo calibration from chessboard views, from any rapportd source: a
// recording (`--source replay:DIR --fast`, made by `rapportd --record`) or a
// live camera, with a view counter and the coverage so far on the terminal.
// Writes calibration.yml (hal::StereoCalibration's FileStorage YAML, raw
// model included, so a source rectifies) and reports the RMS reprojection
// error, the epipolar error after rectification and the baseline.
// Exit: 0 written; 1 refused (too few views, poor coverage) or calibration
// failed; 2 configuration, source or output error.
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "board_views.hpp"
#include "rapport/daemon/config.hpp"
#include "rapport/daemon/pipeline.hpp"
#include "rapport/hal/clock.hpp"
#include "stereo_calibration.hpp"

using namespace rapport;

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

constexpr const char* kDefaultConfig = "/etc/rapportd/rapportd.toml";

bool parse_board(const std::string& text, cv::Size& out) {
  int c = 0, r = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &c, &x, &r, &extra) != 3 || (x != 'x' && x != 'X') || c < 2 || r < 2)
    return false;
  out = {c, r};
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Stereo calibration from chessboard views (rapportd's sources)"};
  std::string config_path, source, board_text = "9x6", out_path = "calibration.yml";
  double square_m = 0;
  bool fast = false, json = false;
  int views_wanted = 0;
  long long max_frames = 0;
  calibrate::Requirements need;
  app.add_option("--board", board_text, "inner corners per row x per column, e.g. 9x6 (default 9x6)");
  app.add_option("--square", square_m, "the side of a square, metres")->required()->check(CLI::PositiveNumber);
  app.add_option("-o,--out", out_path, "calibration file to write (default calibration.yml)");
  app.add_option("-c,--config", config_path,
                 std::string("rapportd configuration (default ") + kDefaultConfig + " if present, else built-in)");
  app.add_option("--source", source,
                 "source NAME[:ARG], as rapportd's: replay:DIR, dc1394[:GUID], aravis[:CAMERA], ...");
  app.add_flag("--fast", fast, "run a recording or the synthetic world as fast as possible");
  app.add_option("--views", views_wanted, "stop once this many views are kept and the coverage is enough")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--frames", max_frames, "read at most this many frames (0: until the source ends or Ctrl-C)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--min-views", need.min_views, "refuse with fewer distinct views (default 15)")
      ->check(CLI::Range(4, 1000));
  app.add_flag("--json", json, "the report as one JSON object on stdout");
  CLI11_PARSE(app, argc, argv);

  calibrate::Board board;
  board.square_m = square_m;
  if (!parse_board(board_text, board.inner)) {
    std::fprintf(stderr, "rapport-calibrate: --board '%s': expected COLSxROWS inner corners, e.g. 9x6\n",
                 board_text.c_str());
    return 2;
  }

  if (config_path.empty() && std::filesystem::exists(kDefaultConfig)) config_path = kDefaultConfig;
  Result<daemon::Config> config = config_path.empty() ? Result<daemon::Config>(daemon::Config{})
                                                      : daemon::load_config(config_path);
  if (!config) {
    std::fprintf(stderr, "rapport-calibrate: %s\n", config.message().c_str());
    return 2;
  }
  if (!source.empty()) {
    if (Status s = daemon::apply_source_override(config.value(), source); !s) {
      std::fprintf(stderr, "rapport-calibrate: --source: %s\n", s.message().c_str());
      return 2;
    }
  }
  if (fast) daemon::apply_fast(config.value());
  auto made = daemon::make_source(config.value());
  if (!made) {
    std::fprintf(stderr, "rapport-calibrate: source: %s\n", made.message().c_str());
    return 2;
  }
  hal::FrameSource& src = *made.value();
  if (Status s = src.open(); !s) {
    std::fprintf(stderr, "rapport-calibrate: %s\n", s.message().c_str());
    return 2;
  }
  if (Status s = src.start(); !s) {
    std::fprintf(stderr, "rapport-calibrate: %s\n", s.message().c_str());
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  const cv::Size image = src.frame_size();
  calibrate::ViewCollector views(board, image);
  std::fprintf(stderr,
               "rapport-calibrate: %dx%d frames from %.*s; show the %dx%d board across the view, near and far, "
               "tilted (Ctrl-C to finish)\n",
               image.width, image.height, static_cast<int>(src.kind().size()), src.kind().data(), board.inner.width,
               board.inner.height);
  hal::StereoFrame frame;
  frame.allocate(image, src.provides_truth());
  long long frames = 0;
  const bool tty = isatty(STDERR_FILENO) != 0;
  std::int64_t last_frame_ns = hal::mono_ns();
  while (g_stop == 0 && (max_frames == 0 || frames < max_frames)) {
    const hal::GrabStatus g = src.grab(frame);
    if (g == hal::GrabStatus::EndOfStream) break;
    if (g == hal::GrabStatus::Error) {
      std::fprintf(stderr, "rapport-calibrate: %s\n", src.last_error().c_str());
      return 2;
    }
    if (g == hal::GrabStatus::Timeout) {
      if (hal::mono_ns() - last_frame_ns > 10'000'000'000) {
        std::fprintf(stderr, "rapport-calibrate: no frame from the source for 10 s\n");
        return 2;
      }
      continue;
    }
    last_frame_ns = hal::mono_ns();
    ++frames;
    if (views.offer(frame.left, frame.right, frame.sequence) == calibrate::ViewCollector::Outcome::Added) {
      // One line rewritten on a terminal, a line per view in a log.
      std::fprintf(stderr, "%s%s", tty ? "\r" : "", calibrate::progress_line(views, need).c_str());
      if (!tty) std::fprintf(stderr, "\n");
      if (views_wanted > 0 && static_cast<int>(views.views().size()) >= views_wanted &&
          calibrate::check_views(views.views(), need))
        break;
    }
  }
  src.stop();
  using Outcome = calibrate::ViewCollector::Outcome;
  std::fprintf(stderr,
               "%s%lld frames: the board in both eyes in %d (%d kept, %d like a kept one), in one eye only in %d\n",
               tty ? "\n" : "", frames, views.count(Outcome::Added) + views.count(Outcome::Similar),
               views.count(Outcome::Added), views.count(Outcome::Similar), views.count(Outcome::OneEye));

  auto report = calibrate::calibrate(views.views(), board, image, need);
  if (!report) {
    std::fprintf(stderr, "rapport-calibrate: refused after %lld frames: %s\n", frames, report.message().c_str());
    return 1;
  }
  const calibrate::CalibrationReport& r = report.value();
  if (Status s = r.calibration.write_yaml(out_path); !s) {
    std::fprintf(stderr, "rapport-calibrate: %s\n", s.message().c_str());
    return 2;
  }
  const hal::StereoCalibration& c = r.calibration;
  if (json) {
    const nlohmann::ordered_json j = {{"out", out_path},
                                      {"frames", frames},
                                      {"views", r.views},
                                      {"rms_px", r.rms_px},
                                      {"rms_left_px", r.rms_left_px},
                                      {"rms_right_px", r.rms_right_px},
                                      {"epipolar_mean_px", r.epipolar_mean_px},
                                      {"epipolar_max_px", r.epipolar_max_px},
                                      {"baseline_m", r.baseline_m},
                                      {"fx", c.fx},
                                      {"fy", c.fy},
                                      {"cx", c.cx},
                                      {"cy", c.cy},
                                      {"fx_left", c.K_left.at<double>(0, 0)},
                                      {"fx_right", c.K_right.at<double>(0, 0)}};
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("%s: %d views of %dx%d corners (%.1f mm squares) from %lld frames\n", out_path.c_str(), r.views,
                board.inner.width, board.inner.height, board.square_m * 1000, frames);
    std::printf("  RMS reprojection error  %.3f px (left alone %.3f, right alone %.3f)\n", r.rms_px, r.rms_left_px,
                r.rms_right_px);
    std::printf("  epipolar error          mean %.3f px, max %.3f px, after rectification\n", r.epipolar_mean_px,
                r.epipolar_max_px);
    std::printf("  baseline                %.2f mm\n", r.baseline_m * 1000);
    std::printf(
        "  focal length            %.2f px left, %.2f px right; rectified %.2f x %.2f px, centre (%.2f, %.2f)\n",
        c.K_left.at<double>(0, 0), c.K_right.at<double>(0, 0), c.fx, c.fy, c.cx, c.cy);
  }
  return 0;
}
