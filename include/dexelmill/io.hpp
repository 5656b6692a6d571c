// What goes into and comes out of one cycle (Simulator::update), apart from the simulator, so that
// the path, the online monitor and the adapters need not include it.
#pragma once

#include <array>
#include <cstdint>

#include "dexelmill/status.hpp"
#include "dexelmill/tool.hpp"

namespace dexelmill {

// Commanded state at the end of the cycle (for example the CNC's position command).
struct Input {
  double u_x = 0.0;          // m, commanded tool-centre position
  double u_y = 0.0;          // m
  double spindle_rpm = 0.0;  // rev/min, [0, 1e5], counter-clockwise about +z
  double depth = 0.0;        // m, axial depth of cut, [0, 1]
};
// Inputs outside these ranges (or non-finite) are refused with Result::invalid_input.
inline constexpr double kMaxInputRpm = 1.0e5;
inline constexpr double kMaxInputDepth = 1.0;          // m
inline constexpr double kMaxInputCoordinate = 1.0e3;   // m

// One process step, for callers that want the force history inside a cycle (see set_step_log).
struct StepRecord {
  double t = 0.0;             // s, end of the step
  double fx = 0.0, fy = 0.0;  // N
  double torque = 0.0;        // N m
  double spindle_angle = 0.0; // rad, [0, 2 pi)
};

struct Output {
  double t = 0.0;            // s, time at the end of the cycle
  double u_x = 0.0, u_y = 0.0;  // m, commanded position
  double x = 0.0, y = 0.0;   // m, tool centre (deflected when the structure is not rigid)
  double vx = 0.0, vy = 0.0; // m/s, tool-centre velocity
  double fx = 0.0, fy = 0.0; // N, force on the tool in the last step (Eq. 8)
  double fz = 0.0;           // N, axial force on the tool in the last step (cutting.ka), + along +z
  double torque = 0.0;       // N m, cutting torque in the last step (Eq. 9)
  double fx_mean = 0.0, fy_mean = 0.0, torque_mean = 0.0;  // over the cycle's steps
  double spindle_angle = 0.0;  // rad, in [0, 2 pi): angle of tooth 0 minus its start angle
  std::array<double, kMaxTeeth> chip{};  // m, chip thickness of each tooth in the last step
                                         // (its largest over the slices)
  double chip_max = 0.0;     // m
  std::uint32_t dexels = 0;          // dexels in the field (all slices)
  std::uint32_t cutting_dexels = 0;  // dexels that lost material in the last step
  std::uint32_t flags = 0;
  std::uint64_t steps = 0;   // process steps since reset
  std::uint32_t steps_in_cycle = 0;  // process steps this cycle (substeps)
};

}  // namespace dexelmill
