// The general workpiece (DexelGrid, workpiece.model = "general"): any direction, any outline,
// several intervals per dexel. Each test against an analytic or independent reference.
#include <gtest/gtest.h>

#include "cli_util.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <sys/wait.h>

#include "dexelmill/analysis/lobes.hpp"
#include "dexelmill/validation/path_validation.hpp"
#include "dexelmill/analysis/run.hpp"
#include "dexelmill/dexel_grid.hpp"
#include "dexelmill/outline.hpp"
#include "dexelmill/config/scenario.hpp"
#include "dexelmill/simulator.hpp"

using namespace dexelmill;

namespace {
Vec2 rotate(Vec2 p, double a) { return rotated(p, a); }

Outline rotated_rectangle(double x0, double x1, double y0, double y1, double a) {
  Outline o = Outline::rectangle(x0, x1, y0, y1);
  for (Vec2& p : o.outer) p = rotate(p, a);
  return o;
}

void set_outline(Scenario* sc, const Outline& o) { sc->model.workpiece.set_outline(o); }
}  // namespace

// The paper's full slot (Table 1, N = 4: a constant (-45, -75) N) fed in 12 directions into a
// square block, entering through the face the direction points at: the force is the same one
// turned by the direction. 0.5 % of |F| (the issue's bound) on every cycle of the steady cut;
// the linear chip makes it exact up to rounding.
TEST(General, FullSlotInTwelveDirectionsIsTheTurnedSlotForce) {
  for (int deg = 0; deg < 360; deg += 30) {
    const analysis::PathCase c = analysis::direction_case(deg);  // the case of validate paths
    EXPECT_LT(c.error_percent, 0.5) << c.id << ": " << c.detail;
  }
}

// Partial radial immersion, up- and down-milling, N = 1 and 3, both spindle directions, in
// four feed directions (validate paths runs the counter-clockwise ones at 0 and 30 deg): the
// whole set-up (a strip of material beside the path) turned by the direction, against the closed
// form written in the strip's own frame and turned back (as the single-field test in
// simulator_test.cpp). 2 % of the peak force (the issue's bound).
TEST(General, PartialImmersionInAnyDirectionMatchesTheClosedForm) {
  for (double deg : {0.0, 30.0, 135.0, 250.0}) {
    for (bool clockwise : {false, true}) {
      for (bool up : {true, false}) {
        for (double immersion : {0.10, 0.25, 0.50, 0.75}) {
          for (int teeth : {1, 3}) {
            const analysis::PathCase c = analysis::immersion_case(deg, up, immersion, teeth, clockwise);
            EXPECT_LT(c.error_percent, 2.0) << c.id << ": " << c.detail;
          }
        }
      }
    }
  }
}

// An L-shaped outline with a hole: the lines' intervals integrate to the shoelace area of the
// polygons (an independent computation). Bound: each family's midpoint sampling errs by at most
// half a spacing times the length of the edges along its lines; the mean of both families by
// half that: 0.25 mm x 0.1 mm... here (spacing 0.1 mm, 0.5 m of edges) at most 2.5e-5 m^2 of
// 2.6e-3 m^2, 1 %; the exact crossings make it far smaller in practice: 0.1 % asserted.
TEST(General, OutlineWithAHoleHasTheShoelaceArea) {
  Outline o;
  o.outer = {{0.0, 0.0}, {0.0613, 0.0}, {0.0613, 0.0217}, {0.0291, 0.0217}, {0.0291, 0.0533}, {0.0, 0.0533}};
  o.holes = {{{0.0101, 0.0093}, {0.0203, 0.0071}, {0.0187, 0.0189}}};  // a triangle
  check_outline(o, "workpiece.outline");
  DexelGrid g;
  g.setup(o, 1e-4, 4, 0.005);
  const double exact = outline_area(o);
  EXPECT_NEAR(g.area(), exact, 1e-3 * exact);
  EXPECT_NEAR(exact, 0.0613 * 0.0217 + 0.0291 * (0.0533 - 0.0217) - 0.5 * std::abs(
      (0.0203 - 0.0101) * (0.0189 - 0.0093) - (0.0187 - 0.0101) * (0.0071 - 0.0093)), 1e-12);
}

