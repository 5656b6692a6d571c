#include "dexelmill/validation/realtime.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fmt/format.h>
#include <sstream>
#include <nlohmann/json.hpp>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include "dexelmill/validation/baseline.hpp"
#include "dexelmill/validation/error_metrics.hpp"
#include "dexelmill/validation/exact.hpp"
#include "dexelmill/analysis/output.hpp"
#include "dexelmill/analysis/parallel.hpp"
#include "dexelmill/analysis/run.hpp"
#include "dexelmill/config/scenario.hpp"
#include "dexelmill/simulator.hpp"
#include "dexelmill/status.hpp"

namespace dexelmill::analysis {

namespace {

double now_s() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(std::floor(q * (v.size() - 1) + 0.5)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

double wrap_pi(double a) { return a - 2.0 * kPi * std::floor((a + kPi) / (2.0 * kPi)); }

}  // namespace

Scenario table3_scenario(int teeth, double dt, double rpm, double duration) {
  Scenario sc = table1_scenario();
  sc.source = fmt::format("<Table 3: N={}, dt={:g} s, {:g} rpm>", teeth, dt, rpm);
  sc.model.tool.teeth = teeth;
  sc.model.dt = dt;
  sc.rpm = rpm;
  sc.feed = 0.02;
  sc.model.workpiece.x_end = std::max(0.2, 0.02 * duration + 0.05);
  sc.duration = duration;
  return sc;
}

Scenario table3_general_scenario(int teeth, double dt, double rpm, double duration) {
  Scenario sc = table3_scenario(teeth, dt, rpm, duration);
  sc.source = fmt::format("<Table 3, general workpiece: N={}, dt={:g} s, {:g} rpm>", teeth, dt, rpm);
  WorkpieceParams& w = sc.model.workpiece;  // its rectangle, as lines
  w.general = true;
  w.spacing = sc.model.tool.radius / kDefaultSpacingPerRadius;
  sc.validate();
  return sc;
}

std::vector<RtfCell> table3_cells() {
  // The paper's Table 3 (Intel i7-8750H): RTF and dexel count after 10 s.
  const double speeds[7] = {100, 200, 500, 1000, 2000, 5000, 10000};
  const double rtf[4][7] = {{0.1, 0.08, 0.08, 0.1, 0.14, 0.3, 0.53},
                            {0.24, 0.2, 0.2, 0.27, 0.39, 0.82, 1.46},
                            {1.02, 0.63, 0.41, 0.33, 0.32, 0.43, 0.63},
                            {2.77, 1.84, 1.26, 1.04, 0.89, 1.21, 1.96}};
  const int dexels[4][7] = {{505, 319, 218, 205, 202, 200, 200},
                            {487, 316, 217, 205, 202, 201, 200},
                            {1826, 984, 488, 315, 228, 205, 202},
                            {1725, 957, 484, 323, 228, 205, 202}};
  std::vector<RtfCell> cells;
  for (int block = 0; block < 4; ++block) {
    for (int s = 0; s < 7; ++s) {
      RtfCell c;
      c.dt = block < 2 ? 1e-3 : 2e-4;
      c.teeth = block % 2 == 0 ? 2 : 10;
      c.rpm = speeds[s];
      c.paper_rtf = rtf[block][s];
      c.paper_dexels = dexels[block][s];
      cells.push_back(c);
    }
  }
  return cells;
}

namespace {

// RTF of a scenario's plain loop: thread CPU time over simulated time, the median of kRtfRuns
// runs (the machine is shared; the runs are short), its range, and the last run's output. Halting
// flags of the first run in *halted.
struct TimedRuns {
  double median = 0.0, min = 0.0, max = 0.0;
  Output out;
  std::uint32_t halted = 0;
};
TimedRuns timed_runs(const Scenario& sc) {
  TimedRuns t;
  Simulator sim(sc.model);
  std::vector<double> runs;
  const std::size_t n = sc.cycles();
  const double dt = sc.model.cycle_time();
  for (int run = 0; run < kRtfRuns; ++run) {
    sim.reset();
    const double cpu0 = thread_cpu_seconds();
    for (std::size_t i = 0; i <= n; ++i) sim.update(sc.input_at(static_cast<double>(i) * dt), t.out);
    runs.push_back((thread_cpu_seconds() - cpu0) / t.out.t);
    if (run == 0) t.halted = t.out.flags & flag::halting;
  }
  t.median = quantile(runs, 0.5);
  t.min = *std::min_element(runs.begin(), runs.end());
  t.max = *std::max_element(runs.begin(), runs.end());
  return t;
}

// Wall time of each update (a second run with a clock reading around every call): the median.
std::vector<double> step_times(const Scenario& sc) {
  Simulator sim(sc.model);
  Output out;
  const std::size_t n = sc.cycles();
  std::vector<double> step_time(n + 1);
  for (std::size_t i = 0; i <= n; ++i) {
    const Input in = sc.input_at(static_cast<double>(i) * sc.model.cycle_time());
    const double t0 = now_s();
    sim.update(in, out);
    step_time[i] = now_s() - t0;
  }
  return step_time;
}

}  // namespace

std::vector<RtfCell> bench_rtf(double duration, bool with_baseline, const std::function<void(double)>& progress,
                               bool with_general) {
  auto cells = table3_cells();
  for (std::size_t k = 0; k < cells.size(); ++k) {
    RtfCell& c = cells[k];
    const Scenario sc = table3_scenario(c.teeth, c.dt, c.rpm, duration);
    const std::size_t n = sc.cycles();
    const TimedRuns single = timed_runs(sc);
    c.rtf = single.median;
    c.rtf_min = single.min;
    c.rtf_max = single.max;
    c.dexels = single.out.dexels;
    const std::vector<double> step_time = step_times(sc);
    c.median_step_s = quantile(step_time, 0.5);
    c.p99_step_s = quantile(step_time, 0.99);
    c.max_step_s = *std::max_element(step_time.begin(), step_time.end());
    if (with_general) {
      const Scenario gsc = table3_general_scenario(c.teeth, c.dt, c.rpm, duration);
      const TimedRuns general = timed_runs(gsc);
      c.general_halted = general.halted;
      c.general_lines = general.out.dexels;
      if (general.halted == 0) {
        c.general_rtf = general.median;
        c.general_median_step_s = quantile(step_times(gsc), 0.5);
      }
    }
    if (with_baseline) {
      BaselineSimulator base(sc);
      const double b0 = thread_cpu_seconds();
      for (std::size_t i = 0; i <= n; ++i) {
        const Input in = sc.input_at(static_cast<double>(i) * c.dt);
        base.step({in.u_x, in.u_y});
      }
      c.baseline_rtf = (thread_cpu_seconds() - b0) / single.out.t;
      c.baseline_dexels = static_cast<unsigned>(base.dexels());
    }
    if (progress) progress(static_cast<double>(k + 1) / cells.size());
  }
  return cells;
}

static std::string halting_names(std::uint32_t flags) {
  std::string s;
  for (const FlagText& f : flag_texts()) {
    if (flags & f.bit) s += (s.empty() ? "" : ", ") + std::string(f.name);
  }
  return s;
}

std::string rtf_table(const std::vector<RtfCell>& cells) {
  std::string md =
      "| N | dt (ms) | rpm | dexels (paper) | RTF | paper RTF | median step (us) | baseline RTF | general RTF | "
      "general / single |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : cells) {
    md += fmt::format("| {} | {:g} | {:g} | {} ({}) | {:.5f} | {:g} | {:.2f} | {} | {} | {} |\n", c.teeth, c.dt * 1e3,
                      c.rpm, c.dexels, c.paper_dexels, c.rtf, c.paper_rtf, c.median_step_s * 1e6,
                      c.baseline_rtf > 0 ? fmt::format("{:.5f}", c.baseline_rtf) : std::string("-"),
                      c.general_halted != 0 ? "halts: " + halting_names(c.general_halted)
                      : c.general_rtf > 0   ? fmt::format("{:.5f}", c.general_rtf)
                                            : std::string("-"),
                      c.general_ratio() > 0 ? fmt::format("{:.2f}", c.general_ratio()) : std::string("-"));
  }
  return md;
}

void write_rtf_report(const std::vector<RtfCell>& cells, double duration, const std::string& dir) {
  make_directories(dir);
  nlohmann::json j;
  j["duration_s"] = duration;
  double worst = 0.0;
  for (const auto& c : cells) {
    worst = std::max(worst, c.rtf);
    j["cells"].push_back({{"teeth", c.teeth}, {"dt_s", c.dt}, {"rpm", c.rpm}, {"rtf", c.rtf},
                          {"rtf_runs", kRtfRuns}, {"rtf_min", c.rtf_min}, {"rtf_max", c.rtf_max},
                          {"dexels", c.dexels}, {"median_step_s", c.median_step_s},
                          {"p99_step_s", c.p99_step_s}, {"max_step_s", c.max_step_s},
                          {"paper_rtf", c.paper_rtf}, {"paper_dexels", c.paper_dexels},
                          {"baseline_rtf", c.baseline_rtf}, {"baseline_dexels", c.baseline_dexels},
                          {"general_rtf", c.general_rtf}, {"general_lines", c.general_lines},
                          {"general_median_step_s", c.general_median_step_s},
                          {"general_halted", halting_names(c.general_halted)},
                          {"general_ratio", c.general_ratio()}});
  }
  j["worst_rtf"] = worst;
  write_file(dir + "/rtf.json", j.dump(1) + "\n");
  std::ostringstream md;
  md << fmt::format("# Real-time factor: the paper's Table 3\n\nGenerated by `dexelmill bench rtf`: "
                    "{:g} s simulated per cell, full slot, v_x = 0.02 m/s, 200 initial dexels over "
                    "0.1 m, the default `arc` scheme, one core. RTF = thread CPU time / simulated "
                    "time, the median of {} runs (their range in `rtf.json`). Step times are "
                    "wall-clock times of one `update` (median, 99th percentile, maximum; the "
                    "maximum includes any preemption by the machine). "
                    "`baseline` is a straightforward sorted-array implementation of the paper "
                    "(fresh binary searches, chords, Eq. 4 per dexel). Worst cell: RTF {:.4f}.\n\n",
                    duration, kRtfRuns, worst);
  md << "`general RTF` is the same cell on the general workpiece (workpiece.model = \"general\": lines "
        "along x and along y at R / 50, several intervals each), `general / single` the ratio of the two "
        "RTFs; a cell whose general run halts (the flag named) is not timed.\n\n";
  md << rtf_table(cells);
  md << "\nStep times of the paper's field, 99th percentile and maximum (us):\n\n| N | dt (ms) | rpm | p99 | max |\n"
        "|---|---|---|---|---|\n";
  for (const auto& c : cells) {
    md << fmt::format("| {} | {:g} | {:g} | {:.2f} | {:.1f} |\n", c.teeth, c.dt * 1e3, c.rpm, c.p99_step_s * 1e6,
                      c.max_step_s * 1e6);
  }
  md << "\nWhere the time goes (cachegrind and perf, N = 10, 0.2 ms, 10000 rpm, the worst cell): "
        "per tooth and step, the sweep over the dexels the edge passed (one walk from the dexel "
        "index the tooth saw last step: no search), the boundary at the edge (two neighbouring "
        "surfaces in evaluation form, one square root each) and, per dexel the edge crosses, one "
        "square root, a short arcsine series and the cut record; at 10000 rpm about 16 dexels are "
        "cut per step, which is why the cell is the worst. The per-tooth path is inlined into the "
        "step and compiled for x86-64-v3 where the CPU has it (about 10 %). What no longer costs: "
        "call overhead per tooth (a fifth of a step before inlining), a sine and cosine per step "
        "(the pair is turned while the speed holds), copying the last output, errno checks on "
        "square roots, divisions per crossed dexel.\n\n"
        "Plot: `rtf.png`.\n";
  write_file(dir + "/report.md", md.str());
}

std::vector<SubstepPoint> validate_substeps(double cycle, double max_angle_deg, unsigned jobs,
                                            const std::function<void(double)>& progress) {
  struct Variant {
    std::string name;
    Scheme scheme;
    double angle_deg;  // 0: one step per cycle
  };
  const std::vector<Variant> variants = {
      {fmt::format("arc, <= {:g} deg per step", max_angle_deg), Scheme::arc, max_angle_deg},
      {fmt::format("paper, <= {:g} deg per step", max_angle_deg), Scheme::paper, max_angle_deg},
      {"arc, 1 step per cycle", Scheme::arc, 0.0},
      {"paper, 1 step per cycle", Scheme::paper, 0.0}};
  std::vector<double> speeds;
  for (double rpm = 1000; rpm <= 20000 + 1e-9; rpm += 1000) speeds.push_back(rpm);
  std::vector<SubstepPoint> out(speeds.size() * variants.size());
  parallel_for(out.size(), jobs, [&](std::size_t k) {
    const Variant& v = variants[k % variants.size()];
    const double rpm = speeds[k / variants.size()];
    Scenario sc = table1_scenario();
    sc.model.dt = cycle;
    sc.model.scheme = v.scheme;
    sc.model.max_angle_per_step = v.angle_deg * kPi / 180.0;
    sc.model.max_substeps = 1000;
    sc.rpm = rpm;
    sc.feed = 0.02;
    const double rev = 60.0 / rpm;
    sc.duration = (sc.model.tool.radius + sc.feed * rev) / sc.feed + 3.0 * rev;
    Simulator sim(sc.model);
    std::vector<StepRecord> log(static_cast<std::size_t>(sc.model.steps_per_cycle_limit()));
    sim.set_step_log(log.data(), log.size());
    ExactSlot ex{Tool::compile(sc.model.tool), sc.model.cutting, sc.depth, sc.feed, rpm};
    const double x_in = sc.model.workpiece.x_begin + sc.feed * rev;
    std::vector<Vec2> simulated, exact;
    Output o;
    double substeps = 0.0;
    const double cpu0 = thread_cpu_seconds();
    const std::size_t cycles = sc.cycles();
    for (std::size_t i = 0; i <= cycles; ++i) {
      const Input in = sc.input_at(static_cast<double>(i) * cycle);
      sim.update(in, o);
      substeps += o.steps_in_cycle;
      if (o.x < x_in || o.t > sc.duration - 0.5 * rev) continue;  // steady window, whole turns
      for (std::uint32_t s = 0; s < o.steps_in_cycle; ++s) {
        if (std::abs(wrap_pi(log[s].spindle_angle)) > 0.5 * kPi) continue;
        simulated.push_back({log[s].fx, log[s].fy});
        exact.push_back(ex.force(log[s].spindle_angle));
      }
    }
    const double cpu = thread_cpu_seconds() - cpu0;
    const ForceError e = force_error(simulated, exact);
    out[k] = {rpm, v.name, e.e_max_percent, e.e_mean_percent, cpu / o.t, substeps / static_cast<double>(cycles)};
  }, progress);
  return out;
}

void write_substeps_report(const std::vector<SubstepPoint>& points, double cycle, double max_angle_deg,
                           const std::string& dir) {
  make_directories(dir);
  nlohmann::json j;
  j["cycle_s"] = cycle;
  j["max_angle_per_step_deg"] = max_angle_deg;
  j["paper_limit_rpm_at_1ms"] = 1800;
  for (const auto& p : points) {
    j["points"].push_back({{"rpm", p.rpm}, {"variant", p.variant}, {"e_max_percent", p.e_max_percent},
                           {"e_mean_percent", p.e_mean_percent}, {"rtf", p.rtf}, {"mean_substeps", p.mean_substeps}});
  }
  write_file(dir + "/substeps.json", j.dump(1) + "\n");
  std::ostringstream md;
  md << fmt::format("# Substeps at a fixed {:g} ms cycle\n\nGenerated by `dexelmill validate substeps`. "
                    "N = 1, v_x = 0.02 m/s (the Fig. 9 set-up); the CNC exchanges positions once per "
                    "cycle and the simulator runs as many process steps per cycle as keep the spindle "
                    "turn per step at or below {:g} deg (`simulation.max_angle_per_step_deg`), with the "
                    "commanded position interpolated. Errors (Eq. 16-17) over the process steps, the "
                    "force history the structure sees. The paper's limit for one 1 ms step: about 1800 "
                    "rpm (Fig. 9).\n\n| rpm | variant | steps per cycle | E_max % | E_mean % | RTF |\n|---|---|---|---|---|---|\n",
                    cycle * 1e3, max_angle_deg);
  for (const auto& p : points) {
    md << fmt::format("| {:g} | {} | {:.1f} | {:.2f} | {:.2f} | {:.4f} |\n", p.rpm, p.variant,
                      p.mean_substeps, p.e_max_percent, p.e_mean_percent, p.rtf);
  }
  md << "\nPlot: `substeps.png`.\n";
  write_file(dir + "/report.md", md.str());
}

double parse_duration(const std::string& text, const char* what) {
  std::size_t pos = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &pos);
  } catch (...) {
    throw ConfigError(fmt::format("{} = \"{}\": expected a time such as 1ms, 250us or 10s", what, text));
  }
  const std::string unit = text.substr(pos);
  double scale = 1.0;
  if (unit == "" || unit == "s") scale = 1.0;
  else if (unit == "ms") scale = 1e-3;
  else if (unit == "us") scale = 1e-6;
  else throw ConfigError(fmt::format("{} = \"{}\": unknown unit \"{}\" (use s, ms or us)", what, text, unit));
  // To whole nanoseconds, so that "10us" is the same number as 1e-5 (10 * 1e-6 is not).
  v = std::round(v * scale * 1e9) / 1e9;
  if (!std::isfinite(v) || v <= 0.0) throw ConfigError(fmt::format("{} = \"{}\" must be a positive time", what, text));
  return v;
}

