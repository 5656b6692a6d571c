#include "dexelmill/chatter_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace dexelmill {

void ChatterMonitor::reset(double pitch, int teeth) noexcept {
  *this = ChatterMonitor{};
  pitch_ = pitch;
  teeth_ = std::max(1, teeth);
}

void ChatterMonitor::rest() noexcept {
  ChatterMonitor fresh;
  fresh.pitch_ = pitch_;
  fresh.teeth_ = teeth_;
  fresh.flagged_at_ = flagged_at_;
  fresh.angle_total_ = angle_total_;
  fresh.last_angle_ = last_angle_;
  fresh.last_ux_ = last_ux_;
  fresh.last_uy_ = last_uy_;
  fresh.last_t_ = last_t_;
  *this = fresh;
}

void ChatterMonitor::observe(const Output& out, double rpm) noexcept {
  double da = out.spindle_angle - last_angle_;
  if (da < 0.0) da += 2.0 * std::numbers::pi;
  angle_total_ += da;
  last_angle_ = out.spindle_angle;
  const double dt = out.t - last_t_;
  const double speed = last_t_ >= 0.0 && dt > 0.0 ? std::hypot(out.u_x - last_ux_, out.u_y - last_uy_) / dt : 0.0;
  last_ux_ = out.u_x;
  last_uy_ = out.u_y;
  last_t_ = out.t;
  const double feed_per_tooth = rpm > 0.0 ? speed * 60.0 / (rpm * teeth_) : 0.0;
  update(out.t, angle_total_, {out.x - out.u_x, out.y - out.u_y}, feed_per_tooth,
         out.cutting_dexels > 0 || out.chip_max > 0.0);
}

void ChatterMonitor::update(double t, double angle, Vec2 d, double feed_per_tooth, bool in_cut) noexcept {
  const bool cutting = in_cut && feed_per_tooth > 0.0 && pitch_ > 0.0;
  if (cutting) {
    last_cut_angle_ = angle;
  } else if (!started_ || angle - last_cut_angle_ > 2.0 * pitch_ || feed_per_tooth <= 0.0) {
    // Out of the cut for more than two tooth periods (a low-immersion cut is out of it most of
    // every period, a tool jumping out under chatter for part of it): start afresh.
    if (started_) rest();
    return;
  }
  if (!started_) {
    started_ = true;
    next_angle_ = angle + pitch_;
    slow_mean_ = d.x;
    last_dev_ = 0.0;
  } else {
    // Once per tooth period, at the exact tooth angle (linear between this call and the last).
    while (angle >= next_angle_ && angle > prev_angle_) {
      const double w = (next_angle_ - prev_angle_) / (angle - prev_angle_);
      const double ts = prev_t_ + w * (t - prev_t_);
      sample(ts, {prev_d_.x + w * (d.x - prev_d_.x), prev_d_.y + w * (d.y - prev_d_.y)}, feed_per_tooth);
      next_angle_ += pitch_;
    }
    // Frequency from zero crossings of x about a slow mean (time constant ~ 200 calls).
    slow_mean_ += (d.x - slow_mean_) / 200.0;
    const double dev = d.x - slow_mean_;
    if ((dev > 0.0) != (last_dev_ > 0.0) && last_dev_ != 0.0) {
      if (last_crossing_t_ >= 0.0) {
        const double hp = t - last_crossing_t_;
        half_period_ = half_period_ > 0.0 ? half_period_ + (hp - half_period_) / 8.0 : hp;
        frequency_ = half_period_ > 0.0 ? std::numbers::pi / half_period_ : 0.0;
      }
      last_crossing_t_ = t;
    }
    last_dev_ = dev;
  }
  prev_t_ = t;
  prev_angle_ = angle;
  prev_d_ = d;
}

