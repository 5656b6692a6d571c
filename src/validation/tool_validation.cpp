#include "dexelmill/validation/tool_validation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>

#include "dexelmill/validation/exact.hpp"
#include "dexelmill/analysis/lobes.hpp"
#include "dexelmill/analysis/output.hpp"
#include "dexelmill/force_law.hpp"
#include "dexelmill/config/scenario.hpp"
#include "dexelmill/simulator.hpp"

namespace dexelmill::analysis {

namespace {

constexpr double kR = 0.01;  // m, the tool radius of every case

ToolCase make(std::string group, std::string id, std::string what, double error, double bound, std::string detail) {
  return make_case(std::move(group), std::move(id), std::move(what), error, bound, std::move(detail));
}

// Every cycle of a run from t_from on: the cycle's mean force (all its steps), the last step's
// torque and each tooth's chip, and the spindle angle.
struct Trace {
  std::vector<double> t, fx, fy, torque, angle;
  std::vector<std::array<double, kMaxTeeth>> chip;
  int slices = 1;
  double volume_initial = 0.0, volume_final = 0.0;
  std::uint32_t flags = 0;
};

Trace trace(const Scenario& sc, double t_from) {
  Simulator sim(sc.model);
  Trace tr;
  tr.slices = sim.slices();
  tr.volume_initial = sim.volume();
  Output out;
  const double cycle = sc.model.cycle_time();
  for (std::size_t n = 0; n <= sc.cycles(); ++n) {
    sim.update(sc.input_at(static_cast<double>(n) * cycle), out);
    tr.flags |= out.flags;
    if (out.t < t_from - 1e-12) continue;
    tr.t.push_back(out.t);
    tr.fx.push_back(out.fx_mean);
    tr.fy.push_back(out.fy_mean);
    tr.torque.push_back(out.torque);
    tr.angle.push_back(out.spindle_angle);
    tr.chip.push_back(out.chip);
  }
  tr.volume_final = sim.volume();
  return tr;
}

struct Mean {
  double fx = 0.0, fy = 0.0, torque = 0.0;
  double norm() const noexcept { return std::hypot(fx, fy); }
};
Mean mean_of(const Trace& tr) {
  Mean m;
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    m.fx += tr.fx[i];
    m.fy += tr.fy[i];
    m.torque += tr.torque[i];
  }
  const double n = static_cast<double>(std::max<std::size_t>(1, tr.t.size()));
  return {m.fx / n, m.fy / n, m.torque / n};
}
// Largest distance of the force from its mean, over the mean's magnitude (%).
double ripple_percent(const Trace& tr, const Mean& m) {
  double d = 0.0;
  for (std::size_t i = 0; i < tr.t.size(); ++i) d = std::max(d, std::hypot(tr.fx[i] - m.fx, tr.fy[i] - m.fy));
  return 100.0 * d / m.norm();
}
double peak_force(const Trace& tr) {
  double p = 0.0;
  for (std::size_t i = 0; i < tr.t.size(); ++i) p = std::max(p, std::hypot(tr.fx[i], tr.fy[i]));
  return p;
}
double rel_percent(double a, double b) { return 100.0 * std::abs(a / b - 1.0); }
double mean_error_percent(const Mean& a, const Mean& b) {
  return 100.0 * std::hypot(a.fx - b.fx, a.fy - b.fy) / b.norm();
}

// The mean force of the linear law over a tooth's engagement [psi0, psi1] (from the feed
// direction +x), h = f cos psi: N a / (2 pi) int Phi(psi) (k_r h, k_t h) d psi, by Simpson's rule.
Mean mean_force_linear(const ForceLaw& law, int teeth, double depth, double f, double psi0, double psi1) {
  const int n = 20000;
  Mean m;
  const double h = (psi1 - psi0) / n;
  for (int i = 0; i <= n; ++i) {
    const double psi = psi0 + i * h;
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    const double chip = f * std::cos(psi);
    const Vec2 dir{std::cos(psi), std::sin(psi)};
    const Vec2 fv = to_xy(dir, {law.kr * chip, law.kt * chip});
    m.fx += w * fv.x;
    m.fy += w * fv.y;
    m.torque += w * kR * law.kt * chip;
  }
  const double s = teeth * depth / (2.0 * kPi) * h / 3.0;
  return {m.fx * s, m.fy * s, m.torque * s};
}

// The half-immersion cuts: N teeth at 2000 rpm into the material above the path (y >= 0), fed
// along +x from x = -10.2 mm: full immersion once the centre passes x = 0.
std::string half_immersion(int teeth, double depth, double feed, double duration, const std::string& extra_tool,
                           const std::string& extra, double dt = 1.0e-4) {
  return fmt::format(R"(
[tool]
radius = 0.01
teeth = {teeth}
{extra_tool}
[cutting]
kt = 6.0e8
kr = 2.0e8
depth = {depth}
[spindle]
rpm = 2000.0
[path]
start = [-0.0102, 0.0]
feed = {feed}
[workpiece]
x = [0.0, 0.2]
y = [0.0, 0.05]
capacity = 2048
[simulation]
dt = {dt}
duration = {duration}
{extra}
)",
                     fmt::arg("teeth", teeth), fmt::arg("extra_tool", extra_tool), fmt::arg("depth", depth),
                     fmt::arg("feed", feed), fmt::arg("duration", duration), fmt::arg("extra", extra),
                     fmt::arg("dt", dt));
}

