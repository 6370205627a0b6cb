// The classification rules and the real-time contract, on small synthetic
// images whose every pixel is known: a textured plane at 3 m.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/core.hpp>

#include "rapport/perception/background/background.hpp"
#include "rapport/realtime/alloc_counter.hpp"

using namespace rapport;
using namespace rapport::perception;

namespace {

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
const cv::Size kSize(80, 60);
const cv::Rect kSquare(30, 20, 20, 20);

cv::Mat texture(cv::Size size, std::uint64_t seed) {
  cv::Mat t(size, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(t, cv::RNG::UNIFORM, 100, 160);
  return t;
}

// The scene under a lighting gain with sensor noise (sigma 2 grey levels).
cv::Mat shot(const cv::Mat& scene, double gain, std::uint64_t seed) {
  cv::Mat f, noise(scene.size(), CV_32FC3);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 2.0);
  scene.convertTo(f, CV_32FC3, gain);
  f += noise;
  f.convertTo(f, CV_8UC3);  // saturating
  return f;
}

cv::Mat plane(cv::Size size, float z) { return cv::Mat(size, CV_32FC1, cv::Scalar(static_cast<double>(z))); }

int count_fg(const cv::Mat& fg, cv::Rect r) { return cv::countNonZero(fg(r)); }

// The plane at 3 m with kSquare at z; the scene with kSquare painted.
cv::Mat square_at(float z) {
  cv::Mat d = plane(kSize, 3.f);
  d(kSquare).setTo(static_cast<double>(z));
  return d;
}
cv::Mat painted(const cv::Mat& scene, cv::Scalar colour) {
  cv::Mat s = scene.clone();
  s(kSquare).setTo(colour);
  return s;
}

// A model that has learnt `scene` at 3 m (depth NaN inside `unknown`, if any).
BackgroundModel learnt(const cv::Mat& scene, BackgroundConfig cfg = {}, cv::Rect unknown = {}) {
  BackgroundModel m;
  EXPECT_TRUE(m.init(cfg, scene.size()));
  cv::Mat depth = plane(scene.size(), 3.f);
  if (unknown.area()) depth(unknown).setTo(static_cast<double>(kNan));
  for (int i = 0; i < cfg.learn_frames; ++i) EXPECT_TRUE(m.apply(shot(scene, 1.0, 100 + i), depth));
  EXPECT_TRUE(m.ready());
  return m;
}

}  // namespace

TEST(BackgroundConfig, RejectsBadValues) {
  EXPECT_TRUE(BackgroundConfig{}.validate());
  const auto bad = [](auto mutate) {
    BackgroundConfig c;
    mutate(c);
    return !c.validate();
  };
  EXPECT_TRUE(bad([](BackgroundConfig& c) { c.learn_frames = 0; }));
  EXPECT_TRUE(bad([](BackgroundConfig& c) { c.luma_sigmas = 0; }));
  EXPECT_TRUE(bad([](BackgroundConfig& c) { c.chroma_sigmas = kNan; }));
  EXPECT_TRUE(bad([](BackgroundConfig& c) { c.depth_sigmas = -1; }));
  EXPECT_TRUE(bad([](BackgroundConfig& c) { c.luma_relative = 1.5f; }));
  EXPECT_TRUE(bad([](BackgroundConfig& c) { c.depth_match_colour_factor = 0.5f; }));
  EXPECT_TRUE(bad([](BackgroundConfig& c) { c.min_depth_validity = 0; }));
  EXPECT_TRUE(bad([](BackgroundConfig& c) { c.adapt_rate = 1; }));
  EXPECT_TRUE(bad([](BackgroundConfig& c) { c.depth_floor_m = kNan; }));
  BackgroundModel m;
  BackgroundConfig c;
  c.learn_frames = -3;
  EXPECT_FALSE(m.init(c, kSize));
  EXPECT_FALSE(m.init(BackgroundConfig{}, cv::Size(0, 10)));
}

