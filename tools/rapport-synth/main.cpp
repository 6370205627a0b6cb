// rapport-synth SCENARIO OUTDIR [--frames N] [--seed S]
//
// Renders a synthetic scenario (a TOML file, or "default" for the compiled-in
// one) into a recording directory: left/right PNGs, truth depth and truth
// JSON lines (format: drivers/recording/FORMAT.md). Frames carry nominal
// timestamps (frame index / fps), so a recording replays at scenario speed.
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "rapport/drivers/recording.hpp"

using namespace rapport;
using namespace rapport::drivers;

int main(int argc, char** argv) {
  CLI::App app{"Render a rapport synthetic scenario into a recording"};
  std::string scenario_path, out_dir;
  int frames = 0;
  std::uint64_t seed = 0;
  bool no_depth = false, quiet = false;
  app.add_option("scenario", scenario_path, "Scenario TOML file, or 'default'")->required();
  app.add_option("outdir", out_dir, "Recording directory to create")->required();
  auto* frames_opt = app.add_option("--frames,-n", frames, "Frames to render (default: the scenario's frame count)")
                         ->check(CLI::PositiveNumber);
  auto* seed_opt = app.add_option("--seed,-s", seed, "Override the scenario's seed");
  app.add_flag("--no-depth", no_depth, "Do not write truth depth images");
  app.add_flag("--quiet,-q", quiet, "No progress output");
  CLI11_PARSE(app, argc, argv);

  auto sc = scenario_path == "default" ? synthetic::default_scenario() : synthetic::load_scenario(scenario_path);
  if (!sc) {
    std::fprintf(stderr, "rapport-synth: %s\n", sc.message().c_str());
    return 2;
  }
  const int n = frames_opt->count() > 0 ? frames : sc->frame_count();
  synthetic::SyntheticOptions opts;
  opts.pacing = synthetic::Pacing::AsFastAsPossible;
  if (seed_opt->count() > 0) opts.seed = seed;
  synthetic::SyntheticSource src(sc.value(), opts);
  if (auto s = src.open(); !s) {
    std::fprintf(stderr, "rapport-synth: %s\n", s.message().c_str());
    return 1;
  }
  RecordingOptions ro;
  ro.write_depth = !no_depth;
  auto writer = RecordingWriter::create(out_dir, src.calibration(), ro);
  if (!writer) {
    std::fprintf(stderr, "rapport-synth: %s\n", writer.message().c_str());
    return 1;
  }
  const hal::Timestamp t0 = hal::now();
  hal::StereoFrame frame;
  for (int i = 0; i < n; ++i) {
    const auto index = static_cast<std::uint64_t>(i);
    if (src.render(index, frame) != hal::GrabStatus::Ok) {
      std::fprintf(stderr, "rapport-synth: rendering frame %d failed\n", i);
      return 1;
    }
    const auto dt = static_cast<std::int64_t>(static_cast<double>(i) * 1e9 / sc->fps);
    frame.capture = {t0.mono_ns + dt, t0.wall_ns + dt};
    if (auto s = writer->write(frame); !s) {
      std::fprintf(stderr, "rapport-synth: %s\n", s.message().c_str());
      return 1;
    }
    if (!quiet && (i + 1) % 50 == 0) std::fprintf(stderr, "\r%d/%d frames", i + 1, n);
  }
  if (auto s = writer->close(); !s) {
    std::fprintf(stderr, "rapport-synth: %s\n", s.message().c_str());
    return 1;
  }
  if (!quiet)
    std::fprintf(stderr, "\rwrote %d frames of '%s' (seed %llu) to %s\n", n, sc->name.c_str(),
                 static_cast<unsigned long long>(src.seed()), out_dir.c_str());
  return 0;
}