TEST(General, BadOutlinesAreRefusedNamingTheKey) {
  const auto refused = [](const std::string& workpiece, const std::string& says) {
    try {
      parse_scenario("[workpiece]\n" + workpiece + "\n", "o.toml");
      ADD_FAILURE() << workpiece << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  refused("outline = [[0.0, 0.0], [0.1, 0.1], [0.1, 0.0], [0.0, 0.1]]", "self-intersecting");  // a bow tie
  refused("outline = [[0.0, 0.0], [0.1, 0.0], [0.2, 0.0]]", "fold back");  // collinear: no area
  refused("outline = [[0.0, 0.0], [0.1, 0.0]]", "at least 3");
  refused("outline = [[0.0, 0.0], [0.1, 0.0], [0.1, 0.0], [0.0, 0.1]]", "repeats");
  refused("outline = [[0.0, 0.0], [0.1, 0.0], [0.1, 0.1]]\nholes = [[[0.05, 0.02], [0.2, 0.02], [0.2, 0.04]]]",
          "workpiece.holes[0] is not strictly inside");
  refused("outline = [[0.0, 0.0], [0.1, 0.0], [0.1, 0.1]]\nx = [0.0, 0.1]", "exclude each other");
  refused("holes = [[[0.05, 0.02], [0.2, 0.02], [0.2, 0.04]]]", "needs workpiece.outline");
  refused("outline = [[0.0, 0.0], [0.1, 0.0], [0.1, 0.1]]\nmodel = \"single\"", "workpiece.model = \"single\"");
  refused("outline = [[0.0, 0.0], [0.1, 0.0], [\"a\", 0.1]]", "workpiece.outline[2][0] must be a number");
  refused("model = \"general\"\nspacing = 1e-7", "workpiece.spacing");
  refused("model = \"general\"\nintervals = 65", "workpiece.intervals");
}

namespace {
// Two full slots through a block, the second across the first (it leaves the block, comes back
// into cut material, splits the first slot's dexels again).
std::string crossing_slots(int intervals) { return analysis::crossing_slots_scenario(2, intervals); }
}  // namespace

// The slots' union, computed by hand: two bands of width 2 R across the block, less the square
// where they cross. 0.5 % (the issue's bound for the area; the midpoint sampling of the edges along
// each family's lines is the error, well below it). Mean torque of each slot in the block against
// k_t a (2 R v) / omega (0.5 %).
TEST(General, CrossingSlotsRemoveTheirUnion) {
  const Scenario sc = parse_scenario(crossing_slots(8), "cross.toml");
  ASSERT_TRUE(sc.model.workpiece.general);
  const analysis::RunResult r = analysis::run(sc);
  EXPECT_EQ(r.summary.flags & flag::halting, 0u);
  const double R = 0.01, side = 0.1;
  const double removed = 2.0 * (2.0 * R * side) - (2.0 * R) * (2.0 * R);
  EXPECT_NEAR(r.summary.workpiece_area_initial_m2, side * side, 1e-4 * side * side);
  EXPECT_NEAR(r.summary.workpiece_area_initial_m2 - r.summary.workpiece_area_final_m2, removed, 0.005 * removed);
  const double omega = 2000.0 * 2.0 * kPi / 60.0;
  const double balance = 1.0e8 * 0.01 * (2.0 * R * 0.02) / omega;
  // Slot 1 fully engaged: its centre between x = -0.04 and 0.04 (t = 1.5 .. 5.5 s).
  // Slot 2 fully engaged away from slot 1: y from -0.04 to -0.02 (t = 12.8 .. 13.8 s) and from
  // 0.03 to 0.04 (t = 15.3 .. 15.8 s); crossing slot 1 (|y| < 0.02) it cuts less.
  const auto mean_torque = [&](double t0, double t1) { return analysis::mean_torque(r.samples, t0, t1); };
  const double leg = 0.14 / 0.02, reposition = (0.07 + (0.07 - 0.01377)) / 0.02;
  EXPECT_NEAR(mean_torque(1.5, 5.5), balance, 0.005 * balance);
  const double t2 = leg + reposition;  // slot 2 starts at y = -0.07
  EXPECT_NEAR(mean_torque(t2 + 1.5, t2 + 2.5), balance, 0.005 * balance);
  EXPECT_NEAR(mean_torque(t2 + 5.0, t2 + 5.5), balance, 0.005 * balance);
  // Inside slot 1 the tool cuts nothing: with its centre between slot 1's lower wall and the
  // point where its front reaches the upper wall (y from -0.00877 to 0.00123, t2 + 3.06 .. 3.56 s)
  // the front half of the disc is in slot 1. 2 % of the full-slot torque: the cusps the teeth
  // left on slot 1's walls.
  EXPECT_LT(mean_torque(t2 + 3.1, t2 + 3.5), 0.02 * balance);
}

// A workpiece whose lines would need more pieces than they hold: the cut halts with
// intervals_exhausted (never a wrong force), at the first split.
TEST(General, TooFewIntervalsHaltWithAFlag) {
  Scenario sc = parse_scenario(crossing_slots(1), "cross1.toml");
  sc.model.workpiece.intervals = 1;  // below what the set-up finds for the programme (it raises it)
  const analysis::RunResult r = analysis::run(sc);
  EXPECT_TRUE(r.summary.flags & flag::intervals_exhausted);
  ASSERT_GE(r.summary.halted.t, 0.0);
  // The first slot splits the lines along y as soon as it enters the block.
  EXPECT_LT(r.summary.halted.t, 1.2);
  EXPECT_EQ(r.summary.halted.line, 1);
  for (const auto& q : r.samples) {
    if (q.t > r.summary.halted.t + 1e-9) {
      ASSERT_EQ(q.torque, 0.0);
    }
  }
}

// G2 and G3 full slots on a 40 mm path radius: mean torque = r_T a v tau k_t / pi (for a full
// slot the removed area per second is 2 R v on any path radius), 0.5 %; the constant torque while
// the force turns with the path.
TEST(General, ArcSlotsObeyTheTorqueBalance) {
  for (const char* turn : {"ccw", "cw"}) {
    const std::string text = analysis::arc_slot_scenario(std::string(turn) == "ccw");
    const Scenario sc = parse_scenario(text, "arc.toml");
    const analysis::RunResult r = analysis::run(sc);
    // On the arc after one revolution, until the front comes near the block's face again.
    const double mean = analysis::mean_torque(r.samples, 2.0 + 0.5, 2.0 + kPi * 0.04 / 0.01 - 1.5);
    const double expected = 0.01 * 0.01 * 0.01 * (60.0 / 2000.0) * 1.0e8 / kPi;
    EXPECT_NEAR(mean, expected, 0.005 * expected) << turn;
  }
}

// The general workpiece on the paper's own cut agrees with the single-interval field: the +x
// slot of Table 1 with N = 4 gives both the constant (-45, -75) N to 0.1 %.
TEST(General, AgreesWithTheSingleFieldOnThePapersSlot) {
  Scenario single = table1_scenario();
  single.model.tool.teeth = 4;
  single.duration = 1.5;
  Scenario general = single;
  general.model.workpiece.general = true;
  general.model.workpiece.spacing = 1e-4;
  const auto a = analysis::run(single), b = analysis::run(general);
  ASSERT_TRUE(a.summary.window.found && b.summary.window.found);
  EXPECT_EQ(a.summary.window.begin, b.summary.window.begin);
  EXPECT_NEAR(b.summary.fx.mean, -45.0, 0.045);
  EXPECT_NEAR(b.summary.fy.mean, -75.0, 0.075);
  EXPECT_NEAR(a.summary.fx.mean, b.summary.fx.mean, 0.045);
}

// The same slot with a step that turns the spindle by a fifth of a passage bin (2 pi / 1024 rad,
// the chip bound's directions: DexelGrid::Passage), as automatic substeps and fine steps do: the
// bound must compare a blade with the blade before it, not with itself a step ago. Before the fix
// it did, and clipped the chips to a micrometre whenever a blade stayed in a bin for a step: Table
// 2's slot at dt 2e-5 s gave a mean torque of 1.40 instead of 6.37 N m, and an unstable slot on
// the general workpiece never chattered (c201 of `validate control --cases 300`). The same bounds
// as above, and the single field at the same step within 0.1 %.
TEST(General, AStepShorterThanAPassageBinKeepsTheWholeChip) {
  Scenario single = table1_scenario();
  single.model.tool.teeth = 4;
  single.duration = 1.5;
  const double omega = single.rpm * 2.0 * kPi / 60.0;
  single.model.dt = 2.0 * kPi / 1024.0 / 5.0 / omega;
  Scenario general = single;
  general.model.workpiece.general = true;
  general.model.workpiece.spacing = 1e-4;
  const auto a = analysis::run(single), b = analysis::run(general);
  ASSERT_TRUE(a.summary.window.found && b.summary.window.found);
  EXPECT_NEAR(b.summary.fx.mean, -45.0, 0.045);
  EXPECT_NEAR(b.summary.fy.mean, -75.0, 0.075);
  EXPECT_NEAR(a.summary.fx.mean, b.summary.fx.mean, 0.045);
  EXPECT_NEAR(a.summary.torque.mean, b.summary.torque.mean, 1e-3 * std::abs(a.summary.torque.mean));
}

// reset() restores the initial workpiece without allocating; the same run twice is bit-identical.
TEST(General, ResetRepeatsTheRunBitForBit) {
  Scenario sc = parse_scenario(crossing_slots(8), "cross.toml");
  sc.duration = 9.0;
  Simulator sim(sc.model);
  const auto drive = [&] {
    Output o;
    for (std::size_t i = 0; i <= sc.cycles(); ++i) sim.update(sc.input_at(i * sc.model.cycle_time()), o);
    return o;
  };
  const Output first = drive();
  const double area = sim.grid().area();
  sim.reset();
  EXPECT_NEAR(sim.grid().area(), 0.01, 1e-6);
  const Output again = drive();
  EXPECT_EQ(first.fx, again.fx);
  EXPECT_EQ(first.torque, again.torque);
  EXPECT_EQ(area, sim.grid().area());
}

// Large feeds per tooth: the torque balance k_t a (2 R v) / omega holds up to the validated 0.2 R
// (N = 2, v = 0.02 m/s: 1000, 500 and 300 rpm are f_z = 0.06, 0.12 and 0.2 R), 0.5 %. At 0.12 R
// the half-chords alone left slivers behind the foot that split the lines until the pool ran out;
// the crossing that ends a sweep now takes everything back to the one that began it. Beyond
// 0.2 R the cut halts with feed_per_tooth_too_large (at 0.3 R the removal was 25 % off).
TEST(General, LargeFeedsPerToothKeepTheTorqueBalanceOrHalt) {
  for (double rpm : {1000.0, 500.0, 300.0, 200.0}) {
    Scenario sc = table1_scenario();
    sc.model.tool.teeth = 2;
    sc.model.workpiece.general = true;
    sc.model.workpiece.spacing = sc.model.tool.radius / 50.0;
    sc.model.workpiece.intervals = 64;  // the cusps a 2 mm feed per tooth leaves on the walls
    sc.model.workpiece.x_end = 0.5;
    sc.rpm = rpm;
    sc.feed = 0.02;
    sc.duration = 4.0;
    const analysis::RunResult r = analysis::run(sc);
    const double fz = sc.feed * 60.0 / (rpm * 2);
    if (fz > kMaxFeedPerToothOfRadius * sc.model.tool.radius * (1.0 + 1e-6)) {
      EXPECT_TRUE(r.summary.flags & flag::feed_per_tooth_too_large) << rpm;
      EXPECT_GE(r.summary.halted.t, 0.0) << rpm;
      continue;
    }
    EXPECT_EQ(r.summary.flags & flag::halting, 0u) << rpm;
    ASSERT_TRUE(r.summary.window.found) << rpm;
    const double balance = sc.model.cutting.kt * sc.depth * (2.0 * sc.model.tool.radius * sc.feed) / (rpm * 2.0 * kPi / 60.0);
    EXPECT_NEAR(r.summary.torque.mean, balance, 0.005 * balance) << rpm << " rpm, f_z " << fz << " m";
  }
}

// The CLI says why a general run stopped and exits 2.
TEST(General, CliNamesTheHaltAndExitsTwo) {
  const std::string out = dexelmill::test::temp_dir("general_halt");
  const std::string cmd = std::string(DEXELMILL_CLI) + " run " + DEXELMILL_EXAMPLES +
                          "/table1.toml --set workpiece.model=general --set tool.teeth=2 --set spindle.rpm=200"
                          " --set path.feed=0.02 --no-plot --out " + out + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string text;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p) != nullptr) text += buf;
  const int st = pclose(p);
  EXPECT_EQ(WEXITSTATUS(st), 2) << text;
  EXPECT_NE(text.find("feed per tooth exceeds 20 % of the tool radius"), std::string::npos) << text;
  EXPECT_NE(text.find("WARNING: feed_per_tooth_too_large"), std::string::npos) << text;
}