TEST(BackgroundModel, RejectsBadInput) {
  BackgroundModel m;
  const cv::Mat img = texture(kSize, 1), depth = plane(kSize, 3.f);
  EXPECT_FALSE(m.apply(img, depth)) << "apply before init";
  ASSERT_TRUE(m.init(BackgroundConfig{}, kSize));
  EXPECT_FALSE(m.apply(texture({81, 60}, 1), depth));
  EXPECT_FALSE(m.apply(cv::Mat(kSize, CV_8UC1, cv::Scalar(9)), depth));
  EXPECT_FALSE(m.apply(cv::Mat(kSize, CV_32FC3, cv::Scalar::all(9)), depth));
  EXPECT_FALSE(m.apply(img, cv::Mat(kSize, CV_64FC1, cv::Scalar(3))));
  EXPECT_FALSE(m.apply(img, plane({80, 61}, 3.f)));
  EXPECT_FALSE(m.apply(cv::Mat(), depth));
  EXPECT_EQ(m.frames_learnt(), 0) << "a rejected frame must not be learnt";
  EXPECT_TRUE(m.apply(img, depth));
  EXPECT_TRUE(m.apply(img, cv::Mat())) << "an empty depth means colour only";
  EXPECT_EQ(m.frames_learnt(), 2);
}

TEST(BackgroundModel, LearnsForLearnFramesWithAnEmptyMask) {
  BackgroundConfig cfg;
  cfg.learn_frames = 10;
  BackgroundModel m;
  ASSERT_TRUE(m.init(cfg, kSize));
  const cv::Mat scene = texture(kSize, 2);
  for (int i = 0; i < cfg.learn_frames; ++i) {
    EXPECT_FALSE(m.ready());
    EXPECT_EQ(m.frames_learnt(), i);
    // Even a wildly different frame is learnt, not classified.
    ASSERT_TRUE(m.apply(i == 5 ? texture(kSize, 99) : shot(scene, 1.0, i), plane(kSize, 3.f)));
    EXPECT_EQ(cv::countNonZero(m.foreground()), 0);
    EXPECT_EQ(m.foreground_fraction(), 0.0);
  }
  EXPECT_TRUE(m.ready());
  EXPECT_EQ(m.frames_learnt(), cfg.learn_frames);
  ASSERT_TRUE(m.apply(shot(scene, 1.0, 50), plane(kSize, 3.f)));
  EXPECT_EQ(m.foreground().type(), CV_8UC1);
  EXPECT_EQ(m.foreground().size(), kSize);
  EXPECT_LT(m.foreground_fraction(), 0.01);
}

// Depth first: nearer is foreground whatever the colour; matching depth is
// background unless the colour is far off; unknown depth leaves it to colour.
TEST(BackgroundModel, DepthEvidenceComesFirst) {
  const cv::Mat scene = texture(kSize, 3);
  BackgroundModel m = learnt(scene);
  const int n = kSquare.area();
  const auto run = [&](const cv::Mat& img, const cv::Mat& depth) {
    EXPECT_TRUE(m.apply(img, depth));
    return count_fg(m.foreground(), kSquare);
  };
  const cv::Mat same = shot(scene, 1.0, 7);
  cv::Mat nearer = plane(kSize, 3.f);
  nearer(kSquare).setTo(2.0);
  EXPECT_EQ(run(same, nearer), n) << "nearer with the background's colour";

  cv::Mat farther = plane(kSize, 3.f);
  farther(kSquare).setTo(5.0);
  EXPECT_EQ(run(same, farther), 0) << "farther (a stereo outlier or revealed background)";

  // +45 grey levels: beyond the colour tolerance (12 + 15% of 100..160 =
  // 27..36), within twice it.
  cv::Mat brighter = same.clone();
  brighter(kSquare) += cv::Scalar::all(45);
  cv::Mat unknown = plane(kSize, 3.f);
  unknown(kSquare).setTo(static_cast<double>(kNan));
  EXPECT_EQ(run(brighter, plane(kSize, 3.f)), 0) << "matching depth outweighs a moderate colour change";
  EXPECT_GT(run(brighter, unknown), n * 9 / 10) << "without depth, colour decides";
  EXPECT_EQ(run(same, unknown), 0) << "unknown depth alone is no evidence";

  cv::Mat recoloured = same.clone();
  recoloured(kSquare).setTo(cv::Scalar(20, 200, 240));
  EXPECT_GT(run(recoloured, plane(kSize, 3.f)), n * 9 / 10) << "matching depth, very different colour";
}

