// The frequency-domain stability solvers (zoa, sdm) and the chatter control's stability table,
// on a StabilityProblem (include/dexelmill/analysis/stability.hpp).
#include "dexelmill/analysis/stability.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <Eigen/Dense>
#include <fmt/format.h>
#include <limits>
#include <unsupported/Eigen/MatrixFunctions>

#include "directional_matrix.hpp"
#include "dominant_eigenvalue.hpp"
#include "sdm.hpp"
#include "lobe_search.hpp"

namespace dexelmill::analysis {

using namespace search;

namespace {

using cd = std::complex<double>;
using directional::integrate;
using directional::to_xy;

}  // namespace

Engagement engagement_of(const StabilityProblem& sc) {
  if (sc.feed <= 0.0) throw ConfigError("stability lobes need a cut that moves: path.feed > 0");
  const double r = sc.model.tool.radius;
  // In the simulator's frame: mirrored at y = 0 for a clockwise spindle (Model::clockwise), where
  // the same cut turns counter-clockwise; stability is the same in both frames.
  const double m = sc.model.clockwise ? -1.0 : 1.0;
  const WorkpieceParams& w = sc.model.workpiece;
  Outline o = w.shape();
  if (m < 0.0) o = o.mirrored_y();
  const double angle = m * sc.feed_direction;
  const Vec2 dir{std::cos(angle), std::sin(angle)};
  const Vec2 side{-dir.y, dir.x};
  const Vec2 start{sc.start.x, m * sc.start.y};
  const auto misses = [&] {
    return ConfigError(fmt::format("the path from [{}, {}] m at {} deg misses the workpiece with tool radius {} m",
                                   sc.start.x, sc.start.y, sc.feed_direction * 180.0 / kPi, r));
  };
  // Half-way along the chord of the widest line of the band through the material.
  double s_mid = 0.0, widest = -1.0;
  for (int k = 0; k <= 64; ++k) {
    const double off = r * (2.0 * k / 64.0 - 1.0);
    const std::vector<double> c = crossings_along(o, start + off * side, dir);
    for (std::size_t i = 0; i + 1 < c.size(); i += 2) {
      if (c[i + 1] - c[i] > widest) {
        widest = c[i + 1] - c[i];
        s_mid = 0.5 * (c[i] + c[i + 1]);
      }
    }
  }
  if (widest <= 0.0) throw misses();
  // Across the path there: the material's pieces, in units of the radius.
  const std::vector<double> c = crossings_along(o, start + s_mid * dir, side);
  double lo = 2.0, hi = -2.0;
  int bands = 0;
  for (std::size_t i = 0; i + 1 < c.size(); i += 2) {
    const double a = std::max(c[i] / r, -1.0), b = std::min(c[i + 1] / r, 1.0);
    if (b <= a) continue;
    ++bands;
    lo = a;
    hi = b;
  }
  if (bands == 0) throw misses();
  if (bands > 1) {
    throw ConfigError(fmt::format(
        "stability lobes need one band of material across the tool's path; the path at {} deg meets {} "
        "(a wall, a hole) half-way through the workpiece",
        sc.feed_direction * 180.0 / kPi, bands));
  }
  return {std::asin(std::clamp(lo, -1.0, 1.0)), std::asin(std::clamp(hi, -1.0, 1.0)), angle};
}

Frf frf(const StructureParams& s, double omega) {
  Frf g{0.0, 0.0};
  for (const Oscillator& o : oscillators(s)) {
    const double r = omega / o.omega;
    const cd h = (1.0 / o.stiffness) / cd(1.0 - r * r, 2.0 * o.zeta * r);
    (o.direction == 0 ? g.xx : g.yy) += h;
  }
  return g;
}

std::array<std::array<double, 2>, 2> mean_directional_matrix(const ForceLaw& law, int teeth,
                                                             Engagement e) {
  const Eigen::Matrix2d h = to_xy(directional::matrix(law, integrate(e.entry, e.exit)), e.feed_angle) * (teeth / (2.0 * kPi));
  return {{{h(0, 0), h(0, 1)}, {h(1, 0), h(1, 1)}}};
}

namespace {

struct ZoaCurvePoint {
  double omega;
  cd lambda[2];
  bool valid[2];
};

std::vector<ZoaCurvePoint> zoa_curve(const StabilityProblem& sc, int points, const Engagement* given = nullptr) {
  const auto osc = oscillators(sc.model.structure);
  double wmin = kInf, wmax = 0.0;
  for (const auto& o : osc) {
    wmin = std::min(wmin, o.omega);
    wmax = std::max(wmax, o.omega);
  }
  const auto a0 = mean_directional_matrix(sc.model.cutting, sc.model.tool.teeth, given != nullptr ? *given : engagement_of(sc));
  std::vector<ZoaCurvePoint> curve(points);
  const double lo = std::log(0.3 * wmin), hi = std::log(4.0 * wmax);
  cd prev[2] = {0.0, 0.0};
  for (int i = 0; i < points; ++i) {
    const double w = std::exp(lo + (hi - lo) * i / (points - 1));
    const Frf g = frf(sc.model.structure, w);
    // Eigenvalues of A0 diag(Gxx, Gyy).
    const cd m00 = a0[0][0] * g.xx, m01 = a0[0][1] * g.yy, m10 = a0[1][0] * g.xx, m11 = a0[1][1] * g.yy;
    const cd tr = m00 + m11, det = m00 * m11 - m01 * m10;
    const cd disc = std::sqrt(tr * tr * 0.25 - det);
    cd l1 = tr * 0.5 + disc, l2 = tr * 0.5 - disc;
    if (i > 0 && std::abs(l1 - prev[0]) + std::abs(l2 - prev[1]) > std::abs(l2 - prev[0]) + std::abs(l1 - prev[1])) {
      std::swap(l1, l2);  // follow the branches continuously
    }
    prev[0] = l1;
    prev[1] = l2;
    curve[i].omega = w;
    curve[i].lambda[0] = l1;
    curve[i].lambda[1] = l2;
    for (int b = 0; b < 2; ++b) curve[i].valid[b] = curve[i].lambda[b].real() > 0.0;
  }
  return curve;
}

}  // namespace

std::vector<LobePoint> lobes_zoa(const StabilityProblem& sc, const std::vector<double>& rpms) {
  require_flexible(sc.model);
  require_linear_law(sc.model, "zoa");
  require_speeds(rpms);
  if (!sc.model.tool.uniform_pitch()) {
    throw ConfigError(
        "tool.pitch_deg: the zeroth-order method (zoa) assumes uniform pitch, one delay for all teeth; "
        "for a variable-pitch cutter use --method sdm (one delay per tooth) or time-domain");
  }
  const int teeth = sc.model.tool.teeth;
  const auto curve = zoa_curve(sc, 20000);
  std::vector<LobePoint> out(rpms.size());
  for (std::size_t r = 0; r < rpms.size(); ++r) out[r] = {rpms[r], kInf, 0.0};
  if (rpms.empty()) return out;
  // The speeds in ascending order, so that each curve segment visits only the speeds it spans.
  std::vector<std::size_t> order(rpms.size());
  for (std::size_t r = 0; r < order.size(); ++r) order[r] = r;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return rpms[a] < rpms[b]; });
  std::vector<double> sorted(rpms.size());
  for (std::size_t r = 0; r < order.size(); ++r) sorted[r] = rpms[order[r]];
  const double rpm_min = sorted.front();
  const int k_max = static_cast<int>(std::ceil(60.0 * curve.back().omega / (teeth * 2.0 * kPi * rpm_min))) + 1;
  for (int b = 0; b < 2; ++b) {
    for (int k = 0; k <= k_max; ++k) {
      for (std::size_t i = 0; i + 1 < curve.size(); ++i) {
        if (!curve[i].valid[b] || !curve[i + 1].valid[b]) continue;
        auto point = [&](const ZoaCurvePoint& c, double* rpm, double* depth) {
          const cd l = c.lambda[b];
          const double psi = std::atan(l.imag() / l.real());
          const double theta = 2.0 * psi + kPi + 2.0 * kPi * k;  // omega tau
          *rpm = 60.0 * c.omega / (teeth * theta);
          *depth = 1.0 / (2.0 * l.real());
        };
        double r0, a0, r1, a1;
        point(curve[i], &r0, &a0);
        point(curve[i + 1], &r1, &a1);
        const double lo = std::min(r0, r1), hi = std::max(r0, r1);
        if (hi == lo) continue;
        for (auto it = std::lower_bound(sorted.begin(), sorted.end(), lo); it != sorted.end() && *it <= hi; ++it) {
          const std::size_t r = order[static_cast<std::size_t>(it - sorted.begin())];
          const double w = (rpms[r] - r0) / (r1 - r0);
          const double a = a0 + w * (a1 - a0);
          if (a < out[r].critical_depth_m) {
            out[r].critical_depth_m = a;
            out[r].chatter_frequency_rad_s = curve[i].omega + w * (curve[i + 1].omega - curve[i].omega);
          }
        }
      }
    }
  }
  return out;
}