constexpr double kRev = 60.0 / 2000.0;  // s per revolution at 2000 rpm

}  // namespace

std::string helix_scenario(double helix_deg, double depth, int slices, int substeps) {
  // Full immersion at 1.02 s (10 mm/s); then 30 revolutions.
  return half_immersion(3, depth, 0.01, 1.1 + 30.0 * kRev,
                        fmt::format("helix_deg = {}\nslices = {}", helix_deg, slices),
                        fmt::format("substeps = {}", substeps), 1.0e-4 / substeps);
}

namespace {

void helix_cases(ToolReport& rep, const std::string& out) {
  // One axial pitch: the helix spreads each tooth over exactly the angle between two teeth.
  const double depth = (2.0 * kPi / 3.0) * kR / std::tan(30.0 * kPi / 180.0);
  const double t0 = 1.1;
  const Trace helix = trace(parse_scenario(helix_scenario(30.0, depth, 256), "helix.toml"), t0);
  const Trace automatic = trace(parse_scenario(helix_scenario(30.0, depth, 0), "helix_auto.toml"), t0);
  const Trace straight = trace(parse_scenario(helix_scenario(0.0, depth, 1), "straight.toml"), t0);
  // The straight tool's force jumps at each entry: sampled once per step its mean over a period
  // depends on where the steps fall against the entry (here a tooth period is exactly 100 steps:
  // up to +-1.2 % at 1.2 deg per step); ten steps per cycle of a tenth (the cycle's mean force)
  // bring that to a tenth.
  const Trace straight_fine = trace(parse_scenario(helix_scenario(0.0, depth, 1, 10), "straight_fine.toml"), t0);
  const Scenario sc = parse_scenario(helix_scenario(30.0, depth, 256), "helix.toml");
  const double f = 0.01 * kRev / 3.0;
  const Mean exact = mean_force_linear(sc.model.cutting, 3, depth, f, 0.0, 0.5 * kPi);
  const Mean mh = mean_of(helix), ms = mean_of(straight), mf = mean_of(straight_fine), ma = mean_of(automatic);
  const double ripple = ripple_percent(helix, mh);
  double smin = 1e300, smax = 0.0;
  for (std::size_t i = 0; i < straight.t.size(); ++i) {
    const double F = std::hypot(straight.fx[i], straight.fy[i]);
    smin = std::min(smin, F);
    smax = std::max(smax, F);
  }
  rep.cases.push_back(make(
      "helix", "one_axial_pitch_ripple",
      fmt::format("N = 3, 50 % down milling, helix 30 deg, a = 2 pi r / (N tan 30) = {:.2f} mm, 256 slices: "
                  "max |F - mean| / |mean|",
                  depth * 1e3),
      ripple, 1.0,
      fmt::format("|F| of the helix {:.2f} .. {:.2f} N; straight tool {:.2f} .. {:.2f} N; default slices ({}): "
                  "ripple {:.2f} %",
                  peak_force(helix) * (1.0 - 0.01 * ripple), peak_force(helix), smin, smax, automatic.slices,
                  ripple_percent(automatic, ma))));
  rep.cases.push_back(make(
      "helix", "one_axial_pitch_mean", "its mean force against the straight tool's (ten substeps) at the same depth",
      mean_error_percent(mh, mf), 0.5,
      fmt::format("mean (Fx, Fy) helix ({:.3f}, {:.3f}) N, straight ({:.3f}, {:.3f}) N [one step: ({:.3f}, {:.3f})], "
                  "closed form ({:.3f}, {:.3f}) N; helix against closed form {:.3f} %",
                  mh.fx, mh.fy, mf.fx, mf.fy, ms.fx, ms.fy, exact.fx, exact.fy, mean_error_percent(mh, exact))));
  OutputFile csv(out + "/helix.csv");
  csv.write("t_s,fx_straight_n,fy_straight_n,fx_helix_n,fy_helix_n\n");
  for (std::size_t i = 0; i < std::min(helix.t.size(), straight.t.size()); ++i) {
    if (helix.t[i] > t0 + 3.0 * kRev) break;
    csv.write(fmt::format("{:.6f},{:.6g},{:.6g},{:.6g},{:.6g}\n", helix.t[i], straight.fx[i], straight.fy[i],
                          helix.fx[i], helix.fy[i]));
  }
  csv.commit();
}

void slice_cases(ToolReport& rep, const std::string& out) {
  // Helix 45 deg over 10 mm: the edge's lag is 1 rad.
  const double depth = 0.01;
  const double t0 = 1.1;
  std::vector<std::pair<int, double>> peaks;
  int automatic = 0;
  double peak_auto = 0.0;
  for (int n : {0, 8, 16, 32, 64, 256}) {
    const Trace tr = trace(parse_scenario(half_immersion(3, depth, 0.01, t0 + 10.0 * kRev, "helix_deg = 45\nslices = " + std::to_string(n), ""),
                                          "slices.toml"),
                           t0);
    if (n == 0) {
      automatic = tr.slices;
      peak_auto = peak_force(tr);
    }
    peaks.push_back({tr.slices, peak_force(tr)});
  }
  const double ref = peaks.back().second;
  OutputFile csv(out + "/slices.csv");
  csv.write("slices,peak_force_n,automatic\n");
  std::string detail;
  for (std::size_t i = 0; i < peaks.size(); ++i) {
    csv.write(fmt::format("{},{:.6g},{}\n", peaks[i].first, peaks[i].second, i == 0 ? 1 : 0));
    if (i > 0) detail += fmt::format("{}{}: {:+.2f} %", detail.empty() ? "" : ", ", peaks[i].first, 100.0 * (peaks[i].second / ref - 1.0));
  }
  csv.commit();
  rep.cases.push_back(make("slices", "helix45_convergence",
                           fmt::format("N = 3, 50 % down milling, helix 45 deg, a = 10 mm: peak |F| of the default "
                                       "slice count ({}) against 256 slices",
                                       automatic),
                           rel_percent(peak_auto, ref), 1.0,
                           fmt::format("peak {:.2f} N against {:.2f} N; by slices: {}", peak_auto, ref, detail)));
}

void runout_cases(ToolReport& rep, const std::string& out) {
  // N = 2, f_z = 0.1 mm: the chip of tooth j is f + e_j - e_{j+1} at the entry (e: the tooth's
  // radial offset, the tooth ahead of it, j + 1, cut the surface before it), down milling enters
  // with the largest chip.
  const double fz = 1.0e-4, depth = 0.005;
  const double feed = fz * 2.0 / kRev;
  const double t0 = 0.0102 / feed + 0.05;  // full immersion
  struct Variant {
    const char* id;
    const char* tool;
    const char* model;
    std::array<double, 2> e;  // each tooth's radial offset, m
  };
  const Variant variants[] = {
      {"none_single", "", "", {0.0, 0.0}},
      {"tooth_20um_single", "runout = [20.0e-6, 0.0]", "", {20e-6, 0.0}},
      {"eccentric_10um_single", "runout_offset = 10.0e-6\nrunout_angle_deg = 0.0", "", {10e-6, -10e-6}},
      {"none_general", "", "[workpiece]\nmodel = \"general\"", {0.0, 0.0}},
      {"tooth_20um_general", "runout = [20.0e-6, 0.0]", "[workpiece]\nmodel = \"general\"", {20e-6, 0.0}},
  };
  Mean base{};
  OutputFile csv(out + "/runout.csv");
  csv.write("variant,t_s,chip0_m,chip1_m\n");
  for (const Variant& v : variants) {
    std::string text = half_immersion(2, depth, feed, t0 + 10.0 * kRev, v.tool, "");
    if (*v.model != '\0') {
      // The general workpiece: the same block as an outline (a second [workpiece] table is not TOML).
      const auto at = text.find("[workpiece]");
      text = text.substr(0, at) + "[workpiece]\nmodel = \"general\"\noutline = [[0.0, 0.0], [0.2, 0.0], [0.2, 0.05], [0.0, 0.05]]\n" +
             text.substr(text.find("[simulation]"));
    }
    const Trace tr = trace(parse_scenario(text, std::string(v.id) + ".toml"), t0);
    const Mean m = mean_of(tr);
    const bool none = v.e[0] == 0.0 && v.e[1] == 0.0;
    if (none) {
      base = m;
      continue;
    }
    double peak[2] = {0.0, 0.0};
    for (std::size_t i = 0; i < tr.t.size(); ++i) {
      for (int j = 0; j < 2; ++j) peak[j] = std::max(peak[j], tr.chip[i][static_cast<std::size_t>(j)]);
      if (tr.t[i] < t0 + 2.0 * kRev) {
        csv.write(fmt::format("{},{:.6f},{:.6g},{:.6g}\n", v.id, tr.t[i], tr.chip[i][0], tr.chip[i][1]));
      }
    }
    double chip_err = 0.0;
    std::string detail;
    for (int j = 0; j < 2; ++j) {
      const double expected = fz + v.e[static_cast<std::size_t>(j)] - v.e[static_cast<std::size_t>(1 - j)];
      chip_err = std::max(chip_err, rel_percent(peak[j], expected));
      detail += fmt::format("tooth {}: peak chip {:.2f} um, closed form {:.2f} um; ", j, peak[j] * 1e6, expected * 1e6);
    }
    rep.cases.push_back(make("runout", std::string(v.id) + "_chip",
                             "N = 2, f_z = 0.1 mm, 50 % down milling: each tooth's peak chip against f_z + e_j - e_(j+1)",
                             chip_err, 2.0, detail));
    rep.cases.push_back(make("runout", std::string(v.id) + "_mean", "mean force against the same cut without runout",
                             mean_error_percent(m, base), 0.5,
                             fmt::format("mean (Fx, Fy) ({:.3f}, {:.3f}) N, without runout ({:.3f}, {:.3f}) N", m.fx,
                                         m.fy, base.fx, base.fy)));
  }
  csv.commit();
}

void kienzle_cases(ToolReport& rep, const std::string& out) {
  // N = 1, full slot, f = 0.1 mm, a = 2 mm, a steel-like k_c1.1 = 1800 N/mm^2 with m_c = 0.25.
  const double depth = 0.002, f = 1.0e-4;
  const double feed = f / kRev;
  const std::string text = fmt::format(R"(
[tool]
radius = 0.01
teeth = 1
[cutting]
kt = 1.8e9
kr = 0.7e9
mt = 0.25
mr = 0.35
depth = {}
[spindle]
rpm = 2000.0
[path]
start = [-0.0102, 0.0]
feed = {}
[workpiece]
x = [0.0, 0.2]
y = [-0.05, 0.05]
[simulation]
dt = 1.0e-4
duration = {}
)",
                                       depth, feed, 3.5 + 5.0 * kRev);
  const Scenario sc = parse_scenario(text, "kienzle.toml");
  // Full immersion once the centre is at x = 0 (3.4 s at 3 mm/s).
  const Trace tr = trace(sc, 3.5);
  ExactSlot ex;
  ex.tool = Tool::compile(sc.model.tool);
  ex.law = sc.model.cutting;
  ex.depth = depth;
  ex.feed = feed;
  ex.rpm = 2000.0;
  double err = 0.0, peak = 0.0;
  OutputFile csv(out + "/kienzle.csv");
  csv.write("t_s,fx_n,fy_n,fx_exact_n,fy_exact_n\n");
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    const double theta = tr.angle[i];
    const double h = ex.chip(0, theta);
    const Vec2 dir{std::cos(theta + ex.tool.angle[0]), std::sin(theta + ex.tool.angle[0])};
    const Vec2 F = to_xy(dir, tooth_force_kienzle(ex.law, depth, h));
    err = std::max(err, std::abs(std::hypot(tr.fx[i], tr.fy[i]) - norm(F)));  // Eq. (15)
    peak = std::max(peak, norm(F));
    if (tr.t[i] < 3.5 + 2.0 * kRev) csv.write(fmt::format("{:.6f},{:.6g},{:.6g},{:.6g},{:.6g}\n", tr.t[i], tr.fx[i], tr.fy[i], F.x, F.y));
  }
  csv.commit();
  rep.cases.push_back(make("kienzle", "n1_full_slot",
                           "N = 1, full slot, f = 0.1 mm, k_t = 1800 N/mm^2, m_t = 0.25, m_r = 0.35: E_max of |F| "
                           "against k a h_ref (h / h_ref)^(1 - m), h = f cos(phi)",
                           100.0 * err / peak, 2.0,
                           fmt::format("largest |F| error {:.2f} N of a peak {:.1f} N", err, peak)));
}