// Table 2 turned by 90 deg: fed along +y into the block, the structure flexible in y (one mode of
// the same 500 rad/s, 10 % damping, 1e7 N/m). a = 10 mm is stable, a = 30 mm chatters near the
// paper's 530 rad/s (5 %), and the frequency is found in y (it used to be taken from x only).
TEST(General, TurnedTable2ChattersInYAtThePapersFrequency) {
  for (double depth : {0.01, 0.03}) {
    const Scenario sc = load_scenario(std::string(DEXELMILL_EXAMPLES) + "/table2.toml",
                                      {fmt::format("cutting.depth={}", depth), "path.start=[0.0,-0.06]",
                                       "path.direction_deg=90", "workpiece.x=[-0.05,0.05]", "workpiece.y=[-0.05,0.15]",
                                       "structure.model=\"modal\"",
                                       "structure.modes=[{direction=\"y\", frequency_hz=79.57747154594767, "
                                       "damping=0.1, stiffness=1e7}]"});
    ASSERT_TRUE(sc.model.workpiece.general);
    const analysis::RunResult r = analysis::run(sc);
    ASSERT_TRUE(r.summary.chatter.decided) << depth << ": " << r.summary.chatter.reason;
    if (depth < 0.02) {
      EXPECT_TRUE(r.summary.chatter.stable) << r.summary.chatter.reason;
    } else {
      EXPECT_FALSE(r.summary.chatter.stable) << r.summary.chatter.reason;
      EXPECT_NEAR(r.summary.chatter.chatter_frequency_rad_s, 530.0, 0.05 * 530.0);
    }
  }
}

