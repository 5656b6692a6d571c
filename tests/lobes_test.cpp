// Stability lobes and chatter: closed forms, agreement of the three methods, the paper's Table 2.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <complex>
#include <random>

#include "dexelmill/analysis/chatter.hpp"
#include "dexelmill/validation/dynamic_validation.hpp"
#include "dexelmill/analysis/lobes.hpp"
#include "dexelmill/analysis/run.hpp"
#include "../src/analysis/dominant_eigenvalue.hpp"
#include "../src/analysis/sdm.hpp"
#include "../src/analysis/directional_matrix.hpp"

using namespace dexelmill;
using namespace dexelmill::analysis;

TEST(Lobes, ZoaAbsoluteMinimumMatchesTheClosedForm) {
  // Full slot, SDOF in x: a_min = 8 k0 D (1 + D) / (N k_r) (min Re G = -1 / (4 k D (1 + D))).
  const Scenario sc = table2_scenario();
  const double closed = 8.0 * 1e7 * 0.1 * 1.1 / (10 * 0.6e8);
  EXPECT_NEAR(zoa_minimum_depth(sc), closed, 1e-5 * closed);  // grid of 2e5 frequencies
}

TEST(Lobes, ZoaAt600RpmMatchesThePaper) {
  // Fig. 16: a_lim = 16.6 mm. Our zeroth-order value is 16.72 mm (the same SDM gives when
  // converged); the paper's figure carries three digits, so we accept 1 %.
  const auto z = lobes_zoa(table2_scenario(), {600.0});
  EXPECT_NEAR(z[0].critical_depth_m, 0.0166, 0.000166);
  EXPECT_NEAR(z[0].chatter_frequency_rad_s, 530.0, 0.05 * 530.0);
}

TEST(Lobes, ZoaAndSdmAgreeForFullSlotting) {
  // With ten teeth in a full slot the directional matrix barely varies: the zeroth order is
  // near exact, so the converged SDM must agree within 1 %.
  const Scenario sc = table2_scenario();
  LobeOptions opt;
  opt.rpms = {200, 300, 450, 600, 800, 1000};
  const auto z = lobes_zoa(sc, opt.rpms);
  const auto s = lobes_sdm(sc, opt);
  for (std::size_t i = 0; i < opt.rpms.size(); ++i) {
    EXPECT_NEAR(s[i].critical_depth_m, z[i].critical_depth_m, 0.01 * z[i].critical_depth_m) << opt.rpms[i];
  }
}

TEST(Lobes, SdmDefaultResolutionIsConverged) {
  const Scenario sc = table2_scenario();
  for (double rpm : {200.0, 600.0}) {
    LobeOptions coarse, fine;
    coarse.rpms = fine.rpms = {rpm};
    fine.sdm_intervals = 4 * sdm_default_intervals(sc, rpm);
    const double a = lobes_sdm(sc, coarse)[0].critical_depth_m;
    const double b = lobes_sdm(sc, fine)[0].critical_depth_m;
    EXPECT_NEAR(a, b, 0.004 * b) << rpm;  // 0.3 % resolution error plus 0.4 % bisection
  }
}

TEST(Lobes, SdmSpectralRadiusCrossesOneAtTheCriticalDepth) {
  const Scenario sc = table2_scenario();
  const int m = sdm_default_intervals(sc, 600.0);
  EXPECT_LT(sdm_spectral_radius(sc, 600.0, 0.0, m), 1.0);    // damped structure, no cut
  EXPECT_LT(sdm_spectral_radius(sc, 600.0, 0.016, m), 1.0);  // below 16.7 mm
  EXPECT_GT(sdm_spectral_radius(sc, 600.0, 0.0175, m), 1.0); // above
}

