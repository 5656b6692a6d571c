// The lobe solvers' shared search (private to src/analysis): the structure's oscillators, the
// checks every solver makes, the bisection of the critical depth and the sweep over the speeds.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numbers>
#include <vector>

#include "dexelmill/analysis/parallel.hpp"
#include "dexelmill/analysis/stability.hpp"

namespace dexelmill::analysis::search {

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();
using cd = std::complex<double>;

struct Oscillator {
  int direction;
  double omega, zeta, stiffness;
};

inline std::vector<Oscillator> oscillators(const StructureParams& s) {
  std::vector<Oscillator> out;
  if (s.kind == StructureKind::sdof_x) out.push_back({0, s.omega0, s.damping, s.stiffness});
  if (s.kind == StructureKind::modal) {
    for (int i = 0; i < s.mode_count; ++i) {
      const Mode& m = s.modes[i];
      out.push_back({m.direction, 2.0 * kPi * m.frequency_hz, m.damping, m.stiffness});
    }
  }
  return out;
}

inline void require_flexible(const Model& model) {
  if (model.structure.kind == StructureKind::rigid) {
    throw ConfigError("stability lobes need a flexible structure: set structure.model = \"sdof-x\" or \"modal\"");
  }
}

// zoa and sdm linearise the chip-force relation; Kienzle's law is not linear in the chip.
inline void require_linear_law(const Model& model, const char* method) {
  if (!model.cutting.linear()) {
    throw ConfigError(fmt::format(
        "cutting.mt = {:g}, cutting.mr = {:g}: Kienzle's law is not linear in the chip thickness; {} "
        "linearises it (the critical depth would depend on the feed); use --method time-domain",
        model.cutting.mt, model.cutting.mr, method));
  }
}

inline void require_speeds(const std::vector<double>& rpms) {
  if (rpms.size() > kMaxLobeSpeeds) {
    throw ConfigError(fmt::format("{} spindle speeds: allowed at most {}", rpms.size(), kMaxLobeSpeeds));
  }
  for (double rpm : rpms) {
    if (!(rpm >= kMinLobeRpm && rpm <= kMaxLobeRpm)) {
      throw ConfigError(fmt::format("spindle speed {} rpm is out of range: allowed [{:g}, {:g}] rev/min",
                                    rpm, kMinLobeRpm, kMaxLobeRpm));
    }
  }
}

// Largest depth a lobe search looks at (m); above it the speed counts as free of chatter (+inf).
constexpr double kMaxSearchDepth = 1.0;

// Bisects [lo, hi] (stable at lo, unstable at hi) to rel_tol of hi; f: the frequency at the
// newest unstable depth.
template <class Unstable>
void bisect_between(double& lo, double& hi, double rel_tol, Unstable&& unstable, double& f) {
  while ((hi - lo) > rel_tol * hi) {
    const double mid = 0.5 * (lo + hi);
    double fm = 0.0;
    if (unstable(mid, &fm)) {
      hi = mid;
      f = fm;
    } else {
      lo = mid;
    }
  }
}

template <class Unstable>
LobePoint bisect_depth(double rpm, double start, double rel_tol, Unstable&& unstable,
                       double* frequency_at_hi) {
  // Scan up from `start` by 15 % until unstable, then bisect.
  double lo = 0.0, hi = std::min(start, 0.5 * kMaxSearchDepth);
  while (!unstable(hi, frequency_at_hi)) {
    lo = hi;
    hi *= 1.15;
    if (hi > kMaxSearchDepth) return {rpm, kInf, 0.0};
  }
  if (lo == 0.0) {  // the start was already unstable: scan down
    lo = hi;
    while (lo > start * 1e-3) {
      lo /= 1.15;
      if (!unstable(lo, nullptr)) break;
      hi = lo;
    }
  }
  double f = *frequency_at_hi;
  bisect_between(lo, hi, rel_tol, unstable, f);
  *frequency_at_hi = f;
  return {rpm, 0.5 * (lo + hi), f};
}

// The critical depth near `guess` (a neighbouring speed's): scan from it by 5 % steps to the
// change of stability, then bisect. Checked below at half and three quarters of the result (an
// unstable band below, a flip lobe's island at low immersion): where one of them is unstable the
// full scan from `start` decides, as bisect_depth does.
template <class Unstable>
LobePoint bisect_near(double rpm, double guess, double start, double rel_tol, Unstable&& unstable) {
  double f = 0.0;
  if (!(guess > 0.0) || !std::isfinite(guess)) return bisect_depth(rpm, start, rel_tol, unstable, &f);
  double lo = 0.0, hi = 0.0;
  double d = std::min(guess, kMaxSearchDepth);
  if (unstable(d, &f)) {
    hi = d;
    while (true) {
      d /= 1.05;
      if (d < 0.5 * start) return bisect_depth(rpm, start, rel_tol, unstable, &f);
      if (!unstable(d, nullptr)) break;
      hi = d;
    }
    lo = d;
    unstable(hi, &f);
  } else {
    lo = d;
    while (true) {
      d *= 1.05;
      if (d > kMaxSearchDepth) return {rpm, kInf, 0.0};
      if (unstable(d, &f)) break;
      lo = d;
    }
    hi = d;
  }
  bisect_between(lo, hi, rel_tol, unstable, f);
  const double a = 0.5 * (lo + hi);
  if (unstable(0.75 * a, nullptr) || unstable(0.5 * a, nullptr)) return bisect_depth(rpm, start, rel_tol, unstable, &f);
  return {rpm, a, f};
}

// The critical depth near `guess` from the multiplier itself (the stability table's search, where
// a speed's neighbour is often far off: dense lobes at low speed): g(a) = log |mu(a)| is negative
// where stable, positive where unstable and smooth between the lobes' kinks, so the secant through
// the last two depths (in log a) predicts the change of stability: steps from the guess, at least
// doubling in log a, until the sign changes; then within the bracket the secant's estimate and a
// step of half the tolerance beyond it towards the change (where the estimate is good, the two
// close the bracket), bisection where two steps did not halve it. The same result as bisect_near
// to the tolerance ([lo, hi] within rel_tol of hi, the midpoint), its guards below at a half and
// three quarters, its fallback to the full scan. mu_of(a): the multiplier of largest modulus;
// freq_of(mu): its chatter frequency (rad/s).
// slope (optional): on entry, where positive, dg / d(log a) at a nearby speed's change of stability
// (the last search's): with g at the guess it predicts the change, and the two depths 0.45 of the
// tolerance either side of that prediction close the bracket at once where it is good (the step
// from the guess otherwise: no evaluation more than without the hint but those two). On return
// this search's own slope (its last bracket's secant), 0 where it has none.
template <class Multiplier, class Frequency>
LobePoint secant_near(double rpm, double guess, double start, double rel_tol, Multiplier&& mu_of, Frequency&& freq_of,
                      double* slope = nullptr) {
  const auto unstable = [&](double a, double* f) {
    const std::complex<double> mu = mu_of(a);
    if (f != nullptr) *f = freq_of(mu);
    return std::abs(mu) > 1.0;
  };
  const double hint = slope != nullptr && *slope > 0.0 && std::isfinite(*slope) ? *slope : 0.0;
  if (slope != nullptr) *slope = 0.0;
  double f = 0.0;
  if (!(guess > 0.0) || !std::isfinite(guess)) return bisect_depth(rpm, start, rel_tol, unstable, &f);
  struct Point {
    double a = 0.0, g = 0.0;
    std::complex<double> mu;
  };
  const auto at = [&](double a) {
    Point p{a, 0.0, mu_of(a)};
    p.g = std::log(std::abs(p.mu));
    return p;
  };
  Point p = at(std::min(guess, kMaxSearchDepth));
  bool bracketed = false;
  Point lo, hi;
  if (hint > 0.0) {
    // The prediction, at most a factor 1.5 from the guess.
    const double r = p.a * std::exp(std::clamp(-p.g / hint, -std::log(1.5), std::log(1.5)));
    const double r1 = r * (1.0 - 0.45 * rel_tol), r2 = r * (1.0 + 0.45 * rel_tol);
    if (r2 <= kMaxSearchDepth && r1 >= 0.5 * start) {
      std::array<Point, 3> s3 = {p, at(r1), at(r2)};
      std::sort(s3.begin(), s3.end(), [](const Point& u, const Point& v) { return u.a < v.a; });
      if (s3[0].g > 0.0) {
        p = s3[0];  // unstable below the prediction: the step down from the lowest
      } else {
        p = s3[2];  // stable throughout: the step up from the highest
        for (std::size_t k = 0; k + 1 < s3.size(); ++k) {
          if (s3[k + 1].g > 0.0) {  // the lowest change from stable to unstable
            lo = s3[k];
            hi = s3[k + 1];
            bracketed = true;
            break;
          }
        }
      }
    }
  }
  if (!bracketed) {
    Point p0 = p;
    const double dir = p0.g > 0.0 ? -1.0 : 1.0;  // down from an unstable guess, up from a stable one
    double step = dir * std::log(1.05);
    Point p1 = at(p0.a * std::exp(step));
    while ((p0.g > 0.0) == (p1.g > 0.0)) {
      // Towards the secant's zero beyond p1 (a fifth past it, to bracket it), at least the last
      // step again and at most four times it; twice the step where g moved away from zero.
      double next = 2.0 * step;
      if (std::abs(p1.g) < std::abs(p0.g)) {
        const double to_zero = std::abs(p1.g * step / (p1.g - p0.g));
        next = dir * std::clamp(1.2 * to_zero, std::abs(step), 4.0 * std::abs(step));
      }
      p0 = p1;
      step = next;
      double a1 = p0.a * std::exp(step);
      if (a1 > kMaxSearchDepth) {
        if (dir > 0.0) return {rpm, kInf, 0.0};
        a1 = kMaxSearchDepth;
      }
      if (a1 < 0.5 * start) return bisect_depth(rpm, start, rel_tol, unstable, &f);
      p1 = at(a1);
    }
    lo = p0.g > 0.0 ? p1 : p0;
    hi = p0.g > 0.0 ? p0 : p1;
  }
  bool nudge = false, last_unstable = false;
  double last = 0.0;
  int slow = 0;
  while ((hi.a - lo.a) > rel_tol * hi.a) {
    const double width = hi.a - lo.a;
    double x = 0.0;
    if (slow >= 2) {
      x = 0.5 * (lo.a + hi.a);
      nudge = false;
      slow = 0;
    } else if (nudge) {
      x = last * (last_unstable ? 1.0 - 0.5 * rel_tol : 1.0 + 0.5 * rel_tol);
      nudge = false;
    } else {
      x = std::exp(std::log(lo.a) - lo.g * (std::log(hi.a) - std::log(lo.a)) / (hi.g - lo.g));
      nudge = true;
    }
    x = std::clamp(x, lo.a + 0.02 * width, hi.a - 0.02 * width);
    const Point q = at(x);
    last = x;
    last_unstable = q.g > 0.0;
    (q.g > 0.0 ? hi : lo) = q;
    slow = hi.a - lo.a > 0.5 * width ? slow + 1 : 0;
  }
  const double a = 0.5 * (lo.a + hi.a);
  if (unstable(0.75 * a, nullptr) || unstable(0.5 * a, nullptr)) return bisect_depth(rpm, start, rel_tol, unstable, &f);
  if (slope != nullptr) {
    const double s = (hi.g - lo.g) / (std::log(hi.a) - std::log(lo.a));
    *slope = s > 0.0 && std::isfinite(s) ? s : 0.0;
  }
  return {rpm, a, freq_of(hi.mu)};
}

template <class PerSpeed>
std::vector<LobePoint> sweep(const LobeOptions& opt, PerSpeed&& per_speed) {
  std::vector<LobePoint> out(opt.rpms.size());
  parallel_for(opt.rpms.size(), opt.jobs, [&](std::size_t i) {
    if (opt.cancel != nullptr && opt.cancel->load(std::memory_order_relaxed)) throw LobesCancelled();
    out[i] = per_speed(i);
  }, opt.progress);
  return out;
}


}  // namespace dexelmill::analysis::search
