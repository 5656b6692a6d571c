// The "exact" analytic forces of the paper's static validation (Eq. 10-12), generalised to N teeth:
// tooth j at angle phi_j cuts the chip h_j = f_j cos(phi_j) while -pi/2 < phi_j < pi/2 (a full
// slot), with f_j = v_x tau_rev p_j / (2 pi) the feed per tooth (p_j the pitch in front of it).
#pragma once

#include "dexelmill/force_law.hpp"
#include "dexelmill/geometry.hpp"
#include "dexelmill/tool.hpp"

namespace dexelmill::analysis {

struct ExactSlot {
  Tool tool;
  ForceLaw law;
  double depth = 0.0;  // m
  double feed = 0.0;   // m/s
  double rpm = 0.0;

  // Force on the tool (N) at spindle angle theta (rad).
  Vec2 force(double theta) const noexcept;
  // Chip thickness (m) of tooth j at spindle angle theta.
  double chip(int j, double theta) const noexcept;
};

}  // namespace dexelmill::analysis