TEST(Chatter, Table2TransientVerdictsAndFrequency) {
  // Fig. 13 / 14: a = 10 mm stable, a = 30 mm chatter near 530 rad/s with the tool leaving the
  // cut; the chatter frequency within 5 % (the tolerance).
  for (const Scenario& base : {table2_scenario(), table2_paper_scenario()}) {
    Scenario sc = base;
    sc.depth = 0.01;
    const RunResult stable = run(sc);
    EXPECT_TRUE(stable.summary.chatter.decided);
    EXPECT_TRUE(stable.summary.chatter.stable) << stable.summary.chatter.reason;
    EXPECT_EQ(stable.summary.chatter.out_of_cut_fraction, 0.0);
    sc.depth = 0.03;
    const RunResult chatter = run(sc);
    EXPECT_FALSE(chatter.summary.chatter.stable);
    EXPECT_NEAR(chatter.summary.chatter.chatter_frequency_rad_s, 530.0, 0.05 * 530.0);
    EXPECT_GT(chatter.summary.chatter.out_of_cut_fraction, 0.1);
  }
}

TEST(Lobes, TimeDomainCriticalDepthAgreesWithZoa) {
  // The acceptance: the dexel model at the paper's 0.2 ms step, best scheme, within 3 % of
  // the zoa curve at 200..600 rpm (measured: -1.9, -0.8, -1.0, +2.5, -0.3 %).
  const Scenario sc = table2_scenario();
  LobeOptions opt;
  opt.rpms = {200.0, 300.0, 400.0, 500.0, 600.0};
  opt.jobs = 2;
  const auto td = lobes_time_domain(sc, opt);
  const auto z = lobes_zoa(sc, opt.rpms);
  for (std::size_t i = 0; i < opt.rpms.size(); ++i) {
    EXPECT_NEAR(td[i].critical_depth_m, z[i].critical_depth_m, 0.03 * z[i].critical_depth_m) << opt.rpms[i];
  }
}

TEST(Lobes, EngagementFromTheWorkpiece) {
  Scenario sc = table2_scenario();
  Engagement e = engagement_of(sc);
  EXPECT_NEAR(e.entry, -M_PI / 2, 1e-12);
  EXPECT_NEAR(e.exit, M_PI / 2, 1e-12);
  // Workpiece only above y = 0.005 with the tool centre at 0: quarter immersion, exit at 90 deg.
  sc.model.workpiece.y_begin = 0.005;
  e = engagement_of(sc);
  EXPECT_NEAR(e.entry, std::asin(0.5), 1e-12);
  EXPECT_NEAR(e.exit, M_PI / 2, 1e-12);
  // Any direction: the band across the path, angles from the feed direction (counter-clockwise).
  // Fed along +y from below into the same workpiece (x in [0, 0.2]) with the centre at
  // x = 0.005: the material lies to the right of the feed (at -90 deg) and reaches 5 mm to its
  // left, to +30 deg: 75 % radial immersion.
  sc.feed_direction = M_PI / 2;
  sc.start = {0.005, -0.07};
  sc.model.workpiece.y_begin = -0.05;
  e = engagement_of(sc);
  EXPECT_NEAR(e.feed_angle, M_PI / 2, 1e-15);
  EXPECT_NEAR(e.entry, -M_PI / 2, 1e-12);
  EXPECT_NEAR(e.exit, std::asin(0.5), 1e-12);
  // Two bands of material across the tool (a slot along the path) have no constant engagement.
  sc.feed_direction = 0.0;
  sc.start = {-0.01, 0.0};
  sc.model.workpiece.outline = Outline::rectangle(0.0, 0.2, -0.05, 0.05);
  sc.model.workpiece.outline.holes = {{{0.02, -0.002}, {0.18, -0.002}, {0.18, 0.002}, {0.02, 0.002}}};
  EXPECT_THROW(engagement_of(sc), ConfigError);
}

TEST(Lobes, RpmRangeParsing) {
  const auto r = parse_rpm_range("200:1000:10");
  ASSERT_EQ(r.size(), 81u);
  EXPECT_EQ(r.front(), 200.0);
  EXPECT_EQ(r.back(), 1000.0);
  EXPECT_THROW(parse_rpm_range("200-1000"), ConfigError);
  EXPECT_THROW(parse_rpm_range("1000:200:10"), ConfigError);
  EXPECT_THROW(parse_rpm_range("200:1000:0"), ConfigError);
}

