// The chatter criterion (issue 14): growth with a confidence, thresholds that do not move with the
// feed, "out of the cut" against the geometry, undecided rather than guessed; and the time-domain
// lobes at low immersion converging to sdm as the feed per tooth goes to zero.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "dexelmill/analysis/chatter.hpp"
#include "dexelmill/validation/dynamic_validation.hpp"
#include "dexelmill/analysis/lobes.hpp"

using namespace dexelmill;
using namespace dexelmill::analysis;

namespace {

constexpr double kTwoPi = 2.0 * 3.14159265358979323846;

// A synthetic run: deflection = static + forced vibration at the tooth frequency + a
// non-synchronous vibration at 800 Hz growing at sigma (1/s), the tool always in the cut. Every
// amplitude is proportional to `scale` (the feed in the linear regime).
std::vector<Sample> synthetic(double sigma, double nonsync, double scale, double beat = 0.0) {
  const double dt = 5e-6, T = 60.0 / (14000.0 * 2.0);
  std::vector<Sample> s;
  for (int k = 0; k < 200000; ++k) {  // 1 s
    const double t = k * dt;
    Sample x{};
    x.t = t;
    const double envelope = nonsync * std::exp(sigma * t) * (1.0 + beat * std::sin(kTwoPi * 3.0 * t));
    x.x = scale * (-3e-5 + 1e-5 * std::sin(kTwoPi * t / T) + envelope * std::sin(kTwoPi * 800.0 * t));
    x.chip_max = 1e-6;
    s.push_back(x);
  }
  return s;
}

ChatterResult verdict(const std::vector<Sample>& s, double feed_per_tooth) {
  return detect_chatter(s, 0, s.size(), 60.0 / (14000.0 * 2.0), feed_per_tooth, 0.0);
}

}  // namespace

TEST(Chatter, GrowthIsMeasuredWithItsConfidence) {
  // Growing and decaying at 3 1/s: the fitted rate within 2 % (the block RMS of |sin| differences
  // is not exactly exponential at the block edges), the standard error far smaller.
  const ChatterResult up = verdict(synthetic(3.0, 1e-7, 1.0), 4.3e-6);
  EXPECT_FALSE(up.stable) << up.reason;
  EXPECT_FALSE(up.undecided);
  EXPECT_NEAR(up.growth_per_s, 3.0, 0.06) << up.reason;
  EXPECT_LT(up.growth_se_per_s, 0.1 * up.growth_per_s);
  const ChatterResult down = verdict(synthetic(-3.0, 1e-6, 1.0), 4.3e-6);
  EXPECT_TRUE(down.stable) << down.reason;
  EXPECT_NEAR(down.growth_per_s, -3.0, 0.06) << down.reason;
  // Steady and small, at the level of the numerics' residue (0.2 % of the deflection): stable,
  // not "saturated".
  const ChatterResult steady = verdict(synthetic(0.0, 5e-8, 1.0), 4.3e-6);
  EXPECT_TRUE(steady.stable) << steady.reason;
  EXPECT_NE(steady.reason.find("steady small"), std::string::npos) << steady.reason;
  // Steady at 3 % of the deflection, neither growing nor decaying: a limit cycle, chatter (issue
  // 27 item 5: a stable cut's free vibration decays).
  const ChatterResult cycle = verdict(synthetic(0.0, 8e-7, 1.0), 4.3e-6);
  EXPECT_FALSE(cycle.stable) << cycle.reason;
  EXPECT_NE(cycle.reason.find("limit cycle"), std::string::npos) << cycle.reason;
  // Decaying slowly but surely (-0.1 1/s, 1.4 % of the deflection): not a limit cycle.
  const ChatterResult slow = verdict(synthetic(-0.1, 4e-7, 1.0), 4.3e-6);
  EXPECT_TRUE(slow.stable) << slow.reason;
}

