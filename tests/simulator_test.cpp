// The simulator against analytic results: Eq. (14), the constant N = 4 slot force, the
// material-removal relation for mean forces, the dexel count, and robustness to degenerate and bad
// input.
#include <gtest/gtest.h>

#include <cmath>

#include "dexelmill/validation/exact.hpp"
#include "dexelmill/analysis/run.hpp"
#include "dexelmill/config/scenario.hpp"
#include "dexelmill/simulator.hpp"

using namespace dexelmill;
using analysis::RunResult;

namespace {

Scenario slot(int teeth, double rpm, double feed, double dt, Scheme scheme) {
  Scenario sc = table1_scenario();
  sc.model.tool.teeth = teeth;
  sc.model.dt = dt;
  sc.model.scheme = scheme;
  sc.rpm = rpm;
  sc.feed = feed;
  const double rev = 60.0 / rpm;
  sc.duration = (sc.model.tool.radius + feed * rev) / feed + 4.5 * rev;
  return sc;
}

double wrap_pi(double a) { return a - 2.0 * kPi * std::floor((a + kPi) / (2.0 * kPi)); }
}  // namespace

TEST(Simulator, Eq14PeakForceWithinOnePercent) {
  // Table 1 at dt = 1 ms: 30 steps per revolution, so samples fall on phi = 0.
  for (Scheme scheme : {Scheme::arc, Scheme::paper}) {
    const Scenario sc = slot(1, 2000, 0.01, 1e-3, scheme);
    const RunResult r = analysis::run(sc);
    ASSERT_TRUE(r.summary.window.found);
    int checked = 0;
    for (std::size_t i = r.summary.window.begin; i < r.summary.window.end; ++i) {
      if (std::abs(wrap_pi(r.samples[i].spindle_angle)) > 1e-6) continue;
      // The acceptance: 1 %. The paper scheme's chip is the mean over the chord from
      // -12 deg to 0 deg, about cos(6 deg) = 0.9945 of the peak.
      EXPECT_NEAR(r.samples[i].fx, -180.0, 1.8) << to_string(scheme);
      EXPECT_NEAR(r.samples[i].fy, -300.0, 3.0) << to_string(scheme);
      ++checked;
    }
    EXPECT_GE(checked, 4);
  }
}

namespace {
// Every sample of the steady window of a one-tooth slot within 0.5 % of the peak |F| of Eq. (12)
// (about 350 N for Table 1): h = f cos(phi) in the front half.
void expect_exact_one_tooth_force(const Scenario& sc) {
  const RunResult r = analysis::run(sc);
  ASSERT_TRUE(r.summary.window.found);
  const double f = sc.feed * 60.0 / sc.rpm;
  for (std::size_t i = r.summary.window.begin; i < r.summary.window.end; ++i) {
    const double phi = wrap_pi(r.samples[i].spindle_angle);
    const double h = std::cos(phi) > 0 ? f * std::cos(phi) : 0.0;
    const double fx = (-0.6e8 * std::cos(phi) + 1e8 * std::sin(phi)) * 0.01 * h;
    const double fy = (-0.6e8 * std::sin(phi) - 1e8 * std::cos(phi)) * 0.01 * h;
    ASSERT_NEAR(r.samples[i].fx, fx, 0.005 * 350.0) << sc.rpm << " rpm, phi " << phi;
    ASSERT_NEAR(r.samples[i].fy, fy, 0.005 * 350.0) << sc.rpm << " rpm, phi " << phi;
  }
}
}  // namespace

TEST(Simulator, ArcSchemeFollowsTheExactOneToothForce) {
  // The arc scheme reconstructs the trochoid to second order (measured error ~1e-4 %).
  expect_exact_one_tooth_force(slot(1, 2000, 0.01, 1e-3, Scheme::arc));
}

