// A G-code programme read by LinuxCNC's own interpreter: the standalone `rs274` of the
// linuxcnc-uspace package runs it in batch mode and prints the canonical machining commands
// (STRAIGHT_FEED, ARC_FEED, STRAIGHT_TRAVERSE, SET_FEED_RATE, SET_SPINDLE_SPEED, ...); dexelmill
// turns those into a Path. It parses no G-code itself: it only numbers the programme's lines
// (N words) so that every command, and every interpreter error, names its source line.
#pragma once

#include <string>
#include <vector>

#include "dexelmill/config/path.hpp"
#include "dexelmill/config/scenario.hpp"

namespace dexelmill::config {

struct GcodeProgram {
  Path path;
  std::vector<std::string> warnings;  // what the model simplifies, once each
  int direction = 0;  // the spindle's: +1 counter-clockwise (M4), -1 clockwise (M3), 0 never started
  std::string file;
  // The moves' coordinates at full precision (LinuxCNC's Python gcode module, as AXIS's preview
  // reads them), not rs274's four decimals; false where that was not available or disagreed
  // (a warning says why).
  bool full_precision = false;
};

// One motion of the programme as LinuxCNC's gcode module reports it: kind 'T' (rapid), 'F'
// (feed), 'A' (arc), 'P' (probe), 'R' (rigid tap), with its numbers in rs274's order (straight:
// x y z a b c; arc: first_end second_end first_axis second_axis rotation axis_end_point a b c), in
// inches.
struct PreciseMove {
  char kind = 0;
  std::vector<double> v;
};

// How rs274 is set up for one import. Each import runs rs274 in a private temporary directory
// (its HOME, tool table, parameter file and INI), so that imports at the same time share no file.
struct GcodeOptions {
  double tool_diameter = 0.0;  // m, the scenario's tool: every tool T1-T1000 of the default table
                               // has it (cutter compensation G41/G42 offsets by its radius)
  std::string tool_table;      // a LinuxCNC tool table (lengths in the machine's units, as
                               // LinuxCNC takes it) used instead of the default one; "" = default
  std::vector<std::string> subroutine_path;  // directories searched for called subroutines after
                                             // the programme's own directory (LinuxCNC's
                                             // [RS274NGC]SUBROUTINE_PATH)
};

// Runs `rs274` on the file and maps machine positions to the scenario with the [machine] table:
// scenario XY = programme XY (in the programme's units, G20/G21) - origin, depth of cut =
// top_z - Z (nothing cut above the top). M3 turns the spindle clockwise, M4 counter-clockwise; a
// programme that uses both is refused (the direction is a property of the run). Straight feeds,
// XY arcs (G2/G3, also helical; an end off the start's circle within LinuxCNC's tolerance is
// followed as LinuxCNC does, on a spiral), rapids at machine.rapid_speed and dwells are supported.
// Throws ConfigError naming the file and line for an interpreter error, a missing file or rs274,
// a programme without feed motion, and for what the model cannot run (arcs outside the XY plane,
// rotary axes, inverse-time or per-revolution feed, probing, splines).
GcodeProgram import_gcode(const std::string& file, const MachineMap& machine, const GcodeOptions& options = {});

// The canonical commands, for a caller that ran rs274 itself; `source` names the programme.
// precise (optional): the same programme's moves at full precision; used where every move matches
// rs274's within its printed rounding, else the warning says where they part.
GcodeProgram parse_canonical(const std::string& canonical, const std::string& source, const MachineMap& machine,
                             const std::vector<PreciseMove>* precise = nullptr);

}  // namespace dexelmill::config
