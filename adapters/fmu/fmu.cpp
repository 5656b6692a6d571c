#include "fmu.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <limits>
#include <new>
#include <type_traits>

namespace dexelmill::fmu {

namespace {

std::string unit_of(const Key& k) { return k.unit == "N m" ? "N.m" : std::string(k.unit); }

std::vector<Variable> make_variables() {
  std::vector<Variable> v;
  const auto add = [&](Variable x) {
    x.vr = static_cast<unsigned>(v.size());
    v.push_back(std::move(x));
  };
  const auto input = [&](In i, const char* name, const char* unit, double start, const char* what) {
    Variable x;
    x.name = name;
    x.causality = Causality::input;
    x.unit = unit;
    x.start = start;
    x.description = what;
    x.in = static_cast<int>(i);
    add(x);
  };
  input(In::u_x, "u_x", "m", key("path.start").value,
        "commanded tool-centre x (input_timing: at the step's end or start); not set before initialization ends: "
        "the scenario's path.start");
  input(In::u_y, "u_y", "m", key("path.start").value2, "commanded tool-centre y (as u_x)");
  input(In::u_z, "u_z", "m", 0.0,
        "commanded tool-tip height (z_input = true): depth = top - u_z, top = workpiece.z[1] or machine.top_z");
  input(In::spindle_rpm, "spindle_rpm", "rev/min", key("spindle.rpm").value,
        "spindle speed, signed as in every dexelmill interface: > 0 counter-clockwise seen from +z (M4), < 0 "
        "clockwise (M3); it must turn as the scenario's spindle.direction (a reversal halts the cut: flag "
        "spindle_reversed); not set before initialization ends: spindle.rpm in spindle.direction");
  input(In::depth, "depth", "m", key("cutting.depth").value, "axial depth of cut (z_input = false)");
  // The outputs: fields of dexelmill/output_fields.hpp (name, unit, type and meaning from there), and
  // the update's result code.
  const auto output = [&](int o, const char* name, Type type, std::string unit, std::string what) {
    Variable x;
    x.name = name;
    x.causality = Causality::output;
    x.type = type;
    for (char& c : unit) c = c == ' ' ? '.' : c;  // FMI's unit names: N.m
    x.unit = unit;
    x.description = std::move(what);
    x.out = o;
    add(x);
  };
  for (std::size_t k = 0; k < kFmuOutputs.size(); ++k) {
    const FieldView f = find_field(kFmuOutputs[k]);
    const Type type = f.type == FieldType::boolean ? Type::boolean : f.type == FieldType::real ? Type::real : Type::integer;
    std::string what = f.meaning;
    if (std::string_view(f.name) == "flags") {
      what = "the flag bits of the step's last cycle, their sum:";
      for (const FlagText& ft : flag_texts()) what += fmt::format(" {} {},", ft.bit, ft.name);
      what.back() = ' ';
      what += "(dexelmill's flag table: docs/fmu.md)";
    }
    output(static_cast<int>(k), f.name, type, f.unit, what);
  }
  std::string results = "Simulator::update's result in the step's last cycle:";
  for (const ResultText& r : result_texts()) results += fmt::format(" {} {},", static_cast<int>(r.result), r.name);
  results.back() = ' ';
  results += "(dexelmill's result table: docs/fmu.md)";
  output(kResultOutput, "result", Type::integer, "", results);

  Variable file;
  file.name = "scenario_file";
  file.type = Type::string;
  file.description =
      "scenario (TOML): absolute, or relative to the FMU's resources (default.toml, table2.toml, ...); empty: "
      "resources/default.toml. Parameters that differ from their start values override its keys";
  add(file);
  Variable zin;
  zin.name = "z_input";
  zin.type = Type::boolean;
  zin.description = "true: the depth of cut comes from u_z; false: from the depth input";
  add(zin);
  Variable timing;
  timing.name = "input_timing";
  timing.type = Type::string;
  timing.start_text = "step_end";
  timing.description =
      "\"step_end\": the inputs set before doStep are the command at the step's end, reached by a linear ramp "
      "from the last command over the step's cycles; \"step_start\": they are the command at the step's start "
      "(FMI's reading), followed as value + derivative * (t - t_step) with input derivatives (FMI 2), else reached by "
      "the same ramp one step late";
  add(timing);
  for (const Key& k : keys()) {
    if (!k.fmu) continue;
    Variable x;
    x.key = &k;
    x.unit = unit_of(k);
    x.description = fmt::format("{}; allowed {}", k.meaning, k.range_text());
    switch (k.kind) {
      case KeyKind::number:
        x.name = k.dotted();
        x.start = k.shown_default.empty() ? k.value
                  : k.dotted() == "workpiece.spacing" ? key("tool.radius").value / 50.0
                                                      : k.value;
        if (!k.shown_default.empty()) x.description += fmt::format("; default {}", k.shown_default);
        add(x);
        break;
      case KeyKind::integer:
        x.name = k.dotted();
        x.type = Type::integer;
        x.start = k.value;
        add(x);
        break;
      case KeyKind::choice:
        x.name = k.dotted();
        x.type = Type::string;
        x.start_text = std::string(k.shown_default);
        add(x);
        break;
      case KeyKind::pair:
        for (int e = 0; e < 2; ++e) {
          Variable p = x;
          p.name = fmt::format("{}[{}]", k.dotted(), e);
          p.element = e;
          p.start = e == 0 ? k.value : k.value2;
          add(p);
        }
        break;
      default: break;  // arrays of tables, polygons, per-tooth lists: through scenario_file
    }
  }
  Variable time;
  time.name = "time";
  time.causality = Causality::independent;
  time.unit = "s";
  time.description = "simulation time: the start time of initialization plus the steps taken";
  add(time);
  return v;
}

std::uint64_t fnv1a(const std::string& s, std::uint64_t h) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

// Value references of the FMU's own parameters and of the independent variable, from the list.
std::size_t vr_of(const char* name) {
  for (const Variable& v : variables()) {
    if (v.name == name) return v.vr;
  }
  throw std::logic_error(std::string("fmu: no variable ") + name);
}

constexpr char kStateMagic[8] = {'d', 'x', 'm', 'F', 'M', 'U', 's', '2'};

}  // namespace

const std::vector<Variable>& variables() {
  static const std::vector<Variable> v = make_variables();
  return v;
}

const std::string& token() {
  static const std::string t = [] {
    std::string all;
    for (const Variable& v : variables()) {
      all += fmt::format("{}|{}|{}|{}|{:.17g}|{};", v.name, v.vr, static_cast<int>(v.type),
                         static_cast<int>(v.causality), v.start, v.start_text);
    }
    const std::uint64_t a = fnv1a(all, 14695981039346656037ull), b = fnv1a(all, 0x9e3779b97f4a7c15ull);
    return fmt::format("{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}", a >> 32, (a >> 16) & 0xffff, a & 0xffff,
                       b >> 48, b & 0xffffffffffffull);
  }();
  return t;
}

Instance::Instance(std::string name, std::string resources, LogFn fn, void* env)
    : name_(std::move(name)), resources_(std::move(resources)), log_(fn), env_(env) {
  static_assert(std::is_trivially_copyable_v<ProcessOutput>,
                "the FMU state copies these as bytes");
  if (!resources_.empty() && resources_.back() != '/') resources_ += '/';
  const auto& vars = variables();
  vr_scenario_file_ = vr_of("scenario_file");
  vr_z_input_ = vr_of("z_input");
  vr_input_timing_ = vr_of("input_timing");
  num_.resize(vars.size());
  str_.resize(vars.size());
  for (const Variable& v : vars) {
    num_[v.vr] = v.start;
    str_[v.vr] = v.start_text;
    if (v.in >= 0) in_vr_[v.in] = v.vr;
    if (v.out >= 0) out_vr_[v.out] = v.vr;
  }
}

void Instance::log(Status s, const char* format, ...) const {
  if (log_ == nullptr) return;
  if (s == Status::ok && !logging_) return;
  char buf[1024];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  const char* category = s >= Status::error ? "logStatusError" : s == Status::warning ? "logStatusWarning" : "logEvents";
  log_(env_, name_.c_str(), s, category, buf);
}

Status Instance::check_vr(unsigned vr, Type type, const char* what) const {
  const auto& vars = variables();
  if (vr >= vars.size()) {
    log(Status::error, "value reference %u does not exist (0 to %zu)", vr, vars.size() - 1);
    return Status::error;
  }
  if (vars[vr].type != type) {
    log(Status::error, "%s is not a %s variable", vars[vr].name.c_str(), what);
    return Status::error;
  }
  return Status::ok;
}

Status Instance::settable(const Variable& v) const {
  if (v.causality == Causality::output) {
    log(Status::error, "%s is an output: it cannot be set", v.name.c_str());
    return Status::error;
  }
  if (v.causality == Causality::independent) {
    log(Status::error, "%s is the independent variable: it is set by the start time of initialization and by doStep",
        v.name.c_str());
    return Status::error;
  }
  if (v.causality == Causality::parameter && mode_ != Mode::instantiated && mode_ != Mode::initialization) {
    log(Status::error, "%s is a fixed parameter: set it before initialization ends", v.name.c_str());
    return Status::error;
  }
  if (mode_ == Mode::terminated) {
    log(Status::error, "%s: the instance is terminated", v.name.c_str());
    return Status::error;
  }
  return Status::ok;
}

Status Instance::set_number(unsigned vr, Type type, double value) {
  if (check_vr(vr, type, type == Type::real ? "Real" : "Integer") != Status::ok) return Status::error;
  const Variable& v = variables()[vr];
  if (settable(v) != Status::ok) return Status::error;
  if (v.key != nullptr && !v.key->in_range(value)) {
    log(Status::error, "%s = %g is out of range: allowed %s", v.name.c_str(), value, v.key->range_text().c_str());
    return Status::error;
  }
  num_[vr] = value;  // inputs: non-finite values are refused by the simulator (flag, outputs held)
  if (v.in >= 0 && mode_ != Mode::step) hold_.set_before_init[v.in] = true;
  return Status::ok;
}

Status Instance::set_input_derivative(unsigned vr, int order, double value) {
  if (check_vr(vr, Type::real, "Real") != Status::ok) return Status::error;
  const Variable& v = variables()[vr];
  if (v.in < 0) {
    log(Status::error, "input derivative of %s: only the real inputs (u_x, u_y, u_z, spindle_rpm, depth) have them",
        v.name.c_str());
    return Status::error;
  }
  if (str_[vr_input_timing_] != "step_start") {  // also before initialization ends (importers set them then)
    log(Status::error,
        "input derivative of %s: used with input_timing = \"step_start\" only (with \"step_end\" the value set is "
        "the command at the step's end and the FMU ramps to it)", v.name.c_str());
    return Status::error;
  }
  if (order < 1) {
    log(Status::error, "input derivative of %s: order %d, allowed 1 (and higher, ignored)", v.name.c_str(), order);
    return Status::error;
  }
  if (order > 1) {
    log(Status::warning, "input derivative of %s of order %d ignored: the FMU interpolates to first order",
        v.name.c_str(), order);
    return Status::warning;
  }
  if (!std::isfinite(value)) {
    log(Status::error, "input derivative of %s = %g: must be finite", v.name.c_str(), value);
    return Status::error;
  }
  hold_.derivative[v.in] = value;
  hold_.has_derivative[v.in] = true;
  return Status::ok;
}

Status Instance::set_real(unsigned vr, double value) { return set_number(vr, Type::real, value); }
Status Instance::set_integer(unsigned vr, int value) { return set_number(vr, Type::integer, value); }

Status Instance::set_boolean(unsigned vr, bool value) {
  if (check_vr(vr, Type::boolean, "Boolean") != Status::ok) return Status::error;
  if (settable(variables()[vr]) != Status::ok) return Status::error;
  num_[vr] = value ? 1.0 : 0.0;
  return Status::ok;
}

Status Instance::set_string(unsigned vr, const char* value) {
  if (check_vr(vr, Type::string, "String") != Status::ok) return Status::error;
  const Variable& v = variables()[vr];
  if (settable(v) != Status::ok) return Status::error;
  if (value == nullptr) {
    log(Status::error, "%s: a null string", v.name.c_str());
    return Status::error;
  }
  if (v.key != nullptr && !v.key->allows(value)) {
    log(Status::error, "%s = \"%s\" is not allowed: use one of %s", v.name.c_str(), value, v.key->range_text().c_str());
    return Status::error;
  }
  if (vr == vr_input_timing_ && std::strcmp(value, "step_end") != 0 && std::strcmp(value, "step_start") != 0) {
    log(Status::error, "%s = \"%s\" is not allowed: use one of \"step_end\", \"step_start\"", v.name.c_str(), value);
    return Status::error;
  }
  str_[vr] = value;
  return Status::ok;
}

Status Instance::get_real(unsigned vr, double& v) const {
  if (check_vr(vr, Type::real, "Real") != Status::ok) return Status::error;
  v = variables()[vr].causality == Causality::independent ? time_ : num_[vr];
  return Status::ok;
}
Status Instance::get_integer(unsigned vr, int& v) const {
  if (check_vr(vr, Type::integer, "Integer") != Status::ok) return Status::error;
  v = static_cast<int>(num_[vr]);
  return Status::ok;
}
Status Instance::get_boolean(unsigned vr, bool& v) const {
  if (check_vr(vr, Type::boolean, "Boolean") != Status::ok) return Status::error;
  v = num_[vr] != 0.0;
  return Status::ok;
}
Status Instance::get_string(unsigned vr, const char*& v) const {
  if (check_vr(vr, Type::string, "String") != Status::ok) return Status::error;
  v = str_[vr].c_str();
  return Status::ok;
}

Status Instance::enter_initialization() {
  if (mode_ != Mode::instantiated) {
    log(Status::error, "enter initialization: only after instantiation or reset");
    return Status::error;
  }
  mode_ = Mode::initialization;
  return Status::ok;
}

void Instance::setting_of(const Variable& v, std::size_t i, Value& settings) const {
  const Key& k = *v.key;
  const std::string table(k.table), name(k.name);
  switch (v.type) {
    case Type::real:
      if (v.element >= 0) {  // the pair, once, from its first element
        if (v.element != 0) return;
        if (num_[i] == v.start && num_[i + 1] == variables()[i + 1].start) return;
        settings.set(table, name, Value::array({Value::of(num_[i]), Value::of(num_[i + 1])}));
        return;
      }
      if (num_[i] != v.start) settings.set(table, name, Value::of(num_[i]));
      return;
    case Type::integer:
      if (num_[i] != v.start) settings.set(table, name, Value::of(static_cast<long long>(num_[i])));
      return;
    case Type::string:
      if (str_[i] != v.start_text) settings.set(table, name, Value::of(str_[i]));
      return;
    default: return;
  }
}

Status Instance::exit_initialization() {
  if (mode_ != Mode::initialization) {
    log(Status::error, "exit initialization: enter initialization mode first");
    return Status::error;
  }
  try {
    std::string file = str_[vr_scenario_file_];
    if (file.empty()) {
      file = resources_ + "default.toml";
    } else if (file[0] != '/') {
      std::ifstream probe(resources_ + file);
      if (probe) file = resources_ + file;
    }
    // The parameters that differ from their start values, as values in place of the file's keys.
    Value settings;
    const auto& vars = variables();
    for (std::size_t i = 0; i < vars.size(); ++i) {
      if (vars[i].key != nullptr) setting_of(vars[i], i, settings);
    }
    scenario_ = load_scenario(file, settings);
    // The importer commands the path: workpiece.model = "auto" takes the general workpiece (as the
    // HAL component), which follows any path.
    follow_any_path(scenario_);
    // The importer commands the speed: no process step may pass a tooth (as the C API).
    substep_within_pitch(scenario_.model);
    process_ = std::make_unique<Process>(scenario_.model, Process::Direction::fixed);
    direction_ = scenario_.model.clockwise ? -1.0 : 1.0;
  } catch (const std::exception& e) {
    log(Status::error, "%s", e.what());
    return Status::error;
  }
  inputs_at_start_ = str_[vr_input_timing_] == "step_start";
  cycle_ = scenario_.model.cycle_time();
  const Status placed = place();
  if (placed != Status::ok) return placed;
  mode_ = Mode::step;
  if (!scenario_.straight()) {
    // Said, not silently dropped: the FMU is driven by its inputs, not by the file's path.
    log(Status::warning, "%s: the scenario's programme (%s) does not drive the FMU; the inputs u_x, u_y, depth "
        "(or u_z) and spindle_rpm do", scenario_.source.c_str(), scenario_.program_source.c_str());
    return Status::warning;
  }
  return Status::ok;
}

double Instance::top_z() const noexcept {
  return scenario_.model.workpiece.layered ? scenario_.model.workpiece.z_top : scenario_.machine.top_z;
}

double Instance::depth_of(double command_z_or_depth) const noexcept {
  if (num_[vr_z_input_] == 0.0) return command_z_or_depth;
  const double d = top_z() - command_z_or_depth;
  return std::isfinite(d) && d < 0.0 ? 0.0 : d;  // above the top: no cut; non-finite: refused
}

// The placing call (t = 0 of the simulator): inputs the importer did not set before the end of
// initialization take the scenario's values at t = 0; the tool is put there, not inside material.
Status Instance::place() {
  const Input start = scenario_.input_at(0.0);
  const double from_scenario[5] = {start.u_x, start.u_y, top_z() - start.depth, direction_ * start.spindle_rpm,
                                   start.depth};
  for (int k = 0; k < 5; ++k) {
    double& value = num_[in_vr_[k]];
    if (!hold_.set_before_init[k]) value = from_scenario[k];
    hold_.command[k] = value;
  }
  const bool z_input = num_[vr_z_input_] != 0.0;
  Input in{input(In::u_x), input(In::u_y), input(In::spindle_rpm), depth_of(z_input ? input(In::u_z) : input(In::depth))};
  const Result r = process_->update({in.u_x, in.u_y, in.spindle_rpm, in.depth}, out_);
  write_outputs(out_, r);
  if (r == Result::invalid_input) {
    log(Status::error,
        "initial inputs u_x = %g m, u_y = %g m, spindle_rpm = %g, depth = %g m refused (non-finite or out of range: "
        "|u| <= 1000 m, |rpm| <= 1e5, depth in [0, 1] m)", in.u_x, in.u_y, in.spindle_rpm, in.depth);
    return Status::error;
  }
  if (process_->simulator().placement_conflict(in.depth) != 0) {
    log(Status::error,
        "the initial position u_x = %g m, u_y = %g m at a depth of cut of %g m is inside the workpiece's material: the "
        "tool must start beside or above it (set u_x, u_y, or %s, before initialization ends, or the scenario's "
        "path.start)", in.u_x, in.u_y, in.depth, z_input ? "u_z" : "depth");
    return Status::error;
  }
  return Status::ok;
}

void Instance::write_outputs(const ProcessOutput& po, Result r) {
  for (std::size_t k = 0; k < kFmuOutputs.size(); ++k) num_[out_vr_[k]] = fmu_fields_[k].value(po);
  num_[out_vr_[kResultOutput]] = static_cast<int>(r);
}

// The command of input k in cycle c of n (first-order hold; see do_step).
double Instance::command(int k, int c, int n) const noexcept {
  const double value = num_[in_vr_[k]];
  if (!std::isfinite(value)) return value;  // refused by the simulator, the hold keeps its start
  if (inputs_at_start_ && hold_.has_derivative[k]) return value + hold_.derivative[k] * (c * cycle_);
  if (c == n) return value;
  return hold_.command[k] + (static_cast<double>(c) / n) * (value - hold_.command[k]);
}

Status Instance::do_step(double t, double h) {
  if (mode_ != Mode::step) {
    log(Status::error, "doStep: initialize the FMU first (enter and exit initialization mode)");
    return Status::error;
  }
  if (!(std::abs(t - time_) <= 1e-6 * cycle_)) {
    log(Status::error, "doStep: currentCommunicationPoint = %.17g s, but the FMU is at %.17g s", t, time_);
    return Status::error;
  }
  const long long n = std::llround(h / cycle_);
  if (!(h > 0.0)) {
    log(Status::error, "doStep: communicationStepSize = %.17g s, allowed > 0 (the FMI standard): nothing was advanced",
        h);
    return Status::error;
  }
  if (n < 1 || std::abs(static_cast<double>(n) * cycle_ - h) > 1e-9 * h) {
    log(Status::error,
        "doStep: communicationStepSize = %.17g s is not a whole multiple of the cycle time simulation.dt * "
        "simulation.substeps = %.17g s (allowed: n * %.17g s, n >= 1)",
        h, cycle_, cycle_);
    return Status::error;
  }
  const bool z_input = num_[vr_z_input_] != 0.0;
  const int cycles = static_cast<int>(std::min<long long>(n, std::numeric_limits<int>::max()));
  Input in;
  bool refused = false, halted = false;
  std::uint32_t flags = 0;
  for (int c = 1; c <= cycles; ++c) {
    in.u_x = command(0, c, cycles);
    in.u_y = command(1, c, cycles);
    in.spindle_rpm = command(3, c, cycles);
    in.depth = depth_of(z_input ? command(2, c, cycles) : command(4, c, cycles));
    const Result r = process_->update({in.u_x, in.u_y, in.spindle_rpm, in.depth}, out_);
    refused = refused || r == Result::invalid_input;
    halted = halted || r == Result::halted;
    flags |= out_.sim.flags;
    write_outputs(out_, r);
  }
  for (int k = 0; k < 5; ++k) {
    const double end = command(k, cycles, cycles);
    if (std::isfinite(end)) hold_.command[k] = end;
  }
  time_ = t + h;
  Status status = Status::ok;
  if (refused) {
    log(Status::warning,
        "t = %.9g s: inputs u_x = %g m, u_y = %g m, spindle_rpm = %g, depth = %g m refused (non-finite or out of "
        "range: |u| <= 1000 m, |rpm| <= 1e5, depth in [0, 1] m); the outputs hold the last valid cycle's",
        time_, in.u_x, in.u_y, in.spindle_rpm, in.depth);
    status = Status::warning;
  }
  if (halted) {
    if (out_.sim.flags & flag::spindle_reversed) {
      log(Status::warning,
          "t = %.9g s: the spindle turns against the scenario's spindle.direction (\"%s\"): spindle_rpm > 0 is "
          "counter-clockwise, < 0 clockwise; the cut halted (flag spindle_reversed)",
          time_, scenario_.model.clockwise ? "cw" : "ccw");
    } else {
      log(Status::warning, "t = %.9g s: the simulator halted the cut (flags 0x%x): see the flags output", time_,
          static_cast<unsigned>(out_.sim.flags));
    }
    status = Status::warning;
  }
  if (flags & flag::unreliable_step) {
    log(Status::warning,
        "t = %.9g s: spindle_rpm = %g turns a process step by more than the smallest tooth pitch even with "
        "simulation.max_substeps = %d substeps of the %g s cycle: the force is not reliable (within the pitch up to "
        "%.6g rev/min; raise simulation.max_substeps or lower simulation.dt)",
        time_, in.spindle_rpm, scenario_.model.max_substeps, cycle_, max_rpm_within_pitch(scenario_.model));
    status = Status::warning;
  }
  return status;
}

Status Instance::terminate() {
  mode_ = Mode::terminated;
  return Status::ok;
}

Status Instance::reset() {
  for (const Variable& v : variables()) {
    num_[v.vr] = v.start;
    str_[v.vr] = v.start_text;
  }
  process_.reset();
  mode_ = Mode::instantiated;
  hold_ = Hold{};
  inputs_at_start_ = false;
  out_ = ProcessOutput{};
  time_ = 0.0;
  return Status::ok;
}

namespace {
// The FMU's own values, before the simulator's bytes.
struct StateHead {
  char magic[8];
  std::uint64_t values;     // num_.size()
  std::uint64_t sim_bytes;  // the process's state that follows (simulator, monitor)
  double time;
  ProcessOutput out;
  Instance::Hold hold;  // the ramps' start and the input derivatives
};
}  // namespace

std::size_t Instance::state_size() const noexcept {
  if (!process_) return 0;
  return sizeof(StateHead) + num_.size() * sizeof(double) + process_->state_capacity();
}

Status Instance::save_state(std::uint8_t* buffer, std::size_t size) const {
  if (!process_) {
    log(Status::error, "FMU state: initialize the FMU first");
    return Status::error;
  }
  if (size < state_size()) {
    log(Status::error, "FMU state: %zu bytes given, %zu needed", size, state_size());
    return Status::error;
  }
  StateHead head{};
  std::memcpy(head.magic, kStateMagic, sizeof head.magic);
  head.values = num_.size();
  head.time = time_;
  head.out = out_;
  head.hold = hold_;
  std::uint8_t* p = buffer + sizeof head;
  std::memcpy(p, num_.data(), num_.size() * sizeof(double));
  p += num_.size() * sizeof(double);
  head.sim_bytes = process_->save_state(p, process_->state_capacity());
  std::memcpy(buffer, &head, sizeof head);
  return head.sim_bytes > 0 ? Status::ok : Status::error;
}

Status Instance::load_state(const std::uint8_t* buffer, std::size_t size) {
  if (!process_) {
    log(Status::error, "FMU state: initialize the FMU first");
    return Status::error;
  }
  StateHead head;
  if (size < sizeof head) {
    log(Status::error, "FMU state: %zu bytes are too few for a dexelmill FMU state", size);
    return Status::error;
  }
  std::memcpy(&head, buffer, sizeof head);
  if (std::memcmp(head.magic, kStateMagic, sizeof head.magic) != 0 || head.values != num_.size() ||
      sizeof head + head.values * sizeof(double) + head.sim_bytes > size) {
    log(Status::error, "FMU state: not a state of this FMU (or truncated)");
    return Status::error;
  }
  const std::uint8_t* p = buffer + sizeof head;
  const std::uint8_t* sim_bytes = p + num_.size() * sizeof(double);
  if (process_->load_state(sim_bytes, head.sim_bytes) != Result::ok) {
    log(Status::error, "FMU state: saved by an instance with another scenario (model) or damaged; the simulator was reset");
    return Status::error;
  }
  // Parameters stay as they are (fixed); inputs and outputs come back.
  for (std::size_t i = 0; i < num_.size(); ++i) {
    if (variables()[i].causality == Causality::parameter) continue;
    std::memcpy(&num_[i], p + i * sizeof(double), sizeof(double));
  }
  time_ = head.time;
  out_ = head.out;
  hold_ = head.hold;
  return Status::ok;
}

namespace {
struct SavedState {
  std::vector<std::uint8_t> bytes;
};
}  // namespace

Status get_fmu_state(Instance& in, void** state) {
  if (state == nullptr) return Status::error;
  auto* s = *state != nullptr ? static_cast<SavedState*>(*state) : new (std::nothrow) SavedState;
  if (s == nullptr) return Status::error;
  s->bytes.resize(in.state_size());
  const Status r = in.save_state(s->bytes.data(), s->bytes.size());
  if (r != Status::ok) {
    if (*state == nullptr) delete s;
    return r;
  }
  *state = s;
  return Status::ok;
}

Status set_fmu_state(Instance& in, const void* state) {
  if (state == nullptr) return Status::error;
  const auto* s = static_cast<const SavedState*>(state);
  return in.load_state(s->bytes.data(), s->bytes.size());
}

void free_fmu_state(void** state) {
  if (state == nullptr) return;
  delete static_cast<SavedState*>(*state);
  *state = nullptr;
}

Status fmu_state_size(const void* state, std::size_t* size) {
  if (state == nullptr || size == nullptr) return Status::error;
  *size = static_cast<const SavedState*>(state)->bytes.size();
  return Status::ok;
}

Status serialize_fmu_state(Instance& in, const void* state, std::uint8_t* out, std::size_t size) {
  if (state == nullptr || out == nullptr) return Status::error;
  const auto* s = static_cast<const SavedState*>(state);
  if (size < s->bytes.size()) {
    in.log(Status::error, "serializing the FMU state: %zu bytes given, %zu needed", size, s->bytes.size());
    return Status::error;
  }
  std::memcpy(out, s->bytes.data(), s->bytes.size());
  return Status::ok;
}

Status deserialize_fmu_state(const std::uint8_t* bytes, std::size_t size, void** state) {
  if (bytes == nullptr || state == nullptr) return Status::error;
  auto* s = *state != nullptr ? static_cast<SavedState*>(*state) : new (std::nothrow) SavedState;
  if (s == nullptr) return Status::error;
  s->bytes.assign(bytes, bytes + size);
  *state = s;
  return Status::ok;
}

}  // namespace dexelmill::fmu
