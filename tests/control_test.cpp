// The chatter control of issue 12: the online detector (ChatterMonitor), the controller
// (stable speed, override, adaptive feed) and their offline twin (run with RunOptions::control).
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "dexelmill/analysis/chatter.hpp"
#include "dexelmill/validation/control_validation.hpp"
#include "dexelmill/validation/dynamic_validation.hpp"
#include "dexelmill/analysis/lobes.hpp"
#include "dexelmill/analysis/output.hpp"
#include "dexelmill/analysis/run.hpp"
#include "dexelmill/chatter_monitor.hpp"
#include "dexelmill/control.hpp"
#include "dexelmill/config/scenario.hpp"

namespace dexelmill {
namespace {

constexpr double kPi = std::numbers::pi;
const std::string kSource = DEXELMILL_SOURCE_DIR;
const std::string kHil = kSource + "/adapters/linuxcnc/hil.toml";
bool have_rs274() { return access("/usr/bin/rs274", X_OK) == 0; }

Scenario hil_programme(const std::string& ngc, std::vector<std::string> sets = {}) {
  sets.push_back("path.gcode=\"" + kSource + "/adapters/linuxcnc/gcode/" + ngc + "\"");
  return load_scenario(kHil, sets);
}

// --- the detector on synthetic deflections ---------------------------------------------------

// 10 teeth at 600 rpm, 1 ms cycles: a deflection = a slow static part + a non-synchronous
// vibration of amplitude a(t) at 80 Hz (not a multiple of the 100 Hz tooth frequency).
struct Synthetic {
  ChatterMonitor m;
  double feed_per_tooth = 2e-4;
  Synthetic() { m.reset(2.0 * kPi / 10.0, 10); }
  // Runs [t0, t1); returns the first time the flag is up (-1: never).
  template <class Static, class Amplitude>
  double run(double t0, double t1, Static stat, Amplitude amp) {
    double first = -1.0;
    for (double t = t0; t < t1; t += 1e-3) {
      const double angle = 2.0 * kPi * 10.0 * t;  // 600 rpm
      const Vec2 d{stat(t) + amp(t) * std::sin(2.0 * kPi * 80.0 * t), 0.3 * stat(t)};
      m.update(t, angle, d, feed_per_tooth, true);
      if (m.chatter() && first < 0.0) first = t;
    }
    return first;
  }
};

TEST(Monitor, FlagsExponentialGrowthAndMeasuresItsRate) {
  // Growth at 3 1/s from 1e-12 m on a 50 um static deflection: far below any level threshold.
  // The flag needs 6 blocks of 8 teeth (0.48 s) before a fit and 3 growing blocks in a row: it
  // must rise within 1 s, and the fitted rate must be the true one within 5 % (the fit is exact
  // for a pure exponential but for the block RMS's ripple).
  Synthetic s;
  const double sigma = 3.0;
  const double first = s.run(0.0, 2.0, [](double) { return 50e-6; }, [&](double t) { return 1e-12 * std::exp(sigma * t); });
  ASSERT_GE(first, 0.0);
  EXPECT_LT(first, 1.0);
  EXPECT_NEAR(s.m.growth_per_s(), sigma, 0.05 * sigma);
  // The sample's time, interpolated between two calls; the sample is taken one call late (a cubic
  // through four calls), so the flag is up within two 1 ms calls of the time it names.
  EXPECT_LE(s.m.flagged_at(), first);
  EXPECT_GE(s.m.flagged_at(), first - 2e-3 - 1e-9);
}

TEST(Monitor, NoFlagForDecayingSteadyOrStaticChanges) {
  // Decaying vibration, a steady small one, a linear ramp of the static deflection (a depth
  // ramp), a change of the engagement: none grows. (The third differences of an engagement
  // change rise from the floor as fast as growth does; the curvature of the block means tells
  // it: docs/paper-notes.md item 15.)
  {
    Synthetic s;
    EXPECT_LT(s.run(0.0, 3.0, [](double) { return 50e-6; }, [](double t) { return 1e-6 * std::exp(-2.0 * t); }), 0.0);
  }
  {
    Synthetic s;
    EXPECT_LT(s.run(0.0, 3.0, [](double) { return 50e-6; }, [](double) { return 2e-7; }), 0.0);
  }
  {
    Synthetic s;
    EXPECT_LT(s.run(0.0, 3.0, [](double t) { return 50e-6 + 1e-6 * t; }, [](double) { return 0.0; }), 0.0);
  }
  for (const double width : {0.1, 0.5, 2.0}) {
    // 20 um more deflection over `width` seconds, as the quintic smoothstep (an entry, a corner).
    Synthetic s;
    const auto step = [width](double t) {
      const double x = std::clamp((t - 1.0) / width, 0.0, 1.0);
      return 50e-6 + 20e-6 * x * x * x * (10.0 - 15.0 * x + 6.0 * x * x);
    };
    EXPECT_LT(s.run(0.0, 4.0, step, [](double) { return 1e-12; }), 0.0) << width;
  }
  // (A tanh-shaped step is not refused: its tails are exponentials of the static deflection,
  // which is what growth is.)
}

TEST(Monitor, NoiseThatScattersFromBlockToBlockIsNotGrowthWhereTheTeethPassFast) {
  // 4 teeth at 30000 rpm (2 kHz tooth frequency: a block of 8 periods is 4 ms), 20 us calls, a
  // vibration at 1.5 kHz whose level scatters as the numerics' noise does (c76 of `validate
  // control`: 3-7x from block to block): log-normal, e^(0.8 xi), xi a fresh standard normal
  // every 4 ms (linear in between; fixed seed). Over 3 s (750 blocks) the fit's test passes 3
  // times in a row by chance (the flag rose without the rule of kPersistTime: checked by
  // disabling it); no flag with it. Growth at 30 1/s on top of that noise is flagged within the
  // issue's bound (1 s).
  struct Fast {
    ChatterMonitor m;
    std::vector<double> xi;
    Fast() {
      m.reset(2.0 * kPi / 4.0, 4);
      std::mt19937 gen(27);
      std::normal_distribution<double> n;
      for (int k = 0; k < 1501; ++k) xi.push_back(n(gen));
    }
    double level(double t) const {
      const double u = t / 4e-3;
      const auto k = static_cast<std::size_t>(u);
      return 2e-8 * std::exp(0.8 * (xi[k] + (u - k) * (xi[k + 1] - xi[k])));
    }
    double run(double t0, double t1, double sigma) {
      double first = -1.0;
      for (double t = t0; t < t1; t += 20e-6) {
        const double a = level(t) * std::exp(sigma * std::max(0.0, t - t0));
        const Vec2 d{20e-6 + a * std::sin(2.0 * kPi * 1500.0 * t), 6e-6};
        m.update(t, 2.0 * kPi * 500.0 * t, d, 25e-6, true);
        if (m.chatter() && first < 0.0) first = t;
      }
      return first;
    }
  };
  Fast f;
  EXPECT_LT(f.run(0.0, 3.0, 0.0), 0.0);
  const double first = f.run(3.0, 5.0, 30.0);
  ASSERT_GE(first, 0.0);
  EXPECT_LT(first, 4.0);
}

TEST(Monitor, AnEccentricAxisIsCancelledOncePerToothAndPeriodDoublingStillSeen) {
  // 4 evenly spaced teeth on an eccentric axis at 3000 rpm (50 Hz spindle, 200 Hz teeth): the
  // forced vibration has lines at the spindle frequency and its sidebands around the tooth
  // harmonics (50, 150, 250 Hz), all the first harmonic of the tooth's index once sampled per
  // tooth period. The notch cancels them: a 5 um forced vibration leaves a level below 1e-9 m
  // (round-off and the interpolation) and no flag; growth at 5 1/s from 1e-12 m at 80 Hz is
  // flagged within 1 s. Saturated period-doubling chatter (a steady 20 um at 100 Hz, half the
  // tooth frequency, 80 % of the feed per tooth: the tool leaves the cut) is flagged within 1 s;
  // it repeats every revolution for an even N, so once-per-revolution samples (the fallback,
  // before) cancel it with the runout and never flag it (c193 of `validate control --cases
  // 300`: its chatter locked there, unflagged).
  ToolParams params;
  params.radius = 0.006;
  params.teeth = 4;
  params.runout_offset = 1e-5;
  const Tool tool = Tool::compile(params);
  const auto run = [](ChatterMonitor& m, double growing, double flip) {
    double first = -1.0;
    for (double t = 0.0; t < 2.0; t += 1e-4) {
      const double forced = 5e-6 * std::sin(2.0 * kPi * 50.0 * t + 0.3) + 2e-6 * std::sin(2.0 * kPi * 150.0 * t) +
                            1e-6 * std::cos(2.0 * kPi * 250.0 * t);
      const double v = growing * 1e-12 * std::exp(5.0 * t) * std::sin(2.0 * kPi * 80.0 * t) +
                       flip * std::sin(2.0 * kPi * 100.0 * t + 0.4);
      m.update(t, 2.0 * kPi * 50.0 * t, {20e-6 + forced + v, 6e-6 + 0.5 * forced}, 25e-6, true);
      if (m.chatter() && first < 0.0) first = t;
    }
    return first;
  };
  ChatterMonitor notched;
  notched.reset(tool);
  EXPECT_LT(run(notched, 0.0, 0.0), 0.0);
  EXPECT_LT(notched.level_m(), 1e-9);
  for (const auto& [growing, flip] : {std::pair{1.0, 0.0}, std::pair{0.0, 20e-6}}) {
    notched.reset(tool);
    const double first = run(notched, growing, flip);
    ASSERT_GE(first, 0.0) << growing << " " << flip;
    EXPECT_LT(first, 1.0) << growing << " " << flip;
  }
  ChatterMonitor per_revolution;
  per_revolution.reset(tool.period_angle, tool.teeth);
  EXPECT_LT(run(per_revolution, 0.0, 20e-6), 0.0);
}

TEST(Monitor, GrowthDuringAnEngagementChangeIsFlaggedOnceItSettles) {
  // Chatter that starts while the engagement still changes (growth at 4 1/s from 1e-12 m during
  // a 1 s smoothstep): no decision while it changes, the flag within 1 s after it settles.
  Synthetic s;
  const auto step = [](double t) {
    const double x = std::clamp(t / 1.0, 0.0, 1.0);
    return 50e-6 + 20e-6 * x * x * x * (10.0 - 15.0 * x + 6.0 * x * x);
  };
  const double first = s.run(0.0, 3.0, step, [](double t) { return 1e-12 * std::exp(4.0 * t); });
  ASSERT_GE(first, 0.0);
  EXPECT_LT(first, 2.0);
}

TEST(Monitor, SaturatedChatterIsFlaggedAndADecayClearsIt) {
  // A vibration at 50 % of the feed per tooth, steady: saturated chatter (the tool jumps out);
  // then it decays at 10 1/s (the speed was changed): the flag clears after 8 quiet blocks.
  Synthetic s;
  const double first = s.run(0.0, 1.0, [](double) { return 50e-6; }, [](double) { return 1e-4; });
  EXPECT_GE(first, 0.0);
  EXPECT_TRUE(s.m.chatter());
  s.run(1.0, 3.0, [](double) { return 50e-6; }, [](double t) { return 1e-4 * std::exp(-10.0 * (t - 1.0)); });
  EXPECT_FALSE(s.m.chatter());
  EXPECT_LT(s.m.growth_per_s(), 0.0);
}

// --- the detector on the programmes ----------------------------------------------------------

namespace {
// depth_ramp.ngc's ramp: the first and last cycle whose depth rises above 12.1 mm.
std::pair<std::size_t, std::size_t> ramp_of(const analysis::RunResult& r) {
  std::size_t a = 0, b = 0;
  for (std::size_t i = 1; i < r.samples.size(); ++i) {
    if (r.samples[i].depth > r.samples[i - 1].depth && r.samples[i].depth > 0.0121) {
      if (a == 0) a = i;
      b = i;
    }
  }
  return {a, b};
}
}  // namespace

TEST(Monitor, DepthRampIsFlaggedWithinOneSecondOfTheOnset) {
  // depth_ramp.ngc offline (LinuxCNC's interpreter, not its planner): the onset the replay's fit
  // finds (onset_depth, the vertex of the log envelope against the depth) and the flag of the
  // detector that runs in the HAL component. Acceptance of the issue: within 1.0 s after it.
  if (!have_rs274()) GTEST_SKIP() << "rs274 (linuxcnc-uspace) not installed";
  const Scenario sc = hil_programme("depth_ramp.ngc");
  const analysis::RunResult r = analysis::run(sc);
  const auto [a, b] = ramp_of(r);
  ASSERT_GT(b, a);
  const double onset = analysis::onset_depth(r.samples, a, b, 0.01);
  ASSERT_GT(onset, 0.012);
  double t_onset = -1.0;
  for (std::size_t i = a; i < b && t_onset < 0.0; ++i) {
    if (r.samples[i].depth >= onset) t_onset = r.samples[i].t;
  }
  const double flag = r.summary.online.first_flag_s;
  ASSERT_GE(flag, 0.0);
  EXPECT_GE(flag, t_onset - 0.5) << "flagged before the vibration grows";
  EXPECT_LE(flag, t_onset + 1.0);
  EXPECT_EQ(r.summary.online.rises, 1);
}

// The onset the fit finds does not depend on the seed the entry leaves: the same ramp with the
// teeth at other angles when the cut starts (0, a fifth and half of the 36 deg pitch: a HIL run
// whose programme started 2 ms later gave 15.05 mm instead of 16.08 mm while the fit took in the
// saturated vibration, 16.22 and 16.26 mm since it fits the linear part only) gives the same
// depth within 2 % (the fit's scatter over seeds), all below the time-domain limit at 600 rpm
// (17.0 mm for hil.toml) and within 10 % of it (the HIL test's acceptance).
TEST(Monitor, TheRampsOnsetDoesNotDependOnTheSeed) {
  if (!have_rs274()) GTEST_SKIP() << "rs274 (linuxcnc-uspace) not installed";
  std::vector<double> onsets;
  for (const char* angle : {"0", "7.2", "18"}) {
    const Scenario sc = hil_programme("depth_ramp.ngc", {std::string("tool.start_angle_deg=") + angle});
    const analysis::RunResult r = analysis::run(sc);
    const auto [a, b] = ramp_of(r);
    ASSERT_GT(b, a);
    onsets.push_back(analysis::onset_depth(r.samples, a, b, 0.01));
  }
  const auto [lo, hi] = std::minmax_element(onsets.begin(), onsets.end());
  EXPECT_LE(*hi - *lo, 0.02 * *hi) << onsets[0] << " " << onsets[1] << " " << onsets[2];
  for (double o : onsets) {
    EXPECT_NEAR(o, 0.0170, 0.1 * 0.0170) << o;
  }
}

TEST(Monitor, NoFalseAlarmInStableCutsEntriesExitsAndFeedOrSpeedChanges) {
  if (!have_rs274()) GTEST_SKIP() << "rs274 (linuxcnc-uspace) not installed";
  {
    // table2_slot.ngc: the first pass (10 mm) and its entry and exit are stable; the second
    // (30 mm) chatters from its entry on.
    const analysis::RunResult r = analysis::run(hil_programme("table2_slot.ngc"));
    double second_entry = -1.0;
    for (const auto& s : r.samples) {
      if (s.depth > 0.029 && s.cutting_dexels > 0) {
        second_entry = s.t;
        break;
      }
    }
    ASSERT_GT(second_entry, 0.0);
    for (const auto& s : r.samples) {
      if (s.t < second_entry) {
        ASSERT_FALSE(s.chatter_online) << "flag at t = " << s.t;
      }
    }
    EXPECT_GE(r.summary.online.first_flag_s, second_entry);
    EXPECT_LT(r.summary.online.first_flag_s, second_entry + 1.0);
  }
  {
    // Entry, a feed change, a speed change (600 -> 900 rpm) and an exit in the cut, at 8 mm.
    const analysis::RunResult r = analysis::run(hil_programme("feed_speed_change.ngc"));
    EXPECT_EQ(r.summary.online.rises, 0);
  }
  for (const char* ngc : {"pocket.ngc", "contour.ngc"}) {
    // Rows in +-x and +-y across the edges of a pre-drilled hole, a slot, side milling at 25 %
    // immersion, a G3 arc round a corner, all at 5 mm (stable): the engagement changes all the
    // time (without the engagement rule: 3 and 1 false flags).
    EXPECT_EQ(analysis::run(hil_programme(ngc)).summary.online.rises, 0) << ngc;
  }
}

TEST(Monitor, AStableLowImmersionEntryNearTheLimitIsNotFlagged) {
  // 5 % down-milling at 14000 rpm, 12 mm (93 % of sdm's 12.94 mm), feed 5 mm/s: the
  // noise-driven vibration grows while the engagement grows at the entry (flagged for 0.41 s
  // without the engagement rule); 14.5 mm (above the limit) chatters and is flagged.
  Scenario sc = load_scenario(std::string(DEXELMILL_EXAMPLES) + "/low_immersion_down.toml",
                              {"path.feed=0.005", "simulation.duration=1.5", "cutting.depth=0.012"});
  EXPECT_EQ(analysis::run(sc).summary.online.rises, 0);
  sc.depth = 0.0145;
  EXPECT_GE(analysis::run(sc).summary.online.first_flag_s, 0.0);
}

TEST(Monitor, StableTable2CasesOfValidateTransientAreNeverFlagged) {
  for (Scenario sc : {analysis::table2_scenario(), analysis::table2_paper_scenario()}) {
    sc.depth = 0.01;
    EXPECT_EQ(analysis::run(sc).summary.online.rises, 0) << sc.source;
    sc.depth = 0.03;
    const analysis::RunResult r = analysis::run(sc);
    EXPECT_GE(r.summary.online.first_flag_s, 0.0) << sc.source;
  }
}

// The reduced matrix of `dexelmill validate control` (issue 27 item 1): 28 set-ups, every event
// (entry, exit, corner, feed and speed change, runout, helix) in a stable and an unstable cut on
// one mode and on an x/y pair, 50 Hz - 3 kHz, damping 0.005-0.1, N 1-10, 5-100 % immersion,
// tooth frequency 0.05-3 times the mode. A stable case (at most 90 % of sdm's critical depth at
// its speed, through its entry and over both legs or speeds of its event) must never raise the
// flag: no false flag at all. (The unstable cases' delays are printed; those late or missed are
// the detector's open limits in the README: slow growth below 1.5/s, near-synchronous chatter.)
TEST(ControlMatrix, NoStableCaseOfTheReducedMatrixRaisesTheFlag) {
  analysis::ControlOptions o;
  // Under AddressSanitizer the 28 simulations take over 10 minutes: there the first 4 (an entry and
  // an exit, stable and unstable) exercise the same code; the release build runs all 28.
#if defined(__SANITIZE_ADDRESS__)
  o.count = 4;
#else
  o.count = analysis::kControlReduced;
#endif
  o.jobs = 2;
  const analysis::ControlReport rep = analysis::validate_control(o);
  ASSERT_EQ(rep.results.size(), static_cast<std::size_t>(o.count));
  int stable = 0, flagged_in_time = 0;
  for (const auto& r : rep.results) {
    if (!r.c.unstable) {
      ++stable;
      EXPECT_EQ(r.rises, 0) << r.c.id << " " << r.c.what << ": flag at " << r.first_flag_s << " s";
    } else {
      flagged_in_time += r.pass ? 1 : 0;
      std::printf("%s unstable: %s: flag %+.3f s after the onset (bound %.2f s), sdm growth %.3g/s\n", r.c.id.c_str(),
                  r.c.what.c_str(), r.first_flag_s < 0.0 ? -1.0 : r.delay_s, r.c.bound_s, r.c.sdm_growth_per_s);
    }
  }
  EXPECT_EQ(stable, o.count / 2);
  std::printf("%d of %d unstable cases flagged within their bound\n", flagged_in_time, o.count / 2);
}

// --- the controller ---------------------------------------------------------------------------

StabilityTable table_of(std::vector<double> rpm, std::vector<double> depth) {
  StabilityTable t;
  t.rpm = std::move(rpm);
  t.depth = std::move(depth);
  return t;
}

// The compiled tool of the controller tests: ten teeth of uniform pitch (the cut repeats every
// 36 deg).
Tool ten_teeth() {
  ToolParams p;
  p.teeth = 10;
  return Tool::compile(p);
}

TEST(Controller, StableSpeedAndCriticalDepthFromTheTable) {
  ControlParams p;
  p.margin = 0.2;
  Controller c(p, table_of({400, 500, 600, 700, 800}, {0.040, 0.050, 0.016, 0.015, 0.030}), ten_teeth());
  EXPECT_DOUBLE_EQ(c.critical_depth_at(550), 0.033);  // linear between 500 and 600
  EXPECT_DOUBLE_EQ(c.critical_depth_at(300), 0.040);  // clamped to the range
  // 20 mm needs 24 mm: 400, 500 and 800 qualify; nearest to 600 is 500.
  EXPECT_DOUBLE_EQ(c.stable_rpm_for(600, 0.020), 500);
  EXPECT_DOUBLE_EQ(c.stable_rpm_for(780, 0.020), 800);
  EXPECT_LT(c.stable_rpm_for(600, 0.045), 0.0);  // 54 mm: none
}

TEST(Controller, OverrideOnARisingFlagUntilTheProgrammeChangesTheSpeed) {
  ControlParams p;
  Controller c(p, table_of({400, 500, 600, 700}, {0.040, 0.050, 0.016, 0.015}), ten_teeth());
  Controller::In in;
  in.programmed_rpm = in.rpm = 600;
  in.depth = 0.030;
  Controller::Out out;
  c.update(in, out);
  EXPECT_DOUBLE_EQ(out.spindle_override, 1.0);
  EXPECT_DOUBLE_EQ(out.stable_rpm, 500);
  EXPECT_NEAR(out.critical_depth, 0.016, 1e-15);
  in.t = 0.001;
  in.chatter = true;
  c.update(in, out);
  EXPECT_DOUBLE_EQ(out.spindle_override, 500.0 / 600.0);
  EXPECT_EQ(out.speed_changes, 1);
  in.t = 0.002;
  in.rpm = 500;
  c.update(in, out);  // the flag stays up: no second change
  EXPECT_EQ(out.speed_changes, 1);
  in.t = 0.003;
  in.programmed_rpm = 900;  // a new S word
  c.update(in, out);
  EXPECT_DOUBLE_EQ(out.spindle_override, 1.0);
  // Deeper than any speed allows: flagged, the speed is kept and it says so.
  in.t = 0.004;
  in.chatter = false;
  in.depth = 0.045;
  c.update(in, out);
  in.t = 0.005;
  in.chatter = true;
  c.update(in, out);
  EXPECT_TRUE(out.no_stable_speed);
  EXPECT_DOUBLE_EQ(out.spindle_override, 1.0);
}

TEST(Controller, AFlagAtASpeedTheTableCallsStableChoosesAnother) {
  // Chatter where the table says stable (another engagement than the table's): the nearest stable
  // speed at least 2 % away.
  ControlParams p;
  Controller c(p, table_of({480, 500, 505, 700}, {0.050, 0.050, 0.050, 0.050}), ten_teeth());
  Controller::In in;
  in.programmed_rpm = in.rpm = 500;
  in.depth = 0.030;
  in.chatter = true;
  Controller::Out out;
  c.update(in, out);
  EXPECT_NEAR(out.spindle_override * 500.0, 480.0, 1e-9);
}

TEST(Controller, AdaptiveFeedHoldsTheForceAndRecoversWithoutWindup) {
  // Plant: the force is proportional to the feed (the linear law: the chip thickness is), and a
  // tooth's chip is the feed over the tooth period before it: F = F_full(t) times the scale's mean
  // over the last tooth period (10 ms: 600 rpm, 10 teeth; 10 cycles of 1 ms), with F_full rising
  // 500 -> 1000 N at 100 N/s (adaptive_ramp.ngc's rate), held, then falling to 300 N. Once the
  // limit (700 N) is reached the force over a tooth period must stay within 5 % of it (the
  // issue's figure; the feed-forward follows the ramp within a period, 100 N/s x 10 ms = 0.14 %);
  // when F_full falls below the limit the feed returns to 1. Then 2 s at 100x the limit (the
  // scale sits at min_feed) and a drop to 300 N: conditional integration keeps I near min_feed,
  // so the feed is back to 1 within 0.5 s.
  ControlParams p;
  p.force_limit = 700.0;
  Controller c(p, {}, ten_teeth());
  Controller::In in;
  in.programmed_rpm = in.rpm = 600;
  in.depth = 0.01;
  Controller::Out out;
  double scale = 1.0, reached = -1.0, worst = 0.0;
  std::array<double, 10> past{1, 1, 1, 1, 1, 1, 1, 1, 1, 1};  // the scale over the last tooth period
  std::size_t next = 0;
  const auto chip_scale = [&] {
    past[next] = scale;
    next = (next + 1) % past.size();
    double sum = 0.0;
    for (const double v : past) sum += v;
    return sum / static_cast<double>(past.size());
  };
  const auto full = [](double t) {
    return t < 5.0 ? 500.0 + 100.0 * t : t < 6.0 ? 1000.0 : t < 13.0 ? 1000.0 - 100.0 * (t - 6.0) : 300.0;
  };
  for (double t = 0.0; t < 14.0; t += 1e-3) {
    in.t = t;
    in.fx = chip_scale() * full(t);
    in.fy = 0.0;
    c.update(in, out);
    scale = out.feed_scale;
    if (reached < 0.0 && out.force >= p.force_limit) reached = t;
    if (reached >= 0.0 && t > reached + 0.25 && full(t) > p.force_limit * 1.05) {
      worst = std::max(worst, std::abs(out.force - p.force_limit) / p.force_limit);
    }
  }
  EXPECT_GT(reached, 0.0);
  EXPECT_LT(worst, 0.05);
  EXPECT_DOUBLE_EQ(scale, 1.0);
  for (double t = 14.0; t < 16.0; t += 1e-3) {
    in.t = t;
    in.fx = chip_scale() * 70000.0;
    c.update(in, out);
    scale = out.feed_scale;
  }
  EXPECT_DOUBLE_EQ(scale, p.min_feed);
  double back = -1.0;
  for (double t = 16.0; t < 18.0 && back < 0.0; t += 1e-3) {
    in.t = t;
    in.fx = chip_scale() * 300.0;
    c.update(in, out);
    scale = out.feed_scale;
    if (scale >= 1.0) back = t - 16.0;
  }
  EXPECT_GE(back, 0.0);
  EXPECT_LT(back, 0.5);
  std::printf("held within %.2f %% of the limit; back at 1 %.3f s after the overload\n", 100.0 * worst, back);
}

// --- the offline twin -------------------------------------------------------------------------

// Table 2 (600 rpm, SDOF in x) at 30 mm with the control's offline twin over [rpm_min, rpm_max].
analysis::RunResult controlled_table2(double duration, double rpm_min, double rpm_max) {
  Scenario sc = analysis::table2_scenario();
  sc.depth = 0.03;
  sc.duration = duration;
  sc.control.rpm_min = rpm_min;
  sc.control.rpm_max = rpm_max;
  analysis::RunOptions opt;
  opt.control = true;
  opt.jobs = 2;
  return analysis::run(sc, opt);
}

TEST(ControlRun, Table2At30mmMovesToASpeedSdmCallsStableAndTheChatterDies) {
  Scenario sc = analysis::table2_scenario();
  sc.depth = 0.03;
  const analysis::RunResult r = controlled_table2(4.0, 300, 1500);
  const analysis::ControlSummary& c = r.control_summary;
  ASSERT_EQ(c.speed_changes, 1) << c.note;
  EXPECT_NEAR(c.rpm_from, 600.0, 1e-9);
  // Independently of the table: sdm at the chosen speed, at the depth and at depth x (1 + margin).
  const int m = analysis::sdm_default_intervals(sc, c.rpm_to);
  EXPECT_LT(analysis::sdm_spectral_radius(sc, c.rpm_to, 0.03, m), 1.0);
  EXPECT_LT(analysis::sdm_spectral_radius(sc, c.rpm_to, 0.03 * 1.2, m), 1.0);
  EXPECT_GT(analysis::sdm_spectral_radius(sc, 600.0, 0.03, analysis::sdm_default_intervals(sc, 600.0)), 1.0);
  // The vibration dies: by more than 100x (measured: 77 um -> 0.02 um).
  EXPECT_LT(c.vibration_after_m, 0.01 * c.vibration_before_m);
  EXPECT_GT(c.vibration_before_m, 1e-5);
}

TEST(ControlRun, AdaptiveRampHoldsTheForceWithinFivePercent) {
  if (!have_rs274()) GTEST_SKIP() << "rs274 (linuxcnc-uspace) not installed";
  // Avoidance off: offline a slow growth at the numerical floor near 11 mm raises the flag
  // (docs/paper-notes.md item 15) and a speed change would change the force per feed.
  const Scenario sc = hil_programme("adaptive_ramp.ngc", {"control.avoidance=\"off\""});
  // Without control: the largest force over a tooth period at full feed (15 mm).
  double peak = 0.0;
  {
    const analysis::RunResult r = analysis::run(sc);
    for (std::size_t i = 20; i < r.samples.size(); ++i) {
      double fx = 0.0, fy = 0.0;
      for (std::size_t k = i - 10; k < i; ++k) {  // one tooth period: 10 cycles
        fx += r.samples[k].fx / 10.0;
        fy += r.samples[k].fy / 10.0;
      }
      if (r.samples[i].depth > 0.0149) peak = std::max(peak, std::hypot(fx, fy));
    }
  }
  ASSERT_GT(peak, sc.control.force_limit);
  analysis::RunOptions opt;
  opt.control = true;
  const analysis::RunResult r = analysis::run(sc, opt);
  const analysis::ControlSummary& c = r.control_summary;
  ASSERT_GE(c.limit_reached_s, 0.0);
  EXPECT_LT(c.held_max_deviation, 0.05);
  EXPECT_DOUBLE_EQ(c.last_feed_scale, 1.0);  // the feed recovered as the depth fell
  // F is proportional to the feed: the lowest scale is the limit over the full-feed force at the
  // deepest point, within the hold's 5 %.
  EXPECT_NEAR(c.min_feed_scale, sc.control.force_limit / peak, 0.05 * sc.control.force_limit / peak);
  EXPECT_GT(c.programme_stretch, 1.0);
}

// Issue 27 item 2: the adaptive feed on a matrix of loads, in hil.toml (N = 10, 600 rpm, Table 2's
// force law and structure, force limit 700 N; avoidance off: no speed change), each a programme as
// a CAM post writes it (M52 P1 around the cut): depth ramps from 8 to 15 mm and back at 2, 5 and
// 10 mm/s of depth per 20 mm/s of X (adaptive_ramp.ngc's is 1.75 mm/s), each at F 1200, 1800 and
// 2400 mm/min (the ramp's slope fixed, its rate with the feed: up to 20 mm/s), and a slot whose
// radial engagement steps from 50 % (beside a first pass) to the full slot. Held within 3 % of
// the limit from 0.25 s after it is first reached, the feed back at 1 when the depth falls, and
// without oscillation: the feed scale turns (swings of more than 0.02 against its last extreme;
// smaller ones are the PI settling within the 3 % hold: the step's scale rebounds once by 0.010
// to 0.011 while its load still rises) no more often than the load it holds does. The step: down and back up, 2. A ramp: down on the
// flat at 8 mm (where its load exceeds the limit, at F 1800 and 2400), up at the knee into the
// descent (the feed in the plane falls by cos(slope): F is along the slope), down along it, up
// along the climb, down at the knee onto the flat (the plane's feed rises again), up at the end:
// 6. An oscillating scale turns at every period (with the low-pass over a tooth period the
// controller had before the mean over the period, the step at F 1800 ran the scale up and down
// by 0.08 at the tooth frequency: total variation 36 against 0.87 down and up).
std::string adaptive_programme(double ramp_mm_s, double feed_mm_min) {
  std::string g = "G21 G90 G17 G94 G61\nS600 M3\nG0 Z5\n";
  if (ramp_mm_s > 0.0) {
    const double len = 20.0 * 7.0 / ramp_mm_s;  // mm of X for 7 mm of depth
    g += fmt::format(
        "G0 X-15 Y0\nG1 Z-8 F600\nM52 P1\nG64 P0.01\nG1 X20 F{:.0f}\nG1 X{:.3f} Z-15\nG1 X{:.3f}\n"
        "G1 X{:.3f} Z-8\nG1 X{:.3f}\nG61\nM52 P0\n",
        feed_mm_min, 20.0 + len, 30.0 + len, 30.0 + 2.0 * len, 50.0 + 2.0 * len);
  } else {
    g += fmt::format("G0 X-15 Y0\nG1 Z-6 F600\nG1 X60 F1200\nG0 Z5\nG0 X-15 Y10\nG1 Z-14 F600\nM52 P1\nG64 P0.01\n"
                     "G1 X200 F{:.0f}\nG61\nM52 P0\n", feed_mm_min);
  }
  return g + "G0 Z5\nM5\nM2\n";
}

TEST(ControlRun, AdaptiveFeedHoldsRampsAndAnEngagementStepWithin3Percent) {
  if (!have_rs274()) GTEST_SKIP() << "rs274 (linuxcnc-uspace) not installed";
  const std::string dir = ::testing::TempDir();
#if defined(__SANITIZE_ADDRESS__)
  // Under AddressSanitizer the 12 runs took 262 s: the F1200 row (the checks are the same).
  const std::vector<double> feeds = {1200.0};
#else
  const std::vector<double> feeds = {1200.0, 1800.0, 2400.0};
#endif
  for (const double feed : feeds) {
    for (const double rate : {2.0, 5.0, 10.0, 0.0}) {
      const std::string ngc = dir + fmt::format("/adaptive_{}_{}.ngc", rate, feed);
      analysis::write_file(ngc, adaptive_programme(rate, feed));
      const Scenario sc = load_scenario(kHil, {"path.gcode=\"" + ngc + "\"", "control.avoidance=\"off\""});
      analysis::RunOptions opt;
      opt.control = true;
      const analysis::RunResult r = analysis::run(sc, opt);
      const analysis::ControlSummary& c = r.control_summary;
      const std::string what = (rate > 0.0 ? fmt::format("the {} mm/s ramp", rate * feed / 1200.0)
                                           : std::string("the engagement step")) + fmt::format(" at F{:.0f}", feed);
      ASSERT_GE(c.limit_reached_s, 0.0) << what;
      EXPECT_LT(c.min_feed_scale, 0.9) << what;  // the limit was held, not just touched
      EXPECT_LT(c.held_max_deviation, 0.03) << what;
      EXPECT_DOUBLE_EQ(c.last_feed_scale, 1.0) << what;  // the load fell: the feed is back
      int turns = 0, direction = 1;  // -1 falling, +1 rising (the scale starts at its top, 1)
      double extreme = 1.0;
      for (const analysis::ControlSample& k : r.control) {
        const double v = k.feed_scale;
        if (direction > 0 ? v > extreme : v < extreme) extreme = v;
        if (direction > 0 && extreme - v > 0.02) {
          ++turns;
          direction = -1;
          extreme = v;
        } else if (direction < 0 && v - extreme > 0.02) {
          ++turns;
          direction = 1;
          extreme = v;
        }
      }
      EXPECT_LE(turns, rate > 0.0 ? 6 : 2) << what;
      std::printf("%s: held within %.2f %% of the limit, feed scale down to %.3f, %.3f at the end, %d turns\n",
                  what.c_str(), 100.0 * c.held_max_deviation, c.min_feed_scale, c.last_feed_scale, turns);
    }
  }
}

// --- bad input --------------------------------------------------------------------------------

TEST(ControlInput, RefusedWithTheKeyAndTheRange) {
  const auto refused = [](const std::string& set, const std::string& text) {
    try {
      load_scenario(kHil, {set});
      ADD_FAILURE() << set << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  refused("control.margin=0", "control.margin = 0 is out of range");
  refused("control.margin=-0.1", "control.margin");
  refused("control.force_limit=0", "control.force_limit = 0 is out of range");
  refused("control.force_limit=-5", "control.force_limit");
  refused("machine.spindle_rpm=[1500, 300]", "the maximum must exceed the minimum");
  refused("machine.spindle_rpm=[0, 300]", "machine.spindle_rpm[0] = 0 is out of range");
  refused("control.speeds=2", "control.speeds");
}

TEST(ControlInput, RigidStructureOrNoRangeDisablesTheSpeedChoiceWithAMessage) {
  Scenario sc = analysis::table2_scenario();
  sc.control.rpm_min = 300;
  sc.control.rpm_max = 1500;
  std::string note;
  Scenario rigid = sc;
  rigid.model.structure.kind = StructureKind::rigid;
  EXPECT_TRUE(analysis::stability_table(rigid, &note).empty());
  EXPECT_NE(note.find("rigid"), std::string::npos) << note;
  Scenario none = sc;
  none.control.rpm_min = none.control.rpm_max = 0.0;
  EXPECT_TRUE(analysis::stability_table(none, &note).empty());
  EXPECT_NE(note.find("machine.spindle_rpm not given"), std::string::npos) << note;
}

TEST(ControlInput, LimitsWithoutAStableSpeedKeepTheProgrammedOne) {
  // 550..900 rpm: the deepest stable cut there is about 23 mm (sdm); 30 mm with 20 % margin
  // needs 36 mm. The flag rises, the spindle stays at 600 rpm and the run says so.
  const analysis::RunResult r = controlled_table2(2.0, 550, 900);
  EXPECT_GE(r.control_summary.first_flag_s, 0.0);
  EXPECT_EQ(r.control_summary.speed_changes, 0);
  EXPECT_TRUE(r.control_summary.no_stable_speed);
  for (const auto& c : r.control) ASSERT_DOUBLE_EQ(c.rpm, 600.0);
  EXPECT_NE(r.control_summary.note.find("find no stable speed"), std::string::npos) << r.control_summary.note;
}

// Issue 27 item 4: the stable speed of the engagement actually cut. examples/finishing_pass.toml
// loads the stability table of its straight cut, a full slot, and runs a finishing pass at 5 %
// radial immersion 15 mm deep, deeper than any speed of the range is stable for a slot. The pass
// chatters at 7000 rev/min; the controller measures its engagement, the run computes that
// engagement's table, and the spindle goes to a speed sdm calls stable for the pass at the depth
// and with the margin, after which the flag stays down. The slot's table alone would have kept
// the chattering speed (no stable speed).
TEST(ControlRun, AFinishingPassGetsTheLobesOfItsOwnEngagement) {
  if (!have_rs274()) GTEST_SKIP() << "rs274 (linuxcnc-uspace) not installed";
#if defined(__SANITIZE_ADDRESS__)
  // Under AddressSanitizer the two tables of 201 speeds took 4 min: 41 speeds (every 300 rev/min;
  // the checks below do not depend on the grid).
  const Scenario sc = load_scenario(kSource + "/examples/finishing_pass.toml", {"control.speeds=41"});
#else
  const Scenario sc = load_scenario(kSource + "/examples/finishing_pass.toml");
#endif
  analysis::RunOptions opt;
  opt.control = true;
  opt.jobs = 2;
  const analysis::RunResult r = analysis::run(sc, opt);
  const analysis::ControlSummary& c = r.control_summary;
  ASSERT_EQ(c.engagement_tables.size(), 1u) << c.note;
  EXPECT_NE(c.engagement_tables[0].find("measured in the cut"), std::string::npos) << c.engagement_tables[0];
  ASSERT_EQ(c.speed_changes, 1) << c.note;
  EXPECT_NEAR(c.rpm_from, 7000.0, 1e-6);
  // Independently of the tables: sdm for the pass's nominal engagement (the band of 0.6 mm of the
  // 6 mm radius against the feed +x: entry -90 deg, exit asin(-0.9)).
  const StabilityProblem problem = sc.straight_cut();
  const Engagement pass{-0.5 * std::numbers::pi, std::asin(-0.9), 0.0};
  const double depth = 0.015;
  EXPECT_GT(analysis::sdm_spectral_radius(problem, 7000.0, depth, analysis::sdm_default_intervals(problem, 7000.0),
                                          nullptr, &pass),
            1.0);
  const int m = analysis::sdm_default_intervals(problem, c.rpm_to);
  EXPECT_LT(analysis::sdm_spectral_radius(problem, c.rpm_to, depth, m, nullptr, &pass), 1.0);
  EXPECT_LT(analysis::sdm_spectral_radius(problem, c.rpm_to, depth * (1.0 + sc.control.margin), m, nullptr, &pass), 1.0);
  // The slot's table has no speed for the pass's depth with the margin.
  const StabilityTable slot = analysis::stability_table(sc, nullptr, 2);
  ASSERT_FALSE(slot.empty());
  EXPECT_LT(*std::max_element(slot.depth.begin(), slot.depth.end()), depth * (1.0 + sc.control.margin));
  // The flag is down from half a second after the change to the end of the cut.
  double last_in_cut = 0.0, last_flag = -1.0;
  for (const analysis::Sample& s : r.samples) {
    if (s.chip_max > 0.0) last_in_cut = s.t;
    if (s.chatter_online) last_flag = s.t;
  }
  EXPECT_GT(last_in_cut, c.change_s + 1.0);
  EXPECT_LT(last_flag, c.change_s + 0.5);
  std::printf("finishing pass: %.0f -> %.0f rev/min at t = %.3f s, flag last up at %.3f s, cut until %.3f s\n",
              c.rpm_from, c.rpm_to, c.change_s, last_flag, last_in_cut);
}

}  // namespace
}  // namespace dexelmill

namespace dexelmill {

// Issue 27 item 3: the stability table computes sdm at some of its speeds (a few per lobe, and
// towards the lobes' cusps down to the grid) and interpolates between them. Against sdm at every
// speed of the grid (lobes_sdm, the search to 0.4 %), for the finishing pass's set-up (N 4, one
// 800 Hz mode, 3000-15000 rev/min: 5 lobes) in a slot and in the 5 % pass: every speed within
// 3 % (the interpolation's 1.5 % at a gap's middle and somewhat more between, the table's own
// search to 0.5 % with the split form of sdm, within 0.06 % of the exact one, the reference's to
// 0.4 %), and fewer than two thirds of the speeds computed.
TEST(StabilityTable, InterpolatedSpeedsAgreeWithSdmAtEverySpeed) {
  Scenario sc = load_scenario(kSource + "/examples/finishing_pass.toml");
#if defined(__SANITIZE_ADDRESS__)
  // The same checks and grid spacing (60 rev/min) over 12000-15000 rev/min: the whole range's four
  // tables would take minutes under AddressSanitizer.
  sc.control.rpm_min = 12000.0;
  sc.control.speeds = 51;
#endif
  const StabilityProblem problem = sc.straight_cut();
  const Engagement pass{-0.5 * std::numbers::pi, std::asin(-0.9), 0.0};
  for (const Engagement* e : {static_cast<const Engagement*>(nullptr), &pass}) {
    std::string note;
    const StabilityTable t = analysis::stability_table(problem, sc.control, &note, 2, nullptr, e);
    ASSERT_EQ(t.rpm.size(), static_cast<std::size_t>(sc.control.speeds));
    analysis::LobeOptions opt;
    opt.rpms = t.rpm;
    opt.jobs = 2;
    if (e != nullptr) opt.engagement = *e;
    const std::vector<analysis::LobePoint> ref = analysis::lobes_sdm(problem, opt);
    double worst = 0.0, at = 0.0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
      const double r = std::min(ref[i].critical_depth_m, kMaxInputDepth);
      const double d = t.depth[i];
      const double dev = std::abs(d - r) / r;
      if (dev > worst) {
        worst = dev;
        at = t.rpm[i];
      }
      EXPECT_LE(dev, 0.03) << t.rpm[i] << " rev/min: table " << d * 1e3 << " mm, sdm " << r * 1e3 << " mm";
    }
    EXPECT_LT(t.computed, 2 * t.rpm.size() / 3) << note;
    std::printf("%s: %zu of %zu speeds computed, worst %.2f %% at %g rev/min\n", e ? "5 % pass" : "slot", t.computed,
                t.rpm.size(), 100.0 * worst, at);
  }
}

}  // namespace dexelmill
