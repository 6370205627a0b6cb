#include <gtest/gtest.h>

#include <random>

#include "rapport/perception/fuzzy/term.hpp"

using rapport::fuzzy::Knot;
using rapport::fuzzy::Term;

namespace {
constexpr double inf = std::numeric_limits<double>::infinity();

double interpolate(const std::vector<Knot>& k, double x) {
  if (x <= k.front().x) return k.front().y;
  if (x >= k.back().x) return k.back().y;
  std::size_t i = 1;
  while (k[i].x <= x) ++i;
  return k[i - 1].y + (k[i].y - k[i - 1].y) * (x - k[i - 1].x) / (k[i].x - k[i - 1].x);
}
}  // namespace

TEST(Term, Triangle) {
  const Term t = Term::triangle("t", 1, 2, 4);
  EXPECT_EQ(t.membership(0.5), 0.0);
  EXPECT_EQ(t.membership(1), 0.0);
  EXPECT_DOUBLE_EQ(t.membership(1.5), 0.5);
  EXPECT_EQ(t.membership(2), 1.0);
  EXPECT_DOUBLE_EQ(t.membership(3), 0.5);
  EXPECT_EQ(t.membership(4.1), 0.0);
  EXPECT_TRUE(std::isnan(t.membership(std::nan(""))));
  // Degenerate left edge (a == b) is a vertical jump at b.
  const Term s = Term::triangle("s", 0, 0, 1);
  EXPECT_EQ(s.membership(0), 1.0);
  EXPECT_DOUBLE_EQ(s.membership(0.25), 0.75);
  EXPECT_EQ(s.membership(-0.001), 0.0);
  // Infinite vertices make shoulders.
  const Term l = Term::triangle("l", -inf, 0, 1);
  EXPECT_EQ(l.membership(-1e9), 1.0);
}

TEST(Term, TrapezoidRampRectangleGaussianHeight) {
  const Term z = Term::trapezoid("z", 0, 1, 2, 4);
  EXPECT_DOUBLE_EQ(z.membership(0.5), 0.5);
  EXPECT_EQ(z.membership(1.5), 1.0);
  EXPECT_DOUBLE_EQ(z.membership(3), 0.5);
  EXPECT_EQ(z.membership(4), 0.0);
  EXPECT_EQ(Term::trapezoid("r", 0, 1, 2, inf).membership(1e9), 1.0);

  const Term up = Term::ramp("up", 1, 3), down = Term::ramp("down", 3, 1);
  EXPECT_EQ(up.membership(0), 0.0);
  EXPECT_DOUBLE_EQ(up.membership(2), 0.5);
  EXPECT_EQ(up.membership(5), 1.0);
  EXPECT_EQ(down.membership(0), 1.0);
  EXPECT_DOUBLE_EQ(down.membership(2.5), 0.25);
  EXPECT_EQ(down.membership(5), 0.0);
  EXPECT_EQ(Term::ramp("flat", 1, 1).membership(1), 0.0);

  const Term r = Term::rectangle("r", 1, 2);
  EXPECT_EQ(r.membership(1), 1.0);  // closed at both ends, as fuzzylite
  EXPECT_EQ(r.membership(2), 1.0);
  EXPECT_EQ(r.membership(2.0001), 0.0);

  const Term g = Term::gaussian("g", 1, 0.5);
  EXPECT_EQ(g.membership(1), 1.0);
  EXPECT_NEAR(g.membership(1.5), std::exp(-0.5), 1e-15);

  EXPECT_DOUBLE_EQ(Term::triangle("h", 0, 1, 2, 0.8).membership(1), 0.8);
}

TEST(Term, DiscreteInterpolatesAndExtendsFlat) {
  const Term d = Term::discrete("d", {{0, 1}, {1, 1}, {3, 0}});
  EXPECT_EQ(d.membership(-5), 1.0);
  EXPECT_EQ(d.membership(0.5), 1.0);
  EXPECT_DOUBLE_EQ(d.membership(2), 0.5);
  EXPECT_EQ(d.membership(10), 0.0);
  // A jump: two points at one x.
  const Term j = Term::discrete("j", {{0, 0}, {1, 0}, {1, 1}, {2, 1}});
  EXPECT_EQ(j.membership(0.999), 0.0);
  EXPECT_EQ(j.membership(1.0), 1.0);
}

TEST(Term, OutlineMatchesMembership) {
  const std::vector<Term> terms = {Term::triangle("a", 0, 1, 3),
                                   Term::trapezoid("b", 0.5, 1, 2, 3),
                                   Term::ramp("c", 2, 1),
                                   Term::ramp("d", 1, 2.5, 0.7),
                                   Term::rectangle("e", 1, 2),
                                   Term::triangle("f", 0, 0, 2),
                                   Term::discrete("g", {{0, 0.2}, {1, 0.9}, {2, 0.1}}),
                                   Term::trapezoid("h", -inf, -inf, 1, 2)};
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 4);
  for (const Term& t : terms) {
    ASSERT_TRUE(t.is_piecewise_linear());
    const auto k = t.outline();
    for (int i = 0; i < 2000; ++i) {
      const double x = u(rng);
      EXPECT_NEAR(interpolate(k, x), t.membership(x), 1e-12) << t.name() << " at " << x;
    }
  }
  // Gaussian outlines are a stated approximation.
  const Term g = Term::gaussian("g", 0, 1);
  const auto k = g.outline();
  for (int i = 0; i < 2000; ++i) {
    const double x = u(rng) * 3 - 4;
    EXPECT_NEAR(interpolate(k, x), g.membership(x), 8e-5);
  }
}

TEST(Term, CheckRejectsBadParameters) {
  EXPECT_FALSE(rapport::fuzzy::check_term(Term::triangle("t", 2, 1, 3)));
  EXPECT_FALSE(rapport::fuzzy::check_term(Term::trapezoid("t", 0, 2, 1, 3)));
  EXPECT_FALSE(rapport::fuzzy::check_term(Term::gaussian("t", 0, 0)));
  EXPECT_FALSE(rapport::fuzzy::check_term(Term::rectangle("t", 2, 1)));
  EXPECT_FALSE(rapport::fuzzy::check_term(Term::discrete("t", {{1, 0}, {0, 1}})));
  EXPECT_FALSE(rapport::fuzzy::check_term(Term::discrete("t", {{0, 1.5}})));
  EXPECT_FALSE(rapport::fuzzy::check_term(Term::triangle("t", 0, 1, 2, 1.5)));
  EXPECT_FALSE(rapport::fuzzy::check_term(Term::ramp("t", std::nan(""), 1)));
  EXPECT_TRUE(rapport::fuzzy::check_term(Term::triangle("t", -inf, 0, 1)));
  EXPECT_TRUE(rapport::fuzzy::check_term(Term::discrete("t", {{0, 0}, {0, 1}, {1, 1}})));
}
