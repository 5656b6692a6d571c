// The real end mill: helix and axial slices, runout, Kienzle's law, the 2.5D layered workpiece
// and the stability solvers with a helix. Each test against an analytic value, an independent
// computation or an invariant; `dexelmill validate tool` (Cli.ValidateToolPasses) has the rest.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>
#include <unistd.h>

#include "cli_util.hpp"
#include "dexelmill/validation/dynamic_validation.hpp"
#include "dexelmill/analysis/lobes.hpp"
#include "dexelmill/validation/tool_validation.hpp"
#include "dexelmill/force_law.hpp"
#include "dexelmill/config/scenario.hpp"
#include "dexelmill/simulator.hpp"

using namespace dexelmill;

namespace {

// Runs a scenario's model on `model` and returns the largest force difference against `reference`
// over every cycle, relative to the reference's largest force.
double largest_difference(const Scenario& sc, const Model& reference, const Model& model) {
  Simulator a(reference), b(model);
  Output oa, ob;
  double diff = 0.0, peak = 0.0;
  for (std::size_t n = 0; n <= sc.cycles(); ++n) {
    const Input in = sc.input_at(static_cast<double>(n) * sc.model.cycle_time());
    a.update(in, oa);
    b.update(in, ob);
    diff = std::max(diff, std::hypot(oa.fx - ob.fx, oa.fy - ob.fy));
    peak = std::max(peak, std::hypot(oa.fx, oa.fy));
  }
  return diff / peak;
}

std::string error_of(const std::string& text) {
  try {
    parse_scenario(text, "bad.toml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// The paper's tool (helix 0, one slice, the linear law) runs on its own compiled step; the end
// mill's step must give the same forces for it. A vanishing axial coefficient (k_a = 1e-300, no
// force) sends the same cut through the end mill's step: Table 2 at 10 mm (stable) and 30 mm
// (chatter, which amplifies any difference) agree to rounding (1e-9 of the peak; the two steps
// are compiled apart and may contract multiply-adds differently).
TEST(EndMill, ThePaperToolGivesTheSameForcesThroughTheEndMillStep) {
  for (double depth : {0.01, 0.03}) {
    Scenario sc = analysis::table2_scenario();
    sc.depth = depth;
    sc.duration = 1.0;
    Model m = sc.model;
    m.cutting.ka = 1e-300;
    EXPECT_LT(largest_difference(sc, sc.model, m), 1e-9) << depth;
  }
}

// Kienzle's law against its definition; m = 0 is the linear law.
TEST(EndMill, KienzleLawIsThePowerLaw) {
  ForceLaw law;
  law.kt = 1.8e9;
  law.kr = 0.7e9;
  law.kte = 2e4;
  law.mt = 0.25;
  law.mr = 0.35;
  for (double h : {1e-6, 3e-5, 1e-4, 1e-3, 2e-3}) {
    const ToothForce f = tooth_force_kienzle(law, 0.002, h);
    EXPECT_NEAR(f.tangential, (1.8e9 * 1e-3 * std::pow(h / 1e-3, 0.75) + 2e4) * 0.002, 1e-12 * f.tangential);
    EXPECT_NEAR(f.radial, 0.7e9 * 1e-3 * std::pow(h / 1e-3, 0.65) * 0.002, 1e-12 * f.radial);
  }
  EXPECT_EQ(tooth_force_kienzle(law, 0.002, 0.0).tangential, 0.0);
  law.mt = law.mr = 0.0;
  const ToothForce lin = tooth_force(law, 0.002, 1e-4), kz = tooth_force_kienzle(law, 0.002, 1e-4);
  EXPECT_NEAR(kz.tangential, lin.tangential, 1e-12 * lin.tangential);
  EXPECT_NEAR(kz.radial, lin.radial, 1e-12 * lin.radial);
}

// Runout breaks the tooth-to-tooth symmetry: the cut repeats once a revolution (the chatter
// criterion samples once per period and would see runout as vibration otherwise).
TEST(EndMill, RunoutMakesTheCutRepeatOncePerRevolution) {
  ToolParams p;
  p.teeth = 4;
  EXPECT_NEAR(Tool::compile(p).period_angle, 2.0 * kPi / 4.0, 1e-15);
  p.runout[2] = 5e-6;
  EXPECT_NEAR(Tool::compile(p).period_angle, 2.0 * kPi, 1e-15);
  p.runout[2] = 0.0;
  p.runout_offset = 5e-6;
  EXPECT_NEAR(Tool::compile(p).period_angle, 2.0 * kPi, 1e-15);
  // The eccentric axis: a tooth at the offset's angle stands out by the offset (to first order).
  p.runout_angle = 0.5 * kPi;  // at tooth 1 (pitch 90 deg)
  const Tool t = Tool::compile(p);
  const Vec2 dir1 = t.direction(1, 1.0, 0.0);
  EXPECT_NEAR(dot(t.offset(1, dir1, 1.0, 0.0), dir1), 5e-6, 1e-18);
  EXPECT_NEAR(dot(t.offset(3, t.direction(3, 1.0, 0.0), 1.0, 0.0), t.direction(3, 1.0, 0.0)), -5e-6, 1e-18);
}

// Memory: every slice holds its own material, fixed at construction: the state grows by the same
// amount per slice (an invariant, exact to the byte).
TEST(EndMill, StateGrowsLinearlyWithTheSlices) {
  for (bool general : {false, true}) {
    Model m = table1_scenario().model;
    m.tool.helix = 0.5;
    m.workpiece.capacity = 4096;
    if (general) {
      m.workpiece.general = true;
      m.workpiece.spacing = 1e-3;
    }
    std::vector<double> bytes;
    for (int n : {1, 2, 5, 17}) {
      m.tool.slices = n;
      Simulator sim(m);
      EXPECT_EQ(sim.slices(), n);
      bytes.push_back(static_cast<double>(sim.state_bytes()));
    }
    const double per = bytes[1] - bytes[0];
    EXPECT_GT(per, 0.0);
    EXPECT_EQ(bytes[2] - bytes[0], 4.0 * per) << general;
    EXPECT_EQ(bytes[3] - bytes[0], 16.0 * per) << general;
  }
}

// The automatic slice count keeps a slice's lag at or below the spindle's turn per step.
TEST(EndMill, AutomaticSlicesFollowHelixDepthAndStep) {
  const std::string text = analysis::helix_scenario(30.0, 0.01, 0);
  const Scenario sc = parse_scenario(text, "helix.toml");
  const double lag = 0.01 * std::tan(30.0 * kPi / 180.0) / 0.01;
  const double turn = 2000.0 * 2.0 * kPi / 60.0 * 1e-4;
  EXPECT_EQ(sc.model.tool.slices, static_cast<int>(std::ceil(lag / turn)));
  EXPECT_EQ(parse_scenario(analysis::helix_scenario(0.0, 0.01, 0), "straight.toml").model.tool.slices, 1);
  EXPECT_EQ(parse_scenario(analysis::helix_scenario(30.0, 0.01, 7), "given.toml").model.tool.slices, 7);
}

// With the depth at which the helix spreads each tooth over exactly one pitch, the directional
// matrix of the helical tool is constant in time: the delay equation is autonomous, and the
// zeroth-order solution is exact. sdm with the helix must then find the zeroth-order critical
// depth (brackets of 2 %, sdm's own resolution being 0.3 %).
TEST(EndMill, SdmWithTheHelixAtOneAxialPitchIsTheZerothOrderSolution) {
  Scenario sc = analysis::table2_scenario();
  sc.model.tool.teeth = 3;
  sc.model.workpiece.y_begin = 0.0;  // 50 % immersion, down milling: strongly time-varying
  const double rpm = 2400.0;
  const double a = analysis::lobes_zoa(sc, {rpm})[0].critical_depth_m;
  ASSERT_TRUE(std::isfinite(a));
  const double r = sc.model.tool.radius;
  // Straight: sdm differs from zoa here (the test would not show anything otherwise).
  const double straight_lo = analysis::sdm_spectral_radius(sc, rpm, 0.98 * a, 120);
  const double straight_hi = analysis::sdm_spectral_radius(sc, rpm, 1.02 * a, 120);
  EXPECT_FALSE(straight_lo < 1.0 && straight_hi > 1.0) << straight_lo << " " << straight_hi;
  for (double f : {0.98, 1.02}) {
    Scenario h = sc;
    h.model.tool.helix = std::atan(2.0 * kPi / 3.0 * r / (f * a));  // one pitch at f a
    const double rho = analysis::sdm_spectral_radius(h, rpm, f * a, 120);
    if (f < 1.0) {
      EXPECT_LT(rho, 1.0) << f;
    } else {
      EXPECT_GT(rho, 1.0) << f;
    }
  }
}

// zoa and sdm linearise the force law: Kienzle's is refused with the key named.
TEST(EndMill, FrequencyDomainLobesRefuseKienzlesLaw) {
  Scenario sc = analysis::table2_scenario();
  sc.model.cutting.mt = 0.2;
  try {
    analysis::lobes_zoa(sc, {600.0});
    FAIL() << "zoa accepted Kienzle's law";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("cutting.mt"), std::string::npos) << e.what();
  }
  analysis::LobeOptions opt;
  opt.rpms = {600.0};
  EXPECT_THROW(analysis::lobes_sdm(sc, opt), ConfigError);
}

// Bad input names the key and the allowed range.
TEST(EndMill, BadToolKeysAreRefusedWithTheKeyNamed) {
  const std::string base = "[tool]\nteeth = 2\n";
  EXPECT_NE(error_of(base + "helix_deg = 80\n").find("tool.helix_deg = 80 is out of range: allowed [0, 80)"), std::string::npos)
      << error_of(base + "helix_deg = 80\n");
  EXPECT_NE(error_of(base + "slices = 257\n").find("tool.slices = 257 is out of range"), std::string::npos);
  EXPECT_NE(error_of(base + "runout = [1.0e-5]\n").find("tool.runout has 1 elements: allowed 2"), std::string::npos)
      << error_of(base + "runout = [1.0e-5]\n");
  EXPECT_NE(error_of(base + "runout = [0.002, 0.0]\n").find("tool.runout[0]"), std::string::npos);
  EXPECT_NE(error_of("[cutting]\nmt = 1.0\n").find("cutting.mt = 1 is out of range: allowed [0, 1)"), std::string::npos)
      << error_of("[cutting]\nmt = 1.0\n");
  EXPECT_NE(error_of("[cutting]\nmr = -0.1\n").find("cutting.mr"), std::string::npos);
  EXPECT_NE(error_of("[workpiece]\nz = [0.0, -0.01]\n").find("workpiece.z"), std::string::npos);
  const std::string below = error_of("[workpiece]\nz = [-0.005, 0.0]\n[cutting]\ndepth = 0.01\n");
  EXPECT_NE(below.find("below the workpiece's bottom workpiece.z[0] = -0.005 m"), std::string::npos) << below;
  const std::string seg = error_of(
      "[workpiece]\nz = [-0.005, 0.0]\n[cutting]\ndepth = 0.0\n[[path.segment]]\nto = [0.1, 0.0]\ndepth = 0.002\n"
      "[[path.segment]]\nto = [0.2, 0.0]\ndepth_to = 0.006\n");
  EXPECT_NE(seg.find("path.segment[1]"), std::string::npos) << seg;
  EXPECT_NE(error_of("[workpiece]\nz = [-0.02, 0.0]\nmodel = \"single\"\n").find("workpiece.model = \"single\""),
            std::string::npos);
  // The command line: exit code 2 and the message.
  const std::string dir = test::temp_dir("bad_tool");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/bad.toml") << base << "helix_deg = 85\n";
  const test::Command c = test::run_cli("run " + dir + "/bad.toml --out " + dir);
  EXPECT_EQ(c.status, 2);
  EXPECT_NE(c.output.find("tool.helix_deg = 85"), std::string::npos) << c.output;
}

// The solid block: a ramp into the block at any slope is followed, the end edges cutting what the
// side edges do not (steep: 2 mm down over 1 mm, 63 deg; gentle: over 40 mm, 2.9 deg); the removed
// volume against the closed form of the swept solid (a slot 1 mm deep from the face to the ramp's
// foot and its round end, then the ramp's stadiums: 200 + 40 L + 250 pi mm^3 for R = 10 mm, a run
// of L mm); 0.5 % (the issue's bound: the height field's cells of R / 50 sample the boundary).
// A tool placed inside the block at a depth halts (it cannot appear in the material); beside it,
// it cuts.
TEST(EndMill, SolidBlockFollowsRampsAtAnySlope) {
  const auto scenario = [](double run_mm) {
    return parse_scenario(fmt::format(R"(
[tool]
radius = 0.01
teeth = 2
slices = 10
[cutting]
depth = 0.0
[spindle]
rpm = 2000.0
[path]
start = [-0.015, 0.0]
feed = 0.01
[[path.segment]]
to = [0.01, 0.0]
depth = 0.001
[[path.segment]]
to = [{}, 0.0]
depth_to = 0.003
[workpiece]
outline = [[0.0, -0.03], [0.06, -0.03], [0.06, 0.03], [0.0, 0.03]]
z = [-0.01, 0.0]
[simulation]
dt = 5.0e-4
)",
                                      0.01 + run_mm * 1e-3),
                          "ramp.toml");
  };
  for (double run_mm : {1.0, 40.0}) {
    const Scenario sc = scenario(run_mm);
    Simulator sim(sc.model);
    Output out;
    const double v0 = sim.volume();
    std::uint32_t flags = 0;
    for (std::size_t n = 0; n <= sc.cycles() + 100; ++n) {  // and a tooth period at the ramp's foot
      sim.update(sc.input_at(static_cast<double>(n) * sc.model.cycle_time()), out);
      flags |= out.flags;
    }
    EXPECT_EQ(flags & flag::halting, 0u) << run_mm;
    const double expected = 200.0 + 40.0 * run_mm + 250.0 * kPi;
    EXPECT_NEAR((v0 - sim.volume()) * 1e9, expected, 0.005 * expected) << run_mm;
  }
  for (double x0 : {0.02, -0.015}) {
    Scenario sc = scenario(40.0);
    Simulator sim(sc.model);
    Output out;
    const Result r = sim.update({x0, 0.0, 2000.0, 0.002}, out);
    EXPECT_EQ(r == Result::halted, x0 > 0.0) << x0;
  }
}

// A plunge into the solid block: the end edges cut an axial chip h_a = v_z 2 pi / (N omega) over
// the whole radius. Closed forms (Altintas ch. 2's edge integrals over r in [0, R]): the torque
// N k_t,end h_a R^2 / 2 = k_t,end pi R^2 v_z / omega (the power balance over the removed volume),
// the thrust N k_r,end h_a R along +z, and no net side force (three teeth at equal pitch). 2 %
// (the issue's bound; the end edges are sampled once per cell, R / 50, and the floor is recorded
// at the middle of each step). The end coefficients are their own keys, defaulting to the side's.
TEST(EndMill, PlungeTorqueAndThrustAreTheirClosedForms) {
  const double R = 0.004, vz = 1e-3, rpm = 3000.0, kt = 7e8, kr = 2.1e8;
  const auto run = [&](const std::string& end_keys, double* torque, double* thrust, double* side, double* spread) {
    const Scenario sc = parse_scenario(fmt::format(R"(
[tool]
radius = {}
teeth = 3
helix_deg = 30.0
[cutting]
kt = {}
kr = {}
depth = 0.0
{}
[spindle]
rpm = {}
[path]
start = [0.02, 0.02]
[[path.segment]]
to = [0.02, 0.02]
z = 0.0
z_to = -0.005
feed = {}
[workpiece]
outline = [[0.0, 0.0], [0.04, 0.0], [0.04, 0.04], [0.0, 0.04]]
z = [-0.01, 0.0]
[simulation]
dt = 1.0e-4
)",
                                                   R, kt, kr, end_keys, rpm, vz),
                                       "plunge.toml");
    Simulator sim(sc.model);
    Output out;
    double t_sum = 0.0, z_sum = 0.0, t_min = 1e300, t_max = -1e300;
    Vec2 f_sum{};
    int n_sum = 0;
    for (std::size_t n = 0; n <= sc.cycles(); ++n) {
      const Input in = sc.input_at(static_cast<double>(n) * sc.model.cycle_time());
      ASSERT_EQ(sim.update(in, out), Result::ok) << n;
      if (in.depth > 0.0015 && in.depth < 0.0045) {  // a steady plunge, whole tooth periods
        t_sum += out.torque;
        z_sum += out.fz;
        f_sum = f_sum + Vec2{out.fx, out.fy};
        t_min = std::min(t_min, out.torque);
        t_max = std::max(t_max, out.torque);
        ++n_sum;
      }
    }
    *torque = t_sum / n_sum;
    *thrust = z_sum / n_sum;
    *side = norm((1.0 / n_sum) * f_sum);
    *spread = (t_max - t_min) / *torque;
  };
  const double omega = rpm * 2.0 * kPi / 60.0;
  const double h = vz * 2.0 * kPi / (3.0 * omega);
  for (const auto& [keys, kt_end, kr_end] : {std::tuple{std::string(), kt, kr},
                                             std::tuple{std::string("kt_end = 1.4e9\nkr_end = 0.5e8"), 1.4e9, 0.5e8}}) {
    double torque = 0.0, thrust = 0.0, side = 0.0, spread = 0.0;
    run(keys, &torque, &thrust, &side, &spread);
    const double torque_expected = kt_end * kPi * R * R * vz / omega;
    EXPECT_NEAR(torque, torque_expected, 0.02 * torque_expected) << keys;
    EXPECT_NEAR(torque, 3.0 * kt_end * h * R * R / 2.0, 0.02 * torque_expected) << keys;
    const double thrust_expected = 3.0 * kr_end * h * R;
    EXPECT_NEAR(thrust, thrust_expected, 0.02 * thrust_expected) << keys;
    // The tangential force of one tooth is k_t,end h_a R; the three cancel.
    EXPECT_LT(side, 0.02 * kt_end * h * R) << keys;
    EXPECT_LT(spread, 0.05) << keys;  // steady: the end edges sampled per cell, no pulses
  }
}

// The end mill's validation (report, curves, the two PNGs): every case within its bound.
TEST(Cli, ValidateToolPasses) {
  const std::string out = test::temp_dir("validate_tool");
  const test::Command c = test::run_cli("validate tool --out " + out);
  ASSERT_EQ(c.status, 0) << c.output;
  for (const char* png : {"/helix.png", "/tool.png"}) EXPECT_TRUE(std::filesystem::exists(out + png)) << png;
  const auto j = nlohmann::json::parse(test::read(out + "/tool.json"));
  ASSERT_TRUE(j["pass"].get<bool>());
  std::map<std::string, int> groups;
  for (const auto& k : j["cases"]) {
    ++groups[k["group"].get<std::string>()];
    EXPECT_LT(k["error_percent"].get<double>(), k["bound_percent"].get<double>()) << k["id"];
  }
  EXPECT_EQ(groups["helix"], 2);
  EXPECT_EQ(groups["slices"], 1);
  EXPECT_EQ(groups["runout"], 6);
  EXPECT_EQ(groups["kienzle"], 1);
  EXPECT_EQ(groups["depth"], 3);
  EXPECT_EQ(groups["stability"], 1);
}

// [[path.segment]] z / z_to: the tip's height, depth = workpiece.z[1] - z; depth_to ramps.
TEST(EndMill, SegmentHeightsAreDepthsBelowTheTop) {
  const Scenario sc = parse_scenario(R"(
[cutting]
depth = 0.0
[path]
start = [-0.015, 0.0]
[[path.segment]]
to = [0.02, 0.0]
z = 0.003
[[path.segment]]
to = [0.04, 0.0]
z_to = -0.002
[[path.segment]]
to = [0.05, 0.0]
depth_to = 0.001
[workpiece]
outline = [[0.0, -0.03], [0.06, -0.03], [0.06, 0.03], [0.0, 0.03]]
z = [-0.01, 0.005]
)",
                                     "z.toml");
  // The first segment steps to 2 mm (a dwell at its start), then feeds; the ramps follow.
  const Path& p = sc.program;
  ASSERT_EQ(p.size(), 4u);
  EXPECT_NEAR(p.segment(0).depth_end, 0.002, 1e-15);
  EXPECT_NEAR(p.segment(1).depth_end, 0.002, 1e-15);
  EXPECT_NEAR(p.segment(2).depth_end, 0.007, 1e-15);
  EXPECT_NEAR(p.depth_from(2), 0.002, 1e-15);
  EXPECT_NEAR(p.segment(3).depth_end, 0.001, 1e-15);
  EXPECT_NEAR(p.at(0.5 * (p.t_begin(2) + p.t_end(2))).depth, 0.0045, 1e-12);  // half-way down the ramp
  EXPECT_NE(error_of("[[path.segment]]\nto = [0.1, 0.0]\nz = -0.001\ndepth = 0.001\n").find("exclude each other"),
            std::string::npos);
}