// Harville: where the background never had a valid depth, a valid near depth
// is foreground even when the colour matches; a valid far one is not.
TEST(BackgroundModel, ValidNearDepthOverUnknownBackgroundIsForeground) {
  const cv::Mat scene = texture(kSize, 4);
  BackgroundModel m = learnt(scene, {}, kSquare);
  const cv::Mat same = shot(scene, 1.0, 8);
  cv::Mat depth = plane(kSize, 3.f);
  depth(kSquare).setTo(static_cast<double>(kNan));
  ASSERT_TRUE(m.apply(same, depth));
  EXPECT_EQ(count_fg(m.foreground(), kSquare), 0);
  depth(kSquare).setTo(2.0);
  ASSERT_TRUE(m.apply(same, depth));
  EXPECT_EQ(count_fg(m.foreground(), kSquare), kSquare.area());
  depth(kSquare).setTo(6.0);  // beyond unknown_background_near_m
  ASSERT_TRUE(m.apply(same, depth));
  EXPECT_EQ(count_fg(m.foreground(), kSquare), 0);
}

// Ghosts heal. Something at 2 m stood in the square all through learning
// and then went, uncovering the textured wall at 3 m (another colour): the
// pixels are foreground until heal_frames frames of the farther depth have
// passed, then background, with the wall's colour learnt.
TEST(BackgroundModel, AGhostHealsAfterHealFramesOfTheFartherWall) {
  const cv::Mat wall = texture(kSize, 20), with_object = painted(wall, cv::Scalar(40, 60, 200));
  BackgroundConfig cfg;
  BackgroundModel m;
  ASSERT_TRUE(m.init(cfg, kSize));
  for (int i = 0; i < cfg.learn_frames; ++i) ASSERT_TRUE(m.apply(shot(with_object, 1.0, 200 + i), square_at(2.f)));
  int healed_at = -1;
  for (int i = 0; i < 2 * cfg.heal_frames && healed_at < 0; ++i) {
    ASSERT_TRUE(m.apply(shot(wall, 1.0, 300 + i), plane(kSize, 3.f)));
    if (count_fg(m.foreground(), kSquare) == 0) healed_at = i + 1;
    else EXPECT_GT(count_fg(m.foreground(), kSquare), kSquare.area() * 9 / 10) << "frame " << i;
  }
  EXPECT_EQ(healed_at, cfg.heal_frames);
  EXPECT_EQ(m.healed_pixels(), kSquare.area());
  // The wall's colour and depth are learnt: it stays background, and the
  // object coming back is foreground again.
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(m.apply(shot(wall, 1.0, 400 + i), plane(kSize, 3.f)));
  EXPECT_EQ(count_fg(m.foreground(), kSquare), 0);
  ASSERT_TRUE(m.apply(shot(with_object, 1.0, 500), square_at(kNan)));
  EXPECT_GT(count_fg(m.foreground(), kSquare), kSquare.area() * 9 / 10) << "by colour alone";
  // A matching depth between farther ones resets the count (stereo noise
  // is not a ghost); an unmatched one holds it.
  for (const float between : {3.f, kNan}) {
    BackgroundModel noisy;
    ASSERT_TRUE(noisy.init(cfg, kSize));
    for (int i = 0; i < cfg.learn_frames; ++i) ASSERT_TRUE(noisy.apply(shot(wall, 1.0, 600 + i), plane(kSize, 3.f)));
    const cv::Mat farther = square_at(4.f), other = square_at(between);
    for (int i = 0; i < 2 * cfg.heal_frames; ++i)
      ASSERT_TRUE(noisy.apply(shot(wall, 1.0, 700 + i), i % 2 ? other : farther));
    EXPECT_EQ(noisy.healed_pixels(), std::isnan(between) ? kSquare.area() : 0) << "between: " << between;
  }
}

