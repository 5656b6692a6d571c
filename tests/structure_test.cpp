// The structure stage against closed forms: step response, free vibration frequency and decay,
// static deflection, the lag of absolute damping, stability of both integrators, modal sums.
#include <gtest/gtest.h>

#include <cmath>

#include "dexelmill/model.hpp"
#include "dexelmill/structure.hpp"

using namespace dexelmill;

namespace {
StructureParams sdof(Integrator integrator, ForceHold hold = ForceHold::zero_order) {
  StructureParams p;
  p.kind = StructureKind::sdof_x;
  p.omega0 = 500.0;
  p.damping = 0.1;
  p.stiffness = 1e7;
  p.integrator = integrator;
  p.force_hold = hold;
  return p;
}

// Closed-form step response of x'' + 2 z w x' + w^2 x = w^2 u for a unit step of u at t = 0.
double step_response(double t, double w, double z) {
  const double wd = w * std::sqrt(1.0 - z * z);
  return 1.0 - std::exp(-z * w * t) * (std::cos(wd * t) + z / std::sqrt(1.0 - z * z) * std::sin(wd * t));
}
}  // namespace

TEST(Structure, ExactIntegratorIsExactForAHeldInput) {
  // Zero-order hold is exact for a step command: rounding only, accumulated over 2000 steps
  // (1e-10 of the step).
  Structure s;
  const double dt = 2e-4;
  s.setup(sdof(Integrator::exact), dt, 1);
  s.reset({0.0, 0.0});
  for (int n = 1; n <= 2000; ++n) {
    s.advance({1e-3, 0.0}, {}, 1);
    ASSERT_NEAR(s.position({1e-3, 0.0}).x, 1e-3 * step_response(n * dt, 500.0, 0.1), 1e-13) << n;
  }
}

TEST(Structure, DoubleShotFrequencyAndDecayMatchTheOscillator) {
  // Eq. (19) at w dt = 0.1: the damped period 2 pi / wd within 0.5 % and the decay over one period
  // exp(-2 pi z / sqrt(1 - z^2)) within 2 % (second-order scheme, errors ~ (w dt)^2).
  Structure s;
  const double dt = 2e-4, w = 500.0, z = 0.1;
  s.setup(sdof(Integrator::double_shot), dt, 1);
  s.reset({0.0, 0.0});
  std::vector<double> peaks_t, peaks_x;
  double prev2 = 0.0, prev1 = 0.0;
  for (int n = 1; n <= 20000; ++n) {
    s.advance({1e-3, 0.0}, {}, 1);
    const double x = s.position({1e-3, 0.0}).x - 1e-3;
    if (n > 2 && prev1 > prev2 && prev1 > x && prev1 > 0) {
      peaks_t.push_back((n - 1) * dt);
      peaks_x.push_back(prev1);
    }
    prev2 = prev1;
    prev1 = x;
  }
  ASSERT_GE(peaks_t.size(), 3u);
  const double wd = w * std::sqrt(1.0 - z * z);
  EXPECT_NEAR(peaks_t[1] - peaks_t[0], 2.0 * M_PI / wd, 0.005 * 2.0 * M_PI / wd);
  const double decay = std::exp(-2.0 * M_PI * z / std::sqrt(1.0 - z * z));
  EXPECT_NEAR(peaks_x[1] / peaks_x[0], decay, 0.02 * decay);
}

TEST(Structure, StaticDeflectionIsForceOverStiffness) {
  for (Integrator integ : {Integrator::exact, Integrator::double_shot}) {
    Structure s;
    s.setup(sdof(integ), 2e-4, 1);
    s.reset({0.0, 0.0});
    for (int n = 0; n < 20000; ++n) s.advance({0.0, 0.0}, {-300.0, 0.0}, 1);  // 4 s, 100 time constants
    EXPECT_NEAR(s.position({0.0, 0.0}).x, -300.0 / 1e7, 1e-12) << to_string(integ);
  }
}

TEST(Structure, AbsoluteDampingLagsAMovingCommand) {
  // docs/paper-notes.md item 8: at feed v the paper's oscillator lags by 2 D v / w0 = 8 um (Table 2);
  // relative damping does not lag. Settled after 0.5 s (25 time constants), to 1 nm.
  for (DampingReference ref : {DampingReference::absolute, DampingReference::relative}) {
    StructureParams p = sdof(Integrator::exact, ForceHold::first_order);
    p.damping_reference = ref;
    Structure s;
    const double dt = 2e-4, v = 0.02;
    s.setup(p, dt, 1);
    s.reset({0.0, 0.0});
    double u = 0.0;
    for (int n = 0; n < 2500; ++n) s.advance({u += v * dt, 0.0}, {}, 1);
    const double lag = u + v * dt - s.position({u + v * dt, 0.0}).x;
    const double expected = ref == DampingReference::absolute ? 2.0 * 0.1 * v / 500.0 : 0.0;
    EXPECT_NEAR(lag, expected, 1e-9) << (ref == DampingReference::absolute ? "absolute" : "relative");
  }
}

TEST(Structure, DoubleShotStabilityLimit) {
  // Undamped, each half step is symplectic Euler with h = dt / 2: stable iff w h <= 2, w dt <= 4.
  EXPECT_NEAR(double_shot_stability_limit(0.0), 4.0, 1e-9);
  EXPECT_LE(double_shot_spectral_radius(3.9, 0.0), 1.0 + 1e-12);
  EXPECT_GT(double_shot_spectral_radius(4.1, 0.0), 1.0);
  const double limit = double_shot_stability_limit(0.1);
  EXPECT_GT(double_shot_spectral_radius(limit * 1.01, 0.1), 1.0);
  EXPECT_LE(double_shot_spectral_radius(limit * 0.99, 0.1), 1.0);
}