// 2.5D from G-code: LinuxCNC's rs274 reads Z; two slots at Z-5 and Z-10 crossing on a layered
// block (the layers' boundaries come from the programme's depths): the removed volume against
// 2 r (L 5 + L 10) - (2 r)^2 5 = 16000 mm^3, 0.5 % as in validate tool.
TEST(EndMill, GcodeDepthsCutTheLayeredBlock) {
  if (access("/usr/bin/rs274", X_OK) != 0) GTEST_SKIP() << "rs274 (linuxcnc-uspace) not installed";
  const std::string dir = test::temp_dir("gcode_layers");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/two_depths.ngc") << "G21 G90 G94 G17 G61\nF600 S2000 M3\nG0 X-45 Y0 Z5\nG1 Z-5\nG1 X45\n"
                                            "G0 Z5\nG0 X0 Y-45\nG1 Z-10\nG1 Y45\nG0 Z5\nM5\nM2\n";
  std::ofstream(dir + "/block.toml") << R"(
[tool]
radius = 0.01
teeth = 2
[path]
gcode = "two_depths.ngc"
[workpiece]
outline = [[-0.03, -0.03], [0.03, -0.03], [0.03, 0.03], [-0.03, 0.03]]
z = [-0.02, 0.0]
[simulation]
dt = 5.0e-4
)";
  const Scenario sc = load_scenario(dir + "/block.toml");
  EXPECT_TRUE(sc.model.clockwise);  // M3
  ASSERT_EQ(sc.model.workpiece.layers.size(), 4u);  // -20, -10, -5, 0 mm
  EXPECT_NEAR(sc.model.workpiece.layers[1], -0.01, 1e-12);
  EXPECT_NEAR(sc.model.workpiece.layers[2], -0.005, 1e-12);
  {
    // A helical tool: the layers above the deepest cut are its axial slices (thinner), the block
    // below it, which no tooth reaches, stays one layer.
    const Scenario helical = load_scenario(dir + "/block.toml", {"tool.helix_deg=30"});
    const std::vector<double>& z = helical.model.workpiece.layers;
    ASSERT_GT(z.size(), 4u);
    EXPECT_EQ(z[0], -0.02);
    EXPECT_NEAR(z[1], -0.01, 1e-12);
    EXPECT_LT(z[2] - z[1], 0.005);
  }
  Simulator sim(sc.model);
  Output out;
  const double v0 = sim.volume();
  std::uint32_t flags = 0;
  for (std::size_t n = 0; n <= sc.cycles(); ++n) {
    sim.update(sc.input_at(static_cast<double>(n) * sc.model.cycle_time()), out);
    flags |= out.flags;
  }
  EXPECT_FALSE(flags & flag::halting);
  const double removed = (v0 - sim.volume()) * 1e9;
  EXPECT_NEAR(removed, 16000.0, 0.005 * 16000.0);
}

