// The workpiece as a concept: what the simulator's cutting stage asks of a material model. One
// implementation per material model, each owning its kernels:
//   ParallelDexels (parallel_dexels.hpp)  the paper's field: dexels along x, one interval each
//   DexelGrid      (dexel_grid.hpp)       the general workpiece: two families of lines, intervals
// The simulator is a template over it (resolved at set-up, no virtual call per dexel): the tooth
// loop, the forces and the structure are written once.
//
// The narrow interface: a tooth's sweep over one process step in, its chip out (the material it
// passed removed); the chip as the tooth saw the material before its pass (the contact's time
// within a step); the disc's reach into the material (entries, a standing spindle); area,
// reset, save/load of the state.
#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>

#include "dexelmill/dexel_field.hpp"
#include "dexelmill/geometry.hpp"
#include "dexelmill/state_io.hpp"

namespace dexelmill {

// What every tooth of one process step shares: the kinematics stage's result.
struct StepContext {
  Vec2 tcp0{}, tcp1{}, dT{};  // tool centre at the start and end of the step
  double dphi = 0.0, inv_dphi = 0.0;
  double drift = 0.0;         // m/rad, advance of the centre in x per radian of spindle turn
  bool arc = false;           // edges move on arcs (scheme arc with a turning spindle)
  bool short_asin = false;    // the turn is small enough for the short arcsine series
};

// One tooth's edge over the step: from e0 (direction dir0 from the centre) to e1 (dir1); phi0
// the tooth's spindle angle at the step's start; me the tooth as an observer of the material.
struct ToothSweep {
  int tooth = 0;
  Vec2 e0{}, e1{}, dir0{}, dir1{};
  double phi0 = 0.0;
  Observer me{};
};

// What a cut reports besides the chip: the dexels (lines) that lost material, and flags
// (flag::capacity_reached, flag::intervals_exhausted).
struct CutReport {
  std::uint32_t cutting = 0;
  std::uint32_t flags = 0;
};

template <class W>
concept Workpiece = requires(W& w, const W& cw, const StepContext& ctx, const ToothSweep& t, CutReport* report,
                             Vec2 p, double r, Observer me, StateWriter& out, StateReader& in) {
  // Removes what the tooth's edge passes in the step and returns its chip at e1 (m); held: the
  // tooth's chip of the last step (the paper's scheme holds it over a step that cut no dexel).
  { w.cut(ctx, t, r, report) } -> std::same_as<double>;
  // The chip at edge position e (direction dir from the centre at tcp, coming from e0) as tooth me
  // saw the material before its pass.
  { cw.chip_before(p, p, p, p, me) } -> std::same_as<double>;
  // How far the disc (centre, radius) reaches into the material where a cut would start, and how
  // much of it lies in the material (m).
  { cw.entry_reach(p, r) } -> std::same_as<double>;
  { cw.overlap(p, r) } -> std::same_as<double>;
  { cw.area() } -> std::same_as<double>;
  { cw.dexel_count() } -> std::same_as<std::size_t>;
  { cw.bytes() } -> std::same_as<std::size_t>;
  { cw.max_state_bytes() } -> std::same_as<std::size_t>;
  { w.reset() };
  { w.place() };  // the tool was (re)placed (a new run): search hints start afresh
  { cw.save(out) };
  { w.load(in) };
  { w.copy_state_from(cw) };
};

}  // namespace dexelmill
