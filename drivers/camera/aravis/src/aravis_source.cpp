#include "rapport/drivers/camera/aravis/aravis_source.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <cstring>

extern "C" {
#include <arv.h>
}

#include "rapport/drivers/camera/aravis/stereo_unpack.hpp"
#include "rapport/hal/opencv_error.hpp"
#include "rapport/realtime/rt_setup.hpp"

namespace rapport::drivers {

namespace {

constexpr std::uint16_t kGvcpPort = 3956;

// Takes ownership of `err`.
std::string take_error(GError* err, const std::string& what) {
  std::string msg = what;
  if (err != nullptr) {
    msg += ": ";
    msg += err->message;
    g_error_free(err);
  }
  return msg;
}

bool is_ipv4(const std::string& s) {
  in_addr a{};
  return inet_pton(AF_INET, s.c_str(), &a) == 1;
}

// The local address the kernel would use to reach `camera`: connect() on a
// UDP socket only consults the routing table, nothing is sent.
std::string route_source(const std::string& camera) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return {};
  sockaddr_in dst{};
  dst.sin_family = AF_INET;
  dst.sin_port = htons(kGvcpPort);
  inet_pton(AF_INET, camera.c_str(), &dst.sin_addr);
  sockaddr_in src{};
  socklen_t len = sizeof src;
  std::string out;
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&dst), sizeof dst) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&src), &len) == 0) {
    char text[INET_ADDRSTRLEN] = {};
    if (inet_ntop(AF_INET, &src.sin_addr, text, sizeof text) != nullptr) out = text;
  }
  ::close(fd);
  return out;
}

std::string size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

}  // namespace

struct AravisSource::Impl {
  ArvCamera* camera = nullptr;
  ArvStream* stream = nullptr;
  gulong lost_handler = 0;
  guint32 pixel_format = 0;  // ArvPixelFormat as read back from the camera
  PixelCode code = PixelCode::Mono8;
  std::size_t image_bytes = 0;
  bool acquiring = false;
  std::atomic<bool> control_lost{false};
  FrameIdUnwrapper ids;
  int stream_priority = 0;
  // Aravis' statistics as of the last grab() (the camera thread reads them,
  // STATUS from another thread reads these); relaxed: counters only.
  std::atomic<std::uint64_t> completed{0}, failures{0}, underruns{0}, resent{0}, missing{0};
  std::atomic<int> stream_rt{0};

  // Emitted from Aravis' heartbeat thread.
  static void on_control_lost(ArvDevice* /*device*/, gpointer self) {
    static_cast<Impl*>(self)->control_lost.store(true, std::memory_order_release);
  }

  // Called on Aravis' stream thread; INIT once when it starts.
  static void on_stream_event(void* self, ArvStreamCallbackType type, ArvBuffer* /*buffer*/) {
    if (type != ARV_STREAM_CALLBACK_TYPE_INIT) return;
    Impl& a = *static_cast<Impl*>(self);
    (void)realtime::set_thread_name("rapport-gvsp");
    if (a.stream_priority <= 0) return;
    realtime::ThreadRtConfig c;
    c.enable_fifo = true;
    c.priority = a.stream_priority;
    a.stream_rt.store(realtime::apply_thread_rt(c) ? 1 : -1, std::memory_order_relaxed);
  }

  void read_statistics() noexcept {
    guint64 n_completed = 0, n_failures = 0, n_underruns = 0;
    arv_stream_get_statistics(stream, &n_completed, &n_failures, &n_underruns);
    completed.store(n_completed, std::memory_order_relaxed);
    failures.store(n_failures, std::memory_order_relaxed);
    underruns.store(n_underruns, std::memory_order_relaxed);
    if (ARV_IS_GV_STREAM(stream)) {
      guint64 n_resent = 0, n_missing = 0;
      arv_gv_stream_get_statistics(ARV_GV_STREAM(stream), &n_resent, &n_missing);
      resent.store(n_resent, std::memory_order_relaxed);
      missing.store(n_missing, std::memory_order_relaxed);
    }
  }
};

