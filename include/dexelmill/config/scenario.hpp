// A scenario: a Model plus the run it describes (a straight feed path at constant spindle speed and
// depth), read from a TOML file. Every key is checked: unknown keys, wrong types, non-finite or
// out-of-range values are refused with a ConfigError naming the key, the value and the range.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "dexelmill/control.hpp"
#include "dexelmill/model.hpp"
#include "dexelmill/stability_problem.hpp"
#include "dexelmill/config/path.hpp"
#include "dexelmill/simulator.hpp"

namespace dexelmill {

// Where the scenario's workpiece sits on a machine (for the CNC adapters): machine position =
// origin + scenario position, in machine units (units_to_m metres each); the depth of cut is
// top_z - z (no cut above the top).
struct MachineMap {
  Vec2 origin{0.0, 0.0};   // m, machine XY of the scenario's (0, 0)
  double top_z = 0.0;      // m, machine Z of the workpiece top
  double units_to_m = 1e-3;  // metres per machine unit ("mm")
  double rapid_speed = 0.1;  // m/s, G0 moves of an offline G-code run (the machine's rapid rate)
};

struct Scenario {
  Model model;
  MachineMap machine;
  ControlParams control;         // [control] and machine.spindle_rpm: the chatter control in the loop
  Vec2 start{-0.01, 0.0};        // m, commanded tool centre at t = 0
  double feed = 0.01;            // m/s along the feed direction
  double feed_direction = 0.0;   // rad from +x
  double rpm = 2000.0;           // rev/min
  double depth = 0.01;           // m, axial depth of cut
  double duration = 0.5;         // s
  std::string source = "<built-in>";
  // A programme: [[path.segment]] tables or a G-code file (path.gcode). When it is not empty it
  // drives the run (input_at) instead of the straight feed above, and the run lasts as long as
  // the programme (or simulation.duration, when that is shorter).
  Path program;
  std::string program_source;     // the G-code file, or "[[path.segment]]"
  std::vector<std::string> program_warnings;
  bool program_full_precision = false;  // G-code: the moves at full precision (GcodeProgram::full_precision)
  bool straight() const noexcept { return program.empty(); }
  // The straight cut above (path.start, feed, feed_direction) on the model, for the stability
  // solvers, whatever programme drives the run.
  StabilityProblem straight_cut() const { return {model, start, feed, feed_direction}; }
  // The spindle's direction is known before the run: spindle.direction, or the programme's
  // M3 / M4. Otherwise a CNC adapter takes it from the machine (MachineSpindle).
  bool direction_given = false;
  // tool.slices as given (0: automatic, see resolve_slices).
  int slices_given = 0;
  // workpiece.model = "auto" (given or by default): the reader chose the material model from the
  // scenario's path (follow_any_path).
  bool material_auto = false;

  // Number of update() cycles after the placing call: duration / cycle time, rounded.
  std::size_t cycles() const noexcept;
  // Commanded input at time t.
  Input input_at(double t) const noexcept;
  // Throws ConfigError for a run that cannot be simulated (the model is checked too).
  void validate() const;
};

// Sets Model::tool.slices from slices_given (0: automatic: as many slices as keep a slice's helix
// lag at or below the spindle's turn in one process step at the run's deepest cut and fastest
// speed, one for a straight tool, at most kAutoSlices), and the layers of a 2.5D workpiece
// (boundaries at every depth the programme cuts at). Called by the reader; again by whoever
// changes the depth or the speed of a scenario (the time-domain lobes).
void resolve_slices(Scenario& sc);
// The path comes from outside the scenario (a CNC through the C API and the HAL component, and
// the replay of their runs): workpiece.model = "auto" takes the general workpiece, which follows
// any path. The reader's choice for a plain rectangle and a straight path along x is the paper's
// single field, which follows cuts along x only: in the loop the first arc would halt the cut.
// An explicit workpiece.model is kept. Returns whether the model changed.
bool follow_any_path(Scenario& sc);

// The most material intervals a dexel line of the general workpiece holds while the scenario's
// programme runs (with a margin), found at set-up from the discs swept along its moves; 0 without
// a programme or for the paper's field. parse_scenario raises workpiece.intervals to it, and
// refuses beyond kMaxIntervals. Where: the line (family 0: along x at y = at) and the move.
inline constexpr int kMaxIntervals = 64;
struct CapacityNeed {
  int intervals = 0;
  int family = 0;
  double at = 0.0;  // m
  int line = 0;     // the programme's line of the move
};
CapacityNeed intervals_needed(const Scenario& sc);
// Most slices the automatic choice takes.
inline constexpr int kAutoSlices = 128;

// A scenario's tables as plain values, whatever holds them: a scenario file (TOML), a Python dict,
// an FMU's parameters. One reader reads them all (the key table's names, ranges and choices):
// a table holds named values - booleans, integers, numbers, texts, arrays, tables.
struct Value {
  enum class Kind { boolean, integer, number, text, array, table };
  struct Field;  // a table's key and its value (defined below: Value is complete there)
  Kind kind = Kind::table;
  bool boolean = false;
  long long integer = 0;
  double number = 0.0;
  std::string text;
  std::vector<Value> items;   // an array's elements
  std::vector<Field> fields;  // a table's keys, in their order

  static Value of(bool b);
  static Value of(long long i);
  static Value of(double x);
  static Value of(std::string t);
  static Value array(std::vector<Value> items);
  // table.key = value, adding the table (and the key) where they are missing, replacing the key's
  // value where it is there.
  void set(const std::string& table, const std::string& key, Value value);
};
struct Value::Field {
  std::string name;
  Value value;
};
inline Value Value::of(bool b) {
  Value v;
  v.kind = Kind::boolean;
  v.boolean = b;
  return v;
}
inline Value Value::of(long long i) {
  Value v;
  v.kind = Kind::integer;
  v.integer = i;
  return v;
}
inline Value Value::of(double x) {
  Value v;
  v.kind = Kind::number;
  v.number = x;
  return v;
}
inline Value Value::of(std::string t) {
  Value v;
  v.kind = Kind::text;
  v.text = std::move(t);
  return v;
}
inline Value Value::array(std::vector<Value> items) {
  Value v;
  v.kind = Kind::array;
  v.items = std::move(items);
  return v;
}

// Reads a scenario file; overrides are "table.key=value" with a TOML value (bare words are taken
// as strings), applied before checking. Throws ConfigError.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides = {});
// The same with the keys of `settings` (a table of tables: an FMU's parameters, a study's point)
// replacing the file's and the overrides'.
Scenario load_scenario(const std::string& path, const Value& settings, const std::vector<std::string>& overrides = {});
Scenario parse_scenario(std::string_view text, const std::string& source,
                        const std::vector<std::string>& overrides = {});
// A scenario from its tables as values (a table of tables), read as a file with those tables is
// (settings: as load_scenario's).
Scenario read_scenario(const Value& tables, const std::string& source,
                       const std::vector<std::string>& overrides = {}, const Value* settings = nullptr);

// The paper's Table 1 set-up (one tooth, 2000 rpm, v_x = 0.01 m/s, dt = 1 ms), the built-in default.
Scenario table1_scenario();

}  // namespace dexelmill
