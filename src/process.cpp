#include "dexelmill/process.hpp"

#include <cmath>
#include <cstring>
#include <type_traits>

#include "dexelmill/state_io.hpp"

namespace dexelmill {

namespace {
constexpr std::uint64_t kProcessMagic = 0x44584d50726f6331ull;  // "DXMProc1"
}  // namespace

Process::Process(const Model& model, Direction direction, const ControlParams* control, StabilityTable table)
    : model_(model), fixed_(direction == Direction::fixed) {
  if (fixed_) {
    fixed_direction_ = model.clockwise ? -1 : 1;
    sim_[model.clockwise ? 1 : 0] = std::make_unique<Simulator>(model);
  } else {
    Model ccw = model, cw = model;
    ccw.clockwise = false;
    cw.clockwise = true;
    sim_[0] = std::make_unique<Simulator>(ccw);
    sim_[1] = std::make_unique<Simulator>(cw);
  }
  const Tool& tool = (sim_[0] ? *sim_[0] : *sim_[1]).tool();
  if (control != nullptr) control_ = std::make_unique<Controller>(*control, std::move(table), tool.teeth);
  reset();
}

void Process::reset() noexcept {
  for (auto& s : sim_) {
    if (s) s->reset();
  }
  chosen_ = 0;
  reversed_ = false;
  active_ = fixed_ ? (fixed_direction_ < 0 ? 1 : 0) : 0;
  monitor_.reset(simulator().tool().period_angle, simulator().tool().teeth);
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
    r = sim_[0]->update(in, out.sim);
  } else {
    r = sim_[active_]->update(in, out.sim);
  }
  if (reversed_) {
    out.sim.flags |= flag::spindle_reversed;
    if (r == Result::ok || r == Result::capacity_reached) r = Result::halted;
  }
  monitor_.observe(out.sim, in.spindle_rpm);
  out.chatter = {monitor_.chatter(), monitor_.frequency_rad_s(), monitor_.level_m(), monitor_.growth_per_s()};
  if (control_) {
    Controller::In ci;
    ci.t = out.sim.t;
    ci.programmed_rpm = pin.programmed_rpm >= 0.0 ? pin.programmed_rpm : in.spindle_rpm;
    ci.rpm = in.spindle_rpm;
    ci.depth = pin.depth;  // as commanded (a reversed spindle's cut is stopped by the simulator's input)
    ci.fx = out.sim.fx;
    ci.fy = out.sim.fy;
    ci.chatter = monitor_.chatter();
    control_->update(ci, out.control);
  } else {
    out.control = Controller::Out{};
  }
  return r;
}

std::size_t Process::state_capacity() const noexcept {
  std::size_t n = sizeof(kProcessMagic) + sizeof(ChatterMonitor) + sizeof(Controller::State) + 3 * sizeof(int) +
                  2 * sizeof(std::uint64_t);
  for (const auto& s : sim_) {
    if (s) n += s->state_capacity();
  }
  return n;
}

std::size_t Process::save_state(void* buffer, std::size_t size) const noexcept {
  static_assert(std::is_trivially_copyable_v<ChatterMonitor> && std::is_trivially_copyable_v<Controller::State>);
  StateWriter w(buffer, size);
  w.value(kProcessMagic);
  w.value(monitor_);
  w.value(control_ ? control_->state() : Controller::State{});
  const int values[3] = {chosen_, active_, reversed_ ? 1 : 0};
  for (int v : values) w.value(v);
  if (!w.ok()) return 0;
  std::size_t used = w.size();
  auto* p = static_cast<std::uint8_t*>(buffer);
  for (const auto& s : sim_) {
    if (!s) continue;
    // Each simulator's bytes behind their count.
    if (size - used < sizeof(std::uint64_t)) return 0;
    const std::size_t k = s->save_state(p + used + sizeof(std::uint64_t), size - used - sizeof(std::uint64_t));
    if (k == 0) return 0;
    const std::uint64_t count = k;
    std::memcpy(p + used, &count, sizeof count);
    used += sizeof count + k;
  }
  return used;
}

Result Process::load_state(const void* buffer, std::size_t size) noexcept {
  StateReader r(buffer, size);
  std::uint64_t magic = 0;
  r.value(magic);
  ChatterMonitor monitor;
  Controller::State cs;
  int values[3] = {0, 0, 0};
  r.value(monitor);
  r.value(cs);
  for (int& v : values) r.value(v);
  if (!r.ok() || magic != kProcessMagic || values[1] < 0 || values[1] > 1 || !sim_[values[1]]) {
    return Result::invalid_input;  // nothing changed
  }
  std::size_t used = r.size();
  const auto* p = static_cast<const std::uint8_t*>(buffer);
  for (auto& s : sim_) {
    if (!s) continue;
    std::uint64_t count = 0;
    if (size - used < sizeof count) {
      reset();
      return Result::invalid_input;
    }
    std::memcpy(&count, p + used, sizeof count);
    used += sizeof count;
    if (count > size - used || s->load_state(p + used, static_cast<std::size_t>(count)) != Result::ok) {
      reset();
      return Result::invalid_input;
    }
    used += static_cast<std::size_t>(count);
  }
  if (used != size) {
    reset();
    return Result::invalid_input;
  }
  monitor_ = monitor;
  if (control_) control_->set_state(cs);
  chosen_ = values[0];
  active_ = values[1];
  reversed_ = values[2] != 0;
  return Result::ok;
}

}  // namespace dexelmill
