// The linear cutting-force law (paper Eq. 7) and the transformation of a tooth's radial and
// tangential force into the xy-frame (Eq. 8), extended by edge (ploughing) coefficients that act
// while a tooth is in cut (Altintas, Manufacturing Automation, ch. 2; zero reproduces the paper).
#pragma once

#include "dexelmill/geometry.hpp"

namespace dexelmill {

struct ForceLaw {
  double kt = 1.0e8;   // N/m^2, tangential cutting coefficient
  double kr = 0.6e8;   // N/m^2, radial cutting coefficient
  double kte = 0.0;    // N/m, tangential edge coefficient
  double kre = 0.0;    // N/m, radial edge coefficient
};

struct ToothForce {
  double radial = 0.0;      // N, positive pushes the tool away from the material
  double tangential = 0.0;  // N, positive opposes the edge's motion
};

// Eq. (7): F_r = k_r a h, F_t = k_t a h (+ edge terms while h > 0).
constexpr ToothForce tooth_force(const ForceLaw& law, double depth, double chip) noexcept {
  if (chip <= 0.0) return {};
  return {(law.kr * chip + law.kre) * depth, (law.kt * chip + law.kte) * depth};
}

// Eq. (8) for one tooth: Phi(phi) = [[-cos, +sin], [-sin, -cos]] applied to (F_r, F_t); the
// direction (cos phi, sin phi) points from the tool centre to the edge.
constexpr Vec2 to_xy(Vec2 direction, ToothForce f) noexcept {
  return {-direction.x * f.radial + direction.y * f.tangential,
          -direction.y * f.radial - direction.x * f.tangential};
}

}  // namespace dexelmill
