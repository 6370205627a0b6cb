// A FireWire bus of fake IIDC cameras behind the dc1394 driver's seam
// (Dc1394Calls): what the driver sets is recorded, frames come at the
// camera's rate into a ring of DMA-like buffers as the kernel fills
// libdc1394's, and the bus's faults can be injected.
//
// Each camera has a thread of its own while it transmits (the "DMA"): at
// every frame time it fills a free buffer through the camera's `fill`, or,
// with the ring full, drops the frame (its capture time is skipped, as on a
// real bus). The driver's fd is an eventfd counting the filled buffers.
//
// One bus per process (the table's entries are plain functions):
// FakeBus::instance(); reset() between tests.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

#include "rapport/drivers/camera/dc1394/dc1394_calls.hpp"

namespace rapport::drivers::testing {

struct FakeCameraSpec {
  std::uint64_t guid = 0x00b09d01006fb38fULL;
  // BAYER_TILE_MAPPING (0x1040); `has_bayer_register` false: reading it fails.
  std::uint32_t bayer_register = 0x52474742;  // "RGGB"
  bool has_bayer_register = true;
  cv::Size size{640, 480};  // what it sends (the ROI it is given is recorded, not obeyed)
  int bytes_per_pixel = 2;  // 2: Format7 mode 3 stereo; 1: 8-bit
  double fps = 15.0;
  std::int64_t stamp_offset_us = 0;  // added to every capture time (a pair's skew)
  // Frame `index` (0: the first since transmission was switched on, dropped
  // ones counted) into `image` (size.height rows, `stride` bytes apart), on
  // the camera's thread.
  std::function<void(std::uint64_t index, std::uint8_t* image, std::size_t stride)> fill;
};

// What the driver asked a camera for.
struct FakeCameraSeen {
  dc1394video_mode_t mode{};
  dc1394color_coding_t coding{};
  int roi_width = 0, roi_height = 0;
  dc1394speed_t iso_speed{};
  dc1394operation_mode_t operation_mode = DC1394_OPERATION_MODE_LEGACY;
  float frame_rate = 0.f;
  std::uint32_t dma_buffers = 0;
  bool transmitting = false;
  int opens = 0;
};

class FakeBus {
 public:
  static FakeBus& instance();
  const Dc1394Calls& calls() const noexcept;

  void reset();  // no cameras, nothing recorded
  void add(FakeCameraSpec spec);
  // Gone from the bus: enumeration misses it, capture fails and its fd
  // hangs up. replug() brings it back (a new open() needed).
  void unplug(std::uint64_t guid);
  void replug(std::uint64_t guid);
  void fail_next_dequeue(std::uint64_t guid);  // one capture error
  void send_wrong_size(std::uint64_t guid);    // the next frame claims half the width
  void corrupt_next(std::uint64_t guid);       // the next frame is marked corrupt
  void stall(std::uint64_t guid, int frames);  // the next `frames` are dropped (ring busy)

  FakeCameraSeen seen(std::uint64_t guid) const;
  std::uint64_t frames_sent(std::uint64_t guid) const;
  std::uint64_t frames_dropped(std::uint64_t guid) const;  // by the fake's full ring or stall()

  struct Camera;                                            // the fake's state of one camera (fake_bus.cpp)
  Camera* find(std::uint64_t guid) const;                   // null: no such camera
  Camera* find_handle(const dc1394camera_t* handle) const;  // null: not one of the bus's cameras
  std::vector<std::uint64_t> plugged() const;               // in the order added

 private:
  FakeBus() = default;
  mutable std::mutex mutex_;  // guards cameras_ (each camera has its own lock)
  std::vector<std::unique_ptr<Camera>> cameras_;
};

}  // namespace rapport::drivers::testing
