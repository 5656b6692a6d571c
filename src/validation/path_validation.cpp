#include "dexelmill/validation/path_validation.hpp"

#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "dexelmill/analysis/output.hpp"
#include "dexelmill/analysis/run.hpp"
#include "dexelmill/config/scenario.hpp"
#include "dexelmill/simulator.hpp"

namespace dexelmill::analysis {

namespace {

Vec2 rotate(Vec2 p, double a) { return rotated(p, a); }

void set_outline(Scenario* sc, const Outline& o) {
  sc->model.workpiece.general = true;
  sc->model.workpiece.set_outline(o);
}

PathCase make(std::string group, std::string id, std::string what, double error, double bound, std::string detail) {
  return make_case(std::move(group), std::move(id), std::move(what), error, bound, std::move(detail));
}

// G2 / G3 full slot on a 40 mm path radius (Table 1, N = 4, 2000 rpm, 10 mm/s).
PathCase arc_case(bool ccw) {
  const std::string text = arc_slot_scenario(ccw);
  const Scenario sc = parse_scenario(text, ccw ? "g3.toml" : "g2.toml");
  const RunResult r = run(sc);
  // On the arc after one revolution, until the front comes near the block's face again.
  const double mean = mean_torque(r.samples, 2.0 + 0.5, 2.0 + kPi * 0.04 / 0.01 - 1.5);
  const double expected = 0.01 * 0.01 * 0.01 * (60.0 / 2000.0) * 1.0e8 / kPi;
  return make("arcs", ccw ? "g3_r40mm" : "g2_r40mm",
              fmt::format("{} full slot on a 40 mm path radius: mean torque = r_T a v tau k_t / pi", ccw ? "G3" : "G2"),
              100.0 * std::abs(mean / expected - 1.0), 0.5,
              fmt::format("mean torque {:.5f} N m, expected {:.5f} N m", mean, expected));
}

std::string points_json(const std::vector<Vec2>& p) {
  nlohmann::json a = nlohmann::json::array();
  for (const Vec2& q : p) a.push_back({q.x, q.y});
  return a.dump();
}

// The CAM-style programmes of examples/solid on its solid block: the removed volume against the
// independent reference (tools/solid_reference.py: rs274's own moves, Shapely slices of the swept
// discs below each height), 0.5 % (the height field's cells of R / 50 sample the cut's outline).
// A ball nose (examples/solid/ball.toml): against the reference's height map of 0.02 mm cells.
struct SolidProgramme {
  const char* name;
  const char* what;
  const char* scenario = "block";  // examples/solid/<scenario>.toml
};
constexpr SolidProgramme kSolidProgrammes[] = {
    {"plunge_pocket", "a plunge into the block, then offset passes"},
    {"ramp_pocket", "zig-zag ramps at 3.3 deg, the level cleared, a 7.1 deg ramp from that floor"},
    {"helix_pocket", "two helical entries (1 mm per turn), two levels"},
    {"drill_slot", "G81 and G83 (peck) drilling with the end mill, a slot through the holes"},
    {"arcs_xz_yz", "a G18 arc in XZ and a G19 arc in YZ crossing it"},
    {"ball_raster", "a ball-nose raster over a floor sloping 1 in 10", "ball"},
};

PathCase solid_case(const SolidProgramme& p, const std::string& dir, const std::string& source_dir) {
  const std::string d = dir + "/solid_" + p.name;
  make_directories(d);
  const std::string prog = source_dir + "/examples/solid/" + p.name + ".ngc";
  const Scenario sc =
      load_scenario(source_dir + "/examples/solid/" + p.scenario + ".toml", {"path.gcode=\"" + prog + "\""});
  RunOptions ro;
  ro.record = false;
  const RunResult r = run(sc, ro);
  const WorkpieceParams& w = sc.model.workpiece;
  const Outline o = w.shape();
  nlohmann::json block;
  block["outline"] = nlohmann::json::parse(points_json(o.outer));
  block["holes"] = nlohmann::json::array();
  for (const auto& h : o.holes) block["holes"].push_back(nlohmann::json::parse(points_json(h)));
  block["z"] = {w.z_bottom, w.z_top};
  block["radius"] = sc.model.tool.radius;
  block["corner_radius"] = sc.model.tool.corner_radius;
  block["origin"] = {sc.machine.origin.x, sc.machine.origin.y};
  block["top_z"] = sc.machine.top_z;
  write_file(d + "/block.json", block.dump(1));
  const std::string script = source_dir + "/tools/solid_reference.py";
  const std::string cmd =
      fmt::format("/usr/bin/python3 '{}' '{}' '{}' '{}'", script, d + "/block.json", prog, d + "/reference.json");
  if (std::system(cmd.c_str()) != 0) {
    throw std::runtime_error(fmt::format(
        "validate paths: the solid block's reference failed ({}); it needs Debian's python3-shapely and rs274 "
        "(scripts/setup.sh installs them)",
        cmd));
  }
  std::ifstream in(d + "/reference.json");
  const nlohmann::json ref = nlohmann::json::parse(in);
  const double expected = ref["volume_removed_m3"].get<double>();
  const double removed = r.summary.workpiece_volume_initial_m3 - r.summary.workpiece_volume_final_m3;
  const char* reference = sc.model.tool.corner_radius > 0.0 ? "a height map of 0.02 mm over rs274's moves"
                                                             : "Shapely slices over rs274's moves";
  return make("solid", p.name, fmt::format("{}: removed volume against {}", p.what, reference),
              100.0 * std::abs(removed / expected - 1.0), 0.5,
              fmt::format("dexelmill {:.3f} mm^3, reference {:.3f} mm^3", removed * 1e9, expected * 1e9));
}

// A programme on its workpiece, rigid: final area against shapely (outline minus the union of the
// swept discs), mean torque of each cutting segment against k_t a (its removed area per second)
// / omega.
std::vector<PathCase> programme_cases(const std::string& id, const std::string& what, const Scenario& sc,
                                      const std::string& dir, const std::string& source_dir) {
  const std::string d = dir + "/" + id;
  make_directories(d);
  RunResult r = run(sc);
  write_timeseries_csv(d + "/timeseries.csv", r.samples);
  write_workpiece_csv(d + "/workpiece.csv", r.workpiece);
  const WorkpieceParams& w = sc.model.workpiece;
  const Outline o = w.shape();
  nlohmann::json prog;
  prog["outline"] = nlohmann::json::parse(points_json(o.outer));
  prog["holes"] = nlohmann::json::array();
  for (const auto& h : o.holes) prog["holes"].push_back(nlohmann::json::parse(points_json(h)));
  prog["radius"] = sc.model.tool.radius;
  const Path& p = sc.program;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const PathSegment& s = p.segment(i);
    const char* kind = s.kind == PathSegment::Kind::arc ? "arc" : s.kind == PathSegment::Kind::rapid ? "rapid"
                       : s.kind == PathSegment::Kind::dwell ? "dwell" : "feed";
    prog["segments"].push_back({{"kind", kind},
                                {"from", {p.from(i).x, p.from(i).y}},
                                {"to", {s.to.x, s.to.y}},
                                {"centre", {s.centre.x, s.centre.y}},
                                {"turn", s.turn},
                                {"cuts", std::max(p.depth_from(i), s.depth_end) > 0.0}});
  }
  write_file(d + "/program.json", prog.dump(1));
  const std::string script = source_dir + "/tools/shapely_reference.py";
  const std::string cmd = fmt::format("/usr/bin/python3 '{}' '{}' '{}'", script, d + "/program.json", d + "/reference.json");
  if (std::system(cmd.c_str()) != 0) {
    throw std::runtime_error(fmt::format(
        "validate paths: the independent reference failed ({}); it needs Debian's python3-shapely "
        "(scripts/setup.sh installs it)", cmd));
  }
  std::ifstream in(d + "/reference.json");
  const nlohmann::json ref = nlohmann::json::parse(in);
  std::vector<PathCase> out;
  const double a_ref = ref["area_final_m2"].get<double>(), a_sim = r.summary.workpiece_area_final_m2;
  const double removed_ref = ref["area_initial_m2"].get<double>() - a_ref;
  out.push_back(make("programmes", id + "_area", what + ": final area against shapely",
                     100.0 * std::abs(a_sim / a_ref - 1.0), 0.5,
                     fmt::format("dexelmill {:.2f} mm^2, shapely {:.2f} mm^2 (removed {:.2f} mm^2)", a_sim * 1e6, a_ref * 1e6,
                                 removed_ref * 1e6)));
  // Per segment: the mean torque while it runs against the area rate shapely gives for it, for
  // the segments that run for at least 5 revolutions and remove at a rate of at least a fifth of
  // a full slot (the rest are transitions whose torque follows the previous segment's lag).
  const double omega_rev = 60.0;
  double worst = 0.0;
  std::string worst_detail = "no segment long enough";
  int counted = 0;
  const double kt = sc.model.cutting.kt;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const PathSegment& s = p.segment(i);
    const double t0 = p.t_begin(i), t1 = p.t_end(i);
    const double rpm = s.rpm;
    if (!(rpm > 0.0) || t1 - t0 < 5.0 * omega_rev / rpm) continue;
    const double depth = s.depth_end;
    if (!(depth > 0.0) || std::abs(p.depth_from(i) - depth) > 1e-12) continue;
    const double removed = ref["removed_m2"][i].get<double>();
    const double rate = removed / (t1 - t0);
    const double slot_rate = 2.0 * sc.model.tool.radius * s.speed;
    if (rate < 0.2 * slot_rate) continue;
    const double mean = mean_torque(r.samples, t0, t1);
    if (!std::isfinite(mean)) continue;
    const double omega = rpm * 2.0 * kPi / 60.0;
    const double expected = kt * depth * rate / omega;
    const double e = 100.0 * std::abs(mean / expected - 1.0);
    ++counted;
    if (e >= worst) {
      worst = e;
      worst_detail = fmt::format("worst: segment {} (line {}): mean torque {:.4f} N m, area rate {:.1f} mm^2/s -> {:.4f} N m",
                                 i + 1, s.line, mean, rate * 1e6, expected);
    }
  }
  out.push_back(make("programmes", id + "_torque", what + ": mean torque of each segment = k_t a (area rate) / omega",
                     counted > 0 ? worst : 100.0, 2.0, fmt::format("{} segments; {}", counted, worst_detail)));
  return out;
}


}  // namespace

