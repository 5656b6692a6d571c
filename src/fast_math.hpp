// Fast, accurate-enough elementary functions of the cutting step (internal to the core).
#pragma once

#include <algorithm>
#include <cmath>

#include "dexelmill/tool.hpp"

namespace dexelmill {
namespace {
// asin of the angle between the start of an arc piece and a crossing. It only places the tool
// centre along the step (T(s)), so 2e-7 rad is ample: the position error is at most
// 2e-7 |dT| / dphi, below 1e-10 m for any feed and speed in range. Taylor series to x^15 for
// |x| <= 0.5 (first neglected term 6435 x^17 / 557056 < 1e-7), asin x = pi/2 - 2 asin
// sqrt((1 - x) / 2) beyond.
inline double asin_series(double x) noexcept {
  const double x2 = x * x;
  return x * (1.0 + x2 * (1.0 / 6.0 + x2 * (3.0 / 40.0 + x2 * (5.0 / 112.0 + x2 * (35.0 / 1152.0 +
         x2 * (63.0 / 2816.0 + x2 * (231.0 / 13312.0 + x2 * (143.0 / 10240.0))))))));
}
// For steps that turn the spindle by at most kShortAsinAngle, |x| <= sin(dphi) <= 0.25 and the
// series to x^7 suffices: the first neglected term is 35 x^9 / 1152 < 1.2e-7, inside the same
// 2e-7 rad budget.
constexpr double kShortAsinAngle = 0.25;
inline double asin_short(double x) noexcept {
  const double x2 = x * x;
  return x * (1.0 + x2 * (1.0 / 6.0 + x2 * (3.0 / 40.0 + x2 * (5.0 / 112.0))));
}
inline double asin_fast(double x) noexcept {
  const double a = std::abs(x);
  if (a <= 0.5) return asin_series(x);
  const double r = 0.5 * kPi - 2.0 * asin_series(std::sqrt(0.5 * (1.0 - a)));
  return x < 0.0 ? -r : r;
}
// The arcsine a step needs: the short series where the step allows it.
inline double step_asin(double x, bool short_series) noexcept {
  return short_series ? asin_short(x) : asin_fast(x);
}
// min(max(v, lo), hi): compiles to two branch-free instructions (std::clamp takes references and
// is often compiled to branches, which the data here would mispredict).
inline double clamp_to(double v, double lo, double hi) noexcept { return std::min(std::max(v, lo), hi); }
// Below this spindle rotation per step (rad) the arc and its chord coincide to 1e-18 R.
constexpr double kMinArcAngle = 1.0e-9;
}  // namespace
}  // namespace dexelmill