double zoa_minimum_depth(const StabilityProblem& sc, const Engagement* given) {
  require_flexible(sc.model);
  const auto curve = zoa_curve(sc, 200000, given);
  double best = 0.0;
  for (const auto& c : curve) {
    for (int b = 0; b < 2; ++b) best = std::max(best, c.lambda[b].real());
  }
  return best > 0.0 ? 1.0 / (2.0 * best) : kInf;
}

int sdm_axial_slices(const StabilityProblem& sc, double rpm, double depth, int intervals) {
  if (sc.model.tool.helix == 0.0) return 1;
  const double lag = depth * std::tan(sc.model.tool.helix) / sc.model.tool.radius;
  const double per_interval = 2.0 * kPi / (sc.model.tool.teeth * intervals);
  (void)rpm;
  return std::clamp(static_cast<int>(std::ceil(10.0 * lag / per_interval)), 8, 2000);
}

// The default's cap (intervals per tooth period): the cost of an evaluation grows with it.
constexpr int kSdmMaxDefaultIntervals = 200;

int sdm_default_intervals(const StabilityProblem& sc, double rpm) {
  double fmax = 0.0;
  for (const auto& o : oscillators(sc.model.structure)) fmax = std::max(fmax, o.omega / (2.0 * kPi));
  const double tau = 60.0 / (rpm * sc.model.tool.teeth);
  // 60 intervals per period of the highest mode, at least 60: the critical depth is then within
  // 0.3 % of its converged value (tests/lobes_test.cpp checks against 4x the intervals).
  return std::clamp(static_cast<int>(std::ceil(60.0 * tau * fmax)), 60, kSdmMaxDefaultIntervals);
}

