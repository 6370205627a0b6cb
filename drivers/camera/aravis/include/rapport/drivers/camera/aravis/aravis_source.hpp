// GigE Vision stereo camera through Aravis 0.8.
//
// Assumption about the camera: ONE GigE Vision stream whose image holds both
// eyes, already synchronised by the camera (the usual way stereo heads such
// as Bumblebee/Ensenso-class devices or an FPGA combiner present a pair):
//   Layout::SideBySide      image 2W x H, left eye in columns [0, W), right in [W, 2W)
//   Layout::RowInterleaved  image W x 2H, even rows left eye, odd rows right eye
// Pixel formats: Mono8, RGB8, BGR8, BayerRG8, BayerGR8, BayerGB8, BayerBG8
// (Bayer only side by side, with even W and H). Every format is converted
// to the CV_8UC3 BGR of hal::StereoFrame.
//
// Threads: open()/start()/stop() from one control thread, grab() from the
// camera thread; state() from anywhere. The frame buffers are a pool of
// `buffer_count` Aravis buffers allocated at open(); grab() pops one, converts
// it into the caller's frame and pushes it back, so it does not allocate.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "rapport/hal/frame_source.hpp"
#include "rapport/hal/source_health.hpp"

namespace rapport::drivers {

struct AravisOptions {
  enum class Layout : std::uint8_t { SideBySide, RowInterleaved };

  // An IPv4 address ("192.168.10.20") connects to that camera directly, with
  // no discovery broadcast; anything else is an Aravis device id or name
  // ("Aravis-GV01", a serial, a MAC) found by discovery on all interfaces;
  // empty takes the first camera discovered.
  std::string camera;
  // Local address to reach an IPv4 `camera` from; empty: the kernel's route.
  std::string interface_address;

  Layout layout = Layout::SideBySide;
  std::string pixel_format = "Mono8";  // GenICam PixelFormat name, see above
  cv::Size frame_size{320, 240};       // per eye; the sensor region is derived from layout
  double fps = 15.0;                   // AcquisitionFrameRate; <= 0 leaves the camera's
  int packet_size = 0;                 // GevSCPSPacketSize bytes; 0 leaves the camera's
  // OpenCV FileStorage YAML (hal::StereoCalibration); its image size must be
  // frame_size. Empty: an ideal calibration (bring-up only).
  std::string calibration_path;
  int buffer_count = 8;  // preallocated stream buffers
  // SCHED_FIFO priority of Aravis' stream thread (the one reassembling GVSP
  // packets), where the process may; 0 leaves it a normal thread. Refused
  // (no CAP_SYS_NICE or RLIMIT_RTPRIO), it runs as a normal thread and the
  // `stream_realtime_refused` counter says so.
  int stream_priority = 20;
  int grab_timeout_ms = 100;  // longest a grab() waits before returning Timeout
  std::uint32_t source_id = 0;
};

class AravisSource final : public hal::FrameSource {
 public:
  explicit AravisSource(AravisOptions opts);
  ~AravisSource() override;  // stops acquisition and releases the camera
  AravisSource(const AravisSource&) = delete;
  AravisSource& operator=(const AravisSource&) = delete;

  std::string_view kind() const noexcept override { return "aravis"; }
  // Connects, configures region/pixel format/frame rate, creates the stream
  // and its buffer pool, reads the calibration.
  Status open() override;
  Status start() override;  // starts acquisition (stale frames are discarded)
  void stop() noexcept override;
  hal::SourceState state() const noexcept override { return health_.state(); }

  const hal::StereoCalibration& calibration() const noexcept override { return calib_; }
  double nominal_fps() const noexcept override { return fps_; }  // as the camera reports it

  // Waits up to grab_timeout_ms for a complete buffer. Timeout when none came
  // (or an incomplete one was discarded; counted); Error and state Failed on
  // camera loss or a buffer that does not match the configuration.
  hal::GrabStatus grab(hal::StereoFrame& out) noexcept override;
  std::string last_error() const override;

  // Sequence numbers are the camera's block ids widened to 64 bits across
  // the 16-bit GVSP wrap (65535 -> 1), so a gap is a frame the camera sent
  // and we never received.
  std::uint64_t missed_frames() const noexcept { return missed_.load(std::memory_order_relaxed); }
  std::uint64_t incomplete_buffers() const noexcept { return incomplete_.load(std::memory_order_relaxed); }
  // missed_frames, incomplete_buffers, Aravis' stream statistics (completed,
  // failures, underruns; for GigE resent_packets and missing_packets),
  // stream_realtime (1: the stream thread runs SCHED_FIFO) and
  // stream_realtime_refused (1: asked for, not permitted).
  std::size_t report_counters(std::span<hal::Counter> out) const noexcept override;
  cv::Size sensor_region() const noexcept { return region_; }
  const std::string& device_id() const noexcept { return device_id_; }

 private:
  struct Impl;
  void close_camera() noexcept;

  AravisOptions opts_;
  std::unique_ptr<Impl> impl_;  // Aravis/GLib objects, kept out of this header
  hal::StereoCalibration calib_{};
  cv::Size region_{};
  std::string device_id_;
  double fps_ = 15.0;
  hal::SourceHealth health_;
  std::atomic<std::uint64_t> missed_{0}, incomplete_{0};
};

// Frame-id widening, exposed for tests: GVSP block ids are 16 bits, skip 0
// and wrap 65535 -> 1; extended (64-bit) ids just increase.
class FrameIdUnwrapper {
 public:
  // Returns the widened id; `missed` gets the number of ids skipped since the
  // previous call (0 for consecutive frames).
  std::uint64_t next(std::uint64_t id, std::uint64_t& missed) noexcept;
  void reset() noexcept { have_last_ = false; }

 private:
  bool have_last_ = false;
  std::uint64_t last_raw_ = 0;
  std::uint64_t last_wide_ = 0;
};

}  // namespace rapport::drivers
