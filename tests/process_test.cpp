// The process loop (process.hpp): the one update() the HAL component, the FMU, Python, `run` and
// `replay` call. Its parts are checked elsewhere; here, that the loop is exactly its parts wired
// as before (compared with == against a simulator, monitor and controller assembled by hand), that
// the direction is decided once with one signed convention, and that its state is one value.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "dexelmill/analysis/stability.hpp"
#include "dexelmill/validation/dynamic_validation.hpp"
#include "dexelmill/process.hpp"
#include "dexelmill/config/scenario.hpp"

using namespace dexelmill;

namespace {

// Table 2 (N = 10, one 80 Hz mode) at 650 rpm and 30 mm: chatter, so that the monitor's flag
// rises and the controller moves the spindle.
Scenario chattering() {
  Scenario sc = analysis::table2_scenario();
  sc.rpm = 650.0;
  sc.depth = 0.03;
  sc.duration = 3.0;
  return sc;
}

ControlParams control_of(const Scenario& sc) {
  ControlParams c = sc.control;
  c.force_limit = 400.0;  // N: the adaptive feed acts as well
  return c;
}

// A small stability table: the controller's code path, independent of the lobe solver.
StabilityTable table() { return {{400.0, 600.0, 800.0, 1000.0}, {0.01, 0.05, 0.02, 0.04}, {}}; }

}  // namespace

// The loop = Simulator -> ChatterMonitor, EngagementMeter -> Controller, as c_api.cpp wired them by
// hand before.
TEST(Process, IsTheSimulatorMonitorAndControllerWiredByHand) {
  const Scenario sc = chattering();
  const ControlParams params = control_of(sc);
  Process process(sc.model, Process::Direction::fixed, &params, table());
  Simulator sim(sc.model);
  ChatterMonitor monitor;
  monitor.reset(sim.tool());
  EngagementMeter meter;
  Controller control(params, table(), sim.tool());
  ProcessOutput po;
  Output out;
  bool flagged = false, moved = false;
  for (std::size_t n = 0; n <= sc.cycles(); ++n) {
    const Input in = sc.input_at(static_cast<double>(n) * sc.model.cycle_time());
    const Result a = process.update({in.u_x, in.u_y, in.spindle_rpm, in.depth, 650.0}, po);
    const Result b = sim.update(in, out);
    monitor.observe(out, in.spindle_rpm);
    meter.observe(out, sim.mirror_y(), sim.tool(), in.depth);
    Controller::Out co;
    control.update({out.t, 650.0, in.spindle_rpm, in.depth, out.fx_mean, out.fy_mean, monitor.chatter(), meter.last(),
                    in.u_x, in.u_y, -1.0},
                   co);
    ASSERT_EQ(a, b) << n;
    ASSERT_EQ(po.sim.fx, out.fx) << n;
    ASSERT_EQ(po.sim.fy, out.fy) << n;
    ASSERT_EQ(po.sim.x, out.x) << n;
    ASSERT_EQ(po.chatter.on, monitor.chatter()) << n;
    ASSERT_EQ(po.chatter.growth_per_s, monitor.growth_per_s()) << n;
    ASSERT_EQ(po.control.feed_scale, co.feed_scale) << n;
    ASSERT_EQ(po.control.spindle_override, co.spindle_override) << n;
    ASSERT_EQ(po.control.critical_depth, co.critical_depth) << n;
    ASSERT_EQ(po.control.table_request.valid, co.table_request.valid) << n;
    flagged = flagged || po.chatter.on;
    moved = moved || po.control.spindle_override != 1.0;
  }
  // The comparison covered a flag and a move of the spindle (not only a quiet cut).
  EXPECT_TRUE(flagged);
  EXPECT_TRUE(moved);
}

