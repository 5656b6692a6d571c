#include "dexelmill/analysis/run.hpp"

#include "dexelmill/analysis/engagement_tables.hpp"

#include "dexelmill/analysis/chatter.hpp"
#include "dexelmill/analysis/lobes.hpp"
#include "dexelmill/output_fields.hpp"
#include "dexelmill/process.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <ctime>
#include <fmt/format.h>
#include "dexelmill/analysis/output.hpp"
#include <limits>
#include <unistd.h>

namespace dexelmill::analysis {

double thread_cpu_seconds() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

namespace {
// The path speed the scenario asks for at time t (m/s): the straight path's feed, the programme's
// move's F, -1 on a rapid or a dwell (no programmed feed).
double feed_at(const Scenario& sc, double t) {
  if (sc.straight()) return sc.feed;
  const PathSegment& seg = sc.program.segment(sc.program.segment_at(t));
  return seg.kind == PathSegment::Kind::feed || seg.kind == PathSegment::Kind::arc ? seg.speed : -1.0;
}
// The out-of-cut share of a stable cut by geometry, for the chatter criterion; -1 where the
// engagement is not defined (a path not along +x).
double nominal_out_of_cut(const Scenario& sc) {
  try {
    const Engagement e = engagement_of(sc);
    const Tool tool = Tool::compile(sc.model.tool);
    return nominal_out_of_cut_fraction(tool.angle.data(), tool.teeth, e.entry, e.exit);
  } catch (const ConfigError&) {
    return -1.0;
  }
}
}  // namespace

namespace {

// RMS (m) over [t0, t1) of the deflection x - u minus its mean over one tooth period around each
// sample: what repeats every tooth (the forced vibration) and what changes slowly (entry, exit)
// are removed, the non-synchronous vibration stays.
double nonsync_rms(const std::vector<Sample>& s, const std::vector<ControlSample>& c, int teeth, double t0, double t1) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < s.size() && i < c.size(); ++i) {
    if (s[i].t < t0 || s[i].t >= t1 || !(c[i].rpm > 0.0) || i == 0) continue;
    const double cycle = s[i].t - s[i - 1].t;
    if (!(cycle > 0.0)) continue;
    const auto half = static_cast<std::size_t>(std::lround(0.5 * 60.0 / (c[i].rpm * teeth) / cycle));
    if (i < half || i + half >= s.size()) continue;
    double mx = 0.0, my = 0.0;
    for (std::size_t k = i - half; k <= i + half; ++k) {
      mx += s[k].x - s[k].u_x;
      my += s[k].y - s[k].u_y;
    }
    const double m = static_cast<double>(2 * half + 1);
    const double dx = s[i].x - s[i].u_x - mx / m, dy = s[i].y - s[i].u_y - my / m;
    sum += dx * dx + dy * dy;
    ++n;
  }
  return n > 0 ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
}

}  // namespace

void summarise_control(ControlSummary& c, const std::vector<Sample>& samples, const std::vector<ControlSample>& control,
                       int teeth) {
  struct {
    const std::vector<Sample>& samples;
    const std::vector<ControlSample>& control;
  } r{samples, control};
  for (const Sample& p : samples) {
    if (p.chatter_online) {
      c.first_flag_s = p.t;
      break;
    }
  }
  if (r.control.empty()) return;
  c.speed_changes = 0;
  double last_in_cut = -1.0;
  for (std::size_t i = 0; i < r.control.size() && i < r.samples.size(); ++i) {
    if (r.samples[i].cutting_dexels > 0 || r.samples[i].chip_max > 0.0) last_in_cut = r.samples[i].t;
  }
  for (std::size_t i = 1; i < r.control.size(); ++i) {
    const ControlSample& a = r.control[i - 1];
    const ControlSample& b = r.control[i];
    if (b.spindle_override != a.spindle_override && b.spindle_override != 1.0) {
      // Asked for; whether the spindle followed is seen half a second later.
      std::size_t k = i;
      while (k + 1 < r.control.size() && k + 1 < r.samples.size() && r.samples[k].t < r.samples[i].t + 0.5) ++k;
      if (std::abs(r.control[k].rpm - a.rpm) <= 0.005 * a.rpm) {
        if (c.unapplied_s < 0.0) c.unapplied_s = r.samples[i].t;
        continue;
      }
      ++c.speed_changes;
      if (c.change_s < 0.0) {
        // The spindle's own speeds: at the change, and half a second later (it follows the
        // override at a limited rate, or as fast as LinuxCNC applies it).
        c.change_s = r.samples[i].t;
        c.rpm_from = a.rpm;
        c.rpm_to = r.control[k].rpm;
      }
    }
  }
  if (c.change_s >= 0.0) {
    c.vibration_before_m = nonsync_rms(r.samples, r.control, teeth, c.change_s - 1.0, c.change_s);
    c.vibration_after_m = nonsync_rms(r.samples, r.control, teeth, last_in_cut - 1.0, last_in_cut);
  }
  bool acted = false;
  for (const ControlSample& p : r.control) acted = acted || p.feed_scale < 1.0;
  if (c.force_limit > 0.0 && acted) {
    for (std::size_t i = 0; i < r.control.size(); ++i) {
      const ControlSample& p = r.control[i];
      const double t = r.samples[i].t;
      if (c.limit_reached_s < 0.0 && p.force >= c.force_limit) c.limit_reached_s = t;
      c.min_feed_scale = std::min(c.min_feed_scale, p.feed_scale);
      if (c.limit_reached_s >= 0.0 && t >= c.limit_reached_s + 0.25 && p.feed_scale < 1.0 && p.depth > 0.0) {
        c.held_max_deviation = std::max(c.held_max_deviation, std::abs(p.force - c.force_limit) / c.force_limit);
      }
      if (t <= last_in_cut) c.last_feed_scale = p.feed_scale;
    }
  }
}

