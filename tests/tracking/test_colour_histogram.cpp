// Histograms over ellipses (Eq. 2.1) with occlusion and foreground masks,
// Bhattacharyya (Eq. 2.2) and the model update (Eq. 3.12).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "rapport/perception/people/occlusion_map.hpp"
#include "rapport/perception/tracking/colour_model.hpp"
#include "rapport/realtime/alloc_counter.hpp"
#include "tracking_frames.hpp"

using namespace rapport;
using namespace rapport::perception;

namespace {

constexpr int kBins = 68;

ColourHistogram random_histogram(cv::RNG& rng, int n = kBins) {
  ColourHistogram h(n);
  for (int u = 0; u < n; ++u)
    h.bin[static_cast<std::size_t>(u)] = rng.uniform(0.f, 1.f) < 0.3f ? 0.f : rng.uniform(0.f, 50.f);
  for (int u = 0; u < n; ++u) h.total += h.bin[static_cast<std::size_t>(u)];
  return h;
}

// Counts from the definitions: pixel centre inside the ellipse (in double),
// on the stride grid, not occluded by someone else, on the foreground.
ColourHistogram brute_force(const cv::Mat& bins, const Ellipse& e, const cv::Mat* labels, std::uint8_t self,
                            const cv::Mat* fg, int stride, bool kernel, int& pixels) {
  ColourHistogram h(kBins);
  pixels = 0;
  for (int y = 0; y < bins.rows; y += stride)
    for (int x = 0; x < bins.cols; x += stride) {
      const double dx = (x - e.centre.x) / e.half_axes.width, dy = (y - e.centre.y) / e.half_axes.height;
      const double r2 = dx * dx + dy * dy;
      if (r2 > 1.0) continue;
      if (labels) {
        const std::uint8_t l = labels->at<std::uint8_t>(y, x);
        if (l != 0 && l != self) continue;
      }
      if (fg && !fg->at<std::uint8_t>(y, x)) continue;
      const float w = kernel ? static_cast<float>(1.0 - r2) : 1.f;
      h.bin[bins.at<std::uint8_t>(y, x)] += w;
      h.total += w;
      ++pixels;
    }
  return h;
}

}  // namespace

TEST(Bhattacharyya, IdenticalIsOneDisjointIsZeroSymmetricBounded) {
  cv::RNG rng(3);
  const ColourHistogram a = random_histogram(rng);
  EXPECT_NEAR(a.bhattacharyya(a), 1.f, 1e-6f);
  ColourHistogram lo(kBins), hi(kBins);
  for (int u = 0; u < kBins / 2; ++u) lo.bin[static_cast<std::size_t>(u)] = 1.f + static_cast<float>(u);
  for (int u = kBins / 2; u < kBins; ++u) hi.bin[static_cast<std::size_t>(u)] = 2.f;
  const int half = kBins / 2;
  lo.total = static_cast<float>(half * (half + 1)) / 2.f;
  hi.total = kBins;
  EXPECT_EQ(lo.bhattacharyya(hi), 0.f);
  for (int i = 0; i < 200; ++i) {
    const ColourHistogram p = random_histogram(rng), q = random_histogram(rng);
    const float pq = p.bhattacharyya(q), qp = q.bhattacharyya(p);
    EXPECT_FLOAT_EQ(pq, qp);
    EXPECT_GE(pq, 0.f);
    EXPECT_LE(pq, 1.f);
    ColourHistogram pn = p, qn = q;
    pn.normalise();
    qn.normalise();
    EXPECT_NEAR(pn.bhattacharyya(qn), pq, 1e-5f) << "unnormalised compares as its distribution";
  }
  EXPECT_EQ(ColourHistogram(kBins).bhattacharyya(a), 0.f) << "empty";
  EXPECT_EQ(ColourHistogram(kBins - 1).bhattacharyya(a), 0.f) << "different layouts";
}