TEST(Chatter, DominantFrequencyOfASinusoidAwayFromHarmonics) {
  // 530 rad/s sampled at 5 kHz for 1 s, with a strong 628 rad/s "tooth" harmonic to ignore:
  // the peak within 0.2 % (zero-padded FFT with parabolic interpolation).
  std::vector<double> x;
  const double dt = 2e-4;
  for (int i = 0; i < 5000; ++i) {
    const double t = i * dt;
    x.push_back(1e-6 * std::sin(530.0 * t) + 5e-6 * std::sin(628.3185307 * t));
  }
  EXPECT_NEAR(dominant_frequency(x, dt, 628.3185307), 530.0, 1.0);
}

TEST(Lobes, AtLowImmersionSdmAgreesWithTheDexelModelWhereZoaFails) {
  // examples/low_immersion.toml (Insperger & Stepan's benchmark, 5 % up-milling): at 18000 and
  // 20000 rpm flip lobes set the limit. The dexel model in the time domain is the reference;
  // measured: SDM within 1 %, ZOA off by 38 % and 106 %. Bounds: SDM within 5 %, ZOA off by > 30 %.
  const Scenario sc = load_scenario(std::string(DEXELMILL_EXAMPLES) + "/low_immersion.toml");
  LobeOptions opt;
  opt.rpms = {18000.0, 20000.0};
  opt.jobs = 2;
  const auto td = lobes_time_domain(sc, opt);
  const auto sdm = lobes_sdm(sc, opt);
  const auto zoa = lobes_zoa(sc, opt.rpms);
  for (std::size_t i = 0; i < opt.rpms.size(); ++i) {
    const double ref = td[i].critical_depth_m;
    EXPECT_NEAR(sdm[i].critical_depth_m, ref, 0.05 * ref) << opt.rpms[i];
    EXPECT_GT(std::abs(zoa[i].critical_depth_m - ref), 0.3 * ref) << opt.rpms[i];
  }
  // 20000 rpm is a flip: chatter at an odd multiple of half the tooth frequency (1.5 x 4189 rad/s).
  EXPECT_NEAR(sdm[1].chatter_frequency_rad_s, 1.5 * 20000.0 * 2.0 / 60.0 * 2.0 * M_PI, 1.0);
}

TEST(Lobes, ModalXYAllThreeMethodsAgreeForAFourToothSlot) {
  // examples/modal_xy.toml: modes in x and y. With four teeth in a full slot the directional
  // matrix is constant in time, so zoa is exact: sdm within 1 % (measured 0.2 %), and the dexel
  // model in the time domain, vibrating in both directions, within 3 % (measured 0.4 %).
  const Scenario sc = load_scenario(std::string(DEXELMILL_EXAMPLES) + "/modal_xy.toml");
  LobeOptions opt;
  opt.rpms = {4000.0, 7000.0};
  opt.jobs = 2;
  const auto zoa = lobes_zoa(sc, opt.rpms);
  const auto sdm = lobes_sdm(sc, opt);
  const auto td = lobes_time_domain(sc, opt);
  for (std::size_t i = 0; i < opt.rpms.size(); ++i) {
    EXPECT_NEAR(sdm[i].critical_depth_m, zoa[i].critical_depth_m, 0.01 * zoa[i].critical_depth_m);
    EXPECT_NEAR(td[i].critical_depth_m, zoa[i].critical_depth_m, 0.03 * zoa[i].critical_depth_m);
  }
}

// Issue 13, item 7: variable-pitch cutters (the classic chatter-suppression tool). zoa assumes one
// delay for all teeth and refuses them; sdm takes one delay per tooth over the revolution and must
// agree with the dexel model in the time domain, which cuts with the real tooth angles.
namespace {
Scenario variable_pitch(int teeth, std::vector<double> pitch_deg) {
  Scenario sc = table2_scenario();  // the SDOF structure of Table 2, full slot, v_x = 0.02 m/s
  sc.model.tool.teeth = teeth;
  sc.model.tool.pitch = {};
  for (int j = 1; j < teeth; ++j) sc.model.tool.pitch[j] = pitch_deg[j - 1] * kPi / 180.0;
  sc.model.workpiece.x_end = 1.0;  // room for the longer runs (60 revolutions)
  return sc;
}
}  // namespace

