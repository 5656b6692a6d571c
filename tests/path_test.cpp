// The tool path: straight feeds, arcs, rapids and dwells in time; TOML segments; G-code through
// LinuxCNC's rs274.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <unistd.h>

#include <atomic>
#include <mutex>
#include <thread>

#include "cli_util.hpp"
#include "dexelmill/config/gcode.hpp"
#include "dexelmill/analysis/run.hpp"
#include "dexelmill/config/path.hpp"
#include "dexelmill/config/scenario.hpp"

using namespace dexelmill;

namespace {
bool have_rs274() { return access("/usr/bin/rs274", X_OK) == 0; }
}  // namespace

TEST(Path, LinesAndArcsAtTheirFeed) {
  Path p;
  p.set_start({0.0, 0.0}, 0.01, 1000.0);
  PathSegment line;
  line.to = {0.03, 0.04};  // 50 mm
  line.speed = 0.01;       // 5 s
  line.rpm = 1000.0;
  line.depth_end = 0.01;
  p.add(line);
  PathSegment arc;
  arc.kind = PathSegment::Kind::arc;
  arc.centre = {0.03, 0.02};  // radius 20 mm, from the top of the circle a quarter turn ccw
  arc.to = {0.01, 0.02};
  arc.turn = 1;
  arc.speed = 0.02;
  arc.rpm = 2000.0;
  arc.depth_end = 0.005;
  p.add(arc);
  const double quarter = 0.5 * kPi * 0.02 / 0.02;  // length / speed
  EXPECT_NEAR(p.duration(), 5.0 + quarter, 1e-12);
  const Input mid = p.at(2.5);
  EXPECT_NEAR(mid.u_x, 0.015, 1e-15);
  EXPECT_NEAR(mid.u_y, 0.02, 1e-15);
  // Half-way along the arc: 45 deg past the top, on the circle, the depth half-way.
  const Input a = p.at(5.0 + 0.5 * quarter);
  EXPECT_NEAR(std::hypot(a.u_x - 0.03, a.u_y - 0.02), 0.02, 1e-15);
  EXPECT_NEAR(std::atan2(a.u_y - 0.02, a.u_x - 0.03), 0.75 * kPi, 1e-12);
  EXPECT_NEAR(a.depth, 0.0075, 1e-15);
  EXPECT_EQ(a.spindle_rpm, 2000.0);
  const Input end = p.at(1e9);  // after the end: the end
  EXPECT_NEAR(end.u_x, 0.01, 1e-15);
  EXPECT_NEAR(end.u_y, 0.02, 1e-15);
}

TEST(Path, ClockwiseArcsAndFullCircles) {
  Path p;
  p.set_start({0.01, 0.0}, 0.0, 0.0);
  PathSegment circle;
  circle.kind = PathSegment::Kind::arc;
  circle.centre = {0.0, 0.0};
  circle.to = {0.01, 0.0};  // closed: a full turn
  circle.turn = -1;
  circle.speed = 0.01;
  p.add(circle);
  EXPECT_NEAR(p.duration(), 2.0 * kPi * 0.01 / 0.01, 1e-12);
  const Input q = p.at(0.25 * p.duration());  // a quarter turn clockwise from +x: -y
  EXPECT_NEAR(q.u_x, 0.0, 1e-15);
  EXPECT_NEAR(q.u_y, -0.01, 1e-15);
}

TEST(Path, BadSegmentsAreRefused) {
  Path p;
  p.set_start({0.0, 0.0}, 0.0, 0.0);
  PathSegment off;
  off.kind = PathSegment::Kind::arc;
  off.centre = {0.01, 0.0};
  off.to = {0.02, 0.002};  // 1.0198 times the radius from the centre: beyond LinuxCNC's tolerance
  off.speed = 0.01;
  EXPECT_THROW(p.add(off), ConfigError);
  PathSegment slow;
  slow.to = {0.01, 0.0};
  slow.speed = 0.0;
  EXPECT_THROW(p.add(slow), ConfigError);
}

