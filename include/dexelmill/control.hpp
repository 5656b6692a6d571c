// Acting on the process in the loop: a stable spindle speed when chatter is flagged, and an
// adaptive feed that holds the cutting force. One object, one update() per cycle, no allocation
// after construction; the HAL component (through the C API) and `dexelmill run --control` call the
// same code. See docs/paper-notes.md item 15 for the laws and their reasons.
//
// Stable speed: a stability table (critical depth against spindle speed over the machine's
// range, computed by sdm at set-up: analysis::stability_table) gives at every cycle
// - critical_depth: the table's critical depth at the present speed (linear between entries);
// - stable_rpm: the speed nearest to the present one whose critical depth is at least the
//   present depth times (1 + margin); the present speed when none is (no_stable_speed).
// When the chatter flag rises and the structure has modes, the spindle override becomes
// stable_rpm / programmed speed and stays there while the programmed speed does not change (a new
// S word gives the programme the spindle back). A rising flag at the chosen speed chooses again.
// The table is for one engagement (the straight cut's at load). When the engagement measured in
// the cut (EngagementMeter) is another while the flag is up or a choice holds, the controller asks
// for that engagement's table (Out::table_request); the caller computes it outside the loop and
// hands it over (adopt); the choice is then checked against it, and made again where the speed
// chosen is not stable for the engagement actually cut.
//
// Adaptive feed: the resultant force |F| is averaged over each period the cut repeats with (a
// tooth pitch, a revolution for a variable pitch or runout); the load L = mean |F| / (the XY feed
// measured from the commanded positions over that period and, by half a pitch, the one before)
// gives the feed-forward force_limit / (L v_p), v_p the programme's XY feed at scale 1
// (In::programmed_feed times the motion's XY share; unknown: L = |F| / the scale put out), and a
// PI factor on the relative error e = (force_limit - |F|) / force_limit trims it:
//   s = clamp(ff (kp e + I), min_feed, 1),   dI/dt = ki e,
// with conditional integration as anti-windup (I is frozen while s is clamped and e would push it
// further out), so the feed recovers at once when the depth falls. Out of the cut the scale is 1.
// Details in control.cpp and docs/control.md.
#pragma once

#include <cstddef>
#include <vector>

#include "dexelmill/engagement.hpp"
#include "dexelmill/tool.hpp"

namespace dexelmill {

struct ControlParams {
  bool avoidance = true;        // a rising flag moves the spindle (control.avoidance = "on")
  double margin = 0.2;          // critical depth over present depth, minus 1
  double force_limit = 0.0;     // N; 0: no adaptive feed
  double kp = 0.5;              // 1 (feed scale per relative force error)
  double ki = 5.0;              // 1/s
  double min_feed = 0.05;       // smallest feed scale
  double spindle_rate = 2000.0; // rev/min per s: the offline twin's spindle (run --control)
  int speeds = 201;             // entries of the stability table over the machine's range
  double rpm_min = 0.0, rpm_max = 0.0;  // rev/min, [machine] spindle_rpm; 0, 0: not given
};

// Critical depth (m) against spindle speed (rev/min, ascending), for one engagement.
struct StabilityTable {
  std::vector<double> rpm, depth;
  Engagement engagement;  // the cut's the lobes are for (the straight cut's, or one measured)
  std::size_t computed = 0;  // speeds sdm computed; the others interpolated (analysis::stability_table)
  bool empty() const noexcept { return rpm.empty(); }
};

class Controller {
 public:
  // tool: the compiled tool, whose period_angle (the spindle's turn after which the cut repeats:
  // a pitch, a whole revolution for a variable pitch or runout) the adaptive feed takes the mean
  // force over. An empty table: no stable speed (the spindle is never moved; critical_depth is 0).
  Controller(const ControlParams& params, StabilityTable table, const Tool& tool);
  Controller(const Controller&) = delete;  // it may point at a table it does not own
  Controller& operator=(const Controller&) = delete;