// sdm keeps of the past only the displacements in the directions the modes move the tool (x, y)
// where there are more modes than directions: the same spectral radius as with the modal history
// (the same nonzero eigenvalues; 1e-8 relative: the rounding of 60-200 interval products), for
// five modes in x and y at low and full immersion, a helical tool and a variable pitch, at depths
// either side of the limit (the helix and the variable pitch cost most: one speed). Five modes in two directions: 2 rows per delayed sample
// instead of 5.
TEST(Lobes, SdmWithTheDisplacementHistoryIsTheModalOne) {
  Scenario sc = load_scenario(std::string(DEXELMILL_EXAMPLES) + "/modal_xy.toml");
  const double f[] = {600, 660, 1450, 2100, 2900}, k[] = {2e7, 3e7, 4e7, 6e7, 9e7};
  for (int i = 0; i < 5; ++i) sc.model.structure.modes[static_cast<std::size_t>(i)] = {i % 2, f[i], 0.03, k[i]};
  sc.model.structure.mode_count = 5;
#if defined(__SANITIZE_ADDRESS__)
  // Under AddressSanitizer the modal history of the helix and the variable pitch takes minutes.
  for (const char* variant : {"slot", "low immersion"}) {
#else
  for (const char* variant : {"slot", "low immersion", "helix", "variable pitch"}) {
#endif
    Scenario c = sc;
    if (std::string(variant) == "low immersion") c.model.workpiece.y_end = -0.008;  // 10 % up-milling
    if (std::string(variant) == "helix") c.model.tool.helix = 30.0 * M_PI / 180.0;
    if (std::string(variant) == "variable pitch") {
      c.model.tool.pitch = {};
      const double p[] = {0.0, 80.0, 180.0, 260.0};
      for (int j = 1; j < 4; ++j) c.model.tool.pitch[static_cast<std::size_t>(j)] = (p[j] - p[j - 1]) * M_PI / 180.0;
    }
    const StabilityProblem problem = c.straight_cut();
    for (double rpm : {9000.0}) {
      const int m = sdm_default_intervals(problem, rpm);
      for (double depth : {0.5e-3, 6e-3}) {
        const double full = sdm_spectral_radius_with(problem, rpm, depth, m, nullptr, nullptr, false);
        const double reduced = sdm_spectral_radius_with(problem, rpm, depth, m, nullptr, nullptr, true);
        EXPECT_NEAR(reduced, full, 1e-8 * full) << variant << " at " << rpm << " rpm, " << depth << " m";
        EXPECT_EQ(reduced, sdm_spectral_radius(problem, rpm, depth, m)) << "sdm_spectral_radius is the reduced one";
      }
    }
  }
}

// A helical tooth's directional integrals averaged over its continuous lag (the split sdm's, in
// closed form through the second antiderivative) against the midpoint rule over 20000 slices of
// the direct integral (error of the rule: (lag/20000)^2 / 24 of the integrand's curvature, and
// the entry's and exit's kinks, below 1e-9): within 1e-9 rad for slots, low immersion up and down,
// spans across the -pi/pi wrap, lags from 1e-5 to 3 rad and spans up to a turn.
TEST(Lobes, TheHelixLagAverageIsTheSliceSumsLimit) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Engagement engagements[] = {{-M_PI / 2, M_PI / 2, 0.0}, {-M_PI / 2, -1.12, 0.0}, {1.12, M_PI / 2, 0.0}, {-0.3, 1.4, 0.0}};
  double worst = 0.0;
  for (int trial = 0; trial < 400; ++trial) {
    const Engagement e = engagements[trial % 4];
    const double p0 = -12.0 + 24.0 * u(rng), span = (trial % 5 == 0 ? 6.0 : 0.3) * u(rng);
    const double lag = std::pow(10.0, -5.0 + 5.5 * u(rng));
    const directional::TrigIntegrals closed = directional::engaged_lagged(p0, p0 + span, lag, e);
    directional::TrigIntegrals sum;
    constexpr int kSlices = 20000;
    for (int k = 0; k < kSlices; ++k) {
      const double s = (k + 0.5) * lag / kSlices;
      const directional::TrigIntegrals t = directional::engaged(p0 - s, p0 + span - s, e);
      sum.c2 += t.c2 / kSlices;
      sum.s2 += t.s2 / kSlices;
      sum.sc += t.sc / kSlices;
    }
    for (const auto& [a, b] : {std::pair{closed.c2, sum.c2}, std::pair{closed.s2, sum.s2}, std::pair{closed.sc, sum.sc}}) {
      worst = std::max(worst, std::abs(a - b));
      EXPECT_NEAR(a, b, 1e-9) << "p0 " << p0 << " span " << span << " lag " << lag << " entry " << e.entry;
    }
  }
  std::printf("helix lag average: largest difference %.2e rad\n", worst);
}

