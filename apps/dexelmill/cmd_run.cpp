// dexelmill run SCENARIO [--set table.key=value]... [--out DIR]
#include <numbers>
#include <fmt/format.h>
#include <filesystem>
#include <memory>
#include <thread>

#include "dexelmill/analysis/output.hpp"

#include "commands.hpp"
#include "common.hpp"
#include "dexelmill/analysis/run.hpp"
#include "dexelmill/analysis/stability.hpp"
#include "dexelmill/config/scenario.hpp"

namespace dexelmill::cli {

namespace {
// A TOML basic string holding `s`.
std::string toml_string(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q.push_back('\\');
    q.push_back(c);
  }
  return q + "\"";
}
void print_control(const analysis::ControlSummary& c) {
  fmt::print("control: {}\n", c.note);
  for (const std::string& t : c.engagement_tables) fmt::print("control: for the cut's own engagement: {}\n", t);
  if (c.change_s >= 0.0) {
    fmt::print("control: spindle {:.0f} -> {:.0f} rev/min at t = {:.3f} s ({:.3f} s after the flag); vibration "
               "{:.3g} um in the second before, {:.3g} um in the last second of the cut\n",
               c.rpm_from, c.rpm_to, c.change_s, c.change_s - c.first_flag_s, c.vibration_before_m * 1e6,
               c.vibration_after_m * 1e6);
  } else if (c.first_flag_s >= 0.0) {
    fmt::print("control: chatter flagged at t = {:.3f} s, the spindle was not moved{}\n", c.first_flag_s,
               c.no_stable_speed ? " (no speed of machine.spindle_rpm is stable at this depth: the programmed speed is kept)" : "");
  }
  if (c.force_limit > 0.0) {
    if (c.limit_reached_s >= 0.0) {
      fmt::print("control: force limit {:g} N reached at t = {:.3f} s, held within {:.2f} % (from 0.25 s after), feed "
                 "scale down to {:.3f}, {:.3f} at the end of the cut; the programme took {:.2f}x its time\n",
                 c.force_limit, c.limit_reached_s, 100.0 * c.held_max_deviation, c.min_feed_scale, c.last_feed_scale,
                 c.programme_stretch);
    } else {
      fmt::print("control: the adaptive feed did not act (the force stayed below {:g} N in the moves it scales: all of a "
                 "straight cut, a programme's after M52 P1)\n", c.force_limit);
    }
  }
}
// What `run --check` prints: the programme as the simulator will follow it.
void print_check(const Scenario& sc) {
  const WorkpieceParams& wp = sc.model.workpiece;
  fmt::print("{}: {}\n", sc.source, sc.straight() ? "the straight path ([path] start, feed, direction_deg)"
                                                   : fmt::format("programme {}", sc.program_source));
  if (!sc.straight()) {
    const Path& p = sc.program;
    int feeds = 0, arcs = 0, rapids = 0, dwells = 0;
    double depth_max = p.start_depth(), rpm_min = 1e300, rpm_max = 0.0;
    Vec2 lo = p.start(), hi = p.start();
    for (std::size_t i = 0; i < p.size(); ++i) {
      const PathSegment& s = p.segment(i);
      feeds += s.kind == PathSegment::Kind::feed;
      arcs += s.kind == PathSegment::Kind::arc;
      rapids += s.kind == PathSegment::Kind::rapid;
      dwells += s.kind == PathSegment::Kind::dwell;
      depth_max = std::max(depth_max, s.depth_end);
      if (s.kind != PathSegment::Kind::rapid && s.kind != PathSegment::Kind::dwell) {
        rpm_min = std::min(rpm_min, s.rpm);
        rpm_max = std::max(rpm_max, s.rpm);
      }
    }
    // The extent of the tool centre, sampled along the moves (arcs bulge beyond their ends).
    const int samples = 64 * static_cast<int>(p.size()) + 1;
    for (int k = 0; k < samples; ++k) {
      const Input in = p.at(p.duration() * k / (samples - 1));
      lo = {std::min(lo.x, in.u_x), std::min(lo.y, in.u_y)};
      hi = {std::max(hi.x, in.u_x), std::max(hi.y, in.u_y)};
    }
    fmt::print("moves: {} feeds, {} arcs, {} rapids, {} dwells; {:.3f} s at the programmed feeds\n", feeds, arcs, rapids,
               dwells, p.duration());
    if (!sc.program_source.empty() && sc.program_source != "[[path.segment]]") {
      fmt::print("coordinates: {}\n", sc.program_full_precision ? "full precision (LinuxCNC's gcode module, checked "
                                                                  "against rs274's moves)"
                                                                : "rs274's four decimals (see the WARNING)");
    }
    fmt::print("tool centre: x [{:.3f}, {:.3f}] mm, y [{:.3f}, {:.3f}] mm; depth of cut up to {:.3f} mm\n", lo.x * 1e3,
               hi.x * 1e3, lo.y * 1e3, hi.y * 1e3, depth_max * 1e3);
    if (rpm_max > 0.0) fmt::print("spindle in the feed moves: {:.0f} - {:.0f} rev/min\n", rpm_min, rpm_max);
  }
  fmt::print("material: {}; simulated {:.3f} s\n",
             wp.general ? fmt::format("general workpiece, {} intervals per dexel line{}", wp.intervals,
                                      wp.layered ? ", layered" : "")
                        : std::string("single-interval field (the paper's)"),
             sc.duration);
}

}  // namespace

