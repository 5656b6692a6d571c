// Chatter detection from a simulated run (offline).
//
// Criterion: the deflection of the tool (x - u) is sampled once per tooth period (a Poincare
// section). In a stable cut the vibration becomes periodic with the tooth period, so successive
// once-per-period samples converge and their differences D_k decay; under regenerative chatter
// they grow, or saturate at a large amplitude once the tool leaves the cut. The settled window is
// split in thirds; with r2 and r3 the RMS of D_k in the second and last third:
//   - r3 below the floor (1e-3 of the feed per tooth; small steady non-synchronous vibration
//     from the discretisation stays below it, entry transients start far above it): stable;
//   - r3 / r2 > 1.05: growing, unstable; r3 / r2 < 0.95: decaying, stable;
//   - otherwise (flat): unstable if r3 exceeds 5 % of the feed per tooth (saturated chatter),
//     else stable (a small forced non-synchronous vibration).
// Before the growth ratio is read: when the teeth are out of the cut clearly more often than the
// geometry of the cut says (2 % of the time more; `nominal_out_of_cut`, when known), the tool is
// jumping out of the cut, which a stable cut never does: unstable. A saturated chatter whose
// amplitude beats could otherwise look "decaying" between two thirds of the window.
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
  std::string reason;
};

// Samples [begin, end) of a run; deflection in x and y is x - u.
// nominal_out_of_cut: the share of time in which no tooth is engaged by geometry alone (see
// nominal_out_of_cut_fraction), or < 0 when not known.
ChatterResult detect_chatter(const std::vector<Sample>& samples, std::size_t begin, std::size_t end,
                             double tooth_period_s, double feed_per_tooth_m,
                             double nominal_out_of_cut = -1.0);

// The share of a revolution in which no tooth (at `tooth_angles`, rad) lies inside the engagement
// [entry, exit] (rad, the angle from +x as in lobes.hpp): the out-of-cut fraction of a stable cut.
double nominal_out_of_cut_fraction(const double* tooth_angles, int teeth, double entry, double exit);

// The strongest spectral peak of a uniformly sampled signal away from multiples of
// `harmonic_rad_s` (rad/s); 0 when there is no such peak.
double dominant_frequency(const std::vector<double>& signal, double dt, double harmonic_rad_s);

}  // namespace dexelmill::analysis
