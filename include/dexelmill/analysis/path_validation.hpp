// dexelmill validate paths: the general workpiece against exact and independent references, in
// any direction, on arcs and on real programmes (docs/paper-notes.md has the model; README the
// table). Every case states its reference and its bound.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace dexelmill::analysis {

struct PathCase {
  std::string group;      // directions | immersion | arcs | programmes
  std::string id;         // e.g. "slot_030deg"
  std::string what;       // one line: set-up and reference
  double error_percent = 0.0;
  double bound_percent = 0.0;
  bool pass = false;
  std::string detail;     // the figures behind the error
};

struct PathOptions {
  std::string out = "out/validate-paths";
  std::string source_dir;  // the repository (programmes, tools/shapely_reference.py)
  std::function<void(double)> progress;
};

struct PathReport {
  std::vector<PathCase> cases;
  bool pass() const noexcept;
};

// Runs every case; writes each programme's run (timeseries.csv, workpiece.csv, program.json,
// reference.json) under out/<id>/. Throws std::runtime_error when the independent reference
// (/usr/bin/python3 with python3-shapely) cannot be run.
PathReport validate_paths(const PathOptions& options);
void write_paths_report(const PathReport& report, const std::string& dir);

}  // namespace dexelmill::analysis