TEST(Simulator, ExactOneToothForceHoldsAtManyStepsPerRevolution) {
  // The edge directions come from the previous step's cos/sin turned by the step's angle, taken
  // afresh once a revolution; an error in that (or in the sweeps at small steps) would show here,
  // at 300 and 1500 steps per revolution (feed per tooth 0.3 mm in both cases).
  expect_exact_one_tooth_force(slot(1, 1000, 0.005, 2e-4, Scheme::arc));
  expect_exact_one_tooth_force(slot(1, 200, 0.001, 2e-4, Scheme::arc));
}

TEST(Simulator, FourTeethFullSlotForceIsConstant) {
  // Analytic: Fx = -k_r a f_z = -45 N, Fy = -k_t a f_z = -75 N. 2000 rpm at 1 ms is 7.5 steps per
  // tooth period, the case docs/paper-notes.md item 5 says swings by +-30 % with chords. Tolerance 0.5 % as
  // above.
  const RunResult r = analysis::run(slot(4, 2000, 0.01, 1e-3, Scheme::arc));
  ASSERT_TRUE(r.summary.window.found);
  for (std::size_t i = r.summary.window.begin; i < r.summary.window.end; ++i) {
    ASSERT_NEAR(r.samples[i].fx, -45.0, 0.225) << i;
    ASSERT_NEAR(r.samples[i].fy, -75.0, 0.375) << i;
  }
}

TEST(Simulator, PaperSchemeReproducesTheChordErrorOfFig11) {
  // The paper-faithful scheme must show the flaw the paper shows (Fig. 11 middle): more than 20 %
  // swing of Fx around -45 N.
  const RunResult r = analysis::run(slot(4, 2000, 0.01, 1e-3, Scheme::paper));
  double worst = 0.0;
  for (std::size_t i = r.summary.window.begin; i < r.summary.window.end; ++i) {
    worst = std::max(worst, std::abs(r.samples[i].fx + 45.0) / 45.0);
  }
  EXPECT_GT(worst, 0.2);
}

TEST(Simulator, MeanForcesEqualTheMaterialRemovalRelation) {
  // Full slot, any N: mean Fx = -a v tau k_r / 4, mean Fy = -a v tau k_t / 4, mean torque =
  // r a v tau k_t / pi. The mean is over whole revolutions of equally spaced samples; 0.5 % covers
  // the sampling of cos^2 with >= 15 samples per revolution.
  for (int teeth : {1, 2, 3, 4, 6}) {
    for (double rpm : {500.0, 2000.0}) {
      const Scenario sc = slot(teeth, rpm, 0.01, 2e-4, Scheme::arc);
      const RunResult r = analysis::run(sc);
      ASSERT_TRUE(r.summary.window.found);
      const double f = sc.feed * 60.0 / rpm;
      const double fx = -0.01 * f * 0.6e8 / 4.0, fy = -0.01 * f * 1e8 / 4.0;
      const double torque = 0.01 * 0.01 * f * 1e8 / kPi;
      EXPECT_NEAR(r.summary.fx.mean, fx, 0.005 * std::abs(fx)) << teeth << " teeth, " << rpm;
      EXPECT_NEAR(r.summary.fy.mean, fy, 0.005 * std::abs(fy)) << teeth << " teeth, " << rpm;
      EXPECT_NEAR(r.summary.torque.mean, torque, 0.005 * torque) << teeth << " teeth, " << rpm;
    }
  }
}

TEST(Simulator, DexelCountStaysBoundedOverLongRuns) {
  // Table 3's hardest set-up for the count (100 rpm, 0.2 ms): the paper reports 1826 dexels after
  // 10 s. The count must saturate: from 10 s to 30 s it may grow by at most 2 %, and it stays
  // below 200 + 2 pi / dphi (one insertion per step over a whole revolution), 9200.
  Scenario sc = slot(2, 100, 0.02, 2e-4, Scheme::arc);
  sc.model.workpiece.x_end = 2.0;
  sc.duration = 30.0;
  const RunResult r = analysis::run(sc);
  const auto at = [&](double t) {
    return r.samples[static_cast<std::size_t>(std::llround(t / sc.model.cycle_time()))].dexels;
  };
  EXPECT_LE(at(30.0), at(10.0) * 1.02);
  EXPECT_LT(at(30.0), 9200u);
  EXPECT_GT(at(10.0), 1000u);  // adaptive insertion did happen (paper: 1826)
  EXPECT_EQ(r.summary.flags & flag::capacity_reached, 0u);
}

