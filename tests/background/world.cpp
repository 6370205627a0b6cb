#include "world.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "rapport/perception/stereo/stereo.hpp"

namespace rapport::test {

using namespace drivers::synthetic;

namespace {

constexpr const char* kPeople = R"(
[[person]]
id = 1
skin_tone = 2
head_height_m = 1.6
shirt_color = [205, 190, 170]
trousers_color = [60, 60, 70]
path = [[0.0, -2.8, 2.5], [2.0, -2.8, 2.5], [4.5, -0.2, 2.5], [16.5, -0.2, 2.5], [19.0, 2.8, 2.5]]

[[person]]
id = 2
skin_tone = 4
hair_color = [20, 20, 20]
shirt_color = [160, 60, 50]
head_height_m = 1.75
path = [[0.0, -2.8, 4.2], [10.0, -2.8, 4.2], [22.0, 2.8, 4.2]]
left_arm = [[0.0, "down"], [14.0, "waving"], [17.0, "down"]]
)";

}  // namespace

Scenario walk_in_scenario(double duration_s) { return room_with(kPeople, "background_walk_in", duration_s); }

Scenario room_with(const std::string& people_toml, const std::string& name, double duration_s) {
  // The default room and distractors, without the default's people.
  std::string toml(default_scenario_toml());
  toml = toml.substr(0, toml.find("[[person]]")) + people_toml;
  auto sc = parse_scenario(toml, name, ".");
  if (!sc) {
    std::fprintf(stderr, "%s\n", sc.message().c_str());
    std::abort();
  }
  Scenario s = std::move(sc.value());
  s.name = name;
  s.fps = kFps;
  s.duration_s = duration_s;
  s.lighting.gain.clear();  // constant; tests add their own schedule
  return s;
}

Scenario without_people(Scenario s) {
  s.people.clear();
  return s;
}

void truth_foreground(const cv::Mat& depth, const cv::Mat& empty_depth, cv::Mat& out, float tol_m) {
  out.create(depth.size(), CV_8UC1);
  for (int y = 0; y < depth.rows; ++y) {
    const float* d = depth.ptr<float>(y);
    const float* e = empty_depth.ptr<float>(y);
    std::uint8_t* o = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < depth.cols; ++x) {
      // NaN (nothing hit) on exactly one side is a change too.
      const bool dn = std::isnan(d[x]), en = std::isnan(e[x]);
      o[x] = (dn != en || (!dn && std::fabs(d[x] - e[x]) > tol_m)) ? 255 : 0;
    }
  }
}

cv::Mat blob_mask(cv::Size size, double fraction, std::uint64_t seed) {
  cv::Mat mask(size, CV_8UC1, cv::Scalar(0));
  cv::RNG rng(seed);
  const double scale = size.width / 320.0;
  const double target = fraction * static_cast<double>(size.area());
  while (cv::countNonZero(mask) < target) {
    for (int k = 0; k < 8; ++k) {
      const cv::Point c(rng.uniform(0, size.width), rng.uniform(0, size.height));
      const int r = static_cast<int>(std::lround(scale * rng.uniform(3.0, 10.0)));
      cv::circle(mask, c, r, cv::Scalar(255), cv::FILLED);
    }
  }
  return mask;
}

Holes::Holes(cv::Size size, double fraction, std::uint64_t seed) {
  fixed_ = blob_mask(size, fraction / 2, seed);
  for (std::uint64_t k = 0; k < 16; ++k) moving_.push_back(blob_mask(size, fraction / 2, seed + 1 + k));
}

void Holes::apply(const cv::Mat& depth, std::uint64_t frame, cv::Mat& out) const {
  depth.copyTo(out);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  out.setTo(static_cast<double>(nan), fixed_);
  out.setTo(static_cast<double>(nan), moving_[frame % moving_.size()]);
}

Score score(const cv::Mat& fg, const cv::Mat& truth, const cv::Mat* roi) {
  Score s;
  for (int y = 0; y < fg.rows; ++y) {
    const std::uint8_t* f = fg.ptr<std::uint8_t>(y);
    const std::uint8_t* t = truth.ptr<std::uint8_t>(y);
    const std::uint8_t* r = roi ? roi->ptr<std::uint8_t>(y) : nullptr;
    for (int x = 0; x < fg.cols; ++x) {
      if (r && !r[x]) continue;
      const bool p = f[x] == 255, q = t[x] != 0;
      s.tp += p && q;
      s.fp += p && !q;
      s.fn += !p && q;
      s.tn += !p && !q;
    }
  }
  return s;
}

const char* method_name(int m) {
  switch (m) {
    case OursTruthHoles: return "ours, truth depth + 20% holes";
    case OursStereo: return "ours, StereoBM depth";
    case OursColour: return "ours, colour only";
    case Mog2: return "MOG2, OpenCV defaults";
    case Mog2Slow: return "MOG2, our learning and rate";
    default: return "?";
  }
}

