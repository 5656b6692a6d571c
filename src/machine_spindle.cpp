#include "dexelmill/machine_spindle.hpp"

namespace dexelmill {

MachineSpindle::MachineSpindle(const Model& model, bool fixed) : fixed_(fixed) {
  if (fixed) {
    fixed_direction_ = model.clockwise ? -1 : 1;
    active_ = model.clockwise ? 1 : 0;
    sim_[active_] = std::make_unique<Simulator>(model);
    return;
  }
  Model ccw = model, cw = model;
  ccw.clockwise = false;
  cw.clockwise = true;
  sim_[0] = std::make_unique<Simulator>(ccw);
  sim_[1] = std::make_unique<Simulator>(cw);
}

void MachineSpindle::reset() noexcept {
  for (auto& s : sim_) {
    if (s) s->reset();
  }
  chosen_ = 0;
  reversed_ = false;
  if (!fixed_) active_ = 0;
}

Result MachineSpindle::update(Input in, Output& out) noexcept {
  const double rpm = in.spindle_rpm;
  const int dir = rpm > 0.0 ? 1 : rpm < 0.0 ? -1 : 0;  // NaN: 0, refused below as invalid input
  in.spindle_rpm = rpm < 0.0 ? -rpm : rpm;
  if (dir != 0) {
    if (fixed_) {
      reversed_ = reversed_ || dir != fixed_direction_;
    } else if (chosen_ == 0) {
      chosen_ = dir;
      active_ = dir > 0 ? 0 : 1;
    } else {
      reversed_ = reversed_ || dir != chosen_;
    }
  }
  if (reversed_) in.depth = 0.0;  // the tool follows the command, nothing is cut
  Result r = Result::ok;
  if (!fixed_ && chosen_ == 0) {
    // Not decided: both follow (the spindle stands; neither cuts).
    Output other;
    sim_[1]->update(in, other);
    r = sim_[0]->update(in, out);
  } else {
    r = sim_[active_]->update(in, out);
  }
  if (reversed_) {
    out.flags |= flag::spindle_reversed;
    if (r == Result::ok || r == Result::capacity_reached) r = Result::halted;
  }
  return r;
}

}  // namespace dexelmill