// Table 1 (N = 4) full slot in a square block, fed at `deg` from outside the face it points at.
PathCase direction_case(int deg) {
  Scenario sc = table1_scenario();
  sc.model.tool.teeth = 4;
  const double a = 0.03, R = sc.model.tool.radius;
  const double th = deg * kPi / 180.0;
  const Vec2 dir{std::cos(th), std::sin(th)};
  const double m = std::max(std::abs(dir.x), std::abs(dir.y));
  set_outline(&sc, Outline::rectangle(-a, a, -a, a));
  sc.model.workpiece.spacing = R / 100.0;
  const double d0 = (a + 1.02 * R) / m, d_full = (a - 1.2 * R) / m;
  sc.start = -d0 * dir;
  sc.feed_direction = th;
  sc.duration = d0 / sc.feed;
  Simulator sim(sc.model);
  Output out;
  const Vec2 ref = rotate({-45.0, -75.0}, th);
  double e_max = 0.0, fx = 0.0, fy = 0.0;
  int n = 0;
  for (std::size_t i = 0; i <= sc.cycles(); ++i) {
    sim.update(sc.input_at(static_cast<double>(i) * sc.model.cycle_time()), out);
    if (out.t < (d0 - d_full) / sc.feed) continue;
    e_max = std::max(e_max, std::hypot(out.fx - ref.x, out.fy - ref.y));
    fx += out.fx;
    fy += out.fy;
    ++n;
  }
  const double scale = std::hypot(45.0, 75.0);
  const double err = n > 0 && (out.flags & flag::halting) == 0 ? 100.0 * e_max / scale : 100.0;
  return make("directions", fmt::format("slot_{:03d}deg", deg),
              fmt::format("Table 1 full slot, N = 4, fed at {} deg: constant force (-45, -75) N turned by {} deg", deg, deg),
              err, 0.5,
              fmt::format("mean ({:.3f}, {:.3f}) N, exact ({:.3f}, {:.3f}) N over {} cycles; E_max = max |F - F_exact| / |F_exact|",
                          n ? fx / n : 0.0, n ? fy / n : 0.0, ref.x, ref.y, n));
}