std::string sdm_resolution_note(const StabilityProblem& sc, double rpm_lo, double rpm_hi, int intervals) {
  double fmax = 0.0;
  for (const auto& o : oscillators(sc.model.structure)) fmax = std::max(fmax, o.omega / (2.0 * kPi));
  const int teeth = sc.model.tool.teeth;
  if (!(fmax > 0.0) || !(rpm_lo > 0.0) || rpm_hi < rpm_lo) return {};
  // Samples of the highest mode's period at a speed: m / (tau f), tau = 60 / (rpm N). The error
  // of the critical depth falls as their square: measured on 4 modes in x/y to 810 Hz (N 4, slot)
  // against 800 intervals, +4.1 % at 8.2 samples (500 rev/min), +0.45 % at 24.7 (1500 rev/min):
  // about 275 % / samples^2, 1 % at 16.6 (0.08 % at the default's 60).
  constexpr double kFew = 16.6;
  const auto samples = [&](double rpm) {
    const double m = intervals > 0 ? intervals : sdm_default_intervals(sc, rpm);
    return m * rpm * teeth / (60.0 * fmax);
  };
  const double s_lo = samples(rpm_lo);
  if (s_lo >= kFew) return {};
  // Where the intervals are fixed (given, or the default's cap) the samples grow with the speed.
  const int m = intervals > 0 ? intervals : sdm_default_intervals(sc, rpm_lo);
  const double resolved = kFew * 60.0 * fmax / ((intervals > 0 ? intervals : kSdmMaxDefaultIntervals) * teeth);
  const std::string where = resolved >= rpm_hi ? fmt::format("at every speed of [{:g}, {:g}] rev/min", rpm_lo, rpm_hi)
                                               : fmt::format("below {:.0f} rev/min", resolved);
  return fmt::format(
      "sdm: {} its {} intervals per tooth period sample the highest mode ({:.0f} Hz) fewer than {:g} times a "
      "period ({:.1f} at {:g} rev/min): its critical depths there are too deep by about 275 / samples^2 per cent "
      "({:.2g} % at {:g} rev/min; measured +4.1 % at 8.2 samples, +0.45 % at 24.7); "
      "`lobes --method sdm --sdm-intervals 800` gives them converged at a speed",
      where, m, fmax, kFew, s_lo, rpm_lo, 275.0 / (s_lo * s_lo), rpm_lo);
}

double sdm_spectral_radius(const StabilityProblem& sc, double rpm, double depth, int m,
                           double* chatter_frequency, const Engagement* given) {
  return sdm_spectral_radius_with(sc, rpm, depth, m, chatter_frequency, given, true);
}

double sdm_split_spectral_radius(const StabilityProblem& sc, double rpm, double depth, int m,
                                 double* chatter_frequency, const Engagement* given) {
  const Engagement e = given != nullptr ? *given : engagement_of(sc);
  sdm::SplitMonodromy z(sc, rpm, m, e);
  const std::complex<double> mu = z.dominant(depth);
  if (chatter_frequency != nullptr) *chatter_frequency = sdm::chatter_frequency(sc, e, mu, z.period());
  return std::abs(mu);
}