namespace {

// A ball- or bull-nose end mill (corner radius rc) on the solid block: a steady plunge at v_z (the
// tip from z = 0 down to -8 mm) or a slot at the depth `depth` along x. Returns the means of
// torque and thrust over `window` (the tip's depth in a plunge, the centre's x in a slot, m) and,
// for the slot, the volume removed per metre of travel over the window (m^2).
struct CornerRun {
  double torque = 0.0, thrust = 0.0, fy = 0.0, area = 0.0;
  std::uint32_t flags = 0;
};
CornerRun corner_run(double rc, bool plunge, double depth, double feed, double w0, double w1) {
  const std::string path = plunge ? R"(
[path]
start = [0.02, 0.0]
[[path.segment]]
to = [0.02, 0.0]
z = 0.001
z_to = -0.008
feed = 0.004
)"
                                  : fmt::format(R"(
[path]
start = [-0.004, 0.0]
feed = {}
[[path.segment]]
to = [0.035, 0.0]
depth = {}
)",
                                                feed, depth);
  const Scenario sc = parse_scenario(fmt::format(R"(
[tool]
radius = 0.003
teeth = 2
corner_radius = {}
[cutting]
kt = 7.0e8
kr = 2.1e8
depth = 0.0
[spindle]
rpm = 6000.0
{}
[workpiece]
outline = [[0.0, -0.01], [0.04, -0.01], [0.04, 0.01], [0.0, 0.01]]
z = [-0.01, 0.0]
[simulation]
dt = 5.0e-5
)",
                                                 rc, path),
                                     "corner.toml");
  Simulator sim(sc.model);
  Output out;
  CornerRun r;
  double v0 = 0.0, v1 = 0.0, x0 = 0.0, x1 = 0.0;
  int n_sum = 0;
  for (std::size_t n = 0; n <= sc.cycles(); ++n) {
    const Input in = sc.input_at(static_cast<double>(n) * sc.model.cycle_time());
    sim.update(in, out);
    r.flags |= out.flags;
    const double w = plunge ? in.depth : in.u_x;
    if (w > w0 && w < w1) {
      if (n_sum == 0) {
        v0 = sim.volume();
        x0 = in.u_x;
      }
      v1 = sim.volume();
      x1 = in.u_x;
      r.torque += out.torque;
      r.thrust += out.fz;
      r.fy += out.fy;
      ++n_sum;
    }
  }
  r.torque /= n_sum;
  r.thrust /= n_sum;
  r.fy /= n_sum;
  if (!plunge) r.area = (v0 - v1) / (x1 - x0);
  return r;
}

}  // namespace

