// The semi-discretization method's shared pieces and its split, matrix-free form (src/analysis/sdm.hpp).
#include "sdm.hpp"

#include <algorithm>
#include <cmath>

#include <unsupported/Eigen/MatrixFunctions>

#include "directional_matrix.hpp"
#include "dominant_eigenvalue.hpp"
#include "lobe_search.hpp"

namespace dexelmill::analysis::sdm {

using search::kInf;
using search::kPi;

int teeth_per_period(const ToolParams& params) {
  const int n = params.teeth;
  if (params.uniform_pitch() || n <= 1) return 1;
  const Tool tool = Tool::compile(params);
  // The pitch from tooth j to the tooth ahead of it (j + 1; the last closes the circle).
  std::vector<double> pitch(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    pitch[static_cast<std::size_t>(j)] = (j + 1 < n ? tool.angle[j + 1] : tool.angle[0] + 2.0 * kPi) - tool.angle[j];
  }
  for (int s = 1; s < n; ++s) {
    if (n % s != 0) continue;
    bool repeats = true;
    for (int j = 0; j < n && repeats; ++j) {
      repeats = std::abs(pitch[static_cast<std::size_t>(j)] - pitch[static_cast<std::size_t>((j + s) % n)]) <= 1e-9;
    }
    if (repeats) return s;
  }
  return n;
}

Timing timing(const StabilityProblem& sc, const Tool& tool, double rpm, int m) {
  Timing t;
  const int teeth = sc.model.tool.teeth;
  t.omega_spindle = rpm * 2.0 * kPi / 60.0;
  const bool uniform = sc.model.tool.uniform_pitch();
  const double tooth_period = 2.0 * kPi / (t.omega_spindle * teeth);
  if (uniform) {
    t.period = tooth_period;
    t.intervals = m;
    DelayGroup g{tooth_period, {}, 0, 0.0};
    for (int j = 0; j < teeth; ++j) g.teeth.push_back(j);
    t.groups.push_back(g);
  } else {
    // s teeth a period (the pattern's repeat), each the first of its group: j, j + s, ...
    const int s = teeth_per_period(sc.model.tool);
    t.period = s == teeth ? 2.0 * kPi / t.omega_spindle : 2.0 * kPi * s / (t.omega_spindle * teeth);
    t.intervals = m * s;
    for (int j = 0; j < s; ++j) {
      const double ahead = j + 1 < teeth ? tool.angle[j + 1] : tool.angle[0] + 2.0 * kPi;
      DelayGroup g{(ahead - tool.angle[j]) / t.omega_spindle, {}, 0, 0.0};
      for (int k = j; k < teeth; k += s) g.teeth.push_back(k);
      t.groups.push_back(g);
    }
  }
  t.dt = t.period / t.intervals;
  t.history = 1;
  for (DelayGroup& g : t.groups) {
    // The delayed displacement at the middle of interval i: q(t_i + dt/2 - delay) = q(t_i - s dt).
    const double s = g.delay / t.dt - 0.5;
    g.back = static_cast<int>(std::floor(s));
    g.weight = s - g.back;
    t.history = std::max(t.history, g.back + 1);
  }
  return t;
}

Eigen::Matrix2d interval_directional(const StabilityProblem& sc, const Tool& tool, const Engagement& e,
                                     const Timing& timing, const DelayGroup& group, int interval, int slices,
                                     double lag_per_slice) {
  const double w = timing.omega_spindle, dt = timing.dt;
  const double t0 = interval * dt;
  Eigen::Matrix2d h = Eigen::Matrix2d::Zero();
  for (int j : group.teeth) {
    // The tooth's angle from the feed direction; a helical tooth's axial slice k lags it.
    for (int k = 0; k < slices; ++k) {
      const double p0 = w * t0 + tool.angle[j] - e.feed_angle - (k + 0.5) * lag_per_slice;
      h += directional::to_xy(directional::matrix(sc.model.cutting, directional::engaged(p0, p0 + w * dt, e)),
                              e.feed_angle);
    }
  }
  h /= w * dt * slices;  // time average, and the mean over the slices
  return h;
}

double chatter_frequency(const StabilityProblem& sc, const Engagement& e, std::complex<double> mu, double period) {
  // w = +-arg(mu)/tau + 2 pi j / tau, tau the principal period.
  const double tau = period;
  const double base = std::abs(std::arg(mu)) / tau;
  double wmax = 0.0;
  for (const auto& o : search::oscillators(sc.model.structure)) wmax = std::max(wmax, o.omega);
  const auto a0 = mean_directional_matrix(sc.model.cutting, sc.model.tool.teeth, e);
  double best = 0.0, best_re = -kInf;
  for (int j = 0; j < 400; ++j) {
    for (double w : {base + 2.0 * kPi * j / tau, -base + 2.0 * kPi * (j + 1) / tau}) {
      if (w <= 0.0 || w > 4.0 * wmax) continue;
      const Frf g = frf(sc.model.structure, w);
      using cd = std::complex<double>;
      const cd m00 = a0[0][0] * g.xx, m01 = a0[0][1] * g.yy, m10 = a0[1][0] * g.xx, m11 = a0[1][1] * g.yy;
      const cd tr = m00 + m11, disc = std::sqrt(tr * tr * 0.25 - (m00 * m11 - m01 * m10));
      const double re = std::max((tr * 0.5 + disc).real(), (tr * 0.5 - disc).real());
      if (re > best_re) {
        best_re = re;
        best = w;
      }
    }
  }
  return best;
}

SplitMonodromy::SplitMonodromy(const StabilityProblem& sc, double rpm, int m, const Engagement& e)
    : problem_(sc), tool_(Tool::compile(sc.model.tool)), e_(e) {
  timing_ = timing(sc, tool_, rpm, m);
  const auto osc = search::oscillators(sc.model.structure);
  M_ = static_cast<int>(osc.size());
  ny_ = 2 * M_;
  int row[2] = {-1, -1};
  for (const auto& o : osc) {
    if (row[o.direction] < 0) {
      row[o.direction] = D_++;
      xy_of_row_.push_back(o.direction);
    }
  }
  row_x_ = row[0];
  row_y_ = row[1];
  n_ = ny_ + static_cast<Eigen::Index>(timing_.history) * D_;
  const double dt = timing_.dt;
  // The slots: the modes in x first, then those in y, each in the oscillators' order.
  slot_of_row_.assign(osc.size(), 0);
  for (int dir = 0, slot = 0; dir < 2; ++dir) {
    for (std::size_t r = 0; r < osc.size(); ++r) {
      if (osc[r].direction != dir) continue;
      slot_of_row_[r] = slot++;
      if (dir == 0) Mx_ = slot;
    }
  }
  const std::size_t Ms = osc.size();
  for (auto* a : {&gain_, &half_qq_, &half_qv_, &half_vq_, &half_vv_, &full_qq_, &full_qv_, &full_vq_, &full_vv_,
                  &forced_q_, &forced_v_}) {
    a->assign(Ms, 0.0);
  }
  for (std::size_t r = 0; r < Ms; ++r) {
    const auto& o = osc[r];
    const std::size_t p = static_cast<std::size_t>(slot_of_row_[r]);
    gain_[p] = o.omega * o.omega / o.stiffness;
    // One mode's free flow, q'' + 2 zeta w q' + w^2 q = 0, and int_0^dt exp(L s) ds from the
    // exponential of [L I; 0 0] dt (Van Loan).
    Eigen::Matrix2d L;
    L << 0.0, 1.0, -o.omega * o.omega, -2.0 * o.zeta * o.omega;
    const Eigen::Matrix2d half = (L * (0.5 * dt)).exp();
    Eigen::Matrix4d aug = Eigen::Matrix4d::Zero();
    aug.topLeftCorner<2, 2>() = L;
    aug.topRightCorner<2, 2>().setIdentity();
    const Eigen::Matrix4d E = (aug * dt).exp();
    half_qq_[p] = half(0, 0);
    half_qv_[p] = half(0, 1);
    half_vq_[p] = half(1, 0);
    half_vv_[p] = half(1, 1);
    full_qq_[p] = E(0, 0);
    full_qv_[p] = E(0, 1);
    full_vq_[p] = E(1, 0);
    full_vv_[p] = E(1, 1);
    forced_q_[p] = gain_[p] * E(0, 3);
    forced_v_[p] = gain_[p] * E(1, 3);
  }
  const std::size_t intervals = static_cast<std::size_t>(timing_.intervals);
  h_sum_.assign(intervals, Eigen::Matrix2d::Zero());
  h_group_.assign(intervals * timing_.groups.size(), Eigen::Matrix2d::Zero());
  cuts_.assign(intervals, 0);
  group_cuts_.assign(intervals * timing_.groups.size(), 0);
  timeline_.assign((static_cast<std::size_t>(timing_.history) + intervals) * static_cast<std::size_t>(D_), 0.0);
  q_.assign(static_cast<std::size_t>(M_), 0.0);
  v_.assign(static_cast<std::size_t>(M_), 0.0);
}

void SplitMonodromy::set_depth(double depth) {
  depth_ = depth;
  // The directional matrices do not depend on the depth but through a helix's lag, a tooth's
  // axial slices lagging it continuously over [0, depth tan(helix) / r] (the exact form: the
  // mean of sdm_axial_slices slices; the same to their rule's error, a tenth of an interval's
  // turn per slice).
  const double lag = depth * tool_.tan_helix_over_radius;
  if (lag == lag_) return;
  lag_ = lag;
  const std::size_t G = timing_.groups.size();
  const double w = timing_.omega_spindle, dt = timing_.dt;
  for (int i = 0; i < timing_.intervals; ++i) {
    const std::size_t ii = static_cast<std::size_t>(i);
    h_sum_[ii].setZero();
    cuts_[ii] = 0;
    for (std::size_t g = 0; g < G; ++g) {
      directional::TrigIntegrals sum;
      for (int j : timing_.groups[g].teeth) {
        const double p0 = w * (i * dt) + tool_.angle[static_cast<std::size_t>(j)] - e_.feed_angle;
        const directional::TrigIntegrals t = lag > 0.0 ? directional::engaged_lagged(p0, p0 + w * dt, lag, e_)
                                                       : directional::engaged(p0, p0 + w * dt, e_);
        sum.c2 += t.c2;
        sum.s2 += t.s2;
        sum.sc += t.sc;
      }
      const Eigen::Matrix2d h = directional::to_xy(directional::matrix(problem_.model.cutting, sum), e_.feed_angle) / (w * dt);
      h_group_[ii * G + g] = h;
      group_cuts_[ii * G + g] = h.isZero(0.0) ? 0 : 1;
      cuts_[ii] = static_cast<char>(cuts_[ii] | group_cuts_[ii * G + g]);
      h_sum_[ii] += h;
    }
  }
}

void SplitMonodromy::apply(Eigen::Ref<const Eigen::VectorXd> in, Eigen::VectorXd& out) {
  const int M = M_, Mx = Mx_, D = D_, hist = timing_.history, intervals = timing_.intervals;
  const std::size_t G = timing_.groups.size();
  const double dt = timing_.dt, depth = depth_;
  double* q = q_.data();
  double* v = v_.data();
  double* tl = timeline_.data();
  const double* gain = gain_.data();
  const double *hqq = half_qq_.data(), *hqv = half_qv_.data(), *hvq = half_vq_.data(), *hvv = half_vv_.data();
  const double *fqq = full_qq_.data(), *fqv = full_qv_.data(), *fvq = full_vq_.data(), *fvv = full_vv_.data();
  const double *gq = forced_q_.data(), *gv = forced_v_.data();
  // The state [q; q'; w_{-1}; ...; w_{-hist}] in time order on the timeline: sample k at row k - hist.
  for (int r = 0; r < M; ++r) {
    const int p = slot_of_row_[static_cast<std::size_t>(r)];
    q[p] = in(r);
    v[p] = in(M + r);
  }
  for (int k = 1; k <= hist; ++k) {
    for (int r = 0; r < D; ++r) tl[(hist - k) * D + r] = in(ny_ + (k - 1) * D + r);
  }
  // Each pass over the modes of one direction ([b, e): x or y) also sums their displacements, the
  // tool's in that direction, after it.
  const auto flow = [=](const double* qq, const double* qv, const double* vq, const double* vv, int b, int e) {
    double s = 0.0;
#pragma omp simd reduction(+ : s)
    for (int p = b; p < e; ++p) {
      const double qp = qq[p] * q[p] + qv[p] * v[p];
      v[p] = vq[p] * q[p] + vv[p] * v[p];
      q[p] = qp;
      s += qp;
    }
    return s;
  };
  const auto free_flow = [=](int b, int e) { return flow(fqq, fqv, fvq, fvv, b, e); };
  const auto half_flow = [=](int b, int e) { return flow(hqq, hqv, hvq, hvv, b, e); };
  // The kick of the cutting term (k: dt times its force per unit of the modal gain), the second
  // half flow and the delayed terms held over the interval (f: their force per unit gain).
  const auto kick_flow_forced = [=](int b, int e, double k, double f) {
    double s = 0.0;
#pragma omp simd reduction(+ : s)
    for (int p = b; p < e; ++p) {
      const double vk = v[p] + gain[p] * k;
      const double qp = hqq[p] * q[p] + hqv[p] * vk + gq[p] * f;
      v[p] = hvq[p] * q[p] + hvv[p] * vk + gv[p] * f;
      q[p] = qp;
      s += qp;
    }
    return s;
  };
  double sx = 0.0, sy = 0.0;  // the tool's displacement at the interval's start
  for (int p = 0; p < Mx; ++p) sx += q[p];
  for (int p = Mx; p < M; ++p) sy += q[p];
  for (int i = 0; i < intervals; ++i) {
    const std::size_t ii = static_cast<std::size_t>(i);
    double* w = tl + (hist + i) * D;  // this interval's displacement sample w_i = S q_i
    if (row_x_ >= 0) w[row_x_] = sx;
    if (row_y_ >= 0) w[row_y_] = sy;
    if (!cuts_[ii]) {
      sx = free_flow(0, Mx);
      sy = free_flow(Mx, M);
      continue;
    }
    // The delayed terms' force (x, y per unit depth): each group's matrix on its interpolated sample.
    double fx = 0.0, fy = 0.0;
    for (std::size_t g = 0; g < G; ++g) {
      if (!group_cuts_[ii * G + g]) continue;
      const DelayGroup& d = timing_.groups[g];
      const double* a = tl + (hist + i - d.back) * D;
      const double* b = a - D;
      double xy[2] = {0.0, 0.0};
      for (int r = 0; r < D; ++r) xy[xy_of_row_[static_cast<std::size_t>(r)]] = (1.0 - d.weight) * a[r] + d.weight * b[r];
      const Eigen::Matrix2d& h = h_group_[ii * G + g];
      fx += h(0, 0) * xy[0] + h(0, 1) * xy[1];
      fy += h(1, 0) * xy[0] + h(1, 1) * xy[1];
    }
    // exp(L dt/2) (I + C dt) exp(L dt/2): C q'' += R q with R = depth W P^T h P; then
    // + int_0^dt exp(L s) ds [0; -R_g q_delayed].
    const double x = half_flow(0, Mx), y = half_flow(Mx, M);
    const Eigen::Matrix2d& h = h_sum_[ii];
    const double kx = dt * depth * (h(0, 0) * x + h(0, 1) * y), ky = dt * depth * (h(1, 0) * x + h(1, 1) * y);
    sx = kick_flow_forced(0, Mx, kx, -depth * fx);
    sy = kick_flow_forced(Mx, M, ky, -depth * fy);
  }
  for (int r = 0; r < M; ++r) {
    const int p = slot_of_row_[static_cast<std::size_t>(r)];
    out(r) = q[p];
    out(M + r) = v[p];
  }
  for (int k = 1; k <= hist; ++k) {
    for (int r = 0; r < D; ++r) out(ny_ + (k - 1) * D + r) = tl[(hist + intervals - k) * D + r];
  }
}

Eigen::MatrixXd SplitMonodromy::matrix(double depth) {
  set_depth(depth);
  Eigen::MatrixXd Z(n_, n_);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(n_), col(n_);
  for (Eigen::Index j = 0; j < n_; ++j) {
    e(j) = 1.0;
    apply(e, col);
    Z.col(j) = col;
    e(j) = 0.0;
  }
  return Z;
}

std::complex<double> SplitMonodromy::dominant(double depth, Eigen::Index* steps) {
  set_depth(depth);
  // Z's size for Arnoldi's invariant-subspace test: the image of a unit vector (a lower bound).
  Eigen::VectorXd probe = Eigen::VectorXd::Constant(n_, 1.0 / std::sqrt(static_cast<double>(n_))), image(n_);
  apply(probe, image);
  // The table's search needs rho against one to a part in 1e4 (its 0.5 % in depth): a residual
  // of 1e-7 of the Ritz value is far below that (the exact form's 1e-10 costs a third more
  // steps). 16 modes converge within 58 steps above 3000 rev/min; at low speeds, where many
  // multipliers of nearly the same modulus crowd the largest (every mode's lobes are dense),
  // up to 120 (measured at 500-600 rev/min, 2850 Hz the highest mode); two restarts before the
  // fallback to the matrix's eigenvalues, which costs as much as some hundred Arnoldi runs.
  ArnoldiOptions o;
  o.residual = 1e-7;
  o.steps = 120;
  o.restarts = 2;
  o.lean_checks = true;
  return dominant_eigenvalue_of(
      n_, [this](const auto& x, Eigen::VectorXd& y) { apply(x, y); }, image.norm(),
      [this, depth] { return largest_of(matrix(depth).eigenvalues()); }, steps, o);
}

}  // namespace dexelmill::analysis::sdm
