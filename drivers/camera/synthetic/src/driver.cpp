#include "rapport/drivers/camera/synthetic/driver.hpp"

namespace rapport::drivers::synthetic {

void SyntheticDriver::parse(hal::OptionReader& t, Options& o) {
  t.get("scenario", o.scenario);
  // The largest seed TOML's signed integers and the renderer's 64-bit state share.
  std::int64_t seed = -1;
  if (t.get_in("seed", seed, 0, 9.0e18)) o.source.seed = static_cast<std::uint64_t>(seed);
  const int pace = t.get_choice("pace", {"realtime", "fast"});
  if (pace >= 0) o.source.pacing = pace == 0 ? Pacing::Realtime : Pacing::AsFastAsPossible;
}

Status SyntheticDriver::apply_arg(Options& o, const std::string& arg) {
  if (!arg.empty()) o.scenario = arg;
  return Status::ok();
}

Result<std::unique_ptr<hal::FrameSource>> SyntheticDriver::create(const Options& o, const hal::DriverContext&) {
  auto source = SyntheticSource::create(o.scenario, o.source);
  if (!source) return Status::error("scenario: " + source.message());
  return std::unique_ptr<hal::FrameSource>(std::move(source.value()));
}

}  // namespace rapport::drivers::synthetic