TEST(Bhattacharyya, IndependentOfRegionSize) {
  // A fine periodic texture of four bins in proportions 1:2:3:2 per 8 pixels:
  // any large region holds the same distribution.
  cv::Mat bins(240, 320, CV_8UC1);
  const std::uint8_t pattern[8] = {3, 9, 9, 20, 20, 20, 9, 64};
  for (int y = 0; y < bins.rows; ++y)
    for (int x = 0; x < bins.cols; ++x) bins.at<std::uint8_t>(y, x) = pattern[(x + 3 * y) % 8];
  ColourHistogram small(kBins), large(kBins);
  EXPECT_GT(accumulate(small, bins, {{100.3f, 80.6f}, {12.f, 18.f}}, nullptr, 0, nullptr), 600);
  EXPECT_GT(accumulate(large, bins, {{160.1f, 120.4f}, {70.f, 100.f}}, nullptr, 0, nullptr), 20000);
  EXPECT_GT(large.total / small.total, 25.f);
  const float rho = small.bhattacharyya(large);
  std::printf("rho(small, large) = %.5f, areas %.0f and %.0f px\n", static_cast<double>(rho),
              static_cast<double>(small.total), static_cast<double>(large.total));
  EXPECT_GT(rho, 0.999f);
}

TEST(Accumulate, HonoursOcclusionLabelsAndForegroundLikeBruteForce) {
  cv::RNG rng(11);
  cv::Mat bins(120, 160, CV_8UC1), labels(120, 160, CV_8UC1), fg(120, 160, CV_8UC1);
  rng.fill(bins, cv::RNG::UNIFORM, 0, kBins);
  rng.fill(labels, cv::RNG::UNIFORM, 0, 4);
  rng.fill(fg, cv::RNG::UNIFORM, 0, 2);
  fg *= 255;
  for (int i = 0; i < 60; ++i) {
    // Some ellipses straddle the border, some lie outside.
    const Ellipse e{{rng.uniform(-20.f, 180.f), rng.uniform(-20.f, 140.f)},
                    {rng.uniform(0.5f, 60.f), rng.uniform(0.5f, 60.f)}};
    const auto self = static_cast<std::uint8_t>(i % 4);
    const cv::Mat* L = i % 3 == 0 ? nullptr : &labels;
    const cv::Mat* F = i % 5 == 0 ? nullptr : &fg;
    const int stride = 1 + i % 3;
    const bool kernel = i % 2 == 1;
    ColourHistogram ours(kBins);
    const int n = accumulate(ours, bins, e, L, self, F, {stride, kernel});
    int expected = 0;
    const ColourHistogram truth = brute_force(bins, e, L, self, F, stride, kernel, expected);
    ASSERT_EQ(n, expected) << "ellipse " << i;
    EXPECT_NEAR(ours.total, truth.total, 1e-3f * (1.f + truth.total));
    for (int u = 0; u < kBins; ++u)
      ASSERT_NEAR(ours.bin[static_cast<std::size_t>(u)], truth.bin[static_cast<std::size_t>(u)], 1e-3f)
          << i << " bin " << u;
  }
  // Accumulation adds; mismatched masks are refused.
  const Ellipse e{{80.f, 60.f}, {20.f, 30.f}};
  ColourHistogram h(kBins);
  const int once = accumulate(h, bins, e, nullptr, 0, nullptr);
  EXPECT_EQ(accumulate(h, bins, e, nullptr, 0, nullptr), once);
  EXPECT_FLOAT_EQ(h.total, 2.f * static_cast<float>(once));
  const cv::Mat small(60, 80, CV_8UC1, cv::Scalar(0));
  EXPECT_EQ(accumulate(h, bins, e, &small, 0, nullptr), -1);
  EXPECT_EQ(accumulate(h, bins, e, nullptr, 0, &small), -1);
  EXPECT_FLOAT_EQ(h.total, 2.f * static_cast<float>(once));
}

TEST(Blend, AlphaZeroKeepsAlphaOneReplacesStaysNormalised) {
  cv::RNG rng(5);
  ColourHistogram model = random_histogram(rng), observed = random_histogram(rng);
  model.normalise();
  const ColourHistogram before = model;
  model.blend(observed, 0.f);
  for (int u = 0; u < kBins; ++u)
    EXPECT_NEAR(model.bin[static_cast<std::size_t>(u)], before.bin[static_cast<std::size_t>(u)], 1e-6f);
  model.blend(observed, 1.f);
  EXPECT_NEAR(model.bhattacharyya(observed), 1.f, 1e-5f);
  EXPECT_NEAR(model.bin[5], observed.bin[5] / observed.total, 1e-6f);
  for (float a : {0.1f, 0.5f, 0.9f}) {
    model.blend(random_histogram(rng), a);
    float sum = 0.f;
    for (int u = 0; u < kBins; ++u) sum += model.bin[static_cast<std::size_t>(u)];
    EXPECT_NEAR(sum, 1.f, 1e-5f);
    EXPECT_NEAR(model.total, sum, 1e-6f);
  }
  // The thesis' alpha = 1 - rho: a matching observation barely moves the model.
  ColourHistogram same = model;
  same.total *= 3.f;
  for (auto& v : same.bin) v *= 3.f;
  EXPECT_NEAR(model.adapt(same), 0.f, 1e-5f);
  ColourHistogram empty_model(kBins);
  EXPECT_FLOAT_EQ(empty_model.adapt(observed), 1.f);
  EXPECT_NEAR(empty_model.total, 1.f, 1e-5f);
}