std::uint64_t FrameIdUnwrapper::next(std::uint64_t id, std::uint64_t& missed) noexcept {
  missed = 0;
  if (!have_last_) {
    have_last_ = true;
    last_raw_ = id;
    last_wide_ = id;
    return id;
  }
  std::uint64_t delta = 1;
  if (id > last_raw_) {
    delta = id - last_raw_;
  } else if (last_raw_ <= 0xffff && id <= 0xffff && last_raw_ - id > 0x8000) {
    delta = (0xffff - last_raw_) + id;  // 16-bit wrap; 0 is never a block id
  }
  // Anything else (same or earlier id: the camera restarted) counts as the
  // next frame, so sequence numbers still increase.
  missed = delta - 1;
  last_raw_ = id;
  last_wide_ += delta;
  return last_wide_;
}

AravisSource::AravisSource(AravisOptions opts) : opts_(std::move(opts)), impl_(std::make_unique<Impl>()) {}

AravisSource::~AravisSource() { close_camera(); }

void AravisSource::close_camera() noexcept {
  Impl& a = *impl_;
  if (a.camera != nullptr && a.acquiring) arv_camera_stop_acquisition(a.camera, nullptr);
  a.acquiring = false;
  if (a.camera != nullptr && a.lost_handler != 0)
    g_signal_handler_disconnect(arv_camera_get_device(a.camera), a.lost_handler);
  a.lost_handler = 0;
  // The stream owns the buffers pushed into it and frees them.
  if (a.stream != nullptr) g_object_unref(a.stream);
  a.stream = nullptr;
  // Dropping the last reference to the device gives up control of the camera.
  if (a.camera != nullptr) g_object_unref(a.camera);
  a.camera = nullptr;
  a.control_lost.store(false, std::memory_order_release);
}

std::string AravisSource::last_error() const { return health_.last_error(); }

