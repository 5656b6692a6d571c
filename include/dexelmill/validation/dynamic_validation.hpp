// The paper's dynamic validation (section 3.2): the transient cuts of Fig. 13/14 and the stability
// lobes of Fig. 15/16, for the best scheme and the paper-faithful one.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "dexelmill/analysis/lobes.hpp"
#include "dexelmill/analysis/run.hpp"

namespace dexelmill::analysis {

// Table 2 with the best settings (arc chips, exact integrator with first-order hold).
Scenario table2_scenario();
// The low-immersion benchmark structure of Insperger & Stepan (2004): 922 Hz, damping 0.011
// (relative), 1.34e6 N/m, K_t = 6e8, K_n = 2e8 N/m^2, two teeth, on a 10 mm tool; radial depth
// `radial_fraction` of the diameter, up- or down-milling, fed at `feed` (m/s) along +x, dt = 5 us.
Scenario low_immersion_scenario(double radial_fraction, bool down, double feed);
// Table 2 as the paper ran it: paper chips, double-shot Eq. (19), force held over the step.
Scenario table2_paper_scenario();

struct TransientCase {
  std::string id;
  double depth = 0.0;
  RunSummary summary;
};

// Fig. 13/14: a = 10 mm and 30 mm at 600 rpm; writes DIR/<case>/timeseries.csv, transient.json,
// report.md.
std::vector<TransientCase> validate_transient(const std::string& dir);

struct LobeValidationOptions {
  unsigned jobs = 1;
  std::function<void(double)> progress;
  double grid_rpm_step = 50.0;   // Fig. 15 grid of simulated points
  double grid_depth_step = 0.0025;
};

// Fig. 15/16; writes lobes_*.csv, points.csv, fig16 runs, lobes.json, report.md.
void validate_lobes(const std::string& dir, const LobeValidationOptions& options);

}  // namespace dexelmill::analysis