// Direction from the machine: the first turn decides; the run is the one of a model built for that
// direction (bit for bit); a later reversal halts and cuts nothing more.
TEST(Process, TheFirstTurnDecidesTheDirectionAndAReversalHalts) {
 // One simulator, built counter-clockwise: at the clockwise first turn it becomes the clockwise one
 // (its material rebuilt in that frame), the paper's field and the general workpiece alike; the
 // spindle stands for the first 50 cycles (the tool follows the command, the structure with it).
 // Variant 2: an end mill (30 deg helix in 4 slices, 10 um runout): the slices' lags and the
 // teeth's offsets where the clockwise tool has them. Variant 3: modes in x and y (the y mode's
 // state mirrored), the tool fed in while the spindle stands moves the structure. Variant 4: the
 // solid block (workpiece.z, its height field rebuilt in the mirrored frame too).
 for (int variant : {0, 1, 2, 3, 4}) {
  const bool general = variant == 1 || variant == 4;
  Scenario sc = analysis::table2_scenario();
  sc.duration = 1.0;
  sc.start = {-0.012, 0.0};  // m: 2 mm in front of the face, where the spindle may stand
  if (variant == 3) {
    StructureParams& st = sc.model.structure;
    st.kind = StructureKind::modal;
    st.mode_count = 2;
    st.modes[0] = Mode{0, 80.0, 0.05, 1e7};
    st.modes[1] = Mode{1, 95.0, 0.04, 1.2e7};
  }
  if (variant == 2) {
    sc.model.tool.helix = 30.0 * kPi / 180.0;
    sc.model.tool.slices = 4;
    sc.model.tool.runout[0] = 10e-6;
  }
  if (general) {
    sc.model.workpiece.general = true;
    sc.model.workpiece.spacing = sc.model.tool.radius / kDefaultSpacingPerRadius;
  }
  if (variant == 4) {  // the block from z = -20 mm to its top at 0, the cut 10 mm deep
    WorkpieceParams& w = sc.model.workpiece;
    w.layered = true;
    w.z_bottom = -0.02;
    w.z_top = 0.0;
    w.layers = {-0.02, -0.01, 0.0};
  }
  Model cw = sc.model;
  cw.clockwise = true;
  Process process(sc.model, Process::Direction::from_machine);
  Simulator reference(cw);
  EXPECT_EQ(process.direction(), 0);
  ProcessOutput po;
  Output out;
  const std::size_t half = sc.cycles() / 2;
  for (std::size_t n = 0; n <= sc.cycles(); ++n) {
    Input in = sc.input_at(static_cast<double>(n) * sc.model.cycle_time());
    const bool reversed = n > half;
    if (n < 50) in.spindle_rpm = 0.0;
    const Result r = process.update({in.u_x, in.u_y, reversed ? in.spindle_rpm : -in.spindle_rpm, in.depth}, po);
    if (!reversed) {
      ASSERT_EQ(r, reference.update(in, out)) << n << " variant " << variant;
      ASSERT_EQ(po.sim.fx, out.fx) << n << " variant " << variant;
      ASSERT_EQ(po.sim.fy, out.fy) << n;
      ASSERT_EQ(po.sim.y, out.y) << n;
    } else {
      EXPECT_EQ(r, Result::halted) << n;
      EXPECT_TRUE(po.sim.flags & flag::spindle_reversed) << n;
      EXPECT_EQ(po.sim.cutting_dexels, 0u) << n;
    }
  }
  EXPECT_EQ(process.direction(), -1);
  EXPECT_EQ(process.simulator().area(), reference.area());  // the same material: nothing after the reversal
  EXPECT_EQ(process.simulator().volume(), reference.volume());
  if (variant == 4) {
    EXPECT_LT(reference.volume(), Simulator(cw).volume() - 1e-6);  // it cut before it (more than 1 cm^3)
  } else {
    EXPECT_LT(reference.area(), Simulator(cw).area());  // and it cut before it
  }
  process.reset();
  EXPECT_EQ(process.direction(), 0);
 }
}

// One signed convention: a process fixed to a clockwise scenario takes negative speeds; a positive
// one is the spindle turning the wrong way (halted, nothing cut), never a mirrored cut.
TEST(Process, AFixedDirectionRefusesTheOtherSign) {
  Scenario sc = analysis::table2_scenario();
  sc.model.clockwise = true;
  sc.duration = 0.5;
  Process wrong(sc.model, Process::Direction::fixed), right(sc.model, Process::Direction::fixed);
  ProcessOutput a, b;
  std::uint32_t flags = 0;
  double peak = 0.0;
  for (std::size_t n = 0; n <= sc.cycles(); ++n) {
    const Input in = sc.input_at(static_cast<double>(n) * sc.model.cycle_time());
    wrong.update({in.u_x, in.u_y, in.spindle_rpm, in.depth}, a);
    right.update({in.u_x, in.u_y, -in.spindle_rpm, in.depth}, b);
    flags |= a.sim.flags;
    EXPECT_EQ(a.sim.cutting_dexels, 0u);
    peak = std::max(peak, std::hypot(b.sim.fx, b.sim.fy));
  }
  EXPECT_TRUE(flags & flag::spindle_reversed);
  EXPECT_GT(peak, 100.0);  // N: the right sign cuts (Table 2's slot, hundreds of newtons)
}

