// The lobe solvers' shared search (private to src/analysis): the structure's oscillators, the
// checks every solver makes, the bisection of the critical depth and the sweep over the speeds.
#pragma once

#include <algorithm>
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
