// dexelmill validate static [--out DIR]
#include <fmt/format.h>

#include "commands.hpp"
#include "common.hpp"
#include "dexelmill/validation/control_validation.hpp"
#include "dexelmill/validation/dynamic_validation.hpp"
#include "dexelmill/analysis/output.hpp"
#include "dexelmill/analysis/parallel.hpp"
#include "dexelmill/validation/path_validation.hpp"
#include "dexelmill/validation/realtime.hpp"
#include "dexelmill/validation/static_validation.hpp"
#include "dexelmill/validation/tool_validation.hpp"

namespace dexelmill::cli {

void add_validate(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("validate", "Reproduce the paper's validation figures");
  cmd->require_subcommand(1);
  auto* st = cmd->add_subcommand("static", "Section 3.1: Eq. 14, Fig. 7-11 against the exact forces");
  struct Args {
    std::string out = "out/validate-static";
    unsigned jobs = analysis::default_jobs();
    double rpm_step = 100.0;
    bool no_plot = false;
  };
  auto args = std::make_shared<Args>();
  st->add_option("--out", args->out, "Output directory")->capture_default_str();
  st->add_option("--jobs", args->jobs, "Threads")->check(CLI::Range(1u, 256u))->capture_default_str();
  st->add_option("--rpm-step", args->rpm_step, "Speed step of the Fig. 9 sweep (rpm)")
      ->check(CLI::Range(10.0, 5000.0))->capture_default_str();
  st->add_flag("--no-plot", args->no_plot, "Do not draw the PNG plots");
  st->callback([args, &exit_code] {
    analysis::StaticOptions opt;
    opt.jobs = args->jobs;
    opt.rpm_step = args->rpm_step;
    const analysis::OutputDir out(args->out);
    Progress progress("validate static");
    opt.progress = [&progress](double f) { progress(f); };
    const auto rep = analysis::validate_static(opt);
    analysis::write_static_report(rep, args->out);
    for (const auto& e : rep.eq14) {
      fmt::print("Eq. 14 [{}]: F = ({:.2f}, {:.2f}) N, paper (-180, -300) N\n", to_string(e.scheme),
                 e.simulated.x, e.simulated.y);
    }
    for (const auto& l : rep.limits) {
      fmt::print("Fig. 9 dt = {:g} ms [{}]: usable up to {:g} rpm (paper: {:g} rpm)\n", l.dt * 1e3,
                 to_string(l.scheme), l.usable_up_to_rpm, l.paper_limit_rpm);
    }
    if (!args->no_plot) plot("plot_static.py", {args->out});
    fmt::print("wrote {}/static.json, {}/report.md\n", args->out, args->out);
    exit_code = 0;
  });

  auto* tr = cmd->add_subcommand("transient", "Section 3.2.2: Fig. 13/14, Table 2 at a = 10 mm and 30 mm");
  auto tr_out = std::make_shared<std::string>("out/validate-transient");
  auto tr_no_plot = std::make_shared<bool>(false);
  tr->add_option("--out", *tr_out, "Output directory")->capture_default_str();
  tr->add_flag("--no-plot", *tr_no_plot, "Do not draw the PNG plots");
  tr->callback([tr_out, tr_no_plot, &exit_code] {
    const analysis::OutputDir out(*tr_out);
    const auto cases = analysis::validate_transient(*tr_out);
    for (const auto& c : cases) {
      fmt::print("{}: {} ({}), chatter frequency {:.0f} rad/s, out of cut {:.1f} %\n", c.id,
                 c.summary.chatter.stable ? "stable" : "UNSTABLE", c.summary.chatter.reason,
                 c.summary.chatter.chatter_frequency_rad_s, 100.0 * c.summary.chatter.out_of_cut_fraction);
    }
    if (!*tr_no_plot) {
      const std::string& d = *tr_out;
      plot("plot_transient.py", {d + "/fig13_14.png", d + "/best_a10mm:Fig. 13: a = 10 mm (stable)",
                                 d + "/best_a30mm:Fig. 14: a = 30 mm (chatter)"});
    }
    fmt::print("wrote {}/transient.json, {}/report.md\n", *tr_out, *tr_out);
    exit_code = 0;
  });

  auto* ss = cmd->add_subcommand("substeps", "Force errors against spindle speed at a fixed 1 ms cycle with automatic substeps");
  struct SubArgs {
    std::string out = "out/validate-substeps";
    double angle = 3.0;
    unsigned jobs = analysis::default_jobs();
    bool no_plot = false;
  };
  auto sa = std::make_shared<SubArgs>();
  ss->add_option("--out", sa->out, "Output directory")->capture_default_str();
  ss->add_option("--max-angle-per-step-deg", sa->angle, "Largest spindle turn per process step (deg)")
      ->check(CLI::Range(0.1, 90.0))->capture_default_str();
  ss->add_option("--jobs", sa->jobs, "Threads")->check(CLI::Range(1u, 256u))->capture_default_str();
  ss->add_flag("--no-plot", sa->no_plot, "Do not draw substeps.png");
  ss->callback([sa, &exit_code] {
    const analysis::OutputDir out(sa->out);
    Progress progress("validate substeps");
    const auto pts = analysis::validate_substeps(1e-3, sa->angle, sa->jobs, [&](double f) { progress(f); });
    analysis::write_substeps_report(pts, 1e-3, sa->angle, sa->out);
    for (const auto& p : pts) {
      if (p.rpm == 20000) {
        fmt::print("20000 rpm, {}: E_max {:.2f} %, E_mean {:.2f} %, RTF {:.4f}\n", p.variant, p.e_max_percent,
                   p.e_mean_percent, p.rtf);
      }
    }
    if (!sa->no_plot) plot("plot_substeps.py", {sa->out});
    fmt::print("wrote {}/substeps.json, {}/report.md\n", sa->out, sa->out);
    exit_code = 0;
  });

  auto* pv = cmd->add_subcommand("paths", "The general workpiece: 12 feed directions, partial immersion, G2/G3, programmes against shapely");
  struct PathArgs {
    std::string out = "out/validate-paths";
    bool no_plot = false;
  };
  auto pa = std::make_shared<PathArgs>();
  pv->add_option("--out", pa->out, "Output directory")->capture_default_str();
  pv->add_flag("--no-plot", pa->no_plot, "Do not draw the PNG plots");
  pv->callback([pa, &exit_code] {
    const analysis::OutputDir out(pa->out);
    Progress progress("validate paths");
    analysis::PathOptions opt;
    opt.out = pa->out;
    opt.source_dir = data_dir();
    opt.progress = [&progress](double f) { progress(f); };
    const auto rep = analysis::validate_paths(opt);
    analysis::write_paths_report(rep, pa->out);
    std::string group;
    double worst = 0.0, bound = 0.0;
    int n = 0, failed = 0;
    const auto flush = [&] {
      if (n > 0) fmt::print("{:<11} {:2} cases, worst error {:.3f} % (bound {:g} %){}\n", group, n, worst, bound,
                            failed ? fmt::format(", {} FAILED", failed) : "");
    };
    for (const auto& c : rep.cases) {
      if (c.group != group) {
        flush();
        group = c.group;
        worst = 0.0;
        n = failed = 0;
      }
      ++n;
      failed += c.pass ? 0 : 1;
      if (c.error_percent / c.bound_percent >= worst / std::max(bound, 1e-300) || n == 1) {
        worst = c.error_percent;
        bound = c.bound_percent;
      }
      if (!c.pass) fmt::print("FAIL {}: {} ({:.3f} % >= {:g} %): {}\n", c.id, c.what, c.error_percent, c.bound_percent, c.detail);
    }
    flush();
    if (!pa->no_plot) plot("plot_paths.py", {pa->out});
    fmt::print("wrote {}/paths.json, {}/report.md\n", pa->out, pa->out);
    exit_code = rep.pass() ? 0 : 1;
  });

  auto* tv = cmd->add_subcommand("tool", "Real end mills: helix and slices, runout, Kienzle's law, 2.5D depth, stability with a helix");
  struct ToolArgs {
    std::string out = "out/validate-tool";
    unsigned jobs = analysis::default_jobs();
    bool no_plot = false;
  };
  auto ta = std::make_shared<ToolArgs>();
  tv->add_option("--out", ta->out, "Output directory")->capture_default_str();
  tv->add_option("--jobs", ta->jobs, "Threads (the stability case)")->check(CLI::Range(1u, 256u))->capture_default_str();
  tv->add_flag("--no-plot", ta->no_plot, "Do not draw the PNG plots");
  tv->callback([ta, &exit_code] {
    const analysis::OutputDir out(ta->out);
    Progress progress("validate tool");
    analysis::ToolOptions opt;
    opt.out = ta->out;
    opt.jobs = ta->jobs;
    opt.progress = [&progress](double f) { progress(f); };
    const auto rep = analysis::validate_tool(opt);
    analysis::write_tool_report(rep, ta->out);
    for (const auto& c : rep.cases) {
      fmt::print("{:<4} {:<9} {:<28} {:8.3f} % (bound {:.3g} %)\n", c.pass ? "ok" : "FAIL", c.group, c.id,
                 c.error_percent, c.bound_percent);
      if (!c.pass) fmt::print("     {}: {}\n", c.what, c.detail);
    }
    if (!ta->no_plot) plot("plot_tool.py", {ta->out});
    fmt::print("wrote {}/tool.json, {}/report.md\n", ta->out, ta->out);
    exit_code = rep.pass() ? 0 : 1;
  });

  auto* cv = cmd->add_subcommand("control", "The online chatter detector over a matrix of machines and cuts: no false flag, flags within bounds");
  struct ControlArgs {
    std::string out = "out/validate-control";
    unsigned jobs = analysis::default_jobs();
    int count = analysis::kControlMatrix;
    std::vector<std::string> only;
    std::string write;
    bool no_plot = false;
  };
  auto ca = std::make_shared<ControlArgs>();
  cv->add_option("--out", ca->out, "Output directory")->capture_default_str();
  cv->add_option("--jobs", ca->jobs, "Threads")->check(CLI::Range(1u, 256u))->capture_default_str();
  cv->add_option("--cases", ca->count, fmt::format("Cases of the matrix (the first {} take every event both ways on both structures)",
                                                   analysis::kControlReduced))
      ->check(CLI::Range(1, 1000))->capture_default_str();
  cv->add_option("--only", ca->only, "Run only these cases (ids such as c07)");
  cv->add_option("--write", ca->write, "Write each selected case's scenario file into this directory instead of running");
  cv->add_flag("--no-plot", ca->no_plot, "Do not draw control.png");
  cv->callback([ca, &exit_code] {
    if (!ca->write.empty()) {
      const auto cases = analysis::select_control_cases(ca->count, ca->only);
      analysis::make_directories(ca->write);
      for (const auto& c : cases) {
        analysis::write_file(ca->write + "/" + c.id + ".toml", c.toml);
        fmt::print("wrote {}/{}.toml: {}\n", ca->write, c.id, c.what);
      }
      exit_code = 0;
      return;
    }
    const analysis::OutputDir out(ca->out);
    Progress progress("validate control");
    analysis::ControlOptions opt;
    opt.count = ca->count;
    opt.only = ca->only;
    opt.jobs = ca->jobs;
    opt.progress = [&progress](double f) { progress(f); };
    const auto rep = analysis::validate_control(opt);
    analysis::write_control_report(rep, ca->out);
    for (const auto& r : rep.results) {
      const auto& c = r.c;
      const std::string flag =
          r.first_flag_s < 0.0 ? "no flag"
                               : (c.unstable ? fmt::format("flag {:+.3f} s after the onset (bound {:.2f} s)", r.delay_s, c.bound_s)
                                             : fmt::format("FALSE FLAG at {:.3f} s (onset {:.3f} s), {} rises", r.first_flag_s,
                                                           c.onset_s, r.rises));
      fmt::print("{:<4} {} {:<8} {}: {}; sdm growth {:.3g}/s at {:.0f} Hz; time domain: {}\n", r.pass ? "ok" : "FAIL", c.id,
                 c.unstable ? "unstable" : "stable", c.what, flag, c.sdm_growth_per_s, c.sdm_frequency_hz, r.verdict);
    }
    fmt::print("{} cases: {} false flags, {} unstable cases missed or late\n", rep.results.size(), rep.false_flags(),
               rep.missed());
    if (!ca->no_plot) plot("plot_control_matrix.py", {ca->out});
    fmt::print("wrote {}/control.csv, {}/control.json, {}/report.md\n", ca->out, ca->out, ca->out);
    exit_code = rep.pass() ? 0 : 1;
  });

  auto* lb = cmd->add_subcommand("lobes", "Section 3.2.3: Fig. 15/16, lobes three ways and simulated points");
  struct LobeArgs {
    std::string out = "out/validate-lobes";
    unsigned jobs = analysis::default_jobs();
    bool no_plot = false;
  };
  auto la = std::make_shared<LobeArgs>();
  lb->add_option("--out", la->out, "Output directory")->capture_default_str();
  lb->add_option("--jobs", la->jobs, "Threads")->check(CLI::Range(1u, 256u))->capture_default_str();
  lb->add_flag("--no-plot", la->no_plot, "Do not draw the PNG plots");
  lb->callback([la, &exit_code] {
    analysis::LobeValidationOptions opt;
    opt.jobs = la->jobs;
    const analysis::OutputDir out(la->out);
    Progress progress("validate lobes");
    opt.progress = [&progress](double f) { progress(f); };
    analysis::validate_lobes(la->out, opt);
    const std::string& d = la->out;
    if (!la->no_plot) {
      plot("plot_lobes.py", {d + "/fig15.png", d + "/lobes_zoa.csv", d + "/lobes_sdm.csv",
                             d + "/lobes_time_domain.csv", "--points", d + "/points.csv", "--title",
                             "Fig. 15: Table 2, full slot, N = 10 (dexel model: points and time-domain curve)"});
      plot("plot_transient.py", {d + "/fig16.png", d + "/fig16_below:Fig. 16: 5 % below the limit, 600 rpm",
                                 d + "/fig16_above:5 % above the limit"});
      for (const char* m : {"up", "down"}) {
        const std::string b = d + "/low_" + m;
        plot("plot_lobes.py", {d + "/low_immersion_" + m + ".png", b + "_zoa.csv", b + "_sdm.csv", b + "_time_domain.csv",
                               "--title", std::string("5 % radial immersion, ") + m +
                                              "-milling, Insperger-Stepan structure, N = 2 (time domain at 0.001 m/s)",
                               "--ymax", std::string(m) == "up" ? "40" : "16"});
      }
    }
    fmt::print("wrote {}/lobes.json, {}/report.md\n", d, d);
    exit_code = 0;
  });
}

}  // namespace dexelmill::cli