std::size_t memory_budget_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page = sysconf(_SC_PAGESIZE);
  constexpr std::size_t kCap = std::size_t{4} << 30;  // 4 GiB: ~40 million recorded cycles
  if (pages <= 0 || page <= 0) return kCap;
  return std::min(kCap, static_cast<std::size_t>(pages) / 4 * static_cast<std::size_t>(page));
}

std::size_t run_memory_bytes(const Scenario& scenario, const RunOptions& options) {
  const std::size_t state = sizeof(Simulator) + static_cast<std::size_t>(scenario.model.material_bytes());
  return state + (options.record ? (scenario.cycles() + 1) * sizeof(Sample) : 0);
}

namespace {
std::string bytes_text(double b) {
  if (b >= 1e9) return fmt::format("{:.1f} GB", b / 1e9);
  if (b >= 1e6) return fmt::format("{:.0f} MB", b / 1e6);
  return fmt::format("{:.0f} kB", b / 1e3);
}
}  // namespace

RunResult run(const Scenario& scenario, const RunOptions& options) {
  scenario.validate();
  const std::size_t need = run_memory_bytes(scenario, options);
  if (const std::size_t budget = memory_budget_bytes(); need > budget) {
    throw ConfigError(fmt::format(
        "{}: the run would hold about {} in memory: {} cycles (simulation.duration = {:g} s over "
        "cycles of {:g} s) recorded at {} B each, and the material ({} B per dexel of "
        "workpiece.capacity = {} in the single field) over {} slices; allowed: {} (a quarter of this machine's memory, at most 4 GiB). Shorten "
        "simulation.duration, raise simulation.dt or lower workpiece.capacity",
        scenario.source, bytes_text(static_cast<double>(need)), scenario.cycles(), scenario.duration,
        scenario.model.cycle_time(), sizeof(Sample), DexelField::bytes_per_dexel(),
        scenario.model.workpiece.capacity, scenario.model.material_layers(), bytes_text(static_cast<double>(budget))));
  }
  RunResult result;
  ControlSummary& cs = result.control_summary;
  StabilityTable table;
  if (options.control) table = stability_table(scenario, &cs.note, options.jobs);
  Process process(scenario.model, Process::Direction::fixed, options.control ? &scenario.control : nullptr,
                  std::move(table));
  // The tables of the engagements the controller measures in the cut, when it asks for them
  // (computed here, between two cycles: the run is offline, its result the same as if the HIL's
  // worker had computed them beside the loop in no time).
  std::unique_ptr<EngagementTables> tables;
  if (options.control && !process.controller()->table().empty()) {
    tables = std::make_unique<EngagementTables>(scenario.straight_cut(), scenario.control, options.jobs);
  }
  const Simulator& sim = process.simulator();
  const double direction = scenario.model.clockwise ? -1.0 : 1.0;  // the process's signed speed
  const bool control = options.control;
  const std::size_t cycles = scenario.cycles();
  if (options.record) result.samples.reserve(cycles + 1);
  const double cycle = scenario.model.cycle_time();
  RunSummary& s = result.summary;
  s.dexels_initial = sim.dexel_count();
  s.workpiece_area_initial_m2 = sim.area();
  s.workpiece_volume_initial_m3 = sim.volume();
  s.slices = sim.slices();
  s.state_bytes = sim.state_bytes();
  s.fx = {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(), 0.0};
  s.fy = s.fx;
  s.torque = s.fx;

  ProcessOutput po;
  const Output& out = po.sim;
  if (control) {
    cs.on = true;
    cs.force_limit = scenario.control.force_limit;
    if (options.record) result.control.reserve(cycles + 1);
  }
  const Controller::Out& co = po.control;
  double path_t = 0.0, spindle = -1.0;
  const std::size_t cap = 50 * cycles + 1;
  const std::size_t report_every = std::max<std::size_t>(1, cycles / 100);
  const double cpu0 = thread_cpu_seconds();
  for (std::size_t n = 0; control ? path_t <= scenario.duration + 0.5 * cycle && n <= cap : n <= cycles; ++n) {
    Input in = scenario.input_at(control ? path_t : static_cast<double>(n) * cycle);
    const double programmed_rpm = in.spindle_rpm;
    if (control) {
      // The override path: the spindle follows the programmed speed times the override at a
      // limited rate (rev/min per s).
      const double target = programmed_rpm * co.spindle_override;
      const double step = scenario.control.spindle_rate * cycle;
      spindle = spindle < 0.0 ? target : std::clamp(target, spindle - step, spindle + step);
      in.spindle_rpm = spindle;
    }
    const bool was_flagged = po.chatter.on;
    // The programme's path speed at scale 1 (as LinuxCNC's motion.requested-vel): the segment's F;
    // unknown (-1) on a rapid or a dwell.
    const double programmed_feed = control ? feed_at(scenario, path_t) : -1.0;
    const Result r = process.update(
        {in.u_x, in.u_y, direction * in.spindle_rpm, in.depth, programmed_rpm, programmed_feed}, po);
    if (tables) tables->serve(po, process);
    if (control) {
      // As LinuxCNC: the adaptive feed scales the moves after M52 P1 only (a straight-path
      // scenario has no M-codes: always).
      const bool scaled = scenario.straight() ||
                          scenario.program.segment(scenario.program.segment_at(path_t)).adaptive_feed;
      const double applied = scaled ? co.feed_scale : 1.0;
      if (options.record) {
        result.control.push_back({programmed_rpm, in.spindle_rpm, co.spindle_override, applied, path_t, co.force,
                                  co.critical_depth, co.stable_rpm, in.depth});
      }
      if (po.chatter.on && co.no_stable_speed) cs.no_stable_speed = true;
      path_t += applied * cycle;
    }
    if (po.chatter.on) {
      s.online.flagged_s += cycle;
      if (!was_flagged) {
        ++s.online.rises;
        if (s.online.first_flag_s < 0.0) s.online.first_flag_s = out.t;
      }
    }
    if (r == Result::invalid_input) ++s.invalid_cycles;
    s.flags |= out.flags;
    if (r == Result::halted && s.halted.t < 0.0) {
      s.halted = {out.t, out.x, out.y, scenario.straight() ? 0 : scenario.program.segment(scenario.program.segment_at(out.t)).line};
    }
    if (!scenario.straight() && s.rapid_in_material.t < 0.0 && (out.cutting_dexels > 0 || out.chip_max > 0.0) && n > 0) {
      // The move that ran during this cycle (the end of the previous one).
      const PathSegment& seg = scenario.program.segment(scenario.program.segment_at(out.t - 0.5 * cycle));
      // A rapid that moves the tool sideways through material (a retract straight up from the
      // wall it has just cut is what every programme does).
      const std::size_t k = scenario.program.segment_at(out.t - 0.5 * cycle);
      const bool sideways = norm(seg.to - scenario.program.from(k)) > scenario.model.tolerance;
      if (seg.kind == PathSegment::Kind::rapid && sideways) s.rapid_in_material = {out.t, out.x, out.y, seg.line};
    }
    if (out.chip_max > s.largest_chip.max_m) {
      // The move that ran during this cycle (the end of the previous one).
      const double at = out.t - 0.5 * cycle;
      const double speed = std::max(0.0, feed_at(scenario, at));
      const int line = scenario.straight() ? 0 : scenario.program.segment(scenario.program.segment_at(at)).line;
      const double turns_per_tooth_s = std::abs(in.spindle_rpm) / 60.0 * scenario.model.tool.teeth;
      s.largest_chip = {out.chip_max, out.t, turns_per_tooth_s > 0.0 ? std::abs(speed) / turns_per_tooth_s : 0.0, line};
    }
    if (options.record) {
      result.samples.push_back({out.t, out.u_x, out.u_y, out.x, out.y, out.fx, out.fy, out.torque,
                                out.spindle_angle, out.fz, out.chip_max, out.dexels, out.cutting_dexels,
                                out.flags, po.chatter.on, po.chatter.growth_per_s, in.depth});
    }
    auto acc = [](Stats& st, double v) {
      st.min = std::min(st.min, v);
      st.max = std::max(st.max, v);
    };
    acc(s.fx, out.fx);
    acc(s.fy, out.fy);
    acc(s.torque, out.torque);
    if (options.progress && n % report_every == 0) {
      options.progress(control ? std::min(1.0, path_t / scenario.duration) : static_cast<double>(n) / cycles);
    }
  }
  if (tables) cs.engagement_tables = tables->notes();
  if (control) {
    summarise_control(cs, result.samples, result.control, sim.tool().teeth);
    cs.programme_stretch = scenario.duration > 0.0 ? out.t / scenario.duration : 1.0;
  }
  s.cpu_time_s = thread_cpu_seconds() - cpu0;
  s.steps = out.steps;
  s.simulated_time_s = out.t;
  s.rtf = s.simulated_time_s > 0.0 ? s.cpu_time_s / s.simulated_time_s : 0.0;
  s.dexels_final = out.dexels;
  s.workpiece_area_final_m2 = sim.area();
  s.workpiece_volume_final_m3 = sim.volume();
  if (options.record) result.workpiece = material_intervals(sim);
  if (options.record && sim.layered()) result.height_map = height_map(sim);
  if (options.progress) options.progress(1.0);

  if (options.record) {
    s.window = steady_window(scenario, result.samples);
    if (s.window.found) {
      double fx = 0.0, fy = 0.0, tq = 0.0;
      for (std::size_t i = s.window.begin; i < s.window.end; ++i) {
        fx += result.samples[i].fx;
        fy += result.samples[i].fy;
        tq += result.samples[i].torque;
      }
      const double n = static_cast<double>(s.window.end - s.window.begin);
      s.fx.mean = fx / n;
      s.fy.mean = fy / n;
      s.torque.mean = tq / n;
    }
    if (scenario.model.structure.kind != StructureKind::rigid && s.window.found) {
      const double feed_per_tooth = scenario.feed * 60.0 / (scenario.rpm * scenario.model.tool.teeth);
      // Sampled once per period of the cut: a tooth period, or a revolution for variable pitch.
      const double period = Tool::compile(scenario.model.tool).period_angle / (scenario.rpm * 2.0 * kPi / 60.0);
      // From full immersion to the end of the run (or until the tool reaches the far end).
      const ChatterResult c = detect_chatter(result.samples, s.window.begin, s.window.cut_end,
                                             period, feed_per_tooth, nominal_out_of_cut(scenario));
      s.chatter = {true, c.decided, c.stable, c.chatter_frequency_rad_s, c.out_of_cut_fraction,
                   c.growth_ratio, c.nonsync_rms_m, c.growth_per_s, c.growth_se_per_s, c.undecided, c.reason};
    }
  }
  return result;
}

