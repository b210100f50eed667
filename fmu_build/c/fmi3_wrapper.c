/* fmi3_wrapper.c: the FMI 3.0 functions the FMU provides (model exchange and co-simulation).
 *
 * The FMI 2.0 wrapper's structure: each function checks its instance, its interface and its
 * state against the mask of fmi3_calls.c, checks its arguments and calls the generic machinery
 * of fmu.h (the same code the FMI 2.0 wrapper calls). What differs is FMI 3.0's: its types and
 * names, arrays (a value reference may stand for several values: nValues counts them), the
 * independent variable, an error leaving the instance Terminated, and co-simulation events:
 * with eventModeUsed, fmi3DoStep reports a medium change (eventHandlingNeeded) and, with
 * earlyReturnAllowed too, stops at it (earlyReturn, lastSuccessfulTime the time of the change);
 * a discarded step leaves the FMU as it was before the call.
 */
#include "fmi3_calls.h"

const char *fmi3GetVersion(void) {
    return fmi3Version;
}

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    BEGIN3(F3_SetDebugLogging);
    if (!in) return fmi3Error;
    return (fmi3Status)fmu_set_debug_logging(in, CALL3(F3_SetDebugLogging), loggingOn, nCategories, categories);
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)resourcePath; /* the FMU needs no resources */
    (void)visible;
    if (!MODEL_HAS_MODEL_EXCHANGE) {
        fmi3_log_early(instanceEnvironment, logMessage, "fmi3InstantiateModelExchange: this FMU provides "
                       "co-simulation only: use fmi3InstantiateCoSimulation");
        return NULL;
    }
    return fmi3_create("fmi3InstantiateModelExchange", FMU_ME, instanceName, instantiationToken, loggingOn,
                       instanceEnvironment, logMessage);
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    Instance3 *in;
    (void)resourcePath;
    (void)visible;
    (void)requiredIntermediateVariables;
    (void)intermediateUpdate; /* providesIntermediateUpdate = false: never called */
    if (nRequiredIntermediateVariables > 0) {
        fmi3_log_early(instanceEnvironment, logMessage, "fmi3InstantiateCoSimulation: expected "
                       "nRequiredIntermediateVariables = 0 (no variable has intermediateUpdate = true)");
        return NULL;
    }
    in = fmi3_create("fmi3InstantiateCoSimulation", FMU_CS, instanceName, instantiationToken, loggingOn,
                     instanceEnvironment, logMessage);
    if (!in) return NULL;
    in->core.event_mode_used = eventModeUsed ? 1 : 0;
    in->core.early_return_allowed = earlyReturnAllowed ? 1 : 0;
    return in;
}

void fmi3FreeInstance(fmi3Instance instance) {
    BEGIN3(F3_FreeInstance);
    if (in) fmu_destroy(in);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    BEGIN3(F3_EnterInitializationMode);
    if (!in) return fmi3Error;
    if (fmu_setup(in, CALL3(F3_EnterInitializationMode), toleranceDefined, tolerance, startTime, stopTimeDefined,
                  stopTime) != FMU_OK)
        return fmi3Error;
    in->state = S_INITIALIZATION;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    BEGIN3(F3_ExitInitializationMode);
    int next;
    if (!in) return fmi3Error;
    next = (in->iface == FMU_ME || in->event_mode_used) ? S_EVENT : S_STEP_COMPLETE;
    return (fmi3Status)fmu_exit_initialization(in, CALL3(F3_ExitInitializationMode), next);
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
    BEGIN3(F3_EnterEventMode);
    if (!in) return fmi3Error;
    if (in->iface == FMU_CS && !in->event_mode_used)
        return (fmi3Status)fmu_fail(in, "fmi3EnterEventMode: the instance was created with eventModeUsed = false");
    in->state = S_EVENT;
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
    BEGIN3(F3_Terminate);
    if (!in) return fmi3Error;
    in->state = S_TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    BEGIN3(F3_Reset);
    if (!in) return fmi3Error;
    fmu_reset(in);
    return fmi3OK;
}