namespace {
// The depth (m) at which a spectral radius crosses one, bisected in the logarithm to 1e-5 between
// depths where it is below and above one.
template <class Rho>
double crossing(Rho&& rho, double lo, double hi) {
  while (rho(lo) > 1.0) lo *= 0.5;
  while (rho(hi) <= 1.0) hi *= 2.0;
  while (hi / lo > 1.0 + 1e-5) {
    const double mid = std::sqrt(lo * hi);
    (rho(mid) > 1.0 ? hi : lo) = mid;
  }
  return std::sqrt(lo * hi);
}
}  // namespace

// The split form of sdm (src/analysis/sdm.hpp: Strang's splitting of the interval map, applied
// matrix-free inside Arnoldi), which the stability table uses, against the exact form: critical
// depths (the crossing of rho = 1, bisected to 1e-5) on one mode in x (Table 2, slot), five modes
// in x and y at a slot, 10 % immersion, a 30 deg helix and a variable pitch, and the aluminium
// finishing pass's 800 Hz mode at 5 % immersion, at speeds from the lobes' flanks to their peaks.
// The splitting's error is of the second order in the interval, as the discretisation's own
// (tooth period / m): within 0.3 %, the converged default's own resolution error
// (Lobes.SdmDefaultResolutionIsConverged) and a tenth of the table's 0.5 % search.
TEST(Lobes, SplitSdmAgreesWithTheExactOne) {
  struct Case {
    std::string name;
    Scenario sc;
    std::vector<double> rpms;
  };
  std::vector<Case> cases;
  cases.push_back({"table 2", table2_scenario(), {300.0, 600.0, 900.0}});
  Scenario five = load_scenario(std::string(DEXELMILL_EXAMPLES) + "/modal_xy.toml");
  const double f[] = {600, 660, 1450, 2100, 2900}, k[] = {2e7, 3e7, 4e7, 6e7, 9e7};
  for (int i = 0; i < 5; ++i) five.model.structure.modes[static_cast<std::size_t>(i)] = {i % 2, f[i], 0.03, k[i]};
  five.model.structure.mode_count = 5;
  cases.push_back({"five modes, slot", five, {6000.0, 9000.0}});
  Scenario low = five;
  low.model.workpiece.y_end = -0.008;  // 10 % up-milling
  cases.push_back({"five modes, 10 %", low, {9000.0}});
#if !defined(__SANITIZE_ADDRESS__)  // the exact form's helix and variable pitch take minutes there
  Scenario helix = five;
  helix.model.tool.helix = 30.0 * M_PI / 180.0;
  cases.push_back({"five modes, helix", helix, {9000.0}});
  Scenario low_helix = low;  // where the lag matters: 10 % immersion, 45 deg
  low_helix.model.tool.helix = 45.0 * M_PI / 180.0;
  cases.push_back({"five modes, 10 %, helix 45 deg", low_helix, {9000.0, 12000.0}});
  Scenario vp = five;
  vp.model.tool.pitch = {};
  const double p[] = {0.0, 80.0, 180.0, 260.0};
  for (int j = 1; j < 4; ++j) vp.model.tool.pitch[static_cast<std::size_t>(j)] = (p[j] - p[j - 1]) * M_PI / 180.0;
  cases.push_back({"five modes, variable pitch", vp, {9000.0}});
#endif
  cases.push_back({"finishing pass", load_scenario(std::string(DEXELMILL_EXAMPLES) + "/finishing_pass.toml"), {6000.0, 7000.0, 12000.0}});
  double worst = 0.0;
  for (const Case& c : cases) {
    const StabilityProblem problem = c.sc.straight_cut();
    for (double rpm : c.rpms) {
      const int m = sdm_default_intervals(problem, rpm);
      const double exact = crossing([&](double a) { return sdm_spectral_radius(problem, rpm, a, m); }, 1e-3, 4e-3);
      const double split = crossing([&](double a) { return sdm_split_spectral_radius(problem, rpm, a, m); }, 1e-3, 4e-3);
      const double err = split / exact - 1.0;
      worst = std::max(worst, std::abs(err));
      std::printf("split sdm, %s at %g rev/min: %.4f mm, exact %.4f mm (%+.3f %%)\n", c.name.c_str(), rpm, split * 1e3,
                  exact * 1e3, 100.0 * err);
      EXPECT_NEAR(split, exact, 0.003 * exact) << c.name << " at " << rpm << " rev/min";
      // Its Arnoldi (a residual of 1e-7, lean checks, restarts) against all eigenvalues of the
      // same monodromy formed column by column, at the critical depth: within 1e-6 (the residual
      // times the eigenvector's condition, of order 10 for these matrices).
      sdm::SplitMonodromy z(problem, rpm, m, engagement_of(problem));
      const std::complex<double> arnoldi = z.dominant(split);
      const std::complex<double> qr = largest_of(z.matrix(split).eigenvalues());
      EXPECT_NEAR(std::abs(arnoldi), std::abs(qr), 1e-6 * std::abs(qr)) << c.name << " at " << rpm << " rev/min";
    }
  }
  std::printf("split sdm: largest difference %.3f %%\n", 100.0 * worst);
}

