// The paper's static force validation (section 3.1): Eq. 14, Fig. 7, 8, 10, 11 and the Fig. 9 sweep,
// each for the paper-faithful scheme and the improved ones.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "dexelmill/validation/error_metrics.hpp"
#include "dexelmill/model.hpp"
#include "dexelmill/config/scenario.hpp"

namespace dexelmill::analysis {

struct StaticCase {
  std::string id;      // e.g. "fig7_dt0.5ms"
  std::string figure;  // e.g. "Fig. 7 (top)"
  int teeth = 1;
  double rpm = 2000.0;
  double feed = 0.01;  // m/s
  double dt = 1e-3;    // s
  std::string claim;   // what the paper says about it
};

struct RevolutionTrace {  // one revolution in the steady window, for plots
  std::vector<double> angle_deg, fx, fy, fx_exact, fy_exact;
};

struct CaseResult {
  StaticCase spec;
  Scheme scheme = Scheme::arc;
  ForceError error;
  RevolutionTrace trace;
  unsigned dexels_final = 0;
};

struct SweepPoint {
  double dt = 0.0, rpm = 0.0;
  Scheme scheme = Scheme::arc;
  ForceError error;
};

// Per dt and scheme: the first speed of the sweep where E_max > 10 % and where E_mean > 5 %
// (0 when none), and the highest speed below which every point meets both (the usable limit).
struct SweepLimit {
  double dt = 0.0;
  Scheme scheme = Scheme::arc;
  double first_emax_over_rpm = 0.0;
  double first_emean_over_rpm = 0.0;
  double usable_up_to_rpm = 0.0;
  double paper_limit_rpm = 0.0;
};

struct Eq14Result {
  Scheme scheme = Scheme::arc;
  double angle_deg = 0.0;  // spindle angle of the sample used
  Vec2 simulated{}, exact{};
};

struct StaticReport {
  std::vector<Eq14Result> eq14;
  std::vector<CaseResult> cases;
  std::vector<SweepPoint> sweep;
  std::vector<SweepLimit> limits;
};

struct StaticOptions {
  double rpm_from = 200.0, rpm_to = 10000.0, rpm_step = 100.0;
  std::vector<double> dts{1e-3, 5e-4, 2e-4};
  std::vector<Scheme> schemes{Scheme::paper, Scheme::instant, Scheme::arc};
  unsigned jobs = 1;
  std::function<void(double)> progress;
};

// The scenario of one case: Table 1 with the case's teeth, speed, feed and step, long enough for
// two whole revolutions after full immersion.
Scenario static_case_scenario(const StaticCase& spec, Scheme scheme);
CaseResult run_static_case(const StaticCase& spec, Scheme scheme);
std::vector<StaticCase> paper_static_cases();
StaticReport validate_static(const StaticOptions& options);
// Writes static.json and report.md into dir (created if missing).
void write_static_report(const StaticReport& report, const std::string& dir);

}  // namespace dexelmill::analysis
