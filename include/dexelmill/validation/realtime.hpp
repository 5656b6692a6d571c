// Real-time measurements: the paper's Table 3 real-time-factor bench, the substep validation at a
// fixed CNC cycle, and a wall-clock-paced fixed-cycle runner.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dexelmill/config/scenario.hpp"

namespace dexelmill::analysis {

// ---- Table 3 ----
inline constexpr int kRtfRuns = 3;

struct RtfCell {
  int teeth = 2;
  double dt = 1e-3;
  double rpm = 100.0;
  double paper_rtf = 0.0;
  int paper_dexels = 0;
  double rtf = 0.0;             // thread CPU time / simulated time, median of kRtfRuns runs
  double rtf_min = 0.0, rtf_max = 0.0;
  unsigned dexels = 0;          // after the run
  double median_step_s = 0.0;   // wall time of one update
  double p99_step_s = 0.0;
  double max_step_s = 0.0;
  double baseline_rtf = 0.0;    // the straightforward sorted-array implementation
  unsigned baseline_dexels = 0;
  // The same cell on the general workpiece (workpiece.model = "general", lines at the default
  // spacing): RTF as above, its lines, and the halting flags when the run halts (then no RTF: a
  // halted run cuts nothing and its time says nothing).
  double general_rtf = 0.0;
  double general_median_step_s = 0.0;
  unsigned general_lines = 0;
  std::uint32_t general_halted = 0;
  double general_ratio() const noexcept { return general_halted == 0 && rtf > 0.0 ? general_rtf / rtf : 0.0; }
};

// The scenario of a Table 3 cell (docs/paper-notes.md: full slot, v_x = 0.02 m/s, 200 initial dexels over
// 0.1 m, the arc scheme by default).
Scenario table3_scenario(int teeth, double dt, double rpm, double duration);
// The same on the general workpiece (its default spacing, R / 50).
Scenario table3_general_scenario(int teeth, double dt, double rpm, double duration);
std::vector<RtfCell> table3_cells();
// Runs every cell for `duration` simulated seconds (10 s: the paper's), on the paper's field and,
// with_general, on the general workpiece.
std::vector<RtfCell> bench_rtf(double duration, bool with_baseline, const std::function<void(double)>& progress,
                               bool with_general = true);
// The markdown table of the cells (docs/performance.md holds what it printed).
std::string rtf_table(const std::vector<RtfCell>& cells);
void write_rtf_report(const std::vector<RtfCell>& cells, double duration, const std::string& dir);

// ---- substeps ----
struct SubstepPoint {
  double rpm = 0.0;
  std::string variant;          // e.g. "arc, 3 deg/step"
  double e_max_percent = 0.0, e_mean_percent = 0.0;
  double rtf = 0.0;
  double mean_substeps = 0.0;
};
std::vector<SubstepPoint> validate_substeps(double cycle, double max_angle_deg, unsigned jobs,
                                            const std::function<void(double)>& progress);
void write_substeps_report(const std::vector<SubstepPoint>& points, double cycle,
                           double max_angle_deg, const std::string& dir);

// ---- fixed-cycle runner ----
struct RtOptions {
  double cycle = 1e-3;     // s, wall-clock period
  double duration = 10.0;  // s
  int priority = 80;       // SCHED_FIFO priority, when allowed
};
struct RtReport {
  std::size_t cycles = 0;
  bool memory_locked = false;
  bool realtime_scheduling = false;
  std::string scheduling_note;
  double compute_median_s = 0, compute_p99_s = 0, compute_p999_s = 0, compute_max_s = 0;
  double latency_median_s = 0, latency_p99_s = 0, latency_p999_s = 0, latency_max_s = 0;
  std::size_t missed_by_compute = 0;   // compute time alone exceeded the cycle
  std::size_t missed_by_wakeup = 0;    // woke so late that the cycle's end had passed
  std::vector<double> compute_s, latency_s;
  unsigned dexels_final = 0;
  std::uint32_t flags = 0;
};
// The scenario's cycle (dt * substeps) must equal options.cycle (the caller adjusts dt).
RtReport run_fixed_cycle(const Scenario& scenario, const RtOptions& options);
void write_rt_report(const RtReport& report, const Scenario& scenario, const RtOptions& options,
                     const std::string& dir);

double parse_duration(const std::string& text, const char* what);  // "1ms", "10s", "250us", "0.5"

}  // namespace dexelmill::analysis