TEST(Lobes, ZoaRefusesVariablePitch) {
  const Scenario sc = variable_pitch(4, {70, 110, 70});
  EXPECT_THROW(lobes_zoa(sc, {400.0}), ConfigError);
}

// sdm says where its intervals sample the highest mode too coarsely for its stated accuracy: fewer
// than 16.6 samples a period (about 1 % on the critical depth, sdm_resolution_note's measurement),
// the limit speed from the samples' definition m rpm N / (60 f) at the default's cap of 200.
TEST(Lobes, SdmSaysWhereItsIntervalsDoNotResolveTheHighestMode) {
  Scenario sc = table2_scenario();  // one 80 Hz mode, N 10: 60 intervals per mode period everywhere
  EXPECT_EQ(sdm_resolution_note(sc.straight_cut(), 100.0, 5000.0), "");
  sc.model.structure.kind = StructureKind::modal;
  sc.model.structure.mode_count = 2;
  sc.model.structure.modes[0] = {0, 300.0, 0.03, 5e7};
  sc.model.structure.modes[1] = {1, 2850.0, 0.03, 5e7};
  sc.model.tool.teeth = 4;
  const double limit = 16.6 * 60.0 * 2850.0 / (200.0 * 4);  // 3547.9 rev/min
  const std::string note = sdm_resolution_note(sc.straight_cut(), 500.0, 15000.0);
  EXPECT_NE(note.find(fmt::format("below {:.0f} rev/min", limit)), std::string::npos) << note;
  EXPECT_NE(note.find("2850 Hz"), std::string::npos) << note;
  EXPECT_EQ(sdm_resolution_note(sc.straight_cut(), limit + 1.0, 15000.0), "");
  EXPECT_NE(sdm_resolution_note(sc.straight_cut(), 500.0, 1000.0).find("at every speed of [500, 1000]"), std::string::npos);
  // Given intervals: 800 resolve it from a quarter of that speed.
  EXPECT_EQ(sdm_resolution_note(sc.straight_cut(), limit / 4.0 + 1.0, 15000.0, 800), "");
}

