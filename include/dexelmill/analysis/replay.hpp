// Replay of a hardware-in-the-loop record (servo.csv of dexelmill-hil) through the offline
// simulator, and the verdicts drawn from it.
#pragma once

#include <string>
#include <vector>

#include "dexelmill/analysis/chatter.hpp"
#include "dexelmill/analysis/run.hpp"
#include "dexelmill/config/scenario.hpp"

namespace dexelmill::analysis {

struct ServoRecord {
  std::vector<Input> inputs;          // exactly as the HAL component gave them to the simulator
  std::vector<double> fx, fy;         // the forces it returned
  std::vector<int> chatter;           // online indicator
  // What the chatter control asked LinuxCNC for (columns spindle_override, adaptive_feed,
  // force_n; empty in a record without them).
  std::vector<double> spindle_override, adaptive_feed, force;
};

// Reads servo.csv (columns sample,t_s,u_x_m,u_y_m,rpm,depth_m,fx_n,fy_n,...). Throws ConfigError.
ServoRecord read_servo_csv(const std::string& path);
// The same from the file's text; `path` names it in messages. Every value is checked (finite, in
// the simulator's input ranges): ConfigError naming the row and the column otherwise.
ServoRecord parse_servo_csv(const std::string& text, const std::string& path);

struct Pass {
  std::size_t begin = 0, end = 0;  // servo periods with a depth of cut and a turning spindle
  double depth_m = 0.0;            // median depth
  double rpm = 0.0;
  ChatterResult verdict;           // over the pass after its entry (first 40 % skipped)
  double onset_depth_m = 0.0;      // depth where the non-synchronous vibration stopped decaying
  // The depth or the speed changed along the pass (by more than 5 % / 1 %): the onset is its
  // verdict, not verdict.stable (a single word would contradict it).
  bool varying = false;
  double depth_min_m = 0.0, depth_max_m = 0.0, rpm_min = 0.0, rpm_max = 0.0;
  double onset_t = -1.0;           // s, when the depth reached onset_depth_m
  double flag_t = -1.0;            // s, when the online flag first rose in the pass
  bool feed_scaled = false;        // the adaptive feed changed the feed along it: no onset estimate
};

struct ReplayResult {
  std::size_t periods = 0;
  std::size_t mismatches = 0;      // periods whose fx or fy differ in any bit
  double max_abs_difference_n = 0.0;
  std::vector<Sample> samples;     // the replayed run, one sample per servo period
  std::vector<Pass> passes;
  // The online detector replayed (ChatterMonitor on the replayed outputs): its flag against the
  // recorded one (periods that differ), and when it rose.
  std::size_t online_mismatches = 0;
  RunSummary::Online online;
  // The control, from the record's control columns (control.on false without them).
  ControlSummary control;
  std::uint32_t flags = 0;         // union of the simulator's flags over the record
  int direction = 0;               // the spindle's: +1 counter-clockwise, -1 clockwise, 0 never turned
  double workpiece_area_initial_m2 = 0.0, workpiece_area_final_m2 = 0.0;  // the material's
  double workpiece_volume_initial_m3 = 0.0, workpiece_volume_final_m3 = 0.0;  // the solid block's (layered)
};

ReplayResult replay(const ServoRecord& record, const Scenario& scenario);

}  // namespace dexelmill::analysis
