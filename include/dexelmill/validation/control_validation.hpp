// dexelmill validate control: the online chatter detector (ChatterMonitor) over a matrix of
// set-ups, not one case (issue 27 item 1). Each case is a cut that sdm calls stable (depth at most
// 90 % of its critical depth at that speed and engagement) or unstable (at least 110 %); a stable
// case must never raise the flag, an unstable one must raise it within max(1 s, 20 tooth periods)
// of the onset (the cut at full engagement).
//
// The matrix spans, by a low-discrepancy (Halton) sequence over the ranges, so that every case is
// a different machine: one mode in x or an x/y pair (50 Hz - 3 kHz, damping ratio 0.005-0.1,
// relative damping), N = 1-10 teeth, radial immersion 5-100 % in up- and down-milling, tooth
// frequency 0.05-3 times the mode's; and one event per case, in turn: an entry, an exit, a corner
// (general workpiece), a feed change, a speed change, runout (an eccentric spindle axis: a forced
// vibration at the spindle frequency) or a 30 deg helix. The structure's stiffness is scaled so
// that zoa's absolute minimum depth is 2 mm; nothing of the detector is set per case.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace dexelmill::analysis {

struct ControlCase {
  int index = 0;
  std::string id;           // e.g. "c07"
  std::string event;        // entry | exit | corner | feed | speed | runout | helix
  std::string what;         // one line: the set-up
  std::string toml;         // the scenario file of the case
  bool unstable = false;    // depth at least 110 % of sdm's critical depth
  double fraction = 0.0;    // depth over sdm's critical depth (the smaller of two speeds/legs)
  double limit_m = 0.0;     // sdm's critical depth (m)
  double depth_m = 0.0;
  double mode_hz = 0.0, tooth_hz = 0.0;
  int teeth = 1;
  double immersion = 1.0;   // radial, of the diameter
  bool down = false;
  int modes = 1;            // 1: x only, 2: x and y
  double damping = 0.0;
  double sdm_growth_per_s = 0.0;  // sdm: ln |mu| per second of the cut as made (< 0: decays)
  double sdm_frequency_hz = 0.0;  // sdm: the chatter frequency
  double onset_s = 0.0;     // the cut at full engagement (one revolution after the centre passes the face)
  double bound_s = 0.0;     // max(1 s, 20 tooth periods): the flag must rise by onset + bound
  double duration_s = 0.0;
  double event_s = -1.0;    // when the exit, corner, feed or speed change comes (< 0: none in the cut)
  double fz_m = 0.0;        // feed per tooth
};

struct ControlResult {
  ControlCase c;
  double first_flag_s = -1.0;  // < 0: never
  int rises = 0;
  double flagged_s = 0.0;
  double delay_s = 0.0;        // unstable: first flag - onset
  bool pass = false;
  std::string verdict;         // the offline time-domain criterion's (stable | chatter | undecided | -)
  double cpu_s = 0.0;
};

struct ControlReport {
  std::vector<ControlResult> results;
  int false_flags() const noexcept;   // stable cases that raised the flag
  int missed() const noexcept;        // unstable cases not flagged within their bound
  bool pass() const noexcept { return !results.empty() && false_flags() == 0 && missed() == 0; }
};

// The cases: `count` of the matrix (the first ones take every event in both verdicts on both
// structure kinds: 28 cover them all).
std::vector<ControlCase> control_cases(int count);
// The first `count` cases, only those named in `only` when it is not empty (ConfigError naming an
// id the matrix does not have).
std::vector<ControlCase> select_control_cases(int count, const std::vector<std::string>& only);
inline constexpr int kControlMatrix = 84;   // validate control
inline constexpr int kControlReduced = 28;  // make test

struct ControlOptions {
  int count = kControlMatrix;
  std::vector<std::string> only;  // ids to run (empty: all)
  unsigned jobs = 2;
  std::function<void(double)> progress;
};

ControlReport validate_control(const ControlOptions& options);
// DIR/control.csv (one row per case), control.json, report.md (the table and control.png).
void write_control_report(const ControlReport& report, const std::string& dir);

}  // namespace dexelmill::analysis