std::vector<DexelInterval> material_intervals(const Simulator& sim) {
  std::vector<DexelInterval> out;
  const double m = sim.mirror_y();  // back from the simulator's frame
  if (!sim.general()) {
    const DexelField& f = sim.field();
    for (std::size_t i = 0; i < f.size(); ++i) {
      const std::size_t k = m > 0.0 ? i : f.size() - 1 - i;  // ascending y
      out.push_back({0, m * f.y(k), std::min(f.x_start(k), f.x_end()), f.x_end()});
    }
    return out;
  }
  // A layered workpiece: its top layer (the first a programme cuts).
  const DexelGrid& g = sim.layered() ? sim.grid(sim.slices() - 1) : sim.grid();
  for (int a = 0; a < 2; ++a) {
    const DexelGrid::Family& fam = g.family(a);
    for (int n = 0; n < fam.lines; ++n) {
      const int k = (a == 0 && m < 0.0) ? fam.lines - 1 - n : n;  // ascending y on lines along x
      for (int i = 0; i < g.count(a, k); ++i) {
        const DexelGrid::Interval& iv = g.interval(a, k, i);
        if (a == 0) {
          out.push_back({0, m * fam.v(k), iv.lo.u, iv.hi.u});
        } else {  // along y: mirrored, the interval's ends swap
          out.push_back({1, fam.v(k), m > 0.0 ? iv.lo.u : -iv.hi.u, m > 0.0 ? iv.hi.u : -iv.lo.u});
        }
      }
    }
  }
  return out;
}

