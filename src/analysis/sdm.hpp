// The semi-discretization method's pieces shared by its two forms (internal to the stability
// library): the timing of one speed (the principal period, its intervals and the delays), the
// directional matrix of an interval, the chatter frequency of a multiplier, and the split form
// the stability table uses.
//
// The exact form (sdm_spectral_radius, src/analysis/stability.cpp) builds the monodromy matrix
// from the exponential of each interval's A = L + C (L the free structure, C the cutting term);
// for 16 modes that is a 64 x 64 exponential per interval and an n x n matrix of n = 2M + m D rows.
// The split form (SplitMonodromy) uses the structure of the problem instead:
//  - C = [0 0; R 0] acts on the displacements and feeds the accelerations, so C^2 = 0 and
//    exp(C dt) = I + C dt; Strang's splitting exp(A dt) = exp(L dt/2) (I + C dt) exp(L dt/2) +
//    O(dt^3) per interval (second order over the period);
//  - L is block-diagonal, one 2 x 2 block per mode, and independent of the depth: its exponentials
//    are computed once per speed;
//  - R = depth W P^T h P has rank <= 2 (the force acts in x and y): applied in factored form;
//  - the delayed terms use int_0^dt exp(L s) ds (the exact form: int exp(A s) ds; the same order);
// so the monodromy applied to a vector costs O(m (M + D)) and Arnoldi needs no matrix at all. It
// differs from the exact form by a fraction of the discretisation's own error (tests/lobes_test.cpp:
// `Lobes.SplitSdmAgreesWithTheExactOne`).
#pragma once

#include <complex>
#include <vector>

#include <Eigen/Dense>

#include "dexelmill/analysis/stability.hpp"
#include "dexelmill/tool.hpp"

namespace dexelmill::analysis::sdm {

// Teeth sharing one delay. The delayed value at the middle of interval i lies between the samples
// q_{i-back} and q_{i-back-1}, with `weight` on the older one (linear interpolation).
struct DelayGroup {
  double delay = 0.0;      // s
  std::vector<int> teeth;  // the teeth with this delay
  int back = 0;
  double weight = 0.0;
};

// One speed's discretisation. Uniform pitch: the system repeats every tooth period and every tooth
// cuts what the one before it left one tooth period earlier: one delay, m intervals. Variable
// pitch (Altintas, Engin, Budak 1999; Insperger & Stepan 2004): tooth j cuts the surface left by the
// tooth ahead of it (j + 1), so its delay is the pitch between them over the spindle speed: one
// delay per tooth of the period, m intervals per mean tooth period. The system repeats where the
// pattern of pitches does: once a revolution, or every s teeth where the pattern repeats itself
// (80/100/80/100 deg: every 2), the teeth j, j + s, ... sharing one delay. The multipliers of a
// revolution are those of that period to the power N / s: the same stability from s / N of the
// intervals.
struct Timing {
  double omega_spindle = 0.0;  // rad/s
  double period = 0.0;         // s, the principal period
  int intervals = 0;           // per principal period
  double dt = 0.0;             // s
  int history = 1;             // samples q_{i-1} .. q_{i-history} the state keeps
  std::vector<DelayGroup> groups;
};
Timing timing(const StabilityProblem& problem, const Tool& tool, double rpm, int intervals_per_tooth);
// The teeth of one principal period: 1 for a uniform pitch, the smallest s dividing N after which
// the pitches repeat (within 1e-9 rad), N where they do not.
int teeth_per_period(const ToolParams& tool);

// Group g's directional matrix (x and y) averaged over interval i, the mean over `slices` axial
// slices lagging by (k + 1/2) lag_per_slice (a helical tool; 1 and 0 without helix).
Eigen::Matrix2d interval_directional(const StabilityProblem& problem, const Tool& tool, const Engagement& e,
                                     const Timing& timing, const DelayGroup& group, int interval, int slices,
                                     double lag_per_slice);

// The chatter frequency (rad/s) of a multiplier mu of the principal period: mu fixes it only up to
// multiples of 2 pi / period; the alias at which the regenerative loop has the most negative real
// response (largest Re of the zeroth-order eigenvalue), where chatter physically occurs.
double chatter_frequency(const StabilityProblem& problem, const Engagement& e, std::complex<double> mu,
                         double period);

// One speed's monodromy in split form (see above), for the depths a search asks for. Not
// thread-safe: one per thread.
class SplitMonodromy {
 public:
  SplitMonodromy(const StabilityProblem& problem, double rpm, int intervals_per_tooth, const Engagement& e);
  // The multiplier of largest modulus at this depth (m); *steps (optional): Arnoldi's steps.
  std::complex<double> dominant(double depth, Eigen::Index* steps = nullptr);
  double period() const { return timing_.period; }
  Eigen::Index rows() const { return n_; }
  // The monodromy matrix itself (n matrix-vector products), for the tests and the fallback.
  Eigen::MatrixXd matrix(double depth);

 private:
  void set_depth(double depth);
  void apply(Eigen::Ref<const Eigen::VectorXd> in, Eigen::VectorXd& out);

  const StabilityProblem& problem_;
  Tool tool_;
  Engagement e_;
  Timing timing_;
  int M_ = 0, D_ = 0, ny_ = 0;
  Eigen::Index n_ = 0;
  std::vector<int> xy_of_row_;     // 0 (x) or 1 (y) for each displacement row
  int row_x_ = -1, row_y_ = -1;    // the displacement rows of x and y (-1: no mode there)
  // Per mode, as arrays over the modes (the loops over them vectorise), the modes moving in x
  // first (slots [0, Mx_)), then those in y: slot_of_row_[r] is state row r's slot; gain its modal
  // force's gain omega^2 / k on its direction's force; exp(L dt/2) and exp(L dt) as their four
  // entries; gain times int_0^dt exp(L s) ds [0; 1].
  int Mx_ = 0;
  std::vector<int> slot_of_row_;
  std::vector<double> gain_;
  std::vector<double> half_qq_, half_qv_, half_vq_, half_vv_;
  std::vector<double> full_qq_, full_qv_, full_vq_, full_vv_;
  std::vector<double> forced_q_, forced_v_;
  // Per interval: the sum over the groups of their directional matrices, and each group's (at the
  // depth set; zero where no tooth of the group is in the cut).
  std::vector<Eigen::Matrix2d> h_sum_, h_group_;
  std::vector<char> cuts_;         // per interval: any tooth in the cut
  std::vector<char> group_cuts_;   // per interval and group
  double depth_ = -1.0;
  double lag_ = -1.0;              // rad, the helix's lag at the depth set (0 without helix)
  std::vector<double> timeline_;   // the displacement samples of one period and its history
  std::vector<double> q_, v_;      // the modal displacements and velocities while applying
};

}  // namespace dexelmill::analysis::sdm
