// Eq. (1)-(5): the intersection of a dexel with an edge path, including the degenerate cases.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dexelmill/geometry.hpp"

using dexelmill::intersect_lines;
using dexelmill::LineIntersection;
using dexelmill::segments_intersect;
using dexelmill::Vec2;
using Kind = LineIntersection::Kind;

namespace {
constexpr double kTol = 1e-9;  // m, the model's default length tolerance
const Vec2 rb{0.0, 0.0}, re{1.0, 0.0};
}  // namespace

TEST(Intersection, CrossingInsideBothSegments) {
  const Vec2 e0{0.5, -1.0}, e1{0.5, 1.0};
  const auto hit = intersect_lines(rb, re, e0, e1, kTol);
  ASSERT_EQ(hit.kind, Kind::crossing);
  EXPECT_DOUBLE_EQ(hit.lambda, 0.5);
  EXPECT_DOUBLE_EQ(hit.mu, 0.5);
  EXPECT_TRUE(segments_intersect(hit, rb, re, e0, e1, kTol));
}

TEST(Intersection, ObliquePathGivesCramersSolution) {
  // Path from (0, -1) to (1, 1) crosses y = 0 at x = 0.5, halfway along the path.
  const Vec2 e0{0.0, -1.0}, e1{1.0, 1.0};
  const auto hit = intersect_lines(rb, {2.0, 0.0}, e0, e1, kTol);
  ASSERT_EQ(hit.kind, Kind::crossing);
  EXPECT_NEAR(hit.lambda, 0.25, 1e-15);
  EXPECT_NEAR(hit.mu, 0.5, 1e-15);
}

TEST(Intersection, Eq5RejectsParametersOutsideZeroOne) {
  const Vec2 beyond_dexel0{2.0, -1.0}, beyond_dexel1{2.0, 1.0};
  const auto h1 = intersect_lines(rb, re, beyond_dexel0, beyond_dexel1, kTol);
  EXPECT_EQ(h1.kind, Kind::crossing);
  EXPECT_DOUBLE_EQ(h1.lambda, 2.0);
  EXPECT_FALSE(segments_intersect(h1, rb, re, beyond_dexel0, beyond_dexel1, kTol));

  const Vec2 above0{0.5, 1.0}, above1{0.5, 2.0};
  const auto h2 = intersect_lines(rb, re, above0, above1, kTol);
  EXPECT_DOUBLE_EQ(h2.mu, -1.0);
  EXPECT_FALSE(segments_intersect(h2, rb, re, above0, above1, kTol));
}

TEST(Intersection, ClosedIntervalsWithTolerance) {
  // The path starts exactly on the dexel (mu = 0): Eq. (5) uses closed intervals.
  const Vec2 e0{0.5, 0.0}, e1{0.5, 1.0};
  EXPECT_TRUE(segments_intersect(intersect_lines(rb, re, e0, e1, kTol), rb, re, e0, e1, kTol));
  // Starting 1e-12 m above it is within the 1e-9 m tolerance; 1e-6 m is not.
  const Vec2 near0{0.5, 1e-12}, far0{0.5, 1e-6};
  EXPECT_TRUE(segments_intersect(intersect_lines(rb, re, near0, e1, kTol), rb, re, near0, e1, kTol));
  EXPECT_FALSE(segments_intersect(intersect_lines(rb, re, far0, e1, kTol), rb, re, far0, e1, kTol));
}

TEST(Intersection, ParallelPathApartHasNoSolution) {
  const Vec2 e0{0.0, 0.1}, e1{1.0, 0.1};
  const auto hit = intersect_lines(rb, re, e0, e1, kTol);
  EXPECT_EQ(hit.kind, Kind::parallel);
  EXPECT_FALSE(segments_intersect(hit, rb, re, e0, e1, kTol));
}

TEST(Intersection, PathAlongTheDexelReachesItsFarthestPoint) {
  const auto fwd = intersect_lines(rb, re, {0.2, 0.0}, {0.7, 0.0}, kTol);
  ASSERT_EQ(fwd.kind, Kind::collinear);
  EXPECT_DOUBLE_EQ(fwd.lambda, 0.7);
  EXPECT_DOUBLE_EQ(fwd.mu, 1.0);
  const auto back = intersect_lines(rb, re, {0.7, 0.0}, {0.2, 0.0}, kTol);
  ASSERT_EQ(back.kind, Kind::collinear);
  EXPECT_DOUBLE_EQ(back.lambda, 0.7);
  EXPECT_DOUBLE_EQ(back.mu, 0.0);
  EXPECT_TRUE(segments_intersect(fwd, rb, re, {0.2, 0.0}, {0.7, 0.0}, kTol));
  // Collinear but entirely beyond the dexel's end.
  const auto out = intersect_lines(rb, re, {1.5, 0.0}, {1.7, 0.0}, kTol);
  EXPECT_FALSE(segments_intersect(out, rb, re, {1.5, 0.0}, {1.7, 0.0}, kTol));
}

TEST(Intersection, StoppedSpindleAndZeroFeedPathIsAPoint) {
  const auto on = intersect_lines(rb, re, {0.3, 0.0}, {0.3, 0.0}, kTol);
  ASSERT_EQ(on.kind, Kind::collinear);
  EXPECT_DOUBLE_EQ(on.lambda, 0.3);
  const auto off = intersect_lines(rb, re, {0.3, 0.2}, {0.3, 0.2}, kTol);
  EXPECT_EQ(off.kind, Kind::parallel);
}

TEST(Intersection, DexelOfZeroLength) {
  const Vec2 p{0.5, 0.0};
  const auto hit = intersect_lines(p, p, {0.5, -1.0}, {0.5, 1.0}, kTol);
  ASSERT_EQ(hit.kind, Kind::collinear);
  EXPECT_DOUBLE_EQ(hit.lambda, 0.0);
  EXPECT_DOUBLE_EQ(hit.mu, 0.5);
  EXPECT_EQ(intersect_lines(p, p, {0.6, -1.0}, {0.6, 1.0}, kTol).kind, Kind::parallel);
}

TEST(Intersection, NeverNonFiniteForFiniteInput) {
  // Random and nearly parallel inputs: every answer is finite (invariant of the solver).
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    const Vec2 e0{u(rng), u(rng)};
    const Vec2 e1 = (i % 3 == 0) ? Vec2{e0.x + u(rng), e0.y + 1e-17 * u(rng)} : Vec2{u(rng), u(rng)};
    const auto hit = intersect_lines(rb, re, e0, e1, kTol);
    ASSERT_TRUE(std::isfinite(hit.lambda) && std::isfinite(hit.mu)) << i;
  }
}
