// Every output of a cycle, each with its name, unit, type and meaning written once: the
// simulator's Output (kOutputFields) and what the process loop adds, the online monitor's reading
// and the controller's commands (kProcessFields). From these tables come the Python module's
// Output attributes, Simulator.update_into's columns and its structured runs, the columns of
// `dexelmill run`'s timeseries.csv (csv_column: name and unit) and the force statistics' keys of its
// summary.json (stat_key: fx_mean_n), the FMUs' output variables, the
// HAL component's pin documentation (hal: the pin, checked against dexelmill.comp) and
// docs/outputs.md's table (`dexelmill outputs`). Each interface chooses which fields it carries;
// what a field is stands here only. The per-tooth chips are an array beside it (Output::chip).
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "dexelmill/io.hpp"
#include "dexelmill/process.hpp"

namespace dexelmill {

// bits: a set of flag bits (an unsigned integer).
enum class FieldType { real, integer, boolean, bits };

template <class O>
struct Field {
  const char* name;
  const char* unit;  // SI; "" for counts, flags and indicators
  const char* meaning;
  double (*get)(const O&) noexcept;
  FieldType type = FieldType::real;
  const char* hal = nullptr;  // the HAL component's output pin that carries it, if any
};
using OutputField = Field<Output>;
using ProcessField = Field<ProcessOutput>;

inline constexpr std::array<OutputField, 23> kOutputFields = {{
    {"t", "s", "time at the end of the cycle", [](const Output& o) noexcept { return o.t; }},
    {"u_x", "m", "commanded tool-centre x", [](const Output& o) noexcept { return o.u_x; }},
    {"u_y", "m", "commanded tool-centre y", [](const Output& o) noexcept { return o.u_y; }},
    {"x", "m", "tool centre x (deflected when the structure is not rigid)", [](const Output& o) noexcept { return o.x; }},
    {"y", "m", "tool centre y", [](const Output& o) noexcept { return o.y; }},
    {"vx", "m/s", "tool-centre velocity x", [](const Output& o) noexcept { return o.vx; }},
    {"vy", "m/s", "tool-centre velocity y", [](const Output& o) noexcept { return o.vy; }},
    {"fx", "N", "force on the tool x, last process step", [](const Output& o) noexcept { return o.fx; },
     FieldType::real, "force-x"},
    {"fy", "N", "force on the tool y, last process step", [](const Output& o) noexcept { return o.fy; },
     FieldType::real, "force-y"},
    {"fz", "N",
     "axial force on the tool, + along +z (the end edges' thrust in a plunge or a ramp on a solid block, and cutting.ka)",
     [](const Output& o) noexcept { return o.fz; }, FieldType::real, "force-z"},
    {"torque", "N m", "cutting torque, last process step", [](const Output& o) noexcept { return o.torque; },
     FieldType::real, "torque"},
    {"fx_mean", "N", "force x, mean over the cycle's steps", [](const Output& o) noexcept { return o.fx_mean; }},
    {"fy_mean", "N", "force y, mean over the cycle's steps", [](const Output& o) noexcept { return o.fy_mean; }},
    {"torque_mean", "N m", "torque, mean over the cycle's steps", [](const Output& o) noexcept { return o.torque_mean; }},
    {"spindle_angle", "rad", "angle of tooth 0 minus its start angle, [0, 2 pi)",
     [](const Output& o) noexcept { return o.spindle_angle; }},
    {"chip_max", "m", "largest chip thickness of the teeth", [](const Output& o) noexcept { return o.chip_max; },
     FieldType::real, "chip-thickness-max"},
    {"dexels", "", "dexels (general: dexel lines) in the workpiece, all slices",
     [](const Output& o) noexcept { return static_cast<double>(o.dexels); }, FieldType::integer, "dexels"},
    {"cutting_dexels", "", "dexels that lost material in the last step",
     [](const Output& o) noexcept { return static_cast<double>(o.cutting_dexels); }, FieldType::integer},
    {"flags", "", "flag bits of the cycle (the flag table: dexelmill/status.hpp)",
     [](const Output& o) noexcept { return static_cast<double>(o.flags); }, FieldType::bits, "flags"},
    {"steps", "", "process steps since reset", [](const Output& o) noexcept { return static_cast<double>(o.steps); },
     FieldType::integer},
    {"steps_in_cycle", "", "process steps this cycle (substeps)",
     [](const Output& o) noexcept { return static_cast<double>(o.steps_in_cycle); }, FieldType::integer},
    {"deflection_x", "m", "x - u_x: the structure's deflection (with the lag of absolute damping)",
     [](const Output& o) noexcept { return o.x - o.u_x; }},
    {"deflection_y", "m", "y - u_y", [](const Output& o) noexcept { return o.y - o.u_y; }},
}};

// What the process loop adds to the simulator's Output (ProcessOutput): the depth it cut at, the
// online chatter monitor's reading and the chatter control's commands.
inline constexpr std::array<ProcessField, 12> kProcessFields = {{
    {"depth", "m", "depth of cut the simulator was given (0 after a spindle reversal)",
     [](const ProcessOutput& o) noexcept { return o.depth; }, FieldType::real, "depth"},
    {"chatter", "", "online chatter flag: the non-synchronous vibration grows (or exceeds 30 % of the feed per tooth)",
     [](const ProcessOutput& o) noexcept { return o.chatter.on ? 1.0 : 0.0; }, FieldType::boolean, "chatter"},
    {"chatter_frequency", "rad/s", "estimated chatter frequency, 0 without chatter",
     [](const ProcessOutput& o) noexcept { return o.chatter.frequency_rad_s; }, FieldType::real, "chatter-frequency"},
    {"chatter_level", "m", "RMS of the once-per-tooth third differences of the deflection, last block",
     [](const ProcessOutput& o) noexcept { return o.chatter.level_m; }},
    {"chatter_growth", "1/s", "fitted growth rate of the non-synchronous vibration, > 0 growing",
     [](const ProcessOutput& o) noexcept { return o.chatter.growth_per_s; }, FieldType::real, "chatter-growth"},
    {"stable_rpm", "rev/min",
     "the nearest spindle speed whose critical depth exceeds the present depth by control.margin (the stability table "
     "of machine.spindle_rpm)",
     [](const ProcessOutput& o) noexcept { return o.control.stable_rpm; }, FieldType::real, "stable-rpm"},
    {"critical_depth", "m", "critical depth of cut at the present speed, 0 without a stability table",
     [](const ProcessOutput& o) noexcept { return o.control.critical_depth; }, FieldType::real, "critical-depth"},
    {"no_stable_rpm", "", "no speed of machine.spindle_rpm is stable at the present depth: the programmed speed is kept",
     [](const ProcessOutput& o) noexcept { return o.control.no_stable_speed ? 1.0 : 0.0; }, FieldType::boolean,
     "no-stable-rpm"},
    {"spindle_override", "", "spindle override the chatter control asks for (factor on the programmed speed)",
     [](const ProcessOutput& o) noexcept { return o.control.spindle_override; }, FieldType::real, "spindle-override"},
    {"adaptive_feed", "", "feed scale holding control.force_limit (LinuxCNC's adaptive feed, M52 P1); 1 without a limit",
     [](const ProcessOutput& o) noexcept { return o.control.feed_scale; }, FieldType::real, "adaptive-feed"},
    {"force", "N", "mean resultant cutting force over the last period the cut repeats with (a tooth pitch; a revolution for a variable pitch or runout): the adaptive feed's measure",
     [](const ProcessOutput& o) noexcept { return o.control.force; }, FieldType::real, "force"},
    {"speed_changes", "", "how often the chatter control changed the spindle speed",
     [](const ProcessOutput& o) noexcept { return static_cast<double>(o.control.speed_changes); }, FieldType::integer,
     "speed-changes"},
}};

// The FMUs' output variables, in their order (then the update's result code, which is no field).
inline constexpr std::array<const char*, 12> kFmuOutputs = {
    "x", "y", "fx", "fy", "fz", "torque", "chip_max", "dexels", "chatter", "chatter_frequency", "chatter_level", "flags"};

// A field of either table by name, with its value read from a whole ProcessOutput.
struct FieldView {
  const char* name = nullptr;
  const char* unit = nullptr;
  const char* meaning = nullptr;
  FieldType type = FieldType::real;
  const char* hal = nullptr;
  const OutputField* output = nullptr;    // one of these two
  const ProcessField* process = nullptr;
  double value(const ProcessOutput& o) const noexcept { return output != nullptr ? output->get(o.sim) : process->get(o); }
};

// The field `name` (nullptr-named FieldView when there is none).
inline FieldView find_field(std::string_view name) noexcept {
  for (const OutputField& f : kOutputFields) {
    if (name == f.name) return {f.name, f.unit, f.meaning, f.type, f.hal, &f, nullptr};
  }
  for (const ProcessField& f : kProcessFields) {
    if (name == f.name) return {f.name, f.unit, f.meaning, f.type, f.hal, nullptr, &f};
  }
  return {};
}

// A unit as file names and keys write it: lower case, no spaces, "/" as per: N m -> nm,
// 1/s -> per_s, rev/min -> rev_per_min ("" for none).
inline std::string unit_suffix(const char* unit) {
  std::string out;
  const char* c = unit;
  if (c[0] == '1' && c[1] == '/') ++c;  // 1/s: per_s
  for (; *c != 0; ++c) {
    if (*c == ' ') continue;
    if (*c == '/') {
      out += out.empty() ? "per_" : "_per_";
      continue;
    }
    out += static_cast<char>(*c >= 'A' && *c <= 'Z' ? *c - 'A' + 'a' : *c);
  }
  return out;
}

// The column a field has in a CSV file: its name and unit, e.g. fx_n, torque_nm, t_s,
// chatter_growth_per_s, stable_rpm_rev_per_min (dimensionless fields: the name alone).
inline std::string csv_column(const FieldView& f) {
  const std::string unit = unit_suffix(f.unit);
  return unit.empty() ? std::string(f.name) : std::string(f.name) + "_" + unit;
}

// The key a statistic of a field has in summary.json: name, statistic, unit (fx_mean_n).
inline std::string stat_key(const FieldView& f, const char* stat) {
  const std::string unit = unit_suffix(f.unit);
  return std::string(f.name) + "_" + stat + (unit.empty() ? std::string() : "_" + unit);
}

}  // namespace dexelmill
