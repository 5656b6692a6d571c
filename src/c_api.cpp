#include "dexelmill/c_api.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <string>

#include "dexelmill/analysis/lobes.hpp"
#include "dexelmill/process.hpp"
#include "dexelmill/config/scenario.hpp"

struct dexelmill_handle {
  dexelmill::Scenario scenario;
  std::unique_ptr<dexelmill::Process> process;
  std::string control_note;
  dexelmill::ProcessOutput out;
  double max_rpm = 0.0;  // rev/min: within the smallest tooth pitch per step
};

extern "C" dexelmill_handle* dexelmill_open(const char* path, char* error, size_t error_size) {
  try {
    auto h = std::make_unique<dexelmill_handle>();
    h->scenario = dexelmill::load_scenario(path);
    // The CNC commands the speed: no process step may pass a tooth (replay() does the same).
    dexelmill::substep_within_pitch(h->scenario.model);
    h->max_rpm = dexelmill::max_rpm_within_pitch(h->scenario.model);
    dexelmill::StabilityTable table = dexelmill::analysis::stability_table(h->scenario, &h->control_note, 2);
    h->process = std::make_unique<dexelmill::Process>(
        h->scenario.model,
        h->scenario.direction_given ? dexelmill::Process::Direction::fixed : dexelmill::Process::Direction::from_machine,
        &h->scenario.control, std::move(table));
    return h.release();
  } catch (const std::exception& e) {
    if (error != nullptr && error_size > 0) std::snprintf(error, error_size, "%s", e.what());
  } catch (...) {
    if (error != nullptr && error_size > 0) std::snprintf(error, error_size, "unknown error");
  }
  return nullptr;
}

extern "C" int dexelmill_update(dexelmill_handle* h, const dexelmill_input* in, dexelmill_output* o) {
  using namespace dexelmill;
  const MachineMap& m = h->scenario.machine;
  ProcessInput sim_in;
  sim_in.u_x = in->x_cmd * m.units_to_m - m.origin.x;
  sim_in.u_y = in->y_cmd * m.units_to_m - m.origin.y;
  // LinuxCNC's sign (spindle.N.speed-out > 0 for M3, clockwise) into dexelmill's (> 0
  // counter-clockwise); the process takes the direction from it.
  sim_in.spindle_rpm = -in->rpm;
  const double depth = m.top_z - in->z_cmd * m.units_to_m;
  // No cut above the top or while disabled; a non-finite Z is passed on so that it is refused.
  sim_in.depth = !std::isfinite(depth) ? depth : (in->on != 0 && depth > 0.0) ? depth : 0.0;
  sim_in.programmed_rpm = std::isfinite(in->rpm_programmed) ? std::abs(in->rpm_programmed) : 0.0;
  const Result r = h->process->update(sim_in, h->out);
  const Output& out = h->out.sim;
  const ChatterReading& ch = h->out.chatter;
  const Controller::Out& co = h->out.control;

  o->x_fb = (out.x + m.origin.x) / m.units_to_m;
  o->y_fb = (out.y + m.origin.y) / m.units_to_m;
  o->fx = out.fx;
  o->fy = out.fy;
  o->tq = out.torque;
  o->chip = out.chip_max;
  o->depth_used = sim_in.depth;
  o->chatter_on = ch.on ? 1 : 0;
  o->chatter_freq = ch.frequency_rad_s;
  o->chatter_lvl = ch.level_m;
  o->chatter_rate = ch.growth_per_s;
  o->ctl_stable_rpm = co.stable_rpm;
  o->ctl_critical_depth = co.critical_depth;
  o->ctl_override = co.spindle_override;
  o->ctl_feed_scale = co.feed_scale;
  o->ctl_force = co.force;
  o->ctl_no_stable = co.no_stable_speed ? 1 : 0;
  o->ctl_changes = co.speed_changes;
  o->n_dexels = out.dexels;
  o->flag_bits = out.flags;
  o->capacity_hit = (out.flags & flag::capacity_reached) ? 1 : 0;
  o->step_unreliable = (out.flags & flag::unreliable_step) ? 1 : 0;
  o->rpm_within_pitch = h->max_rpm;
  o->result = static_cast<int>(r);
  o->sim_u_x = sim_in.u_x;
  o->sim_u_y = sim_in.u_y;
  o->sim_rpm = sim_in.spindle_rpm;
  o->sim_depth = sim_in.depth;
  return static_cast<int>(r);
}

extern "C" double dexelmill_cycle_time(const dexelmill_handle* h) { return h->scenario.model.cycle_time(); }

extern "C" const char* dexelmill_control_note(const dexelmill_handle* h) { return h->control_note.c_str(); }

extern "C" void dexelmill_close(dexelmill_handle* h) { delete h; }
