// Procedural faces are faces to Viola-Jones: OpenCV's Haar frontal cascade
// finds them where the truth says the face is.
#include <cmath>
#include <cstdio>
#include <fstream>

#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "synth_test_util.hpp"

namespace rapport::drivers::synthetic {
namespace {

using testing::parse_or_die;
using testing::render_frame;

std::string cascade_path() { return std::string(RAPPORT_HAAR_DIR) + "/haarcascade_frontalface_default.xml"; }

bool overlaps(const cv::Rect& det, const cv::Rect& truth) {
  return (det & truth).area() >= 0.3 * std::min(det.area(), truth.area());
}

// Native resolution first; faces below the cascade's 24 px window get a 2x
// upscale, as a detector on a 320x240 camera must do at 3 m.
bool detect(cv::CascadeClassifier& cc, const cv::Mat& bgr, const cv::Rect& truth) {
  cv::Mat g, up;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  std::vector<cv::Rect> faces;
  cc.detectMultiScale(g, faces, 1.05, 3);
  for (const auto& r : faces)
    if (overlaps(r, truth)) return true;
  cv::resize(g, up, {}, 2, 2, cv::INTER_LINEAR);
  cc.detectMultiScale(up, faces, 1.05, 3);
  for (const auto& r : faces)
    if (overlaps(cv::Rect(r.x / 2, r.y / 2, r.width / 2, r.height / 2), truth)) return true;
  return false;
}

TEST(SyntheticFaces, HaarFindsProceduralFacesAt1To3Metres) {
  if (!std::ifstream(cascade_path()).good()) GTEST_SKIP() << "no Haar cascade at " << cascade_path();
  cv::CascadeClassifier cc(cascade_path());
  ASSERT_FALSE(cc.empty());
  int native_hits = 0, cases = 0;
  for (int tone = 0; tone <= 5; ++tone)
    for (bool smile : {false, true})
      for (double z : {1.0, 2.0, 3.0}) {
        // Camera raised to 1.5 m so a 1.55 m head is in view even at 1 m.
        const Scenario sc = parse_or_die("[camera]\nheight_m = 1.5\n[[person]]\nhead_height_m = 1.55\nskin_tone = " +
                                         std::to_string(tone) + "\nsmile = [[0.0, " + (smile ? "true" : "false") +
                                         "]]\npath = [[0.0, 0.1, " + std::to_string(z) + "]]\n");
        hal::StereoFrame f;
        render_frame(sc, f);
        const cv::Rect truth = f.truth.people[0].face_rect;
        EXPECT_TRUE(detect(cc, f.right, truth)) << "tone " << tone << " smile " << smile << " at " << z << " m";
        cv::Mat g;
        cv::cvtColor(f.right, g, cv::COLOR_BGR2GRAY);
        std::vector<cv::Rect> faces;
        cc.detectMultiScale(g, faces, 1.05, 3);
        ++cases;
        for (const auto& r : faces)
          if (overlaps(r, truth)) {
            ++native_hits;
            break;
          }
      }
  // Most are found without upscaling (all at 1 m; most at 2-3 m).
  EXPECT_GE(native_hits, cases * 3 / 4);
}

TEST(SyntheticFaces, SmileChangesTheMouthOnly) {
  const std::string base =
      "[camera]\nnoise_sigma = 0.0\nheight_m = 1.5\n[[person]]\nhead_height_m = 1.5\npath = [[0.0, 0.0, 1.0]]\n";
  hal::StereoFrame a, b;
  render_frame(parse_or_die(base + "smile = [[0.0, false]]\n"), a);
  render_frame(parse_or_die(base + "smile = [[0.0, true]]\n"), b);
  EXPECT_FALSE(a.truth.people[0].smile);
  EXPECT_TRUE(b.truth.people[0].smile);
  cv::Mat diff;
  cv::absdiff(a.right, b.right, diff);
  cv::Mat g;
  cv::cvtColor(diff, g, cv::COLOR_BGR2GRAY);
  const cv::Rect changed = cv::boundingRect(g > 20);
  const cv::Rect face = a.truth.people[0].face_rect;
  ASSERT_GT(changed.area(), 0);
  // Changes sit in the lower half of the face rectangle.
  EXPECT_TRUE((changed & face) == changed);
  EXPECT_GT(changed.y, face.y + face.height / 2);
}

TEST(SyntheticFaces, GenkiCropsWhenSharedDataPresent) {
  if (!testing::shared_dir_present()) GTEST_SKIP() << "no " << RAPPORT_SHARED_DIR;
  const std::string dir = std::string(RAPPORT_SHARED_DIR) + "/data/faces/genki4k";
  auto sc = parse_scenario("[faces]\nsource = \"genki\"\ndir = \"" + dir +
                               "\"\n[[person]]\npath = [[0.0, 0.0, 1.5]]\nsmile = [[0.0, true]]\n",
                           "genki.toml", ".");
  ASSERT_TRUE(sc.is_ok()) << sc.message();
  hal::StereoFrame f;
  render_frame(sc.value(), f);
  EXPECT_TRUE(f.truth.people[0].smile);
  EXPECT_GT(f.truth.people[0].visible_fraction, 0.9f);
  // A real crop is not the procedural face.
  auto proc = parse_or_die("[[person]]\npath = [[0.0, 0.0, 1.5]]\nsmile = [[0.0, true]]\n");
  hal::StereoFrame g;
  render_frame(proc, g);
  const cv::Rect r = f.truth.people[0].face_rect;
  EXPECT_GT(cv::norm(f.right(r), g.right(r), cv::NORM_L1) / r.area(), 10.0);
}

}  // namespace
}  // namespace rapport::drivers::synthetic

