#include "dexelmill/chatter_monitor.hpp"

#include <cmath>
#include <numbers>

namespace dexelmill {

void ChatterMonitor::reset(double pitch) noexcept {
  *this = ChatterMonitor{};
  pitch_ = pitch;
}

void ChatterMonitor::update(double t, double angle, Vec2 d, double feed_per_tooth,
                            bool in_cut) noexcept {
  if (!in_cut || feed_per_tooth <= 0.0) {
    // Rest: keep the pitch, forget the history. A short gap (the tool leaving the cut under
    // chatter) keeps the indicator: it is cleared after 64 consecutive calls out of cut.
    if (++idle_ > 64) {
      const double pitch = pitch_;
      *this = ChatterMonitor{};
      pitch_ = pitch;
    }
    return;
  }
  idle_ = 0;
  if (!started_) {
    started_ = true;
    next_angle_ = angle + pitch_;
    slow_mean_ = d.x;
    last_dev_ = 0.0;
    return;
  }
  // Once per tooth period.
  if (pitch_ > 0.0 && angle >= next_angle_) {
    next_angle_ += pitch_ * std::floor((angle - next_angle_) / pitch_ + 1.0);
    if (have_sample_) {
      const double dx = d.x - last_sample_.x, dy = d.y - last_sample_.y;
      mean_sq_ += (dx * dx + dy * dy - mean_sq_) / 16.0;
      level_ = std::sqrt(mean_sq_);
      const double on = 0.05 * feed_per_tooth, off = 0.025 * feed_per_tooth;
      chatter_ = chatter_ ? level_ > off : level_ > on;
    }
    last_sample_ = d;
    have_sample_ = true;
  }
  // Frequency from zero crossings of x about a slow mean (time constant ~ 200 calls).
  slow_mean_ += (d.x - slow_mean_) / 200.0;
  const double dev = d.x - slow_mean_;
  if ((dev > 0.0) != (last_dev_ > 0.0) && last_dev_ != 0.0) {
    const double tc = t;  // crossing time, to one cycle
    if (last_crossing_t_ >= 0.0) {
      const double hp = tc - last_crossing_t_;
      half_period_ = half_period_ > 0.0 ? half_period_ + (hp - half_period_) / 8.0 : hp;
      frequency_ = half_period_ > 0.0 ? std::numbers::pi / half_period_ : 0.0;
    }
    last_crossing_t_ = tc;
  }
  last_dev_ = dev;
}

}  // namespace dexelmill
