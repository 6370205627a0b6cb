// Dc1394Source on the fake bus (fake_bus.hpp): the Bumblebee2 round trip,
// the pair, every fault the seam can inject; and the real libdc1394 path.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "fake_bus.hpp"
#include "rapport/drivers/camera/dc1394/dc1394_source.hpp"
#include "rapport/realtime/alloc_counter.hpp"
#include "rapport/realtime/rt_setup.hpp"
#include "rendered.hpp"

namespace rapport::drivers {
namespace {

using testing::FakeBus;
using testing::FakeCameraSpec;

constexpr std::uint64_t kGuid = 0x00b09d01006fb38fULL;

std::uint64_t counter(const hal::FrameSource& s, std::string_view name) {
  std::array<hal::Counter, hal::kMaxSourceCounters> c{};
  const std::size_t n = s.report_counters(c);
  for (std::size_t i = 0; i < n; ++i)
    if (name == c[i].name) return c[i].value;
  ADD_FAILURE() << "no counter " << name;
  return 0;
}

// Grabs until a frame comes (Timeouts are a camera's normal pauses).
hal::GrabStatus grab_frame(hal::FrameSource& s, hal::StereoFrame& f, int tries = 50) {
  hal::GrabStatus g = hal::GrabStatus::Timeout;
  for (int i = 0; i < tries && g == hal::GrabStatus::Timeout; ++i) g = s.grab(f);
  return g;
}

Dc1394Options bumblebee(cv::Size sensor, cv::Size frame, double fps) {
  Dc1394Options o;
  o.sensor_size = sensor;
  o.frame_size = frame;
  o.fps = fps;
  o.grab_timeout_ms = 200;
  o.capture_priority = 0;  // the test's thread stays as it is (see CaptureThreadTakesRealtime)
  return o;
}

// A plain camera whose every frame is one grey level per eye.
FakeCameraSpec flat_camera(std::uint64_t guid, double fps) {
  FakeCameraSpec c;
  c.guid = guid;
  c.size = {64, 48};
  c.fps = fps;
  c.fill = [](std::uint64_t i, std::uint8_t* image, std::size_t stride) {
    std::memset(image, static_cast<int>(i % 200), stride * 48);
  };
  return c;
}

class Dc1394Test : public ::testing::Test {
 protected:
  void SetUp() override { FakeBus::instance().reset(); }
  void TearDown() override { FakeBus::instance().reset(); }
  FakeBus& bus = FakeBus::instance();
};

struct Error {
  double mean = 0, p99 = 0;
};

Error compare(const cv::Mat& got, const cv::Mat& want) {
  cv::Mat diff;
  cv::absdiff(got, want, diff);
  diff = diff.reshape(1);
  const cv::Rect inner(6, 2, diff.cols - 12, diff.rows - 4);  // demosaicing has no data beyond the edge
  const cv::Mat d(diff, inner);
  int hist[256] = {};
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) ++hist[d.at<uchar>(y, x)];
  const double n = static_cast<double>(d.total());
  Error e;
  e.mean = cv::mean(d)[0];
  double seen = 0;
  for (int v = 0; v < 256; ++v) {
    seen += hist[v];
    if (seen >= 0.99 * n) {
      e.p99 = v;
      break;
    }
  }
  return e;
}

// Render, mosaic, interleave, driver, frame: the pair that comes out is the
// rendered one within the demosaicing error, eye for eye, frame for frame,
// and grab() allocates nothing once the frames exist.
TEST_F(Dc1394Test, Bumblebee2RoundTripMatchesTheRenderedPairWithoutAllocating) {
  const cv::Size sensor(640, 480);
  const int left_byte = 1;  // the default: the first byte is the right image
  const testing::Rendered r = testing::render_bumblebee("", sensor, 8, BayerTile::RGGB, left_byte);
  ASSERT_EQ(r.raw16.size(), 8u);
  FakeCameraSpec spec;
  spec.guid = kGuid;
  spec.size = sensor;
  spec.fps = 30.0;
  spec.fill = [&r](std::uint64_t i, std::uint8_t* image, std::size_t stride) {
    testing::copy_rows(r.raw16[i % r.raw16.size()], image, stride);
  };
  bus.add(spec);

  for (const Demosaic method : {Demosaic::Bilinear, Demosaic::EdgeAware}) {
    for (const cv::Size out : {sensor, cv::Size(320, 240)}) {
      Dc1394Options o = bumblebee(sensor, out, spec.fps);
      o.demosaic = method;
      Dc1394Source src(o, bus.calls());
      ASSERT_TRUE(src.open()) << src.last_error();
      EXPECT_EQ(src.bayer_tile(), BayerTile::RGGB);  // read from 0x1040
      ASSERT_TRUE(src.start());
      hal::StereoFrame f;
      f.allocate(out, false);
      ASSERT_EQ(grab_frame(src, f), hal::GrabStatus::Ok) << src.last_error();
      std::uint64_t allocations = 0;
      int frames = 0;
      Error sum;
      double worst_p99 = 0, swapped = 0;
      std::uint64_t last_sequence = f.sequence;
      while (frames < 16) {
        const std::uint64_t before = realtime::thread_allocations();
        const hal::GrabStatus g = src.grab(f);
        allocations += realtime::thread_allocations() - before;
        if (g == hal::GrabStatus::Timeout) continue;
        ASSERT_EQ(g, hal::GrabStatus::Ok) << src.last_error();
        ASSERT_GT(f.sequence, last_sequence);
        last_sequence = f.sequence;
        // Sequence k is the camera's k-th frame since start, served from
        // rendered frame k - 1.
        const std::size_t k = static_cast<std::size_t>(f.sequence - 1) % r.raw16.size();
        cv::Mat want_l = r.left[k], want_r = r.right[k];
        if (out != sensor) {
          cv::resize(r.left[k], want_l, out, 0, 0, cv::INTER_AREA);
          cv::resize(r.right[k], want_r, out, 0, 0, cv::INTER_AREA);
        }
        for (const Error& e : {compare(f.left, want_l), compare(f.right, want_r)}) {
          sum.mean += e.mean / 2;
          worst_p99 = std::max(worst_p99, e.p99);
        }
        // The same raw frame demosaiced in memory: the driver adds nothing
        // to the demosaicing's own error (same pixels, same eyes).
        cv::Mat planes[2];
        cv::split(r.raw16[k], planes);
        RawStereo direct;
        ASSERT_TRUE(direct.init(sensor, out, BayerTile::RGGB, method));
        cv::Mat dl, dr;
        direct.convert_planes(planes[left_byte].data, planes[1 - left_byte].data, planes[0].step, dl, dr);
        ASSERT_EQ(cv::norm(dl, f.left, cv::NORM_INF), 0.0) << "sequence " << f.sequence;
        ASSERT_EQ(cv::norm(dr, f.right, cv::NORM_INF), 0.0) << "sequence " << f.sequence;
        swapped += (compare(dr, want_l).mean + compare(dl, want_r).mean) / 2;
        ++frames;
      }
      src.stop();
      const double mean = sum.mean / frames;
      std::printf("[ measured ] demosaicing %-10s %dx%d -> %dx%d: mean |error| %.2f levels, p99 %.0f "
                  "(eyes swapped: %.2f)\n",
                  to_string(method), sensor.width, sensor.height, out.width, out.height, mean, worst_p99,
                  swapped / frames);
      EXPECT_EQ(allocations, 0u) << to_string(method);
      EXPECT_LT(mean, 8.0) << to_string(method);
      EXPECT_GT(swapped / frames, 2 * mean) << "the eyes must not be told apart by chance";
    }
  }
  const testing::FakeCameraSeen seen = bus.seen(kGuid);
  EXPECT_EQ(seen.mode, DC1394_VIDEO_MODE_FORMAT7_3);
  EXPECT_EQ(seen.coding, DC1394_COLOR_CODING_RAW16);
  EXPECT_EQ(seen.roi_width, 640);
  EXPECT_EQ(seen.roi_height, 480);
  EXPECT_EQ(seen.iso_speed, DC1394_ISO_SPEED_400);
  EXPECT_FLOAT_EQ(seen.frame_rate, 30.f);
  EXPECT_EQ(seen.dma_buffers, 8u);
}

TEST_F(Dc1394Test, AnUnknownGuidListsTheCamerasPresent) {
  bus.add(flat_camera(0x1111, 30));
  bus.add(flat_camera(0x2222, 30));
  Dc1394Options o = bumblebee({64, 48}, {64, 48}, 30);
  o.guid = "0x00b09d0100aaaaaa";
  Dc1394Source src(o, bus.calls());
  const Status s = src.open();
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("00b09d0100aaaaaa is not on the bus"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("cameras present: 0000000000001111, 0000000000002222"), std::string::npos) << s.message();
  EXPECT_EQ(src.state(), hal::SourceState::Failed);
  EXPECT_EQ(src.last_error(), s.message());
  // Empty: the first camera on the bus.
  o.guid = "";
  Dc1394Source first(o, bus.calls());
  ASSERT_TRUE(first.open()) << first.last_error();
  EXPECT_EQ(bus.seen(0x1111).opens, 1);
  EXPECT_EQ(bus.seen(0x2222).opens, 0);
}

TEST_F(Dc1394Test, TheBayerTileIsReadFromTheCameraOrOverridden) {
  FakeCameraSpec c = flat_camera(kGuid, 30);
  c.bayer_register = 0x47524247;  // "GRBG"
  bus.add(c);
  {
    Dc1394Source src(bumblebee({64, 48}, {64, 48}, 30), bus.calls());
    ASSERT_TRUE(src.open()) << src.last_error();
    EXPECT_EQ(src.bayer_tile(), BayerTile::GRBG);
  }
  bus.reset();
  c.has_bayer_register = false;
  bus.add(c);
  {
    Dc1394Source src(bumblebee({64, 48}, {64, 48}, 30), bus.calls());
    const Status s = src.open();
    ASSERT_FALSE(s);
    EXPECT_NE(s.message().find("BAYER_TILE_MAPPING (0x1040)"), std::string::npos) << s.message();
    EXPECT_NE(s.message().find("set bayer"), std::string::npos) << s.message();
  }
  {
    Dc1394Options o = bumblebee({64, 48}, {64, 48}, 30);
    o.bayer = "YYYY";
    Dc1394Source src(o, bus.calls());
    ASSERT_TRUE(src.open()) << src.last_error();
    EXPECT_EQ(src.bayer_tile(), BayerTile::Mono);
    EXPECT_EQ(bus.seen(kGuid).coding, DC1394_COLOR_CODING_MONO16);
  }
}

TEST_F(Dc1394Test, BadOptionsAreRefusedWithTheReason) {
  const auto refused = [](const Dc1394Options& o, const char* why) {
    const Status s = check_options(o);
    EXPECT_FALSE(s) << why;
    EXPECT_NE(s.message().find(why), std::string::npos) << s.message();
  };
  Dc1394Options o = bumblebee({640, 480}, {320, 240}, 15);
  EXPECT_TRUE(check_options(o));
  o.mode = "format9";
  refused(o, "unknown mode 'format9'");
  o.mode = "640x480_mono8";
  refused(o, "a Bumblebee2 sends both eyes in a Format7 mode");
  o = bumblebee({640, 480}, {320, 240}, 15);
  o.iso_speed = 500;
  refused(o, "iso_speed 500");
  o = bumblebee({640, 480}, {320, 240}, 15);
  o.bayer = "RGBG";
  refused(o, "bayer 'RGBG'");
  o = bumblebee({640, 480}, {800, 600}, 15);
  refused(o, "frames of 800x600 cannot be made from a 640x480 sensor");
  o = bumblebee({640, 480}, {320, 240}, 15);
  o.guid = "camera-1";
  refused(o, "guid 'camera-1' is not hexadecimal");
  o.layout = Dc1394Options::Layout::Pair;
  o.mode = "640x480_mono8";
  refused(o, "a pair needs guid_left and guid_right");
  o.guid_left = o.guid_right = "1234";
  refused(o, "the same camera");
  o.guid_right = "5678";
  o.sensor_size = {800, 600};
  o.frame_size = {320, 240};
  refused(o, "mode 640x480_mono8 is 640x480, the sensor size 800x600");
}

// Each fault the bus can have: the source fails with the reason, or counts
// and carries on, as the fault deserves; a failed source reopens.
TEST_F(Dc1394Test, FaultsFailOrAreCountedAndTheCameraReopens) {
  bus.add(flat_camera(kGuid, 60));
  Dc1394Source src(bumblebee({64, 48}, {64, 48}, 60), bus.calls());
  const auto reopen = [&] {
    ASSERT_TRUE(src.open()) << src.last_error();
    ASSERT_TRUE(src.start()) << src.last_error();
  };
  reopen();
  hal::StereoFrame f;
  ASSERT_EQ(grab_frame(src, f), hal::GrabStatus::Ok) << src.last_error();

  // A corrupt frame is skipped and counted; the next one comes.
  bus.corrupt_next(kGuid);
  for (int i = 0; i < 4; ++i) ASSERT_EQ(grab_frame(src, f), hal::GrabStatus::Ok) << src.last_error();
  EXPECT_EQ(counter(src, "corrupt_frames"), 1u);

  // Frames the ring had no room for: the gap in capture times counts them,
  // and the sequence numbers skip them.
  const std::uint64_t before = f.sequence;
  bus.stall(kGuid, 3);
  for (int i = 0; i < 6; ++i) ASSERT_EQ(grab_frame(src, f), hal::GrabStatus::Ok) << src.last_error();
  EXPECT_EQ(counter(src, "dropped_frames"), 3u);
  EXPECT_GE(f.sequence, before + 9);

  // A capture error.
  bus.fail_next_dequeue(kGuid);
  EXPECT_EQ(grab_frame(src, f), hal::GrabStatus::Error);
  EXPECT_EQ(src.state(), hal::SourceState::Failed);
  EXPECT_NE(src.last_error().find("capture failed"), std::string::npos) << src.last_error();
  EXPECT_EQ(src.grab(f), hal::GrabStatus::Error);  // stays failed until reopened
  reopen();
  ASSERT_EQ(grab_frame(src, f), hal::GrabStatus::Ok) << src.last_error();
  EXPECT_EQ(counter(src, "reopens"), 1u);

  // A frame of the wrong size.
  bus.send_wrong_size(kGuid);
  EXPECT_EQ(grab_frame(src, f), hal::GrabStatus::Error);
  EXPECT_NE(src.last_error().find("sent a 32x48 frame"), std::string::npos) << src.last_error();
  reopen();
  ASSERT_EQ(grab_frame(src, f), hal::GrabStatus::Ok) << src.last_error();

  // Unplugged: the wait ends at once and capture fails; no camera to reopen
  // until it is back.
  bus.unplug(kGuid);
  EXPECT_EQ(grab_frame(src, f), hal::GrabStatus::Error);
  EXPECT_NE(src.last_error().find("is gone (unplugged, or a bus reset)"), std::string::npos) << src.last_error();
  const Status again = src.open();
  ASSERT_FALSE(again);
  EXPECT_NE(again.message().find("no IIDC camera on the bus"), std::string::npos) << again.message();
  bus.replug(kGuid);
  reopen();
  ASSERT_EQ(grab_frame(src, f), hal::GrabStatus::Ok) << src.last_error();
  EXPECT_EQ(counter(src, "reopens"), 3u);  // after the capture error, the wrong size, the return
}

// Two cameras as left and right: their frames are paired by capture time,
// whichever camera's frame came first.
TEST_F(Dc1394Test, APairIsMatchedByCaptureTime) {
  for (const std::int64_t skew_us : {6'000, 25'000}) {
    bus.reset();
    FakeCameraSpec l = flat_camera(0xa, 30), r = flat_camera(0xb, 30);
    l.bytes_per_pixel = r.bytes_per_pixel = 1;
    l.size = r.size = {640, 480};
    l.fill = [](std::uint64_t, std::uint8_t* image, std::size_t stride) { std::memset(image, 60, stride * 480); };
    r.fill = [](std::uint64_t, std::uint8_t* image, std::size_t stride) { std::memset(image, 190, stride * 480); };
    r.stamp_offset_us = skew_us;
    l.bayer_register = r.bayer_register = 0x59595959;  // mono
    bus.add(l);
    bus.add(r);
    Dc1394Options o = bumblebee({640, 480}, {320, 240}, 30);
    o.layout = Dc1394Options::Layout::Pair;
    o.mode = "640x480_mono8";
    o.guid_left = "a";
    o.guid_right = "b";
    Dc1394Source src(o, bus.calls());
    ASSERT_TRUE(src.open()) << src.last_error();
    ASSERT_TRUE(src.start()) << src.last_error();
    hal::StereoFrame f;
    for (int i = 0; i < 10; ++i) {
      ASSERT_EQ(grab_frame(src, f), hal::GrabStatus::Ok) << src.last_error();
      ASSERT_EQ(f.left.size(), cv::Size(320, 240));
      EXPECT_EQ(f.left.at<cv::Vec3b>(100, 100), cv::Vec3b(60, 60, 60));
      EXPECT_EQ(f.right.at<cv::Vec3b>(100, 100), cv::Vec3b(190, 190, 190));
    }
    EXPECT_EQ(bus.seen(0xa).mode, DC1394_VIDEO_MODE_640x480_MONO8);
    EXPECT_FLOAT_EQ(bus.seen(0xb).frame_rate, 30.f);
    // A 25 ms skew at 30 fps: each right frame's partner is the left frame
    // 8 ms after it, so the newest left is often not the partner.
    if (skew_us > 16667) {
      EXPECT_GT(counter(src, "unpaired_frames"), 0u);
    }
  }
}

// The thread that grabs is the capture thread: it takes SCHED_FIFO where
// permitted, or says it was refused; a thread already real-time is left.
TEST_F(Dc1394Test, TheCaptureThreadTakesRealtimeWherePermitted) {
  bus.add(flat_camera(kGuid, 60));
  for (const bool already : {false, true}) {
    std::thread capture([&] {
      if (already) {
        realtime::ThreadRtConfig c;
        c.enable_fifo = true;
        c.priority = 5;
        if (!realtime::apply_thread_rt(c)) return;  // not permitted here: nothing to check
      }
      Dc1394Options o = bumblebee({64, 48}, {64, 48}, 60);
      o.capture_priority = 20;
      Dc1394Source src(o, bus.calls());
      ASSERT_TRUE(src.open()) << src.last_error();
      ASSERT_TRUE(src.start()) << src.last_error();
      hal::StereoFrame f;
      ASSERT_EQ(grab_frame(src, f), hal::GrabStatus::Ok) << src.last_error();
      EXPECT_EQ(counter(src, "capture_realtime") + counter(src, "capture_realtime_refused"), 1u);
      int policy = 0;
      sched_param p{};
      ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy, &p), 0);
      if (counter(src, "capture_realtime") == 1) {
        EXPECT_EQ(policy, SCHED_FIFO);
        EXPECT_EQ(p.sched_priority, already ? 5 : 20);
      } else {
        EXPECT_EQ(policy, SCHED_OTHER);
      }
    });
    capture.join();
  }
}