// A pitch pattern that repeats within the revolution (70/110/70/110 deg: every two teeth) is
// periodic in that repeat: sdm takes it as its period (half the intervals of a revolution, the teeth
// 0, 2 and 1, 3 sharing their delays), and its multiplier squared is the revolution's. The
// reference: the same cutter with the third pitch 1e-7 deg wider, no longer repeating, so sdm takes
// the revolution, at the same interval length. 1e-6: the 1e-7 deg (2e-9 rad, ~1e-6 of an interval's
// turn) moves the delayed samples' interpolation weights by about that much (measured: 1.6e-8 at
// most); the exact and the split form alike.
TEST(Lobes, ARepeatingPitchPatternIsPeriodicInItsRepeat) {
  const Scenario repeating = variable_pitch(4, {70, 110, 70});
  const Scenario revolution = variable_pitch(4, {70, 110, 70 + 1e-7});
  EXPECT_EQ(sdm::teeth_per_period(repeating.model.tool), 2);
  EXPECT_EQ(sdm::teeth_per_period(revolution.model.tool), 4);
  EXPECT_EQ(sdm::teeth_per_period(variable_pitch(6, {50, 70, 60, 50, 70}).model.tool), 3);
  EXPECT_EQ(sdm::teeth_per_period(variable_pitch(3, {100, 120}).model.tool), 3);
  const Tool tool = Tool::compile(repeating.model.tool);
  const sdm::Timing half = sdm::timing(repeating.straight_cut(), tool, 600.0, 40);
  EXPECT_EQ(half.intervals, 80);
  ASSERT_EQ(half.groups.size(), 2u);
  EXPECT_EQ(half.groups[0].teeth, (std::vector<int>{0, 2}));
  for (const double rpm : {400.0, 1000.0}) {
    for (const double depth : {0.02, 0.04}) {
      const double rho_half = sdm_spectral_radius(repeating.straight_cut(), rpm, depth, 40);
      const double rho_rev = sdm_spectral_radius(revolution.straight_cut(), rpm, depth, 40);
      EXPECT_NEAR(rho_half * rho_half, rho_rev, 1e-6 * rho_rev) << rpm << " rpm, " << depth << " m";
      const double split_half = sdm_split_spectral_radius(repeating.straight_cut(), rpm, depth, 40);
      const double split_rev = sdm_split_spectral_radius(revolution.straight_cut(), rpm, depth, 40);
      EXPECT_NEAR(split_half * split_half, split_rev, 1e-6 * split_rev) << rpm << " rpm, " << depth << " m";
    }
  }
}

TEST(Lobes, SdmWithOneDelayPerToothAgreesWithTheTimeDomainForVariablePitch) {
  struct Case {
    int teeth;
    std::vector<double> pitch;
    std::vector<double> rpms;
  };
  // Speeds where the stable cut keeps every tooth in contact (linear theory holds; at depths
  // above ~110 mm the forced vibration alone lifts teeth out of the cut and the limit becomes
  // a nonlinear one that no linear method predicts). 400 rpm for the four teeth is the
  // near-synchronous case (chatter 1.5 rad/s off the 13th spindle harmonic) where the dexel model
  // settles above sdm's limit into a small steady chatter (7.7-17 % of the deflection, 6 um): a
  // limit cycle, chatter in the verdict (issue 27 item 5; before, called stable, the time domain
  // said 42.4 mm against sdm's 35.3 mm). The linear delay equation integrated directly agrees
  // with sdm there (python test test_sdm_for_a_variable_pitch_is_the_delay_equation_integrated_directly).
  const Case cases[] = {{4, {70, 110, 70}, {250, 400, 500, 625}}, {3, {100, 120}, {250, 500, 1000}}};
  for (const Case& c : cases) {
    const Scenario sc = variable_pitch(c.teeth, c.pitch);
    LobeOptions opt;
    opt.rpms = c.rpms;
    opt.jobs = 2;
    const auto sdm = lobes_sdm(sc, opt);
    const auto td = lobes_time_domain(sc, opt);
    for (std::size_t i = 0; i < c.rpms.size(); ++i) {
      // 3 %: the bound; sdm is converged to 0.3 %, both bisections stop at 0.4 %.
      EXPECT_NEAR(td[i].critical_depth_m, sdm[i].critical_depth_m, 0.03 * sdm[i].critical_depth_m)
          << c.teeth << " teeth at " << c.rpms[i] << " rpm";
    }
  }
  // What variable pitch is for: near the speed where the two delays put the chatter out of phase
  // (a 40 deg pitch difference at ~530 rad/s: 40/360 * 60/rpm * 530 = pi at about 1100 rpm) the
  // limit of the same four teeth is more than doubled (sdm: 75 mm uniform, 167 mm variable at
  // 1000 rpm).
  Scenario uniform = variable_pitch(4, {90, 90, 90});
  uniform.model.tool.pitch = {};
  LobeOptions at1000;
  at1000.rpms = {1000.0};
  const double a_uniform = lobes_sdm(uniform, at1000)[0].critical_depth_m;
  const double a_variable = lobes_sdm(variable_pitch(4, {70, 110, 70}), at1000)[0].critical_depth_m;
  EXPECT_GT(a_variable, 1.5 * a_uniform);
}

