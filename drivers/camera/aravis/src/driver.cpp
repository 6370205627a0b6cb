#include "rapport/drivers/camera/aravis/driver.hpp"

namespace rapport::drivers {

void AravisDriver::parse(hal::OptionReader& t, Options& o) {
  t.get("camera", o.camera);
  t.get("calibration", o.calibration_path);
  t.get_in("stream_priority", o.stream_priority, 0, 99);
}

Status AravisDriver::apply_arg(Options& o, const std::string& arg) {
  o.camera = arg;
  return Status::ok();
}

Status AravisDriver::validate(const Options& o) {
  auto c = hal::StereoCalibration::for_camera(o.calibration_path, o.frame_size);
  if (!c) return Status::error("calibration: " + c.message());
  return Status::ok();
}

Result<std::unique_ptr<hal::FrameSource>> AravisDriver::create(const Options& o, const hal::DriverContext& context) {
  Options with_rate = o;
  with_rate.fps = context.fps;
  return std::unique_ptr<hal::FrameSource>(std::make_unique<AravisSource>(std::move(with_rate)));
}

}  // namespace rapport::drivers
