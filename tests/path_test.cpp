// The tool path: straight feeds, arcs, rapids and dwells in time; TOML segments; G-code through
// LinuxCNC's rs274.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <unistd.h>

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
  off.to = {0.02, 0.001};  // 1.0005 times the radius from the centre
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
    parse_scenario("[[path.segment]]\nto = [0.02, 0.001]\narc_center = [0.01, 0.0]\nturn = \"cw\"\n[path]\nstart = [0.0, 0.0]\n", "b.toml");
    FAIL() << "an arc whose end is off its circle was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("path.segment[0]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not on its circle"), std::string::npos) << e.what();
  }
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
  ASSERT_EQ(g.path.size(), 3u);
  EXPECT_EQ(g.path.segment(0).line, 3);
  EXPECT_NEAR(g.path.segment(0).speed, 0.01, 1e-15);  // 600 mm/min
  EXPECT_NEAR(g.path.segment(0).depth_end, 0.005, 1e-15);
  EXPECT_EQ(g.path.segment(1).kind, PathSegment::Kind::arc);
  EXPECT_EQ(g.path.segment(1).turn, -1);
  EXPECT_EQ(g.path.segment(1).line, 4);
  EXPECT_EQ(g.path.segment(2).kind, PathSegment::Kind::rapid);
  EXPECT_EQ(g.path.segment(2).depth_end, 0.0);  // above the top: nothing cut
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
  EXPECT_THROW(config::parse_canonical("1 N7 SELECT_PLANE(CANON_PLANE_XZ)\n2 N7 SET_FEED_RATE(100)\n"
                                         "3 N8 ARC_FEED(1, 0, 0.5, 0, 1, 0, 0, 0, 0)\n", "xz.ngc", m),
               ConfigError);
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