void add_run(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("run", "Simulate a scenario file; writes timeseries.csv, summary.json, forces.png");
  struct Args {
    std::string scenario;
    std::vector<std::string> sets;
    std::string out = "out/run";
    std::string gcode;
    bool no_plot = false;
    bool exact = false;
    bool control = false;
    bool check = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("scenario", args->scenario, "Scenario file (TOML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--set", args->sets, "Override a key: table.key=value (TOML value), repeatable");
  cmd->add_option("--out", args->out, "Output directory")->capture_default_str();
  cmd->add_option("--gcode", args->gcode, "Run this G-code programme (read by LinuxCNC's rs274) instead of the scenario's path")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--no-plot", args->no_plot, "Do not draw forces.png");
  cmd->add_flag("--exact", args->exact, "timeseries.csv with 17 significant digits (reads back bit for bit)");
  cmd->add_flag("--control", args->control,
                "The chatter control's offline twin: the online flag moves the spindle to a stable speed ([machine] "
                "spindle_rpm, [control] margin), the adaptive feed holds [control] force_limit; writes control.csv, "
                "control.png");
  cmd->add_flag("--check", args->check,
                "Read the scenario and its programme, print what would run (moves, duration, extent, the material "
                "model) and stop without simulating: exit 0 when the run would start");
  cmd->callback([args, &exit_code] {
    std::vector<std::string> sets = args->sets;
    if (!args->gcode.empty()) {
      std::error_code ec;
      const auto file = std::filesystem::absolute(args->gcode, ec).string();
      sets.push_back("path.gcode=" + toml_string(file));
    }
    const Scenario sc = load_scenario(args->scenario, sets);
    for (const auto& w : sc.program_warnings) fmt::print("WARNING: {}\n", w);
    if (args->check) {
      print_check(sc);
      exit_code = 0;
      return;
    }
    const analysis::OutputDir out(args->out);  // one run per directory at a time
    // The plots start now (matplotlib's import overlaps the run) and draw once the files are there.
    std::unique_ptr<Plotter> plotter;
    if (!args->no_plot) {
      // A solid block's picture is its height map (the dexels' plot would show its top layer only).
      std::vector<PlotJob> jobs = {{"plot_run.py", {args->out}}};
      jobs.push_back({sc.model.workpiece.layered ? "plot_height_map.py" : "plot_workpiece.py", {args->out}});
      if (args->control) jobs.push_back({"plot_control.py", {args->out}});
      plotter = std::make_unique<Plotter>(jobs);
    }
    Progress progress("run");
    analysis::RunOptions opt;
    opt.progress = [&progress](double f) { progress(f); };
    opt.control = args->control;
    opt.jobs = std::max(1u, std::thread::hardware_concurrency());
    if (args->control) {
      // A long table is said before it starts (many modes, many speeds).
      double estimate = 0.0;
      try {
        estimate = analysis::stability_table_estimated_seconds(sc.straight_cut(), sc.control, opt.jobs);
      } catch (const std::exception&) {
        estimate = 0.0;  // the run says what is wrong
      }
      if (estimate > 2.0) {
        fmt::print("control: the stability table ({} speeds, sdm at {} of them and the gaps refined) takes about {:.3g} s on {} threads\n",
                   sc.control.speeds, analysis::table_coarse_indices(sc.straight_cut(), sc.control).size(), estimate, opt.jobs);
        std::fflush(stdout);
      }
    }
    if (args->control && sc.control.force_limit <= 0.0 && !(sc.control.rpm_max > sc.control.rpm_min)) {
      fmt::print("WARNING: --control without [machine] spindle_rpm and [control] force_limit does nothing\n");
    }
    const analysis::RunResult r = analysis::run(sc, opt);
    analysis::write_timeseries_csv(out / "timeseries.csv", r.samples, args->exact);
    analysis::write_workpiece_csv(out / "workpiece.csv", r.workpiece);
    auto summary = analysis::to_json(r.summary, sc);
    if (!r.height_map.empty()) {  // the solid block: its final height map, for the plot and the user
      analysis::write_height_map_npy(out / "height_map.npy", r.height_map);
      const analysis::HeightMap& h = r.height_map;
      summary["height_map"] = {{"file", "height_map.npy"}, {"nx", h.nx}, {"ny", h.ny}, {"x0_m", h.x0},
                               {"y0_m", h.y0}, {"cell_m", h.cell}, {"bottom_m", h.bottom},
                               {"top_m", sc.model.workpiece.z_top},
                               {"meaning", "float32 (ny, nx): the material's top (m) over cell (i, j) centred at "
                                           "(x0 + (i + 1/2) cell, y0 + (j + 1/2) cell); bottom_m: no material"}};
    }
    if (args->control) {
      summary["control"] = analysis::to_json(r.control_summary);
      analysis::write_control_csv(out / "control.csv", r);
    }
    analysis::write_file(out / "summary.json", summary.dump(2) + "\n");
    fmt::print("{}: {} steps, {:.4g} s simulated, RTF {:.3g}, dexels {} -> {}\n", sc.source,
               r.summary.steps, r.summary.simulated_time_s, r.summary.rtf, r.summary.dexels_initial,
               r.summary.dexels_final);
    const WorkpieceParams& wp = sc.model.workpiece;
    if (wp.general) {
      fmt::print("state {:.1f} MB, fixed at set-up: general workpiece, {} dexel lines of {} intervals, {} B per interval{}\n",
                 r.summary.state_bytes * 1e-6, r.summary.dexels_initial, wp.intervals, DexelGrid::bytes_per_interval(),
                 wp.layered ? fmt::format(", in {} layers", r.summary.slices)
                 : r.summary.slices > 1 ? fmt::format(", in {} slices", r.summary.slices) : std::string());
    } else {
      fmt::print("state {:.1f} MB, fixed at set-up: single-interval field, capacity {} dexels, {} B per dexel{}\n",
                 r.summary.state_bytes * 1e-6, wp.capacity, DexelField::bytes_per_dexel(),
                 r.summary.slices > 1 ? fmt::format(", in {} slices", r.summary.slices) : std::string());
    }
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
                   c.chatter_frequency_rad_s, c.chatter_frequency_rad_s / (2.0 * std::numbers::pi),
                   100.0 * c.out_of_cut_fraction);
      }
    }
    if (r.summary.online.first_flag_s >= 0.0) {
      fmt::print("online chatter flag: first at t = {:.3f} s, raised {} time(s), up {:.2f} s in all\n",
                 r.summary.online.first_flag_s, r.summary.online.rises, r.summary.online.flagged_s);
    }
    if (args->control) print_control(r.control_summary);
    for (const auto& w : analysis::flag_warnings(r.summary.flags)) fmt::print("WARNING: {}\n", w);
    const auto at = [&](const analysis::RunSummary::Event& e) {
      return fmt::format("t = {:.4f} s, tool at ({:.3f}, {:.3f}) mm{}", e.t, e.x * 1e3, e.y * 1e3,
                         e.line > 0 ? fmt::format(", {} line {}", sc.program_source, e.line) : std::string());
    };
    if (r.summary.largest_chip.t >= 0.0) {
      const auto& c = r.summary.largest_chip;
      fmt::print("largest chip {:.4g} um at t = {:.4f} s{} (feed per tooth there {:.4g} um)\n", c.max_m * 1e6, c.t,
                 c.line > 0 ? fmt::format(", {} line {}", sc.program_source, c.line) : std::string(),
                 c.feed_per_tooth_m * 1e6);
    }
    if (r.summary.rapid_in_material.t >= 0.0) {
      fmt::print("WARNING: rapid_in_material: a rapid move (G0) cut material at {}\n", at(r.summary.rapid_in_material));
    }
    if (plotter) plotter->draw();
    if (wp.layered) {
      fmt::print("material {:.6g} -> {:.6g} mm^3 (removed {:.6g} mm^3)\n", r.summary.workpiece_volume_initial_m3 * 1e9,
                 r.summary.workpiece_volume_final_m3 * 1e9,
                 (r.summary.workpiece_volume_initial_m3 - r.summary.workpiece_volume_final_m3) * 1e9);
    } else {
      fmt::print("material {:.6g} -> {:.6g} mm^2 (removed {:.6g} mm^2)\n", r.summary.workpiece_area_initial_m2 * 1e6,
                 r.summary.workpiece_area_final_m2 * 1e6,
                 (r.summary.workpiece_area_initial_m2 - r.summary.workpiece_area_final_m2) * 1e6);
    }
    fmt::print("wrote {}/timeseries.csv, {}/summary.json, {}/workpiece.csv\n", args->out, args->out, args->out);
    exit_code = 0;
    if (r.summary.halted.t >= 0.0) {
      const std::uint32_t why = r.summary.flags & flag::halting;
      {
        // The results up to the halt are written; the run as a whole is refused (exit 2, as for
        // every halt).
        const char* what = why == flag::spindle_stopped_in_material
                               ? "the spindle stood (rpm = 0) with the tool in material at a depth of cut: nothing is "
                                 "cut from there on (a real tool would break; retract before M5)"
                           : (why & flag::path_not_representable)
                               ? (sc.model.workpiece.layered
                                      ? "the tool was placed inside the solid block at a depth: it cannot appear in "
                                        "the material (start above the block or beside it)"
                                  : sc.model.workpiece.general
                                      ? "the cut starts inside the material (a plunge), or the depth of cut steps up "
                                        "over material already cut (one planar layer; workpiece.z makes a solid "
                                        "block that plunges, ramps and helical entries cut)"
                                      : "the single-interval field (workpiece.model = \"single\") follows cuts along "
                                        "x from the -x face only: the tool moves over the workpiece otherwise, or "
                                        "starts to cut inside the material")
                           : (why & flag::intervals_exhausted)
                               ? "a cut needs more material intervals on a dexel than workpiece.intervals holds"
                               : (why & flag::feed_per_tooth_too_large)
                                     ? "the feed per tooth exceeds 20 % of the tool radius"
                                     : "the cut stopped";
        fmt::print(stderr, "error: the model cannot follow this programme from {}: {}\n", at(r.summary.halted), what);
        exit_code = 2;
      }
    }
  });
}

}  // namespace dexelmill::cli