// libdc1394 itself: the real table enumerates the bus. Without a FireWire
// camera (CI) opening fails with a clear message, and the test says so.
TEST(Dc1394Bus, TheRealLibraryEnumeratesTheCamerasPresent) {
  const Dc1394Calls& dc = libdc1394_calls();
  dc1394_t* d = dc.new_context();
  if (d == nullptr) GTEST_SKIP() << "libdc1394 could not initialise (no FireWire stack)";
  dc1394camera_list_t* list = nullptr;
  const dc1394error_t e = dc.camera_enumerate(d, &list);
  std::uint32_t n = 0;
  if (e == DC1394_SUCCESS && list != nullptr) {
    n = list->num;
    for (std::uint32_t i = 0; i < n; ++i) std::printf("[ camera   ] %s\n", guid_text(list->ids[i].guid).c_str());
    dc.camera_free_list(list);
  }
  dc.free_context(d);
  Dc1394Source src(bumblebee({640, 480}, {320, 240}, 15));
  if (n == 0) {
    const Status s = src.open();
    EXPECT_FALSE(s);
    EXPECT_NE(s.message().find("dc1394: "), std::string::npos) << s.message();
    GTEST_SKIP() << "no IIDC camera on this machine; open() says: " << s.message();
  }
  EXPECT_TRUE(src.open()) << src.last_error();
}

}  // namespace
}  // namespace rapport::drivers
