// visible_fraction: visible head+torso pixels over projected ones.
#include "synth_test_util.hpp"

namespace rapport::drivers::synthetic {
namespace {

using testing::parse_or_die;
using testing::render_frame;

std::string two_people(const std::string& first, const std::string& second) {
  return "[[person]]\nid = 1\npath = [[0.0, " + first + "]]\n[[person]]\nid = 2\npath = [[0.0, " + second + "]]\n";
}

TEST(SyntheticOcclusion, PersonBehindAnotherIsLessVisible) {
  hal::StereoFrame f;
  render_frame(parse_or_die(two_people("0.0, 2.0", "0.15, 3.5")), f);
  ASSERT_EQ(f.truth.count, 2);
  const hal::PersonTruth& front = f.truth.people[0];
  const hal::PersonTruth& back = f.truth.people[1];
  EXPECT_GT(front.visible_fraction, 0.95f);
  EXPECT_LT(back.visible_fraction, 0.5f);
  EXPECT_GT(back.visible_fraction, 0.0f);  // a sliver shows past the front person
  EXPECT_TRUE(back.in_view);
}

TEST(SyntheticOcclusion, IndependentOfListingOrder) {
  hal::StereoFrame a, b;
  render_frame(parse_or_die(two_people("0.0, 2.0", "0.15, 3.5")), a);
  render_frame(parse_or_die(two_people("0.15, 3.5", "0.0, 2.0")), b);
  EXPECT_FLOAT_EQ(a.truth.people[0].visible_fraction, b.truth.people[1].visible_fraction);
  EXPECT_FLOAT_EQ(a.truth.people[1].visible_fraction, b.truth.people[0].visible_fraction);
}

TEST(SyntheticOcclusion, SideBySideBothVisibleAndFurnitureOccludes) {
  hal::StereoFrame f;
  render_frame(parse_or_die(two_people("-0.6, 2.5", "0.6, 2.5")), f);
  EXPECT_GT(f.truth.people[0].visible_fraction, 0.95f);
  EXPECT_GT(f.truth.people[1].visible_fraction, 0.95f);
  // A 1.15 m tall box in front hides the lower torso (torso spans 0.87-1.47 m).
  render_frame(
      parse_or_die(
          "[[furniture]]\ncenter = [0.0, 1.5]\nsize = [1.0, 1.15, 0.4]\n[[person]]\npath = [[0.0, 0.0, 3.0]]\n"),
      f);
  EXPECT_LT(f.truth.people[0].visible_fraction, 0.9f);
  EXPECT_GT(f.truth.people[0].visible_fraction, 0.4f);
}

TEST(SyntheticOcclusion, OutOfViewPersonHasNoVisiblePixels) {
  hal::StereoFrame f;
  render_frame(parse_or_die("[[person]]\npath = [[0.0, 2.9, 1.0]]\n"), f);  // far to the right, close
  EXPECT_FALSE(f.truth.people[0].in_view);
  EXPECT_FLOAT_EQ(f.truth.people[0].visible_fraction, 0.f);
}

}  // namespace
}  // namespace rapport::drivers::synthetic