TEST(Path, TomlSegmentsRunAtTheirDepths) {
  // Two passes along +x in one programme, 10 mm deep then 5 mm: the four-tooth slot force of
  // Table 1 is -45 N per 10 mm (proportional to the depth), within 0.5 %.
  const std::string text = R"(
[tool]
teeth = 4
[spindle]
rpm = 2000
[path]
start = [-0.01, 0.0]
feed = 0.01
[[path.segment]]
to = [0.02, 0.0]
depth = 0.01
[[path.segment]]
to = [0.05, 0.0]
depth = 0.005
)";
  const Scenario sc = parse_scenario(text, "two_depths.toml");
  EXPECT_FALSE(sc.straight());
  EXPECT_NEAR(sc.duration, 6.0, 1e-12);  // 30 mm + 30 mm at 10 mm/s
  const analysis::RunResult r = analysis::run(sc);
  EXPECT_LT(r.summary.halted.t, 0.0);
  const auto mean_fx = [&](double t0, double t1) {
    double s = 0.0;
    int n = 0;
    for (const auto& x : r.samples) {
      if (x.t >= t0 && x.t < t1) {
        s += x.fx;
        ++n;
      }
    }
    return s / n;
  };
  EXPECT_NEAR(mean_fx(2.0, 2.9), -45.0, 0.225);   // whole revolutions of 0.03 s: 30 of them
  EXPECT_NEAR(mean_fx(4.5, 5.4), -22.5, 0.1125);
}

TEST(Path, AnArcThroughTheMaterialHaltsWithItsSegment) {
  // The single-interval field cannot follow an arc through the material: it halts there, and
  // says which segment. (The general workpiece follows it: tests/general_test.cpp.)
  const std::string text = R"(
[tool]
teeth = 4
[workpiece]
model = "single"
[path]
start = [-0.01, 0.0]
[[path.segment]]
to = [0.02, 0.0]
[[path.segment]]
to = [0.04, 0.02]
arc_center = [0.02, 0.02]
turn = "ccw"
)";
  const Scenario sc = parse_scenario(text, "arc.toml");
  const analysis::RunResult r = analysis::run(sc);
  ASSERT_GE(r.summary.halted.t, 0.0);
  EXPECT_EQ(r.summary.halted.line, 2);
  EXPECT_NEAR(r.summary.halted.t, 3.0, 0.01);  // where the arc begins
}

TEST(Path, SegmentErrorsNameTheKey) {
  EXPECT_THROW(parse_scenario("[[path.segment]]\nto = [0.01, 0.0]\narc_center = [0.0, 0.0]\n", "a.toml"), ConfigError);
  try {
    parse_scenario("[[path.segment]]\nto = [0.02, 0.002]\narc_center = [0.01, 0.0]\nturn = \"cw\"\n[path]\nstart = [0.0, 0.0]\n", "b.toml");
    FAIL() << "an arc whose end is off its circle was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("path.segment[0]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not on its circle"), std::string::npos) << e.what();
  }
}

// G18 / G19 arcs (XZ, YZ) are followed as chords with a sagitta of at most 0.1 um: the depth changes
// along them. rs274's order is (Z, X) in XZ and (Y, Z) in YZ. A G18 arc from X8 Z0.5 to X32 Z0.5
// about X20 Z28.05 (r = 30.05 mm) dips to Z-2: the chords' ends lie on the circle, the lowest is
// 2 mm deep, the length is r times the sweep (less the chords' shortening), Y unchanged.
TEST(Gcode, ArcsOutsideTheXyPlaneAreFollowedAsChords) {
  const std::string canonical =
      "    1 N..... USE_LENGTH_UNITS(CANON_UNITS_MM)\n"
      "    2 N1     SET_FEED_RATE(600.0000)\n"
      "    3 N2     STRAIGHT_TRAVERSE(8.0000, 10.0000, 0.5000, 0.0000, 0.0000, 0.0000)\n"
      "    4 N3     SELECT_PLANE(CANON_PLANE_XZ)\n"
      "    5 N4     ARC_FEED(0.5000, 32.0000, 28.0500, 20.0000, -1, 10.0000, 0.0000, 0.0000, 0.0000)\n"
      "    6 N5     SELECT_PLANE(CANON_PLANE_XY)\n";
  MachineMap m;  // origin 0, top 0, mm
  const config::GcodeProgram g = config::parse_canonical(canonical, "p.ngc", m);
  const double r = 30.05e-3, cz = 28.05e-3, cx = 20e-3;
  const double sweep = 2.0 * std::asin(12e-3 / r);  // the short way below the centre
  double deepest = 0.0, length = 0.0;
  Vec2 p_prev{0.008, 0.01};
  std::size_t chords = 0;
  for (std::size_t i = 0; i < g.path.size(); ++i) {
    const PathSegment& s = g.path.segment(i);
    if (s.line != 4) continue;
    ASSERT_EQ(s.kind, PathSegment::Kind::feed);
    EXPECT_NEAR(s.to.y, 0.01, 1e-15);  // Y stays
    const double z = -s.depth_end;     // the top at 0: depth = -z below it (above: 0)
    if (s.depth_end > 0.0) {
      EXPECT_NEAR(std::hypot(s.to.x - cx, z - cz), r, 1e-9) << i;
    }
    deepest = std::max(deepest, s.depth_end);
    length += std::hypot(norm(s.to - p_prev), s.dz);
    p_prev = s.to;
    ++chords;
  }
  EXPECT_NEAR(p_prev.x, 0.032, 1e-12);
  EXPECT_NEAR(deepest, 0.002, 1e-6);  // the lowest chord end within its angle of the bottom
  // A chord of angle a is shorter than its arc by a^2 / 24 of it: 1.1e-6 at the 5.2 mrad chords.
  EXPECT_NEAR(length, r * sweep, 2e-6 * r * sweep);
  // Sagitta r (1 - cos(a / 2)) <= 0.1 um: at least sweep / (2 acos(1 - 0.1 um / r)) chords.
  EXPECT_GE(static_cast<double>(chords), sweep / (2.0 * std::acos(1.0 - 1e-7 / r)));
}