HeightMap height_map(const Simulator& sim) {
  HeightMap h;
  const HeightField& f = sim.floor();
  h.nx = f.nx();
  h.ny = f.ny();
  h.cell = f.cell();
  h.x0 = f.origin().x;
  h.bottom = f.bottom();
  const bool mirrored = sim.mirror_y() < 0.0;  // the simulator's frame is mirrored at y = 0
  h.y0 = mirrored ? -(f.origin().y + h.ny * h.cell) : f.origin().y;
  h.top = h.bottom;
  h.tops.resize(static_cast<std::size_t>(h.nx) * h.ny);
  for (int j = 0; j < h.ny; ++j) {
    const int js = mirrored ? h.ny - 1 - j : j;
    for (int i = 0; i < h.nx; ++i) {
      const double z = f.top_of(i, js);
      h.top = std::max(h.top, z);
      h.tops[static_cast<std::size_t>(j) * h.nx + i] = static_cast<float>(z);
    }
  }
  return h;
}

void write_height_map_npy(const std::string& path, const HeightMap& h) {
  // NumPy's format 1.0: magic, version, header length, a dict padded to a multiple of 64 bytes.
  std::string header = fmt::format("{{'descr': '<f4', 'fortran_order': False, 'shape': ({}, {}), }}", h.ny, h.nx);
  const std::size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  std::string out = "\x93NUMPY";
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>((header.size() >> 8) & 0xff);
  out += header;
  static_assert(std::endian::native == std::endian::little, "the .npy header says little-endian");
  out.append(reinterpret_cast<const char*>(h.tops.data()), h.tops.size() * sizeof(float));
  write_file(path, out);
}