// Ball and bull nose, a steady plunge (4 mm/s): every point of the disc sinks at v_z, so the axial chip is
// h_a = v_z 2 pi / (N omega) under the whole bottom. Closed forms: the torque is the power balance
// k_t pi R^2 v_z / omega (the flat part's and the corner's coefficients equal here); the thrust is
// the normal forces' axial part, N k_r h_a (R0 + Rc pi / 4) (the corner's chip normal to its
// surface is h_a cos kappa over the length Rc dkappa, its axial part cos kappa again). 1 % (the
// issue's 2 % for the flat end mill's plunge; the corner is sampled at one point per cell of its
// length); measured within 0.05 %.
TEST(EndMill, BallAndBullNosePlungesGiveTheirClosedForms) {
  const double R = 0.003, kt = 7e8, kr = 2.1e8, vz = 4e-3, omega = 6000.0 * 2.0 * kPi / 60.0;
  const double ha = vz * 2.0 * kPi / (2.0 * omega);
  for (double rc : {R, 0.5 * R}) {
    const CornerRun r = corner_run(rc, true, 0.0, 0.0, 0.0035, 0.0075);
    EXPECT_EQ(r.flags & flag::halting, 0u) << rc;
    const double torque = kt * kPi * R * R * vz / omega;
    EXPECT_NEAR(r.torque, torque, 0.01 * torque) << rc;
    const double thrust = 2.0 * kr * ha * ((R - rc) + rc * kPi / 4.0);
    fmt::print("corner {} mm plunge: torque / closed form {:.5f}, thrust {:.5f}\n", rc * 1e3, r.torque / torque,
               r.thrust / thrust);
    EXPECT_NEAR(r.thrust, thrust, 0.01 * thrust) << rc;
  }
}

