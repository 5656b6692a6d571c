// The directional matrix of the stability solvers: the cutting force's dependence on the tool's
// displacement, integrated over the angles a tooth spends in the cut. Internal to the stability
// library (src/analysis/stability.cpp, src/analysis/sdm_split.cpp).
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "dexelmill/analysis/stability.hpp"

namespace dexelmill::analysis::directional {

// Integrals of cos^2, sin^2 and sin cos over [a, b].
struct TrigIntegrals {
  double c2 = 0.0, s2 = 0.0, sc = 0.0;
};
inline TrigIntegrals integrate(double a, double b) {
  TrigIntegrals t;
  if (b <= a) return t;
  t.c2 = 0.5 * (b - a) + 0.25 * (std::sin(2.0 * b) - std::sin(2.0 * a));
  t.s2 = 0.5 * (b - a) - 0.25 * (std::sin(2.0 * b) - std::sin(2.0 * a));
  t.sc = 0.5 * (std::sin(b) * std::sin(b) - std::sin(a) * std::sin(a));
  return t;
}

// The directional matrix integrated over an angle range: H = int g(phi) [..] dphi.
inline Eigen::Matrix2d matrix(const ForceLaw& law, const TrigIntegrals& t) {
  Eigen::Matrix2d h;
  h << -law.kr * t.c2 + law.kt * t.sc, -law.kr * t.sc + law.kt * t.s2,
      -law.kr * t.sc - law.kt * t.c2, -law.kr * t.s2 - law.kt * t.sc;
  return h;
}

// A directional matrix of the feed's frame (force and displacement along and across the feed) in
// x and y: R H R^T with R the turn by the feed angle.
inline Eigen::Matrix2d to_xy(const Eigen::Matrix2d& h, double feed_angle) {
  if (feed_angle == 0.0) return h;
  Eigen::Matrix2d rot;
  rot << std::cos(feed_angle), -std::sin(feed_angle), std::sin(feed_angle), std::cos(feed_angle);
  return rot * h * rot.transpose();
}

// Integral of g over [p0, p1] (a span shorter than 2 pi) against the engagement [entry, exit].
inline TrigIntegrals engaged(double p0, double p1, Engagement e) {
  const double shift = 2.0 * kPi * std::floor((p0 + kPi) / (2.0 * kPi));
  p0 -= shift;
  p1 -= shift;  // p0 in [-pi, pi)
  TrigIntegrals total;
  auto add = [&](double a, double b) {
    const TrigIntegrals t = integrate(std::max(a, e.entry), std::min(b, e.exit));
    total.c2 += t.c2;
    total.s2 += t.s2;
    total.sc += t.sc;
  };
  add(p0, std::min(p1, kPi));
  if (p1 > kPi) add(p0 - 2.0 * kPi, p1 - 2.0 * kPi);
  return total;
}

// The mean of engaged(p0 - s, p1 - s, e) over the lags s in [0, lag] (a helical tooth's axial
// slices, continuously): (Phi(p1) - Phi(p1 - lag) - Phi(p0) + Phi(p0 - lag)) / lag with Phi the
// second antiderivative of the engaged integrand, periodic but for the turns' growth. For lags
// below 1e-6 rad the slice in the middle (the error is of the lag's square).
namespace detail {
// Phi(x) = int_{-pi}^{x} F, F(y) = int_{-pi}^{y} f, for the three integrands f (cos^2, sin^2,
// sin cos on [entry, exit], zero elsewhere in [-pi, pi), periodic; F grows by its turn's integral
// each turn), at one x.
inline TrigIntegrals second_antiderivative(double x, Engagement e) {
  const double turns = std::floor((x + kPi) / (2.0 * kPi));
  const double x0 = x - 2.0 * kPi * turns;  // in [-pi, pi)
  const double a = std::max(e.entry, -kPi), b = std::min(e.exit, kPi);
  const TrigIntegrals full = integrate(a, b);  // F over one turn
  // int_a^y of the integrands (y in [a, b]) integrated again from a to y.
  const auto twice = [a](double y) {
    const double d = y - a, s2a = std::sin(2.0 * a), c2 = (std::cos(2.0 * a) - std::cos(2.0 * y)) / 8.0;
    TrigIntegrals t;
    t.c2 = d * d / 4.0 + c2 - d * s2a / 4.0;
    t.s2 = d * d / 4.0 - c2 + d * s2a / 4.0;
    t.sc = d / 4.0 - (std::sin(2.0 * y) - s2a) / 8.0 - d * std::sin(a) * std::sin(a) / 2.0;
    return t;
  };
  TrigIntegrals Phi0;
  if (b > a && x0 > a) {
    Phi0 = twice(std::min(x0, b));
    if (x0 > b) {
      Phi0.c2 += full.c2 * (x0 - b);
      Phi0.s2 += full.s2 * (x0 - b);
      Phi0.sc += full.sc * (x0 - b);
    }
  }
  const TrigIntegrals turn_phi = b > a ? [&] {
    TrigIntegrals t = twice(b);
    t.c2 += full.c2 * (kPi - b);
    t.s2 += full.s2 * (kPi - b);
    t.sc += full.sc * (kPi - b);
    return t;
  }() : TrigIntegrals{};
  // Phi(x) = turns Phi_turn + F_turn (pi turns (turns - 1) + turns (x0 + pi)) + Phi0(x0).
  const double grow = kPi * turns * (turns - 1.0) + turns * (x0 + kPi);
  TrigIntegrals phi;
  phi.c2 = turns * turn_phi.c2 + full.c2 * grow + Phi0.c2;
  phi.s2 = turns * turn_phi.s2 + full.s2 * grow + Phi0.s2;
  phi.sc = turns * turn_phi.sc + full.sc * grow + Phi0.sc;
  return phi;
}
}  // namespace detail

inline TrigIntegrals engaged_lagged(double p0, double p1, double lag, Engagement e) {
  if (!(lag > 1e-6)) return engaged(p0 - 0.5 * lag, p1 - 0.5 * lag, e);
  const TrigIntegrals P[4] = {detail::second_antiderivative(p1, e), detail::second_antiderivative(p1 - lag, e),
                              detail::second_antiderivative(p0, e), detail::second_antiderivative(p0 - lag, e)};
  TrigIntegrals t;
  t.c2 = (P[0].c2 - P[1].c2 - P[2].c2 + P[3].c2) / lag;
  t.s2 = (P[0].s2 - P[1].s2 - P[2].s2 + P[3].s2) / lag;
  t.sc = (P[0].sc - P[1].sc - P[2].sc + P[3].sc) / lag;
  return t;
}

}  // namespace dexelmill::analysis::directional