TEST(Gcode, CanonicalCommandsBecomeSegments) {
  // What rs274 prints for G21 G17 / F600 G1 X10 / G2 X20 Y0 I5 J0 / G0 Z5, with the N words
  // that number the source lines.
  const std::string canonical =
      "    1 N..... USE_LENGTH_UNITS(CANON_UNITS_MM)\n"
      "    8 N2     SET_FEED_RATE(600.0000)\n"
      "    9 N3     STRAIGHT_FEED(10.0000, 0.0000, -5.0000, 0.0000, 0.0000, 0.0000)\n"
      "   11 N4     ARC_FEED(20.0000, 0.0000, 15.0000, 0.0000, -1, -5.0000, 0.0000, 0.0000, 0.0000)\n"
      "   12 N5     STRAIGHT_TRAVERSE(20.0000, 0.0000, 5.0000, 0.0000, 0.0000, 0.0000)\n";
  MachineMap m;  // origin 0, top 0, mm
  const config::GcodeProgram g = config::parse_canonical(canonical, "p.ngc", m);
  // The rapid from Z-5 to Z5 crosses the block's top (Z0): it is split there, since the depth is
  // linear along a segment (the part above the top has none).
  ASSERT_EQ(g.path.size(), 4u);
  EXPECT_EQ(g.path.segment(0).line, 3);
  EXPECT_NEAR(g.path.segment(0).speed, 0.01, 1e-15);  // 600 mm/min
  EXPECT_NEAR(g.path.segment(0).depth_end, 0.005, 1e-15);
  EXPECT_EQ(g.path.segment(1).kind, PathSegment::Kind::arc);
  EXPECT_EQ(g.path.segment(1).turn, -1);
  EXPECT_EQ(g.path.segment(1).line, 4);
  EXPECT_EQ(g.path.segment(2).kind, PathSegment::Kind::rapid);
  EXPECT_EQ(g.path.segment(2).depth_end, 0.0);  // at the top
  EXPECT_NEAR(g.path.segment(2).dz, 0.005, 1e-15);
  EXPECT_EQ(g.path.segment(3).kind, PathSegment::Kind::rapid);
  EXPECT_EQ(g.path.segment(3).depth_end, 0.0);  // above the top: nothing cut
  EXPECT_NEAR(g.path.segment(3).dz, 0.005, 1e-15);
  // 10 mm and 5 mm down at 10 mm/s, a half circle of radius 5 mm, 10 mm up at the rapid speed
  // (0.1 m/s): the feed is along the 3D path.
  EXPECT_NEAR(g.path.duration(), std::hypot(10.0, 5.0) / 10.0 + kPi * 0.005 / 0.01 + 0.01 / 0.1, 1e-12);
  // Inches (G20) and a machine origin.
  MachineMap o;
  o.origin = {0.1, 0.0};
  const config::GcodeProgram in = config::parse_canonical(
      "1 N..... USE_LENGTH_UNITS(CANON_UNITS_INCHES)\n2 N1 SET_FEED_RATE(10.0)\n3 N2 STRAIGHT_FEED(4.0, 1.0, 0.0, 0, 0, 0)\n", "i.ngc", o);
  EXPECT_NEAR(in.path.segment(0).to.x, 4.0 * 0.0254 - 0.1, 1e-15);
  EXPECT_NEAR(in.path.segment(0).to.y, 0.0254, 1e-15);
  EXPECT_NEAR(in.path.segment(0).speed, 10.0 * 0.0254 / 60.0, 1e-15);
  // An XZ arc is followed (chords); one whose end is off its circle beyond LinuxCNC's tolerance
  // is refused naming its line.
  EXPECT_GT(config::parse_canonical("1 N7 SELECT_PLANE(CANON_PLANE_XZ)\n2 N7 SET_FEED_RATE(100)\n"
                                    "3 N8 ARC_FEED(1, 0, 0.5, 0, 1, 0, 0, 0, 0)\n", "xz.ngc", m)
                .path.size(),
            10u);
  try {
    config::parse_canonical("1 N7 SELECT_PLANE(CANON_PLANE_XZ)\n2 N7 SET_FEED_RATE(100)\n"
                            "3 N8 ARC_FEED(1, 0.5, 0.5, 0, 1, 0, 0, 0, 0)\n", "xz.ngc", m);
    ADD_FAILURE() << "an XZ arc off its circle was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("xz.ngc:8"), std::string::npos) << e.what();
  }
}

