// Same seed -> bit-identical frames; frames depend on (seed, index) only.
#include <cstring>

#include "synth_test_util.hpp"

namespace rapport::drivers::synthetic {
namespace {

bool same_bits(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && a.isContinuous() && b.isContinuous() &&
         std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

bool same_truth(const hal::FrameTruth& a, const hal::FrameTruth& b) {
  if (a.count != b.count || !same_bits(a.depth_m, b.depth_m)) return false;  // NaN-safe (bitwise)
  for (int i = 0; i < a.count; ++i) {
    const auto& p = a.people[static_cast<std::size_t>(i)];
    const auto& q = b.people[static_cast<std::size_t>(i)];
    if (p.id != q.id || p.head_px != q.head_px || p.face_rect != q.face_rect || p.head_m != q.head_m ||
        p.visible_fraction != q.visible_fraction || p.yaw_deg != q.yaw_deg || p.smile != q.smile)
      return false;
  }
  return true;
}

TEST(SyntheticDeterminism, SameSeedSameBits) {
  auto sc = default_scenario();
  ASSERT_TRUE(sc.is_ok());
  SyntheticSource a(sc.value(), {Pacing::AsFastAsPossible, 42, 0});
  SyntheticSource b(sc.value(), {Pacing::AsFastAsPossible, 42, 0});
  ASSERT_TRUE(a.open().is_ok());
  ASSERT_TRUE(b.open().is_ok());
  hal::StereoFrame fa, fb;
  // b renders other frames first: output must not depend on history.
  for (std::uint64_t i = 0; i < 7; ++i) ASSERT_EQ(b.render(i * 13, fb), hal::GrabStatus::Ok);
  for (std::uint64_t i : {0ull, 57ull, 200ull}) {
    ASSERT_EQ(a.render(i, fa), hal::GrabStatus::Ok);
    ASSERT_EQ(b.render(i, fb), hal::GrabStatus::Ok);
    EXPECT_TRUE(same_bits(fa.left, fb.left)) << i;
    EXPECT_TRUE(same_bits(fa.right, fb.right)) << i;
    EXPECT_TRUE(same_truth(fa.truth, fb.truth)) << i;
    EXPECT_EQ(fa.sequence, i);
  }
}

TEST(SyntheticDeterminism, SeedChangesNoiseAndTexturesNotGeometry) {
  auto sc = default_scenario();
  ASSERT_TRUE(sc.is_ok());
  SyntheticSource a(sc.value(), {Pacing::AsFastAsPossible, 1, 0});
  SyntheticSource b(sc.value(), {Pacing::AsFastAsPossible, 2, 0});
  ASSERT_TRUE(a.open().is_ok());
  ASSERT_TRUE(b.open().is_ok());
  hal::StereoFrame fa, fb;
  ASSERT_EQ(a.render(30, fa), hal::GrabStatus::Ok);
  ASSERT_EQ(b.render(30, fb), hal::GrabStatus::Ok);
  EXPECT_FALSE(same_bits(fa.right, fb.right));
  EXPECT_TRUE(same_truth(fa.truth, fb.truth));
}

TEST(SyntheticDeterminism, NoiseDiffersBetweenFramesAndViews) {
  const Scenario sc = testing::parse_or_die("[scenario]\nfps = 10.0\n");  // empty room: nothing moves
  SyntheticSource s(sc, {Pacing::AsFastAsPossible, std::nullopt, 0});
  ASSERT_TRUE(s.open().is_ok());
  hal::StereoFrame f0, f1;
  ASSERT_EQ(s.render(0, f0), hal::GrabStatus::Ok);
  ASSERT_EQ(s.render(1, f1), hal::GrabStatus::Ok);
  EXPECT_TRUE(same_bits(f0.truth.depth_m, f1.truth.depth_m));
  cv::Mat d;
  cv::absdiff(f0.right, f1.right, d);
  const double mean_abs = cv::mean(d)[0];
  EXPECT_GT(mean_abs, 0.5);  // sigma 2 noise
  EXPECT_LT(mean_abs, 5.0);
}

}  // namespace
}  // namespace rapport::drivers::synthetic
