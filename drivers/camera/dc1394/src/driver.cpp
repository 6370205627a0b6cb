#include "rapport/drivers/camera/dc1394/driver.hpp"

namespace rapport::drivers {

void Dc1394Driver::parse(hal::OptionReader& t, Options& o) {
  if (const int layout = t.get_choice("layout", {"bumblebee2", "pair"}); layout >= 0)
    o.layout = static_cast<Dc1394Options::Layout>(layout);
  t.get("guid", o.guid);
  t.get("guid_left", o.guid_left);
  t.get("guid_right", o.guid_right);
  t.get("mode", o.mode);
  t.get_in("fps", o.fps, 0.0, 240.0);
  t.get("iso_speed", o.iso_speed);
  t.get_in("left_byte", o.left_byte, 0, 1);
  t.get("bayer", o.bayer);
  if (const int d = t.get_choice("demosaic", {"bilinear", "edge_aware"}); d >= 0) o.demosaic = static_cast<Demosaic>(d);
  t.get_in("sensor_width", o.sensor_size.width, 4, 8192);
  t.get_in("sensor_height", o.sensor_size.height, 4, 8192);
  t.get_in("width", o.frame_size.width, 4, 8192);
  t.get_in("height", o.frame_size.height, 4, 8192);
  t.get("calibration", o.calibration_path);
  t.get_in("dma_buffers", o.dma_buffers, 2, 64);
  t.get_in("capture_priority", o.capture_priority, 0, 99);
}

Status Dc1394Driver::apply_arg(Options& o, const std::string& arg) {
  o.guid = arg;
  return Status::ok();
}

Status Dc1394Driver::check(const Options& o) {
  // [pipeline] fps stands in for 0 at create(); any positive rate passes here.
  Options at_rate = o;
  if (at_rate.fps <= 0) at_rate.fps = 15.0;
  return check_options(at_rate);
}

Status Dc1394Driver::validate(const Options& o) {
  auto c = hal::StereoCalibration::for_camera(o.calibration_path, o.frame_size);
  if (!c) return Status::error("calibration: " + c.message());
  return Status::ok();
}

Result<std::unique_ptr<hal::FrameSource>> Dc1394Driver::create(const Options& o, const hal::DriverContext& context) {
  Options with_rate = o;
  if (with_rate.fps <= 0) with_rate.fps = context.fps;
  return std::unique_ptr<hal::FrameSource>(std::make_unique<Dc1394Source>(std::move(with_rate)));
}

}  // namespace rapport::drivers