TEST(Simulator, AStoppedSpindleInMaterialCutsNothingAndIsFlagged) {
  // Issue 13, item 2: rpm = 0 with a depth of cut used to grow the chip with the distance fed.
  Simulator sim(table1_scenario().model);
  Output out;
  sim.update({-0.011, 0.0, 0.0, 0.01}, out);
  // In front of the face the standing tool touches nothing: no flag.
  for (int n = 1; n <= 100; ++n) {
    ASSERT_EQ(sim.update({-0.011 + n * 1e-6, 0.0, 0.0, 0.01}, out), Result::ok) << n;
  }
  // Pushed 1 mm into the material without turning: flagged, halted, no force, nothing removed.
  Result r = Result::ok;
  for (int n = 101; n <= 1100; ++n) r = sim.update({-0.011 + n * 1e-6, 0.0, 0.0, 0.01}, out);
  EXPECT_EQ(r, Result::halted);
  EXPECT_TRUE(out.flags & flag::spindle_stopped_in_material);
  EXPECT_EQ(out.fx, 0.0);
  EXPECT_EQ(out.fy, 0.0);
  const std::size_t k = sim.field().nearest(0.0);
  EXPECT_EQ(sim.field().x_start(k), 0.0);  // the face is untouched
  // The halt holds, even when the spindle turns again, until reset().
  EXPECT_EQ(sim.update({-0.01 + 0.0011, 0.0, 2000.0, 0.01}, out), Result::halted);
  EXPECT_EQ(out.fx, 0.0);
  sim.reset();
  EXPECT_EQ(sim.update({-0.01, 0.0, 2000.0, 0.01}, out), Result::ok);
  EXPECT_EQ(out.flags & flag::halting, 0u);
}

TEST(Simulator, ZeroFeedWithAStoppedSpindleOutsideTheMaterialIsHarmless) {
  Simulator sim(table1_scenario().model);
  Output out;
  for (int n = 0; n < 10; ++n) ASSERT_EQ(sim.update({-0.02, 0.0, 0.0, 0.01}, out), Result::ok);
  EXPECT_EQ(out.flags, 0u);
  EXPECT_EQ(out.fx, 0.0);
}

// Issue 13, item 1: paths the one-interval field cannot follow halt the cutting with a flag.
TEST(Simulator, PathsTheModelCannotFollowAreHalted) {
  struct Case {
    const char* what;
    Vec2 start, step;  // commanded position at t = 0 and its change per 1 ms cycle
  };
  const Case cases[] = {
      {"start inside the workpiece", {0.005, 0.0}, {1e-5, 0.0}},
      {"start past the face within the slot width", {-0.005, 0.02}, {1e-5, 0.0}},
      {"feed along +y into the block", {0.1, -0.07}, {0.0, 1e-5}},
      {"feed at 45 deg into the face", {-0.02, 0.0}, {0.7e-5, 0.7e-5}},
  };
  for (const Case& c : cases) {
    Simulator sim(table1_scenario().model);
    Output out;
    Result r = sim.update({c.start.x, c.start.y, 2000.0, 0.01}, out);
    for (int n = 1; n <= 3000 && r != Result::halted; ++n) {
      r = sim.update({c.start.x + n * c.step.x, c.start.y + n * c.step.y, 2000.0, 0.01}, out);
    }
    EXPECT_EQ(r, Result::halted) << c.what;
    EXPECT_TRUE(out.flags & flag::path_not_representable) << c.what;
    EXPECT_EQ(out.fx, 0.0) << c.what;
  }
  // A tool past the far end (in air, moving away) is not halted, and cuts nothing.
  Simulator sim(table1_scenario().model);
  Output out;
  double fmax = 0.0;
  for (int n = 0; n < 1000; ++n) {
    EXPECT_EQ(sim.update({0.5 + n * 1e-5, 0.0, 2000.0, 0.01}, out), Result::ok);
    fmax = std::max(fmax, std::abs(out.fx) + std::abs(out.fy));
  }
  EXPECT_EQ(fmax, 0.0);
}

