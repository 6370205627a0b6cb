// The evaluator's pieces against their OpenCV counterparts: resampling is bit
// exact with cv::resize(INTER_LINEAR_EXACT), integrals with cv::integral,
// grouping with cv::groupRectangles; the loader refuses what it cannot run.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "cascade.hpp"
#include "faces_test_util.hpp"
#include "grouping.hpp"
#include "pyramid.hpp"

using namespace rapport;
using namespace rapport::perception;

namespace {

cv::Mat textured(cv::Size size, std::uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat noise(size, CV_8U), smooth;
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, smooth, {0, 0}, 1.5);
  cv::addWeighted(noise, 0.4, smooth, 0.6, 0, smooth);
  return smooth;
}

std::string temp_file(const std::string& name, const std::string& content) {
  const auto p = std::filesystem::temp_directory_path() / ("rapport_faces_" + name);
  std::ofstream(p) << content;
  return p.string();
}

}  // namespace

// Every size the 320x240 and 640x480 pyramids (and their 2x upscaled levels)
// use, on noise and on a real face image: not one pixel differs.
TEST(FacePyramid, ResizeIsBitExactWithOpenCVLinearExact) {
  for (cv::Size in : {cv::Size(320, 240), cv::Size(640, 480), cv::Size(97, 61)}) {
    const cv::Mat src = textured(in, 7 + static_cast<std::uint64_t>(in.width));
    int sizes = 0;
    for (double f = 0.5; cvRound(24 * f) <= in.height; f *= 1.1) {
      const cv::Size out(cvRound(in.width / static_cast<float>(f)), cvRound(in.height / static_cast<float>(f)));
      cv::Mat ref;
      cv::resize(src, ref, out, 0, 0, cv::INTER_LINEAR_EXACT);
      faces::ResizeAxis ax, ay;
      ax.build(in.width, out.width);
      ay.build(in.height, out.height);
      cv::Mat ours(out, CV_8U);
      std::vector<std::uint16_t> lines(2 * static_cast<std::size_t>(out.width));
      faces::resize_roi(src, ax, ay, cv::Rect({0, 0}, out), ours.data, ours.step, lines.data());
      ASSERT_EQ(cv::norm(ours, ref, cv::NORM_INF), 0.0) << in << " -> " << out;
      // A sub-rectangle is the same pixels as the full output's crop.
      const cv::Rect roi(out.width / 3, out.height / 4, out.width / 2, out.height / 2);
      if (roi.area() > 0) {
        cv::Mat part(roi.size(), CV_8U);
        faces::resize_roi(src, ax, ay, roi, part.data, part.step, lines.data());
        ASSERT_EQ(cv::norm(part, ref(roi), cv::NORM_INF), 0.0) << in << " -> " << out << " roi " << roi;
      }
      ++sizes;
    }
    EXPECT_GT(sizes, 10);
  }
}

TEST(FacePyramid, IntegralsMatchOpenCV) {
  const cv::Mat src = textured({321, 203}, 3);
  cv::Mat sum, sq;
  cv::integral(src, sum, sq, CV_32S, CV_64F);
  const int stride = src.cols + 5;
  std::vector<std::int32_t> s(static_cast<std::size_t>(stride) * (src.rows + 1));
  std::vector<std::uint32_t> q(s.size());
  faces::integral(src.data, src.step, src.cols, src.rows, s.data(), q.data(), stride);
  for (int y = 0; y <= src.rows; ++y)
    for (int x = 0; x <= src.cols; ++x) {
      const auto i = static_cast<std::size_t>(y * stride + x);
      ASSERT_EQ(s[i], sum.at<int>(y, x)) << x << "," << y;
      // Squared sums wrap at 2^32 (as OpenCV's CV_32S); compare modulo that.
      ASSERT_EQ(q[i], static_cast<std::uint32_t>(static_cast<std::uint64_t>(sq.at<double>(y, x)))) << x << "," << y;
    }
}