Status AravisSource::open() {
  close_camera();
  auto failed = [this](std::string msg) {
    close_camera();
    (void)health_.fail(msg);
    return Status::error(std::move(msg));
  };
  Impl& a = *impl_;
  const cv::Size eye = opts_.frame_size;
  if (eye.width <= 0 || eye.height <= 0) return failed("aravis: frame size must be positive");
  if (!parse_pixel_code(opts_.pixel_format, a.code))
    return failed("aravis: unsupported pixel format '" + opts_.pixel_format + "'");
  if (is_bayer(a.code) &&
      (opts_.layout != AravisOptions::Layout::SideBySide || eye.width % 2 != 0 || eye.height % 2 != 0))
    return failed("aravis: Bayer formats need the side-by-side layout and an even frame size");
  if (opts_.buffer_count < 2) return failed("aravis: buffer_count must be at least 2");

  // Calibration first: no point in taking the camera without it.
  auto calib = hal::StereoCalibration::for_camera(opts_.calibration_path, eye);
  if (!calib) return failed("aravis: " + calib.message());
  calib_ = calib.value();

  GError* err = nullptr;
  const std::string who = opts_.camera.empty() ? "the first camera found" : "'" + opts_.camera + "'";
  if (is_ipv4(opts_.camera)) {
    // Direct: GVCP to that address only, no broadcast discovery.
    const std::string local = opts_.interface_address.empty() ? route_source(opts_.camera) : opts_.interface_address;
    if (local.empty() || !is_ipv4(local)) return failed("aravis: no local IPv4 address to reach " + who);
    GInetAddress* iface = g_inet_address_new_from_string(local.c_str());
    GInetAddress* device = g_inet_address_new_from_string(opts_.camera.c_str());
    ArvDevice* dev = arv_gv_device_new(iface, device, &err);
    g_object_unref(iface);
    g_object_unref(device);
    if (dev == nullptr) return failed(take_error(err, "aravis: cannot connect to " + who));
    a.camera = arv_camera_new_with_device(dev, &err);
    g_object_unref(dev);  // the camera holds its own reference
  } else {
    a.camera = arv_camera_new(opts_.camera.empty() ? nullptr : opts_.camera.c_str(), &err);
  }
  if (a.camera == nullptr) return failed(take_error(err, "aravis: cannot open camera " + who));
  if (const char* id = arv_camera_get_device_id(a.camera, nullptr)) device_id_ = id;

  arv_camera_set_pixel_format_from_string(a.camera, opts_.pixel_format.c_str(), &err);
  if (err != nullptr)
    return failed(take_error(err, "aravis: " + who + ": cannot set PixelFormat " + opts_.pixel_format));
  a.pixel_format = arv_camera_get_pixel_format(a.camera, &err);
  if (err != nullptr) return failed(take_error(err, "aravis: " + who + ": cannot read PixelFormat"));

  region_ = stereo_region(eye, opts_.layout);
  arv_camera_set_region(a.camera, 0, 0, region_.width, region_.height, &err);
  if (err != nullptr) g_clear_error(&err);  // fixed-size sensors: accepted if already right
  gint x = 0, y = 0, w = 0, h = 0;
  arv_camera_get_region(a.camera, &x, &y, &w, &h, &err);
  if (err != nullptr) return failed(take_error(err, "aravis: " + who + ": cannot read the region"));
  if (w != region_.width || h != region_.height)
    return failed("aravis: " + who + " delivers " + size_text(w, h) + ", the stereo layout needs " +
                  size_text(region_.width, region_.height));

  if (opts_.fps > 0) {
    arv_camera_set_frame_rate(a.camera, opts_.fps, &err);
    if (err != nullptr) return failed(take_error(err, "aravis: " + who + ": cannot set the frame rate"));
  }
  const double fps = arv_camera_get_frame_rate(a.camera, &err);
  if (err != nullptr) g_clear_error(&err);  // no AcquisitionFrameRate: keep the request
  fps_ = fps > 0 ? fps : (opts_.fps > 0 ? opts_.fps : 15.0);
  if (opts_.packet_size > 0 && arv_camera_is_gv_device(a.camera)) {
    arv_camera_gv_set_packet_size(a.camera, opts_.packet_size, &err);
    if (err != nullptr) return failed(take_error(err, "aravis: " + who + ": cannot set the packet size"));
  }
  arv_camera_set_acquisition_mode(a.camera, ARV_ACQUISITION_MODE_CONTINUOUS, &err);
  if (err != nullptr) return failed(take_error(err, "aravis: " + who + ": cannot set continuous acquisition"));

  a.image_bytes = static_cast<std::size_t>(region_.area()) * static_cast<std::size_t>(bytes_per_pixel(a.code));
  const guint payload = arv_camera_get_payload(a.camera, &err);
  if (err != nullptr) return failed(take_error(err, "aravis: " + who + ": cannot read the payload size"));
  if (payload < a.image_bytes)
    return failed("aravis: " + who + " payload " + std::to_string(payload) + " bytes is smaller than a " +
                  size_text(region_.width, region_.height) + " " + opts_.pixel_format + " image");

  a.stream_priority = opts_.stream_priority;
  a.stream_rt.store(0, std::memory_order_relaxed);
  a.stream = arv_camera_create_stream(a.camera, &Impl::on_stream_event, &a, &err);
  if (a.stream == nullptr) return failed(take_error(err, "aravis: " + who + ": cannot create the stream"));
  for (int i = 0; i < opts_.buffer_count; ++i) arv_stream_push_buffer(a.stream, arv_buffer_new(payload, nullptr));

  a.lost_handler = g_signal_connect_data(arv_camera_get_device(a.camera), "control-lost",
                                         reinterpret_cast<GCallback>(&Impl::on_control_lost), &a, nullptr,
                                         static_cast<GConnectFlags>(0));
  health_.clear_error();
  health_.set(hal::SourceState::Open);
  return Status::ok();
}

Status AravisSource::start() {
  const hal::SourceState s = state();
  if (s == hal::SourceState::Running) return Status::ok();
  if (s != hal::SourceState::Open && s != hal::SourceState::Stopped)
    return Status::error(std::string("aravis: cannot start while ") + hal::to_string(s));
  Impl& a = *impl_;
  // Frames left from before a stop() are stale: recycle them.
  while (ArvBuffer* b = arv_stream_try_pop_buffer(a.stream)) arv_stream_push_buffer(a.stream, b);
  GError* err = nullptr;
  arv_camera_start_acquisition(a.camera, &err);
  if (err != nullptr) {
    std::string msg = take_error(err, "aravis: cannot start acquisition");
    (void)health_.fail(msg);
    return Status::error(std::move(msg));
  }
  a.acquiring = true;
  health_.set(hal::SourceState::Running);
  return Status::ok();
}

void AravisSource::stop() noexcept {
  if (!health_.change(hal::SourceState::Running, hal::SourceState::Stopped)) return;
  Impl& a = *impl_;
  if (a.camera != nullptr && a.acquiring) arv_camera_stop_acquisition(a.camera, nullptr);
  a.acquiring = false;
}

