// dexelmill bench rtf | dexelmill rt SCENARIO --cycle 1ms --duration 10s
#include <algorithm>
#include <cmath>
#include <vector>
#include <fmt/format.h>

#include "commands.hpp"
#include "common.hpp"
#include "dexelmill/analysis/output.hpp"
#include "dexelmill/validation/realtime.hpp"
#include "dexelmill/analysis/run.hpp"
#include "dexelmill/config/scenario.hpp"

namespace dexelmill::cli {

void add_bench(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("bench", "Speed measurements");
  cmd->require_subcommand(1);
  auto* rtf = cmd->add_subcommand("rtf", "The paper's Table 3: real-time factor and dexel count of 28 cells");
  struct Args {
    std::string out = "out/bench-rtf";
    double duration = 10.0;
    bool no_baseline = false;
    bool no_general = false;
    bool no_plot = false;
    bool no_programmes = false;
  };
  auto a = std::make_shared<Args>();
  rtf->add_option("--out", a->out, "Output directory")->capture_default_str();
  rtf->add_flag("--no-programmes", a->no_programmes,
                "Skip the programmes (a pocket on the general workpiece, a helical-entry pocket and a ball-nose raster "
                "on the solid block)");
  rtf->add_option("--duration", a->duration, "Simulated seconds per cell (the paper: 10)")
      ->check(CLI::Range(0.01, 100.0))->capture_default_str();
  rtf->add_flag("--no-baseline", a->no_baseline, "Skip the straightforward sorted-array implementation");
  rtf->add_flag("--no-general", a->no_general, "Skip the general workpiece's run of each cell");
  rtf->add_flag("--no-plot", a->no_plot, "Do not draw rtf.png");
  rtf->callback([a, &exit_code] {
    const analysis::OutputDir out(a->out);
    Progress progress("bench rtf");
    const auto cells =
        analysis::bench_rtf(a->duration, !a->no_baseline, [&](double f) { progress(f); }, !a->no_general);
    analysis::write_rtf_report(cells, a->duration, a->out);
    double worst = 0.0;
    std::vector<double> ratios;
    for (const auto& c : cells) {
      worst = std::max(worst, c.rtf);
      std::string general;
      if (c.general_halted != 0) {
        general = ", general: halts (not timed)";
      } else if (c.general_rtf > 0.0) {
        general = fmt::format(", general RTF {:.5f} ({:.2f}x)", c.general_rtf, c.general_ratio());
        ratios.push_back(c.general_ratio());
      }
      fmt::print("N={:2d} dt={:4g} ms {:5g} rpm: RTF {:.5f} (paper {:4g}), dexels {:4d} (paper {:4d}), median step {:.2f} us{}{}\n",
                 c.teeth, c.dt * 1e3, c.rpm, c.rtf, c.paper_rtf, c.dexels, c.paper_dexels, c.median_step_s * 1e6,
                 c.baseline_rtf > 0 ? fmt::format(", baseline RTF {:.5f}", c.baseline_rtf) : std::string(), general);
    }
    fmt::print("worst cell RTF {:.5f}\n", worst);
    if (!ratios.empty()) {
      std::sort(ratios.begin(), ratios.end());
      fmt::print("general / single over {} timed cells: median {:.2f}, {:.2f} to {:.2f}\n", ratios.size(),
                 ratios[ratios.size() / 2], ratios.front(), ratios.back());
    }
    if (!a->no_programmes) {
      // Real programmes beside the cells: each run three times, the median's RTF (wall / simulated).
      struct Programme {
        const char* scenario;
        const char* gcode;
        const char* what;
      };
      const Programme programmes[] = {
          {"adapters/linuxcnc/hil.toml", "adapters/linuxcnc/gcode/pocket.ngc", "pocket, general workpiece"},
          {"examples/solid/block.toml", "examples/solid/helix_pocket.ngc",
           "helical entries on the solid block (issue 26's target: RTF 0.02)"},
          {"examples/solid/ball.toml", "examples/solid/ball_raster.ngc", "ball-nose raster on the solid block"},
      };
      std::string md = "\n## Programmes\n\n| programme | scenario | dt (ms) | RTF (median of 3) | runs |\n|---|---|---|---|---|\n";
      for (const Programme& p : programmes) {
        const Scenario sc = load_scenario(data_dir() + "/" + p.scenario,
                                          {"path.gcode=\"" + data_dir() + "/" + p.gcode + "\""});
        analysis::RunOptions ro;
        ro.record = false;
        std::vector<double> rtfs;
        for (int k = 0; k < 3; ++k) rtfs.push_back(analysis::run(sc, ro).summary.rtf);
        std::sort(rtfs.begin(), rtfs.end());
        fmt::print("{} on {} ({}, dt = {:g} ms): RTF {:.4f} (runs {:.4f} {:.4f} {:.4f})\n", p.gcode, p.scenario, p.what,
                   sc.model.dt * 1e3, rtfs[1], rtfs[0], rtfs[1], rtfs[2]);
        md += fmt::format("| {} | {} | {:g} | {:.4f} | {:.4f}, {:.4f}, {:.4f} |\n", p.gcode, p.scenario, sc.model.dt * 1e3,
                          rtfs[1], rtfs[0], rtfs[1], rtfs[2]);
      }
      analysis::write_file(a->out + "/programmes.md", md);
    }
    if (!a->no_plot) plot("plot_rtf.py", {a->out});
    fmt::print("wrote {}/rtf.json, {}/report.md{}\n", a->out, a->out,
               a->no_programmes ? "" : fmt::format(", {}/programmes.md", a->out));
    exit_code = 0;
  });
}

void add_rt(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("rt", "Run a scenario paced by the wall clock at a fixed cycle (absolute deadlines)");
  struct Args {
    std::string scenario;
    std::vector<std::string> sets;
    std::string cycle = "1ms";
    std::string duration = "10s";
    int priority = 80;
    std::string out = "out/rt";
    bool no_plot = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("scenario", a->scenario, "Scenario file (TOML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--set", a->sets, "Override a key: table.key=value, repeatable");
  cmd->add_option("--cycle", a->cycle, "Cycle time, e.g. 1ms (the scenario's step becomes cycle / substeps)")->capture_default_str();
  cmd->add_option("--duration", a->duration, "Wall-clock duration, e.g. 10s")->capture_default_str();
  cmd->add_option("--priority", a->priority, "SCHED_FIFO priority when allowed")->check(CLI::Range(1, 99))->capture_default_str();
  cmd->add_option("--out", a->out, "Output directory")->capture_default_str();
  cmd->add_flag("--no-plot", a->no_plot, "Do not draw rt.png");
  cmd->callback([a, &exit_code] {
    analysis::RtOptions opt;
    opt.cycle = analysis::parse_duration(a->cycle, "--cycle");
    opt.duration = analysis::parse_duration(a->duration, "--duration");
    opt.priority = a->priority;
    if (opt.cycle < 1e-5 || opt.cycle > 0.1) throw ConfigError(fmt::format("--cycle = {} is out of range: allowed 10us to 100ms", a->cycle));
    if (opt.duration / opt.cycle > 1e8) throw ConfigError("--duration / --cycle exceeds 1e8 cycles");
    Scenario sc = load_scenario(a->scenario, a->sets);
    sc.model.dt = opt.cycle / sc.model.substeps;
    sc.duration = opt.duration;
    sc.validate();
    const analysis::OutputDir out(a->out);
    fmt::print("running {} for {:g} s at a {:g} ms cycle ...\n", sc.source, opt.duration, opt.cycle * 1e3);
    const auto r = analysis::run_fixed_cycle(sc, opt);
    analysis::write_rt_report(r, sc, opt, a->out);
    fmt::print("{} cycles; memory {}; {}\n", r.cycles, r.memory_locked ? "locked" : "NOT locked (mlockall refused)", r.scheduling_note);
    fmt::print("compute per cycle: median {:.2f} us, p99 {:.2f} us, p99.9 {:.2f} us, max {:.2f} us\n",
               r.compute_median_s * 1e6, r.compute_p99_s * 1e6, r.compute_p999_s * 1e6, r.compute_max_s * 1e6);
    fmt::print("wake-up latency:   median {:.2f} us, p99 {:.2f} us, p99.9 {:.2f} us, max {:.2f} us\n",
               r.latency_median_s * 1e6, r.latency_p99_s * 1e6, r.latency_p999_s * 1e6, r.latency_max_s * 1e6);
    fmt::print("missed deadlines: {} by compute time, {} by late wake-up\n", r.missed_by_compute, r.missed_by_wakeup);
    if (!a->no_plot) plot("plot_rt.py", {a->out});
    fmt::print("wrote {}/rt.json, {}/cycles.csv\n", a->out, a->out);
    exit_code = r.missed_by_compute > 0 ? 3 : 0;
  });
}

}  // namespace dexelmill::cli