double sdm_evaluation_seconds(const StabilityProblem& sc, double rpm, int intervals) {
  const auto osc = oscillators(sc.model.structure);
  const double M = static_cast<double>(osc.size());
  bool has[2] = {false, false};
  for (const auto& o : osc) has[o.direction] = true;
  const double D = (has[0] ? 1.0 : 0.0) + (has[1] ? 1.0 : 0.0);
  const double H = D < M ? D : M;  // rows per delayed sample (sdm_spectral_radius_with)
  const double teeth = sdm::teeth_per_period(sc.model.tool);  // tooth periods in sdm's period
  const double m = intervals > 0 ? intervals : sdm_default_intervals(sc, rpm);
  const double steps = m * teeth;
  const double n = 2.0 * M + m * H;  // the history spans about one (the longest) delay
  // Calibrated here: Table 2 at 800 intervals (n = 802) took 9.5 s per speed (20 evaluations) on
  // one core; 16 modes at 200 intervals (n = 434) 0.22 s per evaluation, 4 modes (n = 194) 0.014 s,
  // with all eigenvalues (n^3 here). Arnoldi's at most kArnoldiSteps (90) steps cost 180 n^2 +
  // 16200 n flops against QR's 10 n^3: 18 n^2 + 1620 n here (its worst; most converge sooner).
  const double eigen = n <= static_cast<double>(kArnoldiMinRows) ? n * n * n : std::min(n * n * n, 18.0 * n * n + 1620.0 * n);
  return (steps * (8.0 * M * M * n + n * M) + eigen) / 1e9;
}

std::vector<std::size_t> table_coarse_indices(const StabilityProblem& sc, const ControlParams& c) {
  const std::size_t n = static_cast<std::size_t>(std::max(c.speeds, 2));
  double f_max = 0.0;  // Hz
  for (const auto& o : oscillators(sc.model.structure)) f_max = std::max(f_max, o.omega / (2.0 * kPi));
  // The principal period: a tooth period (uniform pitch), a revolution, or the part of it after
  // which a variable pitch's pattern repeats.
  const double periods_per_rev = static_cast<double>(sc.model.tool.teeth) / sdm::teeth_per_period(sc.model.tool);
  const double fine = (c.rpm_max - c.rpm_min) / static_cast<double>(n - 1);
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < n - 1;) {
    out.push_back(i);
    // Lobe k lies where k + eps chatter periods fit a principal period, rpm = 60 f / (p (k + eps)):
    // the next one is rpm^2 p / (60 f) away. The mode of the highest frequency has the narrowest.
    const double rpm = c.rpm_min + fine * static_cast<double>(i);
    const double lobe = f_max > 0.0 ? rpm * rpm * periods_per_rev / (60.0 * f_max) : c.rpm_max - c.rpm_min;
    const double step = std::floor(lobe / (kTableSpeedsPerLobe * fine));
    i += static_cast<std::size_t>(std::clamp(step, 1.0, static_cast<double>(n)));
  }
  out.push_back(n - 1);
  return out;
}

double sdm_split_evaluation_seconds(const StabilityProblem& sc, double rpm) {
  const auto osc = oscillators(sc.model.structure);
  const double M = static_cast<double>(osc.size());
  bool has[2] = {false, false};
  for (const auto& o : osc) has[o.direction] = true;
  const double D = (has[0] ? 1.0 : 0.0) + (has[1] ? 1.0 : 0.0);
  const bool uniform = sc.model.tool.uniform_pitch();
  const double teeth = sc.model.tool.teeth;
  const double per_tooth = sdm_default_intervals(sc, rpm);
  const double intervals = per_tooth * sdm::teeth_per_period(sc.model.tool);
  // The state keeps the samples of the longest delay: a tooth period, or a variable pitch's
  // widest pitch (the last closing the circle).
  double widest = 0.0, sum = 0.0;
  for (int j = 1; j < sc.model.tool.teeth; ++j) {
    widest = std::max(widest, sc.model.tool.pitch[static_cast<std::size_t>(j)]);
    sum += sc.model.tool.pitch[static_cast<std::size_t>(j)];
  }
  widest = std::max(widest, 2.0 * kPi - sum);
  const double history = uniform ? per_tooth : per_tooth * teeth * widest / (2.0 * kPi);
  const double n = 2.0 * M + history * D;
  // Calibrated here (one core, 2026-12-25, the table's benchmark TableAtLoad): Arnoldi's steps s
  // grow with the modes (about 14 for one mode, 36 for 16; a variable pitch's revolution, whose
  // multipliers lie further apart, about 0.6 times as many); each step one product, intervals x
  // (M + 2) x 3 ns, and its orthogonalisation, n s x 1.5 ns; the directional matrices intervals
  // x N x 50 ns. 16 modes over 3000-15000 rev/min: 1.0 ms per evaluation measured (the table's
  // mean), 1.2-1.3 ms by this; with the variable pitch 0.9 ms and 1.4 ms.
  const double s = std::min(60.0, 12.0 + 1.5 * M) * (uniform ? 1.0 : 0.6);
  return s * (intervals * (M + 2.0) * 3e-9 + n * s * 1.5e-9) + intervals * teeth * 50e-9 + 4e-5;
}

