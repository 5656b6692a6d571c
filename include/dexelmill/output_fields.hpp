// The scalar fields of an Output, each with its name, unit and meaning, in one table: the Python
// module's Output attributes, Simulator.update_into's columns and its structured runs come from it
// (docs: the same words). The per-tooth chips are an array beside it (Output::chip).
#pragma once

#include <array>

#include "dexelmill/io.hpp"

namespace dexelmill {

struct OutputField {
  const char* name;
  const char* unit;
  const char* meaning;
  double (*get)(const Output&) noexcept;
};

inline constexpr std::array<OutputField, 23> kOutputFields = {{
    {"t", "s", "time at the end of the cycle", [](const Output& o) noexcept { return o.t; }},
    {"u_x", "m", "commanded tool-centre x", [](const Output& o) noexcept { return o.u_x; }},
    {"u_y", "m", "commanded tool-centre y", [](const Output& o) noexcept { return o.u_y; }},
    {"x", "m", "tool centre x (deflected when the structure is not rigid)", [](const Output& o) noexcept { return o.x; }},
    {"y", "m", "tool centre y", [](const Output& o) noexcept { return o.y; }},
    {"vx", "m/s", "tool-centre velocity x", [](const Output& o) noexcept { return o.vx; }},
    {"vy", "m/s", "tool-centre velocity y", [](const Output& o) noexcept { return o.vy; }},
    {"fx", "N", "force on the tool x, last process step", [](const Output& o) noexcept { return o.fx; }},
    {"fy", "N", "force on the tool y, last process step", [](const Output& o) noexcept { return o.fy; }},
    {"fz", "N", "axial force on the tool (cutting.ka), + along +z", [](const Output& o) noexcept { return o.fz; }},
    {"torque", "N m", "cutting torque, last process step", [](const Output& o) noexcept { return o.torque; }},
    {"fx_mean", "N", "force x, mean over the cycle's steps", [](const Output& o) noexcept { return o.fx_mean; }},
    {"fy_mean", "N", "force y, mean over the cycle's steps", [](const Output& o) noexcept { return o.fy_mean; }},
    {"torque_mean", "N m", "torque, mean over the cycle's steps", [](const Output& o) noexcept { return o.torque_mean; }},
    {"spindle_angle", "rad", "angle of tooth 0 minus its start angle, [0, 2 pi)",
     [](const Output& o) noexcept { return o.spindle_angle; }},
    {"chip_max", "m", "largest chip thickness of the teeth", [](const Output& o) noexcept { return o.chip_max; }},
    {"dexels", "", "dexels (general: dexel lines) in the workpiece, all slices",
     [](const Output& o) noexcept { return static_cast<double>(o.dexels); }},
    {"cutting_dexels", "", "dexels that lost material in the last step",
     [](const Output& o) noexcept { return static_cast<double>(o.cutting_dexels); }},
    {"flags", "", "flag bits of the cycle (dexelmill.Flag)", [](const Output& o) noexcept { return static_cast<double>(o.flags); }},
    {"steps", "", "process steps since reset", [](const Output& o) noexcept { return static_cast<double>(o.steps); }},
    {"steps_in_cycle", "", "process steps this cycle (substeps)",
     [](const Output& o) noexcept { return static_cast<double>(o.steps_in_cycle); }},
    {"deflection_x", "m", "x - u_x: the structure's deflection (with the lag of absolute damping)",
     [](const Output& o) noexcept { return o.x - o.u_x; }},
    {"deflection_y", "m", "y - u_y", [](const Output& o) noexcept { return o.y - o.u_y; }},
}};

}  // namespace dexelmill
