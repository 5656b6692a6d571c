// Offline runs of a scenario: the update() loop, recording, summaries and output files. May
// allocate; nothing here is used by the real-time core.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dexelmill/config/scenario.hpp"
#include "dexelmill/simulator.hpp"

namespace dexelmill::analysis {

// One recorded cycle.
struct Sample {
  double t = 0.0;
  double u_x = 0.0, u_y = 0.0;
  double x = 0.0, y = 0.0;
  double fx = 0.0, fy = 0.0, torque = 0.0;
  double spindle_angle = 0.0;  // rad, [0, 2 pi)
  double fz = 0.0;             // N, axial force
  double chip_max = 0.0;
  std::uint32_t dexels = 0;
  std::uint32_t cutting_dexels = 0;
  std::uint32_t flags = 0;
  // The online detector (ChatterMonitor) after this cycle, as the HAL component would show it.
  bool chatter_online = false;
  double chatter_growth_per_s = 0.0;
  double depth = 0.0;  // m, the depth of cut commanded this cycle
};

// Whole revolutions after full immersion: from the first cycle at which the tool centre has passed
// the workpiece face by one feed per revolution (every tooth then cuts a chip left by an earlier
// tooth across the full width), until the tool disc would leave the far end, cut to a whole number
// of spindle revolutions. Only defined for feed along +x at non-zero speed and feed.
struct Window {
  bool found = false;
  std::size_t begin = 0;  // first sample
  std::size_t end = 0;    // one past the last
  std::size_t cut_end = 0;  // one past the last sample before the tool reaches the far end
  int revolutions = 0;
};

struct Stats {
  double min = 0.0, max = 0.0, mean = 0.0;
};

struct ChatterVerdict {
  bool evaluated = false;  // the structure is not rigid and a settled window exists
  bool decided = false;
  bool stable = true;
  double chatter_frequency_rad_s = 0.0;
  double out_of_cut_fraction = 0.0;
  double growth_ratio = 0.0;
  double nonsync_rms_m = 0.0;
  double growth_per_s = 0.0;     // fitted growth of the once-per-period differences (1/s)
  double growth_se_per_s = 0.0;  // its standard error
  bool undecided = false;        // growth neither clearly positive nor negative: run longer
  std::string reason;
};

struct RunSummary {
  std::uint64_t steps = 0;
  double simulated_time_s = 0.0;
  double cpu_time_s = 0.0;
  double rtf = 0.0;
  std::uint32_t dexels_initial = 0;
  std::uint32_t dexels_final = 0;
  Stats fx, fy, torque;      // min and max over the run, mean over the window
  Window window;
  std::uint32_t flags = 0;   // union of all cycles' flags
  std::size_t state_bytes = 0;
  int invalid_cycles = 0;
  ChatterVerdict chatter;
  // The online detector over the run (ChatterMonitor, as in the HAL component): when its flag
  // first rose (s, < 0: never), how often it rose, and how long it was up (s).
  struct Online {
    double first_flag_s = -1.0;
    int rises = 0;
    double flagged_s = 0.0;
  } online;
  // Where something went wrong first (time < 0: never): the cutting halted (flag::halting), or a
  // rapid move (G0) cut material. line: the programme's line (G-code) or segment (1-based), 0
  // for the straight path.
  struct Event {
    double t = -1.0;
    double x = 0.0, y = 0.0;
    int line = 0;
  };
  Event halted, rapid_in_material;
  // The largest chip of any tooth over the run (m), where it was (t < 0: no chip), and the feed per
  // tooth programmed there (m: the move's feed over the spindle's turns per tooth; 0 in a rapid,
  // a dwell or with the spindle standing). A rigid structure on a straight move never exceeds it.
  struct Chip {
    double max_m = 0.0;
    double t = -1.0;
    double feed_per_tooth_m = 0.0;
    int line = 0;
  } largest_chip;
  double workpiece_area_initial_m2 = 0.0;  // of the material, from the dexel field
  double workpiece_area_final_m2 = 0.0;
  // Layered (2.5D) workpiece: the material's volume (m^3), else 0.
  double workpiece_volume_initial_m3 = 0.0, workpiece_volume_final_m3 = 0.0;
  int slices = 1;  // axial slices or workpiece layers
};

// One material interval of a dexel at the end of a run (m, in the scenario's frame): on the line
// along x at y = at (axis 0), or along y at x = at (axis 1, the general workpiece's second
// family), from start to end.
struct DexelInterval {
  int axis = 0;
  double at = 0.0, start = 0.0, end = 0.0;
};

// The chatter control of a run with RunOptions::control, one per cycle (beside samples).
struct ControlSample {
  double programmed_rpm = 0.0;  // the programme's speed
  double rpm = 0.0;             // the spindle's (after the override and its rate limit)
  double spindle_override = 1.0;
  double feed_scale = 1.0;      // as applied: 1 outside M52 P1 moves of a programme
  double path_time = 0.0;       // s, where the programme is (advances by feed_scale per second)
  double force = 0.0;           // N, filtered resultant
  double critical_depth = 0.0;  // m, at the present speed
  double stable_rpm = 0.0;
  double depth = 0.0;           // m
};

// What the control did (RunOptions::control).
struct ControlSummary {
  bool on = false;
  std::string note;             // the stability table, or why there is none
  // The tables of the engagements measured in the cut that the controller asked for, each one's
  // note (EngagementTables), in order.
  std::vector<std::string> engagement_tables;
  double force_limit = 0.0;     // N (0: no adaptive feed)
  int speed_changes = 0;
  double first_flag_s = -1.0;   // the online flag
  double change_s = -1.0, rpm_from = 0.0, rpm_to = 0.0;  // the first speed change
  bool no_stable_speed = false; // flagged at a depth no speed of the range is stable at
  double unapplied_s = -1.0;    // an override was asked for, the spindle did not follow (the
                                // HIL without dexelmill-hil --control: the loop is open)
  // The non-synchronous vibration (RMS of the deflection about its mean over the surrounding
  // tooth period, m) in the second before the speed change and in the last second of the cut.
  double vibration_before_m = 0.0, vibration_after_m = 0.0;
  // Adaptive feed (only when it acted, limit_reached_s < 0 otherwise): when the force first
  // reached the limit, the largest deviation of the filtered
  // force from the limit while the feed was held (relative; from 0.25 s after it was reached),
  // the smallest feed scale, and the feed scale at the end of the cut.
  double limit_reached_s = -1.0;
  double held_max_deviation = 0.0;
  double min_feed_scale = 1.0, last_feed_scale = 1.0;
  double programme_stretch = 1.0;  // run time over the programme's time
};

// The solid block's final material as a height map (when recording a layered run): the top of
// the material (m) over square cells, row-major, row j at y0 + (j + 1/2) cell, in the scenario's
// frame (as the outline is given).
struct HeightMap {
  int nx = 0, ny = 0;
  double x0 = 0.0, y0 = 0.0, cell = 0.0, bottom = 0.0, top = 0.0;  // m
  std::vector<float> tops;
  bool empty() const noexcept { return tops.empty(); }
};
HeightMap height_map(const Simulator& sim);
// Writes it as a NumPy .npy file (float32, shape (ny, nx)), its geometry into summary.json.
void write_height_map_npy(const std::string& path, const HeightMap& h);

struct RunResult {
  std::vector<DexelInterval> workpiece;  // the final material, line by line (when recording)
  HeightMap height_map;                  // the solid block's (layered, when recording)
  std::vector<Sample> samples;  // samples[0] is the placing call at t = 0
  std::vector<ControlSample> control;   // with RunOptions::control
  RunSummary summary;
  ControlSummary control_summary;
};

struct RunOptions {
  bool record = true;
  // The offline twin of the control in the loop (dexelmill::Controller on the online chatter
  // flag): the spindle follows the override at control.spindle_rate, the programme advances by
  // the adaptive feed's scale. The run lasts until the programme's end (at most 50 times as long).
  bool control = false;
  unsigned jobs = 1;  // for the stability table
  // Called now and then with the fraction done (0..1); for progress bars.
  std::function<void(double)> progress;
};

RunResult run(const Scenario& scenario, const RunOptions& options = {});

Window steady_window(const Scenario& scenario, const std::vector<Sample>& samples);
// The distance along a straight path from its start at which every line of the band the tool
// disc sweeps (lateral offsets -R..R) has met the material (m; -infinity when none does): the
// tool centre has passed the face there. For the paper's +x cut: x_begin - start.x.
double entry_distance(const Scenario& scenario);
// Mean torque (N m) of the samples with t0 <= t < t1 (NaN when there are none).
double mean_torque(const std::vector<Sample>& samples, double t0, double t1);
// The material a simulator holds, every interval of every line, in the scenario's frame.
std::vector<DexelInterval> material_intervals(const Simulator& sim);
// Lines of the general workpiece for these parameters (both families).
double grid_lines(const WorkpieceParams& w);

std::vector<std::string> flag_names(std::uint32_t flags);

// Memory a run will hold (bytes): the simulator's state and, when recording, the time series.
std::size_t run_memory_bytes(const Scenario& scenario, const RunOptions& options);
// What a run may hold: a quarter of this machine's physical memory, at most 4 GiB; run() refuses
// (ConfigError, with the estimate) a run that needs more.
std::size_t memory_budget_bytes();
// One line per flag set: its name and what it means for the results.
std::vector<std::string> flag_warnings(std::uint32_t flags);
nlohmann::json to_json(const RunSummary& summary, const Scenario& scenario);
// Columns t_s,u_x_m,u_y_m,x_m,y_m,fx_n,fy_n,torque_nm,dexels,cutting_dexels,chip_max_m.
// exact: 17 significant digits (each value reads back to the same double), else 9 to 12.
// Fills what the control did (all but note, force_limit and programme_stretch) from a run's
// samples and control samples (a run with RunOptions::control, or a replayed HIL record).
void summarise_control(ControlSummary& summary, const std::vector<Sample>& samples,
                       const std::vector<ControlSample>& control, int teeth);
// control.csv: t_s, programmed_rpm, rpm, spindle_override, feed_scale, path_time_s, force_n,
// critical_depth_m, stable_rpm, depth_m, chatter (the online flag), chatter_growth_per_s.
void write_control_csv(const std::string& path, const RunResult& result);
nlohmann::json to_json(const ControlSummary& control);
// The header of timeseries.csv: each column a field of dexelmill/output_fields.hpp (csv_column).
std::string timeseries_header();
void write_timeseries_csv(const std::string& path, const std::vector<Sample>& samples, bool exact = false);
// workpiece.csv: axis,at_m,start_m,end_m, one material interval a row (axis x: the line along x at
// y = at; axis y: along y at x = at).
void write_workpiece_csv(const std::string& path, const std::vector<DexelInterval>& dexels);

// Thread CPU time in seconds.
double thread_cpu_seconds() noexcept;

}  // namespace dexelmill::analysis
