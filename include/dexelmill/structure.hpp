// The structure stage of the step pipeline: where the tool centre is, given the commanded position
// and the cutting force.
//
//  - rigid: the tool centre is the command.
//  - sdof-x: the paper's Eq. (18), one oscillator in the feed direction x in absolute coordinates,
//      x'' + 2 D w0 x' + w0^2 x = w0^2 u + w0^2 F_x / k0          (damping_reference = absolute)
//      x'' + 2 D w0 (x' - u') + w0^2 (x - u) = w0^2 F_x / k0       (damping_reference = relative)
//    The paper damps the absolute velocity, so a tool fed at v lags its command by 2 D v / w0 even
//    without cutting (docs/paper-notes.md item 8); relative damping is the usual spindle-holder physics.
//  - modal: any number of modes in x and y (tap-test form: natural frequency, damping ratio, modal
//    stiffness), each a deflection q relative to the commanded position,
//      q'' + 2 z w q' + w^2 q = w^2 F_dir / k - u''_dir,   tool centre = u + sum q.
//
// Integrators: double-shot (the paper's Eq. 19, explicit, force held over the step; refused where it
// is unstable) and exact (the exact discretisation of the linear oscillator over a step, stable for
// any w dt). With the exact integrator the input (force and command) can be held (zero-order) or
// extrapolated linearly from the last two steps (first-order), which removes the half-step delay
// of a held force in the regenerative loop.
#pragma once

#include <array>
#include <vector>

#include "dexelmill/geometry.hpp"
#include "dexelmill/state_io.hpp"

namespace dexelmill {

enum class StructureKind { rigid, sdof_x, modal };
enum class Integrator { double_shot, exact };
enum class DampingReference { absolute, relative };
enum class ForceHold { zero_order, first_order };

inline constexpr int kMaxModes = 16;

struct Mode {
  int direction = 0;          // 0: x, 1: y
  double frequency_hz = 100;  // natural frequency
  double damping = 0.05;      // ratio
  double stiffness = 1e7;     // N/m, modal stiffness
};

struct StructureParams {
  StructureKind kind = StructureKind::rigid;
  // sdof-x (Table 2 of the paper)
  double omega0 = 500.0;      // rad/s
  double damping = 0.1;       // ratio D
  double stiffness = 1.0e7;   // N/m, k0
  DampingReference damping_reference = DampingReference::absolute;
  // modal
  std::array<Mode, kMaxModes> modes{};
  int mode_count = 0;
  // both
  Integrator integrator = Integrator::exact;
  ForceHold force_hold = ForceHold::first_order;
};

const char* to_string(StructureKind kind) noexcept;
const char* to_string(Integrator integrator) noexcept;

// Largest w dt at which the double-shot scheme (Eq. 19) is stable for damping ratio zeta.
double double_shot_stability_limit(double zeta);
// Spectral radius of the double-shot scheme's homogeneous step matrix.
double double_shot_spectral_radius(double omega_dt, double zeta);

class Structure {
 public:
  // Compiles the discrete step matrices for the steps cycle / n, n = 1 .. max_steps_per_cycle
  // (allocates); the parameters are checked by Model::validate.
  void setup(const StructureParams& params, double cycle, int max_steps_per_cycle);
  // At rest at the commanded position u.
  void reset(Vec2 u) noexcept;
  // Tool-centre position for the cutting stage of this step.
  Vec2 position(Vec2 u) const noexcept;
  // Advances one step of cycle / n under the commanded position u (at the start of the step) and
  // the cutting force on the tool (N). `jump` is the part of the force that appeared or vanished
  // at a tooth's contact within the step just taken (add_force_since): it is held over the next
  // step but kept out of the first-order hold's slope, which would carry a step change forward
  // as a ramp to twice its height.
  void advance(Vec2 u, Vec2 force, int n, Vec2 jump = {}) noexcept;
  // A force that acted (constant) over the last `tau` seconds of the step just taken although the
  // step's input did not hold it: a tooth entered the material tau before the step's end
  // (negative: one left it). Its exact response is added to the state.
  void add_force_since(Vec2 force, double tau) noexcept;
  // Tool-centre velocity.
  Vec2 velocity() const noexcept;
  // Everything advance() changes: plain data, one value (the simulator's state holds it).
  struct OscillatorState {
    double x = 0.0, v = 0.0;  // absolute (sdof-x) or deflection (modal)
    double w_prev = 0.0;      // the input at the previous step
  };
  struct State {
    std::array<OscillatorState, kMaxModes> osc{};
    Vec2 u_prev{}, u_dot{}, u_ddot{};  // the commanded position and its rates (relative damping, modes)
  };
  const State& state() const noexcept { return s_; }
  // The state mirrored at y = 0 (the y components and the oscillators along y negated).
  void mirror_y() noexcept;
  void set_state(const State& s) noexcept { s_ = s; }

 private:
  struct Oscillator {  // compiled at set-up
    int direction = 0;
    double omega = 0.0, zeta = 0.0, stiffness = 0.0;
  };
  // z_{n+1} = phi z_n + g0 w_n + g1 (w_n - w_{n-1}) for one oscillator and one step size.
  struct Discrete {
    double phi[2][2]{};
    double g0[2]{}, g1[2]{};
  };
  double input(const Oscillator& o, Vec2 u, Vec2 force) const noexcept;
  // The force's part of the input: omega^2 f / k in the oscillator's direction.
  static double force_input(const Oscillator& o, Vec2 force) noexcept;
  // base plus each oscillator's `field` (x or v) in its direction; sdof-x replaces base.x.
  Vec2 combine(Vec2 base, double OscillatorState::*field) const noexcept;
  static Discrete discretise(const StructureParams& params, double omega, double zeta, double h);

  StructureParams params_;
  double cycle_ = 0.0;
  int max_steps_ = 1;
  int count_ = 0;
  std::array<Oscillator, kMaxModes> osc_{};
  std::vector<Discrete> table_;  // [(n - 1) * count_ + i]
  State s_;
};

}  // namespace dexelmill
