// The process loop every adapter runs, once per cycle (Ruckig's update(input, output)):
//
//   spindle direction -> simulator (kinematics -> cutting -> forces -> structure)
//                     -> online chatter monitor, engagement meter
//                     -> controller (stable speed, adaptive feed)
//
// The HAL component (through the C API), the FMU, Python, `dexelmill run` and `dexelmill replay`
// all call Process::update, so that all of them flag the same cycle and hold the same force.
// Adapters only map their own units and signs onto ProcessInput and their outputs from
// ProcessOutput.
//
// Spindle direction, one convention in every API: ProcessInput::spindle_rpm is signed, > 0
// counter-clockwise seen from +z (M4 on a usual machine), < 0 clockwise (M3). The direction is
// decided once per run: by the model (Model::clockwise) when the scenario gives it
// (Direction::fixed), or by the spindle's first turn (Direction::from_machine: one simulator,
// built counter-clockwise and turned into the clockwise one at a clockwise first turn,
// Simulator::set_clockwise). A spindle that turns the other way afterwards stops the cut
// (flag::spindle_reversed, Result::halted): the material model holds one direction per run.
// Before the spindle first turns, the tool follows the command and nothing is cut.
//
// After construction nothing here allocates, throws, locks or prints.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "dexelmill/chatter_monitor.hpp"
#include "dexelmill/control.hpp"
#include "dexelmill/engagement.hpp"
#include "dexelmill/io.hpp"
#include "dexelmill/simulator.hpp"

namespace dexelmill {

struct ProcessInput {
  double u_x = 0.0, u_y = 0.0;  // m, commanded tool-centre position
  double spindle_rpm = 0.0;     // rev/min, signed: > 0 counter-clockwise seen from +z
  double depth = 0.0;           // m, axial depth of cut
  // rev/min, the programme's speed without the override (magnitude), for the controller;
  // < 0: |spindle_rpm|.
  double programmed_rpm = -1.0;
  // m/s, the programme's path speed at feed scale 1 (F without override, along the move's XYZ
  // direction; LinuxCNC's motion.requested-vel), for the adaptive feed; < 0: unknown.
  double programmed_feed = -1.0;
};

// The online monitor's reading after the cycle.
struct ChatterReading {
  bool on = false;                  // the online flag (ChatterMonitor::chatter)
  double frequency_rad_s = 0.0;     // 0 while the flag is down
  double level_m = 0.0;             // RMS of the third differences, last block
  double growth_per_s = 0.0;        // fitted growth rate, 0 before a fit
};

struct ProcessOutput {
  Output sim;               // the simulator's output (positions, forces, flags)
  ChatterReading chatter;
  Controller::Out control;  // the controller's commands (neutral when there is none)
  double depth = 0.0;       // m, the depth of cut the simulator was given (0 after a reversal)
};

class Process {
 public:
  enum class Direction { fixed, from_machine };
  // model: validated here (ConfigError). control: null for no controller (the monitor still
  // runs); otherwise the controller's parameters and its stability table (empty: no stable speed).
  Process(const Model& model, Direction direction, const ControlParams* control = nullptr,
          StabilityTable table = {});

  // One cycle. The first call after construction or reset() only places the tool.
  Result update(const ProcessInput& in, ProcessOutput& out) noexcept;
  // Back to the initial workpiece, an undecided direction, a fresh monitor and controller.
  void reset() noexcept;

  // The simulator (before the spindle has turned under Direction::from_machine: in the
  // counter-clockwise frame).
  const Simulator& simulator() const noexcept { return *sim_; }
  Simulator& simulator() noexcept { return *sim_; }
  const ChatterMonitor& monitor() const noexcept { return monitor_; }
  // The engagement of the present cut, measured over the last revolutions (the controller's).
  const MeasuredEngagement& engagement() const noexcept { return meter_.last(); }
  const Controller* controller() const noexcept { return control_.get(); }
  // The controller's stability table from now on (Controller::adopt): one computed outside the
  // real-time loop after set-up. A pointer swap; *table must outlive the process's use of it.
  void adopt_table(const StabilityTable* table) noexcept {
    if (control_) control_->adopt(table);
  }
  // The run's direction once the spindle has turned: +1 counter-clockwise, -1 clockwise; 0 before
  // (and under Direction::fixed while it has only turned the wrong way).
  int direction() const noexcept { return chosen_; }
  const Model& model() const noexcept { return *model_; }

  // The whole loop's state (simulator, monitor, controller, direction) into or from a buffer; the
  // same contract as Simulator::save_state / load_state (a state of another model is refused).
  std::size_t state_capacity() const noexcept;
  std::size_t save_state(void* buffer, std::size_t size) const noexcept;
  Result load_state(const void* buffer, std::size_t size) noexcept;

 private:
  const Model* model_ = nullptr;  // as given: in the simulator's compiled model
  std::unique_ptr<Simulator> sim_;
  ChatterMonitor monitor_;
  EngagementMeter meter_;
  std::unique_ptr<Controller> control_;
  bool fixed_ = false;
  int fixed_direction_ = 1;
  // state
  int chosen_ = 0;
  bool reversed_ = false;
};

}  // namespace dexelmill