TEST(Simulator, InvalidInputIsRefusedAndTheLastOutputHeld) {
  Simulator sim(table1_scenario().model);
  Output out, held;
  sim.update({-0.01, 0.0, 2000, 0.01}, out);
  for (int n = 1; n < 600; ++n) sim.update({-0.01 + n * 1e-5, 0.0, 2000, 0.01}, out);
  const double nan = std::nan("");
  for (Input bad : {Input{nan, 0.0, 2000, 0.01}, Input{0.0, INFINITY, 2000, 0.01},
                    Input{0.0, 0.0, -5.0, 0.01}, Input{0.0, 0.0, 2000, -0.001},
                    Input{0.0, 0.0, nan, 0.01}}) {
    EXPECT_EQ(sim.update(bad, held), Result::invalid_input);
    EXPECT_TRUE(held.flags & flag::invalid_input);
    // The held output is rebuilt from the state: every field as the last valid cycle left it.
    EXPECT_EQ(held.t, out.t);
    EXPECT_EQ(held.u_x, out.u_x);
    EXPECT_EQ(held.x, out.x);
    EXPECT_EQ(held.vx, out.vx);
    EXPECT_EQ(held.fx, out.fx);
    EXPECT_EQ(held.fy, out.fy);
    EXPECT_EQ(held.torque, out.torque);
    EXPECT_EQ(held.fx_mean, out.fx_mean);
    EXPECT_EQ(held.torque_mean, out.torque_mean);
    EXPECT_EQ(held.spindle_angle, out.spindle_angle);
    EXPECT_EQ(held.chip, out.chip);
    EXPECT_EQ(held.chip_max, out.chip_max);
    EXPECT_EQ(held.dexels, out.dexels);
    EXPECT_EQ(held.cutting_dexels, out.cutting_dexels);
    EXPECT_EQ(held.steps, out.steps);
    EXPECT_EQ(held.steps_in_cycle, out.steps_in_cycle);
    EXPECT_EQ(held.flags, out.flags | flag::invalid_input);
  }
  EXPECT_EQ(sim.update({-0.01 + 600 * 1e-5, 0.0, 2000, 0.01}, out), Result::ok);
  EXPECT_NEAR(out.t, 0.6, 1e-12);
}

TEST(Simulator, CapacityOverflowIsReportedAndTheRunGoesOn) {
  Scenario sc = slot(1, 200, 0.001, 1e-3, Scheme::arc);  // low speed: many insertions wanted
  sc.model.workpiece.capacity = 210;
  const RunResult r = analysis::run(sc);
  EXPECT_TRUE(r.summary.flags & flag::capacity_reached);
  EXPECT_EQ(r.summary.dexels_final, 210u);
  EXPECT_EQ(r.samples.size(), sc.cycles() + 1);
  for (const auto& s : r.samples) ASSERT_TRUE(std::isfinite(s.fx) && std::isfinite(s.fy));
}

TEST(Simulator, LeavingAndReenteringTheSlotCutsOnlyNewMaterial) {
  Simulator sim(table1_scenario().model);
  Output out;
  double x = -0.01;
  const double step = 1e-5;  // 0.01 m/s at 1 ms
  sim.update({x, 0.0, 2000, 0.01}, out);
  while (x < 0.005) sim.update({x += step, 0.0, 2000, 0.01}, out);
  const double x_max = x;
  while (x > -0.02) sim.update({x -= 10 * step, 0.0, 2000, 0.01}, out);  // leave backwards
  EXPECT_EQ(out.fx, 0.0);
  // Re-enter along the same slot: no force until the centre is within a feed of where it was.
  while (x < x_max - 1e-4) {
    sim.update({x += 10 * step, 0.0, 2000, 0.01}, out);
    ASSERT_EQ(out.chip_max, 0.0) << "x = " << x;
  }
  double peak = 0.0;
  for (int n = 0; n < 200; ++n) {
    sim.update({x += step, 0.0, 2000, 0.01}, out);
    peak = std::max(peak, out.chip_max);
  }
  EXPECT_NEAR(peak, 3e-4, 3e-6);  // the steady chip again, v tau_rev
}