RtReport run_fixed_cycle(const Scenario& sc, const RtOptions& opt) {
  RtReport rep;
  Simulator sim(sc.model);
  const std::size_t n = static_cast<std::size_t>(std::llround(opt.duration / opt.cycle));
  rep.cycles = n;
  rep.compute_s.assign(n, 0.0);  // all memory before the loop
  rep.latency_s.assign(n, 0.0);
  rep.memory_locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  sched_param sp{};
  sp.sched_priority = opt.priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  rep.realtime_scheduling = rc == 0;
  rep.scheduling_note = rc == 0 ? fmt::format("SCHED_FIFO priority {}", opt.priority)
                                : fmt::format("SCHED_FIFO refused ({}): running SCHED_OTHER", std::strerror(rc));
  Output out;
  sim.update(sc.input_at(0.0), out);  // place the tool
  const long period_ns = static_cast<long>(std::llround(opt.cycle * 1e9));
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  auto advance = [&](timespec& t) {
    t.tv_nsec += period_ns;
    while (t.tv_nsec >= 1000000000L) {
      t.tv_nsec -= 1000000000L;
      ++t.tv_sec;
    }
  };
  for (std::size_t i = 0; i < n; ++i) {
    advance(next);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR) {
    }
    const double deadline = static_cast<double>(next.tv_sec) + 1e-9 * static_cast<double>(next.tv_nsec);
    const double woke = now_s();
    sim.update(sc.input_at(static_cast<double>(i + 1) * opt.cycle), out);
    const double done = now_s();
    rep.latency_s[i] = woke - deadline;
    rep.compute_s[i] = done - woke;
    rep.flags |= out.flags;
    if (rep.compute_s[i] > opt.cycle) ++rep.missed_by_compute;
    else if (done > deadline + opt.cycle) ++rep.missed_by_wakeup;
  }
  if (rep.realtime_scheduling) {
    sp.sched_priority = 0;
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
  }
  if (rep.memory_locked) munlockall();
  rep.dexels_final = out.dexels;
  rep.compute_median_s = quantile(rep.compute_s, 0.5);
  rep.compute_p99_s = quantile(rep.compute_s, 0.99);
  rep.compute_p999_s = quantile(rep.compute_s, 0.999);
  rep.compute_max_s = n ? *std::max_element(rep.compute_s.begin(), rep.compute_s.end()) : 0.0;
  rep.latency_median_s = quantile(rep.latency_s, 0.5);
  rep.latency_p99_s = quantile(rep.latency_s, 0.99);
  rep.latency_p999_s = quantile(rep.latency_s, 0.999);
  rep.latency_max_s = n ? *std::max_element(rep.latency_s.begin(), rep.latency_s.end()) : 0.0;
  return rep;
}

