// dexelmill lobes SCENARIO --rpm FROM:TO:STEP --method zoa|sdm|time-domain [--jobs N] [--out DIR]
#include <chrono>
#include <fmt/format.h>
#include "dexelmill/analysis/output.hpp"

#include "commands.hpp"
#include "common.hpp"
#include "dexelmill/analysis/lobes.hpp"
#include "dexelmill/analysis/parallel.hpp"

namespace dexelmill::cli {

void add_lobes(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("lobes", "Stability lobes: critical depth of cut against spindle speed");
  struct Args {
    std::string scenario;
    std::vector<std::string> sets;
    std::string rpm = "200:1000:10";
    std::string method = "zoa";
    unsigned jobs = analysis::default_jobs();
    int intervals = 0;
    double max_minutes = 60.0;
    std::string out = "out/lobes";
    bool no_plot = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("scenario", args->scenario, "Scenario file (TOML) with a flexible structure")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--set", args->sets, "Override a key: table.key=value, repeatable");
  cmd->add_option("--rpm", args->rpm, "Spindle speeds FROM:TO:STEP (rev/min)")->capture_default_str();
  cmd->add_option("--method", args->method, "zoa, sdm or time-domain")
      ->check(CLI::IsMember(std::vector<std::string>(analysis::kLobeMethodNames.begin(), analysis::kLobeMethodNames.end())))
      ->capture_default_str();
  cmd->add_option("--jobs", args->jobs, "Threads (sdm, time-domain)")->check(CLI::Range(1u, 256u))->capture_default_str();
  cmd->add_option("--sdm-intervals", args->intervals, "Semi-discretization intervals per tooth period (0: automatic)")
      ->check(CLI::Range(0, analysis::kMaxSdmIntervals))->capture_default_str();
  cmd->add_option("--max-minutes", args->max_minutes, "Refuse a computation estimated to take longer (minutes)")
      ->check(CLI::Range(0.1, 10000.0))->capture_default_str();
  cmd->add_option("--out", args->out, "Output directory")->capture_default_str();
  cmd->add_flag("--no-plot", args->no_plot, "Do not draw lobes.png");
  cmd->callback([args, &exit_code] {
    const Scenario sc = load_scenario(args->scenario, args->sets);
    analysis::LobeOptions opt;
    opt.rpms = analysis::parse_rpm_range(args->rpm);
    opt.jobs = args->jobs;
    opt.sdm_intervals = args->intervals;
    const analysis::LobeMethod method = analysis::parse_lobe_method(args->method, "--method");
    const double estimate = analysis::lobes_estimated_seconds(sc, opt, method);
    if (estimate > 60.0 * args->max_minutes) {
      throw ConfigError(fmt::format(
          "lobes --method {} over {} speeds is estimated to take about {:.0f} min on {} threads, more "
          "than --max-minutes = {:g}: fewer speeds (--rpm), more --jobs, or a larger --max-minutes",
          args->method, opt.rpms.size(), estimate / 60.0, opt.jobs, args->max_minutes));
    }
    if (estimate > 10.0) {
      fmt::print(stderr, "lobes: {} speeds by {}, estimated {:.0f} s on {} threads\n", opt.rpms.size(),
                 args->method, estimate, opt.jobs);
    }
    if (method == analysis::LobeMethod::sdm) {
      const std::string note = analysis::sdm_resolution_note(analysis::stability_problem(sc), opt.rpms.front(),
                                                             opt.rpms.back(), opt.sdm_intervals);
      if (!note.empty()) fmt::print(stderr, "lobes: {}\n", note);
    }
    Progress progress(fmt::format("lobes {}", args->method));
    opt.progress = [&progress](double f) { progress(f); };
    const analysis::OutputDir out(args->out);
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<analysis::LobePoint> lobes;
    lobes = analysis::lobes(sc, method, opt);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::string csv = "rpm,critical_depth_m,chatter_frequency_rad_s,method\n";
    for (const auto& p : lobes) {
      csv += fmt::format("{:g},{:.9g},{:.9g},{}\n", p.rpm, p.critical_depth_m, p.chatter_frequency_rad_s, args->method);
    }
    analysis::write_file(out / "lobes.csv", csv);
    auto best = std::min_element(lobes.begin(), lobes.end(), [](const auto& a, const auto& b) {
      return a.critical_depth_m < b.critical_depth_m;
    });
    fmt::print("{} speeds by {} in {:.2f} s; smallest critical depth {:.4g} mm at {:g} rpm\n", lobes.size(),
               args->method, wall, best->critical_depth_m * 1e3, best->rpm);
    if (!args->no_plot) {
      plot("plot_lobes.py", {args->out + "/lobes.png", args->out + "/lobes.csv", "--title",
                             fmt::format("{} ({})", sc.source, args->method)});
    }
    const auto notes = analysis::lobe_model_notes(sc, method);
    std::string md;
    for (const auto& n : notes) {
      fmt::print("note: {}\n", n);
      md += "- " + n + "\n";
    }
    if (!notes.empty()) analysis::write_file(out / "notes.md", md);
    fmt::print("wrote {}/lobes.csv{}\n", args->out, notes.empty() ? "" : ", notes.md");
    exit_code = 0;
  });
}

}  // namespace dexelmill::cli
