// grab() allocates nothing once the frame buffers exist.
#include <gtest/gtest.h>

#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "rapport/realtime/alloc_counter.hpp"

namespace rapport::drivers::synthetic {
namespace {

TEST(SyntheticAlloc, NoHeapAllocationPerFrameAfterTheFirst) {
  auto sc = default_scenario();
  ASSERT_TRUE(sc.is_ok()) << sc.message();
  for (int width : {320, 640}) {
    Scenario s = sc.value();
    s.camera.width = width;
    s.camera.height = width * 3 / 4;
    // A turning rig at 640 (the rotated rays are per-frame state too).
    if (width == 640) s.camera.pan_deg = {{0.0, -30.0}, {20.0, 30.0}, {40.0, -30.0}};
    SyntheticSource src(s, {Pacing::AsFastAsPossible, {}, 0});
    ASSERT_TRUE(src.open().is_ok());
    ASSERT_TRUE(src.start().is_ok());
    hal::StereoFrame f;
    ASSERT_EQ(src.grab(f), hal::GrabStatus::Ok);  // allocates the frame buffers
    realtime::AllocationScope scope;
    // 40 frames span waving, smiling, nodding, lighting changes.
    for (int i = 0; i < 40; ++i) {
      for (int k = 0; k < 8; ++k) (void)src.render(static_cast<std::uint64_t>(i * 15 + k), f);
      ASSERT_EQ(src.grab(f), hal::GrabStatus::Ok);
    }
    EXPECT_EQ(scope.count(), 0u) << "width " << width;
  }
}

}  // namespace
}  // namespace rapport::drivers::synthetic