TEST(Gcode, FuzzFindingsAreRefusedNotUndefined) {
  // Found by fuzz_canonical: a rotation far outside int was converted to int (undefined
  // behaviour); a command without its number read past the end of its arguments.
  MachineMap m;
  for (const char* text : {"1 N3 SET_FEED_RATE(100)\n2 N4 ARC_FEED(20, 0, 15, 0, 1e300, 0, 0, 0, 0)\n",
                           "1 N3 SET_FEED_RATE(100)\n2 N4 ARC_FEED(20, 0, 15, 0, nan, 0, 0, 0, 0)\n",
                           "1 N3 SET_FEED_RATE()\n", "1 N3 DWELL()\n"}) {
    EXPECT_THROW(config::parse_canonical(text, "f.ngc", m), ConfigError) << text;
  }
}

TEST(Gcode, TheHilSlotProgrammeRunsOfflineWithTheHilForces) {
  if (!have_rs274()) GTEST_SKIP() << "rs274 (linuxcnc-uspace) not installed";
  // The Table 2 slot programme of the HIL through LinuxCNC's interpreter, without LinuxCNC:
  // the first pass (a = 10 mm, stable) has the constant Fx of Table 2, a v tau k_r / 4 = 300 N
  // (0.5 %), and the run takes the programme's time at its feeds.
  Scenario sc = load_scenario(std::string(DEXELMILL_SOURCE_DIR) + "/adapters/linuxcnc/hil.toml",
                              {"path.gcode=\"" + std::string(DEXELMILL_SOURCE_DIR) +
                               "/adapters/linuxcnc/gcode/table2_slot.ngc\""});
  ASSERT_FALSE(sc.straight());
  EXPECT_TRUE(sc.model.clockwise);  // M3
  const analysis::RunResult r = analysis::run(sc);
  EXPECT_LT(r.summary.halted.t, 0.0);
  double fx = 0.0;
  int n = 0;
  for (const auto& s : r.samples) {
    if (s.u_y < -0.02 && s.u_x > 0.03 && s.u_x < 0.07) {  // the first pass, well inside the cut
      fx += s.fx;
      ++n;
    }
  }
  ASSERT_GT(n, 1000);
  EXPECT_NEAR(fx / n, -300.0, 1.5);
}

// path.feed_override and path.spindle_override act as a CNC's overrides: every feed move of the
// programme runs at the factor times its F (its duration divided by it), rapids and dwells as
// programmed, every spindle speed times its factor; a speed beyond the simulator's range is refused
// naming the key.
TEST(Gcode, FeedAndSpindleOverridesScaleTheProgrammesFeedsAndSpeeds) {
  if (!have_rs274()) GTEST_SKIP() << "rs274 (linuxcnc-uspace) not installed";
  const std::string hil = std::string(DEXELMILL_SOURCE_DIR) + "/adapters/linuxcnc/hil.toml";
  const std::string prog = "path.gcode=\"" + std::string(DEXELMILL_SOURCE_DIR) + "/adapters/linuxcnc/gcode/table2_slot.ngc\"";
  const Scenario plain = load_scenario(hil, {prog});
  const Scenario over = load_scenario(hil, {prog, "path.feed_override=0.5", "path.spindle_override=1.25"});
  ASSERT_EQ(plain.program.size(), over.program.size());
  int feeds = 0, rapids = 0;
  for (std::size_t i = 0; i < plain.program.size(); ++i) {
    const PathSegment& a = plain.program.segment(i);
    const PathSegment& b = over.program.segment(i);
    const bool feed = a.kind == PathSegment::Kind::feed || a.kind == PathSegment::Kind::arc;
    EXPECT_EQ(b.speed, feed ? 0.5 * a.speed : a.speed) << i;
    EXPECT_EQ(b.rpm, 1.25 * a.rpm) << i;
    const double span_a = plain.program.t_end(i) - plain.program.t_begin(i);
    const double span_b = over.program.t_end(i) - over.program.t_begin(i);
    EXPECT_NEAR(span_b, feed ? 2.0 * span_a : span_a, 1e-12 * (1.0 + span_a)) << i;
    feeds += feed;
    rapids += a.kind == PathSegment::Kind::rapid;
  }
  EXPECT_GT(feeds, 0);
  EXPECT_GT(rapids, 0);
  try {
    load_scenario(hil, {"spindle.rpm=20000", "path.spindle_override=10"});  // 2e5 rev/min
    ADD_FAILURE() << "a spindle speed beyond 1e5 rev/min was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("path.spindle_override = 10"), std::string::npos) << e.what();
  }
}

