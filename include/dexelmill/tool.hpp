// The milling tool: radius and cutting edges. Each edge is a point in the plane (paper section 2.1)
// at angle theta + tooth_angle[j] from the tool centre; theta is the spindle angle, counter-clockwise
// about +z, zero at t = 0, so tooth 0 points along +x when start_angle = 0.
#pragma once

#include <array>
#include <cmath>
#include <numbers>

#include "dexelmill/geometry.hpp"

namespace dexelmill {

inline constexpr int kMaxTeeth = 32;
inline constexpr double kPi = std::numbers::pi;
// Axial slices (helical tools) or workpiece layers (2.5D) a model may have; each holds its own
// planar material, so memory grows linearly with them.
inline constexpr int kMaxSlices = 256;
// Largest helix angle, rad (80 deg): beyond it a slice's lag grows without bound.
inline constexpr double kMaxHelix = 80.0 * kPi / 180.0;

// The height above the tip of an end mill's bottom at the distance rho (m) from its axis: flat out
// to `flat`, then a quarter circle of radius `corner` rising to `corner` at flat + corner (the
// periphery); `corner` beyond.
inline double bottom_profile(double flat, double corner, double rho) noexcept {
  if (rho <= flat) return 0.0;
  const double s = rho - flat;
  return s >= corner ? corner : corner - std::sqrt((corner - s) * (corner + s));
}

struct ToolParams {
  bool uniform_pitch() const noexcept {
    for (int j = 1; j < teeth; ++j) {
      if (pitch[j] != 0.0) return false;
    }
    return true;
  }

  double radius = 0.01;      // m
  int teeth = 1;
  double start_angle = 0.0;  // rad, angle of tooth 0 at t = 0
  // Angle from tooth j-1 to tooth j, rad; all zero means uniform pitch 2 pi / teeth.
  std::array<double, kMaxTeeth> pitch{};
  // Helical flutes: a point of a tooth at height z above the tip lags the tip by
  // z tan(helix) / radius (rad). 0: straight flutes (the paper's tool).
  double helix = 0.0;  // rad, [0, kMaxHelix)
  // Axial slices over the depth of cut (fixed depth) or the workpiece layers' count guide (2.5D),
  // resolved (>= 1) by the scenario reader from tool.slices (0: automatic).
  int slices = 1;
  // Runout: the radial offset of each tooth (m, + outwards), and an eccentric spindle: the axis of
  // rotation offset by runout_offset (m) at angle runout_angle (rad, from tooth 0).
  std::array<double, kMaxTeeth> runout{};
  double runout_offset = 0.0;
  double runout_angle = 0.0;
  // The bottom's corner radius (m): 0 a flat end mill, = radius a ball nose, between a bull nose
  // (a torus). Only on the solid block (workpiece.z), where the tip's depth changes along a cut.
  double corner_radius = 0.0;
  bool has_runout() const noexcept {
    if (runout_offset != 0.0) return true;
    for (int j = 0; j < teeth; ++j) {
      if (runout[j] != 0.0) return true;
    }
    return false;
  }
};

// Compiled form: the angle of every tooth relative to the spindle angle, and its cosine and sine,
// so that a step needs one sin/cos pair for all teeth.
struct Tool {
  double radius = 0.0;
  int teeth = 0;
  std::array<double, kMaxTeeth> angle{};
  std::array<double, kMaxTeeth> cos_angle{};
  std::array<double, kMaxTeeth> sin_angle{};
  double min_pitch = 0.0;  // rad
  // The spindle turn after which the cut repeats itself (rad): one pitch for a uniform pitch, a
  // whole revolution for a variable-pitch cutter or one with runout. Once-per-period samples of a
  // stable cut agree.
  double period_angle = 0.0;
  double tan_helix_over_radius = 0.0;  // 1/m: a slice's lag per height above the tip
  // Runout as the offset of each tooth's centre of rotation in the tool's frame (at spindle angle
  // 0, slice lag 0): tooth j's tip is centre + offset_j + radius dir_j; see offset().
  bool runout = false;
  std::array<double, kMaxTeeth> runout_radial{};  // m, each tooth's own radial offset
  Vec2 eccentric{};                                // m, the spindle axis' offset at angle 0
  // The bottom: flat out to `flat` (m), then a quarter circle of radius `corner` (m) up to the
  // periphery at the height `corner` above the tip (flat + corner = radius).
  double flat = 0.0;
  double corner = 0.0;
  // Height of the tool's surface above its tip at the distance rho (m) from its axis: 0 on the
  // flat bottom, the corner's arc, `corner` at and beyond the radius (the periphery).
  double profile(double rho) const noexcept { return bottom_profile(flat, corner, rho); }

  static Tool compile(const ToolParams& params) noexcept;

  // Offset of tooth j's centre from the tool centre: its radial runout along its own direction
  // dir (the lagged one of its slice) and the eccentric axis turned by the spindle (cos, sin).
  Vec2 offset(int j, Vec2 dir, double cos_theta, double sin_theta) const noexcept {
    return Vec2{runout_radial[j] * dir.x + cos_theta * eccentric.x - sin_theta * eccentric.y,
                runout_radial[j] * dir.y + sin_theta * eccentric.x + cos_theta * eccentric.y};
  }

  // Unit vector from the tool centre to edge j at spindle angle theta, given cos and sin of theta.
  Vec2 direction(int j, double cos_theta, double sin_theta) const noexcept {
    return {cos_theta * cos_angle[j] - sin_theta * sin_angle[j],
            sin_theta * cos_angle[j] + cos_theta * sin_angle[j]};
  }
};

}  // namespace dexelmill
