// The eigenvalue of largest modulus of a real square matrix (sdm's monodromy matrix: its spectral
// radius decides stability), by Arnoldi's method with a fallback to all eigenvalues. Internal to
// the stability solvers (src/analysis/stability.cpp); tests/lobes_test.cpp checks it against QR.
#pragma once

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include <Eigen/Dense>

namespace dexelmill::analysis {

// The eigenvalue of largest modulus of the monodromy matrix Z, by Arnoldi's method: Z's Krylov space
// from a fixed start vector, orthogonalised twice (modified Gram-Schmidt), until the Ritz value of
// largest modulus has a residual |h_{k+1,k} y_k| below kArnoldiResidual of its modulus (the Ritz
// pair is then an exact eigenpair of a matrix within that of Z) and the same value (within the same)
// at the check before. The monodromy's spectrum is a few multipliers near the unit circle (the
// structure's) and a cluster near zero (the history's), so the outer ones converge within some
// tens of steps where the full eigenvalue problem of n = 2M + m H rows costs 10 n^3. Small matrices,
// and any that has not converged at kArnoldiSteps, take all eigenvalues (Eigen's QR).
inline constexpr Eigen::Index kArnoldiMinRows = 24;
inline constexpr Eigen::Index kArnoldiSteps = 90;
inline constexpr double kArnoldiResidual = 1e-10;
inline std::complex<double> largest_of(const Eigen::VectorXcd& mu) {
  Eigen::Index k = 0;
  mu.cwiseAbs().maxCoeff(&k);
  return mu(k);
}
// How Arnoldi runs: the acceptance of a Ritz value, the Krylov dimension before a restart and the
// restarts before the fallback.
struct ArnoldiOptions {
  double residual = kArnoldiResidual;
  Eigen::Index steps = kArnoldiSteps;
  int restarts = 0;
  // The checks' eigenvalues from the Schur form of the Hessenberg matrix as it is (no reduction,
  // no Schur vectors) and the Ritz vector by inverse iteration (an O(k^2) Hessenberg solve),
  // instead of all eigenvectors: the same values to rounding, several times cheaper on the larger
  // Krylov spaces; the checks placed where the residual's decay says it converges, and the basis
  // orthogonalised by classical Gram-Schmidt twice (matrix-vector products) instead of the
  // modified form twice (the same to rounding, faster).
  bool lean_checks = false;
};

// The eigenvalue of largest modulus of an upper Hessenberg matrix (of a complex pair the one with
// a positive imaginary part), from its Schur form as it is (no reduction, no Schur vectors), and
// its eigenvector by two steps of inverse iteration (unit length). False where QR fails.
inline bool hessenberg_dominant(const Eigen::MatrixXd& Hk, std::complex<double>* theta, Eigen::VectorXcd* y) {
  const Eigen::Index k = Hk.rows();
  Eigen::RealSchur<Eigen::MatrixXd> rs(k);
  rs.computeFromHessenberg(Hk, Eigen::MatrixXd::Identity(k, k), false);
  if (rs.info() != Eigen::Success) return false;
  const Eigen::MatrixXd& T = rs.matrixT();
  std::complex<double> best(0.0, 0.0);
  for (Eigen::Index i = 0; i < k;) {
    if (i + 1 < k && T(i + 1, i) != 0.0) {  // a 2 x 2 block: a complex pair
      const double p = 0.5 * (T(i, i) - T(i + 1, i + 1));
      const double z = std::sqrt(std::abs(p * p + T(i + 1, i) * T(i, i + 1)));
      const std::complex<double> l(T(i + 1, i + 1) + p, z);
      if (std::abs(l) > std::abs(best)) best = l;
      i += 2;
    } else {
      if (std::abs(T(i, i)) > std::abs(best)) best = T(i, i);
      i += 1;
    }
  }
  // (H - theta I) is singular to rounding: shift by a little so that the solution is the
  // eigenvector grown by the inverse of the shift. H - shift I is Hessenberg too: Gaussian
  // elimination of its subdiagonal, swapping two adjacent rows where the lower holds the larger
  // pivot, costs O(k^2) (a general LU: k^3).
  using cd = std::complex<double>;
  const cd shift = best * (1.0 + 1e-10) + cd(1e-300, 0.0);
  Eigen::MatrixXcd A = Hk.cast<cd>();
  A.diagonal().array() -= shift;
  Eigen::VectorXcd l = Eigen::VectorXcd::Zero(k);
  std::vector<char> swapped(static_cast<std::size_t>(k), 0);
  for (Eigen::Index i = 0; i + 1 < k; ++i) {
    if (std::abs(A(i + 1, i)) > std::abs(A(i, i))) {
      for (Eigen::Index j = i; j < k; ++j) std::swap(A(i, j), A(i + 1, j));
      swapped[static_cast<std::size_t>(i)] = 1;
    }
    if (A(i, i) == cd(0.0, 0.0)) A(i, i) = cd(1e-300, 0.0);
    l(i) = A(i + 1, i) / A(i, i);
    for (Eigen::Index j = i; j < k; ++j) A(i + 1, j) -= l(i) * A(i, j);
  }
  if (A(k - 1, k - 1) == cd(0.0, 0.0)) A(k - 1, k - 1) = cd(1e-300, 0.0);
  Eigen::VectorXcd v = Eigen::VectorXcd::Ones(k);
  for (int it = 0; it < 2; ++it) {
    for (Eigen::Index i = 0; i + 1 < k; ++i) {
      if (swapped[static_cast<std::size_t>(i)]) std::swap(v(i), v(i + 1));
      v(i + 1) -= l(i) * v(i);
    }
    v = A.triangularView<Eigen::Upper>().solve(v);
    const double nv = v.norm();
    if (!(nv > 0.0) || !std::isfinite(nv)) return false;
    v /= nv;
  }
  *theta = best;
  *y = v;
  return true;
}

// The same for an operator of n rows given by its product: apply(v, w) sets w = Z v; `scale` is a
// measure of Z's size (an invariant subspace is taken where a new direction is below 1e-14 of
// it); all() returns the eigenvalue of largest modulus by other means (the fallback). A restart
// begins again from the last Ritz vector of largest modulus (its real and imaginary parts summed,
// the plane of a complex pair), plus the fixed start vector.
// *steps (optional): the Krylov dimension it took (of the last restart), 0 where all() was used.
template <class Apply, class All>
std::complex<double> dominant_eigenvalue_of(Eigen::Index n, Apply&& apply, double scale, All&& all,
                                            Eigen::Index* steps_taken = nullptr, const ArnoldiOptions& options = {}) {
  if (steps_taken != nullptr) *steps_taken = 0;
  if (n <= kArnoldiMinRows) return all();
  const Eigen::Index steps = std::min(n, options.steps);
  Eigen::MatrixXd V(n, steps + 1);
  Eigen::MatrixXd H(steps + 1, steps);
  // A start vector with a component along every eigenvector of a matrix of this kind (no symmetry).
  Eigen::VectorXd fixed(n);
  for (Eigen::Index i = 0; i < n; ++i) fixed(i) = 1.0 + 0.5 * std::sin(0.7 * static_cast<double>(i) + 0.3);
  fixed.normalize();
  V.col(0) = fixed;
  scale = std::max(scale, 1e-300);
  Eigen::VectorXd w(n);
  for (int restart = 0; restart <= options.restarts; ++restart) {
    H.setZero();
    std::complex<double> last(0.0, 0.0);
    bool have_last = false;
    Eigen::Index next_check = 12;
    double last_residual = 0.0;  // the check before's, and its Krylov dimension
    Eigen::Index last_k = 0;
    Eigen::VectorXd best;  // the last check's Ritz vector of largest modulus, for a restart
    for (Eigen::Index j = 0; j < steps; ++j) {
      apply(V.col(j), w);
      if (options.lean_checks) {
        // Classical Gram-Schmidt twice (as stable as the modified form twice: "twice is
        // enough"), as matrix-vector products over the basis.
        for (int pass = 0; pass < 2; ++pass) {
          const Eigen::VectorXd h = V.leftCols(j + 1).transpose() * w;
          H.col(j).head(j + 1) += h;
          w.noalias() -= V.leftCols(j + 1) * h;
        }
      } else {
        for (int pass = 0; pass < 2; ++pass) {
          for (Eigen::Index i = 0; i <= j; ++i) {
            const double h = V.col(i).dot(w);
            H(i, j) += h;
            w -= h * V.col(i);
          }
        }
      }
      const double beta = w.norm();
      H(j + 1, j) = beta;
      const bool invariant = beta <= 1e-14 * scale;  // the space holds an invariant subspace: exact
      if (invariant || j + 1 == next_check || j + 1 == steps) {
        const Eigen::Index k = j + 1;
        std::complex<double> theta;
        Eigen::VectorXcd y;
        if (options.lean_checks) {
          if (!hessenberg_dominant(H.topLeftCorner(k, k), &theta, &y)) break;
        } else {
          Eigen::EigenSolver<Eigen::MatrixXd> es(H.topLeftCorner(k, k), true);
          if (es.info() != Eigen::Success) break;
          Eigen::Index at = 0;
          es.eigenvalues().cwiseAbs().maxCoeff(&at);
          theta = es.eigenvalues()(at);
          y = es.eigenvectors().col(at).normalized();
        }
        const auto vector = [&] {
          const Eigen::VectorXcd x = V.leftCols(k) * y;
          return Eigen::VectorXd(x.real() + x.imag());
        };
        if (invariant) {
          if (steps_taken != nullptr) *steps_taken = k;
          return theta;
        }
        const double residual = beta * std::abs(y(k - 1));
        const double tol = options.residual * std::max(std::abs(theta), 1e-300);
        // The lean checks compare the modulus (what stability asks for): two multipliers of
        // nearly the same modulus may take turns as the largest Ritz value.
        const double moved = options.lean_checks ? std::abs(std::abs(theta) - std::abs(last)) : std::abs(theta - last);
        if (residual <= tol && have_last && moved <= tol) {
          if (steps_taken != nullptr) *steps_taken = k;
          return theta;
        }
        last = theta;
        have_last = true;
        next_check = k + std::max<Eigen::Index>(4, k / 4);
        if (options.lean_checks && last_residual > 0.0 && residual < last_residual) {
          // The residual falls about geometrically: the next check where it should be below the
          // tolerance (one step beyond), at least two steps on, at most twice the dimension (a
          // check's Schur form costs ~10 k^3, as many flops as some k / 4 products of n ~ 4k
          // rows: on a large space fewer checks and a step or two too many are the cheaper).
          const double per_step = std::log(residual / last_residual) / static_cast<double>(k - last_k);
          const double needed = residual <= tol ? 0.0 : std::log(tol / residual) / per_step;
          next_check = k + std::clamp<Eigen::Index>(static_cast<Eigen::Index>(std::ceil(std::min(needed, 1e6))) + 1, 2, k);
        }
        last_residual = residual;
        last_k = k;
        if (restart < options.restarts && k == steps) best = vector();
      }
      V.col(j + 1) = w / beta;
    }
    if (best.size() != n || !(best.norm() > 0.0)) break;
    V.col(0) = best.normalized() + fixed;
    V.col(0).normalize();
  }
  return all();
}

// *steps (optional): the Krylov dimension it took, 0 where all eigenvalues were computed.
inline std::complex<double> dominant_eigenvalue(const Eigen::MatrixXd& Z, Eigen::Index* steps_taken = nullptr) {
  return dominant_eigenvalue_of(
      Z.rows(), [&Z](const auto& v, Eigen::VectorXd& w) { w.noalias() = Z * v; }, Z.lpNorm<Eigen::Infinity>(),
      [&Z] { return largest_of(Z.eigenvalues()); }, steps_taken);
}

}  // namespace dexelmill::analysis