TEST(Gcode, InterpreterErrorsNameTheLine) {
  if (!have_rs274()) GTEST_SKIP() << "rs274 (linuxcnc-uspace) not installed";
  const std::string file = dexelmill::test::temp_dir("bad_arc.ngc");
  std::ofstream(file) << "G21 G90\nG1 X10 F100\n(a comment)\nG2 X20 Y0 R-1\nM2\n";
  try {
    config::import_gcode(file, MachineMap{});
    FAIL() << "an impossible arc was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(file + ":4: G-code error"), std::string::npos) << e.what();
  }
  EXPECT_THROW(config::import_gcode(file + ".missing", MachineMap{}), ConfigError);
}

TEST(Gcode, CliRefusesWhatTheModelCannotFollowAndFlagsRapidsInMaterial) {
  if (!have_rs274()) GTEST_SKIP() << "rs274 (linuxcnc-uspace) not installed";
  using dexelmill::test::run_cli;
  const std::string hil = std::string(DEXELMILL_SOURCE_DIR) + "/adapters/linuxcnc/hil.toml";
  const std::string arc = dexelmill::test::temp_dir("arc_in.ngc");
  std::ofstream(arc) << "G21 G90 G17\nS600 M4\nG0 X-15 Y0 Z5\nG1 Z-10 F600\nG1 X20 F1200\nG2 X40 Y20 I0 J20\nG0 Z5\nM2\n";
  const std::string single = std::string(DEXELMILL_SOURCE_DIR) + "/examples/table1_n4.toml";
  const auto a = run_cli("run " + single + " --set workpiece.model=single --set simulation.duration=100 --gcode " + arc + " --no-plot --out " + dexelmill::test::temp_dir("arc_out"));
  EXPECT_EQ(a.status, 2) << a.output;
  EXPECT_NE(a.output.find(arc + " line 6"), std::string::npos) << a.output;
  const std::string rapid = dexelmill::test::temp_dir("rapid_in.ngc");
  std::ofstream(rapid) << "G21 G90 G17\nS600 M4\nG0 X-15 Y0 Z5\nG0 Z-10\nG0 X20\nG0 Z5\nM2\n";
  const auto g = run_cli("run " + hil + " --gcode " + rapid + " --no-plot --out " + dexelmill::test::temp_dir("rapid_out"));
  EXPECT_EQ(g.status, 0) << g.output;
  EXPECT_NE(g.output.find("WARNING: rapid_in_material"), std::string::npos) << g.output;
  EXPECT_NE(g.output.find(rapid + " line 5"), std::string::npos) << g.output;
}

