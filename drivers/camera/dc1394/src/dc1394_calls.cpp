#include "rapport/drivers/camera/dc1394/dc1394_calls.hpp"

namespace rapport::drivers {

const Dc1394Calls& libdc1394_calls() noexcept {
  static const Dc1394Calls kLibdc1394{
      &dc1394_new,
      &dc1394_free,
      &dc1394_camera_enumerate,
      &dc1394_camera_free_list,
      &dc1394_camera_new,
      &dc1394_camera_free,
      &dc1394_video_set_operation_mode,
      &dc1394_video_set_iso_speed,
      &dc1394_video_set_mode,
      &dc1394_video_set_framerate,
      &dc1394_format7_set_roi,
      &dc1394_feature_set_power,
      &dc1394_feature_set_absolute_control,
      &dc1394_feature_set_absolute_value,
      &dc1394_get_control_registers,
      &dc1394_capture_setup,
      &dc1394_capture_stop,
      &dc1394_video_set_transmission,
      &dc1394_capture_get_fileno,
      &dc1394_capture_dequeue,
      &dc1394_capture_enqueue,
      &dc1394_capture_is_frame_corrupt,
  };
  return kLibdc1394;
}

}  // namespace rapport::drivers
