// IIDC (FireWire) stereo cameras through libdc1394 2.2: the thesis' Point
// Grey Bumblebee2, or a pair of ordinary cameras.
//
//   Layout::Bumblebee2  one camera in Format7 mode 3: 16 bits per pixel, one
//                       byte from each sensor (which is left: `left_byte`);
//                       each eye an 8-bit Bayer mosaic whose tile the camera
//                       names in register 0x1040 (or `bayer` overrides).
//   Layout::Pair        two cameras (`guid_left`, `guid_right`) in the same
//                       8-bit mode, started together; frames are paired by
//                       their capture times.
//
// Threads: open()/start()/stop() from one control thread, grab() from the
// camera thread, state() from anywhere. libdc1394 (the Linux juju backend)
// has no thread of its own: the kernel fills a ring of `dma_buffers` DMA
// buffers and grab() takes the newest on the caller's thread, the daemon's
// camera thread, which is therefore the capture thread: unless
// [realtime.camera] made it real-time already, the first grab() gives it
// SCHED_FIFO at `capture_priority` where permitted. All buffers are made by
// open(), so grab() does not allocate.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "rapport/drivers/camera/dc1394/dc1394_calls.hpp"
#include "rapport/drivers/camera/dc1394/raw_stereo.hpp"
#include "rapport/hal/frame_source.hpp"
#include "rapport/hal/source_health.hpp"

namespace rapport::drivers {

struct Dc1394Options {
  enum class Layout : std::uint8_t { Bumblebee2, Pair };
  Layout layout = Layout::Bumblebee2;
  // GUIDs in hex as libdc1394 and coriander print them ("00b09d01006fb38f");
  // empty `guid` takes the first camera on the bus.
  std::string guid;
  std::string guid_left, guid_right;  // Layout::Pair, both required
  // IIDC video mode: "format7_0".."format7_7" or a fixed mode
  // ("640x480_mono8", "320x240_yuv422" is not 8-bit and not supported).
  std::string mode = "format7_3";
  // Frames per second asked for (Format7 through the FRAME_RATE feature);
  // the daemon's table line puts [pipeline] fps in place of 0.
  double fps = 0;
  int iso_speed = 400;  // Mb/s: 100, 200, 400, 800 (1394b), 1600, 3200
  // Bumblebee2: 0 when the first byte of each 16-bit pixel is the left
  // image, 1 when it is the second. Point Grey's documents disagree; its
  // statement that the first byte is the right image is the default.
  int left_byte = 1;
  // "" reads the tile from register 0x1040; "RGGB", "GRBG", "GBRG", "BGGR"
  // or "YYYY" (mono) overrides it.
  std::string bayer;
  Demosaic demosaic = Demosaic::Bilinear;
  cv::Size sensor_size{640, 480};  // each eye's raw size (the Format7 ROI)
  cv::Size frame_size{320, 240};   // the frames' size: the sensor's, or half of it (2x2 area average)
  // OpenCV FileStorage YAML (hal::StereoCalibration) for frame_size, raw
  // model included so the pipeline rectifies. Empty: ideal (bring-up only).
  std::string calibration_path;
  int dma_buffers = 8;
  // SCHED_FIFO priority the capturing thread takes at its first grab() if it
  // is not real-time yet, where the process may (CAP_SYS_NICE or
  // RLIMIT_RTPRIO); 0 leaves it alone. Refused, it runs on as it was and
  // the `capture_realtime_refused` counter says so.
  int capture_priority = 20;
  int grab_timeout_ms = 100;  // longest a grab() waits before returning Timeout
  std::uint32_t source_id = 0;
};

class Dc1394Source final : public hal::FrameSource {
 public:
  explicit Dc1394Source(Dc1394Options opts, const Dc1394Calls& calls = libdc1394_calls());
  ~Dc1394Source() override;  // stops capture and releases the cameras
  Dc1394Source(const Dc1394Source&) = delete;
  Dc1394Source& operator=(const Dc1394Source&) = delete;

  std::string_view kind() const noexcept override { return "dc1394"; }
  // Finds the camera(s) (an unknown GUID: an error listing those present),
  // sets mode, ROI, speed and rate, reads the Bayer tile, sets up capture.
  Status open() override;
  Status start() override;  // transmission on; frames queued before are stale and skipped
  void stop() noexcept override;
  hal::SourceState state() const noexcept override { return health_.state(); }

  const hal::StereoCalibration& calibration() const noexcept override { return calib_; }
  double nominal_fps() const noexcept override { return opts_.fps; }

  // Waits up to grab_timeout_ms for a frame and converts the newest one.
  // Timeout when none came or a corrupt one was discarded (counted); Error
  // and state Failed on a capture error, a camera gone, a wrong frame.
  hal::GrabStatus grab(hal::StereoFrame& out) noexcept override;
  std::string last_error() const override;

  // dropped_frames (capture-time gaps: DMA buffers overwritten before they
  // were read), stale_frames (read, not the newest: skipped), corrupt_frames,
  // unpaired_frames (Pair: no partner within half a period), reopens,
  // capture_realtime (1: the capturing thread runs SCHED_FIFO or SCHED_RR)
  // and capture_realtime_refused (1: asked for, not permitted).
  std::size_t report_counters(std::span<hal::Counter> out) const noexcept override;
  BayerTile bayer_tile() const noexcept { return raw_.tile(); }

 private:
  struct Camera;
  Status open_camera(Camera& c, std::uint64_t guid, bool bumblebee);
  hal::GrabStatus newest(Camera& c, dc1394video_frame_t*& frame) noexcept;
  hal::GrabStatus grab_bumblebee(hal::StereoFrame& out) noexcept;
  hal::GrabStatus grab_pair(hal::StereoFrame& out) noexcept;
  void finish(hal::StereoFrame& out, std::uint64_t stamp_us) noexcept;
  void take_realtime() noexcept;
  hal::GrabStatus fail(std::string message) noexcept { return health_.fail(std::move(message)); }
  void close_cameras() noexcept;

  Dc1394Options opts_;
  const Dc1394Calls& dc_;
  dc1394_t* context_ = nullptr;
  std::unique_ptr<Camera> cams_[2];  // [0] the Bumblebee2 or the left camera, [1] the right
  RawStereo raw_;
  hal::StereoCalibration calib_{};
  std::uint64_t sequence_ = 0;
  std::uint64_t opens_ = 0;
  bool rt_tried_ = false;
  std::atomic<int> capture_rt_{0};  // 1 real-time, -1 refused, 0 not asked
  hal::SourceHealth health_;
  std::atomic<std::uint64_t> dropped_{0}, stale_{0}, corrupt_{0}, unpaired_{0}, reopens_{0};
};

// What can be said of the options without a bus: the mode, speed, tile and
// GUIDs named, sizes that fit. open() checks them first.
Status check_options(const Dc1394Options& o);

// "0x00b09d01006fb38f", "00b09d01006fb38f" -> the number; false if not hex.
bool parse_guid(const std::string& text, std::uint64_t& out) noexcept;
std::string guid_text(std::uint64_t guid);

}  // namespace rapport::drivers