// An arc's end off the start's circle within LinuxCNC's tolerance (rounded words) is followed
// as LinuxCNC moves it: a spiral whose radius changes linearly with the angle, ending exactly on
// the programmed end; beyond the tolerance it is refused.
TEST(Path, AnArcEndOffItsCircleWithinLinuxCncsToleranceIsASpiral) {
  const double r0 = 0.01, r1 = 0.01 + 40e-6;  // 40 um: a CAM post's third decimal, rounded twice
  Path p;
  p.set_start({r0, 0.0}, 0.0, 1000.0);
  PathSegment s;
  s.kind = PathSegment::Kind::arc;
  s.centre = {0.0, 0.0};
  s.to = {-r1, 0.0};
  s.turn = 1;
  s.speed = 0.01;
  s.rpm = 1000.0;
  p.add(s);
  // The length is the mean radius times the angle (to first order in (r1 - r0) / r0).
  EXPECT_NEAR(p.duration(), kPi * 0.5 * (r0 + r1) / 0.01, 1e-12);
  for (int k = 0; k <= 100; ++k) {
    const Input in = p.at(p.duration() * k / 100.0);
    // Radius and angle linear in time: exact up to the rounding of cos/sin (1e-17 m).
    EXPECT_NEAR(std::hypot(in.u_x, in.u_y), r0 + (r1 - r0) * k / 100.0, 1e-15) << k;
    EXPECT_NEAR(std::atan2(in.u_y, in.u_x), k == 100 ? kPi : kPi * k / 100.0, 1e-12) << k;
  }
  EXPECT_EQ(p.at(p.duration()).u_x, -r1);
  // 100 um off a 10 mm radius: beyond 72 um and 0.1 % of the radius.
  Path q;
  q.set_start({r0, 0.0}, 0.0, 1000.0);
  s.to = {-r0 - 100e-6, 0.0};
  EXPECT_THROW(q.add(s), ConfigError);
  // 0.4 mm off a 0.5 m radius: within 0.1 % of the radius.
  Path big;
  big.set_start({0.5, 0.0}, 0.0, 1000.0);
  s.to = {-0.5004, 0.0};
  EXPECT_NO_THROW(big.add(s));
}

namespace {
std::string write_file(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}
}  // namespace

// What CAM programmes carry: arcs with three decimals (their ends off the circle by up to a
// micrometre), any tool number and cutter compensation with the scenario's tool, subroutines in
// files beside the programme, rotary axis words (refused naming the line), no feed motion
// (refused, never replaced by the scenario's path).
// The moves at full precision: an inch programme whose words have ten decimals (rs274 prints
// four: 0.3333 in is 0.85 um from 0.3333333333 in) is followed to the double's rounding (1e-12 m
// covers the conversions, far below the 0.85 um), its arc's centre too. Where the gcode module's
// moves are not rs274's (here a doctored list), rs274's are used and a warning says where.
TEST(Gcode, MovesAreReadAtFullPrecision) {
  if (!have_rs274()) GTEST_SKIP() << "rs274 (linuxcnc-uspace) not installed";
  const std::string dir = dexelmill::test::temp_dir("precise");
  std::filesystem::create_directories(dir);
  const std::string file = write_file(dir + "/inch.ngc",
                                      "G20 G17 G90\nS3000 M3\nG0 X-0.2 Y0.1234567891 Z0.1\nG1 Z-0.0123456789 F20\n"
                                      "G1 X0.3333333333\nG2 X0.5333333333 Y0.1234567891 I0.1 J0.0000000001\nM5\nM2\n");
  MachineMap m;
  m.units_to_m = 0.0254;
  config::GcodeOptions opt;
  opt.tool_diameter = 0.006;
  const config::GcodeProgram g = config::import_gcode(file, m, opt);
  EXPECT_TRUE(g.full_precision);
  EXPECT_TRUE(g.warnings.empty()) << (g.warnings.empty() ? "" : g.warnings[0]);
  bool line = false, arc = false;
  for (std::size_t i = 0; i < g.path.size(); ++i) {
    const PathSegment& s = g.path.segment(i);
    if (s.kind == PathSegment::Kind::feed && std::abs(s.to.x - 0.3333333333 * 0.0254) < 1e-7) {
      line = true;
      EXPECT_NEAR(s.to.x, 0.3333333333 * 0.0254, 1e-12);
      EXPECT_NEAR(s.to.y, 0.1234567891 * 0.0254, 1e-12);
    }
    if (s.kind == PathSegment::Kind::arc) {
      arc = true;
      EXPECT_NEAR(s.centre.x, 0.4333333333 * 0.0254, 1e-12);
      EXPECT_NEAR(s.centre.y, 0.1234567892 * 0.0254, 1e-12);
      EXPECT_NEAR(s.to.x, 0.5333333333 * 0.0254, 1e-12);
    }
  }
  EXPECT_TRUE(line && arc);
  // rs274's text with a gcode module's list that parts from it at the second move.
  const std::string canonical = "1 N1 USE_LENGTH_UNITS(CANON_UNITS_MM)\n2 N2 SET_FEED_RATE(100.0000)\n"
                                "3 N3 STRAIGHT_FEED(1.2346, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000)\n"
                                "4 N4 STRAIGHT_FEED(2.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000)\n";
  const std::vector<config::PreciseMove> doctored = {{'F', {1.2345678 / 25.4, 0, 0, 0, 0, 0}},
                                                     {'F', {2.001 / 25.4, 0, 0, 0, 0, 0}}};
  const config::GcodeProgram d = config::parse_canonical(canonical, "d.ngc", MachineMap{}, &doctored);
  EXPECT_FALSE(d.full_precision);
  ASSERT_FALSE(d.warnings.empty());
  EXPECT_NE(d.warnings[0].find("move 2"), std::string::npos) << d.warnings[0];
  EXPECT_DOUBLE_EQ(d.path.segment(0).to.x, 1.2346e-3);  // rs274's
  const std::vector<config::PreciseMove> right = {{'F', {1.2345678 / 25.4, 0, 0, 0, 0, 0}},
                                                  {'F', {2.0 / 25.4, 0, 0, 0, 0, 0}}};
  const config::GcodeProgram r = config::parse_canonical(canonical, "r.ngc", MachineMap{}, &right);
  EXPECT_TRUE(r.full_precision);
  EXPECT_NEAR(r.path.segment(0).to.x, 1.2345678e-3, 1e-15);
}

