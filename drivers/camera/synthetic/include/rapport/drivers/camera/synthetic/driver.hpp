// The synthetic world's line in the daemon's source table: its
// [source.synthetic] options and its factory (see rapport/hal/driver_entry.hpp).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "rapport/hal/driver_entry.hpp"

namespace rapport::drivers::synthetic {

struct SyntheticDriver {
  using Device = hal::FrameSource;
  struct Options {
    std::string scenario;     // scenario TOML; empty = the compiled-in default
    SyntheticOptions source;  // pace and seed
  };
  static constexpr std::string_view kName = "synthetic";

  // scenario, seed, pace ("realtime" | "fast").
  static void parse(hal::OptionReader& table, Options& o);
  // `--source synthetic:SCENARIO`; an empty ARG keeps the configured scenario.
  static Status apply_arg(Options& o, const std::string& arg);
  static void run_fast(Options& o) { o.source.pacing = Pacing::AsFastAsPossible; }
  static std::vector<std::string> files(const Options& o) {
    return {o.scenario.empty() ? "<built-in>/default.toml" : o.scenario};
  }
  // Loads the scenario (file I/O), so a bad one fails before anything starts.
  static Result<std::unique_ptr<hal::FrameSource>> create(const Options& o, const hal::DriverContext&);
};

}  // namespace rapport::drivers::synthetic
