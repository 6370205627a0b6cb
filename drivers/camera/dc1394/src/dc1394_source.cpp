#include "rapport/drivers/camera/dc1394/dc1394_source.hpp"

#include <poll.h>
#include <pthread.h>
#include <sched.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <string_view>
#include <system_error>

#include "modes.hpp"
#include "rapport/hal/opencv_error.hpp"
#include "rapport/realtime/rt_setup.hpp"

namespace rapport::drivers {

using dc1394_modes::find_mode;
using dc1394_modes::fixed_rate;
using dc1394_modes::is_format7;
using dc1394_modes::iso_speed;
using dc1394_modes::ModeName;
using dc1394_modes::size_text;

namespace {

constexpr std::uint64_t kBayerTileRegister = 0x1040;  // Point Grey: BAYER_TILE_MAPPING

std::string dc_error(const std::string& what, dc1394error_t e) {
  return what + " (" + dc1394_error_get_string(e) + ")";
}

}  // namespace

struct Dc1394Source::Camera {
  dc1394camera_t* cam = nullptr;
  std::uint64_t guid = 0;
  bool capturing = false;
  bool transmitting = false;
  int fd = -1;
  std::uint64_t last_stamp_us = 0;  // previous frame read, for gaps
  std::uint64_t frames = 0;         // frames the camera sent since start(), gaps included
  BayerTile tile = BayerTile::Mono;
};

Dc1394Source::Dc1394Source(Dc1394Options opts, const Dc1394Calls& calls) : opts_(std::move(opts)), dc_(calls) {}

Dc1394Source::~Dc1394Source() { close_cameras(); }

void Dc1394Source::close_cameras() noexcept {
  for (auto& c : cams_) {
    if (!c) continue;
    if (c->cam != nullptr) {
      if (c->transmitting) (void)dc_.video_set_transmission(c->cam, DC1394_OFF);
      if (c->capturing) (void)dc_.capture_stop(c->cam);
      dc_.camera_free(c->cam);
    }
    c.reset();
  }
  if (context_ != nullptr) dc_.free_context(context_);
  context_ = nullptr;
}

std::string Dc1394Source::last_error() const { return health_.last_error(); }

Status Dc1394Source::open_camera(Camera& c, std::uint64_t guid, bool bumblebee) {
  const std::string who = "camera " + guid_text(guid);
  c.guid = guid;
  c.cam = dc_.camera_new(context_, guid);
  if (c.cam == nullptr) return Status::error("cannot open " + who);
  dc1394speed_t speed{};
  (void)iso_speed(opts_.iso_speed, speed);  // checked in open()
  if (opts_.iso_speed >= 800) {
    if (dc1394error_t e = dc_.video_set_operation_mode(c.cam, DC1394_OPERATION_MODE_1394B); e != DC1394_SUCCESS)
      return Status::error(dc_error(who + ": iso_speed " + std::to_string(opts_.iso_speed) + " needs 1394b", e));
  }
  if (dc1394error_t e = dc_.video_set_iso_speed(c.cam, speed); e != DC1394_SUCCESS)
    return Status::error(dc_error(who + ": cannot set iso_speed " + std::to_string(opts_.iso_speed), e));

  if (opts_.bayer.empty()) {
    std::uint32_t reg = 0;
    if (dc1394error_t e = dc_.get_control_registers(c.cam, kBayerTileRegister, &reg, 1); e != DC1394_SUCCESS)
      return Status::error(dc_error(who + ": cannot read BAYER_TILE_MAPPING (0x1040); set bayer", e));
    if (!bayer_tile_from_register(reg, c.tile)) {
      char hex[11];
      std::snprintf(hex, sizeof hex, "0x%08x", reg);
      return Status::error(who + ": BAYER_TILE_MAPPING (0x1040) reads " + hex + ", not a tile; set bayer");
    }
  } else {
    (void)parse_bayer_tile(opts_.bayer, c.tile);  // checked in open()
  }

  const ModeName& mode = *find_mode(opts_.mode);  // checked in open()
  if (dc1394error_t e = dc_.video_set_mode(c.cam, mode.mode); e != DC1394_SUCCESS)
    return Status::error(dc_error(who + ": cannot set mode " + opts_.mode, e));
  if (is_format7(mode.mode)) {
    const bool mono = c.tile == BayerTile::Mono;
    const dc1394color_coding_t coding = bumblebee ? (mono ? DC1394_COLOR_CODING_MONO16 : DC1394_COLOR_CODING_RAW16)
                                                  : (mono ? DC1394_COLOR_CODING_MONO8 : DC1394_COLOR_CODING_RAW8);
    if (dc1394error_t e = dc_.format7_set_roi(c.cam, mode.mode, coding, DC1394_USE_MAX_AVAIL, 0, 0,
                                              opts_.sensor_size.width, opts_.sensor_size.height);
        e != DC1394_SUCCESS)
      return Status::error(dc_error(who + ": cannot set the " + size_text(opts_.sensor_size) + " Format7 region", e));
    // Format7 has no fixed rates: the FRAME_RATE feature, where the camera
    // has it (otherwise the packet size, here the largest, sets the rate).
    if (dc_.feature_set_power(c.cam, DC1394_FEATURE_FRAME_RATE, DC1394_ON) == DC1394_SUCCESS &&
        dc_.feature_set_absolute_control(c.cam, DC1394_FEATURE_FRAME_RATE, DC1394_ON) == DC1394_SUCCESS)
      (void)dc_.feature_set_absolute_value(c.cam, DC1394_FEATURE_FRAME_RATE, static_cast<float>(opts_.fps));
  } else {
    dc1394framerate_t rate{};
    if (!fixed_rate(opts_.fps, rate))
      return Status::error(who + ": mode " + opts_.mode + " has the IIDC rates 1.875, 3.75, 7.5, 15, 30, 60, 120, " +
                           "240 fps, not " + std::to_string(opts_.fps));
    if (dc1394error_t e = dc_.video_set_framerate(c.cam, rate); e != DC1394_SUCCESS)
      return Status::error(dc_error(who + ": cannot set the frame rate", e));
  }
  if (dc1394error_t e = dc_.capture_setup(c.cam, static_cast<std::uint32_t>(opts_.dma_buffers),
                                          DC1394_CAPTURE_FLAGS_DEFAULT);
      e != DC1394_SUCCESS)
    return Status::error(dc_error(who + ": cannot set up capture (isochronous bandwidth or channel taken?)", e));
  c.capturing = true;
  c.fd = dc_.capture_get_fileno(c.cam);
  if (c.fd < 0) return Status::error(who + ": capture has no file descriptor");
  return Status::ok();
}

Status Dc1394Source::open() {
  close_cameras();
  auto failed = [this](std::string msg) {
    close_cameras();
    msg.insert(0, "dc1394: ");
    (void)fail(msg);
    return Status::error(std::move(msg));
  };
  if (Status s = check_options(opts_); !s) return failed(s.message());
  const bool bumblebee = opts_.layout == Dc1394Options::Layout::Bumblebee2;
  std::uint64_t guids[2] = {0, 0};
  if (bumblebee) {
    if (!opts_.guid.empty()) (void)parse_guid(opts_.guid, guids[0]);
  } else {
    (void)parse_guid(opts_.guid_left, guids[0]);
    (void)parse_guid(opts_.guid_right, guids[1]);
  }

  // Calibration first: no point in taking the camera without it.
  auto calib = hal::StereoCalibration::for_camera(opts_.calibration_path, opts_.frame_size);
  if (!calib) return failed(calib.message());
  calib_ = calib.value();

  context_ = dc_.new_context();
  if (context_ == nullptr) return failed("cannot initialise libdc1394 (no FireWire controller or /dev/fw* access?)");
  dc1394camera_list_t* list = nullptr;
  if (dc1394error_t e = dc_.camera_enumerate(context_, &list); e != DC1394_SUCCESS || list == nullptr)
    return failed(dc_error("cannot list the cameras on the bus", e));
  std::string present;
  bool found[2] = {false, false};
  for (std::uint32_t i = 0; i < list->num; ++i) {
    const std::uint64_t g = list->ids[i].guid;
    present += (present.empty() ? "" : ", ") + guid_text(g);
    if (bumblebee && opts_.guid.empty() && i == 0) guids[0] = g;
    for (int k = 0; k < 2; ++k) found[k] = found[k] || g == guids[k];
  }
  const bool any = list->num > 0;
  dc_.camera_free_list(list);
  if (!any) return failed("no IIDC camera on the bus");
  const int needed = bumblebee ? 1 : 2;
  for (int k = 0; k < needed; ++k) {
    if (!found[k]) return failed("camera " + guid_text(guids[k]) + " is not on the bus; cameras present: " + present);
  }
  for (int k = 0; k < needed; ++k) {
    cams_[k] = std::make_unique<Camera>();
    if (Status s = open_camera(*cams_[k], guids[k], bumblebee); !s) return failed(s.message());
  }
  if (!bumblebee && cams_[0]->tile != cams_[1]->tile)
    return failed(std::string("the pair's colour filters differ: ") + to_string(cams_[0]->tile) + " and " +
                  to_string(cams_[1]->tile));
  if (Status s = raw_.init(opts_.sensor_size, opts_.frame_size, cams_[0]->tile, opts_.demosaic); !s)
    return failed(s.message());
  if (opens_++ > 0) reopens_.fetch_add(1, std::memory_order_relaxed);
  health_.clear_error();
  health_.set(hal::SourceState::Open);
  return Status::ok();
}

Status Dc1394Source::start() {
  const hal::SourceState s = state();
  if (s == hal::SourceState::Running) return Status::ok();
  if (s != hal::SourceState::Open && s != hal::SourceState::Stopped)
    return Status::error(std::string("dc1394: cannot start while ") + hal::to_string(s));
  for (auto& c : cams_) {
    if (!c) continue;
    // Frames left from before a stop() are stale: back to the ring.
    for (int i = 0; i <= opts_.dma_buffers; ++i) {
      dc1394video_frame_t* f = nullptr;
      if (dc_.capture_dequeue(c->cam, DC1394_CAPTURE_POLICY_POLL, &f) != DC1394_SUCCESS || f == nullptr) break;
      (void)dc_.capture_enqueue(c->cam, f);
    }
    c->last_stamp_us = 0;
    c->frames = 0;
  }
  // Both cameras of a pair are switched on back to back, so their first
  // frames are at most a frame period apart.
  for (auto& c : cams_) {
    if (!c) continue;
    if (dc1394error_t e = dc_.video_set_transmission(c->cam, DC1394_ON); e != DC1394_SUCCESS) {
      std::string msg = dc_error("dc1394: camera " + guid_text(c->guid) + ": cannot start transmission", e);
      (void)fail(msg);
      return Status::error(std::move(msg));
    }
    c->transmitting = true;
  }
  health_.set(hal::SourceState::Running);
  return Status::ok();
}

void Dc1394Source::stop() noexcept {
  if (!health_.change(hal::SourceState::Running, hal::SourceState::Stopped)) return;
  for (auto& c : cams_) {
    if (!c || !c->transmitting) continue;
    (void)dc_.video_set_transmission(c->cam, DC1394_OFF);
    c->transmitting = false;
  }
}

// Waits for the camera's fd, then takes every frame queued and keeps the
// newest (the older ones go back to the ring, counted as stale): a camera
// thread that fell behind resumes with the present, not a backlog.
hal::GrabStatus Dc1394Source::newest(Camera& c, dc1394video_frame_t*& frame) noexcept {
  frame = nullptr;
  pollfd p{c.fd, POLLIN, 0};
  const int r = ::poll(&p, 1, opts_.grab_timeout_ms);
  if (r < 0) {
    if (errno == EINTR) return hal::GrabStatus::Timeout;
    return fail(std::string("dc1394: waiting for camera ") + guid_text(c.guid) + ": " +
                std::error_code(errno, std::generic_category()).message());
  }
  if (r == 0) return hal::GrabStatus::Timeout;
  if ((p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0)
    return fail("dc1394: camera " + guid_text(c.guid) + " is gone (unplugged, or a bus reset)");
  const double period_us = 1e6 / opts_.fps;
  for (int i = 0; i <= opts_.dma_buffers; ++i) {
    dc1394video_frame_t* next = nullptr;
    if (dc1394error_t e = dc_.capture_dequeue(c.cam, DC1394_CAPTURE_POLICY_POLL, &next); e != DC1394_SUCCESS) {
      if (frame != nullptr) (void)dc_.capture_enqueue(c.cam, frame);
      frame = nullptr;
      return fail(dc_error("dc1394: camera " + guid_text(c.guid) + ": capture failed", e) +
                  ": unplugged, or a bus reset?");
    }
    if (next == nullptr) break;
    // A gap of n periods between capture times: n - 1 frames the kernel
    // had no free DMA buffer for.
    std::uint64_t advance = 1;
    if (c.last_stamp_us != 0 && next->timestamp > c.last_stamp_us) {
      const auto n = static_cast<std::uint64_t>(std::llround(static_cast<double>(next->timestamp - c.last_stamp_us) /
                                                             period_us));
      if (n > 1) {
        dropped_.fetch_add(n - 1, std::memory_order_relaxed);
        advance = n;
      }
    }
    c.frames += advance;
    c.last_stamp_us = next->timestamp;
    if (frame != nullptr) {
      (void)dc_.capture_enqueue(c.cam, frame);
      stale_.fetch_add(1, std::memory_order_relaxed);
    }
    frame = next;
  }
  if (frame == nullptr) return hal::GrabStatus::Timeout;
  if (dc_.capture_is_frame_corrupt(c.cam, frame) == DC1394_TRUE) {
    (void)dc_.capture_enqueue(c.cam, frame);
    frame = nullptr;
    corrupt_.fetch_add(1, std::memory_order_relaxed);
    return hal::GrabStatus::Timeout;
  }
  return hal::GrabStatus::Ok;
}

// Once per source, on the thread that captures (a system call or two, at the
// first frame only).
void Dc1394Source::take_realtime() noexcept {
  rt_tried_ = true;
  int policy = SCHED_OTHER;
  sched_param param{};
  if (pthread_getschedparam(pthread_self(), &policy, &param) == 0 && (policy == SCHED_FIFO || policy == SCHED_RR)) {
    capture_rt_.store(1, std::memory_order_relaxed);
    return;
  }
  if (opts_.capture_priority <= 0) return;
  realtime::ThreadRtConfig c;
  c.enable_fifo = true;
  c.priority = opts_.capture_priority;
  capture_rt_.store(realtime::apply_thread_rt(c) ? 1 : -1, std::memory_order_relaxed);
}

hal::GrabStatus Dc1394Source::grab(hal::StereoFrame& out) noexcept {
  if (!rt_tried_) take_realtime();
  switch (state()) {
    case hal::SourceState::Running: break;
    case hal::SourceState::Failed: return hal::GrabStatus::Error;
    case hal::SourceState::Stopped: return hal::GrabStatus::Timeout;
    case hal::SourceState::EndOfStream: return hal::GrabStatus::EndOfStream;
    case hal::SourceState::Closed:
    case hal::SourceState::Open: return fail("dc1394: grab() before start()");
  }
  return opts_.layout == Dc1394Options::Layout::Bumblebee2 ? grab_bumblebee(out) : grab_pair(out);
}

namespace {

// The frame has the configured size and holds all of its rows.
bool frame_fits(const dc1394video_frame_t& f, cv::Size sensor, std::uint32_t bytes_per_pixel) noexcept {
  const auto w = static_cast<std::uint32_t>(sensor.width), h = static_cast<std::uint32_t>(sensor.height);
  return f.image != nullptr && f.size[0] == w && f.size[1] == h && f.stride >= w * bytes_per_pixel &&
         static_cast<std::uint64_t>(f.image_bytes) >=
             static_cast<std::uint64_t>(f.stride) * (h - 1) + static_cast<std::uint64_t>(w) * bytes_per_pixel;
}

std::string frame_text(const dc1394video_frame_t& f) {
  return std::to_string(f.size[0]) + "x" + std::to_string(f.size[1]) + " frame of " + std::to_string(f.image_bytes) +
         " bytes";
}

}  // namespace

hal::GrabStatus Dc1394Source::grab_bumblebee(hal::StereoFrame& out) noexcept {
  Camera& c = *cams_[0];
  dc1394video_frame_t* f = nullptr;
  if (const hal::GrabStatus g = newest(c, f); g != hal::GrabStatus::Ok) return g;
  if (!frame_fits(*f, opts_.sensor_size, 2)) {
    std::string msg = "dc1394: camera " + guid_text(c.guid) + " sent a " + frame_text(*f) + ", configured for " +
                      size_text(opts_.sensor_size) + " at 16 bits per pixel";
    (void)dc_.capture_enqueue(c.cam, f);
    return fail(std::move(msg));
  }
  try {
    raw_.convert_interleaved(f->image, f->stride, opts_.left_byte, out.left, out.right);
  } catch (const cv::Exception& e) {
    (void)dc_.capture_enqueue(c.cam, f);
    return fail(std::string("dc1394: conversion failed: ") + hal::opencv_error(e));
  }
  const std::uint64_t stamp = f->timestamp;
  (void)dc_.capture_enqueue(c.cam, f);
  sequence_ = c.frames;
  finish(out, stamp);
  return hal::GrabStatus::Ok;
}

// Newest from each camera; while their capture times are more than half a
// period apart the older one is not this pair's: it goes back, and that
// camera's next frame is awaited (at most a few times per grab).
hal::GrabStatus Dc1394Source::grab_pair(hal::StereoFrame& out) noexcept {
  dc1394video_frame_t* f[2] = {nullptr, nullptr};
  const auto release = [&] {
    for (int k = 0; k < 2; ++k)
      if (f[k] != nullptr) (void)dc_.capture_enqueue(cams_[k]->cam, f[k]);
  };
  for (int k = 0; k < 2; ++k) {
    if (const hal::GrabStatus g = newest(*cams_[k], f[k]); g != hal::GrabStatus::Ok) {
      release();
      return g;
    }
  }
  const double half_period_us = 0.5e6 / opts_.fps;
  for (int attempt = 0;; ++attempt) {
    const double dt = static_cast<double>(f[0]->timestamp) - static_cast<double>(f[1]->timestamp);
    if (std::abs(dt) <= half_period_us) break;
    const int older = dt < 0 ? 0 : 1;
    (void)dc_.capture_enqueue(cams_[older]->cam, f[older]);
    f[older] = nullptr;
    unpaired_.fetch_add(1, std::memory_order_relaxed);
    if (attempt == 2) {
      release();
      return hal::GrabStatus::Timeout;
    }
    if (const hal::GrabStatus g = newest(*cams_[older], f[older]); g != hal::GrabStatus::Ok) {
      release();
      return g;
    }
  }
  for (int k = 0; k < 2; ++k) {
    if (!frame_fits(*f[k], opts_.sensor_size, 1)) {
      std::string msg = "dc1394: camera " + guid_text(cams_[k]->guid) + " sent a " + frame_text(*f[k]) +
                        ", configured for " + size_text(opts_.sensor_size) + " at 8 bits per pixel";
      release();
      return fail(std::move(msg));
    }
  }
  if (f[0]->stride != f[1]->stride) {
    release();
    return fail("dc1394: the pair's cameras send rows of different strides");
  }
  try {
    raw_.convert_planes(f[0]->image, f[1]->image, f[0]->stride, out.left, out.right);
  } catch (const cv::Exception& e) {
    release();
    return fail(std::string("dc1394: conversion failed: ") + hal::opencv_error(e));
  }
  const std::uint64_t stamp = f[1]->timestamp;  // the reference (right) image's
  release();
  sequence_ = cams_[0]->frames;
  finish(out, stamp);
  return hal::GrabStatus::Ok;
}

void Dc1394Source::finish(hal::StereoFrame& out, std::uint64_t stamp_us) noexcept {
  out.sequence = sequence_;
  // libdc1394 stamps frames with the wall-clock time they were captured into
  // the ring (microseconds).
  out.capture = hal::arrived_at_wall(static_cast<std::int64_t>(stamp_us) * 1000);
  out.source_id = opts_.source_id;
  out.truth.valid = false;
  out.truth.count = 0;
}

std::size_t Dc1394Source::report_counters(std::span<hal::Counter> out) const noexcept {
  const auto r = [](const std::atomic<std::uint64_t>& v) { return v.load(std::memory_order_relaxed); };
  return hal::put_counters(out,
                           {{"dropped_frames", r(dropped_)},
                            {"stale_frames", r(stale_)},
                            {"corrupt_frames", r(corrupt_)},
                            {"unpaired_frames", r(unpaired_)},
                            {"reopens", r(reopens_)},
                            {"capture_realtime", capture_rt_.load(std::memory_order_relaxed) > 0 ? 1u : 0u},
                            {"capture_realtime_refused", capture_rt_.load(std::memory_order_relaxed) < 0 ? 1u : 0u}});
}

}  // namespace rapport::drivers