TEST(Gcode, CamProgrammesRunAsLinuxCncRunsThem) {
  if (!have_rs274()) GTEST_SKIP() << "rs274 (linuxcnc-uspace) not installed";
  const std::string dir = dexelmill::test::temp_dir("cam");
  std::filesystem::create_directories(dir);
  // Arcs as a post writes them: centre words rounded to three decimals (radius 7.0718 mm, the
  // end 1.4 um off the start's circle: refused before, LinuxCNC's tolerance is 28 um).
  const std::string arcs = write_file(dir + "/arcs.ngc",
                                      "G21 G17 G90\nT4 M6\nS3000 M3\nG0 X0 Y0 Z1\nG1 Z-1 F200\n"
                                      "G2 X10 Y0 I5.001 J-5\nG3 X0 Y0 I-5.001 J5\nG0 Z5\nM5\nM2\n");
  MachineMap m;
  config::GcodeOptions opt;
  opt.tool_diameter = 0.01;
  const config::GcodeProgram a = config::import_gcode(arcs, m, opt);
  int n_arcs = 0;
  for (std::size_t i = 0; i < a.path.size(); ++i) n_arcs += a.path.segment(i).kind == PathSegment::Kind::arc;
  EXPECT_EQ(n_arcs, 2);
  // The spiral ends on the programmed end (rs274 prints four decimals: 1e-7 m).
  EXPECT_NEAR(a.path.at(a.path.duration()).u_x, 0.0, 1e-7);
  EXPECT_TRUE(a.full_precision);  // a tool change (T4 M6): the gcode module finds the tool in rs274's map

  // T100 and cutter compensation: the left offset is the scenario's tool radius (5 mm).
  const std::string comp = write_file(dir + "/comp.ngc",
                                      "G21 G17 G90\nT100 M6\nS3000 M3\nG0 X-20 Y0 Z1\nG1 Z-1 F200\n"
                                      "G41 G1 X0 Y0\nG1 X30\nG40 G1 X40 Y-10\nM2\n");
  const config::GcodeProgram c = config::import_gcode(comp, m, opt);
  // The move to X30 under G41 runs 5 mm to the left of y = 0.
  const auto y_at_x30 = [](const config::GcodeProgram& g) {
    for (std::size_t i = 0; i < g.path.size(); ++i) {
      if (std::abs(g.path.segment(i).to.x - 0.03) < 1e-9) return g.path.segment(i).to.y;
    }
    return std::nan("");
  };
  EXPECT_NEAR(y_at_x30(c), 0.005, 1e-7);
  // A tool table as LinuxCNC takes it (mm): T7 is 8 mm across (4 mm offset); T8 is not in it.
  opt.tool_table = write_file(dir + "/tool.tbl", "T7 P1 D8.0 Z0 ;an 8 mm cutter\n");
  const std::string t7 = write_file(dir + "/t7.ngc",
                                    "G21 G17 G90\nT7 M6\nS3000 M3\nG0 X-20 Y0 Z1\nG1 Z-1 F200\n"
                                    "G41 G1 X0 Y0\nG1 X30\nG40 G1 X40 Y-10\nM2\n");
  const config::GcodeProgram c7 = config::import_gcode(t7, m, opt);
  EXPECT_NEAR(y_at_x30(c7), 0.004, 1e-7);
  // The gcode module does not put the changed tool into the spindle for cutter compensation: its
  // offsets differ from rs274's, which are then used, and a warning says so.
  EXPECT_TRUE(c7.full_precision || (!c7.warnings.empty() && c7.warnings[0].find("disagreed") != std::string::npos));
  const std::string t8 = write_file(dir + "/t8.ngc", "G21 G90\nF100\nT8 M6\nG1 X1\nM2\n");
  try {
    config::import_gcode(t8, m, opt);
    FAIL() << "T8 was found in a table without it";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(t8 + ":3: G-code error"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("path.tool_table"), std::string::npos) << e.what();
  }
  opt.tool_table.clear();

  // A subroutine file beside the programme (LinuxCNC's o<name> call), found from any working
  // directory; its moves are named by the programme line they follow.
  write_file(dir + "/pass.ngc", "o<pass> sub\nG1 X#1 Y0 F300\nG1 X#1 Y#2\no<pass> endsub\nM2\n");
  const std::string main = write_file(dir + "/main.ngc", "G21 G90\nS2000 M3\nG0 X0 Y0 Z-1\no<pass> call [20] [5]\nG1 X0 F300\nM2\n");
  const config::GcodeProgram s = config::import_gcode(main, m, opt);
  ASSERT_EQ(s.path.size(), 4u);
  EXPECT_NEAR(s.path.segment(1).to.x, 0.02, 1e-12);
  EXPECT_NEAR(s.path.segment(2).to.y, 0.005, 1e-12);
  EXPECT_EQ(s.path.segment(2).line, 3);  // after line 3, the last numbered one
  // A called file that does not exist: named, with where it was searched.
  const std::string missing = write_file(dir + "/missing.ngc", "G21 G90\nF100\no<nowhere> call\nG1 X1\nM2\n");
  try {
    config::import_gcode(missing, m, opt);
    FAIL() << "a missing subroutine file was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(dir), std::string::npos) << e.what();
  }

  // A rotary axis word: refused, naming its line.
  const std::string rot = write_file(dir + "/rot.ngc", "G21 G90\nF100\nG1 X1\nG1 X2 A15\nM2\n");
  try {
    config::import_gcode(rot, m, opt);
    FAIL() << "an A axis move was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(rot + ":4: the programme moves the rotary axis A"), std::string::npos)
        << e.what();
  }
  // No motion (LinuxCNC's sample factorial.ngc computes, prints and stops): refused, and a
  // scenario with it does not fall back to its straight path. Rapids only: run, with a warning.
  try {
    config::import_gcode(write_file(dir + "/nothing.ngc", "#1 = 5\n(print, #1)\nM2\n"), m, opt);
    FAIL() << "a programme without motion was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no motion"), std::string::npos) << e.what();
  }
  const config::GcodeProgram r = config::import_gcode(write_file(dir + "/rapids.ngc", "G0 X5\nM2\n"), m, opt);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("no feed motion"), std::string::npos) << r.warnings[0];
  EXPECT_THROW(load_scenario(std::string(DEXELMILL_SOURCE_DIR) + "/adapters/linuxcnc/hil.toml",
                             {"path.gcode=\"" + dir + "/nothing.ngc\""}),
               ConfigError);
}

