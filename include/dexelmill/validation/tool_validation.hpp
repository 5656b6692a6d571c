// dexelmill validate tool: the real end mill (helix and axial slices, runout, Kienzle's law, 2.5D
// depth from a layered workpiece, stability with a helix) against exact references. Every case
// states its reference and its bound (docs/paper-notes.md item 13 has the model; docs/model.md the table).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "dexelmill/validation/validation_cases.hpp"

namespace dexelmill::analysis {

// group: helix | slices | runout | kienzle | depth | stability.
using ToolCase = ValidationCase;

struct ToolOptions {
  std::string out = "out/validate-tool";
  unsigned jobs = 2;  // threads for the stability case
  std::function<void(double)> progress;
};

using ToolReport = ValidationReport;

// Runs every case and writes the curves behind them (helix.csv, slices.csv, runout.csv,
// kienzle.csv, stability.csv) into options.out.
ToolReport validate_tool(const ToolOptions& options);
void write_tool_report(const ToolReport& report, const std::string& dir);

// The helical cut of the first case as TOML: N = 3, r = 10 mm, 50 % radial immersion in down
// milling, `depth` (m) at `helix_deg`, `slices` (0: automatic). The tests run it too.
std::string helix_scenario(double helix_deg, double depth, int slices, int substeps = 1);

}  // namespace dexelmill::analysis
