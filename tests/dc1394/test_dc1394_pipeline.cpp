// The daemon's pipeline on a Bumblebee2 that is a fake camera: frames the
// synthetic world renders go through the colour filter, the byte
// interleaving and libdc1394's seam, and come out as people. Then the
// camera is unplugged and comes back: STATUS shows the failure and the reopen.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "fake_bus.hpp"
#include "rapport/daemon/pipeline.hpp"
#include "rapport/daemon/status_json.hpp"
#include "rapport/drivers/camera/dc1394/dc1394_source.hpp"
#include "rapport/hal/clock.hpp"
#include "rendered.hpp"

namespace rapport::drivers {
namespace {

using testing::FakeBus;

constexpr std::uint64_t kGuid = 0x00b09d0100a1b2c3ULL;

// Renders the scenario on the fake camera's thread, one frame per call.
class RenderedBumblebee {
 public:
  RenderedBumblebee(const std::string& scenario, cv::Size sensor) {
    auto s = synthetic::load_scenario(scenario);
    EXPECT_TRUE(s) << s.message();
    s->camera.width = sensor.width;
    s->camera.height = sensor.height;
    world_ = std::make_unique<synthetic::SyntheticSource>(s.value(), synthetic::SyntheticOptions{
                                                                         synthetic::Pacing::AsFastAsPossible, {}, 0});
    EXPECT_TRUE(world_->open());
    EXPECT_TRUE(world_->start());
  }
  void fill(std::uint64_t, std::uint8_t* image, std::size_t stride) {
    // The world goes on through the camera's restarts: its own frame count.
    if (world_->render(next_++, frame_) != hal::GrabStatus::Ok) return;
    mosaic(frame_.left, BayerTile::RGGB, raw_[0]);
    mosaic(frame_.right, BayerTile::RGGB, raw_[1]);
    interleave(raw_[0], raw_[1], 1, both_);
    testing::copy_rows(both_, image, stride);
  }

 private:
  std::unique_ptr<synthetic::SyntheticSource> world_;
  hal::StereoFrame frame_;
  cv::Mat raw_[2], both_;
  std::uint64_t next_ = 0;
};

template <typename Pred>
bool wait_for(daemon::Pipeline& p, daemon::StatusSnapshot& snap, Pred pred, std::chrono::seconds limit) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < until) {
    p.read_snapshot(snap);
    if (pred(snap)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

nlohmann::ordered_json source_status(const daemon::StatusSnapshot& s) {
  return daemon::status_json(s, hal::mono_ns(), {})["source"];
}

TEST(Dc1394Pipeline, PeopleSeenThroughAFakeBumblebee2AndTheCameraReopensAfterUnplugging) {
  FakeBus& bus = FakeBus::instance();
  bus.reset();
  const cv::Size sensor(640, 480);
  RenderedBumblebee world(RAPPORT_SOURCE_DIR "/tests/scenarios/daemon_people.toml", sensor);
  testing::FakeCameraSpec spec;
  spec.guid = kGuid;
  spec.size = sensor;
  spec.fps = 15.0;
  spec.fill = [&world](std::uint64_t i, std::uint8_t* image, std::size_t stride) { world.fill(i, image, stride); };
  bus.add(spec);

  daemon::Config c;
  c.detection.fuzzy_dir = RAPPORT_SOURCE_DIR "/config/fuzzy";
  c.realtime.lock_memory = false;
  c.source.retry_s = 1.0;  // the failure's own message stays a second before the first reopen
  Dc1394Options o;         // the defaults: Format7 mode 3, 640x480 halved to 320x240, the tile from 0x1040
  o.fps = c.pipeline.budget.fps;
  daemon::Pipeline p(c, std::make_unique<Dc1394Source>(o, bus.calls()));
  ASSERT_TRUE(p.start());

  // Both people of the scenario are tracked, and the camera thread's grab()
  // allocates nothing once warmed up.
  daemon::StatusSnapshot snap;
  EXPECT_TRUE(wait_for(
      p, snap, [](const daemon::StatusSnapshot& s) { return s.people.count == 2; }, std::chrono::seconds(90)))
      << "people " << snap.people.count << " after " << snap.processed << " frames";
  EXPECT_EQ(source_status(snap)["kind"], "dc1394");
  EXPECT_EQ(source_status(snap)["state"], "running");
  EXPECT_EQ(snap.camera_allocations_per_frame, 0.0);
  for (const hal::Person& person : snap.people.view()) {
    EXPECT_GT(person.distance_m, 0.5f) << person.id;
    EXPECT_LT(person.distance_m, 5.0f) << person.id;
  }

  // Unplugged: the source fails with the reason, and STATUS says so.
  bus.unplug(kGuid);
  EXPECT_TRUE(wait_for(
      p, snap,
      [](const daemon::StatusSnapshot& s) {
        return s.source_state == hal::SourceState::Failed && s.source_error[0] != '\0';
      },
      std::chrono::seconds(10)));
  const auto failed = source_status(snap);
  EXPECT_EQ(failed["state"], "failed");
  // The driver sees the unplug as a hang-up of the capture fd ("is gone") or,
  // when a frame was queued first, as a failed dequeue: both name the cause.
  EXPECT_NE(failed.value("error", std::string()).find("unplugged, or a bus reset"), std::string::npos) << failed.dump();

  // Back on the bus: reopened within a retry, frames flow again.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // a reopen fails: no camera
  bus.replug(kGuid);
  const std::uint64_t before = snap.processed;
  EXPECT_TRUE(wait_for(
      p, snap,
      [before](const daemon::StatusSnapshot& s) {
        return s.source_state == hal::SourceState::Running && s.processed >= before + 15;
      },
      std::chrono::seconds(20)));
  const auto back = source_status(snap);
  EXPECT_EQ(back["state"], "running");
  EXPECT_FALSE(back.contains("error")) << back.dump();
  EXPECT_EQ(back["counters"]["reopens"], 1) << back.dump();
  // [realtime.camera] left the camera thread as it was: the driver asked.
  EXPECT_EQ(back["counters"]["capture_realtime"].get<int>() + back["counters"]["capture_realtime_refused"].get<int>(),
            1)
      << back.dump();
  p.request_stop();
  p.join();
  // The bus outlives the pipeline, whose source still holds the camera.
}

}  // namespace
}  // namespace rapport::drivers
