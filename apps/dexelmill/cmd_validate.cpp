// dexelmill validate static [--out DIR]
#include <fmt/format.h>

#include "commands.hpp"
#include "common.hpp"
#include "dexelmill/analysis/parallel.hpp"
#include "dexelmill/analysis/static_validation.hpp"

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
}

}  // namespace dexelmill::cli