double grid_lines(const WorkpieceParams& w) {
  return std::ceil((w.x_end - w.x_begin) / w.spacing) + std::ceil((w.y_end - w.y_begin) / w.spacing);
}

namespace {
// Where the line p + s dir meets the workpiece's material first: [enter, exit] in s (m); false
// when it meets none.
bool first_material(const Outline& o, Vec2 p, Vec2 dir, double* enter, double* exit) {
  const std::vector<double> s = crossings_along(o, p, dir);
  if (s.size() < 2) return false;
  *enter = s[0];
  *exit = s[1];
  return true;
}
constexpr int kBandOffsets = 64;  // lines across the disc's band, for the entry of a straight cut
}  // namespace

double mean_torque(const std::vector<Sample>& samples, double t0, double t1) {
  double sum = 0.0;
  int n = 0;
  for (const Sample& q : samples) {
    if (q.t >= t0 && q.t < t1) {
      sum += q.torque;
      ++n;
    }
  }
  return n > 0 ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

double entry_distance(const Scenario& scenario) {
  const double r = scenario.model.tool.radius;
  const Vec2 dir{std::cos(scenario.feed_direction), std::sin(scenario.feed_direction)};
  const Vec2 side{-dir.y, dir.x};
  const Outline outline = scenario.model.workpiece.shape();
  double s = -std::numeric_limits<double>::infinity();
  for (int k = 0; k <= kBandOffsets; ++k) {
    const double off = r * (2.0 * k / kBandOffsets - 1.0);
    double enter = 0.0, exit = 0.0;
    if (first_material(outline, scenario.start + off * side, dir, &enter, &exit)) s = std::max(s, enter);
  }
  return s;
}

Window steady_window(const Scenario& scenario, const std::vector<Sample>& samples) {
  Window w;
  const Model& m = scenario.model;
  if (!scenario.straight() || scenario.rpm <= 0.0 || scenario.feed <= 0.0) return w;
  const double feed_per_rev = scenario.feed * 60.0 / scenario.rpm;
  // The cut is steady while the front half of the tool disc meets the same material: from when
  // the last point of it has entered (plus a feed per revolution: the teeth then cut the chip
  // of a full cut) until its first point reaches the far side. For each lateral offset w of the
  // band the disc sweeps, the line at w meets the material over [enter, exit]; the disc's front
  // point on it lies sqrt(R^2 - w^2) ahead of the centre. Lines that meet no material (a tool
  // overhanging the workpiece's edge) do not count.
  const double r = m.tool.radius;
  const Vec2 dir{std::cos(scenario.feed_direction), std::sin(scenario.feed_direction)};
  const Vec2 side{-dir.y, dir.x};
  const Outline outline = m.workpiece.shape();
  constexpr int kOffsets = kBandOffsets;
  double s_in = -std::numeric_limits<double>::infinity(), s_out = std::numeric_limits<double>::infinity();
  bool any = false;
  for (int k = 0; k <= kOffsets; ++k) {
    const double off = r * (2.0 * k / kOffsets - 1.0);
    double enter = 0.0, exit = 0.0;
    if (!first_material(outline, scenario.start + off * side, dir, &enter, &exit)) continue;
    const double ahead = std::sqrt(std::max(0.0, r * r - off * off));
    s_in = std::max(s_in, enter - ahead);
    s_out = std::min(s_out, exit - ahead);
    any = true;
  }
  if (!any) return w;
  const auto along = [&](const Sample& q) { return dot(Vec2{q.x, q.y} - scenario.start, dir); };
  std::size_t begin = samples.size();
  for (std::size_t i = 1; i < samples.size(); ++i) {
    if (along(samples[i]) >= s_in + feed_per_rev) {
      begin = i;
      break;
    }
  }
  std::size_t last = begin;
  while (last < samples.size() && along(samples[last]) <= s_out) ++last;
  if (begin >= samples.size() || last <= begin) return w;
  const double cycle = m.cycle_time();
  const double rev_time = 60.0 / scenario.rpm;
  const double available = static_cast<double>(last - begin) * cycle;
  const int revs = static_cast<int>(std::floor(available / rev_time + 1e-9));
  if (revs < 1) return w;
  w.found = true;
  w.begin = begin;
  w.cut_end = last;
  w.end = begin + static_cast<std::size_t>(std::llround(revs * rev_time / cycle));
  w.end = std::min(w.end, last);
  w.revolutions = revs;
  return w;
}

namespace {
template <class Text>
std::vector<std::string> describe(std::uint32_t flags, Text text) {
  std::vector<std::string> out;
  for (const FlagText& f : flag_texts()) {
    if (flags & f.bit) out.push_back(text(f));
  }
  return out;
}
}  // namespace

std::vector<std::string> flag_names(std::uint32_t flags) {
  return describe(flags, [](const FlagText& f) { return std::string(f.name); });
}

std::vector<std::string> flag_warnings(std::uint32_t flags) {
  return describe(flags, [](const FlagText& f) { return fmt::format("{}: {}", f.name, f.meaning); });
}

nlohmann::json to_json(const RunSummary& s, const Scenario& sc) {
  nlohmann::json j;
  j["scenario"] = sc.source;
  j["scheme"] = to_string(sc.model.scheme);
  j["steps"] = s.steps;
  j["simulated_time_s"] = s.simulated_time_s;
  j["cpu_time_s"] = s.cpu_time_s;
  j["rtf"] = s.rtf;
  j["dexels_initial"] = s.dexels_initial;
  j["dexels_final"] = s.dexels_final;
  j["state_bytes"] = s.state_bytes;
  const WorkpieceParams& wp = sc.model.workpiece;
  j["material_model"] = wp.general ? "general" : "single";
  if (wp.general) {
    j["state_bytes_per_interval"] = DexelGrid::bytes_per_interval();
    j["intervals_per_dexel"] = wp.intervals;
  } else {
    j["state_bytes_per_dexel"] = DexelField::bytes_per_dexel();
  }
  j["workpiece_area_initial_m2"] = s.workpiece_area_initial_m2;
  j["workpiece_area_final_m2"] = s.workpiece_area_final_m2;
  j["slices"] = s.slices;
  if (wp.layered) {
    j["workpiece_volume_initial_m3"] = s.workpiece_volume_initial_m3;
    j["workpiece_volume_final_m3"] = s.workpiece_volume_final_m3;
    j["layers_z_m"] = wp.layers;
  }
  // Keys from the field table (output_fields.hpp): name, statistic, unit (fx_min_n, torque_mean_nm).
  auto put = [&](const char* name, const Stats& st) {
    const FieldView f = find_field(name);
    j[stat_key(f, "min")] = st.min;
    j[stat_key(f, "max")] = st.max;
    if (s.window.found) {
      j[stat_key(f, "mean")] = st.mean;
    } else {
      j[stat_key(f, "mean")] = nullptr;
    }
  };
  put("fx", s.fx);
  put("fy", s.fy);
  put("torque", s.torque);
  nlohmann::json w;
  w["found"] = s.window.found;
  w["revolutions"] = s.window.revolutions;
  w["first_cycle"] = s.window.begin;
  w["end_cycle"] = s.window.end;
  j["mean_window"] = w;
  j["flags"] = flag_names(s.flags);
  if (s.rapid_in_material.t >= 0.0) j["flags"].push_back("rapid_in_material");
  const auto event = [](const RunSummary::Event& e) {
    return nlohmann::json{{"t_s", e.t}, {"x_m", e.x}, {"y_m", e.y}, {"line", e.line}};
  };
  if (s.halted.t >= 0.0) j["halted"] = event(s.halted);
  if (s.rapid_in_material.t >= 0.0) j["rapid_in_material"] = event(s.rapid_in_material);
  if (s.largest_chip.t >= 0.0) {
    j["largest_chip"] = {{"chip_m", s.largest_chip.max_m}, {"t_s", s.largest_chip.t},
                         {"feed_per_tooth_m", s.largest_chip.feed_per_tooth_m}, {"line", s.largest_chip.line}};
  }
  if (!sc.straight()) j["programme"] = sc.program_source;
  j["invalid_cycles"] = s.invalid_cycles;
  j["online_chatter"] = {{"first_flag_s", s.online.first_flag_s < 0.0 ? nlohmann::json(nullptr) : nlohmann::json(s.online.first_flag_s)},
                         {"rises", s.online.rises},
                         {"flagged_s", s.online.flagged_s}};
  if (s.chatter.evaluated) {
    j["stable"] = s.chatter.stable;
    j["chatter_frequency_rad_s"] = s.chatter.stable ? nlohmann::json(nullptr)
                                                    : nlohmann::json(s.chatter.chatter_frequency_rad_s);
    j["out_of_cut_fraction"] = s.chatter.out_of_cut_fraction;
    j["chatter"] = {{"decided", s.chatter.decided},
                    {"reason", s.chatter.reason},
                    {"growth_ratio", s.chatter.growth_ratio},
                    {"nonsync_rms_m", s.chatter.nonsync_rms_m},
                    {"growth_per_s", s.chatter.growth_per_s},
                    {"growth_se_per_s", s.chatter.growth_se_per_s},
                    {"undecided", s.chatter.undecided},
                    {"dominant_nonsync_frequency_rad_s", s.chatter.chatter_frequency_rad_s}};
  }
  return j;
}

void write_workpiece_csv(const std::string& path, const std::vector<DexelInterval>& dexels) {
  OutputFile f(path);
  f.write("axis,at_m,start_m,end_m\n");
  for (const DexelInterval& d : dexels) {
    f.write(fmt::format("{},{:.12g},{:.12g},{:.12g}\n", d.axis == 0 ? 'x' : 'y', d.at, d.start, d.end));
  }
  f.commit();
}

void write_control_csv(const std::string& path, const RunResult& r) {
  OutputFile f(path);
  f.write("t_s,programmed_rpm,rpm,spindle_override,feed_scale,path_time_s,force_n,critical_depth_m,stable_rpm,depth_m,"
          "chatter,chatter_growth_per_s\n");
  fmt::memory_buffer line;
  for (std::size_t i = 0; i < r.control.size() && i < r.samples.size(); ++i) {
    const ControlSample& c = r.control[i];
    const Sample& s = r.samples[i];
    line.clear();
    fmt::format_to(std::back_inserter(line), "{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{},{:.4g}\n",
                   s.t, c.programmed_rpm, c.rpm, c.spindle_override, c.feed_scale, c.path_time, c.force,
                   c.critical_depth, c.stable_rpm, c.depth, s.chatter_online ? 1 : 0, s.chatter_growth_per_s);
    f.write({line.data(), line.size()});
  }
  f.commit();
}

nlohmann::json to_json(const ControlSummary& c) {
  const auto opt = [](double v, bool given) { return given ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json j = {{"note", c.note},
                      {"first_flag_s", opt(c.first_flag_s, c.first_flag_s >= 0.0)},
                      {"speed_changes", c.speed_changes},
                      {"no_stable_speed", c.no_stable_speed},
                      {"override_not_applied_s", opt(c.unapplied_s, c.unapplied_s >= 0.0)},
                      {"programme_stretch", c.programme_stretch},
                      {"engagement_tables", c.engagement_tables}};
  if (c.change_s >= 0.0) {
    j["speed_change"] = {{"t_s", c.change_s}, {"rpm_from", c.rpm_from}, {"rpm_to", c.rpm_to},
                         {"vibration_before_m", c.vibration_before_m}, {"vibration_after_m", c.vibration_after_m}};
  }
  if (c.force_limit > 0.0) {
    j["adaptive_feed"] = {{"force_limit_n", c.force_limit},
                          {"limit_reached_s", opt(c.limit_reached_s, c.limit_reached_s >= 0.0)},
                          {"held_max_deviation", c.held_max_deviation},
                          {"min_feed_scale", c.min_feed_scale},
                          {"last_feed_scale", c.last_feed_scale}};
  }
  return j;
}

namespace {

// timeseries.csv: the fields (output_fields.hpp) a run records per cycle, in this order, with the
// significant digits each is written with (--exact: 17 for every real field).
struct Column {
  const char* field;
  int digits;
  double (*get)(const Sample&) noexcept;
};
constexpr Column kTimeseries[] = {
    {"t", 9, [](const Sample& s) noexcept { return s.t; }},
    {"u_x", 12, [](const Sample& s) noexcept { return s.u_x; }},
    {"u_y", 12, [](const Sample& s) noexcept { return s.u_y; }},
    {"x", 12, [](const Sample& s) noexcept { return s.x; }},
    {"y", 12, [](const Sample& s) noexcept { return s.y; }},
    {"fx", 9, [](const Sample& s) noexcept { return s.fx; }},
    {"fy", 9, [](const Sample& s) noexcept { return s.fy; }},
    {"torque", 9, [](const Sample& s) noexcept { return s.torque; }},
    {"dexels", 0, [](const Sample& s) noexcept { return static_cast<double>(s.dexels); }},
    {"cutting_dexels", 0, [](const Sample& s) noexcept { return static_cast<double>(s.cutting_dexels); }},
    {"chip_max", 9, [](const Sample& s) noexcept { return s.chip_max; }},
    {"fz", 9, [](const Sample& s) noexcept { return s.fz; }},
    {"chatter", 0, [](const Sample& s) noexcept { return s.chatter_online ? 1.0 : 0.0; }},
    {"chatter_growth", 4, [](const Sample& s) noexcept { return s.chatter_growth_per_s; }},
    {"depth", 9, [](const Sample& s) noexcept { return s.depth; }},
};

}  // namespace

std::string timeseries_header() {
  std::string h;
  for (const Column& c : kTimeseries) {
    const FieldView f = find_field(c.field);
    if (f.name == nullptr) throw std::logic_error(fmt::format("timeseries.csv: no output field {}", c.field));
    if (!h.empty()) h += ',';
    h += csv_column(f);
  }
  return h;
}

std::string outputs_markdown() {
  std::string s = "| field | unit | type | Python | timeseries.csv | FMU | HAL pin | meaning |\n|---|---|---|---|---|---|---|---|\n";
  const auto row = [&](const FieldView& f, bool python) {
    std::string csv, fmu;
    for (const Column& c : kTimeseries) {
      if (std::string_view(c.field) == f.name) csv = fmt::format("`{}`", csv_column(f));
    }
    for (const char* n : kFmuOutputs) {
      if (std::string_view(n) == f.name) fmu = "yes";
    }
    const char* type = f.type == FieldType::real ? "real" : f.type == FieldType::integer ? "integer"
                       : f.type == FieldType::boolean ? "boolean" : "bits";
    s += fmt::format("| `{}` | {} | {} | {} | {} | {} | {} | {} |\n", f.name, f.unit, type, python ? "Output" : "Process",
                     csv, fmu, f.hal != nullptr ? fmt::format("`dexelmill.{}`", f.hal) : "", f.meaning);
  };
  for (const OutputField& f : kOutputFields) row(find_field(f.name), true);
  for (const ProcessField& f : kProcessFields) row(find_field(f.name), false);
  return s;
}

std::string hal_pin_declarations() {
  std::string s;
  const auto pin = [&](const FieldView& f) {
    if (f.hal == nullptr) return;
    std::string name = f.hal;
    for (char& c : name) c = c == '-' ? '_' : c;
    const char* type = f.type == FieldType::real ? "float" : f.type == FieldType::integer ? "s32"
                       : f.type == FieldType::boolean ? "bit" : "u32";
    const std::string unit = f.unit[0] != 0 ? fmt::format(" ({})", f.unit) : "";
    s += fmt::format("pin out {} {} \"{}{}\";\n", type, name, f.meaning, unit);
  };
  for (const OutputField& f : kOutputFields) pin(find_field(f.name));
  for (const ProcessField& f : kProcessFields) pin(find_field(f.name));
  return s;
}

void write_timeseries_csv(const std::string& path, const std::vector<Sample>& samples, bool exact) {
  OutputFile f(path);
  f.write(timeseries_header() + "\n");
  fmt::memory_buffer line;
  for (const Sample& s : samples) {
    line.clear();
    bool first = true;
    for (const Column& c : kTimeseries) {
      if (!first) line.push_back(',');
      first = false;
      const double v = c.get(s);
      if (c.digits == 0) {
        fmt::format_to(std::back_inserter(line), "{}", static_cast<long long>(v));
      } else {  // --exact: 17 significant digits, every value reads back to the same double
        fmt::format_to(std::back_inserter(line), "{:.{}g}", v, exact ? 17 : c.digits);
      }
    }
    line.push_back('\n');
    f.write({line.data(), line.size()});
  }
  f.commit();
}

}  // namespace dexelmill::analysis