// Partial radial immersion beside a strip of material, the set-up turned by `deg`; up milling
// (material on the side the teeth enter, +y for a counter-clockwise spindle fed along +x) or
// down milling; against the closed form h = f_z cos(psi) in the strip's frame.
PathCase immersion_case(double deg, bool up, double immersion, int teeth, bool clockwise) {
  const double R = 0.01, v = 0.002, rpm = 2000.0, dt = 1e-4;
  const double omega = rpm * 2.0 * kPi / 60.0;
  const double th = deg * kPi / 180.0;
  Scenario sc = table1_scenario();
  sc.model.tool.teeth = teeth;
  sc.model.dt = dt;
  sc.feed = v;
  sc.rpm = rpm;
  sc.model.clockwise = clockwise;
  const double turn = clockwise ? -1.0 : 1.0;
  // Counter-clockwise, fed along +x, a tooth turns from psi = -90 deg (chip f_z cos psi = 0) to
  // +90 deg: material below the path is entered with a chip of zero (up milling), material above
  // is entered with a chip and left with none (down milling); clockwise the other way round.
  const int side = (up ? -1 : 1) * (clockwise ? -1 : 1);
  const double edge = side * (R - 2.0 * R * immersion);
  const double yb = side > 0 ? edge : -0.02, ye = side > 0 ? 0.02 : edge;
  Outline o = Outline::rectangle(0.0, 0.03, yb, ye);
  for (Vec2& p : o.outer) p = rotate(p, th);
  set_outline(&sc, o);
  sc.model.workpiece.spacing = R / 100.0;
  sc.start = rotate({-0.01, 0.0}, th);
  sc.feed_direction = th;
  Simulator sim(sc.model);
  const double f_z = v * 60.0 / (rpm * teeth);
  double e_max = 0.0, f_max = 0.0;
  Output out;
  for (int i = 0; i <= static_cast<int>(6.0 / dt); ++i) {
    sim.update(sc.input_at(i * dt), out);
    if (i * dt < 5.2) continue;  // the front half of the disc is in the strip from t = 5 s on
    const Vec2 u = rotate({out.u_x, out.u_y}, -th);
    Vec2 f{};
    bool near_edge = false;
    for (int j = 0; j < teeth; ++j) {
      const double psi = turn * (2.0 * kPi * j / teeth + omega * out.t) - th;
      const double c = std::cos(psi), sn = std::sin(psi);
      const double y_edge = u.y + R * sn;
      near_edge = near_edge || std::abs(y_edge - edge) < R * omega * dt;
      if (!(c > 0.0 && y_edge >= yb && y_edge <= ye)) continue;
      const double h = f_z * c;
      const double fr = sc.model.cutting.kr * sc.depth * h, ft = sc.model.cutting.kt * sc.depth * h;
      // Radial force towards the centre, tangential against the edge's motion turn (-sin, cos).
      f.x += -fr * c + turn * ft * sn;
      f.y += -fr * sn - turn * ft * c;
    }
    // The chip jumps where a tooth enters or leaves the strip: a sample within a step of it is
    // off by the jump, whatever the model.
    if (near_edge) continue;
    f = rotate(f, th);
    f_max = std::max(f_max, std::hypot(f.x, f.y));
    e_max = std::max(e_max, std::hypot(out.fx - f.x, out.fy - f.y));
  }
  const double err = f_max > 0.0 ? 100.0 * e_max / f_max : 100.0;
  return make("immersion",
              fmt::format("{}_{:02.0f}pct_n{}_{:03.0f}deg{}", up ? "up" : "down", 100.0 * immersion, teeth, deg,
                          clockwise ? "_cw" : ""),
              fmt::format("{} milling, {:.0f} % radial immersion, N = {}, fed at {:.0f} deg{}: closed form h = f_z sin",
                          up ? "up" : "down", 100.0 * immersion, teeth, deg, clockwise ? ", clockwise" : ""),
              err, 2.0, fmt::format("peak {:.1f} N; E_max = max |F - F_closed| / peak", f_max));
}

