#include "dexelmill/analysis/replay.hpp"

#include "dexelmill/process.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <sstream>

#include <Eigen/Dense>

#include "dexelmill/analysis/chatter.hpp"
#include "dexelmill/chatter_monitor.hpp"

namespace dexelmill::analysis {

ServoRecord read_servo_csv(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw ConfigError(fmt::format("{}: cannot open the servo record", path));
  std::stringstream text;
  text << f.rdbuf();
  return parse_servo_csv(text.str(), path);
}

ServoRecord parse_servo_csv(const std::string& text, const std::string& path) {
  std::istringstream f(text);
  std::string line;
  if (!std::getline(f, line)) throw ConfigError(fmt::format("{}: empty servo record (no header line)", path));
  std::vector<std::string> names;
  {
    std::stringstream hs(line);
    std::string c;
    while (std::getline(hs, c, ',')) names.push_back(c);
  }
  auto col = [&](const char* name) {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) throw ConfigError(fmt::format("{}: column {} missing (a dexelmill-hil servo.csv?)", path, name));
    return static_cast<std::size_t>(it - names.begin());
  };
  const auto has = [&](const char* name) { return std::find(names.begin(), names.end(), name) != names.end(); };
  const bool with_control = has("spindle_override") && has("adaptive_feed") && has("force_n");
  const std::size_t so = with_control ? col("spindle_override") : 0, af = with_control ? col("adaptive_feed") : 0,
                    fo = with_control ? col("force_n") : 0;
  const std::size_t ux = col("u_x_m"), uy = col("u_y_m"), rpm = col("rpm"), depth = col("depth_m"),
                    fx = col("fx_n"), fy = col("fy_n"), chatter = col("chatter");
  ServoRecord r;
  std::size_t row = 1;
  std::vector<std::string> v;
  while (std::getline(f, line)) {
    ++row;
    v.clear();
    std::stringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) v.push_back(c);
    if (v.size() != names.size()) throw ConfigError(fmt::format("{}:{}: {} fields, expected {}", path, row, v.size(), names.size()));
    auto num = [&](std::size_t k, double lo, double hi, const char* unit) {
      // strtod reads Python's repr exactly (shortest round-trip digits).
      char* end = nullptr;
      const double d = std::strtod(v[k].c_str(), &end);
      if (end == v[k].c_str() || *end != '\0') {
        throw ConfigError(fmt::format("{}:{}: {} = \"{}\" is not a number", path, row, names[k], v[k]));
      }
      if (!(d >= lo && d <= hi)) {  // also refuses NaN
        throw ConfigError(fmt::format("{}:{}: {} = {} is out of range: allowed [{:g}, {:g}] {}", path, row,
                                      names[k], v[k], lo, hi, unit));
      }
      return d;
    };
    r.inputs.push_back({num(ux, -kMaxInputCoordinate, kMaxInputCoordinate, "m"),
                        num(uy, -kMaxInputCoordinate, kMaxInputCoordinate, "m"),
                        num(rpm, -kMaxInputRpm, kMaxInputRpm, "rev/min (> 0 counter-clockwise)"), num(depth, 0.0, kMaxInputDepth, "m")});
    r.fx.push_back(num(fx, -1e12, 1e12, "N"));
    r.fy.push_back(num(fy, -1e12, 1e12, "N"));
    r.chatter.push_back(num(chatter, 0.0, 1.0, "(0 or 1)") > 0.5 ? 1 : 0);
    if (with_control) {
      r.spindle_override.push_back(num(so, 0.0, 100.0, "(factor)"));
      r.adaptive_feed.push_back(num(af, -100.0, 100.0, "(factor)"));
      r.force.push_back(num(fo, 0.0, 1e12, "N"));
    }
  }
  return r;
}

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