double stability_table_estimated_seconds(const StabilityProblem& sc, const ControlParams& c, unsigned jobs) {
  if (!(c.rpm_max > c.rpm_min) || c.rpm_min <= 0.0 || sc.model.structure.kind == StructureKind::rigid) return 0.0;
  constexpr double kEvaluations = 6.0;  // per speed, from the neighbour's depth (secant_near: 5-8)
  // The speeds computed: the coarse ones and, refining towards the cusps, about as many again
  // (none where every speed is coarse).
  const std::vector<std::size_t> coarse = table_coarse_indices(sc, c);
  const double refined = coarse.size() == static_cast<std::size_t>(c.speeds) ? 1.0 : 2.0;
  double total = 0.0;
  for (std::size_t k : coarse) {
    total += refined * kEvaluations * sdm_split_evaluation_seconds(sc, c.rpm_min + (c.rpm_max - c.rpm_min) * k / (c.speeds - 1));
  }
  return total / std::max(1u, jobs);
}

double sdm_spectral_radius_with(const StabilityProblem& sc, double rpm, double depth, int m,
                                double* chatter_frequency, const Engagement* given, bool reduced) {
  const auto osc = oscillators(sc.model.structure);
  const int M = static_cast<int>(osc.size());
  const int ny = 2 * M;
  // What the delayed terms need of the past: the tool's displacement in the directions the modes
  // move it (the force on the present state depends on x(t - tau), y(t - tau) only): D = 1 or 2
  // values per sample instead of the M modal coordinates. With more modes than directions the
  // state is that much smaller (16 modes in x and y: 2 rows per sample instead of 16, the
  // eigenvalue problem some 400 times cheaper); the monodromy's nonzero eigenvalues are the same
  // (the modal history's matrix has the reduced one's and zeros). With M <= D the modal history
  // is kept: it is the same size, and its results stay those of before, bit for bit.
  bool has[2] = {false, false};
  for (const auto& o : osc) has[o.direction] = true;
  const int D = (has[0] ? 1 : 0) + (has[1] ? 1 : 0);
  const bool by_direction = reduced && D < M;
  const int H = by_direction ? D : M;  // rows per history sample
  const Tool tool = Tool::compile(sc.model.tool);
  const Engagement e = given != nullptr ? *given : engagement_of(sc);
  const sdm::Timing timing = sdm::timing(sc, tool, rpm, m);
  const std::vector<sdm::DelayGroup>& groups = timing.groups;
  const int intervals = timing.intervals, history = timing.history;
  // A helical tool (axial discretisation): the directional matrix is the mean over axial slices,
  // slice k's teeth lagging by (k + 1/2) a tan(helix) / (K r); K so that a slice lags by no more
  // than a tenth of an interval's turn, at least 8 (sdm_axial_slices).
  const int slices = sdm_axial_slices(sc, rpm, depth, m);
  const double lag_per_slice = depth * tool.tan_helix_over_radius / slices;
  const double dt = timing.dt;
  const int n = ny + history * H;
  // Rows of q_{i-k} in the state z = [y; q_{i-1}; ...; q_{i-history}] (q_i is the top of y), or of
  // the displacements w_{i-k} = S q_{i-k} in the D directions (by_direction).
  const auto row_of = [&](int k) { return k == 0 ? 0 : ny + (k - 1) * H; };

  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(ny, ny);
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(2, M);   // modal q -> xy displacement
  Eigen::VectorXd W(M);
  for (int i = 0; i < M; ++i) {
    L(i, M + i) = 1.0;
    L(M + i, i) = -osc[i].omega * osc[i].omega;
    L(M + i, M + i) = -2.0 * osc[i].zeta * osc[i].omega;
    P(osc[i].direction, i) = 1.0;
    W(i) = osc[i].omega * osc[i].omega / osc[i].stiffness;
  }
  // by_direction: S (D x M) takes q to the displacements in the directions present, T (2 x D)
  // puts them back into x and y: P = T S.
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(D, M), T = Eigen::MatrixXd::Zero(2, D);
  {
    int r = 0;
    for (int dir = 0; dir < 2; ++dir) {
      if (!has[dir]) continue;
      for (int i = 0; i < M; ++i) S(r, i) = osc[i].direction == dir ? 1.0 : 0.0;
      T(dir, r) = 1.0;
      ++r;
    }
  }

  Eigen::MatrixXd Z = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(2 * ny, 2 * ny);
  std::vector<Eigen::MatrixXd> R(groups.size()), B(by_direction ? groups.size() : 0);
  Eigen::MatrixXd next(n, n);
  Eigen::MatrixXd E, E_free;
  bool have_free = false;
  for (int i = 0; i < intervals; ++i) {
    // Each group's directional matrix averaged over the interval: q -> q'' gains R_g.
    Eigen::MatrixXd R_sum = Eigen::MatrixXd::Zero(M, M);
    for (std::size_t g = 0; g < groups.size(); ++g) {
      const Eigen::Matrix2d h = sdm::interval_directional(sc, tool, e, timing, groups[g], i, slices, lag_per_slice);
      R[g] = depth * W.asDiagonal() * P.transpose() * h * P;
      R_sum += R[g];
      // On the displacements: R_g q = B_g S q with B_g = depth W P^T h T.
      if (by_direction) B[g] = depth * W.asDiagonal() * P.transpose() * h * T;
    }
    // y' = A y - sum_g R~_g q(t - delay_g), A = L + R~: over the interval, with the delayed
    // values held, y_{i+1} = exp(A dt) y_i + int_0^dt exp(A s) ds B_g q_g, B_g = [0; -R_g].
    // With no tooth in the cut over the interval (most of them at a low immersion) A is the free
    // structure's L: its exponential, the same for all such intervals, is computed once.
    const bool free_flow = R_sum.isZero(0.0);
    if (!free_flow || !have_free) {
      aug.setZero();
      aug.topLeftCorner(ny, ny) = L;
      aug.block(M, 0, M, M) += R_sum;
      aug.topRightCorner(ny, ny).setIdentity();
      E = (aug * dt).exp();
      if (free_flow) {
        E_free = E;
        have_free = true;
      }
    }
    const Eigen::MatrixXd& Ei = free_flow ? E_free : E;
    const auto Pi = Ei.topLeftCorner(ny, ny);
    const auto Phi = Ei.topRightCorner(ny, ny);  // int_0^dt exp(A s) ds
    next.topRows(ny) = Pi * Z.topRows(ny);
    for (std::size_t g = 0; g < groups.size(); ++g) {
      const sdm::DelayGroup& d = groups[g];
      if (R[g].isZero(0.0)) continue;  // this group's teeth are out of the cut: no delayed term
      if (!by_direction) {
        const Eigen::MatrixXd Q = -Phi.rightCols(M) * R[g];  // ny x M
        next.topRows(ny) += Q * ((1.0 - d.weight) * Z.middleRows(row_of(d.back), M) +
                                 d.weight * Z.middleRows(row_of(d.back + 1), M));
        continue;
      }
      const Eigen::MatrixXd Q = -Phi.rightCols(M) * B[g];  // ny x D
      // The delayed displacement: interpolated between two samples (w_i = S q_i, the top of y).
      const auto sample = [&](int k) -> Eigen::MatrixXd {
        return k == 0 ? Eigen::MatrixXd(S * Z.topRows(M)) : Eigen::MatrixXd(Z.middleRows(row_of(k), D));
      };
      next.topRows(ny) += Q * ((1.0 - d.weight) * sample(d.back) + d.weight * sample(d.back + 1));
    }
    // Shift the history: q_{i} (or w_i) becomes the sample one back, and so on.
    if (by_direction) {
      next.middleRows(ny, D) = S * Z.topRows(M);
    } else {
      next.middleRows(ny, M) = Z.topRows(M);
    }
    if (history > 1) next.middleRows(ny + H, (history - 1) * H) = Z.middleRows(ny, (history - 1) * H);
    Z.swap(next);
  }
  const std::complex<double> mu_max = dominant_eigenvalue(Z);
  const double rho = std::abs(mu_max);
  if (chatter_frequency != nullptr) *chatter_frequency = sdm::chatter_frequency(sc, e, mu_max, timing.period);
  return rho;
}

