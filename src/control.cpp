#include "dexelmill/control.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace dexelmill {

Controller::Controller(const ControlParams& params, StabilityTable table, int teeth)
    : params_(params), own_(std::move(table)), teeth_(std::max(1, teeth)) {
  reset();
}

void Controller::reset() noexcept {
  s_ = State{};
}

double Controller::critical_depth_at(double rpm) const noexcept {
  const std::vector<double>& r = table_->rpm;
  if (r.empty()) return 0.0;
  if (rpm <= r.front()) return table_->depth.front();
  if (rpm >= r.back()) return table_->depth.back();
  const auto it = std::upper_bound(r.begin(), r.end(), rpm);
  const std::size_t k = static_cast<std::size_t>(it - r.begin());
  const double w = (rpm - r[k - 1]) / (r[k] - r[k - 1]);
  return table_->depth[k - 1] + w * (table_->depth[k] - table_->depth[k - 1]);
}

double Controller::stable_rpm_for(double rpm, double depth) const noexcept { return nearest_stable(rpm, depth, -1.0); }

double Controller::nearest_stable(double rpm, double depth, double away) const noexcept {
  const double need = depth * (1.0 + params_.margin);
  double best = -1.0, best_distance = 0.0;
  for (std::size_t k = 0; k < table_->rpm.size(); ++k) {
    const double d = std::abs(table_->rpm[k] - rpm);
    if (!(table_->depth[k] >= need) || d <= away) continue;
    if (best < 0.0 || d < best_distance) {
      best = table_->rpm[k];
      best_distance = d;
    }
  }
  return best;
}

void Controller::update(const In& in, Out& out) noexcept {
  const double dt = s_.last_t >= 0.0 ? std::max(0.0, in.t - s_.last_t) : 0.0;
  s_.last_t = in.t;

  // Stable speed.
  const double found = stable_rpm_for(in.rpm, in.depth);
  out.critical_depth = critical_depth_at(in.rpm);
  out.no_stable_speed = !table_->empty() && in.depth > 0.0 && found < 0.0;
  out.stable_rpm = found >= 0.0 ? found : in.rpm;
  // A new programmed speed gives the spindle back to the programme.
  if (s_.latched_programmed > 0.0 && std::abs(in.programmed_rpm - s_.latched_programmed) > 1e-9 * s_.latched_programmed) {
    s_.override_factor = 1.0;
    s_.latched_programmed = 0.0;
  }
  const bool matches = in.engagement.valid && !table_->empty() && same_engagement(in.engagement.e, table_->engagement);
  if (params_.avoidance && in.chatter && !s_.last_chatter && !table_->empty() && in.programmed_rpm > 0.0 && in.depth > 0.0) {
    // The table says the present speed is stable but the process chatters (another engagement
    // than the table's, or the table's margin too small): take the nearest stable speed at least
    // 2 % away.
    double target = found;
    if (target >= 0.0 && std::abs(target - in.rpm) <= 0.02 * in.rpm) target = nearest_stable(in.rpm, in.depth, 0.02 * in.rpm);
    if (target > 0.0) {
      s_.override_factor = target / in.programmed_rpm;
      s_.latched_programmed = in.programmed_rpm;
      ++s_.speed_changes;
    }
    // Chosen from another engagement's lobes (or none found there): to be checked against the
    // cut's own once they are here.
    s_.pending = !matches;
    s_.pending_programmed = in.programmed_rpm;
  }
  if (s_.pending && std::abs(in.programmed_rpm - s_.pending_programmed) > 1e-9 * s_.pending_programmed) {
    s_.pending = false;  // a new programmed speed: the programme has the spindle again
  }
  // The table of the engagement cut, adopted after the choice: the choice again where the speed
  // chosen (the programmed one times the override: the spindle may still be on its way) is not
  // stable for it.
  if (params_.avoidance && matches && s_.pending && in.programmed_rpm > 0.0 && in.depth > 0.0) {
    s_.pending = false;
    if (!(critical_depth_at(s_.override_factor * in.programmed_rpm) >= in.depth * (1.0 + params_.margin))) {
      const double target = found;  // this table's nearest stable speed
      if (target > 0.0) {
        s_.override_factor = target / in.programmed_rpm;
        s_.latched_programmed = in.programmed_rpm;
        ++s_.speed_changes;
      }
    }
  }
  out.table_request = MeasuredEngagement{};
  if (params_.avoidance && s_.pending && in.engagement.valid && !matches && !table_->empty()) out.table_request = in.engagement;
  s_.last_chatter = in.chatter;
  out.spindle_override = s_.override_factor;
  out.speed_changes = s_.speed_changes;

  // Adaptive feed: the resultant force over about one tooth period. The chip, and with it the
  // force, is proportional to the feed (F = s L: the load L is what the cut would take at the
  // programmed feed), so the scale that holds the limit is F_limit / L, with L the filtered force
  // over the scale as the force saw it (the chip follows the scale over a tooth period, the filter
  // another: the scale through the same filter twice). That feed-forward follows any ramp of the
  // load within the filter's lag; a PI on the relative error, as a factor on it, takes what is not
  // proportional (edge forces, the structure's deflection) out, with anti-windup.
  const double f = std::hypot(in.fx, in.fy);
  const double tooth_period = in.rpm > 0.0 ? 60.0 / (in.rpm * teeth_) : 0.0;
  const double alpha = dt > 0.0 && tooth_period > 0.0 ? dt / (tooth_period + dt) : 1.0;
  s_.force += alpha * (f - s_.force);
  s_.scale_seen1 += alpha * (s_.scale - s_.scale_seen1);
  s_.scale_seen2 += alpha * (s_.scale_seen1 - s_.scale_seen2);
  out.force = s_.force;
  if (params_.force_limit > 0.0) {
    const double e = (params_.force_limit - s_.force) / params_.force_limit;
    const double load = s_.force / std::max(s_.scale_seen2, params_.min_feed);
    const double feed_forward = load > 1e-9 * params_.force_limit ? params_.force_limit / load : 1.0 / params_.min_feed;
    const double trim = params_.kp * e + s_.integral;
    const double raw = feed_forward * trim;
    const double scale = std::clamp(raw, params_.min_feed, 1.0);
    const bool pushing_out = (raw > 1.0 && e > 0.0) || (raw < params_.min_feed && e < 0.0);
    if (!pushing_out) s_.integral = std::clamp(s_.integral + params_.ki * e * dt, 0.2, 5.0);
    s_.scale = scale;
    out.feed_scale = scale;
  } else {
    out.feed_scale = 1.0;
  }
}

}  // namespace dexelmill
