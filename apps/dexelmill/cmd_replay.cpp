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
    if (r.workpiece_volume_initial_m3 > 0.0) {  // the solid block
      j["workpiece_volume_initial_m3"] = r.workpiece_volume_initial_m3;
      j["workpiece_volume_final_m3"] = r.workpiece_volume_final_m3;
    }
    j["max_abs_difference_n"] = r.max_abs_difference_n;
    j["flags"] = analysis::flag_names(r.flags);
    const auto opt = [](double v) { return v >= 0.0 ? nlohmann::json(v) : nlohmann::json(nullptr); };
    j["online_chatter"] = {{"first_flag_s", opt(r.online.first_flag_s)}, {"rises", r.online.rises},
                           {"flagged_s", r.online.flagged_s}, {"mismatches", r.online_mismatches},
                           {"identical", r.online_mismatches == 0}};
    if (r.control.on) j["control"] = analysis::to_json(r.control);
    for (const auto& p : r.passes) {
      nlohmann::json q = {{"first_period", p.begin}, {"end_period", p.end}, {"depth_m", p.depth_m}, {"rpm", p.rpm},
                          {"varying", p.varying}, {"depth_range_m", {p.depth_min_m, p.depth_max_m}},
                          {"rpm_range", {p.rpm_min, p.rpm_max}},
                          {"decided", p.verdict.decided}, {"reason", p.verdict.reason},
                          {"chatter_frequency_rad_s", p.verdict.chatter_frequency_rad_s},
                          {"out_of_cut_fraction", p.verdict.out_of_cut_fraction},
                          {"onset_depth_m", p.onset_depth_m}, {"onset_t_s", opt(p.onset_t)},
                          {"flag_t_s", opt(p.flag_t)},
                          {"detection_delay_s", p.onset_t >= 0.0 && p.flag_t >= 0.0 ? nlohmann::json(p.flag_t - p.onset_t)
                                                                                    : nlohmann::json(nullptr)}};
      // A varying pass: the onset is the verdict (stable / chatter would contradict it).
      q["stable"] = p.varying ? nlohmann::json(nullptr) : nlohmann::json(p.verdict.stable);
      q["feed_scaled"] = p.feed_scaled;
      q["verdict"] = p.varying ? (p.onset_depth_m > 0.0 ? "onset" : p.feed_scaled ? "feed scaled" : "no growth")
                               : (p.verdict.stable ? "stable" : "chatter");
      j["passes"].push_back(q);
    }
    analysis::write_file(out / "replay.json", j.dump(1) + "\n");
    analysis::write_timeseries_csv(out / "replay_timeseries.csv", r.samples);
    fmt::print("replayed {} servo periods: {}\n", r.periods,
               r.mismatches == 0 ? std::string("forces identical, bit for bit")
                                 : fmt::format("{} periods differ (max {:.3g} N)", r.mismatches, r.max_abs_difference_n));
    fmt::print("online chatter flag: {}{}\n",
               r.online.first_flag_s >= 0.0 ? fmt::format("first at t = {:.3f} s, raised {} time(s)", r.online.first_flag_s, r.online.rises)
                                            : std::string("never raised"),
               r.online_mismatches == 0 ? ", as recorded in every period" : fmt::format(", differs from the record in {} periods", r.online_mismatches));
    for (const auto& p : r.passes) {
      const std::string flag = p.flag_t >= 0.0 ? fmt::format("; online flag at t = {:.3f} s", p.flag_t) : std::string("; no online flag");
      if (p.varying) {
        const std::string onset =
            p.onset_depth_m > 0.0
                ? fmt::format("the non-synchronous vibration starts growing at {:.2f} mm (t = {:.3f} s){}", p.onset_depth_m * 1e3,
                              p.onset_t, p.flag_t >= 0.0 && p.onset_t >= 0.0 ? fmt::format(", flagged {:.3f} s later", p.flag_t - p.onset_t) : std::string())
                : p.feed_scaled ? std::string("the adaptive feed changed the feed along the pass (no onset estimate)")
                                : std::string("no growth of the non-synchronous vibration");
        fmt::print("pass from {:.1f} to {:.1f} mm, {:g} to {:g} rpm: {}{}\n", p.depth_min_m * 1e3, p.depth_max_m * 1e3,
                   p.rpm_min, p.rpm_max, onset, flag);
      } else {
        fmt::print("pass at {:.1f} mm, {:g} rpm: {} ({}){}{}\n", p.depth_m * 1e3, p.rpm, p.verdict.stable ? "stable" : "CHATTER",
                   p.verdict.reason,
                   p.verdict.stable ? std::string() : fmt::format(", {:.0f} rad/s", p.verdict.chatter_frequency_rad_s), flag);
      }
    }
    if (r.control.on) {
      const auto& c = r.control;
      if (c.change_s >= 0.0) {
        fmt::print("control: spindle {:.0f} -> {:.0f} rev/min at t = {:.3f} s ({:.3f} s after the flag); vibration {:.3g} um "
                   "in the second before, {:.3g} um in the last second of the cut\n",
                   c.rpm_from, c.rpm_to, c.change_s, c.change_s - c.first_flag_s, c.vibration_before_m * 1e6,
                   c.vibration_after_m * 1e6);
      }
      if (c.change_s < 0.0 && c.unapplied_s >= 0.0) {
        fmt::print("control: the override asked for at t = {:.3f} s was not applied (the loop is open: dexelmill-hil "
                   "--control closes it)\n", c.unapplied_s);
      }
      if (c.force_limit > 0.0 && c.limit_reached_s >= 0.0) {
        fmt::print("control: adaptive feed: force limit {:g} N reached at t = {:.3f} s, held within {:.2f} % (from 0.25 s "
                   "after), feed scale down to {:.3f}, {:.3f} at the end of the cut\n",
                   c.force_limit, c.limit_reached_s, 100.0 * c.held_max_deviation, c.min_feed_scale, c.last_feed_scale);
      }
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
    const std::string script = data_dir() + "/scripts/dexelmill-hil";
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