// Imports at the same time share no file (rs274 writes its tool memory map in $HOME and its
// parameters beside it): 8 threads x 5 imports of a programme with a tool change, all the same.
TEST(Gcode, ImportsAtTheSameTimeShareNoFile) {
  if (!have_rs274()) GTEST_SKIP() << "rs274 (linuxcnc-uspace) not installed";
  const std::string dir = dexelmill::test::temp_dir("concurrent");
  std::filesystem::create_directories(dir);
  const std::string prog = write_file(dir + "/p.ngc",
                                      "G21 G90\nT1 M6\nS1000 M3\nG0 X0 Y0 Z1\nG1 Z-2 F100\nG1 X10\nM2\n");
  std::vector<std::thread> threads;
  std::atomic<int> good{0}, bad{0};
  std::mutex m;
  std::string first_error;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&] {
      for (int k = 0; k < 5; ++k) {
        try {
          const config::GcodeProgram g = config::import_gcode(prog, MachineMap{}, {});
          // Z1 -> Z-2 crosses the top (Z0): split there, so 4 segments.
          if (g.path.size() == 4 && std::abs(g.path.segment(3).to.x - 0.01) < 1e-12) ++good;
          else ++bad;
        } catch (const ConfigError& e) {
          ++bad;
          std::lock_guard lock(m);
          if (first_error.empty()) first_error = e.what();
        }
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(good.load(), 40) << first_error;
  EXPECT_EQ(bad.load(), 0) << first_error;
}