// Harville's farthest mode: someone stood in the square for the first third
// of learning, then the wall showed. The background is the wall, not a mean
// between the two, so a person at 2.5 m there afterwards is foreground.
TEST(BackgroundModel, LearnsTheFarthestDepthModeNotTheMean) {
  const cv::Mat wall = texture(kSize, 21), with_person = painted(wall, cv::Scalar(90, 120, 170));
  BackgroundConfig cfg;
  BackgroundModel m;
  ASSERT_TRUE(m.init(cfg, kSize));
  for (int i = 0; i < cfg.learn_frames; ++i) {
    const bool present = i < cfg.learn_frames / 3;
    ASSERT_TRUE(m.apply(shot(present ? with_person : wall, 1.0, 800 + i), square_at(present ? 2.f : 3.f)));
  }
  const BackgroundModel::PixelDepth p = m.depth_at(kSquare.x + 5, kSquare.y + 5);
  EXPECT_NEAR(p.z, 3.f, 0.01f);
  EXPECT_LT(p.sigma, 0.01f);
  EXPECT_FLOAT_EQ(p.validity, 1.f);
  EXPECT_EQ(p.age, 0.f) << "its colour saw the person too: relearnt";
  ASSERT_TRUE(m.apply(shot(wall, 1.0, 900), plane(kSize, 3.f)));
  EXPECT_EQ(count_fg(m.foreground(), kSquare), 0);
  ASSERT_TRUE(m.apply(shot(wall, 1.0, 901), square_at(2.5f)));
  EXPECT_EQ(count_fg(m.foreground(), kSquare), kSquare.area());
}

// forget(): a person stood still all through learning and is background.
// Unlearnt, with the wall's depth found beside them, they are foreground
// while they stay, and once they leave the uncovered wall is background at
// once (the depth matches; the colour, unlearnt, is no evidence) and its
// colour is learnt within colour_frames.
TEST(BackgroundModel, AForgottenPersonIsForegroundAndTheirPlaceRelearnt) {
  const cv::Mat wall = texture(kSize, 22), with_person = painted(wall, cv::Scalar(90, 120, 170));
  const cv::Mat person_depth = square_at(2.f);
  BackgroundConfig cfg;
  BackgroundModel m;
  ASSERT_TRUE(m.init(cfg, kSize));
  for (int i = 0; i < cfg.learn_frames; ++i) ASSERT_TRUE(m.apply(shot(with_person, 1.0, 1000 + i), person_depth));
  ASSERT_TRUE(m.apply(shot(with_person, 1.0, 1100), person_depth));
  EXPECT_EQ(count_fg(m.foreground(), kSquare), 0) << "learnt";
  cv::Mat mask = cv::Mat::zeros(kSize, CV_8UC1);
  mask(kSquare).setTo(255);
  const cv::Rect roi(kSquare.x - 4, kSquare.y - 4, kSquare.width + 8, kSquare.height + 8);
  m.forget(mask, roi, 3.f);
  for (int i = 0; i < 40; ++i) {
    ASSERT_TRUE(m.apply(shot(with_person, 1.0, 1200 + i), person_depth));
    ASSERT_EQ(count_fg(m.foreground(), kSquare), kSquare.area()) << "frame " << i;
  }
  ASSERT_TRUE(m.apply(shot(wall, 1.0, 1300), plane(kSize, 3.f)));
  EXPECT_EQ(count_fg(m.foreground(), kSquare), 0);
  for (int i = 0; i < cfg.colour_frames; ++i) ASSERT_TRUE(m.apply(shot(wall, 1.0, 1301 + i), plane(kSize, 3.f)));
  ASSERT_TRUE(m.apply(shot(wall, 1.0, 1400), square_at(kNan)));
  EXPECT_EQ(count_fg(m.foreground(), kSquare), 0) << "the wall's colour, learnt";
  ASSERT_TRUE(m.apply(shot(with_person, 1.0, 1401), square_at(kNan)));
  EXPECT_GT(count_fg(m.foreground(), kSquare), kSquare.area() * 9 / 10) << "the person's colour is not the wall's";
  // Outside the mask nothing changed.
  EXPECT_FLOAT_EQ(m.depth_at(kSquare.x - 2, kSquare.y).z, 3.f);
}