void write_rt_report(const RtReport& r, const Scenario& sc, const RtOptions& opt, const std::string& dir) {
  make_directories(dir);
  nlohmann::json j;
  j["scenario"] = sc.source;
  j["cycle_s"] = opt.cycle;
  j["duration_s"] = opt.duration;
  j["cycles"] = r.cycles;
  j["memory_locked"] = r.memory_locked;
  j["realtime_scheduling"] = r.realtime_scheduling;
  j["scheduling"] = r.scheduling_note;
  j["compute_s"] = {{"median", r.compute_median_s}, {"p99", r.compute_p99_s}, {"p999", r.compute_p999_s}, {"max", r.compute_max_s}};
  j["wakeup_latency_s"] = {{"median", r.latency_median_s}, {"p99", r.latency_p99_s}, {"p999", r.latency_p999_s}, {"max", r.latency_max_s}};
  j["missed_deadlines_by_compute"] = r.missed_by_compute;
  j["missed_deadlines_by_wakeup"] = r.missed_by_wakeup;
  j["dexels_final"] = r.dexels_final;
  j["flags"] = flag_names(r.flags);
  write_file(dir + "/rt.json", j.dump(1) + "\n");
  OutputFile csv(dir + "/cycles.csv");
  csv.write("cycle,compute_s,wakeup_latency_s\n");
  for (std::size_t i = 0; i < r.cycles; ++i) csv.write(fmt::format("{},{:.9g},{:.9g}\n", i, r.compute_s[i], r.latency_s[i]));
  csv.commit();
}

}  // namespace dexelmill::analysis