// Stability lobes for a cut in any direction: Table 2 with the same mode in x and in y (a
// structure that looks the same from every angle), turned by 30, 90 and 200 deg (workpiece,
// start and feed): zoa and sdm give the original lobes to 1e-6 (the directional matrix of the
// feed's frame is turned into x and y), and the time-domain limit on the general workpiece lies
// within 2 % of sdm's at 600 rpm.
TEST(General, LobesOfATurnedCutAreTheOriginalOnes) {
  const std::string modes = "structure.modes=[{direction=\"x\", frequency_hz=79.57747154594767, damping=0.1, "
                            "stiffness=1e7}, {direction=\"y\", frequency_hz=79.57747154594767, damping=0.1, "
                            "stiffness=1e7}]";
  const Scenario base = load_scenario(std::string(DEXELMILL_EXAMPLES) + "/table2.toml", {"structure.model=\"modal\"", modes});
  const std::vector<double> rpms = {450.0, 600.0, 700.0};
  analysis::LobeOptions opt;
  opt.rpms = rpms;
  const auto zoa0 = analysis::lobes_zoa(base, rpms);
  const auto sdm0 = analysis::lobes_sdm(base, opt);
  for (double deg : {30.0, 90.0, 200.0}) {
    const double th = deg * kPi / 180.0;
    Scenario turned = base;
    set_outline(&turned, rotated_rectangle(base.model.workpiece.x_begin, base.model.workpiece.x_end,
                                           base.model.workpiece.y_begin, base.model.workpiece.y_end, th));
    turned.model.workpiece.general = true;
    turned.model.workpiece.spacing = turned.model.tool.radius / 50.0;
    turned.start = rotate(base.start, th);
    turned.feed_direction = th;
    const auto zoa = analysis::lobes_zoa(turned, rpms);
    const auto sdm = analysis::lobes_sdm(turned, opt);
    for (std::size_t i = 0; i < rpms.size(); ++i) {
      EXPECT_NEAR(zoa[i].critical_depth_m, zoa0[i].critical_depth_m, 1e-6 * zoa0[i].critical_depth_m) << deg << " deg";
      EXPECT_NEAR(sdm[i].critical_depth_m, sdm0[i].critical_depth_m, 1e-6 * sdm0[i].critical_depth_m) << deg << " deg";
    }
    analysis::LobeOptions td;
    td.rpms = {600.0};
    const auto t = analysis::lobes_time_domain(turned, td);
    EXPECT_NEAR(t[0].critical_depth_m, sdm0[1].critical_depth_m, 0.02 * sdm0[1].critical_depth_m) << deg << " deg";
  }
}