// The loop's state is one value: saved mid-run (chatter flagged, spindle overridden), run on,
// restored into the same and into a fresh process: the same continuation (==). A state of another
// model (k_t and radius changed, same layout) is refused.
TEST(Process, ItsStateIsOneValueAndAnotherModelsIsRefused) {
  const Scenario sc = chattering();
  const ControlParams params = control_of(sc);
  const auto drive = [&](Process& p, std::size_t from, std::size_t to) {
    std::vector<double> trace;
    ProcessOutput po;
    for (std::size_t n = from; n < to; ++n) {
      const Input in = sc.input_at(static_cast<double>(n) * sc.model.cycle_time());
      p.update({in.u_x, in.u_y, -in.spindle_rpm, in.depth, 650.0}, po);
      trace.push_back(po.sim.fx);
      trace.push_back(po.chatter.on ? 1.0 : 0.0);
      trace.push_back(po.control.feed_scale);
      trace.push_back(po.control.spindle_override);
    }
    return trace;
  };
  Process p(sc.model, Process::Direction::from_machine, &params, table());
  const std::size_t mid = sc.cycles() * 2 / 3, end = sc.cycles();
  drive(p, 0, mid);
  std::vector<std::uint8_t> buffer(p.state_capacity());
  const std::size_t bytes = p.save_state(buffer.data(), buffer.size());
  ASSERT_GT(bytes, 0u);
  const std::vector<double> first = drive(p, mid, end);
  ASSERT_EQ(p.load_state(buffer.data(), bytes), Result::ok);
  EXPECT_EQ(drive(p, mid, end), first);
  Process fresh(sc.model, Process::Direction::from_machine, &params, table());
  ASSERT_EQ(fresh.load_state(buffer.data(), bytes), Result::ok);
  EXPECT_EQ(fresh.direction(), -1);
  EXPECT_EQ(drive(fresh, mid, end), first);
  EXPECT_EQ(p.save_state(buffer.data(), 16), 0u);  // too small: nothing written
  Model other = sc.model;
  other.cutting.kt *= 2.0;
  other.tool.radius *= 1.2;
  Process foreign(other, Process::Direction::from_machine, &params, table());
  EXPECT_EQ(foreign.load_state(buffer.data(), bytes), Result::invalid_input);
  EXPECT_EQ(p.load_state(buffer.data(), bytes - 1), Result::invalid_input);  // truncated
}

// The engagement meter (engagement.hpp) against the geometry: at the end of a straight cut the
// arc of tooth angles it measured equals engagement_of()'s, the straight path's band of material,
// within the controller's tolerance (0.05 rad), for up- and down-milling at 5 % immersion, a full
// slot, a clockwise spindle (the simulator's mirrored frame), a cut fed along y on the general
// workpiece and a helical tool (whose tip leads its slices: the lag is taken off the exit).
TEST(Engagement, TheMeterReadsTheStraightCutsArc) {
  const std::string root = DEXELMILL_SOURCE_DIR;
  struct Case {
    const char* file;
    std::vector<std::string> sets;
  };
  const Case cases[] = {
      {"/examples/low_immersion.toml", {}},
      // Faster than the file's 1 mm/s, so that the disc is fully in the band (from t = 0.23 s).
      {"/examples/low_immersion_down.toml", {"path.feed=0.01", "simulation.duration=0.5"}},
      {"/examples/low_immersion_down.toml", {"path.feed=0.01", "simulation.duration=0.5", "spindle.direction=\"cw\""}},
      {"/examples/table2.toml", {"cutting.depth=0.005", "simulation.duration=1.2"}},
      {"/examples/table2.toml",
       {"cutting.depth=0.005", "simulation.duration=1.2", "workpiece.model=\"general\"", "path.direction_deg=90",
        "path.start=[0.1, -0.06]"}},
      {"/examples/table2.toml", {"cutting.depth=0.005", "simulation.duration=1.2", "tool.helix_deg=30"}},
  };
  for (const Case& c : cases) {
    const Scenario sc = load_scenario(root + c.file, c.sets);
    const Engagement want = analysis::engagement_of(sc.straight_cut());
    Process p(sc.model, Process::Direction::fixed);
    ProcessOutput po;
    const double sign = sc.model.clockwise ? -1.0 : 1.0;
    for (std::size_t n = 0; n <= sc.cycles(); ++n) {
      const Input in = sc.input_at(static_cast<double>(n) * sc.model.cycle_time());
      p.update({in.u_x, in.u_y, sign * in.spindle_rpm, in.depth}, po);
    }
    const MeasuredEngagement& got = p.engagement();
    const std::string what = std::string(c.file) + (c.sets.empty() ? "" : " " + c.sets.back());
    ASSERT_TRUE(got.valid) << what;
    EXPECT_NEAR(got.e.entry, want.entry, kEngagementTolerance) << what;
    EXPECT_NEAR(got.e.exit, want.exit, kEngagementTolerance) << what;
    EXPECT_NEAR(std::remainder(got.e.feed_angle - want.feed_angle, 2.0 * std::numbers::pi), 0.0, 1e-9) << what;
    EXPECT_TRUE(same_engagement(got.e, want)) << what;
    std::printf("%s: measured %.2f .. %.2f deg, the geometry's %.2f .. %.2f deg\n", what.c_str(),
                got.e.entry * 180 / std::numbers::pi, got.e.exit * 180 / std::numbers::pi,
                want.entry * 180 / std::numbers::pi, want.exit * 180 / std::numbers::pi);
  }
}

