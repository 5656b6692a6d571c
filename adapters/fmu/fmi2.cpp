// FMI 2.0 co-simulation: a thin layer over fmu::Instance.
#include <cstring>

#include "fmi2.h"
#include "fmu.hpp"

using dexelmill::fmu::Instance;
using dexelmill::fmu::Status;

namespace {

struct Component {
  Instance instance;
  fmi2CallbackLogger logger;
  fmi2ComponentEnvironment env;
};

void log2(void* env, const char* name, Status s, const char* category, const char* message) {
  auto* c = static_cast<Component*>(env);
  if (c->logger != nullptr) c->logger(c->env, name, static_cast<fmi2Status>(s), category, "%s", message);
}

fmi2Status st(Status s) { return static_cast<fmi2Status>(s); }
Instance& in(fmi2Component c) { return static_cast<Component*>(c)->instance; }

// "file:///a/b", "file:/a/b" or a plain path into a directory path, %XX decoded.
std::string resource_dir(const char* uri) {
  if (uri == nullptr) return "";
  std::string s = uri;
  if (s.rfind("file://", 0) == 0) {
    s = s.substr(7);
    if (!s.empty() && s[0] != '/') s = s.substr(s.find('/'));  // file://host/path
  } else if (s.rfind("file:", 0) == 0) {
    s = s.substr(5);
  }
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size()) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

template <class T, class F>
fmi2Status each(fmi2Component c, size_t n, F f) {
  if (c == nullptr) return fmi2Error;
  for (size_t i = 0; i < n; ++i) {
    if (f(i) != Status::ok) return fmi2Error;
  }
  return fmi2OK;
}

}  // namespace