// A forgotten person whose pixels have no depth (a plain shirt) is held
// foreground for forget_hold_frames; renew() keeps the hold while they are
// found again, and once it runs out colour decides again.
TEST(BackgroundModel, AForgottenPixelWithoutDepthIsHeldThenRenewed) {
  const cv::Mat wall = texture(kSize, 23), with_person = painted(wall, cv::Scalar(90, 120, 170));
  BackgroundConfig cfg;
  BackgroundModel m;
  ASSERT_TRUE(m.init(cfg, kSize));
  for (int i = 0; i < cfg.learn_frames; ++i) ASSERT_TRUE(m.apply(shot(with_person, 1.0, 1500 + i), square_at(2.f)));
  cv::Mat mask = cv::Mat::zeros(kSize, CV_8UC1);
  mask(kSquare).setTo(255);
  m.forget(mask, kSquare, 3.f);
  const cv::Mat no_depth = square_at(kNan);
  int frame = 0;
  for (int renewals = 0; renewals < 3; ++renewals) {
    // Renewed before the hold runs out, as the detector does each frame it
    // finds the person again.
    for (int i = 0; i + 1 < cfg.forget_hold_frames; ++i, ++frame) {
      ASSERT_TRUE(m.apply(shot(with_person, 1.0, 1600 + frame), no_depth));
      ASSERT_EQ(count_fg(m.foreground(), kSquare), kSquare.area()) << "frame " << frame;
    }
    m.renew(mask, kSquare);
  }
  for (int i = 0; i < cfg.forget_hold_frames + 1; ++i, ++frame)
    ASSERT_TRUE(m.apply(shot(with_person, 1.0, 1600 + frame), no_depth));
  EXPECT_EQ(count_fg(m.foreground(), kSquare), 0) << "the hold ran out: background until its colour is relearnt";
  // renew() touches only pixels forget() took: elsewhere nothing is held.
  const cv::Rect left(0, 0, 20, 60);
  cv::Mat everywhere = cv::Mat(kSize, CV_8UC1, cv::Scalar(255));
  m.renew(everywhere, cv::Rect(0, 0, kSize.width, kSize.height));
  cv::Mat d = plane(kSize, 3.f);
  d(left).setTo(static_cast<double>(kNan));
  ASSERT_TRUE(m.apply(shot(wall, 1.0, 1700), d));
  EXPECT_EQ(count_fg(m.foreground(), left), 0);
}

TEST(BackgroundModel, TracksAGlobalLightingGain) {
  const cv::Mat scene = texture(kSize, 5);
  BackgroundConfig untracked;
  untracked.track_gain = false;
  BackgroundModel on = learnt(scene), off = learnt(scene, untracked);
  for (double gain : {0.7, 1.25}) {
    const cv::Mat img = shot(scene, gain, 11);
    // Colour only: depth would hide the lighting from the classification.
    ASSERT_TRUE(on.apply(img, cv::Mat()));
    ASSERT_TRUE(off.apply(img, cv::Mat()));
    std::printf("gain %.2f: estimated %.3f, false foreground %.2f%% tracked, %.2f%% untracked\n", gain, on.gain(),
                100 * on.foreground_fraction(), 100 * off.foreground_fraction());
    EXPECT_NEAR(on.gain(), gain, 0.02);
    EXPECT_LT(on.foreground_fraction(), 0.002);
    EXPECT_GT(off.foreground_fraction(), 0.2) << "the test scene must need the tracking";
  }
}