TEST(Simulator, SpindleSpeedChangeChangesTheChip) {
  // The angle is integrated, so a speed change mid-run is continuous; the steady chip follows the
  // new feed per revolution v * 60 / rpm (1 %: the peak is sampled within 6 deg of phi = 0).
  Simulator sim(table1_scenario().model);
  Output out;
  double x = -0.01;
  sim.update({x, 0.0, 2000, 0.01}, out);
  for (int n = 0; n < 1500; ++n) sim.update({x += 1e-5, 0.0, 2000, 0.01}, out);
  for (int n = 0; n < 300; ++n) sim.update({x += 1e-5, 0.0, 1000, 0.01}, out);
  double peak = 0.0;
  for (int n = 0; n < 300; ++n) {
    sim.update({x += 1e-5, 0.0, 1000, 0.01}, out);
    peak = std::max(peak, out.chip_max);
  }
  EXPECT_NEAR(peak, 6e-4, 6e-6);
}

TEST(Simulator, SubstepsEqualFinerCycles) {
  // 5 substeps of 0.2 ms per 1 ms cycle against 0.2 ms cycles: the same process, up to the
  // rounding of the interpolated command (1e-9 relative).
  Scenario fine = slot(2, 2000, 0.01, 2e-4, Scheme::arc);
  Scenario coarse = fine;
  coarse.model.substeps = 5;
  const RunResult a = analysis::run(fine), b = analysis::run(coarse);
  ASSERT_EQ(a.samples.size(), 5 * (b.samples.size() - 1) + 1);
  for (std::size_t i = 0; i < b.samples.size(); ++i) {
    ASSERT_NEAR(b.samples[i].fx, a.samples[5 * i].fx, 1e-9 * 200.0) << i;
    ASSERT_NEAR(b.samples[i].fy, a.samples[5 * i].fy, 1e-9 * 300.0) << i;
  }
}

TEST(Simulator, ResetRestoresTheInitialState) {
  Simulator sim(table1_scenario().model);
  Output first, again;
  const auto drive = [&](Output& o) {
    sim.update({-0.01, 0.0, 2000, 0.01}, o);
    for (int n = 1; n <= 1200; ++n) sim.update({-0.01 + n * 1e-5, 0.0, 2000, 0.01}, o);
  };
  drive(first);
  sim.reset();
  EXPECT_EQ(sim.field().size(), 200u);
  drive(again);
  EXPECT_EQ(first.fx, again.fx);
  EXPECT_EQ(first.dexels, again.dexels);
}

TEST(Simulator, NoDepthNoRemoval) {
  // A tool above the workpiece (depth 0, as the HAL component passes for Z above the top) moves
  // through the material's footprint without removing any.
  Simulator sim(table1_scenario().model);
  Output out;
  sim.update({-0.01, 0.0, 2000, 0.0}, out);
  for (int n = 1; n < 2000; ++n) sim.update({-0.01 + n * 1e-5, 0.0, 2000, 0.0}, out);
  EXPECT_EQ(out.dexels, 200u);
  for (std::size_t i = 0; i < sim.field().size(); ++i) ASSERT_EQ(sim.field().x_start(i), 0.0);
  EXPECT_EQ(out.fx, 0.0);
}

