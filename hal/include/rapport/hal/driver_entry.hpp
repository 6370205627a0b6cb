// One line of a driver table (camera sources, robot links), after chrony's
// refclock drivers and libcamera's REGISTER_PIPELINE_HANDLER: the daemon's
// table lists entries; each driver owns its options, the parser of its own
// table ([source.NAME], [link.NAME]) and its factory. Adding a driver is its
// folder plus one table line; nothing of the daemon's configuration changes.
//
// Options travel type-erased in std::any, which copies, so a configuration
// holding every driver's options stays a plain value.
#pragma once

#include <any>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "rapport/hal/frame_source.hpp"
#include "rapport/hal/option_reader.hpp"
#include "rapport/hal/robot_link.hpp"
#include "rapport/hal/status.hpp"

namespace rapport::hal {

// What a factory may need from the rest of the configuration.
struct DriverContext {
  double fps = 15.0;  // [pipeline] fps: the rate a camera is asked for
};

template <typename Device>
struct DriverEntry {
  std::string_view name;
  std::any (*defaults)();  // the driver's options, all at their defaults
  void (*parse)(OptionReader& table, std::any& options);
  // `--source NAME:ARG`; null when the driver takes no argument.
  Status (*apply_arg)(std::any& options, const std::string& arg);
  // `--fast`: a self-paced driver stops pacing; null when hardware paces it.
  void (*run_fast)(std::any& options);
  // After every override, before anything starts: a missing required key.
  Status (*check)(const std::any& options);
  // The files the device reads at start-up, for --check-config; null: none.
  std::vector<std::string> (*files)(const std::any& options);
  // --check-config: reads and checks those files as opening the device
  // would (a recording's manifest, a calibration), touching no device;
  // null: nothing to check beyond `check`.
  Status (*validate)(const std::any& options);
  // A device not yet opened; for a link, null means "no link" (kind "none").
  Result<std::unique_ptr<Device>> (*create)(const std::any& options, const DriverContext& context);
};

using SourceEntry = DriverEntry<FrameSource>;
using LinkEntry = DriverEntry<RobotLink>;

// Builds an entry from a driver class D with static members:
//   using Device = hal::FrameSource;  (or hal::RobotLink)
//   using Options = ...;              copyable, defaults by value-initialisation
//   static constexpr std::string_view kName = "...";
//   static void parse(OptionReader&, Options&);
//   static Result<std::unique_ptr<Device>> create(const Options&, const DriverContext&);
// and, when the driver has them:
//   static Status apply_arg(Options&, const std::string&);
//   static void run_fast(Options&);
//   static Status check(const Options&);
//   static std::vector<std::string> files(const Options&);
//   static Status validate(const Options&);
template <typename D>
constexpr DriverEntry<typename D::Device> driver_entry() {
  using O = typename D::Options;
  DriverEntry<typename D::Device> e{};
  e.name = D::kName;
  e.defaults = [] { return std::any(O{}); };
  e.parse = [](OptionReader& r, std::any& o) { D::parse(r, std::any_cast<O&>(o)); };
  if constexpr (requires(O & o, const std::string& s) { D::apply_arg(o, s); })
    e.apply_arg = [](std::any& o, const std::string& arg) { return D::apply_arg(std::any_cast<O&>(o), arg); };
  if constexpr (requires(O & o) { D::run_fast(o); })
    e.run_fast = [](std::any& o) { D::run_fast(std::any_cast<O&>(o)); };
  e.check = [](const std::any& o) {
    if constexpr (requires(const O& x) { D::check(x); }) return D::check(std::any_cast<const O&>(o));
    else return Status::ok();
  };
  if constexpr (requires(const O& o) { D::files(o); })
    e.files = [](const std::any& o) { return D::files(std::any_cast<const O&>(o)); };
  if constexpr (requires(const O& o) { D::validate(o); })
    e.validate = [](const std::any& o) { return D::validate(std::any_cast<const O&>(o)); };
  e.create = [](const std::any& o, const DriverContext& c) { return D::create(std::any_cast<const O&>(o), c); };
  return e;
}

}  // namespace rapport::hal