/* ----------------------------------------------------------------------------------------- */
/* Getters and setters: Float64 and Int32 (the others: fmi3_absent.c)                        */

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          fmi3Float64 values[], size_t nValues) {
    BEGIN3(F3_GetFloat64);
    if (!in) return fmi3Error;
    return (fmi3Status)fmu_get_real(in, CALL3(F3_GetFloat64), valueReferences, nValueReferences, values, nValues);
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          const fmi3Float64 values[], size_t nValues) {
    BEGIN3(F3_SetFloat64);
    if (!in) return fmi3Error;
    return (fmi3Status)fmu_set_real(in, CALL3(F3_SetFloat64), valueReferences, nValueReferences, values, nValues);
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        fmi3Int32 values[], size_t nValues) {
    BEGIN3(F3_GetInt32);
    if (!in) return fmi3Error;
    return (fmi3Status)fmu_get_integer(in, CALL3(F3_GetInt32), valueReferences, nValueReferences, values, nValues);
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        const fmi3Int32 values[], size_t nValues) {
    BEGIN3(F3_SetInt32);
    (void)nValues;
    if (!in) return fmi3Error;
    return (fmi3Status)fmu_set_integer(in, CALL3(F3_SetInt32), valueReferences, nValueReferences, values);
}

/* ----------------------------------------------------------------------------------------- */
/* FMU states, directional derivatives                                                        */

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    BEGIN3(F3_GetFMUState);
    if (!in) return fmi3Error;
    return (fmi3Status)fmu_get_state(in, CALL3(F3_GetFMUState), FMUState);
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
    BEGIN3(F3_SetFMUState);
    if (!in) return fmi3Error;
    return (fmi3Status)fmu_set_state(in, CALL3(F3_SetFMUState), FMUState);
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    BEGIN3(F3_FreeFMUState);
    if (!in) return fmi3Error;
    return (fmi3Status)fmu_free_state(in, CALL3(F3_FreeFMUState), FMUState);
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size) {
    BEGIN3(F3_SerializedFMUStateSize);
    if (!in) return fmi3Error;
    return (fmi3Status)fmu_serialized_size(in, CALL3(F3_SerializedFMUStateSize), FMUState, size);
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[],
                                 size_t size) {
    BEGIN3(F3_SerializeFMUState);
    if (!in) return fmi3Error;
    return (fmi3Status)fmu_serialize(in, CALL3(F3_SerializeFMUState), FMUState, serializedState, size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState) {
    BEGIN3(F3_DeserializeFMUState);
    if (!in) return fmi3Error;
    return (fmi3Status)fmu_deserialize(in, CALL3(F3_DeserializeFMUState), serializedState, size, FMUState);
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    BEGIN3(F3_GetDirectionalDerivative);
    if (!in) return fmi3Error;
    return (fmi3Status)fmu_directional_derivative(in, CALL3(F3_GetDirectionalDerivative), unknowns, nUnknowns, knowns,
                                                  nKnowns, seed, nSeed, sensitivity, nSensitivity);
}

/* ----------------------------------------------------------------------------------------- */
/* Event mode (both interfaces)                                                               */

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    const FmuCall *f = CALL3(F3_UpdateDiscreteStates);
    BEGIN3(F3_UpdateDiscreteStates);
    if (!in) return fmi3Error;
    if (fmu_null(in, f, "discreteStatesNeedUpdate", discreteStatesNeedUpdate) ||
        fmu_null(in, f, "terminateSimulation", terminateSimulation) ||
        fmu_null(in, f, "nominalsOfContinuousStatesChanged", nominalsOfContinuousStatesChanged) ||
        fmu_null(in, f, "valuesOfContinuousStatesChanged", valuesOfContinuousStatesChanged) ||
        fmu_null(in, f, "nextEventTimeDefined", nextEventTimeDefined) || fmu_null(in, f, "nextEventTime", nextEventTime))
        return fmi3Error;
    fmu_update_discrete(in);
    *discreteStatesNeedUpdate = fmi3False; /* the switching logic is idempotent */
    *terminateSimulation = fmi3False;
    *nominalsOfContinuousStatesChanged = fmi3False;
    *valuesOfContinuousStatesChanged = fmi3False; /* the medium changes, the states do not jump */
    *nextEventTimeDefined = fmi3False;
    *nextEventTime = 0.0;
    return fmi3OK;
}