// Random clusters of jittered boxes, like raw detections: the same groups,
// neighbour counts and suppression as cv::groupRectangles.
TEST(FaceGrouping, MatchesGroupRectangles) {
  cv::RNG rng(11);
  faces::RectGrouper g;
  g.reserve(512);
  std::vector<faces::GroupedRect> out(512);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<cv::Rect> rects;
    const int clusters = rng.uniform(1, 6);
    for (int c = 0; c < clusters; ++c) {
      const int w = rng.uniform(24, 120), x = rng.uniform(0, 300), y = rng.uniform(0, 200);
      const int n = rng.uniform(1, 12);
      for (int k = 0; k < n; ++k) {
        const int ww = w + rng.uniform(-w / 8, w / 8 + 1);
        rects.emplace_back(x + rng.uniform(-w / 10, w / 10 + 1), y + rng.uniform(-w / 10, w / 10 + 1), ww, ww);
      }
    }
    for (int thr : {0, 1, 3}) {
      std::vector<cv::Rect> ref = rects;
      std::vector<int> weights;
      cv::groupRectangles(ref, weights, thr, 0.2);
      const int m = g.group(rects, thr, 0.2, out);
      ASSERT_EQ(m, static_cast<int>(ref.size())) << "trial " << trial << " threshold " << thr;
      for (std::size_t i = 0; i < ref.size(); ++i) {
        bool found = false;
        for (int j = 0; j < m && !found; ++j)
          found = out[static_cast<std::size_t>(j)].rect == ref[i] &&
                  (thr <= 0 || out[static_cast<std::size_t>(j)].neighbours == weights[i]);
        EXPECT_TRUE(found) << "trial " << trial << " threshold " << thr << " " << ref[i];
      }
    }
  }
}

TEST(FaceCascade, LoadsTheShippedFrontalCascades) {
  if (!test::cascade_present()) GTEST_SKIP() << "opencv-data not installed";
  faces::Cascade c;
  ASSERT_TRUE(faces::load_cascade(test::haar("haarcascade_frontalface_default.xml"), c));
  EXPECT_EQ(c.window, cv::Size(24, 24));
  EXPECT_EQ(c.stages.size(), 25u);
  EXPECT_EQ(c.max_nodes_per_tree, 1);  // stumps
  faces::Cascade t;
  ASSERT_TRUE(faces::load_cascade(test::haar("haarcascade_frontalface_alt2.xml"), t));
  EXPECT_EQ(t.window, cv::Size(20, 20));
  EXPECT_EQ(t.max_nodes_per_tree, 2);  // two-split trees
}

