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

void ChatterMonitor::reset(const Tool& tool) noexcept {
  // Alike teeth on an eccentric axis: 3 or more, evenly spaced, no tooth's own radial runout.
  const int n = tool.teeth;
  bool eccentric_only = n >= 3 && tool.runout;
  for (int j = 0; j < n && eccentric_only; ++j) {
    if (tool.runout_radial[static_cast<std::size_t>(j)] != 0.0) eccentric_only = false;
    const double even = tool.angle[0] + 2.0 * std::numbers::pi * j / n;
    if (std::abs(tool.angle[static_cast<std::size_t>(j)] - even) > 1e-12) eccentric_only = false;
  }
  if (!eccentric_only) {
    reset(tool.period_angle, n);
    return;
  }
  reset(2.0 * std::numbers::pi / n, n);
  // (1 - z^-1)^3 (1 - 2 c z^-1 + z^-2) / (2 (1 + c)), c = cos(2 pi / N): the third difference's
  // taps 1, -3, 3, -1 convolved with the notch's 1, -2c, 1.
  const double c = std::cos(2.0 * std::numbers::pi / n), g = 1.0 / (2.0 * (1.0 + c));
  const double third[4] = {1.0, -3.0, 3.0, -1.0}, notch[3] = {1.0, -2.0 * c, 1.0};
  notch_ = {};
  for (int a = 0; a < 4; ++a) {
    for (int b = 0; b < 3; ++b) notch_[static_cast<std::size_t>(a + b)] += g * third[a] * notch[b];
  }
  unit_ = n;
}