TEST(Chatter, ASlowGrowthFromASmallSeedIsChatterButRoundingIsNot) {
  // Near the limit the growth is slow and the vibration small: 0.5 1/s from 1e-9 m (3e-5 of the
  // 3e-5 m deflection) grows by 1.4x over the fit, confidently: chatter, though below the 1e-3
  // level a residue is judged at. The same growth at 3e-15 m (1e-10 of the deflection: the
  // rounding of the positions, where spurious rates of 2 1/s were measured) decides nothing: stable.
  const ChatterResult slow = verdict(synthetic(0.5, 1e-9, 1.0), 4.3e-6);
  EXPECT_FALSE(slow.stable) << slow.reason;
  EXPECT_NE(slow.reason.find("small seed"), std::string::npos) << slow.reason;
  EXPECT_NEAR(slow.growth_per_s, 0.5, 0.05) << slow.reason;
  const ChatterResult rounding = verdict(synthetic(0.5, 3e-15, 1.0), 4.3e-6);
  EXPECT_TRUE(rounding.stable) << rounding.reason;
  EXPECT_NE(rounding.reason.find("noise floor"), std::string::npos) << rounding.reason;
}

TEST(Chatter, NoThresholdMovesWithTheFeed) {
  // The same motion scaled with the feed (the linear regime): the same verdicts, the same growth.
  for (double sigma : {-3.0, 0.0, 3.0}) {
    const ChatterResult a = verdict(synthetic(sigma, 3e-7, 1.0), 4.3e-6);
    const ChatterResult b = verdict(synthetic(sigma, 3e-7, 0.1), 4.3e-7);
    const ChatterResult c = verdict(synthetic(sigma, 3e-7, 25.0), 1.075e-4);
    EXPECT_EQ(a.stable, b.stable) << sigma << ": " << a.reason << " / " << b.reason;
    EXPECT_EQ(a.stable, c.stable) << sigma << ": " << a.reason << " / " << c.reason;
    // The rates agree to rounding (1e-6 1/s absolute: the fit of a flat signal is ~0).
    EXPECT_NEAR(a.growth_per_s, b.growth_per_s, 1e-6 + 1e-9 * std::abs(a.growth_per_s));
    EXPECT_NEAR(a.growth_per_s, c.growth_per_s, 1e-6 + 1e-9 * std::abs(a.growth_per_s));
  }
}

TEST(Chatter, WeakGrowthUnderABeatIsUndecidedNotGuessed) {
  // 0.5 1/s (above the 25 %-over-the-fit relevance, 0.34 1/s for this window) under a strong 3 Hz
  // beat of the amplitude: the slope is not three standard errors from zero: undecided, with the
  // best guess by its sign; the same growth without the beat is decided.
  const ChatterResult beat = verdict(synthetic(0.5, 3e-7, 1.0, 0.9), 4.3e-6);
  EXPECT_TRUE(beat.undecided) << beat.reason;
  EXPECT_NE(beat.reason.find("run longer"), std::string::npos) << beat.reason;
  const ChatterResult clean = verdict(synthetic(0.5, 3e-7, 1.0, 0.0), 4.3e-6);
  EXPECT_FALSE(clean.undecided) << clean.reason;
  EXPECT_FALSE(clean.stable) << clean.reason;
}

// A stable cut at 5 % immersion is out of the cut 86 % of the time by geometry alone: never called
// chatter for it, at any feed. 5 % down-milling at 14000 rpm, 12 mm (sdm: 12.94 mm).
TEST(Chatter, AStableLowImmersionCutIsNotChatterAtAnyFeed) {
  for (double feed : {0.0005, 0.002, 0.01}) {
    Scenario sc = time_domain_scenario(low_immersion_scenario(0.05, true, feed), 14000.0, 0.012);
    const RunResult r = run(sc);
    const ChatterVerdict& c = r.summary.chatter;
    ASSERT_TRUE(c.decided) << c.reason;
    EXPECT_TRUE(c.stable) << feed << ": " << c.reason;
    EXPECT_EQ(c.reason.find("out of the cut"), std::string::npos) << c.reason;
    // Out of the cut as the geometry says (85.7 %: the 25.8 deg arc of two teeth), within 1 %.
    EXPECT_NEAR(c.out_of_cut_fraction, 1.0 - 2.0 * 25.84 / 360.0, 0.01) << feed;
  }
}