// Slow local change is followed at background pixels; foreground is never
// absorbed, so an object that has stood still is still foreground by colour
// when its depth evidence goes.
TEST(BackgroundModel, AdaptsBackgroundButNeverAbsorbsForeground) {
  const cv::Mat scene = texture(kSize, 6);
  BackgroundConfig frozen;
  frozen.adapt_rate = 0.f;
  BackgroundModel adapting = learnt(scene), fixed = learnt(scene, frozen);
  const cv::Rect left(0, 0, 20, 60);
  cv::Mat object = scene.clone();
  object(kSquare).setTo(cv::Scalar(40, 40, 200));
  cv::Mat depth = plane(kSize, 3.f);
  depth(kSquare).setTo(2.0);
  for (int i = 0; i < 400; ++i) {
    // The left strip brightens by 0.1 grey levels a frame (+40 at the end);
    // the model lags by rate / drift = 20 grey levels, inside the tolerance.
    cv::Mat img = shot(object, 1.0, 1000 + i);
    cv::Mat strip;
    scene(left).convertTo(strip, CV_8UC3, 1.0, 0.1 * i);
    cv::Mat noisy = shot(strip, 1.0, 5000 + i);
    noisy.copyTo(img(left));
    cv::Mat d = depth.clone();
    d(left).setTo(static_cast<double>(kNan));  // colour alone judges the strip
    ASSERT_TRUE(adapting.apply(img, d));
    ASSERT_TRUE(fixed.apply(img, d));
  }
  const int strip_adapting = count_fg(adapting.foreground(), left), strip_fixed = count_fg(fixed.foreground(), left);
  std::printf("brightened strip: %d foreground pixels adapting, %d frozen (of %d)\n", strip_adapting, strip_fixed,
              left.area());
  EXPECT_LT(strip_adapting, left.area() / 100);
  EXPECT_GT(strip_fixed, left.area() / 10);
  // 27 s later (15 fps), remove the depth evidence: the colour model must not have
  // learnt the object.
  cv::Mat d = plane(kSize, 3.f);
  d(kSquare).setTo(static_cast<double>(kNan));
  ASSERT_TRUE(adapting.apply(shot(object, 1.0, 9999), d));
  EXPECT_EQ(count_fg(adapting.foreground(), kSquare), kSquare.area());
}

TEST(BackgroundModel, ResetRelearns) {
  const cv::Mat a = texture(kSize, 7), b = texture(kSize, 8);
  BackgroundConfig cfg;
  cfg.learn_frames = 8;
  BackgroundModel m = learnt(a, cfg);
  ASSERT_TRUE(m.apply(shot(b, 1.0, 1), cv::Mat()));
  EXPECT_GT(m.foreground_fraction(), 0.5);
  m.reset();
  EXPECT_FALSE(m.ready());
  EXPECT_EQ(m.frames_learnt(), 0);
  EXPECT_EQ(m.foreground_fraction(), 0.0);
  EXPECT_EQ(cv::countNonZero(m.foreground()), 0);
  for (int i = 0; i < cfg.learn_frames; ++i) ASSERT_TRUE(m.apply(shot(b, 1.0, 10 + i), cv::Mat()));
  ASSERT_TRUE(m.ready());
  ASSERT_TRUE(m.apply(shot(b, 1.0, 30), cv::Mat()));
  EXPECT_LT(m.foreground_fraction(), 0.01);
  ASSERT_TRUE(m.apply(shot(a, 1.0, 31), cv::Mat()));
  EXPECT_GT(m.foreground_fraction(), 0.5);
}

