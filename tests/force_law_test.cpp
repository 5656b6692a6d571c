// The force law (Eq. 7-8) and the exact reference forces (Eq. 10-14).
#include <gtest/gtest.h>

#include <cmath>

#include "dexelmill/validation/exact.hpp"
#include "dexelmill/force_law.hpp"
#include "dexelmill/config/scenario.hpp"

using namespace dexelmill;

namespace {
analysis::ExactSlot table1(int teeth) {
  const Scenario sc = table1_scenario();
  ToolParams t = sc.model.tool;
  t.teeth = teeth;
  return {Tool::compile(t), sc.model.cutting, sc.depth, sc.feed, sc.rpm};
}
}  // namespace

TEST(ForceLaw, Eq7IsLinearInChipAndDepth) {
  const ForceLaw law{1e8, 0.6e8, 0.0, 0.0};
  const ToothForce f = tooth_force(law, 0.01, 3e-4);
  EXPECT_DOUBLE_EQ(f.tangential, 300.0);
  EXPECT_DOUBLE_EQ(f.radial, 180.0);
  EXPECT_EQ(tooth_force(law, 0.01, 0.0).tangential, 0.0);
}

TEST(ForceLaw, EdgeCoefficientsActOnlyInCut) {
  const ForceLaw law{1e8, 0.6e8, 2e4, 1e4};
  EXPECT_DOUBLE_EQ(tooth_force(law, 0.01, 1e-4).tangential, (1e8 * 1e-4 + 2e4) * 0.01);
  EXPECT_EQ(tooth_force(law, 0.01, 0.0).radial, 0.0);
}

TEST(ForceLaw, Eq8RotationMatchesThePaperMatrix) {
  // Phi(phi) = [[-cos, sin], [-sin, -cos]] at phi = 30 deg.
  const double phi = 3.14159265358979323846 / 6.0;
  const Vec2 f = to_xy({std::cos(phi), std::sin(phi)}, {2.0, 5.0});
  EXPECT_NEAR(f.x, -std::cos(phi) * 2.0 + std::sin(phi) * 5.0, 1e-15);
  EXPECT_NEAR(f.y, -std::sin(phi) * 2.0 - std::cos(phi) * 5.0, 1e-15);
}

TEST(ExactForces, Eq14PeakOfTable1) {
  const Vec2 f = table1(1).force(0.0);
  EXPECT_NEAR(f.x, -180.0, 1e-9);
  EXPECT_NEAR(f.y, -300.0, 1e-9);
  EXPECT_NEAR(table1(1).chip(0, 0.0), 3e-4, 1e-15);  // Eq. (13)
}

TEST(ExactForces, ToothOutOfCutBehindTheCentre) {
  const Vec2 f = table1(1).force(3.14159265358979);
  EXPECT_EQ(f.x, 0.0);
  EXPECT_EQ(f.y, 0.0);
}

TEST(ExactForces, FourTeethInAFullSlotGiveAConstantForce) {
  // cos^2 + sin^2 = 1 over the two teeth in cut: F = (-k_r, -k_t) a f_z with f_z = 7.5e-5 m.
  for (double theta = 0.0; theta < 6.28; theta += 0.01) {
    const Vec2 f = table1(4).force(theta);
    ASSERT_NEAR(f.x, -45.0, 1e-9);
    ASSERT_NEAR(f.y, -75.0, 1e-9);
  }
}
