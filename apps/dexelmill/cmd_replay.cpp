// dexelmill replay DIR/servo.csv SCENARIO [--out DIR] | dexelmill hil PROGRAM.ngc [...]
#include <fmt/format.h>
#include "dexelmill/analysis/output.hpp"
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "commands.hpp"
#include "common.hpp"
#include "dexelmill/analysis/replay.hpp"

namespace dexelmill::cli {

void add_replay(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("replay", "Feed a HIL record's commanded inputs to the offline simulator; its forces must be identical");
  struct Args {
    std::string csv, scenario, out;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("servo_csv", a->csv, "servo.csv written by dexelmill-hil")->required()->check(CLI::ExistingFile);
  cmd->add_option("scenario", a->scenario, "The scenario the HAL component loaded")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "Write replay.json here (default: next to servo.csv)");
  cmd->callback([a, &exit_code] {
    const Scenario sc = load_scenario(a->scenario);
    std::string out_dir = a->out;
    if (out_dir.empty()) {
      const auto slash = a->csv.find_last_of('/');
      out_dir = slash == std::string::npos ? "." : a->csv.substr(0, slash);
    }
    const analysis::OutputDir out(out_dir);
    const auto rec = analysis::read_servo_csv(a->csv);
    const auto r = analysis::replay(rec, sc);
    nlohmann::json j;
    j["periods"] = r.periods;
    j["teeth"] = sc.model.tool.teeth;
    j["cycle_s"] = sc.model.cycle_time();
    j["mismatches"] = r.mismatches;
    j["identical"] = r.mismatches == 0;
    j["spindle_direction"] = r.direction > 0 ? "ccw" : r.direction < 0 ? "cw" : "none";
    j["workpiece_area_initial_m2"] = r.workpiece_area_initial_m2;
    j["workpiece_area_final_m2"] = r.workpiece_area_final_m2;
    j["max_abs_difference_n"] = r.max_abs_difference_n;
    j["flags"] = analysis::flag_names(r.flags);
    for (const auto& p : r.passes) {
      j["passes"].push_back({{"first_period", p.begin}, {"end_period", p.end}, {"depth_m", p.depth_m}, {"rpm", p.rpm},
                             {"stable", p.verdict.stable}, {"decided", p.verdict.decided}, {"reason", p.verdict.reason},
                             {"chatter_frequency_rad_s", p.verdict.chatter_frequency_rad_s},
                             {"out_of_cut_fraction", p.verdict.out_of_cut_fraction},
                             {"onset_depth_m", p.onset_depth_m}});
    }
    analysis::write_file(out / "replay.json", j.dump(1) + "\n");
    analysis::write_timeseries_csv(out / "replay_timeseries.csv", r.samples);
    fmt::print("replayed {} servo periods: {}\n", r.periods,
               r.mismatches == 0 ? std::string("forces identical, bit for bit")
                                 : fmt::format("{} periods differ (max {:.3g} N)", r.mismatches, r.max_abs_difference_n));
    for (const auto& p : r.passes) {
      fmt::print("pass at {:.1f} mm, {:g} rpm: {} ({}){}; non-synchronous vibration starts growing at {:.2f} mm\n",
                 p.depth_m * 1e3, p.rpm, p.verdict.stable ? "stable" : "CHATTER", p.verdict.reason,
                 p.verdict.stable ? std::string() : fmt::format(", {:.0f} rad/s", p.verdict.chatter_frequency_rad_s),
                 p.onset_depth_m * 1e3);
    }
    for (const auto& w : analysis::flag_warnings(r.flags)) fmt::print("WARNING: {}\n", w);
    fmt::print("wrote {}/replay.json\n", out.dir());
    // 1: the HIL run and the replay differ; 2: the model halted (the record's path left what it
    // can represent), so its forces from there on are not the process's.
    exit_code = r.mismatches != 0 ? 1 : (r.flags & flag::halting) ? 2 : 0;
  });
}

void add_hil(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("hil", "Run a G-code program on LinuxCNC with dexelmill in the servo loop (scripts/dexelmill-hil)");
  cmd->allow_extras();
  cmd->prefix_command();
  cmd->set_help_flag();  // --help goes to the script
  cmd->callback([cmd, &exit_code] {
    const std::string script = std::string(DEXELMILL_SOURCE_DIR) + "/scripts/dexelmill-hil";
    std::vector<std::string> args = cmd->remaining();
    std::vector<char*> argv;
    std::string s0 = script;
    argv.push_back(s0.data());
    for (auto& s : args) argv.push_back(s.data());
    argv.push_back(nullptr);
    execv(script.c_str(), argv.data());
    fmt::print(stderr, "error: cannot run {}\n", script);
    exit_code = 3;
  });
}

}  // namespace dexelmill::cli