// A helical entry into the solid block (examples/solid/helix_pocket.ngc: a 2 mm helix with a D6
// tool, material all round its lowest slices) cuts behind the tool's centre line, where no
// straight cut's lobes hold: the meter says so (back_half, not valid) for the revolutions in which
// a tooth had a chip more than kBackHalfTolerance past +-90 deg - counted here from the outputs'
// tooth chips and angles, independently of the meter - and still reads the pocket's straight
// passes on the front half (valid measurements within +-(90 deg + the tolerance)).
TEST(Engagement, CuttingBehindTheCentreLineIsNoStraightCutsEngagement) {
  const std::string root = DEXELMILL_SOURCE_DIR;
  const Scenario sc = load_scenario(root + "/examples/solid/block.toml",
                                    {"path.gcode=\"" + root + "/examples/solid/helix_pocket.ngc\""});
  Process p(sc.model, Process::Direction::fixed);
  const double sign = sc.model.clockwise ? -1.0 : 1.0;  // M3: clockwise
  ProcessOutput po;
  const double side = 0.5 * std::numbers::pi + kBackHalfTolerance;
  const Tool tool = Tool::compile(sc.model.tool);
  const double tan_helix = std::tan(sc.model.tool.helix);
  // behind[n]: cycles up to n with a chip behind the line (a running count).
  std::vector<std::size_t> behind(sc.cycles() + 1, 0);
  std::size_t back_flags = 0, valid = 0, valid_after_behind = 0;
  double prev_x = 0.0, prev_y = 0.0;
  for (std::size_t n = 0; n <= sc.cycles(); ++n) {
    const Input in = sc.input_at(static_cast<double>(n) * sc.model.cycle_time());
    ASSERT_EQ(p.update({in.u_x, in.u_y, sign * in.spindle_rpm, in.depth}, po), Result::ok) << n;
    const double dx = in.u_x - prev_x, dy = in.u_y - prev_y;
    prev_x = in.u_x;
    prev_y = in.u_y;
    bool now = false;
    if (n > 0 && (dx != 0.0 || dy != 0.0)) {
      const double feed = std::atan2(sign * dy, dx);  // the simulator's frame (mirrored for cw)
      for (int j = 0; j < tool.teeth; ++j) {
        if (!(po.sim.chip[static_cast<std::size_t>(j)] > 0.0)) continue;
        const double phi = std::remainder(po.sim.spindle_angle + tool.angle[static_cast<std::size_t>(j)] - feed,
                                          2.0 * std::numbers::pi);
        // The exit side allows the helix's lag (the tip leads its slices), as the meter does.
        if (phi < -side || phi > side + in.depth * tan_helix / tool.radius) now = true;
      }
    }
    behind[n] = (n > 0 ? behind[n - 1] : 0) + (now ? 1 : 0);
    const MeasuredEngagement& m = p.engagement();
    if (m.back_half) ++back_flags;
    if (!m.valid) continue;
    ++valid;
    EXPECT_GE(m.e.entry, -side);
    EXPECT_LE(m.e.exit, side);
    // The reading at n was published at a revolution's end b in (n - rev, n] from the 4
    // revolutions before b: they hold the cycles (n - 3 rev, n - rev], none of which cut behind.
    const auto rev = static_cast<std::size_t>(std::ceil(60.0 / in.spindle_rpm / sc.model.cycle_time()));
    if (n < 3 * rev) continue;
    EXPECT_EQ(behind[n - rev], behind[n - 3 * rev]) << "cycle " << n;
    if (behind[n] > 0) ++valid_after_behind;
  }
  std::printf("cycles with a chip behind the centre line %zu, back_half readings %zu, valid ones %zu\n",
              behind.back(), back_flags, valid);
  // Measured: 82 cycles cut behind the line (the helices' lowest slices, where the ramp leaves
  // material round the tool), 120 readings say back_half, 71160 of 102868 are valid.
  EXPECT_GT(behind.back(), 0u);
  EXPECT_GT(back_flags, 0u);
  EXPECT_GT(valid_after_behind, 10000u);  // and the offset passes after them are read
}
