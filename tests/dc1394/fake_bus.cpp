#include "fake_bus.hpp"

#include <fcntl.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>

namespace rapport::drivers::testing {

namespace {

std::int64_t wall_us() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

enum class Slot : std::uint8_t { Free, Filled, Taken };

// The context handed out: the fake has one bus, so any non-null pointer.
char g_context_token;

}  // namespace

struct FakeBus::Camera {
  FakeCameraSpec spec;
  std::mutex m;  // everything below
  FakeCameraSeen seen;
  dc1394camera_t handle{};  // the driver's pointer to this camera
  bool plugged = true;
  bool open = false;
  // The DMA ring, filled round-robin as the kernel does.
  std::vector<std::vector<std::uint8_t>> images;
  std::vector<dc1394video_frame_t> frames;
  std::vector<Slot> slots;
  std::vector<bool> corrupt;
  std::size_t fill_at = 0, read_at = 0;
  int fd = -1;
  std::uint64_t index = 0, sent = 0, dropped = 0;
  bool fail_dequeue = false, wrong_size = false, corrupt_next = false;
  int stall = 0;
  // The transmitting thread.
  std::thread dma;
  bool run = false;
  std::condition_variable wake;

  void start_dma() {
    if (run) return;
    run = true;
    index = 0;
    seen.transmitting = true;
    dma = std::thread([this] { dma_loop(); });
  }
  // With `lock` held; released while joining.
  void stop_dma(std::unique_lock<std::mutex>& lock) {
    if (!run) return;
    run = false;
    seen.transmitting = false;
    wake.notify_all();
    std::thread t = std::move(dma);
    lock.unlock();
    t.join();
    lock.lock();
  }
  void dma_loop() {
    const auto period = std::chrono::duration<double>(1.0 / spec.fps);
    const auto start = std::chrono::steady_clock::now();
    const std::int64_t t0 = wall_us();
    std::unique_lock lock(m);
    for (std::uint64_t k = 1; run; ++k) {
      const auto due = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(period * k);
      if (wake.wait_until(lock, due, [this] { return !run; })) break;
      const std::uint64_t i = index++;
      const auto stamp = static_cast<std::uint64_t>(
          t0 + static_cast<std::int64_t>(std::llround(static_cast<double>(k) * 1e6 / spec.fps)) + spec.stamp_offset_us);
      if (stall > 0 || slots.empty() || slots[fill_at] != Slot::Free) {
        stall = std::max(0, stall - 1);
        ++dropped;
        continue;
      }
      const std::size_t s = fill_at;
      fill_at = (fill_at + 1) % slots.size();
      dc1394video_frame_t& f = frames[s];
      f.size[0] = static_cast<std::uint32_t>(wrong_size ? spec.size.width / 2 : spec.size.width);
      f.size[1] = static_cast<std::uint32_t>(spec.size.height);
      wrong_size = false;
      f.timestamp = stamp;
      corrupt[s] = corrupt_next;
      corrupt_next = false;
      if (spec.fill) spec.fill(i, f.image, f.stride);
      slots[s] = Slot::Filled;
      ++sent;
      const std::uint64_t one = 1;
      (void)::write(fd, &one, sizeof one);
    }
  }
  void setup_ring(std::uint32_t n) {
    const auto stride = static_cast<std::size_t>(spec.size.width) * static_cast<std::size_t>(spec.bytes_per_pixel);
    const std::size_t bytes = stride * static_cast<std::size_t>(spec.size.height);
    images.assign(n, std::vector<std::uint8_t>(bytes, 0));
    frames.assign(n, dc1394video_frame_t{});
    slots.assign(n, Slot::Free);
    corrupt.assign(n, false);
    for (std::uint32_t i = 0; i < n; ++i) {
      dc1394video_frame_t& f = frames[i];
      f.image = images[i].data();
      f.stride = static_cast<std::uint32_t>(stride);
      f.image_bytes = static_cast<std::uint32_t>(bytes);
      f.total_bytes = bytes;
      f.allocated_image_bytes = bytes;
      f.data_depth = 8;
      f.camera = &handle;
      f.id = i;
      f.video_mode = seen.mode;
      f.color_coding = seen.coding;
    }
    fill_at = read_at = 0;
    fd = ::eventfd(0, EFD_SEMAPHORE | EFD_NONBLOCK | EFD_CLOEXEC);
  }
  void teardown_ring(std::unique_lock<std::mutex>& lock) {
    stop_dma(lock);
    if (fd >= 0) ::close(fd);
    fd = -1;
    images.clear();
    frames.clear();
    slots.clear();
    corrupt.clear();
  }
};

namespace {

FakeBus::Camera* camera_of(dc1394camera_t* handle);

dc1394_t* fake_new() { return reinterpret_cast<dc1394_t*>(&g_context_token); }
void fake_free(dc1394_t*) {}

dc1394error_t fake_enumerate(dc1394_t*, dc1394camera_list_t** list);
void fake_free_list(dc1394camera_list_t* list) {
  delete[] list->ids;
  delete list;
}
dc1394camera_t* fake_camera_new(dc1394_t*, uint64_t guid);
void fake_camera_free(dc1394camera_t* handle) {
  FakeBus::Camera* c = camera_of(handle);
  if (c == nullptr) return;
  std::unique_lock lock(c->m);
  c->teardown_ring(lock);
  c->open = false;
}

template <typename F>
dc1394error_t with_camera(dc1394camera_t* handle, F&& f) {
  FakeBus::Camera* c = camera_of(handle);
  if (c == nullptr) return DC1394_CAMERA_NOT_INITIALIZED;
  std::unique_lock lock(c->m);
  if (!c->plugged) return DC1394_FAILURE;
  return f(*c, lock);
}

dc1394error_t fake_operation_mode(dc1394camera_t* h, dc1394operation_mode_t mode) {
  return with_camera(h, [&](FakeBus::Camera& c, auto&) {
    c.seen.operation_mode = mode;
    return DC1394_SUCCESS;
  });
}
dc1394error_t fake_iso_speed(dc1394camera_t* h, dc1394speed_t speed) {
  return with_camera(h, [&](FakeBus::Camera& c, auto&) {
    if (speed >= DC1394_ISO_SPEED_800 && c.seen.operation_mode != DC1394_OPERATION_MODE_1394B)
      return DC1394_INVALID_ISO_SPEED;
    c.seen.iso_speed = speed;
    return DC1394_SUCCESS;
  });
}
dc1394error_t fake_set_mode(dc1394camera_t* h, dc1394video_mode_t mode) {
  return with_camera(h, [&](FakeBus::Camera& c, auto&) {
    c.seen.mode = mode;
    return DC1394_SUCCESS;
  });
}
dc1394error_t fake_set_framerate(dc1394camera_t* h, dc1394framerate_t rate) {
  return with_camera(h, [&](FakeBus::Camera& c, auto&) {
    c.seen.frame_rate = static_cast<float>(1.875 * std::pow(2.0, rate - DC1394_FRAMERATE_MIN));
    return DC1394_SUCCESS;
  });
}
dc1394error_t fake_set_roi(dc1394camera_t* h, dc1394video_mode_t mode, dc1394color_coding_t coding, int32_t, int32_t,
                           int32_t, int32_t width, int32_t height) {
  return with_camera(h, [&](FakeBus::Camera& c, auto&) {
    if (mode != c.seen.mode) return DC1394_INVALID_VIDEO_MODE;
    c.seen.coding = coding;
    c.seen.roi_width = width;
    c.seen.roi_height = height;
    return DC1394_SUCCESS;
  });
}
dc1394error_t fake_feature_power(dc1394camera_t* h, dc1394feature_t, dc1394switch_t) {
  return with_camera(h, [](FakeBus::Camera&, auto&) { return DC1394_SUCCESS; });
}
dc1394error_t fake_feature_absolute_value(dc1394camera_t* h, dc1394feature_t feature, float value) {
  return with_camera(h, [&](FakeBus::Camera& c, auto&) {
    if (feature == DC1394_FEATURE_FRAME_RATE) c.seen.frame_rate = value;
    return DC1394_SUCCESS;
  });
}
dc1394error_t fake_registers(dc1394camera_t* h, uint64_t offset, uint32_t* value, uint32_t count) {
  return with_camera(h, [&](FakeBus::Camera& c, auto&) {
    if (offset != 0x1040 || count != 1 || !c.spec.has_bayer_register) return DC1394_FAILURE;
    *value = c.spec.bayer_register;
    return DC1394_SUCCESS;
  });
}
dc1394error_t fake_capture_setup(dc1394camera_t* h, uint32_t n, uint32_t) {
  return with_camera(h, [&](FakeBus::Camera& c, auto&) {
    if (c.fd >= 0) return DC1394_CAPTURE_IS_RUNNING;
    c.seen.dma_buffers = n;
    c.setup_ring(n);
    return DC1394_SUCCESS;
  });
}
dc1394error_t fake_capture_stop(dc1394camera_t* h) {
  FakeBus::Camera* c = camera_of(h);
  if (c == nullptr) return DC1394_CAMERA_NOT_INITIALIZED;
  std::unique_lock lock(c->m);
  c->teardown_ring(lock);
  return DC1394_SUCCESS;
}
dc1394error_t fake_transmission(dc1394camera_t* h, dc1394switch_t on) {
  return with_camera(h, [&](FakeBus::Camera& c, std::unique_lock<std::mutex>& lock) {
    if (on == DC1394_ON) c.start_dma();
    else c.stop_dma(lock);
    return DC1394_SUCCESS;
  });
}
int fake_fileno(dc1394camera_t* h) {
  FakeBus::Camera* c = camera_of(h);
  if (c == nullptr) return -1;
  std::lock_guard lock(c->m);
  return c->fd;
}
dc1394error_t fake_dequeue(dc1394camera_t* h, dc1394capture_policy_t, dc1394video_frame_t** frame) {
  return with_camera(h, [&](FakeBus::Camera& c, auto&) {
    *frame = nullptr;
    if (c.fail_dequeue) {
      c.fail_dequeue = false;
      return DC1394_FAILURE;
    }
    if (c.slots.empty()) return DC1394_CAPTURE_IS_NOT_SET;
    std::uint64_t n = 0;
    if (::read(c.fd, &n, sizeof n) != static_cast<ssize_t>(sizeof n)) return DC1394_SUCCESS;  // none filled
    c.slots[c.read_at] = Slot::Taken;
    *frame = &c.frames[c.read_at];
    c.read_at = (c.read_at + 1) % c.slots.size();
    return DC1394_SUCCESS;
  });
}
dc1394error_t fake_enqueue(dc1394camera_t* h, dc1394video_frame_t* frame) {
  FakeBus::Camera* c = camera_of(h);
  if (c == nullptr) return DC1394_CAMERA_NOT_INITIALIZED;
  std::lock_guard lock(c->m);
  if (frame->id >= c->slots.size() || c->slots[frame->id] != Slot::Taken) return DC1394_FAILURE;
  c->slots[frame->id] = Slot::Free;
  return DC1394_SUCCESS;
}
dc1394bool_t fake_is_corrupt(dc1394camera_t* h, dc1394video_frame_t* frame) {
  FakeBus::Camera* c = camera_of(h);
  if (c == nullptr) return DC1394_FALSE;
  std::lock_guard lock(c->m);
  return frame->id < c->corrupt.size() && c->corrupt[frame->id] ? DC1394_TRUE : DC1394_FALSE;
}

const Dc1394Calls kFakeCalls{
    &fake_new,
    &fake_free,
    &fake_enumerate,
    &fake_free_list,
    &fake_camera_new,
    &fake_camera_free,
    &fake_operation_mode,
    &fake_iso_speed,
    &fake_set_mode,
    &fake_set_framerate,
    &fake_set_roi,
    &fake_feature_power,
    &fake_feature_power,
    &fake_feature_absolute_value,
    &fake_registers,
    &fake_capture_setup,
    &fake_capture_stop,
    &fake_transmission,
    &fake_fileno,
    &fake_dequeue,
    &fake_enqueue,
    &fake_is_corrupt,
};

}  // namespace

FakeBus& FakeBus::instance() {
  static FakeBus bus;
  return bus;
}

const Dc1394Calls& FakeBus::calls() const noexcept { return kFakeCalls; }

FakeBus::Camera* FakeBus::find_handle(const dc1394camera_t* handle) const {
  std::lock_guard lock(mutex_);
  for (const auto& c : cameras_)
    if (&c->handle == handle) return c.get();
  return nullptr;
}

FakeBus::Camera* FakeBus::find(std::uint64_t guid) const {
  std::lock_guard lock(mutex_);
  for (const auto& c : cameras_)
    if (c->spec.guid == guid) return c.get();
  return nullptr;
}

void FakeBus::reset() {
  std::vector<std::unique_ptr<Camera>> old;
  {
    std::lock_guard lock(mutex_);
    old.swap(cameras_);
  }
  for (auto& c : old) {
    std::unique_lock lock(c->m);
    c->teardown_ring(lock);
  }
}

void FakeBus::add(FakeCameraSpec spec) {
  auto c = std::make_unique<Camera>();
  c->handle.guid = spec.guid;
  c->spec = std::move(spec);
  std::lock_guard lock(mutex_);
  cameras_.push_back(std::move(c));
}

namespace {

FakeBus::Camera* camera_of(dc1394camera_t* handle) {
  if (handle == nullptr) return nullptr;
  // By address, never through the handle: a driver may still hold one of a
  // camera the bus has dropped (reset()), and then gets "not initialised".
  return FakeBus::instance().find_handle(handle);
}

dc1394error_t fake_enumerate(dc1394_t*, dc1394camera_list_t** list) {
  const std::vector<std::uint64_t> guids = FakeBus::instance().plugged();
  auto* l = new dc1394camera_list_t{};
  l->num = static_cast<std::uint32_t>(guids.size());
  l->ids = new dc1394camera_id_t[guids.size() + 1];
  for (std::size_t i = 0; i < guids.size(); ++i) l->ids[i] = dc1394camera_id_t{0, guids[i]};
  *list = l;
  return DC1394_SUCCESS;
}

dc1394camera_t* fake_camera_new(dc1394_t*, uint64_t guid) {
  FakeBus::Camera* c = FakeBus::instance().find(guid);
  if (c == nullptr) return nullptr;
  std::lock_guard lock(c->m);
  if (!c->plugged || c->open) return nullptr;
  c->open = true;
  ++c->seen.opens;
  return &c->handle;
}

}  // namespace

std::vector<std::uint64_t> FakeBus::plugged() const {
  std::lock_guard lock(mutex_);
  std::vector<std::uint64_t> out;
  for (const auto& c : cameras_) {
    std::lock_guard camera_lock(c->m);
    if (c->plugged) out.push_back(c->spec.guid);
  }
  return out;
}

void FakeBus::unplug(std::uint64_t guid) {
  Camera* c = find(guid);
  std::unique_lock lock(c->m);
  c->plugged = false;
  c->stop_dma(lock);
  // The driver's wait ends as on a device that vanished: its fd hangs up
  // (a pipe whose writer is gone, in the fd's place); capture calls fail.
  int p[2];
  if (c->fd >= 0 && ::pipe2(p, O_CLOEXEC) == 0) {
    ::close(p[1]);
    (void)::dup2(p[0], c->fd);
    ::close(p[0]);
  }
}

void FakeBus::replug(std::uint64_t guid) {
  Camera* c = find(guid);
  std::lock_guard lock(c->m);
  c->plugged = true;
}

void FakeBus::fail_next_dequeue(std::uint64_t guid) {
  Camera* c = find(guid);
  std::lock_guard lock(c->m);
  c->fail_dequeue = true;
}

void FakeBus::send_wrong_size(std::uint64_t guid) {
  Camera* c = find(guid);
  std::lock_guard lock(c->m);
  c->wrong_size = true;
}

void FakeBus::corrupt_next(std::uint64_t guid) {
  Camera* c = find(guid);
  std::lock_guard lock(c->m);
  c->corrupt_next = true;
}

void FakeBus::stall(std::uint64_t guid, int frames) {
  Camera* c = find(guid);
  std::lock_guard lock(c->m);
  c->stall = frames;
}

FakeCameraSeen FakeBus::seen(std::uint64_t guid) const {
  Camera* c = find(guid);
  std::lock_guard lock(c->m);
  return c->seen;
}

std::uint64_t FakeBus::frames_sent(std::uint64_t guid) const {
  Camera* c = find(guid);
  std::lock_guard lock(c->m);
  return c->sent;
}

std::uint64_t FakeBus::frames_dropped(std::uint64_t guid) const {
  Camera* c = find(guid);
  std::lock_guard lock(c->m);
  return c->dropped;
}

}  // namespace rapport::drivers::testing