TEST(BackgroundModel, MorphologyRemovesSpecks) {
  const cv::Mat scene = texture(kSize, 9);
  BackgroundConfig raw;
  raw.morphology = false;
  BackgroundModel open = learnt(scene), plain = learnt(scene, raw);
  cv::Mat depth = plane(kSize, 3.f);
  depth.at<float>(10, 10) = 1.f;  // single-pixel stereo outliers
  depth.at<float>(40, 60) = 1.f;
  depth(kSquare).setTo(1.5);  // and a real object
  const cv::Mat img = shot(scene, 1.0, 3);
  ASSERT_TRUE(open.apply(img, depth));
  ASSERT_TRUE(plain.apply(img, depth));
  EXPECT_EQ(plain.foreground().at<std::uint8_t>(10, 10), 255);
  EXPECT_EQ(open.foreground().at<std::uint8_t>(10, 10), 0);
  EXPECT_EQ(open.foreground().at<std::uint8_t>(40, 60), 0);
  EXPECT_EQ(count_fg(open.foreground(), kSquare), kSquare.area());
  EXPECT_EQ(cv::countNonZero(open.foreground()), kSquare.area());
}

// Widths that are not a multiple of the 8- and 16-pixel vector steps, and
// images that are views into larger ones (row stride != width).
TEST(BackgroundModel, OddWidthsAndImageViews) {
  const cv::Size size(83, 61);
  const cv::Rect edge(70, 10, 13, 30);  // reaches the last column
  const cv::Mat scene = texture(size, 12);
  BackgroundModel m = learnt(scene);
  cv::Mat big_img(100, 120, CV_8UC3, cv::Scalar::all(0)), big_depth(100, 120, CV_32FC1, cv::Scalar(0));
  const cv::Rect view(cv::Point(9, 17), size);
  cv::Mat img = big_img(view), depth = big_depth(view);
  shot(scene, 1.0, 77).copyTo(img);
  depth.setTo(3.0);
  depth(edge).setTo(1.5);
  ASSERT_FALSE(img.isContinuous());
  ASSERT_TRUE(m.apply(img, depth));
  EXPECT_EQ(count_fg(m.foreground(), edge), edge.area());
  EXPECT_EQ(cv::countNonZero(m.foreground()), edge.area());
  // Colour only, the object recoloured: the tail pixels go through the
  // same rules.
  img(edge).setTo(cv::Scalar(20, 200, 240));
  ASSERT_TRUE(m.apply(img, cv::Mat()));
  EXPECT_EQ(count_fg(m.foreground(), edge), edge.area());
  EXPECT_EQ(cv::countNonZero(m.foreground()), edge.area());
}

// No heap allocation per frame after init, learning or classifying, with or
// without depth. The counting hook sees cv::Mat buffers too (OpenCV's
// allocator news a UMatData header for each), checked first.
TEST(BackgroundModel, ApplyDoesNotAllocate) {
  {
    const auto before = realtime::thread_allocations();
    cv::Mat probe(10, 10, CV_8UC1);
    ASSERT_GT(realtime::thread_allocations(), before) << "the hook must see cv::Mat allocations";
  }
  const cv::Size size(320, 240);
  const cv::Mat scene = texture(size, 10);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 4; ++i) frames.push_back(shot(scene, 1.0 - 0.05 * i, 20 + i));
  cv::Mat depth = plane(size, 3.f), holes = depth.clone(), none;
  holes(cv::Rect(100, 50, 80, 80)).setTo(static_cast<double>(kNan));
  holes(cv::Rect(10, 10, 40, 40)).setTo(1.0);
  BackgroundModel m;
  ASSERT_TRUE(m.init(BackgroundConfig{}, size));
  const void* mask = m.foreground().data;
  std::uint64_t allocations = 0;
  for (int round = 0; round < 2; ++round) {
    for (int i = 0; i < 41; ++i) {  // ends on a frame with a near object
      // Learn the plane, then alternate full depth, holes + an object, colour only.
      const cv::Mat* d = i < 30 || i % 3 == 0 ? &depth : (i % 3 == 1 ? &holes : &none);
      const realtime::AllocationScope scope;
      const Status s = m.apply(frames[static_cast<std::size_t>(i) % frames.size()], *d);
      allocations += scope.count();
      ASSERT_TRUE(s);
    }
    EXPECT_TRUE(m.ready());
    EXPECT_GT(m.foreground_fraction(), 0.0);
    m.reset();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(m.foreground().data, mask);
}
