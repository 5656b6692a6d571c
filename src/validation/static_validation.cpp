#include "dexelmill/validation/static_validation.hpp"

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <sstream>
#include <nlohmann/json.hpp>

#include "dexelmill/validation/exact.hpp"
#include "dexelmill/analysis/output.hpp"
#include "dexelmill/analysis/parallel.hpp"
#include "dexelmill/analysis/run.hpp"

namespace dexelmill::analysis {

namespace {

double wrap_pi(double a) { return a - 2.0 * kPi * std::floor((a + kPi) / (2.0 * kPi)); }

ExactSlot exact_for(const Scenario& sc) {
  ExactSlot ex;
  ex.tool = Tool::compile(sc.model.tool);
  ex.law = sc.model.cutting;
  ex.depth = sc.depth;
  ex.feed = sc.feed;
  ex.rpm = sc.rpm;
  return ex;
}

double paper_limit(double dt) {
  if (std::abs(dt - 1e-3) < 1e-12) return 1800.0;
  if (std::abs(dt - 5e-4) < 1e-12) return 3000.0;
  if (std::abs(dt - 2e-4) < 1e-12) return 7000.0;
  return 0.0;
}

}  // namespace

std::vector<StaticCase> paper_static_cases() {
  return {
      {"fig7_top", "Fig. 7 (top)", 1, 2000, 0.01, 5e-4,
       "good correlation with the exact forces at dt = 0.5 ms"},
      {"fig7_bottom", "Fig. 7 (bottom)", 1, 2000, 0.01, 1e-3,
       "good correlation, coarser than dt = 0.5 ms"},
      {"fig8_left", "Fig. 8 (left)", 1, 200, 0.001, 1e-3,
       "very high accuracy at low speed thanks to dexel adaptation"},
      {"fig8_right", "Fig. 8 (right)", 1, 4000, 0.02, 1e-3,
       "visible error from the gross path discretisation at high speed"},
      {"fig10_left", "Fig. 10 (left)", 2, 200, 0.001, 1e-3, "N = 2 at low speed: accurate"},
      {"fig10_right", "Fig. 10 (right)", 2, 2000, 0.01, 1e-3, "N = 2 at 2000 rpm: accurate"},
      {"fig11_left", "Fig. 11 (left)", 4, 200, 0.001, 1e-3,
       "N = 4: constant force after full immersion"},
      {"fig11_middle", "Fig. 11 (middle)", 4, 2000, 0.01, 1e-3,
       "N = 4 at 2000 rpm, 1 ms: errors not acceptable (the force should be constant)"},
      {"fig11_right", "Fig. 11 (right)", 4, 2000, 0.01, 2e-4,
       "N = 4 at 2000 rpm, 0.2 ms: the smaller step removes the error"},
  };
}

Scenario static_case_scenario(const StaticCase& spec, Scheme scheme) {
  Scenario sc = table1_scenario();
  sc.model.tool.teeth = spec.teeth;
  sc.model.dt = spec.dt;
  sc.model.scheme = scheme;
  sc.rpm = spec.rpm;
  sc.feed = spec.feed;
  const double rev = 60.0 / spec.rpm;
  const double feed_per_rev = spec.feed * rev;
  // Reach full immersion (centre past the face by one feed per revolution), then 2.5 revolutions.
  sc.duration = (sc.model.tool.radius + feed_per_rev) / spec.feed + 2.5 * rev;
  sc.source = fmt::format("<{} scheme={}>", spec.id, to_string(scheme));
  return sc;
}

CaseResult run_static_case(const StaticCase& spec, Scheme scheme) {
  const Scenario sc = static_case_scenario(spec, scheme);
  const RunResult r = run(sc);
  const ExactSlot ex = exact_for(sc);
  CaseResult out;
  out.spec = spec;
  out.scheme = scheme;
  out.dexels_final = r.summary.dexels_final;
  const Window& w = r.summary.window;
  if (!w.found) return out;
  const double start = sc.model.tool.start_angle;
  std::vector<Vec2> sim, exact;
  for (std::size_t i = w.begin; i < w.end; ++i) {
    const Sample& s = r.samples[i];
    const double a = wrap_pi(s.spindle_angle + start);
    if (std::abs(a) > 0.5 * kPi + 1e-12) continue;  // the window of Eq. (16)-(17)
    sim.push_back({s.fx, s.fy});
    exact.push_back(ex.force(s.spindle_angle));
  }
  out.error = force_error(sim, exact);
  // One revolution for the plot: from the first wrap of tooth 0 through -pi to the next.
  std::size_t i0 = w.begin;
  while (i0 + 1 < w.end && !(wrap_pi(r.samples[i0 + 1].spindle_angle + start) <
                             wrap_pi(r.samples[i0].spindle_angle + start)))
    ++i0;
  ++i0;
  for (std::size_t i = i0; i < w.end; ++i) {
    const Sample& s = r.samples[i];
    const double a = wrap_pi(s.spindle_angle + start);
    if (i > i0 && a < wrap_pi(r.samples[i - 1].spindle_angle + start)) break;
    const Vec2 fe = ex.force(s.spindle_angle);
    out.trace.angle_deg.push_back(a * 180.0 / kPi);
    out.trace.fx.push_back(s.fx);
    out.trace.fy.push_back(s.fy);
    out.trace.fx_exact.push_back(fe.x);
    out.trace.fy_exact.push_back(fe.y);
  }
  return out;
}

StaticReport validate_static(const StaticOptions& opt) {
  StaticReport rep;

  // Eq. (14): Table 1 at the sample nearest to phi = 0 in the steady window.
  for (Scheme scheme : opt.schemes) {
    const StaticCase spec{"eq14", "Eq. (14)", 1, 2000, 0.01, 1e-3, ""};
    const Scenario sc = static_case_scenario(spec, scheme);
    const RunResult r = run(sc);
    const Window& w = r.summary.window;
    Eq14Result e;
    e.scheme = scheme;
    double best = 1e9;
    for (std::size_t i = w.begin; i < w.end; ++i) {
      const double a = wrap_pi(r.samples[i].spindle_angle);
      if (std::abs(a) < best) {
        best = std::abs(a);
        e.angle_deg = a * 180.0 / kPi;
        e.simulated = {r.samples[i].fx, r.samples[i].fy};
        e.exact = exact_for(sc).force(r.samples[i].spindle_angle);
      }
    }
    rep.eq14.push_back(e);
  }

  // The figures' cases.
  const auto cases = paper_static_cases();
  rep.cases.resize(cases.size() * opt.schemes.size());
  // The Fig. 9 sweep: N = 1, v_x = 0.02 m/s.
  std::vector<double> speeds;
  for (double rpm = opt.rpm_from; rpm <= opt.rpm_to + 1e-9; rpm += opt.rpm_step) speeds.push_back(rpm);
  rep.sweep.resize(speeds.size() * opt.dts.size() * opt.schemes.size());

  const std::size_t n_cases = rep.cases.size();
  const std::size_t total = n_cases + rep.sweep.size();
  parallel_for(total, opt.jobs, [&](std::size_t k) {
    if (k < n_cases) {
      rep.cases[k] = run_static_case(cases[k / opt.schemes.size()], opt.schemes[k % opt.schemes.size()]);
    } else {
      const std::size_t q = k - n_cases;
      const std::size_t si = q % opt.schemes.size();
      const std::size_t di = (q / opt.schemes.size()) % opt.dts.size();
      const std::size_t ri = q / (opt.schemes.size() * opt.dts.size());
      const StaticCase spec{"fig9", "Fig. 9", 1, speeds[ri], 0.02, opt.dts[di], ""};
      const CaseResult c = run_static_case(spec, opt.schemes[si]);
      rep.sweep[q] = {opt.dts[di], speeds[ri], opt.schemes[si], c.error};
    }
  }, opt.progress);

  for (double dt : opt.dts) {
    for (Scheme scheme : opt.schemes) {
      SweepLimit lim;
      lim.dt = dt;
      lim.scheme = scheme;
      lim.paper_limit_rpm = paper_limit(dt);
      bool failed = false;
      for (const SweepPoint& p : rep.sweep) {  // ordered by speed
        if (p.dt != dt || p.scheme != scheme) continue;
        const bool emax_over = p.error.e_max_percent > 10.0;
        const bool emean_over = p.error.e_mean_percent > 5.0;
        if (emax_over && lim.first_emax_over_rpm == 0.0) lim.first_emax_over_rpm = p.rpm;
        if (emean_over && lim.first_emean_over_rpm == 0.0) lim.first_emean_over_rpm = p.rpm;
        if (emax_over || emean_over) failed = true;
        if (!failed) lim.usable_up_to_rpm = p.rpm;
      }
      rep.limits.push_back(lim);
    }
  }
  return rep;
}

void write_static_report(const StaticReport& rep, const std::string& dir) {
  make_directories(dir);
  nlohmann::json j;
  for (const auto& e : rep.eq14) {
    j["eq14"].push_back({{"scheme", to_string(e.scheme)},
                         {"angle_deg", e.angle_deg},
                         {"fx_n", e.simulated.x},
                         {"fy_n", e.simulated.y},
                         {"fx_exact_n", e.exact.x},
                         {"fy_exact_n", e.exact.y},
                         {"paper_fx_n", -180.0},
                         {"paper_fy_n", -300.0}});
  }
  for (const auto& c : rep.cases) {
    j["cases"].push_back({{"id", c.spec.id},
                          {"figure", c.spec.figure},
                          {"teeth", c.spec.teeth},
                          {"rpm", c.spec.rpm},
                          {"feed_m_s", c.spec.feed},
                          {"dt_s", c.spec.dt},
                          {"scheme", to_string(c.scheme)},
                          {"claim", c.spec.claim},
                          {"e_max_percent", c.error.e_max_percent},
                          {"e_mean_percent", c.error.e_mean_percent},
                          {"dexels_final", c.dexels_final},
                          {"trace",
                           {{"angle_deg", c.trace.angle_deg},
                            {"fx_n", c.trace.fx},
                            {"fy_n", c.trace.fy},
                            {"fx_exact_n", c.trace.fx_exact},
                            {"fy_exact_n", c.trace.fy_exact}}}});
  }
  for (const auto& p : rep.sweep) {
    j["sweep"].push_back({{"dt_s", p.dt},
                          {"rpm", p.rpm},
                          {"scheme", to_string(p.scheme)},
                          {"e_max_percent", p.error.e_max_percent},
                          {"e_mean_percent", p.error.e_mean_percent}});
  }
  for (const auto& l : rep.limits) {
    j["limits"].push_back({{"dt_s", l.dt},
                           {"scheme", to_string(l.scheme)},
                           {"first_emax_over_10_rpm", l.first_emax_over_rpm},
                           {"first_emean_over_5_rpm", l.first_emean_over_rpm},
                           {"usable_up_to_rpm", l.usable_up_to_rpm},
                           {"paper_limit_rpm", l.paper_limit_rpm}});
  }
  write_file(dir + "/static.json", j.dump(1) + "\n");

  std::ostringstream md;
  md << "# Static force validation (paper section 3.1)\n\n"
        "Generated by `dexelmill validate static`. Schemes: `paper` = the paper as written "
        "(chords, mean chip over the cut dexels, Eq. 6); `instant` = chords, chip at the edge's "
        "end position; `arc` (default) = true edge arcs, chip at the end position. Errors are "
        "Eq. (16)/(17) over the samples with -90 deg <= tooth-0 angle <= 90 deg in whole "
        "revolutions after full immersion.\n\n";
  md << "## Eq. (14): peak force of Table 1 at phi = 0\n\n"
        "| scheme | sample angle (deg) | Fx (N) | Fy (N) | paper | deviation |\n|---|---|---|---|---|---|\n";
  for (const auto& e : rep.eq14) {
    const double dev = 100.0 * std::max(std::abs(e.simulated.x / -180.0 - 1.0),
                                        std::abs(e.simulated.y / -300.0 - 1.0));
    md << fmt::format("| {} | {:.3g} | {:.2f} | {:.2f} | (-180, -300) | {:.2f} % |\n",
                      to_string(e.scheme), e.angle_deg, e.simulated.x, e.simulated.y, dev);
  }
  md << "\n## Figures 7, 8, 10, 11\n\n"
        "| figure | N | rpm | v_x (m/s) | dt (ms) | paper says | scheme | E_max % | E_mean % | dexels |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : rep.cases) {
    md << fmt::format("| {} | {} | {:g} | {:g} | {:g} | {} | {} | {:.2f} | {:.2f} | {} |\n",
                      c.spec.figure, c.spec.teeth, c.spec.rpm, c.spec.feed, c.spec.dt * 1e3,
                      c.spec.claim, to_string(c.scheme), c.error.e_max_percent,
                      c.error.e_mean_percent, c.dexels_final);
  }
  md << "\nPlots: `fig7.png`, `fig8.png`, `fig10.png`, `fig11.png` (simulated against exact "
        "forces over one revolution).\n\n";
  md << "## Fig. 9: usable spindle speed (E_max <= 10 % and E_mean <= 5 %), N = 1, v_x = 0.02 m/s\n\n"
        "| dt (ms) | paper's limit (rpm) | scheme | usable up to (rpm) | first E_max > 10 % | first E_mean > 5 % |\n"
        "|---|---|---|---|---|---|\n";
  auto speed = [](double rpm) { return rpm == 0.0 ? std::string("none in sweep") : fmt::format("{:g}", rpm); };
  for (const auto& l : rep.limits) {
    md << fmt::format("| {:g} | {:g} | {} | {:g} | {} | {} |\n", l.dt * 1e3, l.paper_limit_rpm,
                      to_string(l.scheme), l.usable_up_to_rpm, speed(l.first_emax_over_rpm),
                      speed(l.first_emean_over_rpm));
  }
  md << "\nPlot: `fig9.png` (E_max and E_mean against spindle speed, per step size and scheme).\n\n";
  md << "## Where the paper-faithful scheme lands, and why\n\n"
        "The `paper` scheme's chip is the mean over the chord the edge travelled in the step, so it "
        "belongs to the middle of the step while the force is rotated with the angle at its end "
        "(docs/paper-notes.md item 6). That half-step lag alone gives E_mean ~ 100 Omega dt / pi percent, which "
        "reaches 5 % at Omega = 5 pi / (100 dt):\n\n"
        "| dt (ms) | predicted E_mean = 5 % at (rpm) | measured first E_mean > 5 % (rpm) |\n|---|---|---|\n";
  for (const auto& l : rep.limits) {
    if (l.scheme != Scheme::paper) continue;
    const double predicted = 5.0 * kPi / (100.0 * l.dt) * 60.0 / (2.0 * kPi);
    md << fmt::format("| {:g} | {:.0f} | {} |\n", l.dt * 1e3, predicted, speed(l.first_emean_over_rpm));
  }
  md << "\nIts E_max limit comes earlier and is erratic: in a step whose chord runs between two "
        "dexels the paper inserts a dexel and the chip of that step is undefined; holding the "
        "previous value (docs/paper-notes.md item 3) leaves isolated force errors whose size depends on how "
        "the steps fall against the dexels, so single speeds exceed 10 % well below the paper's "
        "limits. The paper's own curve (Fig. 9) is drawn on a coarser speed grid. The `instant` "
        "scheme removes the lag (chip at the end point) but keeps the chords, whose sagitta then "
        "shows as chip error; the `arc` scheme removes both and is limited only by the "
        "reconstruction of the surface between dexels, exact to second order.\n";
  write_file(dir + "/report.md", md.str());
}

}  // namespace dexelmill::analysis