namespace rapport::drivers::synthetic {
namespace {

TEST(SyntheticFaces, FacePosterIsAFlatDistractorHaarAlsoFinds) {
  if (!std::ifstream(cascade_path()).good()) GTEST_SKIP() << "no Haar cascade";
  cv::CascadeClassifier cc(cascade_path());
  const Scenario sc = testing::parse_or_die(
      "[room]\ndepth_m = 2.5\n[[poster]]\nwall = \"back\"\ncenter = [0.3, 1.2]\nsize = [0.3, 0.45]\nkind = \"face\"\n");
  hal::StereoFrame f;
  testing::render_frame(sc, f);
  // Poster corners projected at the wall depth (right camera at x = 0, y = 1.2 m).
  const double z = 2.5;
  const cv::Rect poster(static_cast<int>(159.5 + 400 * 0.15 / z), static_cast<int>(119.5 - 400 * 0.225 / z),
                        static_cast<int>(400 * 0.3 / z), static_cast<int>(400 * 0.45 / z));
  EXPECT_TRUE(detect(cc, f.right, poster));
  // It is flat: every pixel of it is at the wall's depth.
  cv::Mat depth = f.truth.depth_m(poster);
  double lo = 0, hi = 0;
  cv::minMaxLoc(depth, &lo, &hi);
  EXPECT_NEAR(lo, z, 1e-3);
  EXPECT_NEAR(hi, z, 1e-3);
}

}  // namespace
}  // namespace rapport::drivers::synthetic

