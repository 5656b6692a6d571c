// dexelmill run SCENARIO [--set table.key=value]... [--out DIR]
#include <fmt/format.h>
#include "dexelmill/analysis/output.hpp"

#include "commands.hpp"
#include "common.hpp"
#include "dexelmill/analysis/run.hpp"
#include "dexelmill/scenario.hpp"

namespace dexelmill::cli {

void add_run(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("run", "Simulate a scenario file; writes timeseries.csv, summary.json, forces.png");
  struct Args {
    std::string scenario;
    std::vector<std::string> sets;
    std::string out = "out/run";
    bool no_plot = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("scenario", args->scenario, "Scenario file (TOML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--set", args->sets, "Override a key: table.key=value (TOML value), repeatable");
  cmd->add_option("--out", args->out, "Output directory")->capture_default_str();
  cmd->add_flag("--no-plot", args->no_plot, "Do not draw forces.png");
  cmd->callback([args, &exit_code] {
    const Scenario sc = load_scenario(args->scenario, args->sets);
    const analysis::OutputDir out(args->out);  // one run per directory at a time
    Progress progress("run");
    analysis::RunOptions opt;
    opt.progress = [&progress](double f) { progress(f); };
    const analysis::RunResult r = analysis::run(sc, opt);
    analysis::write_timeseries_csv(out / "timeseries.csv", r.samples);
    const auto summary = analysis::to_json(r.summary, sc);
    analysis::write_file(out / "summary.json", summary.dump(2) + "\n");
    fmt::print("{}: {} steps, {:.4g} s simulated, RTF {:.3g}, dexels {} -> {}\n", sc.source,
               r.summary.steps, r.summary.simulated_time_s, r.summary.rtf, r.summary.dexels_initial,
               r.summary.dexels_final);
    if (r.summary.window.found) {
      fmt::print("mean over {} revolutions after full immersion: Fx {:.4g} N, Fy {:.4g} N, torque {:.4g} N m\n",
                 r.summary.window.revolutions, r.summary.fx.mean, r.summary.fy.mean,
                 r.summary.torque.mean);
    } else {
      fmt::print("no whole revolution after full immersion: means not computed\n");
    }
    if (r.summary.chatter.evaluated) {
      const auto& c = r.summary.chatter;
      if (c.stable) {
        fmt::print("stable ({}), out of cut {:.1f} % of the time\n", c.reason, 100.0 * c.out_of_cut_fraction);
      } else {
        fmt::print("CHATTER ({}): {:.0f} rad/s ({:.1f} Hz), out of cut {:.1f} % of the time\n", c.reason,
                   c.chatter_frequency_rad_s, c.chatter_frequency_rad_s / (2.0 * 3.14159265358979),
                   100.0 * c.out_of_cut_fraction);
      }
    }
    for (const auto& w : analysis::flag_warnings(r.summary.flags)) fmt::print("WARNING: {}\n", w);
    if (!args->no_plot) plot("plot_run.py", {args->out});
    fmt::print("wrote {}/timeseries.csv, {}/summary.json\n", args->out, args->out);
    exit_code = 0;
  });
}

}  // namespace dexelmill::cli
