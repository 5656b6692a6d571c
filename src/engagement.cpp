#include "dexelmill/engagement.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace dexelmill {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kMaxTurnPerCycle = 0.5 * std::numbers::pi;    // rad: beyond it a cycle's sample says little
constexpr double kMaxFeedTurn = 30.0 * std::numbers::pi / 180.0;  // rad in a revolution: a corner
}  // namespace

bool same_engagement(const Engagement& a, const Engagement& b) noexcept {
  return std::abs(a.entry - b.entry) <= kEngagementTolerance && std::abs(a.exit - b.exit) <= kEngagementTolerance &&
         std::abs(std::remainder(a.feed_angle - b.feed_angle, kTwoPi)) <= kFeedAngleTolerance;
}

void EngagementMeter::observe(const Output& out, double mirror_y, const Tool& tool, double depth) noexcept {
  const double ux = out.u_x, uy = mirror_y * out.u_y;
  if (!placed_) {
    placed_ = true;
    u_x_ = ux;
    u_y_ = uy;
    angle_ = out.spindle_angle;
    return;
  }
  const double dx = ux - u_x_, dy = uy - u_y_;
  u_x_ = ux;
  u_y_ = uy;
  double turn = std::fmod(out.spindle_angle - angle_, kTwoPi);
  if (turn < 0.0) turn += kTwoPi;
  angle_ = out.spindle_angle;
  if (turn > kMaxTurnPerCycle) now_.spoiled = true;
  if (dx == 0.0 && dy == 0.0) {
    now_.spoiled = true;  // no feed: no engagement to speak of
  } else {
    const double feed = std::atan2(dy, dx);
    if (!fed_) {
      fed_ = true;
      feed_first_ = feed;
    } else if (std::abs(std::remainder(feed - feed_first_, kTwoPi)) > kMaxFeedTurn) {
      now_.spoiled = true;
    }
    feed_last_ = feed;
    for (int j = 0; j < tool.teeth; ++j) {
      if (!(out.chip[static_cast<std::size_t>(j)] > 0.0)) continue;
      const double phi = std::remainder(out.spindle_angle + tool.angle[static_cast<std::size_t>(j)] - feed, kTwoPi);
      now_.lo = now_.any ? std::min(now_.lo, phi) : phi;
      now_.hi = now_.any ? std::max(now_.hi, phi) : phi;
      now_.any = true;
    }
  }
  now_.lag = std::max(now_.lag, depth * tool.tan_helix_over_radius);
  turned_ += turn;
  if (turned_ < kTwoPi) return;
  // A whole revolution: into the window, and the window's extremes published.
  turned_ -= kTwoPi;
  for (int k = kRevolutions - 1; k > 0; --k) past_[k] = past_[k - 1];
  past_[0] = now_;
  seen_ = std::min(seen_ + 1, kRevolutions);
  now_ = Revolution{};
  const double feed = feed_last_;
  fed_ = false;
  MeasuredEngagement m;
  m.valid = seen_ == kRevolutions;
  double lo = 0.0, hi = 0.0, lag = 0.0;
  for (int k = 0; k < seen_ && m.valid; ++k) {
    const Revolution& r = past_[k];
    if (!r.any || r.spoiled) {
      m.valid = false;
      break;
    }
    lo = k == 0 ? r.lo : std::min(lo, r.lo);
    hi = k == 0 ? r.hi : std::max(hi, r.hi);
    lag = std::max(lag, r.lag);
  }
  // The slices lag behind the tip: a tooth is in the cut while its tip is up to the lag past the exit.
  if (m.valid) m.valid = hi - lag > lo;
  constexpr double kSide = 0.5 * std::numbers::pi + kBackHalfTolerance;
  if (m.valid && (lo < -kSide || hi - lag > kSide)) {
    m.valid = false;
    m.back_half = true;
  }
  m.e = {lo, m.valid ? hi - lag : hi, feed};
  last_ = m;
}

}  // namespace dexelmill