std::string crossing_slots_scenario(int slots, int intervals) {
  // Slot 1 along +x, slot 2 along +y across it, slot 3 diagonally across both (from -x), the tool
  // lifted (depth 0) to go round the block between them.
  std::string s = R"(
[tool]
radius = 0.01
teeth = 4
[spindle]
rpm = 2000.0
[path]
start = [-0.07, 0.00123]
feed = 0.02
[[path.segment]]
to = [0.07, 0.00123]
[[path.segment]]
to = [0.07, -0.07]
depth = 0.0
[[path.segment]]
to = [0.01377, -0.07]
depth = 0.0
[[path.segment]]
to = [0.01377, 0.07]
depth = 0.01
)";
  if (slots >= 3) {
    s += R"([[path.segment]]
to = [-0.07, 0.02]
depth = 0.0
[[path.segment]]
to = [-0.07, -0.03]
depth = 0.0
[[path.segment]]
to = [0.07, 0.035]
depth = 0.01
)";
  }
  s += fmt::format(R"([workpiece]
outline = [[-0.05, -0.05], [0.05, -0.05], [0.05, 0.05], [-0.05, 0.05]]
intervals = {}
[simulation]
dt = 5.0e-4
)", intervals);
  return s;
}

std::string arc_slot_scenario(bool ccw) {
  const double sgn = ccw ? 1.0 : -1.0;
  return fmt::format(R"(
[tool]
radius = 0.01
teeth = 4
[spindle]
rpm = 2000.0
[path]
start = [-0.02, {y0}]
feed = 0.01
[[path.segment]]
to = [0.0, {y0}]
[[path.segment]]
to = [0.0, {y1}]
arc_center = [0.0, 0.0]
turn = "{turn}"
[workpiece]
outline = [[-0.003, -0.07], [0.07, -0.07], [0.07, 0.07], [-0.003, 0.07]]
)", fmt::arg("y0", -sgn * 0.04), fmt::arg("y1", sgn * 0.04), fmt::arg("turn", ccw ? "ccw" : "cw"));
}