// 2.5D: a 60 x 60 x 20 mm block, N = 2, r = 10 mm, rigid.
std::string block_scenario(const std::string& segments, int slices, double z_bottom) {
  return fmt::format(R"(
[tool]
radius = 0.01
teeth = 2
slices = {}
[cutting]
depth = 0.0
[spindle]
rpm = 2000.0
[path]
start = [-0.045, 0.0]
feed = 0.01
{}
[workpiece]
outline = [[-0.03, -0.03], [0.03, -0.03], [0.03, 0.03], [-0.03, 0.03]]
z = [{}, 0.0]
[simulation]
dt = 5.0e-4
)",
                     slices, segments, z_bottom);
}

void depth_cases(ToolReport& rep) {
  struct Pass {
    const char* id;
    const char* what;
    std::string segments;
    double exact_mm3;
    int slices;
    double z_bottom;
    double bound;  // %
  };
  // The ramp: from x = -45 mm (in air) at depth 0 to x = +45 mm at 4.5 mm. A point (x, y) of the
  // block is cut as deep as the ramp is where the tool centre last covers it, at x + sqrt(r^2 - y^2).
  const double ramp_depth = 4.5e-3;
  double ramp_exact = 0.0;
  {
    const int n = 1200;
    const double h = 0.06 / n;
    for (int ix = 0; ix < n; ++ix) {
      const double x = -0.03 + (ix + 0.5) * h;
      for (int iy = 0; iy < n; ++iy) {
        const double y = -0.03 + (iy + 0.5) * h;
        if (std::abs(y) >= kR) continue;
        const double xc = std::min(x + std::sqrt(kR * kR - y * y), 0.045);
        ramp_exact += ramp_depth * (xc + 0.045) / 0.09 * h * h;
      }
    }
  }
  const int ramp_layers = 45;  // 0.1 mm
  const Pass passes[] = {
      {"crossing_5_10mm",
       "a slot at 5 mm along x, then one at 10 mm along y across it: removed volume against 2r (L 5 + L 10 - 2r 5)",
       R"(
[[path.segment]]
to = [0.045, 0.0]
depth = 0.005
[[path.segment]]
to = [0.045, -0.045]
depth = 0.0
[[path.segment]]
to = [0.0, -0.045]
depth = 0.0
[[path.segment]]
to = [0.0, 0.045]
depth = 0.01
)",
       (60.0 * 20.0 * 5.0 + 60.0 * 20.0 * 10.0 - 20.0 * 20.0 * 5.0), 1, -0.02, 0.5},
      {"step_5_10mm",
       "a slot at 5 mm along y = 0, then one at 10 mm along y = 10 mm overlapping it: removed volume against 60 (10 5 + 20 10)",
       R"(
[[path.segment]]
to = [0.045, 0.0]
depth = 0.005
[[path.segment]]
to = [0.045, 0.01]
depth = 0.0
[[path.segment]]
to = [-0.045, 0.01]
depth = 0.0
[[path.segment]]
to = [0.045, 0.01]
depth = 0.01
)",
       60.0 * (10.0 * 5.0 + 20.0 * 10.0), 1, -0.02, 0.5},
      {"ramp_0_4.5mm",
       "a ramp from 0 to 4.5 mm over 90 mm in 0.1 mm layers: removed volume (the block's height field, cells of "
       "R / 50) against the exact integral",
       fmt::format(R"(
[[path.segment]]
to = [0.045, 0.0]
depth = 0.0
depth_to = {}
)",
                   ramp_depth),
       ramp_exact * 1e9, ramp_layers, -0.006, 0.5},
  };
  for (const Pass& p : passes) {
    const Scenario sc = parse_scenario(block_scenario(p.segments, p.slices, p.z_bottom), std::string(p.id) + ".toml");
    const Trace tr = trace(sc, 1e300);
    const double removed = (tr.volume_initial - tr.volume_final) * 1e9;  // mm^3
    rep.cases.push_back(make("depth", p.id, p.what, rel_percent(removed, p.exact_mm3), p.bound,
                             fmt::format("removed {:.1f} mm^3, exact {:.1f} mm^3; {} layers{}", removed, p.exact_mm3,
                                         tr.slices, (tr.flags & flag::halting) ? "; HALTED" : "")));
    if (tr.flags & flag::halting) rep.cases.back().pass = false;
  }
}

