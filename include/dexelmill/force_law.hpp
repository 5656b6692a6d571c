// The linear cutting-force law (paper Eq. 7) and the transformation of a tooth's radial and
// tangential force into the xy-frame (Eq. 8), extended by edge (ploughing) coefficients that act
// while a tooth is in cut (Altintas, Manufacturing Automation, ch. 2; zero reproduces the paper).
#pragma once

#include "dexelmill/geometry.hpp"

namespace dexelmill {

#include <cmath>

// Kienzle's reference chip thickness: with it, k_t and k_r are k_c1.1-type values (N/m^2 =
// N/mm^2 * 1e6) for a chip of 1 mm.
inline constexpr double kKienzleChip = 1.0e-3;  // m

struct ForceLaw {
  double kt = 1.0e8;   // N/m^2, tangential cutting coefficient
  double kr = 0.6e8;   // N/m^2, radial cutting coefficient
  double kte = 0.0;    // N/m, tangential edge coefficient
  double kre = 0.0;    // N/m, radial edge coefficient
  // Kienzle exponents: F = k a h_ref (h / h_ref)^(1 - m), h_ref = kKienzleChip; 0 is the linear law.
  double mt = 0.0;     // [0, 1)
  double mr = 0.0;     // [0, 1)
  double ka = 0.0;     // N/m^2, axial coefficient: F_z = k_a a h (linear), + along the tool axis
  // The end (bottom) edges of a flat end mill, cutting an axial chip h_a over their radial length
  // (a plunge, a ramp): tangential F_t = k_t,end h_a dr, and the thrust normal to the floor, which
  // pushes the tool up (+z), F_n = k_r,end h_a dr. 0: the side edges' k_t and k_r. The edge
  // coefficients and Kienzle's exponents are the side edges'.
  double kt_end = 0.0;  // N/m^2
  double kr_end = 0.0;  // N/m^2
  bool linear() const noexcept { return mt == 0.0 && mr == 0.0; }
  // The law of the end edges: tooth_force() of it gives {thrust, tangential} per radial length.
  ForceLaw end_edges() const noexcept {
    ForceLaw e = *this;
    e.kt = kt_end > 0.0 ? kt_end : kt;
    e.kr = kr_end > 0.0 ? kr_end : kr;
    return e;
  }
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

// Kienzle's law: F_t = k_t a h_ref (h / h_ref)^(1 - m_t), F_r likewise (+ edge terms), for the
// chip thickness h; equal to tooth_force() for m_t = m_r = 0.
inline ToothForce tooth_force_kienzle(const ForceLaw& law, double depth, double chip) noexcept {
  if (chip <= 0.0) return {};
  const double lnh = std::log(chip * (1.0 / kKienzleChip));
  const double ht = kKienzleChip * std::exp((1.0 - law.mt) * lnh);
  const double hr = kKienzleChip * std::exp((1.0 - law.mr) * lnh);
  return {(law.kr * hr + law.kre) * depth, (law.kt * ht + law.kte) * depth};
}

// Eq. (8) for one tooth: Phi(phi) = [[-cos, +sin], [-sin, -cos]] applied to (F_r, F_t); the
// direction (cos phi, sin phi) points from the tool centre to the edge.
constexpr Vec2 to_xy(Vec2 direction, ToothForce f) noexcept {
  return {-direction.x * f.radial + direction.y * f.tangential,
          -direction.y * f.radial - direction.x * f.tangential};
}

}  // namespace dexelmill