std::vector<LobePoint> lobes_sdm(const StabilityProblem& sc, const LobeOptions& opt) {
  require_flexible(sc.model);
  require_linear_law(sc.model, "sdm");
  require_speeds(opt.rpms);
  if (opt.sdm_intervals < 0 || opt.sdm_intervals > kMaxSdmIntervals) {
    throw ConfigError(fmt::format("--sdm-intervals = {} is out of range: allowed 0 (automatic) to {}",
                                  opt.sdm_intervals, kMaxSdmIntervals));
  }
  engagement_of(sc);
  const double a_min = zoa_minimum_depth(sc);
  // Scan up from half the zeroth-order minimum (flip lobes at low immersion may lie below it).
  const double start = std::isfinite(a_min) ? 0.5 * a_min : 1e-4;
  return sweep(opt, [&](std::size_t i) {
    const double rpm = opt.rpms[i];
    const int m = opt.sdm_intervals > 0 ? opt.sdm_intervals : sdm_default_intervals(sc, rpm);
    double f = 0.0;
    return bisect_depth(rpm, start, opt.relative_tolerance,
                        [&](double a, double* freq) {
                          return sdm_spectral_radius(sc, rpm, a, m, freq,
                                                     opt.engagement ? &*opt.engagement : nullptr) > 1.0;
                        },
                        &f);
  });
}