/* ----------------------------------------------------------------------------------------- */
/* Model exchange                                                                             */

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    BEGIN3(F3_EnterContinuousTimeMode);
    if (!in) return fmi3Error;
    in->state = S_CONTINUOUS;
    return fmi3OK;
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    BEGIN3(F3_CompletedIntegratorStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!in) return fmi3Error;
    if (fmu_null(in, CALL3(F3_CompletedIntegratorStep), "enterEventMode", enterEventMode) ||
        fmu_null(in, CALL3(F3_CompletedIntegratorStep), "terminateSimulation", terminateSimulation))
        return fmi3Error;
    *enterEventMode = fmi3False;
    *terminateSimulation = fmi3False;
    return fmi3OK;
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    BEGIN3(F3_SetTime);
    if (!in) return fmi3Error;
    return (fmi3Status)fmu_set_time(in, CALL3(F3_SetTime), time);
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    BEGIN3(F3_SetContinuousStates);
    if (!in) return fmi3Error;
    return (fmi3Status)fmu_set_states(in, CALL3(F3_SetContinuousStates), continuousStates, nContinuousStates);
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates) {
    BEGIN3(F3_GetContinuousStateDerivatives);
    if (!in) return fmi3Error;
    return (fmi3Status)fmu_get_vector(in, CALL3(F3_GetContinuousStateDerivatives), VEC_DERIVATIVES, "derivatives",
                                      "nContinuousStates", derivatives, nContinuousStates);
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators) {
    BEGIN3(F3_GetEventIndicators);
    if (!in) return fmi3Error;
    return (fmi3Status)fmu_get_vector(in, CALL3(F3_GetEventIndicators), VEC_INDICATORS, "eventIndicators",
                                      "nEventIndicators", eventIndicators, nEventIndicators);
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates) {
    BEGIN3(F3_GetContinuousStates);
    if (!in) return fmi3Error;
    return (fmi3Status)fmu_get_vector(in, CALL3(F3_GetContinuousStates), VEC_STATES, "continuousStates",
                                      "nContinuousStates", continuousStates, nContinuousStates);
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[], size_t nContinuousStates) {
    BEGIN3(F3_GetNominalsOfContinuousStates);
    if (!in) return fmi3Error;
    return (fmi3Status)fmu_get_vector(in, CALL3(F3_GetNominalsOfContinuousStates), VEC_NOMINALS, "nominals",
                                      "nContinuousStates", nominals, nContinuousStates);
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators) {
    BEGIN3(F3_GetNumberOfEventIndicators);
    if (!in) return fmi3Error;
    if (fmu_null(in, CALL3(F3_GetNumberOfEventIndicators), "nEventIndicators", nEventIndicators)) return fmi3Error;
    *nEventIndicators = MODEL_NZ;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates) {
    BEGIN3(F3_GetNumberOfContinuousStates);
    if (!in) return fmi3Error;
    if (fmu_null(in, CALL3(F3_GetNumberOfContinuousStates), "nContinuousStates", nContinuousStates)) return fmi3Error;
    *nContinuousStates = MODEL_NX;
    return fmi3OK;
}

/* ----------------------------------------------------------------------------------------- */
/* Co-simulation                                                                              */

fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
    BEGIN3(F3_EnterStepMode);
    if (!in) return fmi3Error;
    in->state = S_STEP_COMPLETE;
    return fmi3OK;
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues) {
    BEGIN3(F3_GetOutputDerivatives);
    (void)valueReferences;
    (void)orders;
    (void)values;
    (void)nValues;
    if (!in) return fmi3Error;
    if (nValueReferences == 0) return fmi3OK;
    return (fmi3Status)fmu_fail(in, "fmi3GetOutputDerivatives: not supported (maxOutputDerivativeOrder = 0)");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    const FmuCall *f = CALL3(F3_DoStep);
    BEGIN3(F3_DoStep);
    FmuStepResult r;
    FmuStatus status;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!in) return fmi3Error;
    if (fmu_null(in, f, "eventHandlingNeeded", eventHandlingNeeded) ||
        fmu_null(in, f, "terminateSimulation", terminateSimulation) || fmu_null(in, f, "earlyReturn", earlyReturn) ||
        fmu_null(in, f, "lastSuccessfulTime", lastSuccessfulTime))
        return fmi3Error;
    status = fmu_do_step(in, f, currentCommunicationPoint, communicationStepSize,
                         in->event_mode_used && in->early_return_allowed, 1, &r);
    *eventHandlingNeeded = (status == FMU_OK && in->event_mode_used && r.events > 0) ? fmi3True : fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = (status == FMU_OK && r.early) ? fmi3True : fmi3False;
    *lastSuccessfulTime = r.reached;
    return (fmi3Status)status;
}