// Issue 26: along any move of a rigid tool the chip never exceeds the feed per tooth (the centre
// advances by at most that much between two teeth at one angle, and a blade sweeps everything
// between the centre and its tip). An offset pocket out of a pre-drilled hole, the paper's
// "offset pocket" of the issue: the tips graze past the hole's wall, whose lines then held no
// surface of the tooth before; on the whole pocket (11 loops) 129 cycles of 2e6 had chips up to
// 104 um at a feed per tooth of 26.7 um (forces 3.9x the steady ones), on these three loops up
// to 38 um, before the grid bounded the chip by the last blade's passage (DexelGrid::Passage).
TEST(General, TheChipNeverExceedsTheFeedPerToothInAnOffsetPocket) {
  std::string holes = "[[";
  for (int k = 0; k < 36; ++k) {
    const double a = 2.0 * kPi * k / 36.0;
    holes += fmt::format("{}[{:.7f}, {:.7f}]", k ? ", " : "", 0.05 + 0.0058 * std::cos(a), 0.0058 * std::sin(a));
  }
  holes += "]]";
  // R = 5 mm, N = 3 at 3000 rev/min and 4 mm/s: 26.67 um per tooth; loops 4 mm apart (40 %
  // immersion), from the hole outwards, as a CAM system's offset pocket.
  std::string text = fmt::format(R"([tool]
radius = 0.005
teeth = 3
[cutting]
kt = 7.0e8
kr = 2.1e8
depth = 0.003
[spindle]
rpm = 3000
[workpiece]
model = "general"
outline = [[0.0, -0.04], [0.1, -0.04], [0.1, 0.04], [0.0, 0.04]]
holes = {}
[simulation]
dt = 1.0e-4
[path]
start = [0.05, 0.0]
feed = 0.004
)", holes);
  for (int loop = 1; loop <= 3; ++loop) {
    const double h = 0.004 * loop;
    for (const auto& [x, y] : {std::pair{h, 0.0}, {h, h}, {-h, h}, {-h, -h}, {h, -h}, {h, 0.0}}) {
      text += fmt::format("[[path.segment]]\nto = [{:.6f}, {:.6f}]\n", 0.05 + x, y);
    }
  }
  const Scenario sc = parse_scenario(text, "offset_pocket.toml");
  const analysis::RunResult r = analysis::run(sc);
  ASSERT_LT(r.summary.halted.t, 0.0);
  const double fz = 0.004 / (3000.0 / 60.0 * 3);
  std::printf("largest chip %.4g um at t = %.4f s, feed per tooth %.4g um\n", r.summary.largest_chip.max_m * 1e6,
              r.summary.largest_chip.t, fz * 1e6);
  // The bound's margin: one step's motion of the centre (fz / 67 at 3000 rev/min, N = 3,
  // dt = 1e-4 s: 1.5 %) and a direction bin's width; the steady chip itself is fz exactly.
  EXPECT_LE(r.summary.largest_chip.max_m, fz * 1.02);
  EXPECT_NEAR(r.summary.largest_chip.feed_per_tooth_m, fz, 1e-12);
  // The cut is real: the three loops remove material at every pass.
  EXPECT_GT(r.summary.workpiece_area_initial_m2 - r.summary.workpiece_area_final_m2, 2e-4);
}

