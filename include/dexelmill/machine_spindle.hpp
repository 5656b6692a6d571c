// A simulator whose spindle direction comes from the machine (the CNC's signed spindle speed),
// for the adapters that face a CNC (the HAL component through the C API, and the replay of its
// recordings, which must decide exactly as it did).
//
// The model is built for one direction (Model::clockwise mirrors the frame), so both are built at
// set-up and the one the spindle first turns in is used from then on. A scenario that gives
// spindle.direction fixes it: a spindle turning the other way then stops the cut, as does a
// reversal after the first turn (flag::spindle_reversed): the material model holds one direction
// per run. Inputs before the spindle first turns go to both (nothing is cut while it stands).
#pragma once

#include <memory>

#include "dexelmill/simulator.hpp"

namespace dexelmill {

class MachineSpindle {
 public:
  // fixed: the scenario gave the direction (model.clockwise); otherwise the machine decides.
  MachineSpindle(const Model& model, bool fixed);

  // in.spindle_rpm is signed here: > 0 counter-clockwise seen from +z (M4 on a usual machine),
  // < 0 clockwise (M3). Never allocates.
  Result update(Input in, Output& out) noexcept;
  void reset() noexcept;

  const Simulator& active() const noexcept { return *sim_[active_]; }
  // +1 counter-clockwise, -1 clockwise, 0 not decided yet (the spindle has not turned).
  int direction() const noexcept { return chosen_; }

 private:
  std::unique_ptr<Simulator> sim_[2];  // [0] counter-clockwise, [1] clockwise (null when fixed)
  bool fixed_ = false;
  int fixed_direction_ = 1;
  int chosen_ = 0;
  int active_ = 0;
  bool reversed_ = false;
};

}  // namespace dexelmill
