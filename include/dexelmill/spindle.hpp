// The spindle's angle, step by step: the angle in [0, 2 pi), the angle turned since reset (not
// wrapped), and the cosine and sine of the angle, which every edge direction of a step is made of.
#pragma once

#include <cmath>

namespace dexelmill {

class Spindle {
 public:
  // Angle zero, nothing turned.
  void reset() noexcept { *this = Spindle{}; }

  // Turns by dphi >= 0 (rad). The cosine and sine are the previous pair turned by dphi while the
  // speed holds (the pair for dphi is made once the same dphi has come twice in a row), and taken
  // afresh from cos/sin once per revolution (when the angle wraps) and whenever dphi changes, so
  // rounding cannot accumulate beyond one revolution (~1e-13 at 3000 steps per revolution,
  // against 1e-16 a step). Inline: it runs in every step.
  void turn(double dphi) noexcept {
    constexpr double kTwoPi = 6.28318530717958647692;
    const double a = angle_ + dphi;
    total_ += dphi;
    const bool wraps = a >= kTwoPi;
    if (dphi == turn_ && !wraps) {
      const double c = cos_ * turn_cos_ - sin_ * turn_sin_;
      sin_ = sin_ * turn_cos_ + cos_ * turn_sin_;
      cos_ = c;
    } else {
      cos_ = std::cos(a);
      sin_ = std::sin(a);
      if (dphi != turn_ && dphi == last_) {
        turn_ = dphi;
        turn_cos_ = std::cos(dphi);
        turn_sin_ = std::sin(dphi);
      }
    }
    last_ = dphi;
    angle_ = wraps ? a - kTwoPi * std::floor(a / kTwoPi) : a;
  }

  double angle() const noexcept { return angle_; }  // rad, [0, 2 pi)
  double total() const noexcept { return total_; }  // rad, turned since reset
  double cos() const noexcept { return cos_; }
  double sin() const noexcept { return sin_; }

 private:
  double angle_ = 0.0;
  double total_ = 0.0;
  double cos_ = 1.0, sin_ = 0.0;                     // of angle_
  double turn_ = -1.0, turn_cos_ = 1.0, turn_sin_ = 0.0;  // a turn and its pair (-1: none yet)
  double last_ = -1.0;                               // the previous turn
};

}  // namespace dexelmill