// Issue 14, item 2: as the feed per tooth goes to zero the time-domain limit converges to sdm at low
// immersion: 5 % and 10 %, up and down, Hopf and flip lobes and lobe peaks, at 0.001 m/s (1 to 2 um
// per tooth, below 0.5 % of the radial depth). Measured: within 1.6 % (validate lobes's sweep: 2.0 %
// at most). Bound 2 %, the issue's.
TEST(Lobes, AtLowImmersionTheTimeDomainConvergesToSdm) {
#if defined(__SANITIZE_ADDRESS__)
  // 100 s under the sanitizers for code the other lobe tests run there too; the Release suite runs it.
  GTEST_SKIP() << "the convergence sweep runs in the Release suite";
#endif
  struct Case {
    double immersion;
    bool down;
    double rpm;
    const char* what;
  };
  const Case cases[] = {
      {0.05, true, 14000, "5 % down, flip lobe peak"},   {0.05, false, 13500, "5 % up, Hopf lobe peak"},
      {0.05, false, 19000, "5 % up, flip lobe"},         {0.05, true, 22000, "5 % down, Hopf lobe"},
      {0.10, true, 18000, "10 % down, Hopf lobe"},       {0.10, false, 19000, "10 % up, flip lobe"},
  };
  for (const Case& c : cases) {
    const Scenario sc = low_immersion_scenario(c.immersion, c.down, 0.001);
    LobeOptions opt;
    opt.rpms = {c.rpm};
    const double sdm = lobes_sdm(sc, opt)[0].critical_depth_m;
    const LobePoint td_point = lobes_time_domain(sc, opt)[0];
    const double td = td_point.critical_depth_m;
    EXPECT_NEAR(td, sdm, 0.02 * sdm) << c.what << ": time domain " << td * 1e3 << " mm, sdm " << sdm * 1e3 << " mm";
    // The chatter frequency: the same family as sdm's, +-f + k f_T (a vibration at f is seen at
    // every f + k f_T by the periodic cut). Measured: within 1 Hz at 15 of the 16 speeds of
    // validate lobes, the 16th in the mirror family. Bound 2 % of the tooth frequency (the
    // spectrum's resolution over half a 1 s window is 2 Hz, 0.4 % of f_T).
    const double f_tooth = c.rpm / 60.0 * 2.0;
    const double f_td = td_point.chatter_frequency_rad_s / (2.0 * M_PI);
    const double f_sdm = lobes_sdm(sc, opt)[0].chatter_frequency_rad_s / (2.0 * M_PI);
    double miss = 1e9;
    for (int k = -4; k <= 4; ++k) {
      miss = std::min({miss, std::abs(f_td - (f_sdm + k * f_tooth)), std::abs(f_td - (-f_sdm + k * f_tooth))});
    }
    EXPECT_LT(miss, 0.02 * f_tooth) << c.what << ": time domain " << f_td << " Hz, sdm " << f_sdm << " Hz";
  }
}

// In down-milling the tooth enters the workpiece's free edge with its thickest chip: a step change
// of the force. Timed within the step (simulation.contact = "resolved", the default), the limit no
// longer depends on where the step grid falls against the tooth period. 5 % down-milling at
// 24000 rpm, where the issue measured the step's phase at +2.7 %: the depth at which the fitted
// growth rate crosses zero (growth_zero_depth: no threshold of the criterion in it), at two steps
// whose grids fall differently on the tooth period, against sdm (converged to 0.3 %). Measured:
// -0.1 % and -0.2 %; bound 1 %. With the force's onset at the step's end ("step") it was +1.9 %
// at 5 us: asserted above 1 %, so that the test tells the two apart.
TEST(Lobes, AToothsEntryIsTimedWithinTheStep) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "time-domain runs at 5 us over 3 s: the Release suite runs it";
#endif
  Scenario sc = low_immersion_scenario(0.05, true, 0.001);
  LobeOptions opt;
  opt.rpms = {24000.0};
  const double sdm = lobes_sdm(sc, opt)[0].critical_depth_m;
  const std::vector<double> depths = {0.99 * sdm, 0.997 * sdm, 1.003 * sdm, 1.01 * sdm};
  for (double dt : {5e-6, 3.1e-6}) {
    sc.model.dt = dt;
    const double zero = growth_zero_depth(sc, 24000.0, depths);
    EXPECT_NEAR(zero, sdm, 0.01 * sdm) << "dt " << dt << ": growth zero " << zero * 1e3 << " mm, sdm " << sdm * 1e3;
  }
  sc.model.dt = 5e-6;
  sc.model.resolve_contact = false;
  const double step = growth_zero_depth(sc, 24000.0, depths);
  EXPECT_GT(step, 1.01 * sdm) << "the onset at the step's end: growth zero " << step * 1e3 << " mm";
}