ReplayResult replay(const ServoRecord& rec, const Scenario& sc) {
  ReplayResult r;
  // As the HAL component: the recorded speed is signed (> 0 counter-clockwise), the direction
  // decided exactly as in the loop.
  // and with the automatic substeps of the C API (dexelmill_open).
  Scenario loop = sc;
  follow_any_path(loop);  // as dexelmill_open: the CNC commanded the path
  Model model = loop.model;
  substep_within_pitch(model);
  Process process(model, sc.direction_given ? Process::Direction::fixed : Process::Direction::from_machine);
  r.workpiece_area_initial_m2 = process.simulator().area();
  r.workpiece_volume_initial_m3 = process.simulator().volume();
  ProcessOutput po;  // the monitor as the HAL component's (c_api.cpp)
  const Output& out = po.sim;
  r.samples.reserve(rec.inputs.size());
  for (std::size_t i = 0; i < rec.inputs.size(); ++i) {
    const Input& in = rec.inputs[i];
    const bool was = po.chatter.on;
    process.update({in.u_x, in.u_y, in.spindle_rpm, in.depth}, po);
    if (po.chatter.on != (rec.chatter[i] != 0)) ++r.online_mismatches;
    if (po.chatter.on) {
      r.online.flagged_s += sc.model.cycle_time();
      if (!was) {
        ++r.online.rises;
        if (r.online.first_flag_s < 0.0) r.online.first_flag_s = out.t;
      }
    }
    r.flags |= out.flags;
    if (!same_bits(out.fx, rec.fx[i]) || !same_bits(out.fy, rec.fy[i])) {
      ++r.mismatches;
      r.max_abs_difference_n = std::max({r.max_abs_difference_n, std::abs(out.fx - rec.fx[i]), std::abs(out.fy - rec.fy[i])});
    }
    r.samples.push_back({out.t, out.u_x, out.u_y, out.x, out.y, out.fx, out.fy, out.torque,
                         out.spindle_angle, out.fz, out.chip_max, out.dexels, out.cutting_dexels, out.flags,
                         po.chatter.on, po.chatter.growth_per_s, rec.inputs[i].depth});
  }
  r.periods = rec.inputs.size();
  r.direction = process.direction();
  r.workpiece_area_final_m2 = process.simulator().area();
  r.workpiece_volume_final_m3 = process.simulator().volume();
  bool adaptive_feed_acted = false;
  if (!rec.spindle_override.empty()) {
    std::vector<ControlSample> cs(rec.inputs.size());
    for (std::size_t i = 0; i < cs.size(); ++i) {
      cs[i].rpm = std::abs(rec.inputs[i].spindle_rpm);
      cs[i].spindle_override = rec.spindle_override[i];
      cs[i].feed_scale = rec.adaptive_feed[i];
      cs[i].force = rec.force[i];
      cs[i].depth = rec.inputs[i].depth;
      cs[i].programmed_rpm = cs[i].spindle_override > 0.0 ? cs[i].rpm / cs[i].spindle_override : cs[i].rpm;
    }
    r.control.on = true;
    r.control.force_limit = sc.control.force_limit;
    summarise_control(r.control, r.samples, cs, sc.model.tool.teeth);
    // Without M52 P1 LinuxCNC ignores the adaptive feed: report it only when the path slowed
    // with it (the commanded speed where the asked scale was lowest, against the median speed of
    // the periods that asked for the full feed).
    const double cycle = sc.model.cycle_time();
    std::vector<double> full;
    std::size_t lowest = 0;
    for (std::size_t i = 1; i < rec.inputs.size(); ++i) {
      const double v = std::hypot(rec.inputs[i].u_x - rec.inputs[i - 1].u_x, rec.inputs[i].u_y - rec.inputs[i - 1].u_y) / cycle;
      if (rec.inputs[i].depth > 0.0 && rec.adaptive_feed[i] >= 0.999 && v > 0.0) full.push_back(v);
      if (rec.inputs[i].depth > 0.0 && rec.adaptive_feed[i] < rec.adaptive_feed[lowest]) lowest = i;
    }
    bool slowed = false;
    if (!full.empty() && lowest > 0 && rec.adaptive_feed[lowest] < 0.95) {
      std::nth_element(full.begin(), full.begin() + full.size() / 2, full.end());
      const auto& a = rec.inputs[lowest];
      const auto& b = rec.inputs[lowest - 1];
      const double v = std::hypot(a.u_x - b.u_x, a.u_y - b.u_y) / cycle;
      slowed = v < 0.95 * full[full.size() / 2];
    }
    if (!slowed) r.control.force_limit = 0.0;
    adaptive_feed_acted = slowed;
  }
  // Passes: runs of periods with a depth of cut and a turning spindle, at least one second long.
  const double cycle = sc.model.cycle_time();
  std::size_t i = 0;
  while (i < rec.inputs.size()) {
    if (!(rec.inputs[i].depth > 0.0 && rec.inputs[i].spindle_rpm != 0.0)) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < rec.inputs.size() && rec.inputs[j].depth > 0.0 && rec.inputs[j].spindle_rpm != 0.0) ++j;
    // Keep the longest run at the cruise feed (within 5 % of the median non-zero speed): not the
    // plunge, not the acceleration into the cut, not the stop at its end.
    std::vector<double> speed(j - i, 0.0), moving;
    for (std::size_t k = i + 1; k < j; ++k) {
      speed[k - i] = std::hypot(rec.inputs[k].u_x - rec.inputs[k - 1].u_x, rec.inputs[k].u_y - rec.inputs[k - 1].u_y) / cycle;
      if (speed[k - i] > 0.0) moving.push_back(speed[k - i]);
    }
    std::size_t a = i, b = i;
    if (!moving.empty()) {
      std::nth_element(moving.begin(), moving.begin() + moving.size() / 2, moving.end());
      const double cruise = moving[moving.size() / 2];
      for (std::size_t k = i; k < j;) {
        if (std::abs(speed[k - i] - cruise) > 0.05 * cruise) {
          ++k;
          continue;
        }
        std::size_t e = k;
        while (e < j && std::abs(speed[e - i] - cruise) <= 0.05 * cruise) ++e;
        if (e - k > b - a) {
          a = k;
          b = e;
        }
        k = e;
      }
    }
    const std::size_t pass_end = b;
    // A pass in which the cut had halted cut nothing from the halt on: it gets no verdict (the
    // structure's free motion is no chatter).
    bool halted_in_pass = false;
    for (std::size_t k = a; k < pass_end && k < r.samples.size(); ++k) {
      halted_in_pass = halted_in_pass || (r.samples[k].flags & flag::halting) != 0;
    }
    if (!halted_in_pass && static_cast<double>(pass_end - a) * cycle >= 1.0) {
      const std::size_t j0 = j;
      j = pass_end;
      Pass p;
      p.begin = a;
      p.end = j;
      std::vector<double> depths, speeds;
      for (std::size_t k = a; k < j; ++k) {
        depths.push_back(rec.inputs[k].depth);
        speeds.push_back(std::abs(rec.inputs[k].spindle_rpm));
      }
      std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
      std::nth_element(speeds.begin(), speeds.begin() + speeds.size() / 2, speeds.end());
      p.depth_m = depths[depths.size() / 2];
      p.rpm = speeds[speeds.size() / 2];
      // Sampled once per period of the cut: a tooth period, or a revolution for variable pitch.
      const double tooth_period = Tool::compile(sc.model.tool).period_angle / (p.rpm * 2.0 * kPi / 60.0);
      const double cruise_speed = std::hypot(rec.inputs[j - 1].u_x - rec.inputs[a].u_x, rec.inputs[j - 1].u_y - rec.inputs[a].u_y) /
                           (static_cast<double>(j - a) * cycle);
      const std::size_t settled = a + (j - a) * 2 / 5;
      p.verdict = detect_chatter(r.samples, settled, j, tooth_period,
                                 cruise_speed * 60.0 / (p.rpm * sc.model.tool.teeth));
      // The onset's fit reads a smooth change of the deflection as growth: not where the adaptive
      // feed changed the feed along the pass.
      for (std::size_t k = a; k < j && !rec.adaptive_feed.empty(); ++k) p.feed_scaled = p.feed_scaled || rec.adaptive_feed[k] < 0.999;
      p.feed_scaled = p.feed_scaled && adaptive_feed_acted;
      p.onset_depth_m = p.feed_scaled ? 0.0 : onset_depth(r.samples, a, j, tooth_period);
      // A pass whose depth or speed changes has no single verdict: its onset is the verdict.
      double dmin = 1e300, dmax = 0.0, smin = 1e300, smax = 0.0;
      for (std::size_t k = a; k < j; ++k) {
        dmin = std::min(dmin, rec.inputs[k].depth);
        dmax = std::max(dmax, rec.inputs[k].depth);
        smin = std::min(smin, std::abs(rec.inputs[k].spindle_rpm));
        smax = std::max(smax, std::abs(rec.inputs[k].spindle_rpm));
      }
      p.varying = dmax - dmin > 0.05 * p.depth_m || smax - smin > 0.01 * p.rpm;
      p.depth_min_m = dmin;
      p.depth_max_m = dmax;
      p.rpm_min = smin;
      p.rpm_max = smax;
      if (p.onset_depth_m > 0.0) {
        for (std::size_t k = a; k < j; ++k) {
          if (rec.inputs[k].depth >= p.onset_depth_m) {
            p.onset_t = r.samples[k].t;
            break;
          }
        }
      }
      for (std::size_t k = a; k < j; ++k) {
        if (r.samples[k].chatter_online) {
          p.flag_t = r.samples[k].t;
          break;
        }
      }
      r.passes.push_back(p);
      j = j0;
    }
    i = j;
  }
  return r;
}

}  // namespace dexelmill::analysis
