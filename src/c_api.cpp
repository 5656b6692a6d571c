#include "dexelmill/c_api.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <string>
#include <thread>

#include <fmt/format.h>

#include "dexelmill/analysis/engagement_tables.hpp"
#include "dexelmill/analysis/stability.hpp"
#include "dexelmill/process.hpp"
#include "dexelmill/config/scenario.hpp"

struct dexelmill_handle {
  dexelmill::Scenario scenario;
  std::unique_ptr<dexelmill::Process> process;
  dexelmill::ProcessOutput out;
  double max_rpm = 0.0;  // rev/min: within the smallest tooth pitch per step
  // The stability table, computed by `worker` from dexelmill_open on (sdm over the machine's
  // speeds takes seconds, minutes with many modes): the servo thread adopts it once `ready` is
  // set, the note is written before that and read after it.
  dexelmill::StabilityTable table;
  std::string control_note;
  std::string pending_note;  // what dexelmill_control_note says until the table is ready
  std::atomic<bool> ready{false}, cancel{false};
  bool adopted = false;  // the servo thread's
  // The tables of the engagements the controller measures in the cut (Controller::Out::
  // table_request): the servo thread posts the rounded engagement in `request`, the worker computes
  // its table after the straight cut's and offers it; the servo thread adopts what is offered.
  std::unique_ptr<dexelmill::analysis::EngagementTables> tables;  // the worker's
  std::atomic<std::uint64_t> request{0};
  std::atomic<const dexelmill::StabilityTable*> offered{nullptr};
  const dexelmill::StabilityTable* in_use = nullptr;  // the servo thread's
  std::thread worker;
  ~dexelmill_handle() {
    cancel.store(true);
    if (worker.joinable()) worker.join();
  }
};

extern "C" dexelmill_handle* dexelmill_open(const char* path, char* error, size_t error_size) {
  try {
    auto h = std::make_unique<dexelmill_handle>();
    h->scenario = dexelmill::load_scenario(path);
    // The CNC commands the path: "auto" takes the material model that follows any (as replay()).
    dexelmill::follow_any_path(h->scenario);
    // The CNC commands the speed: no process step may pass a tooth (replay() does the same).
    dexelmill::substep_within_pitch(h->scenario.model);
    h->max_rpm = dexelmill::max_rpm_within_pitch(h->scenario.model);
    h->process = std::make_unique<dexelmill::Process>(
        h->scenario.model,
        h->scenario.direction_given ? dexelmill::Process::Direction::fixed : dexelmill::Process::Direction::from_machine,
        &h->scenario.control);
    dexelmill_handle* raw = h.get();
    {
      double estimate = 0.0;
      try {
        estimate = dexelmill::analysis::stability_table_estimated_seconds(raw->scenario.straight_cut(),
                                                                          raw->scenario.control, 2);
      } catch (const std::exception&) {
        estimate = 0.0;  // the worker says what is wrong
      }
      raw->pending_note = fmt::format(
          "stability table: being computed beside the servo thread (estimated {:.3g} s on 2 threads; HAL pin "
          "dexelmill.table-ready rises when it is in use; until then the chatter control has no stable speed)",
          estimate);
    }
    raw->worker = std::thread([raw] {
      const auto t0 = std::chrono::steady_clock::now();
      std::string note;
      try {
        raw->table = dexelmill::analysis::stability_table(raw->scenario.straight_cut(), raw->scenario.control, &note, 2, &raw->cancel);
      } catch (const dexelmill::analysis::LobesCancelled&) {
        note = "stability table: cancelled (closed before it was ready)";
      } catch (const std::exception& e) {
        raw->table = {};
        note = std::string("stability table failed: ") + e.what() + "; the chatter control does not move the spindle";
      }
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      raw->control_note = fmt::format("{} (computed in {:.2f} s on 2 threads, beside the servo thread, from load)",
                                      note, seconds);
      const bool serve = !raw->table.empty();
      raw->ready.store(true, std::memory_order_release);
      if (!serve) return;
      // Then the engagements the controller asks for, as they come (polled: the servo thread only
      // stores a word).
      raw->tables = std::make_unique<dexelmill::analysis::EngagementTables>(raw->scenario.straight_cut(),
                                                                           raw->scenario.control, 2);
      std::uint64_t served = 0;
      while (!raw->cancel.load(std::memory_order_relaxed)) {
        const std::uint64_t want = raw->request.load(std::memory_order_relaxed);
        if (want == 0 || want == served) {
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
          continue;
        }
        served = want;
        try {
          const dexelmill::StabilityTable* t =
              raw->tables->get(dexelmill::analysis::EngagementTables::unpack(want), nullptr, &raw->cancel);
          if (t != nullptr) raw->offered.store(t, std::memory_order_release);
        } catch (const dexelmill::analysis::LobesCancelled&) {
          return;
        }
      }
    });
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
  // dexelmill's sign (> 0 counter-clockwise), as the process takes it; the direction comes from it.
  sim_in.spindle_rpm = in->rpm;
  const double depth = m.top_z - in->z_cmd * m.units_to_m;
  // No cut above the top or while disabled; a non-finite Z is passed on so that it is refused.
  sim_in.depth = !std::isfinite(depth) ? depth : (in->on != 0 && depth > 0.0) ? depth : 0.0;
  sim_in.programmed_rpm = std::isfinite(in->rpm_programmed) ? std::abs(in->rpm_programmed) : 0.0;
  sim_in.programmed_feed =
      std::isfinite(in->feed_programmed) && in->feed_programmed > 0.0 ? in->feed_programmed * m.units_to_m : -1.0;
  if (!h->adopted && h->ready.load(std::memory_order_acquire)) {
    h->process->adopt_table(&h->table);  // a pointer swap: the table was computed beside this loop
    h->adopted = true;
  }
  const Result r = h->process->update(sim_in, h->out);
  // The controller asks for the lobes of the engagement it measures: posted to the worker; what it
  // has computed is taken up (a pointer swap, the table stays with the handle).
  if (h->out.control.table_request.valid) {
    h->request.store(analysis::EngagementTables::pack(h->out.control.table_request.e), std::memory_order_relaxed);
  }
  if (const StabilityTable* t = h->offered.load(std::memory_order_acquire); t != nullptr && t != h->in_use) {
    h->process->adopt_table(t);
    h->in_use = t;
  }
  const Output& out = h->out.sim;
  const ChatterReading& ch = h->out.chatter;
  const Controller::Out& co = h->out.control;

  o->x_fb = (out.x + m.origin.x) / m.units_to_m;
  o->y_fb = (out.y + m.origin.y) / m.units_to_m;
  o->fx = out.fx;
  o->fy = out.fy;
  o->tq = out.torque;
  o->fz = out.fz;
  o->chip = out.chip_max;
  o->depth_used = h->out.depth;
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
  o->ctl_table_ready = h->adopted ? 1 : 0;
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

extern "C" const char* dexelmill_control_note(const dexelmill_handle* h) {
  if (!h->ready.load(std::memory_order_acquire)) return h->pending_note.c_str();
  return h->control_note.c_str();
}

extern "C" const char* dexelmill_halt_text(uint32_t bits) {
  for (const dexelmill::FlagText& f : dexelmill::flag_texts()) {
    if ((f.bit & dexelmill::flag::halting & bits) != 0) return f.meaning;
  }
  return "";
}

extern "C" int dexelmill_control_ready(const dexelmill_handle* h) {
  return h->ready.load(std::memory_order_acquire) ? 1 : 0;
}

extern "C" void dexelmill_close(dexelmill_handle* h) { delete h; }
