// The replay source's line in the daemon's source table: its [source.replay]
// options and its factory (see rapport/hal/driver_entry.hpp).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "rapport/drivers/camera/replay/replay_source.hpp"
#include "rapport/hal/driver_entry.hpp"

namespace rapport::drivers {

struct ReplayDriver {
  using Device = hal::FrameSource;
  using Options = ReplayOptions;
  static constexpr std::string_view kName = "replay";

  // dir, pace ("recorded" | "fast"), loop.
  static void parse(hal::OptionReader& table, Options& o);
  // `--source replay:DIR`.
  static Status apply_arg(Options& o, const std::string& arg);
  static void run_fast(Options& o) { o.pace = ReplayOptions::Pace::Fast; }
  static Status check(const Options& o);  // a directory is required
  static std::vector<std::string> files(const Options& o) { return {o.dir}; }
  static Status validate(const Options& o);  // the recording's manifest and index read
  static Result<std::unique_ptr<hal::FrameSource>> create(const Options& o, const hal::DriverContext&);
};

}  // namespace rapport::drivers
