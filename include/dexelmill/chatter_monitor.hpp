// An online chatter indicator that can run every cycle in a real-time loop (no allocation, O(1)).
//
// Once per tooth period (when the spindle has turned by one tooth pitch since the last sample) it
// samples the tool deflection; in a stable cut successive samples agree, under chatter they
// differ. An exponential average over about 16 tooth periods of the squared differences is
// compared with 5 % of the feed per tooth (with hysteresis: on above 5 %, off below 2.5 %). The
// chatter frequency is estimated from the zero crossings of the x deflection about its slow mean.
// It is the per-cycle counterpart of analysis::detect_chatter, which decides offline over a whole
// settled window.
#pragma once

#include "dexelmill/geometry.hpp"

namespace dexelmill {

class ChatterMonitor {
 public:
  // pitch: tooth pitch (rad).
  void reset(double pitch) noexcept;
  // t (s), cumulative spindle angle (rad), deflection (m), feed per tooth (m). Out of cut the
  // monitor rests (no chatter) and starts afresh when cutting resumes.
  void update(double t, double spindle_angle, Vec2 deflection, double feed_per_tooth,
              bool in_cut) noexcept;
  bool chatter() const noexcept { return chatter_; }
  double frequency_rad_s() const noexcept { return chatter_ ? frequency_ : 0.0; }
  double level_m() const noexcept { return level_; }  // RMS of once-per-tooth differences

 private:
  double pitch_ = 0.0;
  double next_angle_ = 0.0;
  bool have_sample_ = false;
  Vec2 last_sample_{};
  double mean_sq_ = 0.0;
  double level_ = 0.0;
  bool chatter_ = false;
  // zero crossings
  double slow_mean_ = 0.0;
  double last_dev_ = 0.0;
  double last_crossing_t_ = -1.0;
  double half_period_ = 0.0;
  double frequency_ = 0.0;
  bool started_ = false;
  int idle_ = 0;
};

}  // namespace dexelmill
