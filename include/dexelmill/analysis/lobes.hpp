// Stability lobes of a scenario, three ways: zoa and sdm (stability.hpp, on the scenario's
// straight cut: stability_problem) and the time domain: the dexel model itself, the depth
// bisected with the chatter criterion.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "dexelmill/analysis/stability.hpp"
#include "dexelmill/config/scenario.hpp"

namespace dexelmill::analysis {

// The scenario's straight cut (path.start, path.feed, path.direction_deg) as a StabilityProblem;
// ConfigError for a scenario that a programme drives.
StabilityProblem stability_problem(const Scenario& scenario);

// The frequency-domain solvers on a scenario's straight cut.
inline Engagement engagement_of(const Scenario& sc) { return engagement_of(stability_problem(sc)); }
inline std::vector<LobePoint> lobes_zoa(const Scenario& sc, const std::vector<double>& rpms) {
  return lobes_zoa(stability_problem(sc), rpms);
}
inline std::vector<LobePoint> lobes_sdm(const Scenario& sc, const LobeOptions& options) {
  return lobes_sdm(stability_problem(sc), options);
}
inline double zoa_minimum_depth(const Scenario& sc) { return zoa_minimum_depth(stability_problem(sc)); }
inline double sdm_spectral_radius(const Scenario& sc, double rpm, double depth, int intervals,
                                  double* chatter_frequency_rad_s = nullptr, const Engagement* engagement = nullptr) {
  return sdm_spectral_radius(stability_problem(sc), rpm, depth, intervals, chatter_frequency_rad_s, engagement);
}
inline int sdm_default_intervals(const Scenario& sc, double rpm) {
  return sdm_default_intervals(stability_problem(sc), rpm);
}
inline int sdm_axial_slices(const Scenario& sc, double rpm, double depth, int intervals) {
  return sdm_axial_slices(stability_problem(sc), rpm, depth, intervals);
}
// The chatter control's table for the scenario's straight cut (also when a programme drives the
// run: the engagement the table is for) and its [control].
inline StabilityTable stability_table(const Scenario& sc, std::string* note = nullptr, unsigned jobs = 1,
                                      const std::atomic<bool>* cancel = nullptr) {
  return stability_table(sc.straight_cut(), sc.control, note, jobs, cancel);
}

std::vector<LobePoint> lobes_time_domain(const Scenario& scenario, const LobeOptions& options);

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
