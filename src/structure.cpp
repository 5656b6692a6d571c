#include "dexelmill/structure.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

namespace dexelmill {

const char* to_string(StructureKind kind) noexcept {
  switch (kind) {
    case StructureKind::rigid: return "rigid";
    case StructureKind::sdof_x: return "sdof-x";
    case StructureKind::modal: return "modal";
  }
  return "?";
}

const char* to_string(Integrator integrator) noexcept {
  return integrator == Integrator::exact ? "exact" : "double-shot";
}

namespace {

// One half step of Eq. (19) on (x, v): v' = v + h a(x, v), x' = x + h v'.
Eigen::Matrix2d half_step(double omega, double zeta, double h) {
  Eigen::Matrix2d m;
  const double c = 1.0 - 2.0 * zeta * omega * h;
  m << 1.0 - h * h * omega * omega, h * c,  // x' = (1 - h^2 w^2) x + h c v
      -h * omega * omega, c;                 // v' = -h w^2 x + c v
  return m;
}

}  // namespace

double double_shot_spectral_radius(double omega_dt, double zeta) {
  const Eigen::Matrix2d m = half_step(1.0, zeta, 0.5 * omega_dt);
  const Eigen::Matrix2d full = m * m;
  return full.eigenvalues().cwiseAbs().maxCoeff();
}

double double_shot_stability_limit(double zeta) {
  // The radius grows past 1 at the limit; bisect on w dt in (0, 8].
  double lo = 0.0, hi = 8.0;
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    (double_shot_spectral_radius(mid, zeta) <= 1.0 + 1e-12 ? lo : hi) = mid;
  }
  return lo;
}

Structure::Discrete Structure::discretise(const StructureParams& params, double omega,
                                          double zeta, double h) {
  Discrete d;
  if (params.integrator == Integrator::double_shot) {
    // Eq. (19): two half steps with the input held; the input enters as an acceleration.
    const double hh = 0.5 * h;
    const Eigen::Matrix2d m = half_step(omega, zeta, hh);
    const Eigen::Vector2d b(hh * hh, hh);  // response of one half step to a unit acceleration
    const Eigen::Matrix2d full = m * m;
    const Eigen::Vector2d g = m * b + b;
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 2; ++c) d.phi[r][c] = full(r, c);
      d.g0[r] = g(r);
      d.g1[r] = 0.0;
    }
    return d;
  }
  // Exact: exp of the augmented matrix [[A, B, 0], [0, 0, 1/h], [0, 0, 0]] over h gives
  // [Phi, Gamma0, Gamma1]: the responses to a held input and to a unit ramp across the step.
  Eigen::Matrix4d a = Eigen::Matrix4d::Zero();
  a(0, 1) = 1.0;
  a(1, 0) = -omega * omega;
  a(1, 1) = -2.0 * zeta * omega;
  a(1, 2) = 1.0;
  a(2, 3) = 1.0 / h;
  const Eigen::Matrix4d e = (a * h).exp();
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) d.phi[r][c] = e(r, c);
    d.g0[r] = e(r, 2);
    d.g1[r] = params.force_hold == ForceHold::first_order ? e(r, 3) : 0.0;
  }
  return d;
}

void Structure::setup(const StructureParams& params, double cycle, int max_steps_per_cycle) {
  params_ = params;
  cycle_ = cycle;
  max_steps_ = max_steps_per_cycle;
  count_ = 0;
  auto add = [&](int direction, double omega, double zeta, double stiffness) {
    Oscillator o;
    o.direction = direction;
    o.omega = omega;
    o.zeta = zeta;
    o.stiffness = stiffness;
    osc_[count_++] = o;
  };
  if (params.kind == StructureKind::sdof_x) {
    add(0, params.omega0, params.damping, params.stiffness);
  } else if (params.kind == StructureKind::modal) {
    for (int i = 0; i < params.mode_count; ++i) {
      const Mode& m = params.modes[i];
      add(m.direction, 2.0 * std::numbers::pi * m.frequency_hz, m.damping, m.stiffness);
    }
  }
  table_.assign(static_cast<std::size_t>(max_steps_) * count_, Discrete{});
  for (int n = 1; n <= max_steps_; ++n) {
    for (int i = 0; i < count_; ++i) {
      table_[(n - 1) * count_ + i] = discretise(params, osc_[i].omega, osc_[i].zeta, cycle / n);
    }
  }
}

double Structure::force_input(const Oscillator& o, Vec2 force) noexcept {
  return o.omega * o.omega * (o.direction == 0 ? force.x : force.y) / o.stiffness;
}

double Structure::input(const Oscillator& o, Vec2 u, Vec2 force) const noexcept {
  const double w2 = o.omega * o.omega;
  const double wf = force_input(o, force);
  if (params_.kind == StructureKind::sdof_x) {
    double w = w2 * u.x + wf;
    if (params_.damping_reference == DampingReference::relative) w += 2.0 * o.zeta * o.omega * s_.u_dot.x;
    return w;
  }
  return wf - (o.direction == 0 ? s_.u_ddot.x : s_.u_ddot.y);
}

