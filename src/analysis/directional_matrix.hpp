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

}  // namespace dexelmill::analysis::directional
