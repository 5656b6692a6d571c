#include "dexelmill/control.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace dexelmill {

Controller::Controller(const ControlParams& params, StabilityTable table, const Tool& tool)
    : params_(params), own_(std::move(table)),
      period_angle_(tool.period_angle > 0.0 && tool.period_angle <= 2.0 * std::numbers::pi ? tool.period_angle
                                                                                          : 2.0 * std::numbers::pi),
      before_share_(std::min(0.5, std::numbers::pi / std::max(1, tool.teeth) / period_angle_)) {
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

  // Adaptive feed. The chip, and with it the force, is proportional to the XY feed (F = v L: the
  // load L is the force per unit feed), so the scale that holds the limit is F_limit / (L v_p),
  // v_p the XY feed the programme asks for at scale 1. The force is taken as its mean over each
  // period the cut repeats with (a tooth pitch; a revolution for a variable pitch or runout):
  // the tooth-passing ripple, which a low-pass passes in part and the feed-forward would turn
  // into a ripple of the scale, averages out exactly. A tooth's chip is the feed over the pitch
  // before it, so a period's mean force answers to the feed over that period and the one before:
  // with the feed held over each period, the share of the one before is half a pitch over the
  // period (a half for a uniform pitch, 1 / (2N) over a revolution). The feed is measured from
  // the commanded positions, so that L holds whatever the CNC's planner did with the scale
  // (acceleration limits, blends); v_p is the programme's path speed times the XY share of the
  // present motion (a ramp's F is along its slope: at its knee the XY feed steps by
  // 1 / cos(slope), v_p with it, in the same cycle). Without the programme's speed the scale put
  // out is taken as applied (L = force / scale). A PI on the relative error, as a factor on it,
  // takes out what the feed-forward misses (the structure's deflection, a lagging applied scale),
  // with anti-windup; an edge force (F = a v + b) needs none: the measured load a + b / v at the
  // feed it holds gives the limit exactly.
  double feed_xy = 0.0, share_xy = 0.0;  // m/s; the XY share of the motion's speed
  if (s_.placed && dt > 0.0) {
    const double dx = in.u_x - s_.last_x, dy = in.u_y - s_.last_y, dz = in.depth - s_.last_depth;
    const double xy = std::hypot(dx, dy), xyz = std::sqrt(dx * dx + dy * dy + dz * dz);
    feed_xy = xy / dt;
    share_xy = xyz > 0.0 ? xy / xyz : 0.0;
  }
  s_.placed = true;
  s_.last_x = in.u_x;
  s_.last_y = in.u_y;
  s_.last_depth = in.depth;
  s_.time += dt;
  s_.force_sum += std::hypot(in.fx, in.fy) * dt;
  s_.feed_sum += feed_xy * dt;
  s_.scale_sum += s_.scale * dt;
  s_.turn += 2.0 * std::numbers::pi * in.rpm / 60.0 * dt;
  if (s_.turn >= period_angle_ && s_.time > 0.0) {
    s_.feed_before = s_.measured ? s_.feed : s_.feed_sum / s_.time;
    s_.scale_before = s_.measured ? s_.scale_mean : s_.scale_sum / s_.time;
    s_.force = s_.force_sum / s_.time;
    s_.feed = s_.feed_sum / s_.time;
    s_.scale_mean = s_.scale_sum / s_.time;
    s_.measured = true;
    s_.turn = std::fmod(s_.turn, period_angle_);
    s_.time = s_.force_sum = s_.feed_sum = s_.scale_sum = 0.0;
  } else if (in.rpm <= 0.0 && s_.time > 0.5) {
    s_.force = s_.force_sum / s_.time;  // a standing spindle: the mean over half a second
    s_.measured = true;
    s_.time = s_.force_sum = s_.feed_sum = s_.scale_sum = 0.0;
  }
  out.force = s_.force;
  if (params_.force_limit > 0.0) {
    const double e = (params_.force_limit - s_.force) / params_.force_limit;
    const double asked_xy = in.programmed_feed > 0.0 ? in.programmed_feed * share_xy : 0.0;  // m/s
    const double feed_seen = (1.0 - before_share_) * s_.feed + before_share_ * s_.feed_before;
    const double scale_seen = (1.0 - before_share_) * s_.scale_mean + before_share_ * s_.scale_before;
    double feed_forward = 1.0 / params_.min_feed;
    if (s_.measured && asked_xy > 0.0 && feed_seen > params_.min_feed * asked_xy) {
      // Measured: the force per unit XY feed, times the feed asked for.
      const double load = s_.force / feed_seen * asked_xy;
      if (load > 1e-9 * params_.force_limit) feed_forward = params_.force_limit / load;
    } else if (s_.measured) {
      const double load = s_.force / std::max(scale_seen, params_.min_feed);
      if (load > 1e-9 * params_.force_limit) feed_forward = params_.force_limit / load;
    }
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