void Structure::reset(Vec2 u) noexcept {
  s_.u_prev = u;
  s_.u_dot = {};
  s_.u_ddot = {};
  for (int i = 0; i < count_; ++i) {
    OscillatorState& z = s_.osc[i];
    z.x = params_.kind == StructureKind::sdof_x ? u.x : 0.0;
    z.v = 0.0;
    z.w_prev = input(osc_[i], u, {});
  }
}

void Structure::mirror_y() noexcept {
  s_.u_prev.y = -s_.u_prev.y;
  s_.u_dot.y = -s_.u_dot.y;
  s_.u_ddot.y = -s_.u_ddot.y;
  for (int i = 0; i < count_; ++i) {
    if (osc_[i].direction != 1) continue;
    OscillatorState& z = s_.osc[i];
    z.x = -z.x;
    z.v = -z.v;
    z.w_prev = -z.w_prev;
  }
}

Vec2 Structure::combine(Vec2 base, double OscillatorState::*field) const noexcept {
  if (params_.kind == StructureKind::sdof_x) return {s_.osc[0].*field, base.y};  // absolute x
  for (int i = 0; i < count_; ++i) (osc_[i].direction == 0 ? base.x : base.y) += s_.osc[i].*field;
  return base;  // rigid: no oscillators
}

Vec2 Structure::position(Vec2 u) const noexcept { return combine(u, &OscillatorState::x); }

Vec2 Structure::velocity() const noexcept { return combine(s_.u_dot, &OscillatorState::v); }

namespace {

// Response at tau of x'' + 2 zeta omega x' + omega^2 x = 1 from rest: position and velocity.
void unit_step_response(double omega, double zeta, double tau, double* x, double* v) noexcept {
  const double a = zeta * omega;
  if (omega * tau * (1.0 + zeta) < 1e-2) {
    // Taylor series (the closed form cancels to nothing here); the first neglected term is
    // (2 a tau)^4 / 720 of the result at most, below 1e-8.
    const double t2 = tau * tau, t3 = t2 * tau, t4 = t3 * tau, t5 = t4 * tau;
    const double d4 = 4.0 * a * a - omega * omega, d5 = -8.0 * a * a * a + 4.0 * a * omega * omega;
    *x = t2 / 2.0 - a * t3 / 3.0 + d4 * t4 / 24.0 + d5 * t5 / 120.0;
    *v = tau - a * t2 + d4 * t3 / 6.0 + d5 * t4 / 24.0;
    return;
  }
  // x = (1 - e (C + a S)) / omega^2, v = e S with e = exp(-a tau) and, for lambda = omega^2
  // (1 - zeta^2), S = sin(sqrt(lambda) tau) / sqrt(lambda), C = cos(sqrt(lambda) tau) (sinh and
  // cosh when overdamped; S = tau, C = 1 at critical damping).
  const double lambda = omega * omega * (1.0 - zeta * zeta);
  double s = tau, c = 1.0;
  if (std::abs(lambda) * tau * tau < 1e-8) {
    s = tau * (1.0 - lambda * tau * tau / 6.0);
    c = 1.0 - lambda * tau * tau / 2.0;
  } else if (lambda > 0.0) {
    const double wd = std::sqrt(lambda);
    s = std::sin(wd * tau) / wd;
    c = std::cos(wd * tau);
  } else {
    const double wh = std::sqrt(-lambda);
    s = std::sinh(wh * tau) / wh;
    c = std::cosh(wh * tau);
  }
  const double e = std::exp(-a * tau);
  *x = (1.0 - e * (c + a * s)) / (omega * omega);
  *v = e * s;
}

}  // namespace

void Structure::add_force_since(Vec2 force, double tau) noexcept {
  if (!(tau > 0.0)) return;
  for (int i = 0; i < count_; ++i) {
    const Oscillator& o = osc_[i];
    OscillatorState& z = s_.osc[i];
    const double w = force_input(o, force);
    double x = 0.0, v = 0.0;
    unit_step_response(o.omega, o.zeta, tau, &x, &v);
    z.x += w * x;
    z.v += w * v;
  }
}

void Structure::advance(Vec2 u, Vec2 force, int n, Vec2 jump) noexcept {
  n = n < 1 ? 1 : (n > max_steps_ ? max_steps_ : n);  // callers pass 1 .. max: guard only
  const double inv_h = n / cycle_;
  const Vec2 u_dot = inv_h * (u - s_.u_prev);
  s_.u_ddot = inv_h * (u_dot - s_.u_dot);
  s_.u_dot = u_dot;
  s_.u_prev = u;
  const Discrete* d = count_ > 0 ? &table_[static_cast<std::size_t>(n - 1) * count_] : nullptr;
  for (int i = 0; i < count_; ++i) {
    const Oscillator& o = osc_[i];
    OscillatorState& z = s_.osc[i];
    const Discrete& m = d[i];
    const double w = input(o, u, force);
    const double dw = w - z.w_prev - force_input(o, jump);
    const double x = m.phi[0][0] * z.x + m.phi[0][1] * z.v + m.g0[0] * w + m.g1[0] * dw;
    const double v = m.phi[1][0] * z.x + m.phi[1][1] * z.v + m.g0[1] * w + m.g1[1] * dw;
    z.x = x;
    z.v = v;
    z.w_prev = w;
  }
}

}  // namespace dexelmill
