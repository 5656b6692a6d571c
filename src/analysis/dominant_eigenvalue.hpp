// The eigenvalue of largest modulus of a real square matrix (sdm's monodromy matrix: its spectral
// radius decides stability), by Arnoldi's method with a fallback to all eigenvalues. Internal to
// the stability solvers (src/analysis/stability.cpp); tests/lobes_test.cpp checks it against QR.
#pragma once

#include <algorithm>
#include <cmath>
#include <complex>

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
// *steps (optional): the Krylov dimension it took, 0 where all eigenvalues were computed.
inline std::complex<double> dominant_eigenvalue(const Eigen::MatrixXd& Z, Eigen::Index* steps_taken = nullptr) {
  const Eigen::Index n = Z.rows();
  if (steps_taken != nullptr) *steps_taken = 0;
  if (n <= kArnoldiMinRows) return largest_of(Z.eigenvalues());
  const Eigen::Index steps = std::min(n, kArnoldiSteps);
  Eigen::MatrixXd V(n, steps + 1);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(steps + 1, steps);
  // A start vector with a component along every eigenvector of a matrix of this kind (no symmetry).
  for (Eigen::Index i = 0; i < n; ++i) V(i, 0) = 1.0 + 0.5 * std::sin(0.7 * static_cast<double>(i) + 0.3);
  V.col(0).normalize();
  const double scale = std::max(Z.lpNorm<Eigen::Infinity>(), 1e-300);
  std::complex<double> last(0.0, 0.0);
  bool have_last = false;
  Eigen::Index next_check = 12;
  for (Eigen::Index j = 0; j < steps; ++j) {
    Eigen::VectorXd w = Z * V.col(j);
    for (int pass = 0; pass < 2; ++pass) {
      for (Eigen::Index i = 0; i <= j; ++i) {
        const double h = V.col(i).dot(w);
        H(i, j) += h;
        w -= h * V.col(i);
      }
    }
    const double beta = w.norm();
    H(j + 1, j) = beta;
    const bool invariant = beta <= 1e-14 * scale;  // the space holds an invariant subspace: exact
    if (invariant || j + 1 == next_check || j + 1 == steps) {
      const Eigen::Index k = j + 1;
      Eigen::EigenSolver<Eigen::MatrixXd> es(H.topLeftCorner(k, k), true);
      if (es.info() != Eigen::Success) break;
      Eigen::Index at = 0;
      es.eigenvalues().cwiseAbs().maxCoeff(&at);
      const std::complex<double> theta = es.eigenvalues()(at);
      if (invariant) {
        if (steps_taken != nullptr) *steps_taken = k;
        return theta;
      }
      const Eigen::VectorXcd y = es.eigenvectors().col(at).normalized();
      const double residual = beta * std::abs(y(k - 1));
      const double tol = kArnoldiResidual * std::max(std::abs(theta), 1e-300);
      if (residual <= tol && have_last && std::abs(theta - last) <= tol) {
        if (steps_taken != nullptr) *steps_taken = k;
        return theta;
      }
      last = theta;
      have_last = true;
      next_check = k + std::max<Eigen::Index>(4, k / 4);
    }
    V.col(j + 1) = w / beta;
  }
  return largest_of(Z.eigenvalues());
}

}  // namespace dexelmill::analysis
