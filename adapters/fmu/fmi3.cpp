// FMI 3.0 co-simulation: a thin layer over fmu::Instance. The functions of other interfaces and
// of types the FMU has no variables of answer fmi3Error with a message.
#include <cstring>

#include "fmi3.h"
#include "fmu.hpp"

using dexelmill::fmu::Instance;
using dexelmill::fmu::Status;

namespace {

struct Component {
  Instance instance;
  fmi3LogMessageCallback logger;
  fmi3InstanceEnvironment env;
};

void log3(void* env, const char*, Status s, const char* category, const char* message) {
  auto* c = static_cast<Component*>(env);
  if (c->logger != nullptr) c->logger(c->env, static_cast<fmi3Status>(s), category, message);
}

fmi3Status st(Status s) { return static_cast<fmi3Status>(s); }
Instance& in(fmi3Instance c) { return static_cast<Component*>(c)->instance; }

fmi3Status refuse(fmi3Instance c, const char* what) {
  if (c != nullptr) in(c).log(Status::error, "%s: not provided by this co-simulation FMU", what);
  return fmi3Error;
}

template <class F>
fmi3Status each(fmi3Instance c, size_t nvr, size_t nvalues, F f) {
  if (c == nullptr) return fmi3Error;
  if (nvr != nvalues) {
    in(c).log(Status::error, "%zu value references but %zu values: every variable is a scalar", nvr, nvalues);
    return fmi3Error;
  }
  for (size_t i = 0; i < nvr; ++i) {
    if (f(i) != Status::ok) return fmi3Error;
  }
  return fmi3OK;
}

}  // namespace

extern "C" {

const char* fmi3GetVersion(void) { return "3.0"; }

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t, const fmi3String[]) {
  if (c == nullptr) return fmi3Error;
  in(c).set_logging(on);
  return fmi3OK;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean,
                                          fmi3InstanceEnvironment env, fmi3LogMessageCallback log) {
  if (log != nullptr) log(env, fmi3Error, "logStatusError", "dexelmill is a co-simulation FMU: no model exchange");
  return nullptr;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean,
                                         fmi3Boolean logging_on, fmi3Boolean event_mode, fmi3Boolean,
                                         const fmi3ValueReference[], size_t, fmi3InstanceEnvironment env,
                                         fmi3LogMessageCallback log, fmi3IntermediateUpdateCallback) {
  const auto refuse_with = [&](const char* message) -> fmi3Instance {
    if (log != nullptr) log(env, fmi3Error, "logStatusError", message);
    return nullptr;
  };
  if (token == nullptr || dexelmill::fmu::token() != token) {
    return refuse_with("instantiationToken does not match this binary's modelDescription.xml");
  }
  if (event_mode) return refuse_with("eventModeUsed: the FMU has no event mode (hasEventMode = false)");
  try {
    auto* c = new Component{Instance(name != nullptr ? name : "dexelmill", resources != nullptr ? resources : "", nullptr, nullptr),
                            log, env};
    c->instance.set_log(log3, c);
    c->instance.set_logging(logging_on);
    return c;
  } catch (const std::exception& e) {
    return refuse_with(e.what());
  }
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean,
                                               fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                               fmi3ClockUpdateCallback, fmi3LockPreemptionCallback,
                                               fmi3UnlockPreemptionCallback) {
  if (log != nullptr) log(env, fmi3Error, "logStatusError", "dexelmill is a co-simulation FMU: no scheduled execution");
  return nullptr;
}

void fmi3FreeInstance(fmi3Instance c) { delete static_cast<Component*>(c); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean, fmi3Float64, fmi3Float64 start, fmi3Boolean,
                                       fmi3Float64) {
  if (c == nullptr) return fmi3Error;
  in(c).set_start_time(start);
  return st(in(c).enter_initialization());
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { return c == nullptr ? fmi3Error : st(in(c).exit_initialization()); }
fmi3Status fmi3EnterEventMode(fmi3Instance c) { return refuse(c, "fmi3EnterEventMode"); }
fmi3Status fmi3Terminate(fmi3Instance c) { return c == nullptr ? fmi3Error : st(in(c).terminate()); }
fmi3Status fmi3Reset(fmi3Instance c) { return c == nullptr ? fmi3Error : st(in(c).reset()); }

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 v[], size_t nv) {
  return each(c, n, nv, [&](size_t i) { return in(c).get_real(vr[i], v[i]); });
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 v[], size_t nv) {
  return each(c, n, nv, [&](size_t i) { return in(c).set_real(vr[i], v[i]); });
}
fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Int32 v[], size_t nv) {
  return each(c, n, nv, [&](size_t i) {
    int x = 0;
    const Status s = in(c).get_integer(vr[i], x);
    v[i] = x;
    return s;
  });
}
fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Int32 v[], size_t nv) {
  return each(c, n, nv, [&](size_t i) { return in(c).set_integer(vr[i], v[i]); });
}
fmi3Status fmi3GetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Boolean v[], size_t nv) {
  return each(c, n, nv, [&](size_t i) { return in(c).get_boolean(vr[i], v[i]); });
}
fmi3Status fmi3SetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Boolean v[], size_t nv) {
  return each(c, n, nv, [&](size_t i) { return in(c).set_boolean(vr[i], v[i]); });
}
fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3String v[], size_t nv) {
  return each(c, n, nv, [&](size_t i) { return in(c).get_string(vr[i], v[i]); });
}
fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3String v[], size_t nv) {
  return each(c, n, nv, [&](size_t i) { return in(c).set_string(vr[i], v[i]); });
}

