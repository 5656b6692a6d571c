// Stability lobes: the critical depth of cut against spindle speed, three ways.
//  - zoa: the zeroth-order solution of Altintas & Budak (1995): the directional matrix averaged
//    over the tooth period, the eigenvalue problem det(I - a (1 - e^{-i w tau}) A0 G(iw)) = 0;
//  - sdm: the semi-discretization method of Insperger & Stepan (2002, 2004) for the time-periodic
//    delay equation, which stays correct at low radial immersion;
//  - time-domain: the dexel model itself, the depth bisected with the chatter criterion.
//
// Conventions (those of the simulator): tooth angle phi from +x, counter-clockwise; a tooth cuts
// for entry <= phi <= exit; the chip is h = (f + dr) . (cos phi, sin phi) with dr the tool-centre
// displacement against the previous tooth's pass.
#pragma once

#include <array>
#include <atomic>
#include <stdexcept>
#include <complex>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "dexelmill/config/scenario.hpp"

namespace dexelmill::analysis {

struct Engagement {
  double entry = -1.5707963267948966;  // rad, from the feed direction
  double exit = 1.5707963267948966;    // rad
  double feed_angle = 0.0;  // rad, the feed direction from +x in the simulator's frame
};

// Entry and exit angles of the scenario's straight cut, in any direction, measured from the feed
// direction: the band of material the tool meets across its path, half-way along the path's chord
// through the workpiece (for the paper's +x cut: the workpiece's y extent against the path's y).
// Throws ConfigError for a programme, a path that misses the workpiece, or one that meets more
// than one band of material across the tool there (no constant engagement).
Engagement engagement_of(const Scenario& scenario);

// Frequency response G(iw) (m/N) of the scenario's structure in x and y (no cross terms).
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

std::vector<LobePoint> lobes_zoa(const Scenario& scenario, const std::vector<double>& rpms);
std::vector<LobePoint> lobes_sdm(const Scenario& scenario, const LobeOptions& options);
std::vector<LobePoint> lobes_time_domain(const Scenario& scenario, const LobeOptions& options);

// The chatter control's stability table (sdm over [machine] spindle_rpm at control.speeds
// equally spaced speeds; critical depths beyond the search range stand as kMaxInputDepth). Empty,
// with the reason in *note, when the range is not given, the structure is rigid or the force law
// is not linear; otherwise *note says the deepest stable cut of the range.
// cancel: as LobeOptions::cancel.
StabilityTable stability_table(const Scenario& scenario, std::string* note = nullptr, unsigned jobs = 1,
                               const std::atomic<bool>* cancel = nullptr);

// Zeroth-order absolute minimum of the critical depth over all spindle speeds: 1 / (2 max Re L).
double zoa_minimum_depth(const Scenario& scenario);

// Spectral radius of the SDM monodromy matrix at one speed and depth (exposed for tests).
double sdm_spectral_radius(const Scenario& scenario, double rpm, double depth, int intervals,
                           double* chatter_frequency_rad_s = nullptr, const Engagement* engagement = nullptr);

// The engagement the dexel model cuts at: the first and last tooth angle with a chip (from the
// feed direction) over the settled window of a run of the scenario on a rigid structure at this
// speed and depth. The straight-path geometry (engagement_of) ignores the feed; at a feed per tooth
// that is a sizeable fraction of the radial depth the teeth's trochoidal paths move both angles.
Engagement cut_engagement(const Scenario& scenario, double rpm, double depth);
// The depth (m) at which the time-domain growth rate crosses zero at this speed: the chatter
// criterion's fitted growth (1/s, of the once-per-period differences) at each of `depths`,
// whatever the verdict, and a least-squares line through (depth, growth). The limit without the
// criterion's thresholds, to tell what they contribute. `growth` (optional) receives the rates.
double growth_zero_depth(const Scenario& scenario, double rpm, const std::vector<double>& depths,
                         std::vector<double>* growth = nullptr);
int sdm_default_intervals(const Scenario& scenario, double rpm);
// Axial slices the sdm's directional matrix is averaged over for a helical tool (1 without helix).
int sdm_axial_slices(const Scenario& scenario, double rpm, double depth, int intervals);

// One time-domain verdict: the scenario at this speed and depth, long enough to settle.
// window_factor lengthens the settled window (an undecided verdict is run again, longer).
Scenario time_domain_scenario(const Scenario& scenario, double rpm, double depth, double window_factor = 1.0);
// Most times an undecided time-domain verdict is run again with a doubled window.
inline constexpr int kMaxLengthenings = 2;

std::vector<double> parse_rpm_range(const std::string& spec);  // "FROM:TO:STEP"

// The three solvers by name, in one place (the CLI's --method, Python's lobes(), the reports).
enum class LobeMethod { zoa, sdm, time_domain };
inline constexpr std::array<const char*, 3> kLobeMethodNames = {"zoa", "sdm", "time-domain"};
inline const char* to_string(LobeMethod m) noexcept { return kLobeMethodNames[static_cast<std::size_t>(m)]; }
// ConfigError naming `what` and the allowed names for anything else.
LobeMethod parse_lobe_method(const std::string& name, const char* what);
// The lobes by that method (zoa uses options.rpms only).
std::vector<LobePoint> lobes(const Scenario& scenario, LobeMethod method, const LobeOptions& options);

// What a method makes of the scenario's tool (helix, runout), one sentence each, for the report.
std::vector<std::string> lobe_model_notes(const Scenario& scenario, LobeMethod method);

// A rough estimate of the wall time (s) a lobe computation will take on options.jobs threads, from
// its size: for sdm the matrix work of ~20 evaluations per speed, for the time domain ~20 runs per
// speed at about 40 ns per tooth and step. Within a factor of a few; for refusing runs of hours.
double lobes_estimated_seconds(const Scenario& scenario, const LobeOptions& options, LobeMethod method);

}  // namespace dexelmill::analysis
