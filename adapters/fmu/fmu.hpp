// dexelmill as an FMU: one C++ instance behind the FMI 2.0 and FMI 3.0 co-simulation interfaces
// (fmi2.cpp, fmi3.cpp stay thin). The variables come from the key table (keys.hpp): every scalar
// scenario key is a parameter; the model description is written from the same list.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dexelmill/output_fields.hpp"
#include "dexelmill/process.hpp"
#include "dexelmill/keys.hpp"
#include "dexelmill/config/scenario.hpp"

namespace dexelmill::fmu {

enum class Type { real, integer, boolean, string };
enum class Causality { parameter, input, output, independent };

// FMI status codes (the same numbers in FMI 2 and 3).
enum class Status { ok = 0, warning = 1, discard = 2, error = 3, fatal = 4 };

// The output variables: the fields kFmuOutputs (dexelmill/output_fields.hpp), then the update's result.
inline constexpr int kResultOutput = static_cast<int>(kFmuOutputs.size());
enum class In { u_x, u_y, u_z, spindle_rpm, depth };

struct Variable {
  std::string name;
  unsigned vr = 0;  // value reference: the index in variables()
  Type type = Type::real;
  Causality causality = Causality::parameter;
  std::string unit;
  std::string description;
  double start = 0.0;      // real, integer, boolean
  std::string start_text;  // string
  const Key* key = nullptr;  // a scenario key (parameters from the table)
  int element = -1;          // a pair's element (0, 1), else -1
  int in = -1, out = -1;     // In index; out: index in kFmuOutputs, kResultOutput for result
};

// Every variable: inputs, outputs, then the parameters (scenario_file, z_input, input_timing, then
// the table's keys in its order), last the independent variable `time`. Value references are the
// indices.
const std::vector<Variable>& variables();
// A fingerprint of the variable list, as FMI 2's guid and FMI 3's instantiationToken.
const std::string& token();
// modelDescription.xml for FMI version 2 or 3.
std::string model_description(int fmi_version);

// Called with FMI's status numbers; category "logStatusError", "logStatusWarning" or "logEvents".
using LogFn = void (*)(void* env, const char* instance, Status status, const char* category, const char* message);

class Instance {
 public:
  Instance(std::string name, std::string resources, LogFn fn, void* env);

  Status set_real(unsigned vr, double v);
  Status set_integer(unsigned vr, int v);
  Status set_boolean(unsigned vr, bool v);
  Status set_string(unsigned vr, const char* v);
  Status get_real(unsigned vr, double& v) const;
  Status get_integer(unsigned vr, int& v) const;
  Status get_boolean(unsigned vr, bool& v) const;
  Status get_string(unsigned vr, const char*& v) const;

  // FMI 2's fmi2SetRealInputDerivatives (canInterpolateInputs): the first time derivative of a
  // real input at the step's start, used with input_timing = "step_start". Higher orders are
  // ignored with a warning.
  Status set_input_derivative(unsigned vr, int order, double value);

  void set_start_time(double t) noexcept { if (mode_ == Mode::instantiated) time_ = t; }
  Status enter_initialization();
  // Reads the scenario (scenario_file, else resources/default.toml, with the parameters that differ
  // from their start values as overrides), builds the simulator and places the tool: at the inputs
  // the importer set before, the others from the scenario at t = 0 (path.start, cutting.depth,
  // spindle.rpm). A placement inside the material is an error.
  Status exit_initialization();
  // Whole cycles only: h = n * dt * substeps (h > 0), run as n cycles. The inputs are ramped from
  // the last step's command to the values set (first-order hold, input_timing "step_end"; the same
  // for "step_start" without derivatives, which reaches the value one step late), or follow
  // value + derivative * (t - t_step) ("step_start" with input derivatives). No allocation.
  Status do_step(double t, double h);
  Status terminate();
  Status reset();
  double time() const noexcept { return time_; }

  // FMU state: the simulator's state (Simulator::save_state) and the FMU's own values.
  std::size_t state_size() const noexcept;
  Status save_state(std::uint8_t* buffer, std::size_t size) const;
  Status load_state(const std::uint8_t* buffer, std::size_t size);

  void set_logging(bool on) noexcept { logging_ = on; }
  void set_log(LogFn fn, void* env) noexcept {
    log_ = fn;
    env_ = env;
  }
  // Logs through the importer's callback (fixed buffer: no allocation).
  void log(Status s, const char* fmt, ...) const __attribute__((format(printf, 3, 4)));
  const std::string& name() const noexcept { return name_; }

 private:
  enum class Mode { instantiated, initialization, step, terminated };

 public:
  // The command of each real input at the end of the last step (the ramp's start), and the
  // importer's input derivatives: plain data, saved with the FMU state.
  struct Hold {
    double command[5] = {};
    double derivative[5] = {};
    bool has_derivative[5] = {};
    bool set_before_init[5] = {};  // the importer set the input before initialization ended
  };

 private:
  Status place();
  double input(In k) const noexcept { return num_[in_vr_[static_cast<int>(k)]]; }
  // Input k's command in cycle c of a step of n cycles.
  double command(int k, int c, int n) const noexcept;
  // The workpiece's top (m): workpiece.z[1] of a layered workpiece, else machine.top_z.
  double top_z() const noexcept;
  // The depth of cut for the command of u_z (z_input) or of depth.
  double depth_of(double command_z_or_depth) const noexcept;
  Status check_vr(unsigned vr, Type type, const char* what) const;
  Status settable(const Variable& v) const;
  Status set_number(unsigned vr, Type type, double value);
  void write_outputs(const ProcessOutput& o, Result r);
  // The parameter at index i into settings (table.key = its value) when it differs from its start.
  void setting_of(const Variable& v, std::size_t i, Value& settings) const;

  std::string name_;
  std::string resources_;  // directory, with a trailing '/'
  LogFn log_;
  void* env_;
  bool logging_ = false;
  Mode mode_ = Mode::instantiated;
  std::vector<double> num_;        // real, integer, boolean values, by value reference
  std::vector<std::string> str_;   // string values
  Scenario scenario_;
  std::unique_ptr<Process> process_;
  ProcessOutput out_;
  double direction_ = 1.0;  // the scenario's direction: -1 clockwise (the sign of the speed it starts at)
  Hold hold_;
  std::size_t vr_scenario_file_ = 0, vr_z_input_ = 0, vr_input_timing_ = 0;
  bool inputs_at_start_ = false;  // input_timing = "step_start"
  double time_ = 0.0;
  double cycle_ = 0.0;
  std::size_t in_vr_[5] = {};
  std::size_t out_vr_[kFmuOutputs.size() + 1] = {};
  std::array<FieldView, kFmuOutputs.size()> fmu_fields_ = [] {
    std::array<FieldView, kFmuOutputs.size()> f{};
    for (std::size_t k = 0; k < f.size(); ++k) f[k] = find_field(kFmuOutputs[k]);
    return f;
  }();
};

// FMI's opaque FMU state, shared by both interfaces: the bytes of Instance::save_state. These run
// outside doStep (they allocate the state object).
Status get_fmu_state(Instance& in, void** state);  // a new state when *state is null, else reused
Status set_fmu_state(Instance& in, const void* state);
void free_fmu_state(void** state);
Status fmu_state_size(const void* state, std::size_t* size);
Status serialize_fmu_state(Instance& in, const void* state, std::uint8_t* out, std::size_t size);
Status deserialize_fmu_state(const std::uint8_t* bytes, std::size_t size, void** state);

}  // namespace dexelmill::fmu
