#include "dexelmill/process.hpp"

#include <cmath>
#include <cstring>
#include <type_traits>

#include "dexelmill/state_io.hpp"

namespace dexelmill {

namespace {
constexpr std::uint64_t kProcessMagic = 0x44584d50726f6332ull;  // "DXMProc2"
}  // namespace

Process::Process(const Model& model, Direction direction, const ControlParams* control, StabilityTable table)
    : fixed_(direction == Direction::fixed) {
  fixed_direction_ = model.clockwise ? -1 : 1;
  Model m = model;
  if (!fixed_) m.clockwise = false;  // until the first turn says otherwise
  sim_ = std::make_unique<Simulator>(m);
  model_ = &sim_->compiled()->given[model.clockwise ? 1 : 0];
  if (control != nullptr) control_ = std::make_unique<Controller>(*control, std::move(table), sim_->tool());
  reset();
}

void Process::reset() noexcept {
  sim_->reset();
  if (!fixed_) sim_->set_clockwise(false);  // undecided again (reset: nothing is cut)
  chosen_ = 0;
  reversed_ = false;
  monitor_.reset(simulator().tool());
  meter_.reset();
  if (control_) control_->reset();
}

Result Process::update(const ProcessInput& pin, ProcessOutput& out) noexcept {
  const double rpm = pin.spindle_rpm;
  const int dir = rpm > 0.0 ? 1 : rpm < 0.0 ? -1 : 0;  // NaN: 0, refused by the simulator
  Input in{pin.u_x, pin.u_y, rpm < 0.0 ? -rpm : rpm, pin.depth};
  if (dir != 0) {
    if (fixed_) {
      reversed_ = reversed_ || dir != fixed_direction_;
      if (chosen_ == 0 && !reversed_) chosen_ = dir;
    } else if (chosen_ == 0) {
      chosen_ = dir;
      // The first turn, clockwise: the simulator takes that frame (nothing can have been cut while
      // the spindle stood); where it cannot, the cut stops as for a reversal.
      if (dir < 0 && !sim_->set_clockwise(true)) reversed_ = true;
    } else {
      reversed_ = reversed_ || dir != chosen_;
    }
  }
  if (reversed_) in.depth = 0.0;  // the tool follows the command, nothing is cut
  out.depth = in.depth;
  Result r = sim_->update(in, out.sim);
  if (reversed_) {
    out.sim.flags |= flag::spindle_reversed;
    if (r == Result::ok || r == Result::capacity_reached) r = Result::halted;
  }
  monitor_.observe(out.sim, in.spindle_rpm);
  out.chatter = {monitor_.chatter(), monitor_.frequency_rad_s(), monitor_.level_m(), monitor_.growth_per_s()};
  meter_.observe(out.sim, sim_->mirror_y(), sim_->tool(), in.depth);
  if (control_) {
    Controller::In ci;
    ci.t = out.sim.t;
    ci.programmed_rpm = pin.programmed_rpm >= 0.0 ? pin.programmed_rpm : in.spindle_rpm;
    ci.rpm = in.spindle_rpm;
    ci.depth = pin.depth;  // as commanded (a reversed spindle's cut is stopped by the simulator's input)
    ci.fx = out.sim.fx_mean;  // over the cycle's steps: the controller takes the mean over the cut's period
    ci.fy = out.sim.fy_mean;
    ci.u_x = pin.u_x;
    ci.u_y = pin.u_y;
    ci.programmed_feed = pin.programmed_feed;
    ci.chatter = monitor_.chatter();
    ci.engagement = meter_.last();
    control_->update(ci, out.control);
  } else {
    out.control = Controller::Out{};
  }
  return r;
}

std::size_t Process::state_capacity() const noexcept {
  return sizeof(kProcessMagic) + sizeof(ChatterMonitor) + sizeof(EngagementMeter) + sizeof(Controller::State) +
         2 * sizeof(int) +
         sim_->state_capacity();
}

std::size_t Process::save_state(void* buffer, std::size_t size) const noexcept {
  static_assert(std::is_trivially_copyable_v<ChatterMonitor> && std::is_trivially_copyable_v<Controller::State> &&
                std::is_trivially_copyable_v<EngagementMeter>);
  StateWriter w(buffer, size);
  w.value(kProcessMagic);
  w.value(monitor_);
  w.value(meter_);
  w.value(control_ ? control_->state() : Controller::State{});
  w.value(chosen_);
  w.value(static_cast<int>(reversed_ ? 1 : 0));
  if (!w.ok()) return 0;
  const std::size_t used = w.size();
  const std::size_t k = sim_->save_state(static_cast<std::uint8_t*>(buffer) + used, size - used);
  return k == 0 ? 0 : used + k;
}

Result Process::load_state(const void* buffer, std::size_t size) noexcept {
  StateReader r(buffer, size);
  std::uint64_t magic = 0;
  ChatterMonitor monitor;
  EngagementMeter meter;
  Controller::State cs;
  int chosen = 0, reversed = 0;
  r.value(magic);
  r.value(monitor);
  r.value(meter);
  r.value(cs);
  r.value(chosen);
  r.value(reversed);
  if (!r.ok() || magic != kProcessMagic || chosen < -1 || chosen > 1 || (fixed_ && chosen == -fixed_direction_)) {
    return Result::invalid_input;  // nothing changed
  }
  // The simulator in the saved run's frame before its state is read (a fresh process is still
  // counter-clockwise): its fingerprint covers the frame.
  if (!fixed_) {
    sim_->reset();
    sim_->set_clockwise(chosen < 0);
  }
  const std::size_t used = r.size();
  if (sim_->load_state(static_cast<const std::uint8_t*>(buffer) + used, size - used) != Result::ok) {
    reset();
    return Result::invalid_input;
  }
  monitor_ = monitor;
  meter_ = meter;
  if (control_) control_->set_state(cs);
  chosen_ = chosen;
  reversed_ = reversed != 0;
  return Result::ok;
}

}  // namespace dexelmill
