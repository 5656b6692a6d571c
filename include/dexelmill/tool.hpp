// The milling tool: radius and cutting edges. Each edge is a point in the plane (paper section 2.1)
// at angle theta + tooth_angle[j] from the tool centre; theta is the spindle angle, counter-clockwise
// about +z, zero at t = 0, so tooth 0 points along +x when start_angle = 0.
#pragma once

#include <array>
#include <cmath>

#include "dexelmill/geometry.hpp"

namespace dexelmill {

inline constexpr int kMaxTeeth = 32;
inline constexpr double kPi = 3.14159265358979323846;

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
  // whole revolution for a variable-pitch cutter. Once-per-period samples of a stable cut agree.
  double period_angle = 0.0;

  static Tool compile(const ToolParams& params) noexcept;

  // Unit vector from the tool centre to edge j at spindle angle theta, given cos and sin of theta.
  Vec2 direction(int j, double cos_theta, double sin_theta) const noexcept {
    return {cos_theta * cos_angle[j] - sin_theta * sin_angle[j],
            sin_theta * cos_angle[j] + cos_theta * sin_angle[j]};
  }
};

}  // namespace dexelmill