// Ball and bull nose slotting along x: the volume removed per metre is the tool's cross-section
// below the block's top, A = Rc^2 acos((Rc - d) / Rc) - (Rc - d) sqrt(2 Rc d - d^2) for a ball at
// d <= Rc, 2 R d - 2 Rc^2 (1 - pi / 4) for a bull nose at d >= Rc (the side edges above its corner
// cut on the layers). 0.5 % (the issue's bound for volumes; the height field's cells of R / 50).
// The mean torque against the power balance k_t A v / omega: within 3 %. The corner's chips are
// the surfaces' exact distance, which exceeds the linear theory the balance follows by O(f / R)
// (measured +0.3, +0.65, +0.9 % at feeds per tooth of 1.7, 3.3, 6.7 % of R, the ball at d = Rc / 2;
// +1.85 % at d = 0.93 Rc, where the corner is steep; +0.7 % for the bull nose).
TEST(EndMill, BallAndBullNoseSlotsRemoveTheirCrossSection) {
  const double R = 0.003, kt = 7e8, v = 0.02, omega = 6000.0 * 2.0 * kPi / 60.0;
  for (const auto& [rc, d] : {std::pair{R, 0.0015}, std::pair{R, 0.0028}, std::pair{0.001, 0.0025}}) {
    const CornerRun r = corner_run(rc, false, d, v, 0.006, 0.026);
    EXPECT_EQ(r.flags & flag::halting, 0u) << rc << " " << d;
    const double area = d <= rc ? rc * rc * std::acos((rc - d) / rc) - (rc - d) * std::sqrt(2.0 * rc * d - d * d)
                                : 2.0 * R * d - 2.0 * rc * rc * (1.0 - kPi / 4.0);
    EXPECT_NEAR(r.area, area, 0.005 * area) << rc << " " << d;
    const double torque = kt * area * v / omega;
    fmt::print("corner {} mm, slot {} mm deep: area / closed form {:.5f}, torque / power balance {:.5f}\n", rc * 1e3,
               d * 1e3, r.area / area, r.torque / torque);
    EXPECT_NEAR(r.torque, torque, 0.03 * torque) << rc << " " << d;
    EXPECT_LT(r.fy, 0.0) << rc << " " << d;  // counter-clockwise, feed +x: to -y, as the flat tool's slot
  }
}