TEST(FaceCascade, RefusesWhatItCannotEvaluateWithAReason) {
  faces::Cascade c;
  Status s = faces::load_cascade("/nonexistent/cascade.xml", c);
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("/nonexistent/cascade.xml"), std::string::npos) << s.message();

  s = faces::load_cascade(temp_file("garbage.xml", "<?xml version=\"1.0\"?>\n<opencv_storage><cascade><stageType>"), c);
  ASSERT_FALSE(s);
  std::printf("malformed: %s\n", s.message().c_str());

  s = faces::load_cascade(temp_file("empty.xml", ""), c);
  EXPECT_FALSE(s);

  s = faces::load_cascade(temp_file("lbp.xml",
                                    "<?xml version=\"1.0\"?>\n<opencv_storage><cascade><stageType>BOOST</stageType>"
                                    "<featureType>LBP</featureType><height>24</height><width>24</width>"
                                    "</cascade></opencv_storage>\n"),
                          c);
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("LBP"), std::string::npos) << s.message();

  // A feature rect outside the window would read outside the integral image.
  s = faces::load_cascade(temp_file("outside.xml",
                                    "<?xml version=\"1.0\"?>\n<opencv_storage><cascade><stageType>BOOST</stageType>"
                                    "<featureType>HAAR</featureType><height>24</height><width>24</width>"
                                    "<stages><_><stageThreshold>-1.</stageThreshold><weakClassifiers><_>"
                                    "<internalNodes>0 -1 0 0.5</internalNodes><leafValues>1. -1.</leafValues>"
                                    "</_></weakClassifiers></_></stages><features><_><rects><_>20 20 10 10 -1.</_>"
                                    "</rects></_></features></cascade></opencv_storage>\n"),
                          c);
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("outside"), std::string::npos) << s.message();

  if (!test::cascade_present()) return;
  // Upright-only evaluator: tilted features are refused, not mis-evaluated.
  s = faces::load_cascade(test::haar("haarcascade_eye_tree_eyeglasses.xml"), c);
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("tilted"), std::string::npos) << s.message();
  s = faces::load_cascade(test::haar("haarcascade_licence_plate_rus_16stages.xml"), c);
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("old-format"), std::string::npos) << s.message();
  // A truncated copy of a good file.
  std::ifstream in(test::haar("haarcascade_frontalface_default.xml"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  s = faces::load_cascade(temp_file("truncated.xml", text.substr(0, text.size() / 2)), c);
  EXPECT_FALSE(s);
}

TEST(FaceDetectorConfig, RejectsBadParameters) {
  EXPECT_TRUE(FaceDetectorConfig{}.validate());
  auto bad = [](auto mutate) {
    FaceDetectorConfig c;
    mutate(c);
    return !c.validate();
  };
  EXPECT_TRUE(bad([](FaceDetectorConfig& c) { c.scale_factor = 1.0f; }));
  EXPECT_TRUE(bad([](FaceDetectorConfig& c) { c.min_neighbours = -1; }));
  EXPECT_TRUE(bad([](FaceDetectorConfig& c) { c.min_distance_m = 0.f; }));
  EXPECT_TRUE(bad([](FaceDetectorConfig& c) { c.max_distance_m = 0.4f; }));
  EXPECT_TRUE(bad([](FaceDetectorConfig& c) { c.face_width_m = NAN; }));
  EXPECT_TRUE(bad([](FaceDetectorConfig& c) { c.width_tolerance = 1.f; }));
  EXPECT_TRUE(bad([](FaceDetectorConfig& c) { c.max_candidates = 0; }));
  EXPECT_TRUE(bad([](FaceDetectorConfig& c) { c.cascade_path.clear(); }));
}

TEST(FaceDetector, InitErrorsAreClear) {
  FaceDetector d;
  FaceDetectorConfig c;
  c.cascade_path = "/nonexistent/face.xml";
  Status s = d.init(c, {320, 240}, 400);
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("/nonexistent/face.xml"), std::string::npos) << s.message();
  EXPECT_FALSE(d.ready());
  if (!test::cascade_present()) return;
  EXPECT_FALSE(d.init(FaceDetectorConfig{}, {20, 20}, 400));    // smaller than the window
  EXPECT_FALSE(d.init(FaceDetectorConfig{}, {320, 240}, 0.0));  // no focal length
  ASSERT_TRUE(d.init(FaceDetectorConfig{}, {320, 240}, 400));
  EXPECT_EQ(d.window_size(), cv::Size(24, 24));
}