StabilityTable stability_table(const StabilityProblem& sc, const ControlParams& c, std::string* note,
                               unsigned jobs, const std::atomic<bool>* cancel, const Engagement* given) {
  StabilityTable t;
  auto say = [note](std::string s) {
    if (note != nullptr) *note = std::move(s);
  };
  if (!(c.rpm_max > c.rpm_min) || c.rpm_min <= 0.0) {
    say("machine.spindle_rpm not given: the chatter control does not move the spindle");
    return t;
  }
  if (sc.model.structure.kind == StructureKind::rigid) {
    say("structure.model = \"rigid\": no chatter, the chatter control is disabled");
    return t;
  }
  if (!sc.model.cutting.linear()) {
    say("Kienzle's law (cutting.mt, mr > 0): the stability table needs the linear law; the chatter control is disabled");
    return t;
  }
  // sdm (its split form, sdm.hpp) over the speeds, along runs of neighbouring speeds, each
  // speed's search started at its neighbour's critical depth (the lobes are continuous between
  // their peaks: a few secant steps instead of the scan up from half zoa's minimum), to 0.5 %
  // (the control's margin is 20 %).
  const auto t0 = std::chrono::steady_clock::now();
  require_flexible(sc.model);
  const Engagement e = given != nullptr ? *given : engagement_of(sc);
  t.engagement = e;
  // zoa's minimum for this engagement: at a finishing pass's low immersion the limits lie far
  // above the slot's, and the scan up from its half would take many steps.
  const double a_min = zoa_minimum_depth(sc, &e);
  const double start = std::isfinite(a_min) ? 0.5 * a_min : 1e-4;
  std::vector<double> rpms;
  for (int k = 0; k < c.speeds; ++k) rpms.push_back(c.rpm_min + (c.rpm_max - c.rpm_min) * k / (c.speeds - 1));
  std::vector<LobePoint> pts(rpms.size());
  // Each computed speed's dg / d(log depth) at its change of stability (secant_near's slope): the
  // next search's prediction.
  std::vector<double> slopes(rpms.size(), 0.0);
  const auto solve = [&](std::size_t i, double guess, double slope_hint) {
    if (cancel != nullptr && cancel->load(std::memory_order_relaxed)) throw LobesCancelled();
    const double rpm = rpms[i];
    const int m = sdm_default_intervals(sc, rpm);
    // sdm in split form: one speed's free-flow exponentials and directional matrices shared by
    // the depths of its search.
    sdm::SplitMonodromy z(sc, rpm, m, e);
    double slope = slope_hint;
    const LobePoint p = secant_near(
        rpm, guess, start, 0.005, [&](double a) { return z.dominant(a); },
        [&](std::complex<double> mu) { return sdm::chatter_frequency(sc, e, mu, z.period()); }, &slope);
    slopes[i] = slope;
    return p;
  };
  // The speeds sdm is asked for first (table_coarse_indices: several per lobe, where the lobes
  // are far apart fewer of the grid's speeds), in runs of 8 taken by the threads as they come
  // free (the low speeds cost the most: more intervals per tooth period); each run's first speed
  // is searched from the bottom, the others from their neighbour's critical depth.
  const std::vector<std::size_t> coarse = table_coarse_indices(sc, c);
  constexpr std::size_t kRun = 8;
  const std::size_t runs = (coarse.size() + kRun - 1) / kRun;
  const std::size_t threads = std::min<std::size_t>(std::max(1u, jobs), runs);
  parallel_for(runs, static_cast<unsigned>(threads), [&](std::size_t chunk) {
    const std::size_t b = chunk * kRun, end = std::min(coarse.size(), b + kRun);
    double guess = 0.0, slope = 0.0;
    for (std::size_t k = b; k < end; ++k) {
      pts[coarse[k]] = solve(coarse[k], guess, slope);
      guess = pts[coarse[k]].critical_depth_m;
      slope = slopes[coarse[k]];
    }
  });
  // Between them, level by level: the middle speed of each gap is computed; where it lies on the
  // line through the gap's ends (within kTableInterpolation of its depth) both halves are
  // interpolated, otherwise each half is a gap of the next level. A lobe's cusp between two
  // speeds lies above their line, so the gaps around the peaks (the stable speeds the control
  // looks for) are refined down to the grid.
  std::size_t computed = coarse.size();
  std::vector<std::pair<std::size_t, std::size_t>> gaps;
  for (std::size_t k = 0; k + 1 < coarse.size(); ++k) {
    if (coarse[k + 1] - coarse[k] >= 2) gaps.emplace_back(coarse[k], coarse[k + 1]);
  }
  const auto depth_of = [&](std::size_t i) { return pts[i].critical_depth_m; };
  const auto lerp = [&](std::size_t a, std::size_t b, std::size_t i) {
    const double w = static_cast<double>(i - a) / static_cast<double>(b - a);
    return (1.0 - w) * depth_of(a) + w * depth_of(b);
  };
  while (!gaps.empty()) {
    parallel_for(gaps.size(), static_cast<unsigned>(std::min<std::size_t>(std::max(1u, jobs), gaps.size())),
                 [&](std::size_t g) {
                   const auto [a, b] = gaps[g];
                   const std::size_t mid = (a + b) / 2;
                   const bool fa = std::isfinite(depth_of(a)), fb = std::isfinite(depth_of(b));
                   const double guess = fa && fb ? lerp(a, b, mid) : (fa ? depth_of(a) : (fb ? depth_of(b) : 0.0));
                   // The ends' slopes: their mean where both have one (the prediction's hint).
                   const double slope = slopes[a] > 0.0 && slopes[b] > 0.0 ? 0.5 * (slopes[a] + slopes[b])
                                                                            : std::max(slopes[a], slopes[b]);
                   pts[mid] = solve(mid, guess, fa && fb ? slope : 0.0);
                 });
    computed += gaps.size();
    std::vector<std::pair<std::size_t, std::size_t>> next;
    for (const auto& [a, b] : gaps) {
      const std::size_t mid = (a + b) / 2;
      const double dm = depth_of(mid);
      const bool all_finite = std::isfinite(depth_of(a)) && std::isfinite(dm) && std::isfinite(depth_of(b));
      const bool none_finite = !std::isfinite(depth_of(a)) && !std::isfinite(dm) && !std::isfinite(depth_of(b));
      const bool on_line = all_finite && std::abs(dm - lerp(a, b, mid)) <= kTableInterpolation * dm;
      if (on_line || none_finite) {
        for (std::size_t i = a + 1; i < b; ++i) {
          if (i == mid) continue;
          const std::size_t l = i < mid ? a : mid, r = i < mid ? mid : b;
          pts[i] = {rpms[i], none_finite ? kInf : lerp(l, r, i), 0.0};
        }
        continue;
      }
      if (mid - a >= 2) next.emplace_back(a, mid);
      if (b - mid >= 2) next.emplace_back(mid, b);
    }
    gaps.swap(next);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double deepest = 0.0, at = 0.0;
  for (const LobePoint& p : pts) {
    // Beyond the search range there is no chatter: the input's largest depth stands for it.
    const double d = std::isfinite(p.critical_depth_m) ? p.critical_depth_m : kMaxInputDepth;
    t.rpm.push_back(p.rpm);
    t.depth.push_back(d);
    if (d > deepest) {
      deepest = d;
      at = p.rpm;
    }
  }
  const double deg = 180.0 / kPi;
  const std::string which = given != nullptr ? fmt::format("the engagement measured in the cut, {:.1f} to {:.1f} deg from a feed at {:.0f} deg", e.entry * deg, e.exit * deg, e.feed_angle * deg)
                                             : std::string("the straight cut's engagement");
  const std::string how = computed == pts.size() ? "by sdm" : fmt::format("({} by sdm, the others on the line between two within {:g} %)", computed, 100.0 * kTableInterpolation);
  const std::string unresolved = sdm_resolution_note(sc, c.rpm_min, c.rpm_max);
  say(fmt::format("stability table ({}): {} speeds {} in [{:g}, {:g}] rev/min in {:.2f} s on {} thread{}; the deepest stable cut is {:.4g} mm at "
                  "{:g} rev/min; with the margin {:g}, cuts deeper than {:.4g} mm find no stable speed and keep theirs",
                  which, pts.size(), how, c.rpm_min, c.rpm_max, seconds, threads, threads == 1 ? "" : "s", deepest * 1e3, at, c.margin, deepest / (1.0 + c.margin) * 1e3) +
      (unresolved.empty() ? std::string() : "; " + unresolved));
  t.computed = computed;
  return t;
}

}  // namespace dexelmill::analysis