PathReport validate_paths(const PathOptions& opt) {
  PathReport rep;
  const int total = 12 + 32 + 2 + 2 + static_cast<int>(std::size(kSolidProgrammes));
  int done = 0;
  const auto tick = [&] {
    ++done;
    if (opt.progress) opt.progress(static_cast<double>(done) / total);
  };
  for (int deg = 0; deg < 360; deg += 30) {
    rep.cases.push_back(direction_case(deg));
    tick();
  }
  for (double deg : {0.0, 30.0}) {
    for (bool up : {true, false}) {
      for (double imm : {0.10, 0.25, 0.50, 0.75}) {
        for (int teeth : {1, 3}) {
          rep.cases.push_back(immersion_case(deg, up, imm, teeth, false));
          tick();
        }
      }
    }
  }
  for (bool ccw : {false, true}) {
    rep.cases.push_back(arc_case(ccw));
    tick();
  }
  make_directories(opt.out);
  {
    const Scenario sc = parse_scenario(crossing_slots_scenario(3), "crossing_slots.toml");
    for (auto& c : programme_cases("crossing_slots",
                                   "three slots through a 100 mm block, the second and third across the earlier ones ([[path.segment]])",
                                   sc, opt.out, opt.source_dir)) {
      rep.cases.push_back(std::move(c));
    }
    tick();
  }
  {
    const std::string hil = opt.source_dir + "/adapters/linuxcnc/hil.toml";
    const std::string prog = opt.source_dir + "/adapters/linuxcnc/gcode/pocket.ngc";
    const Scenario sc = load_scenario(hil, {"structure.model=\"rigid\"", "path.gcode=\"" + prog + "\""});
    for (auto& c : programme_cases("pocket", "adapters/linuxcnc/gcode/pocket.ngc through rs274 on hil.toml (rigid)", sc,
                                   opt.out, opt.source_dir)) {
      rep.cases.push_back(std::move(c));
    }
    tick();
  }
  for (const SolidProgramme& p : kSolidProgrammes) {
    rep.cases.push_back(solid_case(p, opt.out, opt.source_dir));
    tick();
  }
  return rep;
}

void write_paths_report(const PathReport& rep, const std::string& dir) {
  write_validation_report(rep, dir, "paths.json", "dexelmill validate paths",
                          "The general workpiece (two families of dexels, several intervals each) against exact and\n"
                          "independent references.",
                          {"programmes.png"});
}

}  // namespace dexelmill::analysis