namespace {
// A comb: `slots` slots along y, `pitch` apart, across a 40 x 30 mm block (zig-zag at one depth,
// each move between slots outside the block), tool radius r.
std::string comb(int slots, double pitch, double r) {
  std::string s = fmt::format(R"(
[tool]
radius = {}
teeth = 2
[cutting]
depth = 0.002
[spindle]
rpm = 6000.0
[path]
start = [0.002, -0.005]
feed = 0.02
[workpiece]
outline = [[0.0, 0.0], [0.04, 0.0], [0.04, 0.03], [0.0, 0.03]]
[structure]
model = "rigid"
[simulation]
dt = 1.0e-4
)",
                              r);
  double y = -0.005;
  for (int k = 0; k < slots; ++k) {
    const double x = 0.002 + k * pitch;
    if (k > 0) s += fmt::format("[[path.segment]]\nto = [{}, {}]\n", x, y);
    y = y < 0.0 ? 0.035 : -0.005;
    s += fmt::format("[[path.segment]]\nto = [{}, {}]\n", x, y);
  }
  return s;
}
}  // namespace

// The general workpiece's intervals come from the programme at set-up: a comb of 12 slots leaves
// 13 pieces on every line along x, more than the default 8 (which halted it with
// intervals_exhausted after the 7th slot): raised to 13 + the margin of 2, said in a warning, and
// the run cuts every slot (removed area 12 x 2 R x 30 mm within 0.5 %, the lines' sampling of the
// slots' edges). A comb of 70 slots needs 71 pieces, beyond the 64 any set-up holds: refused
// before the run, naming the key.
TEST(General, IntervalsComeFromTheProgramme) {
  const Scenario sc = parse_scenario(comb(12, 0.0032, 0.001), "comb.toml");
  EXPECT_EQ(sc.model.workpiece.intervals, 15);
  ASSERT_FALSE(sc.program_warnings.empty());
  EXPECT_NE(sc.program_warnings.back().find("workpiece.intervals raised from 8 to 15"), std::string::npos)
      << sc.program_warnings.back();
  const analysis::RunResult r = analysis::run(sc);
  EXPECT_EQ(r.summary.flags & flag::halting, 0u);
  const double removed = r.summary.workpiece_area_initial_m2 - r.summary.workpiece_area_final_m2;
  EXPECT_NEAR(removed, 12 * 0.002 * 0.03, 0.005 * 12 * 0.002 * 0.03);
  try {
    parse_scenario(comb(70, 0.0005, 0.0001), "comb70.toml");
    ADD_FAILURE() << "a programme leaving 71 pieces on a line was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("workpiece.intervals"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("71 pieces"), std::string::npos) << e.what();
  }
}
