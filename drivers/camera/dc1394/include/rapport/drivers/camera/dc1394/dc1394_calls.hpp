// The libdc1394 calls the dc1394 driver makes, as one table: the seam
// between the driver and the bus. `libdc1394_calls()` is libdc1394 itself;
// tests hand the driver a table of their own (a fake camera serving
// recorded or synthesised Format7 buffers, and the faults a bus has).
//
// Each entry has its libdc1394 function's signature, so the real table is
// nothing but the functions' addresses. Only the calls listed here may be
// made by the driver; a new call is a new entry (and a fake's new entry).
#pragma once

extern "C" {
#include <dc1394/dc1394.h>
}

namespace rapport::drivers {

struct Dc1394Calls {
  dc1394_t* (*new_context)();
  void (*free_context)(dc1394_t*);
  dc1394error_t (*camera_enumerate)(dc1394_t*, dc1394camera_list_t**);
  void (*camera_free_list)(dc1394camera_list_t*);
  dc1394camera_t* (*camera_new)(dc1394_t*, uint64_t guid);
  void (*camera_free)(dc1394camera_t*);
  dc1394error_t (*video_set_operation_mode)(dc1394camera_t*, dc1394operation_mode_t);
  dc1394error_t (*video_set_iso_speed)(dc1394camera_t*, dc1394speed_t);
  dc1394error_t (*video_set_mode)(dc1394camera_t*, dc1394video_mode_t);
  dc1394error_t (*video_set_framerate)(dc1394camera_t*, dc1394framerate_t);
  dc1394error_t (*format7_set_roi)(dc1394camera_t*, dc1394video_mode_t, dc1394color_coding_t, int32_t packet_size,
                                   int32_t left, int32_t top, int32_t width, int32_t height);
  dc1394error_t (*feature_set_power)(dc1394camera_t*, dc1394feature_t, dc1394switch_t);
  dc1394error_t (*feature_set_absolute_control)(dc1394camera_t*, dc1394feature_t, dc1394switch_t);
  dc1394error_t (*feature_set_absolute_value)(dc1394camera_t*, dc1394feature_t, float);
  // Offsets from the camera's command register base (Point Grey's 0x1040
  // BAYER_TILE_MAPPING is one).
  dc1394error_t (*get_control_registers)(dc1394camera_t*, uint64_t offset, uint32_t* value, uint32_t count);
  dc1394error_t (*capture_setup)(dc1394camera_t*, uint32_t dma_buffers, uint32_t flags);
  dc1394error_t (*capture_stop)(dc1394camera_t*);
  dc1394error_t (*video_set_transmission)(dc1394camera_t*, dc1394switch_t);
  int (*capture_get_fileno)(dc1394camera_t*);
  dc1394error_t (*capture_dequeue)(dc1394camera_t*, dc1394capture_policy_t, dc1394video_frame_t**);
  dc1394error_t (*capture_enqueue)(dc1394camera_t*, dc1394video_frame_t*);
  dc1394bool_t (*capture_is_frame_corrupt)(dc1394camera_t*, dc1394video_frame_t*);
};

// libdc1394 2.2.
const Dc1394Calls& libdc1394_calls() noexcept;

}  // namespace rapport::drivers