namespace rapport::drivers::synthetic {
namespace {

// Minification is filtered like a camera's pixels: a far face at 320x240
// matches the same frame rendered at 4x the resolution and area-averaged
// down (each pixel the mean of 16 samples over its footprint). Plain
// bilinear texture sampling misses by ~3.5 (3 m) and ~6 (5 m) grey levels
// RMS inside the face; the mip-mapped textures by ~1 and ~2.1.
TEST(SyntheticFaces, FarFacesMatchASupersampledRender) {
  for (double z : {3.0, 5.0}) {
    double se = 0;
    int n = 0;
    for (int tone : {1, 3}) {
      const std::string toml = "[camera]\nnoise_sigma = 0.0\nheight_m = 1.5\n[[person]]\nhead_height_m = 1.55\n"
                               "skin_tone = " +
                               std::to_string(tone) + "\npath = [[0.0, " + std::to_string(0.1 * tone) + ", " +
                               std::to_string(z) + "]]\n";
      hal::StereoFrame lo, hi;
      testing::render_frame(parse_or_die(toml), lo);
      Scenario big = parse_or_die(toml);
      big.camera.width = 1280;  // focal follows: 400 * 1280 / 320
      big.camera.height = 960;
      testing::render_frame(big, hi);
      cv::Mat ref;
      cv::resize(hi.right, ref, lo.right.size(), 0, 0, cv::INTER_AREA);
      // The face's interior: silhouettes alias the same with or without
      // texture filtering.
      const cv::Rect f = lo.truth.people[0].face_rect;
      const cv::Rect in(f.x + f.width / 5, f.y + f.height / 6, f.width * 3 / 5, f.height * 3 / 5);
      cv::Mat a, b, d;
      cv::cvtColor(lo.right(in), a, cv::COLOR_BGR2GRAY);
      cv::cvtColor(ref(in), b, cv::COLOR_BGR2GRAY);
      cv::absdiff(a, b, d);
      d.convertTo(d, CV_64F);
      se += d.dot(d);
      n += static_cast<int>(d.total());
    }
    const double rms = std::sqrt(se / n);
    std::printf("face at %.0f m: RMS %.2f grey levels from the supersampled render\n", z, rms);
    EXPECT_LT(rms, z < 4 ? 2.0 : 3.5) << z << " m";
  }
}

std::string genki_dir() { return std::string(RAPPORT_SHARED_DIR) + "/data/faces/genki4k"; }

// Posters follow [faces] source unless they say otherwise, so with GENKI
// people the printed faces are photographs too, and Haar finds them.
TEST(SyntheticFaces, FacePostersFollowTheFaceSource) {
  if (!std::ifstream(cascade_path()).good()) GTEST_SKIP() << "no Haar cascade";
  if (!std::ifstream(genki_dir() + "/labels.csv").good()) GTEST_SKIP() << "no " << genki_dir();
  const std::string room = "[room]\ndepth_m = 2.5\n";
  const std::string poster = "[[poster]]\nwall = \"back\"\ncenter = [0.3, 1.2]\nsize = [0.3, 0.45]\nkind = \"face\"\n";
  const std::string genki = "[faces]\nsource = \"genki\"\ndir = \"" + genki_dir() + "\"\n";
  hal::StereoFrame proc, photo, pinned;
  testing::render_frame(parse_or_die(room + poster), proc);
  testing::render_frame(parse_or_die(room + genki + poster), photo);
  testing::render_frame(parse_or_die(room + genki + poster + "face_source = \"procedural\"\n"), pinned);
  const double z = 2.5;
  const cv::Rect r(static_cast<int>(159.5 + 400 * 0.15 / z), static_cast<int>(119.5 - 400 * 0.225 / z),
                   static_cast<int>(400 * 0.3 / z), static_cast<int>(400 * 0.45 / z));
  EXPECT_GT(cv::norm(proc.right(r), photo.right(r), cv::NORM_L1) / r.area(), 10.0);  // a photograph now
  EXPECT_LT(cv::norm(proc.right(r), pinned.right(r), cv::NORM_L1) / r.area(), 4.0);  // only noise differs
  cv::CascadeClassifier cc(cascade_path());
  EXPECT_TRUE(detect(cc, photo.right, r));
  // Pinning a poster to GENKI needs the directory.
  auto bad = parse_scenario(poster + "face_source = \"genki\"\n", "p.toml", ".");
  ASSERT_FALSE(bad.is_ok());
  EXPECT_THAT(bad.message(), ::testing::HasSubstr("poster[0].face_source"));
}

}  // namespace
}  // namespace rapport::drivers::synthetic
