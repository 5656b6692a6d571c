/* The FMI 3.0 interface as dexelmill's co-simulation FMU implements it: the platform types, the
 * callbacks and every function of FMI 3.0 (Modelica Association, fmi-standard.org), declared here
 * from the standard's text. Functions of Model Exchange and Scheduled Execution exist so that an
 * importer that resolves every symbol finds them; they answer fmi3Error. */
#ifndef DEXELMILL_FMI3_H
#define DEXELMILL_FMI3_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define DEXELMILL_FMI_EXPORT __attribute__((visibility("default")))

typedef void* fmi3Instance;
typedef void* fmi3InstanceEnvironment;
typedef void* fmi3FMUState;
typedef uint32_t fmi3ValueReference;
typedef float fmi3Float32;
typedef double fmi3Float64;
typedef int8_t fmi3Int8;
typedef uint8_t fmi3UInt8;
typedef int16_t fmi3Int16;
typedef uint16_t fmi3UInt16;
typedef int32_t fmi3Int32;
typedef uint32_t fmi3UInt32;
typedef int64_t fmi3Int64;
typedef uint64_t fmi3UInt64;
typedef bool fmi3Boolean;
#define fmi3True true
#define fmi3False false
typedef char fmi3Char;
typedef const fmi3Char* fmi3String;
typedef uint8_t fmi3Byte;
typedef const fmi3Byte* fmi3Binary;
typedef bool fmi3Clock;

typedef enum { fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal } fmi3Status;
typedef enum { fmi3Independent, fmi3Constant, fmi3Fixed, fmi3Tunable, fmi3Discrete, fmi3Dependent } fmi3DependencyKind;
typedef enum { fmi3IntervalNotYetKnown, fmi3IntervalUnchanged, fmi3IntervalChanged } fmi3IntervalQualifier;

typedef void (*fmi3LogMessageCallback)(fmi3InstanceEnvironment, fmi3Status status, fmi3String category,
                                       fmi3String message);
typedef void (*fmi3ClockUpdateCallback)(fmi3InstanceEnvironment);
typedef void (*fmi3IntermediateUpdateCallback)(fmi3InstanceEnvironment, fmi3Float64 intermediateUpdateTime,
                                               fmi3Boolean intermediateVariableSetRequested,
                                               fmi3Boolean intermediateVariableGetAllowed,
                                               fmi3Boolean intermediateStepFinished, fmi3Boolean canReturnEarly,
                                               fmi3Boolean* earlyReturnRequested, fmi3Float64* earlyReturnTime);
typedef void (*fmi3LockPreemptionCallback)(void);
typedef void (*fmi3UnlockPreemptionCallback)(void);

#define DEXELMILL_FMI3_VR fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences

DEXELMILL_FMI_EXPORT const char* fmi3GetVersion(void);
DEXELMILL_FMI_EXPORT fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                                                   const fmi3String categories[]);
DEXELMILL_FMI_EXPORT fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                                              fmi3String resourcePath, fmi3Boolean visible,
                                                              fmi3Boolean loggingOn,
                                                              fmi3InstanceEnvironment instanceEnvironment,
                                                              fmi3LogMessageCallback logMessage);
DEXELMILL_FMI_EXPORT fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath, fmi3Boolean visible,
    fmi3Boolean loggingOn, fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
    const fmi3ValueReference requiredIntermediateVariables[], size_t nRequiredIntermediateVariables,
    fmi3InstanceEnvironment instanceEnvironment, fmi3LogMessageCallback logMessage,
    fmi3IntermediateUpdateCallback intermediateUpdate);
DEXELMILL_FMI_EXPORT fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath, fmi3Boolean visible,
    fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment, fmi3LogMessageCallback logMessage,
    fmi3ClockUpdateCallback clockUpdate, fmi3LockPreemptionCallback lockPreemption,
    fmi3UnlockPreemptionCallback unlockPreemption);
