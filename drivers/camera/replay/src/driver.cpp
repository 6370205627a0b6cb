#include "rapport/drivers/camera/replay/driver.hpp"

namespace rapport::drivers {

void ReplayDriver::parse(hal::OptionReader& t, Options& o) {
  t.get("dir", o.dir);
  const int pace = t.get_choice("pace", {"recorded", "fast"});
  if (pace >= 0) o.pace = pace == 0 ? ReplayOptions::Pace::Recorded : ReplayOptions::Pace::Fast;
  t.get("loop", o.loop);
}

Status ReplayDriver::apply_arg(Options& o, const std::string& arg) {
  if (arg.empty()) return Status::error("needs a directory (replay:DIR)");
  o.dir = arg;
  return Status::ok();
}

Status ReplayDriver::check(const Options& o) {
  if (o.dir.empty()) return Status::error("dir: required when kind = \"replay\"");
  return Status::ok();
}

Status ReplayDriver::validate(const Options& o) {
  auto r = RecordingReader::open(o.dir);
  if (!r) return Status::error("dir: " + r.message());
  return Status::ok();
}

Result<std::unique_ptr<hal::FrameSource>> ReplayDriver::create(const Options& o, const hal::DriverContext&) {
  return std::unique_ptr<hal::FrameSource>(std::make_unique<ReplaySource>(o));
}

}  // namespace rapport::drivers