void ChatterMonitor::sample(double t, Vec2 p, double feed_per_tooth) noexcept {
  hist_[0] = hist_[1];
  hist_[1] = hist_[2];
  hist_[2] = hist_[3];
  hist_[3] = p;
  if (have_ < 4) {
    ++have_;
    if (have_ < 4) return;
  }
  // Third difference: p3 - 3 p2 + 3 p1 - p0.
  const double ex = hist_[3].x - 3.0 * hist_[2].x + 3.0 * hist_[1].x - hist_[0].x;
  const double ey = hist_[3].y - 3.0 * hist_[2].y + 3.0 * hist_[1].y - hist_[0].y;
  sum_e2_ += ex * ex + ey * ey;
  sum_p2_ += p.x * p.x + p.y * p.y;
  sum_p_.x += p.x;
  sum_p_.y += p.y;
  sum_fz_ += feed_per_tooth;
  if (++in_block_ < kBlock) return;
  const double level = std::sqrt(sum_e2_ / kBlock), rms = std::sqrt(sum_p2_ / kBlock);
  // The engagement changing (not linearly, as a depth ramp does): the second difference of the
  // block means against the deflection.
  const Vec2 mean{sum_p_.x / kBlock, sum_p_.y / kBlock};
  if (means_ >= 2) {
    const double cx = mean.x - 2.0 * mean1_.x + mean2_.x, cy = mean.y - 2.0 * mean1_.y + mean2_.y;
    if (std::hypot(cx, cy) > kEngagementChange * rms) settling_ = kBlocks;
  }
  // The feed per tooth changing (a feed or speed change, the adaptive feed acting) changes the
  // chip, and with it the static deflection: the same.
  const double fz = sum_fz_ / kBlock;
  if (means_ >= 1 && std::abs(fz - last_fz_) > kEngagementChange * std::max(fz, last_fz_)) settling_ = kBlocks;
  last_fz_ = fz;
  mean2_ = mean1_;
  mean1_ = mean;
  means_ = std::min(means_ + 1, 2);
  sum_fz_ = 0.0;
  sum_e2_ = sum_p2_ = 0.0;
  sum_p_ = {};
  in_block_ = 0;
  block(t, level, 1e-9 * rms, feed_per_tooth);
  if (settling_ > 0) --settling_;
}

void ChatterMonitor::block(double t, double level, double floor, double feed_per_tooth) noexcept {
  level_ = level;
  const double l = std::log(level + floor + 1e-300);
  block_t_[static_cast<std::size_t>(head_)] = t;
  block_l_[static_cast<std::size_t>(head_)] = l;
  head_ = (head_ + 1) % kBlocks;
  blocks_ = std::min(blocks_ + 1, kBlocks);
  const bool saturated = level > kSaturated * feed_per_tooth;
  bool growing = false;
  if (blocks_ >= kMinBlocks) {
    // Least squares of l against t over the ring; times relative to the newest for conditioning.
    double mt = 0.0, ml = 0.0, highest = -1e300, first_t = t;
    for (int k = 0; k < blocks_; ++k) {
      mt += block_t_[static_cast<std::size_t>(k)] - t;
      ml += block_l_[static_cast<std::size_t>(k)];
      first_t = std::min(first_t, block_t_[static_cast<std::size_t>(k)]);
      highest = std::max(highest, block_l_[static_cast<std::size_t>(k)]);
    }
    const double n = blocks_;
    mt /= n;
    ml /= n;
    double sxx = 0.0, sxy = 0.0;
    for (int k = 0; k < blocks_; ++k) {
      const double x = block_t_[static_cast<std::size_t>(k)] - t - mt, y = block_l_[static_cast<std::size_t>(k)] - ml;
      sxx += x * x;
      sxy += x * y;
    }
    if (sxx > 0.0) {
      const double slope = sxy / sxx;
      double ss = 0.0;
      for (int k = 0; k < blocks_; ++k) {
        const double r = block_l_[static_cast<std::size_t>(k)] - ml - slope * (block_t_[static_cast<std::size_t>(k)] - t - mt);
        ss += r * r;
      }
      growth_ = slope;
      growth_se_ = std::sqrt(ss / (n - 2.0) / sxx);
      growing = slope > kConfidence * growth_se_ && slope * (t - first_t) > std::numbers::ln2 &&
                l >= highest - std::numbers::ln2 && settling_ == 0;
    }
  }
  growing_run_ = growing ? growing_run_ + 1 : 0;
  // While the engagement changes, growth is not told from the change: the flag does not rise by
  // growth, and clears only on a clear decay.
  const bool decaying = blocks_ >= kMinBlocks && growth_ < -kConfidence * growth_se_;
  if (settling_ == 0 || decaying || saturated) quiet_run_ = growing || saturated ? 0 : quiet_run_ + 1;
  if (!chatter_) {
    if (growing_run_ >= kPersist || saturated) {
      chatter_ = true;
      flagged_at_ = t;
    }
  } else if (quiet_run_ >= kQuiet) {
    chatter_ = false;
  }
}

}  // namespace dexelmill