DEXELMILL_FMI_EXPORT void fmi3FreeInstance(fmi3Instance instance);
DEXELMILL_FMI_EXPORT fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                                           fmi3Float64 tolerance, fmi3Float64 startTime,
                                                           fmi3Boolean stopTimeDefined, fmi3Float64 stopTime);
DEXELMILL_FMI_EXPORT fmi3Status fmi3ExitInitializationMode(fmi3Instance instance);
DEXELMILL_FMI_EXPORT fmi3Status fmi3EnterEventMode(fmi3Instance instance);
DEXELMILL_FMI_EXPORT fmi3Status fmi3Terminate(fmi3Instance instance);
DEXELMILL_FMI_EXPORT fmi3Status fmi3Reset(fmi3Instance instance);

#define DEXELMILL_FMI3_GETSET(Name, T)                                                                      \
  DEXELMILL_FMI_EXPORT fmi3Status fmi3Get##Name(DEXELMILL_FMI3_VR, T values[], size_t nValues);             \
  DEXELMILL_FMI_EXPORT fmi3Status fmi3Set##Name(DEXELMILL_FMI3_VR, const T values[], size_t nValues);
DEXELMILL_FMI3_GETSET(Float32, fmi3Float32)
DEXELMILL_FMI3_GETSET(Float64, fmi3Float64)
DEXELMILL_FMI3_GETSET(Int8, fmi3Int8)
DEXELMILL_FMI3_GETSET(UInt8, fmi3UInt8)
DEXELMILL_FMI3_GETSET(Int16, fmi3Int16)
DEXELMILL_FMI3_GETSET(UInt16, fmi3UInt16)
DEXELMILL_FMI3_GETSET(Int32, fmi3Int32)
DEXELMILL_FMI3_GETSET(UInt32, fmi3UInt32)
DEXELMILL_FMI3_GETSET(Int64, fmi3Int64)
DEXELMILL_FMI3_GETSET(UInt64, fmi3UInt64)
DEXELMILL_FMI3_GETSET(Boolean, fmi3Boolean)
DEXELMILL_FMI3_GETSET(String, fmi3String)
#undef DEXELMILL_FMI3_GETSET
DEXELMILL_FMI_EXPORT fmi3Status fmi3GetBinary(DEXELMILL_FMI3_VR, size_t valueSizes[], fmi3Binary values[], size_t nValues);
DEXELMILL_FMI_EXPORT fmi3Status fmi3SetBinary(DEXELMILL_FMI3_VR, const size_t valueSizes[], const fmi3Binary values[],
                                             size_t nValues);
DEXELMILL_FMI_EXPORT fmi3Status fmi3GetClock(DEXELMILL_FMI3_VR, fmi3Clock values[]);
DEXELMILL_FMI_EXPORT fmi3Status fmi3SetClock(DEXELMILL_FMI3_VR, const fmi3Clock values[]);
DEXELMILL_FMI_EXPORT fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                                                   size_t* nDependencies);
DEXELMILL_FMI_EXPORT fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                                           size_t elementIndicesOfDependent[],
                                                           fmi3ValueReference independents[],
                                                           size_t elementIndicesOfIndependents[],
                                                           fmi3DependencyKind dependencyKinds[], size_t nDependencies);
DEXELMILL_FMI_EXPORT fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState* FMUState);
DEXELMILL_FMI_EXPORT fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState);
DEXELMILL_FMI_EXPORT fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState* FMUState);
DEXELMILL_FMI_EXPORT fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t* size);
DEXELMILL_FMI_EXPORT fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState,
                                                     fmi3Byte serializedState[], size_t size);
DEXELMILL_FMI_EXPORT fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[],
                                                       size_t size, fmi3FMUState* FMUState);
DEXELMILL_FMI_EXPORT fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                                            size_t nUnknowns, const fmi3ValueReference knowns[],
                                                            size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                                            fmi3Float64 sensitivity[], size_t nSensitivity);
