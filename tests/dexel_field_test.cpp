// The dexel field: layout, sorted insertion within a fixed capacity, range queries and the
// reconstruction of the material boundary between dexels.
#include <gtest/gtest.h>

#include <cmath>

#include "dexelmill/dexel_field.hpp"

using namespace dexelmill;

namespace {
WorkpieceParams paper_workpiece(std::size_t capacity = 1000) {
  WorkpieceParams p;  // 200 dexels over 0.1 m: 0.5 mm spacing (docs/paper-notes.md)
  p.capacity = capacity;
  return p;
}
}  // namespace

TEST(DexelField, InitialLayoutIsEvenAtStripCentres) {
  DexelField f;
  f.setup(paper_workpiece(), 0.01);
  ASSERT_EQ(f.size(), 200u);
  EXPECT_NEAR(f.y(0), -0.04975, 1e-15);
  EXPECT_NEAR(f.y(199), 0.04975, 1e-15);
  for (std::size_t i = 1; i < f.size(); ++i) EXPECT_NEAR(f.y(i) - f.y(i - 1), 5e-4, 1e-15);
  EXPECT_EQ(f.x_start(17), 0.0);
  EXPECT_TRUE(std::isnan(f.cut_centre_y(17)));
}

TEST(DexelField, RangeIsInclusiveAndBinarySearched) {
  DexelField f;
  f.setup(paper_workpiece(), 0.01);
  const DexelRange r = f.range(-0.001, 0.001);  // dexels at -0.75, -0.25, 0.25, 0.75 mm
  EXPECT_EQ(r.end - r.begin, 4u);
  EXPECT_NEAR(f.y(r.begin), -0.00075, 1e-15);
  const DexelRange exact = f.range(f.y(10), f.y(10));
  EXPECT_EQ(exact.end - exact.begin, 1u);
  const DexelRange none = f.range(0.0, 0.0001);
  EXPECT_EQ(none.end, none.begin);
}

TEST(DexelField, InsertKeepsOrderAndRefusesBeyondCapacity) {
  WorkpieceParams p = paper_workpiece(202);
  DexelField f;
  f.setup(p, 0.01);
  const Observer who{0, 0.0};
  EXPECT_TRUE(f.insert(0.0001, {0.001, 0.0}, {0.0}, who));
  EXPECT_TRUE(f.insert(-0.0001, {0.002, 0.0}, {0.0}, who));
  EXPECT_FALSE(f.insert(0.0002, {0.003, 0.0}, {0.0}, who));  // full: refused, nothing changed
  ASSERT_EQ(f.size(), 202u);
  for (std::size_t i = 1; i < f.size(); ++i) EXPECT_LT(f.y(i - 1), f.y(i));
  const std::size_t k = f.nearest(0.0001);
  EXPECT_DOUBLE_EQ(f.y(k), 0.0001);
  EXPECT_DOUBLE_EQ(f.x_start(k), 0.001);
}

TEST(DexelField, BoundaryOfTheOriginalFaceAndOutside) {
  DexelField f;
  f.setup(paper_workpiece(), 0.01);
  const Observer who{0, 0.0};
  EXPECT_EQ(f.boundary_at(0.0123, who).x_start, 0.0);
  EXPECT_TRUE(std::isinf(f.boundary_at(0.06, who).x_start));  // outside the workpiece in y
}

TEST(DexelField, BoundaryBetweenDexelsFollowsTheRecordedArc) {
  // Cut two neighbouring dexels on the circle of radius R about (cx, 0): the boundary between them
  // is that circle, to rounding (the reconstruction is exact for a circle).
  DexelField f;
  f.setup(paper_workpiece(), 0.01);
  const double R = 0.01, cx = 0.004;
  const Observer tooth0{0, 10.0};
  const std::size_t a = f.nearest(0.00025), b = f.nearest(0.00075);
  for (std::size_t i : {a, b}) f.cut(i, cx + std::sqrt(R * R - f.y(i) * f.y(i)), 0.0, 0.0, tooth0);
  const Observer tooth1{1, 10.5};
  const double y = 0.0005;
  EXPECT_NEAR(f.boundary_at(y, tooth1).x_start, cx + std::sqrt(R * R - y * y), 1e-15);
}