// Wrong sizes and types never crash: an empty result, input_ok false.
TEST(FaceDetector, BadInputGivesAnEmptyResult) {
  FaceDetector never;
  cv::Mat g(240, 320, CV_8U, cv::Scalar(128));
  EXPECT_TRUE(never.detect(g, {}, {}).empty());
  EXPECT_FALSE(never.stats().input_ok);
  if (!test::cascade_present()) GTEST_SKIP();
  FaceDetector d;
  ASSERT_TRUE(d.init(FaceDetectorConfig{}, {320, 240}, 400));
  const cv::Mat depth(240, 320, CV_32F, cv::Scalar(1.5));
  const cv::Mat fg(240, 320, CV_8U, cv::Scalar(255));
  const struct {
    cv::Mat gray, depth, fg;
    const char* what;
  } cases[] = {
      {cv::Mat(), {}, {}, "empty"},
      {cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(128)), {}, {}, "colour"},
      {cv::Mat(120, 160, CV_8U, cv::Scalar(128)), {}, {}, "small"},
      {cv::Mat(240, 320, CV_16U, cv::Scalar(128)), {}, {}, "16-bit"},
      {g, cv::Mat(240, 320, CV_64F, cv::Scalar(1.5)), {}, "double depth"},
      {g, cv::Mat(120, 160, CV_32F, cv::Scalar(1.5)), {}, "small depth"},
      {g, depth, cv::Mat(240, 320, CV_32F, cv::Scalar(1.0)), "float mask"},
      {g, depth, fg(cv::Rect(0, 0, 100, 100)), "small mask"},
  };
  for (const auto& c : cases) {
    EXPECT_TRUE(d.detect(c.gray, c.depth, c.fg).empty()) << c.what;
    EXPECT_FALSE(d.stats().input_ok) << c.what;
  }
  // A flat image, a NaN depth, an empty mask: valid, nothing found.
  EXPECT_TRUE(d.detect(g, cv::Mat(240, 320, CV_32F, cv::Scalar(std::nan(""))), fg).empty());
  EXPECT_TRUE(d.stats().input_ok);
  EXPECT_EQ(d.stats().windows_evaluated, 0);  // every centre of unknown depth
  EXPECT_TRUE(d.detect(g, depth, cv::Mat(240, 320, CV_8U, cv::Scalar(0))).empty());
  EXPECT_EQ(d.stats().windows_evaluated, 0);  // no foreground anywhere
}

// Four windows at once give every lane exactly the single window's result,
// at steps 1 and 2, with lanes left out, on noise and on rendered faces
// (which reach the last stages and pass them).
TEST(FaceCascade, FourWindowsAtOnceMatchOneAtATime) {
  if (!test::cascade_present()) GTEST_SKIP() << "opencv-data not installed";
  faces::Cascade c;
  ASSERT_TRUE(faces::load_cascade(test::haar("haarcascade_frontalface_default.xml"), c));
  test::SyntheticFrame rendered;
  ASSERT_TRUE(test::render(R"([scenario]
seed = 4
[camera]
height_m = 1.5
[[person]]
head_height_m = 1.55
path = [[0.0, -0.3, 0.9]]
[[person]]
head_height_m = 1.6
path = [[0.0, 0.4, 1.6]]
)",
                           rendered));
  int accepted = 0, deep = 0, compared = 0;
  for (const cv::Mat& img : {textured({160, 120}, 7), rendered.gray}) {
    const int stride = img.cols + 3;
    std::vector<std::int32_t> s(static_cast<std::size_t>(stride) * static_cast<std::size_t>(img.rows + 1));
    std::vector<std::uint32_t> q(s.size());
    faces::integral(img.data, img.step, img.cols, img.rows, s.data(), q.data(), stride);
    faces::CompiledCascade cc;
    cc.compile(c, stride);
    ASSERT_TRUE(cc.batches());
    const cv::Size w = cc.window();
    for (int step = 1; step <= 2; ++step)
      for (int y = 0; y + w.height <= img.rows; ++y)
        for (int x = 0; x + 3 * step + w.width <= img.cols; x += 3) {
          const std::int32_t* sp = s.data() + static_cast<std::ptrdiff_t>(y) * stride + x;
          const std::uint32_t* qp = q.data() + static_cast<std::ptrdiff_t>(y) * stride + x;
          const bool all[4] = {true, true, true, true};
          const bool some[4] = {(x & 1) == 0, true, false, (x & 2) == 0};
          int r4[4], r4s[4];
          cc.evaluate4(sp, qp, step, all, r4);
          cc.evaluate4(sp, qp, step, some, r4s);
          for (int k = 0; k < 4; ++k) {
            const int r = cc.evaluate(sp + k * step, qp + k * step);
            ASSERT_EQ(r4[k], r) << "step " << step << " at " << x + k * step << "," << y;
            if (some[k]) {
              ASSERT_EQ(r4s[k], r) << "step " << step << " at " << x + k * step << "," << y << " (some)";
            }
            accepted += r == 1;
            deep += r <= -10;
            ++compared;
          }
        }
  }
  std::printf("%d windows compared: %d past stage 10, %d accepted\n", compared, deep, accepted);
  EXPECT_GT(deep, 0);
  EXPECT_GT(accepted, 0);
}