void ChatterMonitor::rest() noexcept {
  ChatterMonitor fresh;
  fresh.pitch_ = pitch_;
  fresh.teeth_ = teeth_;
  fresh.notch_ = notch_;
  fresh.unit_ = unit_;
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
    // A cut that begins is an engagement change: no growth is told from it for a fit window.
    settling_ = kBlocks;
    next_angle_ = angle + pitch_ / kPhases;
    slow_mean_ = d.x;
    last_dev_ = 0.0;
  } else {
    // Once per tooth period, at the exact tooth angle: a cubic through the last four calls, in
    // the interval between the second and the third (one call late), so that the interpolation's
    // error (the numerics' noise floor: the tooth angle falls anywhere between two steps) is of
    // the fourth order in the turn per call (linear: of the second, ~1e-3 of a vibration at a
    // twentieth of its period per call, enough to hide slow chatter's growth).
    push_call(t, angle, d);
    while (calls_ >= 3 && next_angle_ < call_a_[2]) {
      const double a1 = call_a_[1], a2 = call_a_[2];
      if (!(a2 > a1) || next_angle_ < a1) {
        next_angle_ += pitch_ / kPhases;  // the spindle stood still or the calls jumped: no sample here
        continue;
      }
      const double w = (next_angle_ - a1) / (a2 - a1);
      const double ts = call_t_[1] + w * (call_t_[2] - call_t_[1]);
      Vec2 p{call_d_[1].x + w * (call_d_[2].x - call_d_[1].x), call_d_[1].y + w * (call_d_[2].y - call_d_[1].y)};
      const double a0 = call_a_[0], a3 = call_a_[3];
      if (calls_ == 4 && a1 > a0 && a3 > a2) {
        const double x = next_angle_;
        const double l0 = (x - a1) * (x - a2) * (x - a3) / ((a0 - a1) * (a0 - a2) * (a0 - a3));
        const double l1 = (x - a0) * (x - a2) * (x - a3) / ((a1 - a0) * (a1 - a2) * (a1 - a3));
        const double l2 = (x - a0) * (x - a1) * (x - a3) / ((a2 - a0) * (a2 - a1) * (a2 - a3));
        const double l3 = (x - a0) * (x - a1) * (x - a2) / ((a3 - a0) * (a3 - a1) * (a3 - a2));
        p = {l0 * call_d_[0].x + l1 * call_d_[1].x + l2 * call_d_[2].x + l3 * call_d_[3].x,
             l0 * call_d_[0].y + l1 * call_d_[1].y + l2 * call_d_[2].y + l3 * call_d_[3].y};
      }
      sample(ts, p, feed_per_tooth);
      next_angle_ += pitch_ / kPhases;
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
  if (calls_ == 0) push_call(t, angle, d);  // the cut's first call
}

void ChatterMonitor::push_call(double t, double angle, Vec2 d) noexcept {
  for (int k = 0; k < 3; ++k) {
    call_t_[static_cast<std::size_t>(k)] = call_t_[static_cast<std::size_t>(k) + 1];
    call_a_[static_cast<std::size_t>(k)] = call_a_[static_cast<std::size_t>(k) + 1];
    call_d_[static_cast<std::size_t>(k)] = call_d_[static_cast<std::size_t>(k) + 1];
  }
  call_t_[3] = t;
  call_a_[3] = angle;
  call_d_[3] = d;
  calls_ = std::min(calls_ + 1, 4);
}

void ChatterMonitor::sample(double t, Vec2 p, double feed_per_tooth) noexcept {
  // kPhases samples per period, each phase a sequence of its own (one sample per period): the
  // third difference of a phase's last four samples cancels what repeats every period, at every
  // phase; the block's RMS over all phases is the vibration's, not one phase's projection of it.
  const auto j = static_cast<std::size_t>(phase_);
  phase_ = (phase_ + 1) % kPhases;
  auto& h = hist_[j];
  for (std::size_t k = 0; k + 1 < h.size(); ++k) h[k] = h[k + 1];
  h[5] = p;
  if (have_ < (unit_ > 1 ? 6 : 4)) {
    if (phase_ == 0) ++have_;  // a whole period of samples
    last_sample_t_ = t;
    return;
  }
  double ex = 0.0, ey = 0.0;
  if (unit_ > 1) {
    for (std::size_t k = 0; k < 6; ++k) {
      ex += notch_[k] * h[5 - k].x;
      ey += notch_[k] * h[5 - k].y;
    }
  } else {
    // Third difference: p3 - 3 p2 + 3 p1 - p0.
    ex = h[5].x - 3.0 * h[4].x + 3.0 * h[3].x - h[2].x;
    ey = h[5].y - 3.0 * h[4].y + 3.0 * h[3].y - h[2].y;
  }
  sum_e2_ += ex * ex + ey * ey;
  sum_p2_ += p.x * p.x + p.y * p.y;
  sum_p_.x += p.x;
  sum_p_.y += p.y;
  sum_fz_ += feed_per_tooth;
  if (in_block_ == 0) block_start_t_ = last_sample_t_;
  last_sample_t_ = t;
  ++in_block_;
  // A block holds kBlock whole periods, fewer (at least kMinBlock) where the period is long: at
  // most kBlockTime, so that the fit's window stays within the time chatter must be told in.
  if (phase_ != 0) return;
  const int periods = in_block_ / kPhases;
  if (unit_ > 1) {
    // Whole revolutions (the block means hold the runout's sinusoid whole): kBlock periods or
    // more, one revolution where that takes kBlockTime.
    if (periods % unit_ != 0 || (periods < kBlock && t - block_start_t_ < kBlockTime)) return;
  } else if (periods < kBlock && !(periods >= kMinBlock && t - block_start_t_ >= kBlockTime)) {
    return;
  }
  const double nb = in_block_;
  const double level = std::sqrt(sum_e2_ / nb), rms = std::sqrt(sum_p2_ / nb);
  // The engagement changing (not linearly, as a depth ramp does): the second difference of the
  // block means against the deflection.
  const Vec2 mean{sum_p_.x / nb, sum_p_.y / nb};
  if (means_ >= 2) {
    const double cx = mean.x - 2.0 * mean1_.x + mean2_.x, cy = mean.y - 2.0 * mean1_.y + mean2_.y;
    if (std::hypot(cx, cy) > kEngagementChange * rms) settling_ = kBlocks;
  }
  // The feed per tooth changing (a feed or speed change, the adaptive feed acting) changes the
  // chip, and with it the static deflection: the same.
  const double fz = sum_fz_ / nb;
  if (means_ >= 1 && std::abs(fz - last_fz_) > kEngagementChange * std::max(fz, last_fz_)) settling_ = kBlocks;
  last_fz_ = fz;
  mean2_ = mean1_;
  mean1_ = mean;
  means_ = std::min(means_ + 1, 2);
  sum_fz_ = 0.0;
  sum_e2_ = sum_p2_ = 0.0;
  sum_p_ = {};
  in_block_ = 0;
  block(t, level, std::max(1e-9 * rms, kNoiseFloor * fz), feed_per_tooth);
  if (settling_ > 0) --settling_;
}

void ChatterMonitor::block(double t, double level, double floor, double feed_per_tooth) noexcept {
  level_ = level;
  const double l = std::log(level + floor + 1e-300);
  block_t_[static_cast<std::size_t>(head_)] = t;
  block_l_[static_cast<std::size_t>(head_)] = l;
  head_ = (head_ + 1) % kBlocks;
  blocks_ = std::min(blocks_ + 1, kBlocks);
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
  if (growing && growing_run_ == 0) growing_from_ = last_block_t_;
  growing_run_ = growing ? growing_run_ + 1 : 0;
  // Saturation while the engagement changes may be the change itself (a corner turns the static
  // deflection, a feed change steps it: the third difference of a step is the step): it counts
  // once it holds for kPersist blocks spanning kPersistTime (the step of an exit or a feed
  // change lasts some tooth periods: 15 and 30 ms over 30 % of the feed per tooth in c258 and
  // c268 of `validate control --cases 300`, 3 blocks there). A vibration that decays (a
  // transient: the first contact, a step in the commanded velocity) is not saturated chatter,
  // however large: saturation waits for a fit that does not show a clear decay.
  const bool over = level > kSaturated * feed_per_tooth;
  if (over && saturated_run_ == 0) saturated_from_ = last_block_t_;
  saturated_run_ = over ? saturated_run_ + 1 : 0;
  const bool decaying = blocks_ >= kMinBlocks && growth_ < -kConfidence * growth_se_;
  // ... nor one that falls from a peak over the last kPersist blocks (by a fifth or more: a step's
  // transient after a feed change), whatever the fit over the window says.
  const auto at = [this](int back) {
    return block_l_[static_cast<std::size_t>((head_ - 1 - back + 2 * kBlocks) % kBlocks)];
  };
  const bool falling = blocks_ >= kPersist && at(0) < at(kPersist - 1) - std::log(1.25);
  const bool saturated = over && blocks_ >= kMinBlocks && !decaying && !falling &&
                         (settling_ == 0 || (saturated_run_ >= kPersist && t - saturated_from_ >= kPersistTime));
  // While the engagement changes, growth is not told from the change: the flag does not rise by
  // growth, and clears only on a clear decay.
  if (settling_ == 0 || decaying || saturated) quiet_run_ = growing || saturated ? 0 : quiet_run_ + 1;
  if (!chatter_) {
    if ((growing_run_ >= kPersist && t - growing_from_ >= kPersistTime) || saturated) {
      chatter_ = true;
      flagged_at_ = t;
    }
  } else if (quiet_run_ >= kQuiet) {
    chatter_ = false;
  }
  last_block_t_ = t;
}

}  // namespace dexelmill
