#include "dexelmill/validation/control_validation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>

#include "dexelmill/analysis/chatter.hpp"
#include "dexelmill/analysis/output.hpp"
#include "dexelmill/analysis/parallel.hpp"
#include "dexelmill/analysis/run.hpp"
#include "dexelmill/analysis/stability.hpp"
#include "dexelmill/config/scenario.hpp"
#include "dexelmill/error.hpp"

namespace dexelmill::analysis {

namespace {

constexpr double kR = 0.006;        // m, every case's tool radius
constexpr double kKt = 7.0e8;       // N/m^2, an aluminium-like force law
constexpr double kKr = 2.1e8;
constexpr double kMinDepth = 0.002; // m: zoa's absolute minimum depth after the stiffness scaling
const char* const kEvents[] = {"entry", "exit", "corner", "feed", "speed", "runout", "helix"};
constexpr int kEventCount = 7;

// Halton's radical inverse of i in base b: the matrix's low-discrepancy coordinates.
double halton(int i, int b) {
  double f = 1.0, r = 0.0;
  for (int n = i; n > 0; n /= b) {
    f /= b;
    r += f * (n % b);
  }
  return r;
}

// What a case is made of before its scenario text.
struct Plan {
  int index = 0;
  std::string event;
  bool unstable = false;
  int modes = 1;
  double mode_hz = 0.0, damping = 0.0, immersion = 1.0, ratio = 1.0, fraction = 0.5;
  int teeth = 1;
  bool down = false;
  double rpm = 0.0, stiffness = 1e7;
};

// The workpiece band across the cut for the radial immersion (of the diameter): a ccw tool
// feeding +x meets material above y = R - a_e in down-milling, below -(R - a_e) in up-milling.
std::pair<double, double> band(const Plan& p) {
  const double ae = 2.0 * kR * p.immersion;
  if (p.immersion >= 1.0) return {-3.0 * kR, 3.0 * kR};
  return p.down ? std::pair{kR - ae, 3.0 * kR} : std::pair{-3.0 * kR, -(kR - ae)};
}

struct Kinematics {
  double fz = 0.0, feed = 0.0, x0 = 0.0, onset = 0.0, bound = 0.0, duration = 0.0, dt = 0.0;
  double event_t = 0.0;  // when the case's event happens
  // The tool starts just clear of the face (the paper's field enters from it) and runs at 20 times
  // the feed to the band's first contact at x0 (air), then at the feed.
  double start_x = 0.0, air = 0.0, air_feed = 0.0;
  double centre(double t) const noexcept { return x0 + feed * (t - air); }
};

Kinematics kinematics(const Plan& p) {
  Kinematics k;
  const double tooth_hz = p.rpm * p.teeth / 60.0;
  // The entry: from the disc's first contact with the band to the centre at the face, over 30 to
  // 120 tooth periods (half a second where that lies between); the feed per tooth at most a
  // twentieth of the radial depth (a larger one turns the entry and exit angles the linear theory
  // takes as fixed: sdm and the cut part ways) and a thirtieth of the radius.
  const double ae = 2.0 * kR * p.immersion;
  const double entry = ae >= kR ? kR : std::sqrt(2.0 * kR * ae - ae * ae);  // the band reaches y = 0 beyond 50 %
  const double entry_periods = std::clamp(0.5 * tooth_hz, 30.0, 120.0);
  k.fz = std::min({entry / entry_periods, ae / 20.0, kR / 30.0});
  k.feed = k.fz * tooth_hz;
  k.x0 = -entry - 2.0 * k.fz;
  k.start_x = std::min(-kR - k.fz, k.x0);
  k.air_feed = k.feed * std::min(20.0, 0.15 * kR / k.fz);  // within the model's 0.2 R per tooth
  k.air = std::max(0.0, k.x0 - k.start_x) / k.air_feed;
  k.onset = k.air - k.x0 / k.feed + 60.0 / p.rpm;
  k.bound = std::max(1.0, 20.0 / tooth_hz);
  // Stable cases meet their event early; unstable ones after the time their flag is due.
  k.event_t = k.onset + (p.unstable ? 1.05 : 0.3) * k.bound;
  k.duration = k.onset + 1.5 * k.bound;
  const double top_hz = p.modes == 2 ? 1.12 * p.mode_hz : p.mode_hz;
  k.dt = std::min(1.0 / (200.0 * top_hz), 1.0 / (60.0 * tooth_hz));
  return k;
}

std::string modes_text(const Plan& p) {
  std::string s = fmt::format("  {{ direction = \"x\", frequency_hz = {}, damping = {}, stiffness = {} }},\n",
                              p.mode_hz, p.damping, p.stiffness);
  if (p.modes == 2) {
    s += fmt::format("  {{ direction = \"y\", frequency_hz = {}, damping = {}, stiffness = {} }},\n", 1.12 * p.mode_hz,
                     p.damping, 1.5 * p.stiffness);
  }
  return s;
}

// The case's scenario file at this depth.
std::string scenario_text(const Plan& p, double depth) {
  const Kinematics k = kinematics(p);
  const auto [ylo, yhi] = band(p);
  std::string tool = fmt::format("[tool]\nradius = {}\nteeth = {}\n", kR, p.teeth);
  if (p.event == "helix") tool += "helix_deg = 30.0\nslices = 16\n";
  if (p.event == "runout") tool += fmt::format("runout_offset = {}\n", 1e-5);  // 10 um: 1/600 of R
  std::string path = fmt::format("[path]\nstart = [{}, 0.0]\nfeed = {}\n", k.start_x, k.feed);
  if (k.air > 0.0) path += fmt::format("[[path.segment]]\nto = [{}, 0.0]\nfeed = {}\n", k.x0, k.air_feed);
  double x_end = k.centre(k.duration) + 4.0 * kR;  // the block outlasts the run
  std::string workpiece;
  const double xc = k.centre(k.event_t);  // the tool centre at the event
  if (p.event == "corner") {
    // A slot along +x, then along +y into the block (general workpiece).
    const double leg = k.feed * (k.duration - k.event_t) + kR;
    path += fmt::format("[[path.segment]]\nto = [{}, 0.0]\n[[path.segment]]\nto = [{}, {}]\n", xc, xc, leg);
    workpiece = fmt::format("[workpiece]\nmodel = \"general\"\nx = [0.0, {}]\ny = [{}, {}]\n", xc + 3.0 * kR,
                            -3.0 * kR, leg + 3.0 * kR);
  } else {
    if (p.event == "feed") {
      path += fmt::format("[[path.segment]]\nto = [{}, 0.0]\n[[path.segment]]\nto = [{}, 0.0]\nfeed = {}\n", xc,
                          x_end, 0.5 * k.feed);
    } else if (p.event == "speed") {
      path += fmt::format(
          "[[path.segment]]\nto = [{}, 0.0]\n[[path.segment]]\nto = [{}, 0.0]\nfeed = {}\nrpm = {}\n", xc, x_end,
          1.2 * k.feed, 1.2 * p.rpm);
    } else {
      path += fmt::format("[[path.segment]]\nto = [{}, 0.0]\n", x_end);
    }
    // The exit: the disc's front leaves the block's far face at the event (stable cases), at the
    // end of the run (unstable ones, whose flag is due before).
    if (p.event == "exit") x_end = (p.unstable ? k.centre(k.duration) : xc) + kR;
    // 50 dexels or more across the radial depth: fewer make the force of a low-immersion cut step
    // as dexels enter it (a few % at 10 per band), a noise the detector would see as vibration.
    const double spacing = std::min(kR / 100.0, 2.0 * kR * p.immersion / 50.0);
    const int dexels = static_cast<int>(std::ceil((yhi - ylo) / spacing));
    workpiece = fmt::format("[workpiece]\nmodel = \"single\"\nx = [0.0, {}]\ny = [{}, {}]\ndexels = {}\ncapacity = {}\n", x_end, ylo,
                            yhi, dexels, 64 * dexels);
  }
  return fmt::format(
      "# validate control case {}: {}\n{}\n[cutting]\nkt = {}\nkr = {}\ndepth = {}\n\n[spindle]\nrpm = {}\n\n{}\n{}\n"
      "[structure]\nmodel = \"modal\"\ndamping_reference = \"relative\"\nmodes = [\n{}]\n\n"
      "[simulation]\ndt = {}\nduration = {}\n",
      p.index, p.event, tool, kKt, kKr, depth, p.rpm, path, workpiece, modes_text(p), k.dt, k.duration);
}

double sdm_limit(const StabilityProblem& problem, double rpm) {
  LobeOptions o;
  o.rpms = {rpm};
  return lobes_sdm(problem, o).front().critical_depth_m;
}

// sdm's critical depth for the case's cut(s): for a stable case the smaller over a speed change's
// two speeds and a corner's two legs.
double case_limit(const Plan& p, bool with_entry) {
  const Scenario sc = parse_scenario(scenario_text(p, 0.001), "control case");
  StabilityProblem problem = sc.straight_cut();
  double limit = sdm_limit(problem, p.rpm);
  if (p.unstable || !with_entry) return limit;  // unstable from the onset on: the first speed's, the first leg's
  // Stable through the entry too (with_entry): while the disc enters (its centre at xc from the first contact
  // to the face) the teeth cut where R cos(phi) >= -xc, within the band: an engagement of its
  // own, whose critical depth may lie below the full one's.
  {
    const double ae = 2.0 * kR * p.immersion;
    const double beta = std::asin(std::clamp(1.0 - ae / kR, -1.0, 1.0));
    const double first = ae >= kR ? -kR : -std::sqrt(2.0 * kR * ae - ae * ae);
    for (int k = 1; k < 8; ++k) {
      const double xc = first * (1.0 - k / 8.0);
      const double alpha = std::acos(std::clamp(-xc / kR, -1.0, 1.0));
      Engagement e;
      if (p.immersion >= 1.0) {
        e.entry = -alpha;
        e.exit = alpha;
      } else if (p.down) {
        e.entry = std::max(-alpha, beta);
        e.exit = std::min(alpha, std::numbers::pi - beta);
      } else {
        e.entry = std::max(-alpha, -std::numbers::pi + beta);
        e.exit = std::min(alpha, -beta);
      }
      if (!(e.exit > e.entry + 1e-3)) continue;
      LobeOptions o;
      o.rpms = {p.rpm};
      o.engagement = e;
      limit = std::min(limit, lobes_sdm(problem, o).front().critical_depth_m);
    }
  }
  if (p.event == "speed") limit = std::min(limit, sdm_limit(problem, 1.2 * p.rpm));
  if (p.event == "corner") {
    // The second leg: a slot along +y (the same engagement, the other direction).
    LobeOptions o;
    o.rpms = {p.rpm};
    Engagement e;
    e.feed_angle = std::numbers::pi / 2.0;
    o.engagement = e;
    limit = std::min(limit, lobes_sdm(problem, o).front().critical_depth_m);
  }
  return limit;
}

Plan plan(int i) {
  Plan p;
  p.index = i;
  p.unstable = i % 2 == 1;
  p.event = kEvents[(i / 2) % kEventCount];
  p.modes = 1 + (((i / 2) % 2) ^ ((i / (2 * kEventCount)) % 2));
  const int h = i + 1;
  p.mode_hz = 50.0 * std::pow(60.0, halton(h, 2));
  p.damping = 0.005 * std::pow(20.0, halton(h, 3));
  p.teeth = 1 + std::min(9, static_cast<int>(10.0 * halton(h, 5)));
  p.immersion = 0.05 * std::pow(20.0, halton(h, 7));
  if (p.immersion > 0.9 || p.event == "corner") p.immersion = 1.0;
  p.down = halton(h, 11) >= 0.5;
  p.ratio = 0.05 * std::pow(60.0, halton(h, 13));
  const double u = halton(h, 17);
  p.fraction = p.unstable ? 1.1 + 0.5 * u : 0.3 + 0.6 * u;
  p.rpm = std::clamp(p.ratio * p.mode_hz * 60.0 / p.teeth, 60.0, 60000.0);
  p.ratio = p.rpm * p.teeth / 60.0 / p.mode_hz;
  return p;
}

ControlCase make_case(Plan p) {
  // The stiffness that puts zoa's absolute minimum depth at kMinDepth (the critical depth scales
  // with it), then sdm's depth at the case's speed.
  p.stiffness = 1e7;
  {
    const Scenario sc = parse_scenario(scenario_text(p, 0.001), "control case");
    p.stiffness *= kMinDepth / zoa_minimum_depth(sc.straight_cut());
  }
  double limit = case_limit(p, false);
  // A speed in a lobe's pocket (more than 4 times the minimum depth) instead: a nearby speed; there
  // the deep cut's forced vibration takes the tool out of the cut, outside the linear theory the
  // labels come from.
  for (int tries = 0; tries < 40 && !(limit < 4.0 * kMinDepth); ++tries) {
    p.rpm *= 0.93;
    p.ratio = p.rpm * p.teeth / 60.0 / p.mode_hz;
    limit = case_limit(p, false);
  }
  limit = case_limit(p, true);
  ControlCase c;
  c.index = p.index;
  c.id = fmt::format("c{:02}", p.index);
  c.event = p.event;
  c.unstable = p.unstable;
  c.fraction = p.fraction;
  c.limit_m = limit;
  c.depth_m = p.fraction * limit;
  c.mode_hz = p.mode_hz;
  c.teeth = p.teeth;
  c.tooth_hz = p.rpm * p.teeth / 60.0;
  c.immersion = p.immersion;
  c.down = p.down;
  c.modes = p.modes;
  c.damping = p.damping;
  const Kinematics k = kinematics(p);
  c.onset_s = k.onset;
  c.bound_s = k.bound;
  c.duration_s = k.duration;
  c.fz_m = k.fz;
  // The event within the cut at full engagement (stable cases; an unstable exit is at the end).
  c.event_s = c.event == "entry" || c.event == "runout" || c.event == "helix" || (c.unstable && c.event == "exit")
                  ? -1.0
                  : k.event_t;
  c.toml = scenario_text(p, c.depth_m);
  {
    // sdm's growth of the cut as made (per second: ln |mu| over the tooth period) and frequency.
    const Scenario sc = parse_scenario(c.toml, "control case");
    const StabilityProblem problem = sc.straight_cut();
    double w = 0.0;
    const double mu = sdm_spectral_radius(problem, p.rpm, c.depth_m, sdm_default_intervals(problem, p.rpm), &w);
    c.sdm_growth_per_s = std::log(mu) * c.tooth_hz;
    c.sdm_frequency_hz = w / (2.0 * std::numbers::pi);
  }
  c.what = fmt::format("{} mode{} {:.0f} Hz zeta {:.3f}, N {}, {:.0f} % {}, {:.0f} rpm (tooth/mode {:.2f}), {} {:.2f} of sdm's {:.2f} mm",
                       p.modes == 2 ? "x/y" : "x", p.modes == 2 ? "s" : "", p.mode_hz, p.damping, p.teeth,
                       100.0 * p.immersion, p.immersion >= 1.0 ? "slot" : (p.down ? "down" : "up"), p.rpm, p.ratio,
                       p.event, p.fraction, 1e3 * limit);
  return c;
}

}  // namespace

std::vector<ControlCase> control_cases(int count) {
  std::vector<ControlCase> cases(static_cast<std::size_t>(std::max(0, count)));
  parallel_for(cases.size(), default_jobs(), [&](std::size_t i) { cases[i] = make_case(plan(static_cast<int>(i))); });
  return cases;
}

int ControlReport::false_flags() const noexcept {
  return static_cast<int>(std::count_if(results.begin(), results.end(), [](const ControlResult& r) {
    return !r.c.unstable && r.rises > 0;
  }));
}

int ControlReport::missed() const noexcept {
  return static_cast<int>(std::count_if(results.begin(), results.end(), [](const ControlResult& r) {
    return r.c.unstable && !r.pass;
  }));
}

std::vector<ControlCase> select_control_cases(int count, const std::vector<std::string>& only) {
  std::vector<ControlCase> cases = control_cases(count);
  for (const std::string& id : only) {
    if (std::none_of(cases.begin(), cases.end(), [&](const ControlCase& c) { return c.id == id; })) {
      throw ConfigError(fmt::format("--only {}: no such case; the matrix's first {} cases are c00 to c{:02} (--cases)", id,
                                    cases.size(), cases.size() - 1));
    }
  }
  if (!only.empty()) {
    std::erase_if(cases, [&](const ControlCase& c) { return std::find(only.begin(), only.end(), c.id) == only.end(); });
  }
  return cases;
}

ControlReport validate_control(const ControlOptions& options) {
  const std::vector<ControlCase> cases = select_control_cases(options.count, options.only);
  ControlReport rep;
  rep.results.resize(cases.size());
  parallel_for(
      cases.size(), options.jobs,
      [&](std::size_t i) {
        ControlResult& r = rep.results[i];
        r.c = cases[i];
        const auto t0 = std::chrono::steady_clock::now();
        const Scenario sc = parse_scenario(r.c.toml, r.c.id);
        const RunResult run_result = run(sc);
        r.cpu_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        r.first_flag_s = run_result.summary.online.first_flag_s;
        r.rises = run_result.summary.online.rises;
        r.flagged_s = run_result.summary.online.flagged_s;
        // The offline time-domain criterion (analysis::detect_chatter) over the cut at full
        // engagement before the case's event (after the onset to the end for an entry, runout, a
        // helix, an unstable exit): whether the simulated cut chatters, independent of sdm.
        const double t_end = r.c.event_s > 0.0 ? r.c.event_s : r.c.duration_s;
        std::size_t b = 0, e = 0;
        for (std::size_t n = 0; n < run_result.samples.size(); ++n) {
          if (run_result.samples[n].t < r.c.onset_s) b = n + 1;
          if (run_result.samples[n].t < t_end) e = n + 1;
        }
        const ChatterResult v = detect_chatter(run_result.samples, b, std::max(b, e), 1.0 / r.c.tooth_hz, r.c.fz_m);
        r.verdict = !v.decided || v.undecided ? "undecided" : (v.stable ? "stable" : "chatter");
        if (r.c.unstable) {
          r.delay_s = r.first_flag_s - r.c.onset_s;
          r.pass = r.first_flag_s >= 0.0 && r.delay_s <= r.c.bound_s;
        } else {
          r.pass = r.rises == 0;
        }
      },
      options.progress);
  return rep;
}

void write_control_report(const ControlReport& report, const std::string& dir) {
  make_directories(dir);
  std::string csv =
      "id,event,unstable,modes,mode_hz,damping,teeth,immersion,down,tooth_hz,ratio,limit_mm,depth_mm,fraction,"
      "sdm_growth_per_s,sdm_frequency_hz,onset_s,bound_s,first_flag_s,delay_s,rises,pass,verdict\n";
  nlohmann::json cases = nlohmann::json::array();
  std::string table = "| case | set-up | verdict | flag | pass |\n|---|---|---|---|---|\n";
  for (const ControlResult& r : report.results) {
    const ControlCase& c = r.c;
    csv += fmt::format("{},{},{},{},{:.6g},{:.6g},{},{:.6g},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.4f},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{},{},{}\n",
                       c.id, c.event, c.unstable ? 1 : 0, c.modes, c.mode_hz, c.damping, c.teeth, c.immersion,
                       c.down ? 1 : 0, c.tooth_hz, c.tooth_hz / c.mode_hz, 1e3 * c.limit_m, 1e3 * c.depth_m,
                       c.fraction, c.sdm_growth_per_s, c.sdm_frequency_hz, c.onset_s, c.bound_s, r.first_flag_s, r.delay_s, r.rises, r.pass ? 1 : 0,
                       r.verdict);
    cases.push_back({{"id", c.id}, {"event", c.event}, {"unstable", c.unstable}, {"what", c.what},
                     {"fraction", c.fraction}, {"limit_m", c.limit_m},
                     {"sdm_growth_per_s", c.sdm_growth_per_s}, {"sdm_frequency_hz", c.sdm_frequency_hz}, {"onset_s", c.onset_s},
                     {"bound_s", c.bound_s}, {"first_flag_s", r.first_flag_s}, {"rises", r.rises},
                     {"delay_s", r.delay_s}, {"pass", r.pass}, {"verdict", r.verdict}});
    const std::string flag =
        r.first_flag_s < 0.0 ? "never"
                             : fmt::format("{:.3f} s{}", r.first_flag_s,
                                           c.unstable ? fmt::format(" (onset {:+.3f} s, bound {:.2f} s)", r.delay_s, c.bound_s)
                                                      : fmt::format(", {} rise{}", r.rises, r.rises == 1 ? "" : "s"));
    table += fmt::format("| {} | {} | sdm {}; time domain {} | {} | {} |\n", c.id, c.what,
                         c.unstable ? "unstable" : "stable", r.verdict, flag, r.pass ? "yes" : "**no**");
  }
  write_file(dir + "/control.csv", csv);
  nlohmann::json j = {{"cases", cases},
                      {"false_flags", report.false_flags()},
                      {"missed", report.missed()},
                      {"pass", report.pass()}};
  write_file(dir + "/control.json", j.dump(2) + "\n");
  write_file(dir + "/report.md",
             fmt::format("# The online chatter detector over a matrix of set-ups\n\n"
                         "Stable cases (at most 90 % of sdm's critical depth) must never raise the flag; unstable "
                         "ones (at least 110 %) must raise it within max(1 s, 20 tooth periods) of the onset. "
                         "{} cases: {} false flags, {} missed.\n\n{}\n![the matrix](control.png)\n",
                         report.results.size(), report.false_flags(), report.missed(), table));
}

}  // namespace dexelmill::analysis
