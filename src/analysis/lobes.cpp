#include "dexelmill/analysis/lobes.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <limits>
#include <sstream>

#include "dexelmill/analysis/chatter.hpp"
#include "dexelmill/analysis/run.hpp"
#include "lobe_search.hpp"

namespace dexelmill::analysis {

using namespace search;

StabilityProblem stability_problem(const Scenario& sc) {
  if (!sc.straight()) {
    throw ConfigError("stability lobes need the straight cut of a scenario (path.start, path.feed), not a programme");
  }
  return sc.straight_cut();
}

Scenario time_domain_scenario(const Scenario& base, double rpm, double depth, double window_factor) {
  Scenario sc = base;
  sc.rpm = rpm;
  sc.depth = depth;
  resolve_slices(sc);  // automatic slices follow the depth and the speed
  // Long enough for the criterion: 60 periods of the cut (tooth periods, or revolutions for
  // variable pitch), at least a second.
  const double period = Tool::compile(sc.model.tool).period_angle / (rpm * 2.0 * kPi / 60.0);
  const double feed_per_rev = sc.feed * 60.0 / rpm;
  const double immersion = std::max(0.0, (entry_distance(sc) + feed_per_rev) / sc.feed);
  const double window = std::max(1.0, 60.0 * period) * window_factor;
  sc.duration = immersion + window;
  return sc;
}

std::vector<LobePoint> lobes_time_domain(const Scenario& sc, const LobeOptions& opt) {
  require_flexible(sc.model);
  require_speeds(opt.rpms);
  engagement_of(sc);
  // Where to start the bisection: the zeroth-order limit of the same tool with uniform pitch.
  Scenario uniform = sc;
  uniform.model.tool.pitch = {};
  uniform.model.cutting.mt = uniform.model.cutting.mr = 0.0;  // a guess only
  const auto guess = lobes_zoa(uniform, opt.rpms);
  const double a_min = zoa_minimum_depth(uniform);
  std::vector<double> start(opt.rpms.size());
  for (std::size_t i = 0; i < opt.rpms.size(); ++i) {
    const double g = std::isfinite(guess[i].critical_depth_m) ? guess[i].critical_depth_m : a_min;
    start[i] = 0.8 * (std::isfinite(g) ? g : 1e-3);
  }
  return sweep(opt, [&](std::size_t i) {
    const double rpm = opt.rpms[i];
    double f = 0.0;
    return bisect_depth(rpm, start[i], opt.relative_tolerance,
                        [&](double a, double* freq) {
                          // Near the boundary the growth is slow: an undecided verdict is run
                          // again with a window twice as long, up to kMaxLengthenings times;
                          // then the best guess (the sign of the fitted growth) stands.
                          ChatterVerdict c;
                          for (int k = 0; k <= kMaxLengthenings; ++k) {
                            const Scenario run_sc = time_domain_scenario(sc, rpm, a, static_cast<double>(1 << k));
                            c = run(run_sc).summary.chatter;
                            if (!c.decided) {
                              throw std::runtime_error(fmt::format(
                                  "time-domain lobes: no verdict at {} rpm, depth {} m: {}", rpm, a, c.reason));
                            }
                            if (!c.undecided) break;
                          }
                          if (freq != nullptr) *freq = c.chatter_frequency_rad_s;
                          return !c.stable;
                        },
                        &f);
  });
}

Engagement cut_engagement(const Scenario& base, double rpm, double depth) {
  Scenario sc = time_domain_scenario(base, rpm, depth);
  sc.model.structure.kind = StructureKind::rigid;
  Engagement e = engagement_of(sc);
  const RunResult r = run(sc);
  if (!r.summary.window.found) {
    throw ConfigError(fmt::format("cut engagement at {} rpm: the run reaches no settled window", rpm));
  }
  const Tool tool = Tool::compile(sc.model.tool);
  // The simulator's tooth angles (from +x in its frame) against the feed direction there.
  double lo = kInf, hi = -kInf;
  for (std::size_t i = r.summary.window.begin; i < r.summary.window.cut_end; ++i) {
    const Sample& smp = r.samples[i];
    if (smp.chip_max <= 0.0) continue;
    // The tooth nearest the nominal arc's middle is the one cutting (low immersion: one at a time).
    double best = kInf, phi_best = 0.0;
    for (int j = 0; j < tool.teeth; ++j) {
      double phi = std::remainder(smp.spindle_angle + tool.angle[j] - e.feed_angle, 2.0 * kPi);
      const double d = std::abs(std::remainder(phi - 0.5 * (e.entry + e.exit), 2.0 * kPi));
      if (d < best) {
        best = d;
        phi_best = phi;
      }
    }
    lo = std::min(lo, phi_best);
    hi = std::max(hi, phi_best);
  }
  if (!(hi > lo)) throw ConfigError(fmt::format("cut engagement at {} rpm: no chip in the settled window", rpm));
  e.entry = lo;
  e.exit = hi;
  return e;
}

double growth_zero_depth(const Scenario& base, double rpm, const std::vector<double>& depths,
                         std::vector<double>* growth) {
  if (depths.size() < 2) throw ConfigError("growth_zero_depth: at least two depths");
  std::vector<double> g;
  for (double a : depths) g.push_back(run(time_domain_scenario(base, rpm, a, 2.0)).summary.chatter.growth_per_s);
  if (growth != nullptr) *growth = g;
  const LineFit line = fit_line(depths, g);
  if (!(line.slope > 0.0)) {
    throw ConfigError(fmt::format("growth_zero_depth at {} rpm: the growth does not rise with the depth", rpm));
  }
  return line.mean_x - line.mean_y / line.slope;
}

LobeMethod parse_lobe_method(const std::string& name, const char* what) {
  for (std::size_t k = 0; k < kLobeMethodNames.size(); ++k) {
    if (name == kLobeMethodNames[k]) return static_cast<LobeMethod>(k);
  }
  throw ConfigError(fmt::format("{} = \"{}\" is not allowed: use {}", what, name, fmt::join(kLobeMethodNames, ", ")));
}

std::vector<LobePoint> lobes(const Scenario& sc, LobeMethod method, const LobeOptions& opt) {
  switch (method) {
    case LobeMethod::zoa: return lobes_zoa(sc, opt.rpms);
    case LobeMethod::sdm: return lobes_sdm(sc, opt);
    case LobeMethod::time_domain: return lobes_time_domain(sc, opt);
  }
  return {};
}

double lobes_estimated_seconds(const Scenario& sc, const LobeOptions& opt, LobeMethod method) {
  constexpr double kEvaluations = 20.0;  // the scan up and the bisection to 0.4 %, per speed
  double total = 0.0;
  if (method == LobeMethod::sdm) {
    const StabilityProblem problem = stability_problem(sc);
    for (double rpm : opt.rpms) total += kEvaluations * sdm_evaluation_seconds(problem, rpm, opt.sdm_intervals);
  } else if (method == LobeMethod::time_domain) {
    for (double rpm : opt.rpms) {
      const Scenario run_sc = time_domain_scenario(sc, rpm, 0.01);
      const double steps = static_cast<double>(run_sc.cycles()) * run_sc.model.substeps;
      total += kEvaluations * steps * (40e-9 * sc.model.tool.teeth * sc.model.material_layers() + 100e-9);
    }
  }
  return total / std::max(1u, opt.jobs);
}

std::vector<double> parse_rpm_range(const std::string& spec) {
  double from = 0, to = 0, step = 0;
  char c1 = 0, c2 = 0;
  std::istringstream in(spec);
  if (!(in >> from >> c1 >> to >> c2 >> step) || c1 != ':' || c2 != ':' || !in.eof()) {
    throw ConfigError(fmt::format("--rpm {}: expected FROM:TO:STEP in rev/min, e.g. 200:1000:10", spec));
  }
  if (!(from >= kMinLobeRpm && to >= from && to <= kMaxLobeRpm && step > 0.0)) {
    throw ConfigError(fmt::format("--rpm {}: need {:g} <= FROM <= TO <= {:g} (rev/min) and STEP > 0", spec,
                                  kMinLobeRpm, kMaxLobeRpm));
  }
  const double count = std::floor((to - from) / step + 1e-9) + 1.0;
  if (!(count <= static_cast<double>(kMaxLobeSpeeds))) {
    throw ConfigError(fmt::format("--rpm {}: {:g} speeds, allowed at most {}", spec, count, kMaxLobeSpeeds));
  }
  std::vector<double> out;
  for (int i = 0; i < static_cast<int>(count); ++i) out.push_back(from + step * i);
  return out;
}

std::vector<std::string> lobe_model_notes(const Scenario& sc, LobeMethod method) {
  std::vector<std::string> notes;
  const ToolParams& t = sc.model.tool;
  const double helix_deg = t.helix * 180.0 / kPi;
  if (t.helix > 0.0) {
    if (method == LobeMethod::sdm) {
      notes.push_back(fmt::format(
          "helix {:g} deg: the directional matrix is averaged over axial slices (axial discretisation; at the "
          "scenario's speed and the zeroth-order minimum depth: {} slices)",
          helix_deg, sdm_axial_slices(sc, sc.rpm, zoa_minimum_depth(sc), sdm_default_intervals(sc, sc.rpm))));
    } else if (method == LobeMethod::zoa) {
      notes.push_back(fmt::format(
          "helix {:g} deg: zoa is helix-free (the tooth period's mean directional matrix does not depend on it); "
          "at partial immersion or with few teeth the helix changes the lobes: use --method sdm or time-domain",
          helix_deg));
    } else {
      notes.push_back(fmt::format("helix {:g} deg: the full model, in {} axial slices at the scenario's depth "
                                  "(automatic slices follow each run's depth and speed)",
                                  helix_deg, t.slices));
    }
  }
  if (t.has_runout() && method != LobeMethod::time_domain) {
    notes.push_back(fmt::format("runout: not in {}'s linear model (the time domain has it)", to_string(method)));
  }
  return notes;
}


}  // namespace dexelmill::analysis