WorldRun run_world(const Scenario& sc, int frames, const perception::BackgroundConfig& config) {
  WorldRun run;
  SyntheticSource src(sc, {Pacing::AsFastAsPossible, {}, 0});
  SyntheticSource empty(without_people(sc), {Pacing::AsFastAsPossible, {}, 0});
  if (!src.open() || !empty.open()) std::abort();
  hal::StereoFrame f, ef;
  // The empty room is static: its depth is the same in every frame.
  if (empty.render(0, ef) != hal::GrabStatus::Ok) std::abort();
  const cv::Mat empty_depth = ef.truth.depth_m.clone();
  const cv::Size size = src.frame_size();

  perception::StereoMatcher sm;
  if (!sm.init(perception::StereoConfig{}, src.calibration(), perception::Reference::Right)) std::abort();
  std::array<perception::BackgroundModel, 3> ours;
  for (auto& m : ours)
    if (!m.init(config, size)) std::abort();
  cv::Ptr<cv::BackgroundSubtractorMOG2> mog = cv::createBackgroundSubtractorMOG2();
  cv::Ptr<cv::BackgroundSubtractorMOG2> mog_slow = cv::createBackgroundSubtractorMOG2(500, 16, false);
  const cv::Mat dilation = cv::getStructuringElement(cv::MORPH_RECT, {2 * kAwayPx + 1, 2 * kAwayPx + 1});
  const Holes holes(size, 0.2, 7);

  cv::Mat holed, truth, near, person1, mog_mask, mog_slow_mask, grown, away;
  double density = 0.0;
  for (int i = 0; i < frames; ++i) {
    const auto idx = static_cast<std::uint64_t>(i);
    if (src.render(idx, f) != hal::GrabStatus::Ok || !sm.compute(f.left, f.right)) std::abort();
    density += sm.density();
    holes.apply(f.truth.depth_m, idx, holed);
    if (!ours[0].apply(f.right, holed) || !ours[1].apply(f.right, sm.depth()) || !ours[2].apply(f.right, cv::Mat()))
      std::abort();
    mog->apply(f.right, mog_mask);  // 255 foreground, 127 shadow (counted as background)
    mog_slow->apply(f.right, mog_slow_mask,
                    i < config.learn_frames ? 1.0 / (i + 1) : static_cast<double>(config.adapt_rate));
    truth_foreground(f.truth.depth_m, empty_depth, truth);
    const double truth_fraction = static_cast<double>(cv::countNonZero(truth)) / static_cast<double>(size.area());
    if (i < config.learn_frames) {
      run.learning_truth = std::max(run.learning_truth, truth_fraction);
      continue;
    }
    cv::compare(f.truth.depth_m, static_cast<double>(kPerson1MaxDepthM), near, cv::CMP_LT);
    cv::bitwise_and(truth, near, person1);
    cv::dilate(truth, grown, dilation);
    cv::bitwise_not(grown, away);
    FrameRecord r;
    r.frame = idx;
    r.t = sc.time_of(idx);
    r.truth_fraction = truth_fraction;
    r.gain = ours[0].gain();
    r.standing = r.t >= kStandFromS && r.t <= kStandToS;
    const cv::Mat* masks[kMethods] = {&ours[0].foreground(), &ours[1].foreground(), &ours[2].foreground(), &mog_mask,
                                      &mog_slow_mask};
    for (int m = 0; m < kMethods; ++m) {
      r.all[static_cast<std::size_t>(m)] = score(*masks[m], truth);
      r.person1[static_cast<std::size_t>(m)] = score(*masks[m], person1, &near);
      r.away[static_cast<std::size_t>(m)] = score(*masks[m], truth, &away);
    }
    run.frames.push_back(r);
  }
  run.stereo_density = frames ? density / frames : 0.0;
  return run;
}

Summary summarise(const WorldRun& run, int method, double min_fraction, bool person1, double t_from, double t_to) {
  Summary s;
  std::vector<double> p, r;
  for (const FrameRecord& f : run.frames) {
    if (f.t < t_from || f.t >= t_to) continue;
    const Score& sc = person1 ? f.person1[static_cast<std::size_t>(method)] : f.all[static_cast<std::size_t>(method)];
    if (person1 ? sc.tp + sc.fn < 500 : f.truth_fraction < min_fraction) continue;
    p.push_back(sc.precision());
    r.push_back(sc.recall());
    s.pooled += sc;
  }
  s.frames = static_cast<int>(p.size());
  if (p.empty()) return s;
  const auto mean = [](const std::vector<double>& v) {
    double a = 0;
    for (double x : v) a += x;
    return a / static_cast<double>(v.size());
  };
  s.mean_precision = mean(p);
  s.mean_recall = mean(r);
  std::sort(p.begin(), p.end());
  std::sort(r.begin(), r.end());
  s.min_precision = p.front();
  s.min_recall = r.front();
  s.p10_precision = p[p.size() / 10];
  s.p10_recall = r[r.size() / 10];
  return s;
}

void print_summary(const char* title, const Summary& s) {
  std::printf("  %-30s frames %4d  precision mean %.3f p10 %.3f min %.3f | recall mean %.3f p10 %.3f min %.3f\n", title,
              s.frames, s.mean_precision, s.p10_precision, s.min_precision, s.mean_recall, s.p10_recall, s.min_recall);
}

}  // namespace rapport::test