TEST(Structure, ExactIntegratorStaysStableWhereDoubleShotIsRefused) {
  // A 2 kHz spindle mode at 1 ms: w dt = 12.6, far past the explicit limit.
  Model m;
  m.dt = 1e-3;
  m.structure = sdof(Integrator::double_shot);
  m.structure.omega0 = 2.0 * M_PI * 2000.0;
  try {
    m.validate();
    FAIL() << "double-shot accepted at w dt = 12.6";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("double-shot\" is unstable"), std::string::npos) << msg;
    EXPECT_NE(msg.find("structure.integrator = \"exact\""), std::string::npos) << msg;
  }
  m.structure.integrator = Integrator::exact;
  EXPECT_NO_THROW(m.validate());
  Structure s;
  s.setup(m.structure, m.dt, 1);
  s.reset({0.0, 0.0});
  for (int n = 0; n < 1000; ++n) s.advance({1e-3, 0.0}, {}, 1);
  EXPECT_NEAR(s.position({1e-3, 0.0}).x, 1e-3, 1e-12);  // settled at the command, no blow-up
}

TEST(Structure, ModalModesSumPerDirection) {
  StructureParams p;
  p.kind = StructureKind::modal;
  p.mode_count = 3;
  p.modes[0] = {0, 800.0, 0.03, 2e7};
  p.modes[1] = {0, 1500.0, 0.05, 5e7};
  p.modes[2] = {1, 900.0, 0.04, 3e7};
  Structure s;
  s.setup(p, 1e-4, 1);
  const Vec2 u{0.05, -0.01};
  s.reset(u);
  for (int n = 0; n < 40000; ++n) s.advance(u, {100.0, -60.0}, 1);
  const Vec2 x = s.position(u);
  EXPECT_NEAR(x.x - u.x, 100.0 / 2e7 + 100.0 / 5e7, 1e-13);  // static: sum of F / k_i
  EXPECT_NEAR(x.y - u.y, -60.0 / 3e7, 1e-13);
}

TEST(Structure, ModelRefusesBadStructureParameters) {
  Model m;
  m.structure = sdof(Integrator::exact);
  m.structure.damping = -0.1;
  EXPECT_THROW(m.validate(), ConfigError);
  m.structure = sdof(Integrator::double_shot, ForceHold::first_order);
  EXPECT_THROW(m.validate(), ConfigError);
  m.structure = StructureParams{};
  m.structure.kind = StructureKind::modal;  // no modes
  EXPECT_THROW(m.validate(), ConfigError);
}

// A force that set in within the step just taken (a tooth entering the material): its exact
// response added at the step's end (add_force_since), then held without the first-order hold's
// slope (`jump`). Against the closed-form step response of the mode from the moment the force set
// in, under-, critically and over-damped, and a slow mode (its Taylor branch). Rounding only
// (measured 1.8e-9 of the static deflection at most over 400 steps, bound 1e-8); without the jump
// kept out of the slope the first-order hold ramps the force to twice its height over the next
// step (an error above 1e-4 of the static deflection, asserted for the three fast modes).
TEST(Structure, AForceThatSetInWithinTheStepIsResolved) {
  const auto response = [](double t, double w, double z) {  // unit static deflection
    if (z < 1.0) {
      const double wd = w * std::sqrt(1.0 - z * z);
      return 1.0 - std::exp(-z * w * t) * (std::cos(wd * t) + z * w / wd * std::sin(wd * t));
    }
    if (z == 1.0) return 1.0 - std::exp(-w * t) * (1.0 + w * t);
    const double q = w * std::sqrt(z * z - 1.0), r1 = -z * w + q, r2 = -z * w - q;
    return 1.0 + (r2 * std::exp(r1 * t) - r1 * std::exp(r2 * t)) / (r1 - r2);
  };
  struct Case {
    double hz, zeta;
  };
  for (const Case c : {Case{922.0, 0.011}, Case{500.0, 1.0}, Case{300.0, 2.0}, Case{0.5, 0.05}}) {
    StructureParams p;
    p.kind = StructureKind::modal;
    p.mode_count = 1;
    p.modes[0] = {0, c.hz, c.zeta, 1e6};
    const double h = 5e-6, tau = 0.3 * h, force = 100.0, w = 2.0 * M_PI * c.hz;
    for (bool keep_out : {true, false}) {
      Structure s;
      s.setup(p, h, 1);
      s.reset({0.0, 0.0});
      s.add_force_since({force, 0.0}, tau);
      double worst = 0.0;
      for (int n = 0; n < 400; ++n) {
        const double x = s.position({0.0, 0.0}).x;
        worst = std::max(worst, std::abs(x - force / 1e6 * response(tau + n * h, w, c.zeta)));
        s.advance({0.0, 0.0}, {force, 0.0}, 1, n == 0 && keep_out ? Vec2{force, 0.0} : Vec2{});
      }
      if (keep_out) {
        EXPECT_LT(worst, 1e-8 * force / 1e6) << c.hz << " Hz, damping " << c.zeta;
      } else if (c.hz > 100.0) {
        EXPECT_GT(worst, 1e-4 * force / 1e6) << c.hz << " Hz: the ramp is seen, " << worst;
      }
    }
  }
}