void stability_cases(ToolReport& rep, const std::string& out, unsigned jobs) {
  // N = 3 in a full slot on the Table 2 structure: with a 30 deg helix the critical depths drop
  // by up to a quarter against the straight tool (its time-varying directional matrix smoothed).
  const std::string text = R"(
[tool]
radius = 0.01
teeth = 3
helix_deg = 30
[cutting]
kt = 6.0e8
kr = 2.0e8
depth = 0.005
[spindle]
rpm = 2000.0
[path]
start = [-0.0102, 0.0]
feed = 0.004
[workpiece]
x = [0.0, 0.2]
y = [-0.05, 0.05]
[structure]
model = "sdof-x"
omega0 = 500.0
damping = 0.1
stiffness = 1.0e7
[simulation]
dt = 2.0e-4
)";
  const Scenario sc = parse_scenario(text, "stability_helix.toml");
  Scenario straight = parse_scenario(text, "stability_straight.toml", {"tool.helix_deg=0"});
  LobeOptions opt;
  opt.rpms = {1000.0, 1500.0, 2000.0, 2500.0, 3000.0};
  opt.jobs = jobs;
  const auto sdm = lobes_sdm(sc, opt);
  const auto sdm0 = lobes_sdm(straight, opt);
  const auto zoa = lobes_zoa(sc, opt.rpms);
  const auto td = lobes_time_domain(sc, opt);
  OutputFile csv(out + "/stability.csv");
  csv.write("rpm,sdm_straight_m,sdm_helix_m,time_domain_helix_m,zoa_m\n");
  double worst = 0.0;
  std::string detail;
  for (std::size_t i = 0; i < opt.rpms.size(); ++i) {
    const double e = rel_percent(td[i].critical_depth_m, sdm[i].critical_depth_m);
    worst = std::max(worst, e);
    detail += fmt::format("{}{:.0f} rpm: {:.2f} / {:.2f} mm (straight sdm {:.2f})", i ? "; " : "", opt.rpms[i],
                          td[i].critical_depth_m * 1e3, sdm[i].critical_depth_m * 1e3, sdm0[i].critical_depth_m * 1e3);
    csv.write(fmt::format("{},{:.6g},{:.6g},{:.6g},{:.6g}\n", opt.rpms[i], sdm0[i].critical_depth_m,
                          sdm[i].critical_depth_m, td[i].critical_depth_m, zoa[i].critical_depth_m));
  }
  csv.commit();
  rep.cases.push_back(make("stability", "helix30_td_vs_sdm",
                           "N = 3, full slot, Table 2 structure, helix 30 deg: time-domain critical depth against sdm "
                           "with the helix (axial discretisation) at 5 speeds",
                           worst, 3.0, detail));
}

}  // namespace

ToolReport validate_tool(const ToolOptions& opt) {
  make_directories(opt.out);
  ToolReport rep;
  const int total = 6;
  int done = 0;
  const auto tick = [&] {
    ++done;
    if (opt.progress) opt.progress(static_cast<double>(done) / total);
  };
  helix_cases(rep, opt.out);
  tick();
  slice_cases(rep, opt.out);
  tick();
  runout_cases(rep, opt.out);
  tick();
  kienzle_cases(rep, opt.out);
  tick();
  depth_cases(rep);
  tick();
  stability_cases(rep, opt.out, opt.jobs);
  tick();
  return rep;
}

void write_tool_report(const ToolReport& rep, const std::string& dir) {
  write_validation_report(rep, dir, "tool.json", "dexelmill validate tool",
                          "The real end mill (helix and axial slices, runout, Kienzle's law, 2.5D depth, stability with a\n"
                          "helix) against exact references.",
                          {"helix.png", "tool.png"});
}

}  // namespace dexelmill::analysis