namespace dexelmill {

// The spectral radius sdm decides stability with is Arnoldi's largest Ritz value
// (src/analysis/dominant_eigenvalue.hpp). Against all eigenvalues (Eigen's QR) on matrices with a
// monodromy's kind of spectrum, made non-normal by a random similarity: a complex pair of modulus
// r in [0.8, 1.2], a second pair within 1e-3..1e-6 of that modulus below it (the closest case for
// the method), a real multiplier of 0.7 and a cluster within 0.3 of zero; n from 25 to 385. The
// modulus within 1e-8 of QR's (the residual asked for is 1e-10; the similarity's condition
// number, below some 10^2 here, scales the difference) and the same angle within 1e-6 rad.
TEST(Lobes, ArnoldiFindsTheLargestEigenvalueAsQrDoes) {
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);
  int by_arnoldi = 0;
  Eigen::Index max_steps = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const int n = 25 + 15 * trial;
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(n, n);
    const double r = 0.8 + 0.4 * pos(rng), th = 0.1 + 3.0 * pos(rng);
    const double r2 = r * (1.0 - std::pow(10.0, -3.0 - 3.0 * pos(rng))), th2 = 0.1 + 3.0 * pos(rng);
    const auto pair = [&](int at, double m, double a) {
      B(at, at) = m * std::cos(a);
      B(at, at + 1) = -m * std::sin(a);
      B(at + 1, at) = m * std::sin(a);
      B(at + 1, at + 1) = m * std::cos(a);
    };
    pair(0, r, th);
    pair(2, r2, th2);
    B(4, 4) = 0.7;
    for (int i = 5; i < n; ++i) {
      B(i, i) = 0.3 * u(rng);
      for (int j = i + 1; j < std::min(n, i + 3); ++j) B(i, j) = 0.2 * u(rng);
    }
    Eigen::MatrixXd S = Eigen::MatrixXd::Identity(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) S(i, j) += 0.3 * u(rng) / std::sqrt(static_cast<double>(n));
    const Eigen::MatrixXd Z = S * B * S.inverse();
    const std::complex<double> qr = analysis::largest_of(Z.eigenvalues());
    Eigen::Index steps = 0;
    const std::complex<double> ar = analysis::dominant_eigenvalue(Z, &steps);
    if (steps > 0) ++by_arnoldi;
    max_steps = std::max(max_steps, steps);
    EXPECT_NEAR(std::abs(ar), std::abs(qr), 1e-8 * std::abs(qr)) << "n = " << n << ", r = " << r << ", r2 = " << r2;
    EXPECT_NEAR(std::abs(std::arg(ar)), std::abs(std::arg(qr)), 1e-6) << "n = " << n;
    EXPECT_NEAR(std::abs(ar), r, 1e-8 * r) << "n = " << n;  // the pair put there
  }
  // The method itself answered (not its fallback to QR) in most trials.
  std::printf("Arnoldi converged in %d of 24 matrices, at most %ld steps\n", by_arnoldi, static_cast<long>(max_steps));
  EXPECT_GE(by_arnoldi, 20);
}

}  // namespace dexelmill
