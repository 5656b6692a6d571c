// Chatter detection from a simulated run (offline).
//
// Criterion: the deflection of the tool (x - u) is sampled once per period of the cut (a
// Poincare section). In a stable cut the vibration becomes periodic, so successive samples
// converge and their differences D_k decay or stay at the small residue of the discretisation;
// under regenerative chatter they grow exponentially (|multiplier|^k), or saturate once the tool
// leaves the cut. Over the last two thirds of the window, the log of the RMS of D in blocks is
// fitted by a line: the growth rate (1/s) with its standard error. In this order:
//   - D below 1e-3 of the deflection (its RMS over the window): stable;
//   - the teeth out of the cut for longer than the geometry of the cut says (by more than 2 % of
//     the time, or a fifth of the engaged time when that is smaller: low immersion): the tool
//     jumps out of the cut, which a stable cut never does: unstable;
//   - growth 3 standard errors above zero and more than 25 % over the fit: unstable (growing);
//     as far below: stable (decaying);
//   - steady, after growing within the window by more than 5 times (the median block RMS before
//     the last third against the last third): chatter that has saturated, unstable;
//   - steady at more than half the deflection (a stable cut's residue: 0.5 % at 0.4 % feed per
//     radial depth, 9 % at 5 %), or at more than 30 % of the feed per tooth: saturated chatter,
//     unstable. The latter
//     threshold is relative to the feed by design: a chatter vibration saturates when the teeth
//     start to leave the chip, at an amplitude set by the chip thickness; the discretisation's
//     residue stays near 5 % of it;
//   - steady and small (the growth's confidence interval within +-25 % over the fit): stable;
//   - otherwise undecided: the best guess by the sign of the growth, and `undecided` set (the
//     time-domain lobes run longer).
// The growth needs no threshold on amplitudes: in the linear regime the forced vibration, the
// discretisation's residue and any chatter all scale with the feed, their ratios do not.
// The chatter frequency is the largest peak of the deflection's spectrum (Hann window, last half
// of the window) away from the tooth-passing harmonics; the out-of-cut fraction is the share of
// samples in the window in which no tooth cuts.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "dexelmill/analysis/run.hpp"

namespace dexelmill::analysis {

struct ChatterResult {
  bool decided = false;       // false: window too short (fewer than 9 tooth periods)
  bool stable = true;
  double chatter_frequency_rad_s = 0.0;  // strongest non-synchronous frequency (0: none found)
  double out_of_cut_fraction = 0.0;
  double growth_ratio = 0.0;  // r3 / r2
  double nonsync_rms_m = 0.0; // r3
  // The fitted growth of the once-per-period differences: per period of the cut, per second, and
  // the standard error (1/s).
  double growth_per_period = 0.0;
  double growth_per_s = 0.0;
  double growth_se_per_s = 0.0;
  // Growth neither clearly positive nor clearly negative within the window: `stable` is the best
  // guess; a longer run decides (the time-domain lobes lengthen it).
  bool undecided = false;
  std::string reason;
};

// Samples [begin, end) of a run; deflection in x and y is x - u.
// nominal_out_of_cut: the share of time in which no tooth is engaged by geometry alone (see
// nominal_out_of_cut_fraction), or < 0 when not known.
ChatterResult detect_chatter(const std::vector<Sample>& samples, std::size_t begin, std::size_t end,
                             double tooth_period_s, double feed_per_tooth_m, double nominal_out_of_cut = -1.0);

// The share of a revolution in which no tooth (at `tooth_angles`, rad) lies inside the engagement
// [entry, exit] (rad, the angle from +x as in lobes.hpp): the out-of-cut fraction of a stable cut.
double nominal_out_of_cut_fraction(const double* tooth_angles, int teeth, double entry, double exit);

// The strongest spectral peak of a uniformly sampled signal away from multiples of
// `harmonic_rad_s` (rad/s); 0 when there is no such peak.
double dominant_frequency(const std::vector<double>& signal, double dt, double harmonic_rad_s);

// Least-squares line through (x, y): the means, the slope and its standard error (from the
// residuals; 0 with fewer than three points). The slope is 0 when the x do not vary.
struct LineFit {
  double mean_x = 0.0, mean_y = 0.0, slope = 0.0, slope_se = 0.0;
};
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y);

// Depth (m) at which the non-synchronous vibration of a pass whose depth changes (a ramp) stops
// decaying: the vertex of a parabola fitted to the log envelope of the once-per-period second
// differences against the depth (Sample::depth) over its growth branch; 0 without growth. See
// the definition for the steps.
double onset_depth(const std::vector<Sample>& samples, std::size_t begin, std::size_t end, double period);

}  // namespace dexelmill::analysis