hal::GrabStatus AravisSource::grab(hal::StereoFrame& out) noexcept {
  switch (state()) {
    case hal::SourceState::Running: break;
    case hal::SourceState::Failed: return hal::GrabStatus::Error;
    case hal::SourceState::Stopped: return hal::GrabStatus::Timeout;
    case hal::SourceState::EndOfStream: return hal::GrabStatus::EndOfStream;
    case hal::SourceState::Closed:
    case hal::SourceState::Open: return health_.fail("aravis: grab() before start()");
  }
  Impl& a = *impl_;
  if (a.control_lost.load(std::memory_order_acquire))
    return health_.fail("aravis: lost control of camera '" + device_id_ + "' (no heartbeat reply)");

  const auto timeout_us = static_cast<guint64>(opts_.grab_timeout_ms) * 1000u;
  ArvBuffer* b = arv_stream_timeout_pop_buffer(a.stream, timeout_us);
  if (b == nullptr) {
    if (a.control_lost.load(std::memory_order_acquire))
      return health_.fail("aravis: lost control of camera '" + device_id_ + "' (no heartbeat reply)");
    return hal::GrabStatus::Timeout;
  }
  // From here on the buffer goes back to the stream on every path.
  a.read_statistics();
  if (arv_buffer_get_status(b) != ARV_BUFFER_STATUS_SUCCESS) {
    incomplete_.fetch_add(1, std::memory_order_relaxed);
    arv_stream_push_buffer(a.stream, b);
    return hal::GrabStatus::Timeout;
  }
  std::size_t size = 0;
  const auto* data = static_cast<const unsigned char*>(arv_buffer_get_data(b, &size));
  const int w = arv_buffer_get_image_width(b), h = arv_buffer_get_image_height(b);
  if (arv_buffer_get_payload_type(b) != ARV_BUFFER_PAYLOAD_TYPE_IMAGE || w != region_.width || h != region_.height ||
      arv_buffer_get_image_pixel_format(b) != a.pixel_format || data == nullptr || size < a.image_bytes) {
    arv_stream_push_buffer(a.stream, b);
    return health_.fail("aravis: camera '" + device_id_ + "' sent a " + size_text(w, h) + " buffer of " +
                        std::to_string(size) + " bytes, configured for " + size_text(region_.width, region_.height) +
                        " " + opts_.pixel_format);
  }
  try {
    unpack_stereo(data, opts_.frame_size, opts_.layout, a.code, out.left, out.right);
  } catch (const cv::Exception& e) {
    arv_stream_push_buffer(a.stream, b);
    return health_.fail(std::string("aravis: conversion failed: ") + hal::opencv_error(e));
  }
  std::uint64_t missed = 0;
  out.sequence = a.ids.next(arv_buffer_get_frame_id(b), missed);
  missed_.fetch_add(missed, std::memory_order_relaxed);
  // Aravis stamps buffers with CLOCK_REALTIME at arrival (not the end of
  // conversion).
  out.capture = hal::arrived_at_wall(static_cast<std::int64_t>(arv_buffer_get_system_timestamp(b)));
  arv_stream_push_buffer(a.stream, b);

  out.source_id = opts_.source_id;
  out.truth.valid = false;
  out.truth.count = 0;
  return hal::GrabStatus::Ok;
}

std::size_t AravisSource::report_counters(std::span<hal::Counter> out) const noexcept {
  const Impl& a = *impl_;
  const auto r = [](const std::atomic<std::uint64_t>& v) { return v.load(std::memory_order_relaxed); };
  const int rt = a.stream_rt.load(std::memory_order_relaxed);
  return hal::put_counters(out, {{"missed_frames", r(missed_)},
                                 {"incomplete_buffers", r(incomplete_)},
                                 {"completed_buffers", r(a.completed)},
                                 {"failures", r(a.failures)},
                                 {"underruns", r(a.underruns)},
                                 {"resent_packets", r(a.resent)},
                                 {"missing_packets", r(a.missing)},
                                 {"stream_realtime", rt > 0 ? 1u : 0u},
                                 {"stream_realtime_refused", rt < 0 ? 1u : 0u}});
}

}  // namespace rapport::drivers