extern "C" {

const char* fmi2GetTypesPlatform(void) { return "default"; }
const char* fmi2GetVersion(void) { return "2.0"; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t, const fmi2String[]) {
  if (c == nullptr) return fmi2Error;
  in(c).set_logging(on != fmi2False);
  return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions* functions, fmi2Boolean, fmi2Boolean logging_on) {
  const fmi2CallbackLogger logger = functions != nullptr ? functions->logger : nullptr;
  void* env = functions != nullptr ? functions->componentEnvironment : nullptr;
  const char* instance_name = name != nullptr ? name : "dexelmill";
  const auto refuse = [&](const char* message) -> fmi2Component {
    if (logger != nullptr) logger(env, instance_name, fmi2Error, "logStatusError", "%s", message);
    return nullptr;
  };
  if (type != fmi2CoSimulation) return refuse("dexelmill is a co-simulation FMU (fmi2CoSimulation); no model exchange");
  if (guid == nullptr || dexelmill::fmu::token() != guid) {
    return refuse("fmuGUID does not match this binary's modelDescription.xml (a binary of another dexelmill build?)");
  }
  try {
    auto* c = new Component{Instance(instance_name, resource_dir(resources), nullptr, nullptr), logger, env};
    c->instance.set_log(log2, c);
    c->instance.set_logging(logging_on != fmi2False);
    return c;
  } catch (const std::exception& e) {
    return refuse(e.what());
  }
}

void fmi2FreeInstance(fmi2Component c) { delete static_cast<Component*>(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean, fmi2Real, fmi2Real start, fmi2Boolean, fmi2Real) {
  if (c == nullptr) return fmi2Error;
  in(c).set_start_time(start);
  return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return c == nullptr ? fmi2Error : st(in(c).enter_initialization()); }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return c == nullptr ? fmi2Error : st(in(c).exit_initialization()); }
fmi2Status fmi2Terminate(fmi2Component c) { return c == nullptr ? fmi2Error : st(in(c).terminate()); }
fmi2Status fmi2Reset(fmi2Component c) { return c == nullptr ? fmi2Error : st(in(c).reset()); }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
  return each<double>(c, n, [&](size_t i) { return in(c).get_real(vr[i], v[i]); });
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
  return each<int>(c, n, [&](size_t i) { return in(c).get_integer(vr[i], v[i]); });
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
  return each<int>(c, n, [&](size_t i) {
    bool b = false;
    const Status s = in(c).get_boolean(vr[i], b);
    v[i] = b ? fmi2True : fmi2False;
    return s;
  });
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
  return each<int>(c, n, [&](size_t i) { return in(c).get_string(vr[i], v[i]); });
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
  return each<int>(c, n, [&](size_t i) { return in(c).set_real(vr[i], v[i]); });
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
  return each<int>(c, n, [&](size_t i) { return in(c).set_integer(vr[i], v[i]); });
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
  return each<int>(c, n, [&](size_t i) { return in(c).set_boolean(vr[i], v[i] != fmi2False); });
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
  return each<int>(c, n, [&](size_t i) { return in(c).set_string(vr[i], v[i]); });
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* state) {
  return c == nullptr ? fmi2Error : st(dexelmill::fmu::get_fmu_state(in(c), state));
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
  return c == nullptr ? fmi2Error : st(dexelmill::fmu::set_fmu_state(in(c), state));
}
fmi2Status fmi2FreeFMUstate(fmi2Component, fmi2FMUstate* state) {
  dexelmill::fmu::free_fmu_state(state);
  return fmi2OK;
}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t* size) {
  return c == nullptr ? fmi2Error : st(dexelmill::fmu::fmu_state_size(state, size));
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte out[], size_t size) {
  return c == nullptr ? fmi2Error
                      : st(dexelmill::fmu::serialize_fmu_state(in(c), state, reinterpret_cast<std::uint8_t*>(out), size));
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate* state) {
  return c == nullptr ? fmi2Error
                      : st(dexelmill::fmu::deserialize_fmu_state(reinterpret_cast<const std::uint8_t*>(bytes), size, state));
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference[], size_t, const fmi2ValueReference[],
                                        size_t, const fmi2Real[], fmi2Real[]) {
  if (c != nullptr) in(c).log(Status::error, "fmi2GetDirectionalDerivative: not provided (providesDirectionalDerivative is false)");
  return fmi2Error;
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer order[],
                                       const fmi2Real value[]) {
  if (c == nullptr) return fmi2Error;
  fmi2Status worst = fmi2OK;
  for (size_t i = 0; i < n; ++i) {
    const Status s = in(c).set_input_derivative(vr[i], order[i], value[i]);
    if (s == Status::error) return fmi2Error;
    if (s == Status::warning) worst = fmi2Warning;
  }
  return worst;
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t, const fmi2Integer[],
                                        fmi2Real[]) {
  if (c != nullptr) in(c).log(Status::error, "fmi2GetRealOutputDerivatives: maxOutputDerivativeOrder is 0");
  return fmi2Error;
}
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean) {
  return c == nullptr ? fmi2Error : st(in(c).do_step(t, h));
}
fmi2Status fmi2CancelStep(fmi2Component c) {
  if (c != nullptr) in(c).log(Status::error, "fmi2CancelStep: doStep is synchronous");
  return fmi2Error;
}
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind, fmi2Status* v) {
  if (c == nullptr || v == nullptr) return fmi2Error;
  *v = fmi2OK;  // doStep never returns fmi2Pending
  return fmi2Discard;
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real* v) {
  if (c == nullptr || v == nullptr) return fmi2Error;
  if (s != fmi2LastSuccessfulTime) return fmi2Discard;
  *v = in(c).time();
  return fmi2OK;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind, fmi2Integer*) { return c == nullptr ? fmi2Error : fmi2Discard; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean* v) {
  if (c == nullptr || v == nullptr) return fmi2Error;
  if (s != fmi2Terminated) return fmi2Discard;
  *v = fmi2False;
  return fmi2OK;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind, fmi2String*) { return c == nullptr ? fmi2Error : fmi2Discard; }

}  // extern "C"