// The corner radius is a solid block's key, and at most the radius; both named in the error.
TEST(EndMill, CornerRadiusNeedsTheSolidBlockAndAtMostTheRadius) {
  const auto tool = [](double rc) { return fmt::format("[tool]\nradius = 0.003\ncorner_radius = {}\n", rc); };
  const std::string block = "[workpiece]\noutline = [[0.0, -0.01], [0.04, -0.01], [0.04, 0.01], [0.0, 0.01]]\n";
  EXPECT_NE(error_of(tool(0.001) + block).find("workpiece.z"), std::string::npos);
  EXPECT_NE(error_of(tool(0.004) + block + "z = [-0.01, 0.0]\n").find("tool.corner_radius"),
            std::string::npos);
  EXPECT_EQ(error_of(tool(0.003) + block + "z = [-0.01, 0.0]\n"), "");
}

// A helix at one axial pitch of depth (2 pi R / (N tan helix): 35 deg, R = 3 mm, N = 3: 8.975 mm)
// engages the same edge length at every angle: the torque is constant, and its mean is the
// straight tool's at the same depth (the same removal), on every material model: the paper's
// field, the general workpiece and the solid block's layers. Measured 1e-5 apart and a spread of
// 4e-5 (the slices' discretisation); bounds 1e-3 and 1e-3 of the mean.
TEST(EndMill, AHelixAtOneAxialPitchCutsAsTheStraightTool) {
  const double pitch = 2.0 * kPi * 0.003 / (3.0 * std::tan(35.0 * kPi / 180.0));
  for (const char* workpiece : {"x = [0.0, 0.1]\ny = [-0.02, 0.02]",
                                "outline = [[0.0, -0.02], [0.1, -0.02], [0.1, 0.02], [0.0, 0.02]]",
                                "outline = [[0.0, -0.02], [0.1, -0.02], [0.1, 0.02], [0.0, 0.02]]\nz = [-0.012, 0.0]"}) {
    double mean[2] = {}, spread[2] = {};
    for (int helical = 0; helical < 2; ++helical) {
      const Scenario sc = parse_scenario(fmt::format(R"(
[tool]
radius = 0.003
teeth = 3
helix_deg = {}
[cutting]
kt = 7.0e8
kr = 2.1e8
depth = {}
[spindle]
rpm = 6000.0
[path]
start = [-0.0035, 0.0]
feed = 0.03
[workpiece]
{}
[structure]
model = "rigid"
[simulation]
dt = 5.0e-5
duration = 0.35
)",
                                                     helical ? 35.0 : 0.0, pitch, workpiece),
                                         "pitch.toml");
      Simulator sim(sc.model);
      Output out;
      double sum = 0.0, lo = 1e300, hi = -1e300;
      int n = 0;
      for (std::size_t k = 0; k <= sc.cycles(); ++k) {
        const double t = static_cast<double>(k) * sc.model.cycle_time();
        ASSERT_NE(sim.update(sc.input_at(t), out), Result::halted) << workpiece;
        if (t > 0.25 && t <= 0.35) {  // full immersion, 30 tooth periods
          sum += out.torque;
          lo = std::min(lo, out.torque);
          hi = std::max(hi, out.torque);
          ++n;
        }
      }
      mean[helical] = sum / n;
      spread[helical] = (hi - lo) / mean[helical];
    }
    EXPECT_NEAR(mean[1], mean[0], 1e-3 * mean[0]) << workpiece;
    EXPECT_LT(spread[1], 1e-3) << workpiece;  // constant (the straight tool's pulses: 100 %)
    EXPECT_GT(spread[0], 0.1) << workpiece;
  }
}
