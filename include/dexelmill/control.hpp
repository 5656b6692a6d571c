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
// Adaptive feed: the resultant force |F| is low-passed over one tooth period, and a PI law on the
// relative error e = (force_limit - |F|) / force_limit gives the feed scale
//   s = clamp(kp e + I, min_feed, 1),   dI/dt = ki e,
// with conditional integration as anti-windup (I is frozen while s is clamped and e would push it
// further out), so the feed recovers at once when the depth falls. Out of the cut the scale is 1.
#pragma once

#include <cstddef>
#include <vector>

#include "dexelmill/engagement.hpp"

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
  bool empty() const noexcept { return rpm.empty(); }
};

class Controller {
 public:
  // teeth: for the tooth period of the force filter. An empty table: no stable speed (the
  // spindle is never moved; critical_depth is 0).
  Controller(const ControlParams& params, StabilityTable table, int teeth);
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
    double force = 0.0;
    double integral = 1.0;     // the PI's factor on the feed-forward
    double scale = 1.0;        // the feed scale last put out
    double scale_seen1 = 1.0, scale_seen2 = 1.0;  // ... through the force's filter once and twice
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
  int teeth_ = 1;
  State s_;
};

}  // namespace dexelmill