// Types without variables.
#define DEXELMILL_NO_TYPE(Name, T)                                                                 \
  fmi3Status fmi3Get##Name(fmi3Instance c, const fmi3ValueReference[], size_t n, T[], size_t) {   \
    return n == 0 ? fmi3OK : refuse(c, "fmi3Get" #Name " (no variable of this type)");            \
  }                                                                                                \
  fmi3Status fmi3Set##Name(fmi3Instance c, const fmi3ValueReference[], size_t n, const T[], size_t) { \
    return n == 0 ? fmi3OK : refuse(c, "fmi3Set" #Name " (no variable of this type)");            \
  }
DEXELMILL_NO_TYPE(Float32, fmi3Float32)
DEXELMILL_NO_TYPE(Int8, fmi3Int8)
DEXELMILL_NO_TYPE(UInt8, fmi3UInt8)
DEXELMILL_NO_TYPE(Int16, fmi3Int16)
DEXELMILL_NO_TYPE(UInt16, fmi3UInt16)
DEXELMILL_NO_TYPE(UInt32, fmi3UInt32)
DEXELMILL_NO_TYPE(Int64, fmi3Int64)
DEXELMILL_NO_TYPE(UInt64, fmi3UInt64)
#undef DEXELMILL_NO_TYPE

fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference[], size_t n, size_t[], fmi3Binary[], size_t) {
  return n == 0 ? fmi3OK : refuse(c, "fmi3GetBinary (no variable of this type)");
}
fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference[], size_t n, const size_t[], const fmi3Binary[], size_t) {
  return n == 0 ? fmi3OK : refuse(c, "fmi3SetBinary (no variable of this type)");
}
fmi3Status fmi3GetClock(fmi3Instance c, const fmi3ValueReference[], size_t, fmi3Clock[]) { return refuse(c, "fmi3GetClock"); }
fmi3Status fmi3SetClock(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3Clock[]) { return refuse(c, "fmi3SetClock"); }
fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance c, fmi3ValueReference, size_t*) {
  return refuse(c, "fmi3GetNumberOfVariableDependencies");
}
fmi3Status fmi3GetVariableDependencies(fmi3Instance c, fmi3ValueReference, size_t[], fmi3ValueReference[], size_t[],
                                       fmi3DependencyKind[], size_t) {
  return refuse(c, "fmi3GetVariableDependencies");
}

fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState* state) {
  return c == nullptr ? fmi3Error : st(dexelmill::fmu::get_fmu_state(in(c), state));
}
fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState state) {
  return c == nullptr ? fmi3Error : st(dexelmill::fmu::set_fmu_state(in(c), state));
}
fmi3Status fmi3FreeFMUState(fmi3Instance, fmi3FMUState* state) {
  dexelmill::fmu::free_fmu_state(state);
  return fmi3OK;
}
fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState state, size_t* size) {
  return c == nullptr ? fmi3Error : st(dexelmill::fmu::fmu_state_size(state, size));
}
fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState state, fmi3Byte out[], size_t size) {
  return c == nullptr ? fmi3Error
                      : st(dexelmill::fmu::serialize_fmu_state(in(c), state, reinterpret_cast<std::uint8_t*>(out), size));
}
fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte bytes[], size_t size, fmi3FMUState* state) {
  return c == nullptr ? fmi3Error
                      : st(dexelmill::fmu::deserialize_fmu_state(reinterpret_cast<const std::uint8_t*>(bytes), size, state));
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3ValueReference[],
                                        size_t, const fmi3Float64[], size_t, fmi3Float64[], size_t) {
  return refuse(c, "fmi3GetDirectionalDerivative");
}
fmi3Status fmi3GetAdjointDerivative(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3ValueReference[],
                                    size_t, const fmi3Float64[], size_t, fmi3Float64[], size_t) {
  return refuse(c, "fmi3GetAdjointDerivative");
}
fmi3Status fmi3EnterConfigurationMode(fmi3Instance c) { return refuse(c, "fmi3EnterConfigurationMode (no structural parameters)"); }
fmi3Status fmi3ExitConfigurationMode(fmi3Instance c) { return refuse(c, "fmi3ExitConfigurationMode"); }
fmi3Status fmi3GetIntervalDecimal(fmi3Instance c, const fmi3ValueReference[], size_t, fmi3Float64[], fmi3IntervalQualifier[]) {
  return refuse(c, "fmi3GetIntervalDecimal");
}
fmi3Status fmi3GetIntervalFraction(fmi3Instance c, const fmi3ValueReference[], size_t, fmi3UInt64[], fmi3UInt64[],
                                   fmi3IntervalQualifier[]) {
  return refuse(c, "fmi3GetIntervalFraction");
}
fmi3Status fmi3GetShiftDecimal(fmi3Instance c, const fmi3ValueReference[], size_t, fmi3Float64[]) { return refuse(c, "fmi3GetShiftDecimal"); }
fmi3Status fmi3GetShiftFraction(fmi3Instance c, const fmi3ValueReference[], size_t, fmi3UInt64[], fmi3UInt64[]) {
  return refuse(c, "fmi3GetShiftFraction");
}
fmi3Status fmi3SetIntervalDecimal(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3Float64[]) {
  return refuse(c, "fmi3SetIntervalDecimal");
}
fmi3Status fmi3SetIntervalFraction(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3UInt64[], const fmi3UInt64[]) {
  return refuse(c, "fmi3SetIntervalFraction");
}
fmi3Status fmi3SetShiftDecimal(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3Float64[]) {
  return refuse(c, "fmi3SetShiftDecimal");
}
fmi3Status fmi3SetShiftFraction(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3UInt64[], const fmi3UInt64[]) {
  return refuse(c, "fmi3SetShiftFraction");
}
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c) { return refuse(c, "fmi3EvaluateDiscreteStates"); }
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean*, fmi3Boolean*, fmi3Boolean*, fmi3Boolean*, fmi3Boolean*,
                                    fmi3Float64*) {
  return refuse(c, "fmi3UpdateDiscreteStates");
}
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) { return refuse(c, "fmi3EnterContinuousTimeMode"); }
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean, fmi3Boolean*, fmi3Boolean*) {
  return refuse(c, "fmi3CompletedIntegratorStep");
}
fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64) { return refuse(c, "fmi3SetTime"); }
fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64[], size_t) { return refuse(c, "fmi3SetContinuousStates"); }
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64[], size_t) {
  return refuse(c, "fmi3GetContinuousStateDerivatives");
}
fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64[], size_t) { return refuse(c, "fmi3GetEventIndicators"); }
fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64[], size_t) { return refuse(c, "fmi3GetContinuousStates"); }
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64[], size_t) {
  return refuse(c, "fmi3GetNominalsOfContinuousStates");
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t* n) {
  if (c == nullptr || n == nullptr) return fmi3Error;
  *n = 0;
  return fmi3OK;
}
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t* n) {
  if (c == nullptr || n == nullptr) return fmi3Error;
  *n = 0;
  return fmi3OK;
}
fmi3Status fmi3EnterStepMode(fmi3Instance c) { return c == nullptr ? fmi3Error : fmi3OK; }
fmi3Status fmi3GetOutputDerivatives(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3Int32[], fmi3Float64[], size_t) {
  return refuse(c, "fmi3GetOutputDerivatives (maxOutputDerivativeOrder is 0)");
}
fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean, fmi3Boolean* event_needed,
                      fmi3Boolean* terminate, fmi3Boolean* early_return, fmi3Float64* last_time) {
  if (c == nullptr) return fmi3Error;
  const fmi3Status s = st(in(c).do_step(t, h));
  if (event_needed != nullptr) *event_needed = false;
  if (terminate != nullptr) *terminate = false;
  if (early_return != nullptr) *early_return = false;
  if (last_time != nullptr) *last_time = in(c).time();
  return s;
}
fmi3Status fmi3ActivateModelPartition(fmi3Instance c, fmi3ValueReference, fmi3Float64) {
  return refuse(c, "fmi3ActivateModelPartition");
}

}  // extern "C"