TEST(DexelField, DriftCarriesTheArcToTheTrochoid) {
  // A surface x(psi) = T0 + d psi + R cos(psi), y = R sin(psi), as left by a tooth whose centre
  // advances d metres per radian. Reconstructing it 0.25 mm away from a dexel must be exact to
  // second order: the residual is d (dpsi - sin dpsi) ~ d dpsi^3 / 6 = 1.2e-10 m (dpsi = 0.025 rad);
  // the tolerance is ten times that.
  DexelField f;
  f.setup(paper_workpiece(), 0.01);
  const double R = 0.01, d = 3e-4 / (2.0 * 3.14159265358979), T0 = 0.002;
  const std::size_t i = f.nearest(0.00025);
  const double psi_i = std::asin(f.y(i) / R);
  f.cut(i, T0 + d * psi_i + R * std::cos(psi_i), 0.0, d, Observer{0, 1.0});
  const double y = 0.0005;
  const double psi = std::asin(y / R);
  const double truth = T0 + d * psi + R * std::cos(psi);
  const double got = f.boundary_at(y, Observer{1, 1.5}).x_start;
  EXPECT_NEAR(got, truth, 1e-9);
  // The same cut recorded without its drift is reconstructed on a circle, off by about
  // d (psi - psi_i) = 1.2 um: the drift term is what makes the reconstruction exact.
  DexelField circle;
  circle.setup(paper_workpiece(), 0.01);
  circle.cut(i, T0 + d * psi_i + R * std::cos(psi_i), 0.0, 0.0, Observer{0, 1.0});
  EXPECT_GT(std::abs(circle.boundary_at(y, Observer{1, 1.5}).x_start - truth), 1e-6);
}

TEST(DexelField, AToothLooksThroughItsOwnCurrentPass) {
  DexelField f;
  f.setup(paper_workpiece(), 0.01);
  const std::size_t i = f.nearest(0.00025);
  f.cut(i, 0.003, 0.0, 0.0, Observer{2, 100.0});
  // Tooth 2 a moment later sees the surface before its own cut (the original face) ...
  EXPECT_EQ(f.boundary_at(f.y(i), Observer{2, 100.1}).x_start, 0.0);
  // ... one revolution later, and any other tooth, see the cut.
  EXPECT_EQ(f.boundary_at(f.y(i), Observer{2, 100.0 + 6.3}).x_start, 0.003);
  EXPECT_EQ(f.boundary_at(f.y(i), Observer{1, 100.1}).x_start, 0.003);
}

TEST(DexelField, SweepGivesTheSweptDexelsAndTheNewEdgesIndex) {
  // sweep() walks from a hint near lower_bound(y0); it must return exactly the dexels with
  // min(y0, y1) - tol <= y <= max(y0, y1) + tol (as the binary-searched range gives them) and
  // leave the hint at lower_bound(y1), for moves up and down, short and long, with dexels lying
  // exactly at the ends (inserted dexels do), and hints that are off.
  DexelField f;
  f.setup(paper_workpiece(4000), 0.01);
  const Observer who{0, 0.0};
  for (int i = 0; i < 300; ++i) {  // uneven spacing: insert at pseudo-random places
    const double y = -0.01 + 0.02 * std::fmod(0.618033988749895 * (i + 1), 1.0);
    ASSERT_TRUE(f.insert(y, {0.0}, {0.0}, who));
  }
  const double tol = 1e-9;
  for (int q = 0; q < 2000; ++q) {
    const double y0 = -0.012 + 0.024 * std::fmod(0.7548776662 * (q + 1), 1.0);
    const double step = 0.004 * (std::fmod(0.5698402910 * (q + 1), 1.0) - 0.5);
    double y1 = y0 + step;
    if (q % 7 == 0) y1 = f.y(f.nearest(y1));  // an end exactly on a dexel
    const double lo = std::min(y0, y1) - tol, hi = std::max(y0, y1) + tol;
    const DexelRange want = f.range(lo, hi);
    const std::size_t exact0 = f.range(y0, y0).begin;  // lower_bound(y0)
    std::size_t hint = exact0 + static_cast<std::size_t>(q % 3);  // sometimes off by one or two
    const DexelRange got = f.sweep(y0, y1, tol, &hint);
    ASSERT_EQ(got.begin, want.begin) << q;
    ASSERT_EQ(got.end, want.end) << q;
    ASSERT_EQ(hint, f.range(y1, y1).begin) << q;  // lower_bound(y1)
  }
}
