// The frequency-domain stability solvers on a StabilityProblem (a model and one straight cut):
//  - zoa: the zeroth-order solution of Altintas & Budak (1995): the directional matrix averaged
//    over the tooth period, the eigenvalue problem det(I - a (1 - e^{-i w tau}) A0 G(iw)) = 0;
//  - sdm: the semi-discretization method of Insperger & Stepan (2002, 2004) for the time-periodic
//    delay equation, which stays correct at low radial immersion;
// and the chatter control's stability table (sdm). A library of its own (dexelmill_stability): it
// needs the core only, so the CNC adapters link it without the scenario files' analysis. The
// time-domain lobes (the dexel model itself) are in lobes.hpp.
//
// Conventions (those of the simulator): tooth angle phi from +x, counter-clockwise; a tooth cuts
// for entry <= phi <= exit; the chip is h = (f + dr) . (cos phi, sin phi) with dr the tool-centre
// displacement against the previous tooth's pass.
#pragma once

#include <array>
#include <atomic>
#include <complex>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dexelmill/control.hpp"
#include "dexelmill/engagement.hpp"
#include "dexelmill/io.hpp"
#include "dexelmill/stability_problem.hpp"

namespace dexelmill::analysis {

using Engagement = dexelmill::Engagement;  // dexelmill/engagement.hpp

// Entry and exit angles of the problem's straight cut, in any direction, measured from the feed
// direction: the band of material the tool meets across its path, half-way along the path's chord
// through the workpiece (for the paper's +x cut: the workpiece's y extent against the path's y).
// Throws ConfigError for a cut that does not move, a path that misses the workpiece, or one that meets more
// than one band of material across the tool there (no constant engagement).
Engagement engagement_of(const StabilityProblem& problem);

// Frequency response G(iw) (m/N) of a structure in x and y (no cross terms).
struct Frf {
  std::complex<double> xx, yy;
};
Frf frf(const StructureParams& structure, double omega);

// The tooth-period average A0 of the directional matrix (N/m^2 times N/(2 pi)), row = force
// component, column = displacement component, in x and y (turned from the feed's frame by
// e.feed_angle).
std::array<std::array<double, 2>, 2> mean_directional_matrix(const ForceLaw& law, int teeth,
                                                             Engagement e);

// What a lobe computation accepts: spindle speeds (rev/min) and how many of them.
inline constexpr double kMinLobeRpm = 10.0;
inline constexpr double kMaxLobeRpm = 1.0e5;
inline constexpr std::size_t kMaxLobeSpeeds = 10000;
// Semi-discretization intervals per tooth period: at 800 one speed takes about 10 s (the state has
// 800 M + 2 M rows for M modes), beyond it minutes.
inline constexpr int kMaxSdmIntervals = 800;

struct LobePoint {
  double rpm = 0.0;
  double critical_depth_m = 0.0;      // +inf where no chatter exists in the search range
  double chatter_frequency_rad_s = 0.0;
};

struct LobeOptions {
  std::vector<double> rpms;
  unsigned jobs = 1;
  int sdm_intervals = 0;              // 0: automatic (converged default)
  double relative_tolerance = 0.004;  // of the critical depth, for sdm and time-domain bisection
  std::function<void(double)> progress;
  // sdm: this engagement instead of the workpiece's geometry (e.g. cut_engagement's).
  std::optional<Engagement> engagement;
  // Set from another thread to stop the sweep (LobesCancelled is thrown); may be null.
  const std::atomic<bool>* cancel = nullptr;
};
// What a cancelled sweep throws.
struct LobesCancelled : std::runtime_error {
  LobesCancelled() : std::runtime_error("the lobe computation was cancelled") {}
};

std::vector<LobePoint> lobes_zoa(const StabilityProblem& problem, const std::vector<double>& rpms);
std::vector<LobePoint> lobes_sdm(const StabilityProblem& problem, const LobeOptions& options);

// The chatter control's stability table (sdm over control's [rpm_min, rpm_max] at control.speeds
// equally spaced speeds; critical depths beyond the search range stand as kMaxInputDepth). Empty,
// with the reason in *note, when the range is not given, the structure is rigid or the force law
// is not linear; otherwise *note says the deepest stable cut of the range.
// cancel: as LobeOptions::cancel.
// engagement: the lobes of this engagement (one the chatter control measured in the cut,
// EngagementMeter) instead of the problem's straight cut; the table records which it is for.
StabilityTable stability_table(const StabilityProblem& problem, const ControlParams& control,
                               std::string* note = nullptr, unsigned jobs = 1,
                               const std::atomic<bool>* cancel = nullptr, const Engagement* engagement = nullptr);

// The table is computed at a subset of its speeds and interpolated between them where that holds:
// the speeds of table_coarse_indices first (kTableSpeedsPerLobe per lobe at the highest mode's
// lobe spacing, rpm^2 p / (60 f) with p principal periods per revolution, and no fewer than the
// grid where the lobes are narrower), then the middle of each gap between two, until the middle
// lies on the line through the gap's ends within kTableInterpolation of its depth (the halves are
// then interpolated). The search's own tolerance is 0.5 % (a bracket's midpoint: 0.25 %); the
// control's margin is 20 %.
inline constexpr double kTableSpeedsPerLobe = 8.0;
inline constexpr double kTableInterpolation = 0.015;
std::vector<std::size_t> table_coarse_indices(const StabilityProblem& problem, const ControlParams& control);

// Zeroth-order absolute minimum of the critical depth over all spindle speeds: 1 / (2 max Re L);
// for the problem's straight cut, or the engagement given.
double zoa_minimum_depth(const StabilityProblem& problem, const Engagement* engagement = nullptr);

// Spectral radius of the SDM monodromy matrix at one speed and depth (exposed for tests).
double sdm_spectral_radius(const StabilityProblem& problem, double rpm, double depth, int intervals,
                           double* chatter_frequency_rad_s = nullptr, const Engagement* engagement = nullptr);
// The same with the history kept as the modal coordinates (reduced = false: the state of M rows
// per delayed sample) or, as sdm_spectral_radius does, as the displacements in the directions the
// modes move the tool where there are more modes than directions. For the tests: the two agree.
double sdm_spectral_radius_with(const StabilityProblem& problem, double rpm, double depth, int intervals,
                                double* chatter_frequency_rad_s, const Engagement* engagement, bool reduced);
// The same in split form (src/analysis/sdm.hpp): Strang's splitting of each interval's map and the
// monodromy applied matrix-free inside Arnoldi, O(m (M + D)) per product instead of the exact
// form's interval exponentials and n x n matrix; second order in the interval like the exact
// form's own discretisation, and within a small part of it (tests/lobes_test.cpp). The stability
// table uses it.
double sdm_split_spectral_radius(const StabilityProblem& problem, double rpm, double depth, int intervals,
                                 double* chatter_frequency_rad_s = nullptr, const Engagement* engagement = nullptr);
int sdm_default_intervals(const StabilityProblem& problem, double rpm);
// Where sdm's intervals per tooth period (`intervals`, 0: the default, at most 200) sample the
// highest mode so coarsely that its critical depths are off by more than 1 % (fewer than 16.6
// samples a period), below some speed within [rpm_lo, rpm_hi]: a sentence saying so (the speed,
// the samples and the error at rpm_lo, as measured); empty where every speed is resolved.
std::string sdm_resolution_note(const StabilityProblem& problem, double rpm_lo, double rpm_hi, int intervals = 0);
// The estimated time of one sdm evaluation (seconds on one core of this machine: a cost model of
// its products, exponentials and eigenvalues, calibrated on Table 2 at 800 intervals and checked
// within 1.5x on 4 and 16 modes), at `intervals` per tooth period (0: the default).
double sdm_evaluation_seconds(const StabilityProblem& problem, double rpm, int intervals = 0);
// The same for the split form (sdm_split_spectral_radius) at the default intervals.
double sdm_split_evaluation_seconds(const StabilityProblem& problem, double rpm);
// The estimated time of stability_table (seconds, on `jobs` threads): about 6 evaluations of the
// split form per speed from the neighbour's depth. Said before a long computation starts.
double stability_table_estimated_seconds(const StabilityProblem& problem, const ControlParams& control, unsigned jobs);
// Axial slices the sdm's directional matrix is averaged over for a helical tool (1 without helix).
int sdm_axial_slices(const StabilityProblem& problem, double rpm, double depth, int intervals);

}  // namespace dexelmill::analysis
