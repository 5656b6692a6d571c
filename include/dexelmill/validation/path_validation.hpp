// dexelmill validate paths: the general workpiece against exact and independent references, in
// any direction, on arcs and on real programmes (docs/paper-notes.md has the model; docs/programmes.md the
// table). Every case states its reference and its bound.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "dexelmill/validation/validation_cases.hpp"

namespace dexelmill::analysis {

// group: directions | immersion | arcs | programmes; id e.g. "slot_030deg".
using PathCase = ValidationCase;

struct PathOptions {
  std::string out = "out/validate-paths";
  std::string source_dir;  // the data directory (adapters/linuxcnc/ programmes, tools/shapely_reference.py)
  std::function<void(double)> progress;
};

using PathReport = ValidationReport;

// Runs every case; writes each programme's run (timeseries.csv, workpiece.csv, program.json,
// reference.json) under out/<id>/. Throws std::runtime_error when the independent reference
// (/usr/bin/python3 with python3-shapely) cannot be run.
PathReport validate_paths(const PathOptions& options);

// One case of the "directions" group: Table 1's full slot (N = 4) fed at `deg` into a square
// block, every cycle of the steady cut against the turned (-45, -75) N.
PathCase direction_case(int deg);

// One case of the "immersion" group: a strip of material beside a straight path (radial
// immersion 0..1), up or down milling, the set-up turned by `deg`, against the closed form
// h = f_z sin written in the strip's frame; 2 % of the peak force.
PathCase immersion_case(double deg, bool up, double immersion, int teeth, bool clockwise);

// The scenarios of two cases, as TOML text (the tests run them too): full slots through a 100 mm
// block, crossing each other (2: along +x then along +y across it; 3: and one diagonally across
// both), `intervals` per dexel line; a full slot into a block that turns onto a 40 mm path radius,
// G3 (ccw) or G2.
std::string crossing_slots_scenario(int slots, int intervals = 8);
std::string arc_slot_scenario(bool ccw);
void write_paths_report(const PathReport& report, const std::string& dir);

}  // namespace dexelmill::analysis