TEST(ColourModel, TorsoOfAMatchesAAcrossFramesBetterThanB) {
  const test::TrackingFrame f0 = test::render_tracking_frame(test::kTwoShirts, 320, 0);
  const test::TrackingFrame f1 = test::render_tracking_frame(test::kTwoShirts, 320, 15);
  ASSERT_TRUE(f0.error.empty()) << f0.error;
  ASSERT_TRUE(f1.error.empty()) << f1.error;
  HsvQuantiser q;
  ASSERT_TRUE(q.init(f0.calib.image_size, HsvBins{}));
  OcclusionMap map;
  ASSERT_TRUE(map.init(f0.calib.image_size, SilhouetteConfig{}, f0.calib));
  const BodyModel body;
  // Torso models of both people in one frame, drawn nearest first as the
  // trackers will, each read with its own label.
  auto torsos = [&](const test::TrackingFrame& f, ColourHistogram out[2]) {
    EXPECT_TRUE(q.quantise(f.frame.right));
    map.clear();
    const auto& t = f.frame.truth.people;
    const int first = t[0].head_m[2] <= t[1].head_m[2] ? 0 : 1;
    for (int k = 0; k < 2; ++k) {
      const int i = k == 0 ? first : 1 - first;
      const PersonProjection p = project_person(t[i].head_px, t[i].head_m[2], body, f.calib);
      const auto label = static_cast<std::uint8_t>(i + 1);
      EXPECT_GT(map.draw(label, p, f.foreground, f.frame.truth.depth_m).pixels, 0);
      out[i].reset(q.binning().bins().size());
      EXPECT_GT(accumulate(out[i], q.bins(), p.torso, &map.labels(), label, &f.foreground), 2000);
      out[i].normalise();
    }
  };
  ColourHistogram a[2], b[2];
  torsos(f0, a);
  torsos(f1, b);
  const float aa = a[0].bhattacharyya(b[0]), ab = a[0].bhattacharyya(b[1]);
  const float bb = a[1].bhattacharyya(b[1]), ba = a[1].bhattacharyya(b[0]);
  std::printf("torso rho: A-A %.3f, A-B %.3f, B-B %.3f, B-A %.3f\n", static_cast<double>(aa), static_cast<double>(ab),
              static_cast<double>(bb), static_cast<double>(ba));
  EXPECT_GT(aa, 0.85f);
  EXPECT_GT(bb, 0.85f);
  EXPECT_GT(aa - ab, 0.4f);
  EXPECT_GT(bb - ba, 0.4f);
}

TEST(ColourModel, NoHeapAllocationPerFrameAfterInit) {
  const test::TrackingFrame f = test::render_tracking_frame(test::kTwoShirts, 320, 0);
  ASSERT_TRUE(f.error.empty()) << f.error;
  HsvQuantiser q;
  ASSERT_TRUE(q.init(f.calib.image_size, HsvBins{}));
  const cv::Mat labels(f.calib.image_size, CV_8UC1, cv::Scalar(0));
  const auto& t = f.frame.truth.people[0];
  const PersonProjection p = project_person(t.head_px, t.head_m[2], BodyModel{}, f.calib);
  ColourHistogram model(68), head(68), torso(68);
  ASSERT_TRUE(q.quantise(f.frame.right));
  accumulate(model, q.bins(), p.torso, nullptr, 0, nullptr);
  const std::uint64_t before = realtime::thread_allocations();
  float sink = 0.f;
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(q.quantise(f.frame.right));
    head.clear();
    torso.clear();
    sink += static_cast<float>(accumulate(head, q.bins(), p.head, &labels, 1, &f.foreground, {1, true}));
    sink += static_cast<float>(accumulate(torso, q.bins(), p.torso, &labels, 1, &f.foreground, {2, false}));
    sink += torso.bhattacharyya(model) + head.bhattacharyya(model);
    sink += model.adapt(torso);
  }
  EXPECT_EQ(realtime::thread_allocations() - before, 0u);
  EXPECT_GT(sink, 0.f);
}