// The pitch in front sets a tooth's chip: with teeth at 0 and 120 deg, tooth 0 cuts what tooth 1
// (120 deg ahead in the turn) left a third of a revolution earlier, tooth 1 what tooth 0 left two
// thirds earlier. The exact reference of the validations must agree (it had them swapped).
TEST(Simulator, VariablePitchChipsFollowThePitchInFront) {
  Scenario sc = table1_scenario();
  sc.model.tool.teeth = 2;
  sc.model.tool.pitch[1] = 120.0 * kPi / 180.0;
  sc.model.dt = 1e-4;
  Simulator sim(sc.model);
  const analysis::ExactSlot exact{Tool::compile(sc.model.tool), sc.model.cutting, sc.depth, sc.feed, sc.rpm};
  Output out;
  double peak[2] = {0.0, 0.0}, ref[2] = {0.0, 0.0};
  for (int i = 0; i <= 15000; ++i) {
    sim.update(sc.input_at(i * 1e-4), out);
    if (i < 10000) continue;  // full immersion after 1 s
    for (int j = 0; j < 2; ++j) {
      peak[j] = std::max(peak[j], out.chip[j]);
      ref[j] = std::max(ref[j], exact.chip(j, out.spindle_angle));
    }
  }
  const double f_rev = sc.feed * 60.0 / sc.rpm;
  // 0.5 %: the peak is sampled within 1.2 deg of phi = 0 (cos > 0.9998).
  EXPECT_NEAR(peak[0], f_rev / 3.0, 0.005 * f_rev);
  EXPECT_NEAR(peak[1], 2.0 * f_rev / 3.0, 0.005 * f_rev);
  EXPECT_NEAR(ref[0], peak[0], 0.005 * f_rev);
  EXPECT_NEAR(ref[1], peak[1], 0.005 * f_rev);
}

// Partial radial immersion, up- and down-milling, both spindle directions: the force history
// against the closed form written here independently of the simulator's frames. Tooth j turns
// at psi_j(t) = a_j + s Omega t (s = +1 counter-clockwise, -1 clockwise), cuts h = f_z cos(psi)
// while its edge is in the strip of material (y_c + R sin(psi) inside the workpiece's y extent,
// in front of the centre), and pushes the tool by -F_r (cos, sin)(psi) - F_t s (-sin, cos)(psi).
TEST(Simulator, PartialImmersionBothDirectionsMatchTheClosedForm) {
  const double R = 0.01, v = 0.002, rpm = 2000.0, dt = 1e-4;
  const double omega = rpm * 2.0 * kPi / 60.0;
  for (bool clockwise : {false, true}) {
    for (int side : {1, -1}) {  // the strip of material above or below the path: up or down milling
      for (double immersion : {0.10, 0.25, 0.50, 0.75}) {
        for (int teeth : {1, 3}) {
          Scenario sc = table1_scenario();
          sc.model.tool.teeth = teeth;
          sc.model.dt = dt;
          sc.model.clockwise = clockwise;
          sc.model.workpiece.initial_dexels = 400;
          sc.feed = v;
          sc.rpm = rpm;
          const double edge = side * (R - 2.0 * R * immersion);  // the strip's inner edge
          sc.model.workpiece.y_begin = side > 0 ? edge : -0.05;
          sc.model.workpiece.y_end = side > 0 ? 0.05 : edge;
          Simulator sim(sc.model);
          const double s = clockwise ? -1.0 : 1.0;
          const double f_z = v * 60.0 / (rpm * teeth);
          double e_max = 0.0, f_max = 0.0;
          Output out;
          // From -10 mm at 2 mm/s the front half of the disc is all in material from t = 5 s on.
          const int n_end = static_cast<int>(6.0 / dt);
          for (int i = 0; i <= n_end; ++i) {
            sim.update(sc.input_at(i * dt), out);
            if (i * dt < 5.2) continue;
            const double t = out.t;
            Vec2 f{};
            bool near_edge = false;
            for (int j = 0; j < teeth; ++j) {
              const double psi = s * 2.0 * kPi * j / teeth + s * omega * t;
              const double c = std::cos(psi), sn = std::sin(psi);
              const double y_edge = out.u_y + R * sn;
              near_edge = near_edge || std::abs(y_edge - edge) < R * omega * dt;  // within a step of the entry
              const bool engaged = c > 0.0 && y_edge >= sc.model.workpiece.y_begin && y_edge <= sc.model.workpiece.y_end;
              if (!engaged) continue;
              const double h = f_z * c;
              const double fr = sc.model.cutting.kr * sc.depth * h, ft = sc.model.cutting.kt * sc.depth * h;
              f.x += -fr * c - ft * s * -sn;
              f.y += -fr * sn - ft * s * c;
            }
            if (near_edge) continue;  // the chip jumps there: a sample a step off is off by the jump
            f_max = std::max(f_max, std::hypot(f.x, f.y));
            e_max = std::max(e_max, std::hypot(out.fx - f.x, out.fy - f.y));
          }
          ASSERT_GT(f_max, 0.0);
          // 2 % of the peak force (the bound); what remains is the trochoid's shift of
          // the entry (f_z / R = 0.6 % at N = 1) and the boundary between dexels.
          EXPECT_LT(e_max / f_max, 0.02) << (clockwise ? "cw" : "ccw") << " side " << side << " immersion "
                                         << immersion << " teeth " << teeth;
        }
      }
    }
  }
}