  struct In {
    double t = 0.0;               // s
    double programmed_rpm = 0.0;  // the programme's speed, without override (magnitude)
    double rpm = 0.0;             // the spindle's present speed (magnitude)
    double depth = 0.0;           // m
    double fx = 0.0, fy = 0.0;    // N
    bool chatter = false;         // the online flag (ChatterMonitor)
    MeasuredEngagement engagement;  // of the present cut (EngagementMeter), for the stable speed
    // The commanded tool-centre position (m) this cycle: the feed the cut gets is measured from
    // it (whatever the CNC's planner made of the feed scale asked for).
    double u_x = 0.0, u_y = 0.0;
    // m/s, the programme's path speed at feed scale 1 (F without override, along the move's
    // XYZ direction: LinuxCNC's motion.requested-vel); < 0: unknown (the feed scale put out is
    // taken as applied).
    double programmed_feed = -1.0;
  };
  struct Out {
    double critical_depth = 0.0;  // m at the present speed (0: no table)
    double stable_rpm = 0.0;      // rev/min
    bool no_stable_speed = false; // no speed of the range is stable at the present depth
    double spindle_override = 1.0;  // factor on the programmed speed
    double feed_scale = 1.0;        // factor on the programmed feed (LinuxCNC's adaptive feed)
    double force = 0.0;             // N, the filtered resultant
    int speed_changes = 0;          // how often the override was set
    // Valid: the stability table of this engagement is wanted (the present cut's, while a choice
    // made with another engagement's table awaits its check).
    MeasuredEngagement table_request;
  };
  void update(const In& in, Out& out) noexcept;
  void reset() noexcept;

  double critical_depth_at(double rpm) const noexcept;
  // The nearest speed with a critical depth >= depth (1 + margin); < 0 when there is none.
  double stable_rpm_for(double rpm, double depth) const noexcept;
  const StabilityTable& table() const noexcept { return *table_; }
  // From now on the stability table is *table (owned by the caller, alive while this is used):
  // a table computed after set-up, outside the real-time loop. A pointer swap: no allocation.
  void adopt(const StabilityTable* table) noexcept { table_ = table != nullptr ? table : &own_; }
  const ControlParams& params() const noexcept { return params_; }

  // Everything update() changes: plain data, copied as one value (a process's saved state).
  struct State {
    double last_t = -1.0;
    double integral = 1.0;     // the PI's factor on the feed-forward
    double scale = 1.0;        // the feed scale last put out
    // The period being summed (spindle turn, s, and the integrals of the resultant force, the
    // XY feed and the scale over it), and the last whole periods' means: the force (N), the
    // feed (m/s) and the scale, with the period before's feed and scale.
    double turn = 0.0, time = 0.0, force_sum = 0.0, feed_sum = 0.0, scale_sum = 0.0;
    double force = 0.0, feed = 0.0, feed_before = 0.0, scale_mean = 1.0, scale_before = 1.0;
    bool measured = false;  // a whole period has been seen
    // The last commanded position and depth (m); placed: a position has been seen.
    double last_x = 0.0, last_y = 0.0, last_depth = 0.0;
    bool placed = false;
    double override_factor = 1.0;
    double latched_programmed = 0.0;  // the programmed speed the override was chosen for
    bool last_chatter = false;
    int speed_changes = 0;
    // A choice (or the finding that there is none) made with another engagement's table than the
    // cut's, for the programmed speed pending_programmed: checked once the cut's table is in use.
    bool pending = false;
    double pending_programmed = 0.0;
  };
  const State& state() const noexcept { return s_; }
  void set_state(const State& s) noexcept { s_ = s; }

 private:
  // The nearest speed with a critical depth >= depth (1 + margin) more than `away` rev/min from
  // rpm; < 0 when there is none.
  double nearest_stable(double rpm, double depth, double away) const noexcept;
  ControlParams params_;
  StabilityTable own_;
  const StabilityTable* table_ = &own_;
  double period_angle_ = 0.0;  // rad
  // The share of a period's mean force that the period before's feed cut: half a (mean) pitch
  // over the period.
  double before_share_ = 0.5;
  State s_;
};

}  // namespace dexelmill