DEXELMILL_FMI_EXPORT fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                                        size_t nUnknowns, const fmi3ValueReference knowns[],
                                                        size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                                        fmi3Float64 sensitivity[], size_t nSensitivity);
DEXELMILL_FMI_EXPORT fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance);
DEXELMILL_FMI_EXPORT fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance);
DEXELMILL_FMI_EXPORT fmi3Status fmi3GetIntervalDecimal(DEXELMILL_FMI3_VR, fmi3Float64 intervals[],
                                                      fmi3IntervalQualifier qualifiers[]);
DEXELMILL_FMI_EXPORT fmi3Status fmi3GetIntervalFraction(DEXELMILL_FMI3_VR, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                                       fmi3IntervalQualifier qualifiers[]);
DEXELMILL_FMI_EXPORT fmi3Status fmi3GetShiftDecimal(DEXELMILL_FMI3_VR, fmi3Float64 shifts[]);
DEXELMILL_FMI_EXPORT fmi3Status fmi3GetShiftFraction(DEXELMILL_FMI3_VR, fmi3UInt64 counters[], fmi3UInt64 resolutions[]);
DEXELMILL_FMI_EXPORT fmi3Status fmi3SetIntervalDecimal(DEXELMILL_FMI3_VR, const fmi3Float64 intervals[]);
DEXELMILL_FMI_EXPORT fmi3Status fmi3SetIntervalFraction(DEXELMILL_FMI3_VR, const fmi3UInt64 counters[],
                                                       const fmi3UInt64 resolutions[]);
DEXELMILL_FMI_EXPORT fmi3Status fmi3SetShiftDecimal(DEXELMILL_FMI3_VR, const fmi3Float64 shifts[]);
DEXELMILL_FMI_EXPORT fmi3Status fmi3SetShiftFraction(DEXELMILL_FMI3_VR, const fmi3UInt64 counters[],
                                                    const fmi3UInt64 resolutions[]);
DEXELMILL_FMI_EXPORT fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance);
DEXELMILL_FMI_EXPORT fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean* discreteStatesNeedUpdate,
                                                        fmi3Boolean* terminateSimulation,
                                                        fmi3Boolean* nominalsOfContinuousStatesChanged,
                                                        fmi3Boolean* valuesOfContinuousStatesChanged,
                                                        fmi3Boolean* nextEventTimeDefined, fmi3Float64* nextEventTime);
DEXELMILL_FMI_EXPORT fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance);
DEXELMILL_FMI_EXPORT fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                                           fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                                           fmi3Boolean* enterEventMode, fmi3Boolean* terminateSimulation);
DEXELMILL_FMI_EXPORT fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time);
DEXELMILL_FMI_EXPORT fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                                       size_t nContinuousStates);
DEXELMILL_FMI_EXPORT fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                                                 size_t nContinuousStates);
DEXELMILL_FMI_EXPORT fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[],
                                                      size_t nEventIndicators);
DEXELMILL_FMI_EXPORT fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[],
                                                       size_t nContinuousStates);
DEXELMILL_FMI_EXPORT fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                                                 size_t nContinuousStates);
DEXELMILL_FMI_EXPORT fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t* nEventIndicators);
DEXELMILL_FMI_EXPORT fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t* nContinuousStates);
DEXELMILL_FMI_EXPORT fmi3Status fmi3EnterStepMode(fmi3Instance instance);
DEXELMILL_FMI_EXPORT fmi3Status fmi3GetOutputDerivatives(DEXELMILL_FMI3_VR, const fmi3Int32 orders[], fmi3Float64 values[],
                                                        size_t nValues);
DEXELMILL_FMI_EXPORT fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                                          fmi3Float64 communicationStepSize,
                                          fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                          fmi3Boolean* eventHandlingNeeded, fmi3Boolean* terminateSimulation,
                                          fmi3Boolean* earlyReturn, fmi3Float64* lastSuccessfulTime);
DEXELMILL_FMI_EXPORT fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                                          fmi3Float64 activationTime);

#ifdef __cplusplus
}
#endif

#endif