// Material removal, two ways. (1) The field's area after a straight full slot equals the region
// the tool swept, 2 R x_c + pi R^2 / 2 for a centre that entered from x = -R and stands at x_c
// (0.5 %: the last teeth's trochoids lie up to a feed per tooth behind the disc's front; the area
// integrates the boundary reconstructed between dexels, so the slot walls sit where the arcs end,
// not half-way to the next dexel, which alone was 1.2 % off). (2) Power balance: the mean torque equals
// k_t a (removed area per second) / omega, with the removal rate taken from the field itself
// (0.5 %).
TEST(Simulator, RemovedAreaAndTorqueBalance) {
  Scenario sc = table1_scenario();
  sc.model.tool.teeth = 4;
  sc.model.dt = 2e-4;
  Simulator sim(sc.model);
  const double R = sc.model.tool.radius;
  const double a0 = sim.field().area();
  Output out;
  double area_t1 = 0.0, torque_sum = 0.0;
  int n = 0;
  const double t1 = 2.0, t2 = 4.0;  // full immersion from t = 1 s (x_c = 0) on
  for (int i = 0; i <= static_cast<int>(t2 / 2e-4); ++i) {
    sim.update(sc.input_at(i * 2e-4), out);
    if (std::abs(out.t - t1) < 1e-9) area_t1 = sim.field().area();
    if (out.t > t1 + 1e-9) {
      torque_sum += out.torque;
      ++n;
    }
  }
  const double x_c = out.u_x;
  const double swept = 2.0 * R * x_c + 0.5 * kPi * R * R;
  EXPECT_NEAR(a0 - sim.field().area(), swept, 0.005 * swept);
  const double rate = (area_t1 - sim.field().area()) / (t2 - t1);  // m^2/s
  const double omega = sc.rpm * 2.0 * kPi / 60.0;
  const double balance = sc.model.cutting.kt * sc.depth * rate / omega;
  EXPECT_NEAR(torque_sum / n, balance, 0.005 * balance);
}

// One planar layer: a depth that steps up while the tool is over the workpiece would cut a deeper
// layer the model counts as already cut (silently too small a force): halted. A ramp as in the
// HIL's depth_ramp.ngc (1 um more per 1 ms cycle) and a step down are followed.
TEST(Simulator, ADepthStepUpOverTheWorkpieceHalts) {
  const auto drive = [](double depth_after) {
    Simulator sim(table1_scenario().model);
    Output out;
    Result r = Result::ok;
    for (int n = 0; n <= 1500 && r != Result::halted; ++n) {
      r = sim.update({-0.01 + n * 1e-5, 0.0, 2000.0, n < 1000 ? 0.005 : depth_after}, out);
    }
    return r;
  };
  EXPECT_EQ(drive(0.010), Result::halted);  // 5 mm -> 10 mm in the cut
  EXPECT_EQ(drive(0.004), Result::ok);      // shallower: inside what was cut
  Simulator ramp(table1_scenario().model);
  Output out;
  Result r = Result::ok;
  for (int n = 0; n <= 1500 && r != Result::halted; ++n) {
    r = ramp.update({-0.01 + n * 1e-5, 0.0, 2000.0, 0.005 + n * 1e-6}, out);
  }
  EXPECT_EQ(r, Result::ok);
}
