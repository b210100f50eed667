/* fmi2_wrapper.c: the FMI 2.0 functions (model exchange and co-simulation).
 *
 * Knows only FMI 2.0: its types, its callbacks and its calling sequence, one mask of allowed
 * states per function (as in the Reference-FMUs). Everything else is the generic machinery of
 * fmu.h, shared with the FMI 3.0 wrapper: each function checks that its instance is live, that
 * it is called for the right interface type and in a state its mask allows, checks its
 * arguments, calls the model adapter or the integrator, and escalates: fmi2Error moves the
 * instance to the Error state, where only getters, FMU-state functions, fmi2Reset and
 * fmi2FreeInstance are allowed. Every problem is logged, naming what was expected and what was
 * given.
 */
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmu.h"

/* ----------------------------------------------------------------------------------------- */
/* The FMI 2.0 calling sequence                                                               */

#define M_ALL_LIVE (S_INSTANTIATED | S_INITIALIZATION | S_EVENT | S_CONTINUOUS | S_STEP_COMPLETE | \
                    S_STEP_IN_PROGRESS | S_STEP_FAILED | S_STEP_CANCELED | S_TERMINATED | S_ERROR)
#define M_FREE (S_INSTANTIATED | S_INITIALIZATION | S_EVENT | S_CONTINUOUS | S_STEP_COMPLETE | S_STEP_FAILED | \
                S_STEP_CANCELED | S_TERMINATED | S_ERROR | S_FATAL)
#define M_RESET (M_FREE & ~S_FATAL)
#define M_GET (S_INITIALIZATION | S_EVENT | S_CONTINUOUS | S_STEP_COMPLETE | S_STEP_FAILED | S_STEP_CANCELED | \
               S_TERMINATED | S_ERROR)
#define M_SET_REAL (S_INSTANTIATED | S_INITIALIZATION | S_EVENT | S_CONTINUOUS | S_STEP_COMPLETE)
#define M_SET_OTHER (S_INSTANTIATED | S_INITIALIZATION | S_EVENT | S_STEP_COMPLETE)
#define M_ME_GET (S_INITIALIZATION | S_EVENT | S_CONTINUOUS | S_TERMINATED | S_ERROR)
#define M_CS_STATUS (S_STEP_COMPLETE | S_STEP_IN_PROGRESS | S_STEP_FAILED | S_TERMINATED)

typedef enum {
    F_SetDebugLogging, F_FreeInstance, F_SetupExperiment, F_EnterInitializationMode,
    F_ExitInitializationMode, F_Terminate, F_Reset, F_GetReal, F_GetInteger, F_GetBoolean, F_GetString,
    F_SetReal, F_SetInteger, F_SetBoolean, F_SetString, F_GetFMUstate, F_SetFMUstate, F_FreeFMUstate,
    F_SerializedFMUstateSize, F_SerializeFMUstate, F_DeSerializeFMUstate, F_GetDirectionalDerivative,
    F_EnterEventMode, F_NewDiscreteStates, F_EnterContinuousTimeMode, F_CompletedIntegratorStep,
    F_SetTime, F_SetContinuousStates, F_GetEventIndicators, F_GetContinuousStates, F_GetDerivatives,
    F_GetNominalsOfContinuousStates, F_SetRealInputDerivatives, F_GetRealOutputDerivatives, F_DoStep,
    F_CancelStep, F_GetStatus, F_GetRealStatus, F_GetIntegerStatus, F_GetBooleanStatus,
    F_GetStringStatus, F_COUNT
} FunctionId;

static const FmuCall FN[F_COUNT] = {
    [F_SetDebugLogging] = {"fmi2SetDebugLogging", M_ALL_LIVE, IF_BOTH},
    [F_FreeInstance] = {"fmi2FreeInstance", M_FREE, IF_BOTH},
    [F_SetupExperiment] = {"fmi2SetupExperiment", S_INSTANTIATED, IF_BOTH},
    [F_EnterInitializationMode] = {"fmi2EnterInitializationMode", S_INSTANTIATED, IF_BOTH},
    [F_ExitInitializationMode] = {"fmi2ExitInitializationMode", S_INITIALIZATION, IF_BOTH},
    [F_Terminate] = {"fmi2Terminate", S_EVENT | S_CONTINUOUS | S_STEP_COMPLETE | S_STEP_FAILED, IF_BOTH},
    [F_Reset] = {"fmi2Reset", M_RESET, IF_BOTH},
    [F_GetReal] = {"fmi2GetReal", M_GET, IF_BOTH},
    [F_GetInteger] = {"fmi2GetInteger", M_GET, IF_BOTH},
    [F_GetBoolean] = {"fmi2GetBoolean", M_GET, IF_BOTH},
    [F_GetString] = {"fmi2GetString", M_GET, IF_BOTH},
    [F_SetReal] = {"fmi2SetReal", M_SET_REAL, IF_BOTH},
    [F_SetInteger] = {"fmi2SetInteger", M_SET_OTHER, IF_BOTH},
    [F_SetBoolean] = {"fmi2SetBoolean", M_SET_OTHER, IF_BOTH},
    [F_SetString] = {"fmi2SetString", M_SET_OTHER, IF_BOTH},
    [F_GetFMUstate] = {"fmi2GetFMUstate", M_RESET, IF_BOTH},
    [F_SetFMUstate] = {"fmi2SetFMUstate", M_RESET, IF_BOTH},
    [F_FreeFMUstate] = {"fmi2FreeFMUstate", M_RESET, IF_BOTH},
    [F_SerializedFMUstateSize] = {"fmi2SerializedFMUstateSize", M_RESET, IF_BOTH},
    [F_SerializeFMUstate] = {"fmi2SerializeFMUstate", M_RESET, IF_BOTH},
    [F_DeSerializeFMUstate] = {"fmi2DeSerializeFMUstate", M_RESET, IF_BOTH},
    [F_GetDirectionalDerivative] = {"fmi2GetDirectionalDerivative", M_GET, IF_BOTH},
    [F_EnterEventMode] = {"fmi2EnterEventMode", S_EVENT | S_CONTINUOUS, IF_ME},
    [F_NewDiscreteStates] = {"fmi2NewDiscreteStates", S_EVENT, IF_ME},
    [F_EnterContinuousTimeMode] = {"fmi2EnterContinuousTimeMode", S_EVENT, IF_ME},
    [F_CompletedIntegratorStep] = {"fmi2CompletedIntegratorStep", S_CONTINUOUS, IF_ME},
    [F_SetTime] = {"fmi2SetTime", S_EVENT | S_CONTINUOUS, IF_ME},
    [F_SetContinuousStates] = {"fmi2SetContinuousStates", S_EVENT | S_CONTINUOUS, IF_ME},
    [F_GetEventIndicators] = {"fmi2GetEventIndicators", M_ME_GET, IF_ME},
    [F_GetContinuousStates] = {"fmi2GetContinuousStates", M_ME_GET, IF_ME},
    [F_GetDerivatives] = {"fmi2GetDerivatives", M_ME_GET, IF_ME},
    [F_GetNominalsOfContinuousStates] = {"fmi2GetNominalsOfContinuousStates", S_INSTANTIATED | M_ME_GET, IF_ME},
    [F_SetRealInputDerivatives] = {"fmi2SetRealInputDerivatives", S_INSTANTIATED | S_INITIALIZATION | S_STEP_COMPLETE,
                                   IF_CS},
    [F_GetRealOutputDerivatives] = {"fmi2GetRealOutputDerivatives",
                                    S_STEP_COMPLETE | S_STEP_FAILED | S_STEP_CANCELED | S_TERMINATED | S_ERROR, IF_CS},
    [F_DoStep] = {"fmi2DoStep", S_STEP_COMPLETE, IF_CS},
    [F_CancelStep] = {"fmi2CancelStep", S_STEP_IN_PROGRESS, IF_CS},
    [F_GetStatus] = {"fmi2GetStatus", M_CS_STATUS, IF_CS},
    [F_GetRealStatus] = {"fmi2GetRealStatus", M_CS_STATUS, IF_CS},
    [F_GetIntegerStatus] = {"fmi2GetIntegerStatus", M_CS_STATUS, IF_CS},
    [F_GetBooleanStatus] = {"fmi2GetBooleanStatus", M_CS_STATUS, IF_CS},
    [F_GetStringStatus] = {"fmi2GetStringStatus", M_CS_STATUS, IF_CS},
};

/* ----------------------------------------------------------------------------------------- */
/* The instance: the generic one, then the importer's callbacks                               */

typedef struct {
    FmuInstance core;
    fmi2CallbackFunctions cb;
    char escaped[2 * sizeof ((FmuInstance *)0)->message + 1];
} Instance2;

/* The logger takes a printf format: every '%' of the finished message is doubled. */
static void sink(FmuInstance *in, FmuStatus status, const char *category, const char *message) {
    Instance2 *in2 = (Instance2 *)in;
    if (!in2->cb.logger) return;
    fmu_escape(message, '%', in2->escaped, sizeof in2->escaped);
    in2->cb.logger(in2->cb.componentEnvironment, in->name, (fmi2Status)status, category, in2->escaped);
}

/* Log before an instance exists (fmi2Instantiate). */
static void log_callbacks(const fmi2CallbackFunctions *cb, fmi2String name, const char *message) {
    char escaped[1025];
    if (!cb || !cb->logger) return;
    fmu_escape(message, '%', escaped, sizeof escaped);
    cb->logger(cb->componentEnvironment, name ? name : "?", fmi2Error, fmu_category_name(LOG_STATUS_ERROR), escaped);
}

#define BEGIN(f) FmuInstance *in = fmu_begin(c, &FN[f])
#define CALL(f) (&FN[f])

/* ----------------------------------------------------------------------------------------- */
/* Instance life cycle                                                                        */

const char *fmi2GetTypesPlatform(void) {
    return fmi2TypesPlatform;
}

const char *fmi2GetVersion(void) {
    return fmi2Version;
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories, const fmi2String categories[]) {
    BEGIN(F_SetDebugLogging);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_set_debug_logging(in, CALL(F_SetDebugLogging), loggingOn, nCategories, categories);
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    char why[512];
    Instance2 *in;
    (void)fmuResourceLocation; /* the FMU needs no resources */
    (void)visible;
    if (!functions) return NULL;
    if (!functions->allocateMemory || !functions->freeMemory) {
        log_callbacks(functions, instanceName, "fmi2Instantiate: the callbacks allocateMemory and freeMemory are required");
        return NULL;
    }
    if (fmuType != fmi2ModelExchange && fmuType != fmi2CoSimulation) {
        snprintf(why, sizeof why, "fmi2Instantiate: expected fmuType fmi2ModelExchange (0) or fmi2CoSimulation (1) but was %d",
                 (int)fmuType);
        log_callbacks(functions, instanceName, why);
        return NULL;
    }
    if (fmuType == fmi2ModelExchange && !MODEL_HAS_MODEL_EXCHANGE) {
        log_callbacks(functions, instanceName, "fmi2Instantiate: this FMU provides co-simulation only: expected "
                      "fmuType fmi2CoSimulation (1)");
        return NULL;
    }
    if (fmu_instantiate_problem("fmi2Instantiate", instanceName, fmuGUID, why, sizeof why)) {
        log_callbacks(functions, instanceName, why);
        return NULL;
    }
    in = (Instance2 *)fmu_create(sizeof(Instance2), 2, fmuType == fmi2ModelExchange ? FMU_ME : FMU_CS, instanceName,
                                 loggingOn, sink, functions->allocateMemory, functions->freeMemory);
    if (!in) {
        log_callbacks(functions, instanceName, "fmi2Instantiate: out of memory");
        return NULL;
    }
    in->cb = *functions;
    return in;
}

void fmi2FreeInstance(fmi2Component c) {
    BEGIN(F_FreeInstance);
    if (in) fmu_destroy(in);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    BEGIN(F_SetupExperiment);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_setup(in, CALL(F_SetupExperiment), toleranceDefined, tolerance, startTime, stopTimeDefined,
                                 stopTime);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    BEGIN(F_EnterInitializationMode);
    if (!in) return fmi2Error;
    in->state = S_INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    BEGIN(F_ExitInitializationMode);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_exit_initialization(in, CALL(F_ExitInitializationMode),
                                               in->iface == FMU_ME ? S_EVENT : S_STEP_COMPLETE);
}

fmi2Status fmi2Terminate(fmi2Component c) {
    BEGIN(F_Terminate);
    if (!in) return fmi2Error;
    in->state = S_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    BEGIN(F_Reset);
    if (!in) return fmi2Error;
    fmu_reset(in);
    return fmi2OK;
}

/* ----------------------------------------------------------------------------------------- */
/* Getters and setters                                                                        */

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    BEGIN(F_GetReal);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_get_real(in, CALL(F_GetReal), vr, nvr, value, nvr);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    BEGIN(F_GetInteger);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_get_integer(in, CALL(F_GetInteger), vr, nvr, value, nvr);
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    BEGIN(F_GetBoolean);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_no_variables(in, CALL(F_GetBoolean), "Boolean", vr, nvr, value);
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    BEGIN(F_GetString);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_no_variables(in, CALL(F_GetString), "String", vr, nvr, value);
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    BEGIN(F_SetReal);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_set_real(in, CALL(F_SetReal), vr, nvr, value, nvr);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    BEGIN(F_SetInteger);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_set_integer(in, CALL(F_SetInteger), vr, nvr, value);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    BEGIN(F_SetBoolean);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_no_variables(in, CALL(F_SetBoolean), "Boolean", vr, nvr, value);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    BEGIN(F_SetString);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_no_variables(in, CALL(F_SetString), "String", vr, nvr, value);
}

/* ----------------------------------------------------------------------------------------- */
/* FMU states                                                                                 */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    BEGIN(F_GetFMUstate);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_get_state(in, CALL(F_GetFMUstate), FMUstate);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    BEGIN(F_SetFMUstate);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_set_state(in, CALL(F_SetFMUstate), FMUstate);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    BEGIN(F_FreeFMUstate);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_free_state(in, CALL(F_FreeFMUstate), FMUstate);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    BEGIN(F_SerializedFMUstateSize);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_serialized_size(in, CALL(F_SerializedFMUstateSize), FMUstate, size);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    BEGIN(F_SerializeFMUstate);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_serialize(in, CALL(F_SerializeFMUstate), FMUstate, (unsigned char *)serializedState, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size, fmi2FMUstate *FMUstate) {
    BEGIN(F_DeSerializeFMUstate);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_deserialize(in, CALL(F_DeSerializeFMUstate), (const unsigned char *)serializedState, size,
                                       FMUstate);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    BEGIN(F_GetDirectionalDerivative);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_directional_derivative(in, CALL(F_GetDirectionalDerivative), vUnknown_ref, nUnknown,
                                                  vKnown_ref, nKnown, dvKnown, nKnown, dvUnknown, nUnknown);
}

/* ----------------------------------------------------------------------------------------- */
/* Model exchange                                                                             */

fmi2Status fmi2EnterEventMode(fmi2Component c) {
    BEGIN(F_EnterEventMode);
    if (!in) return fmi2Error;
    in->state = S_EVENT;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *eventInfo) {
    BEGIN(F_NewDiscreteStates);
    if (!in) return fmi2Error;
    if (fmu_null(in, CALL(F_NewDiscreteStates), "eventInfo", eventInfo)) return fmi2Error;
    fmu_update_discrete(in);
    eventInfo->newDiscreteStatesNeeded = fmi2False;
    eventInfo->terminateSimulation = fmi2False;
    eventInfo->nominalsOfContinuousStatesChanged = fmi2False;
    eventInfo->valuesOfContinuousStatesChanged = fmi2False; /* the medium changes, the states do not jump */
    eventInfo->nextEventTimeDefined = fmi2False;
    eventInfo->nextEventTime = 0.0;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    BEGIN(F_EnterContinuousTimeMode);
    if (!in) return fmi2Error;
    in->state = S_CONTINUOUS;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    BEGIN(F_CompletedIntegratorStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!in) return fmi2Error;
    if (fmu_null(in, CALL(F_CompletedIntegratorStep), "enterEventMode", enterEventMode) ||
        fmu_null(in, CALL(F_CompletedIntegratorStep), "terminateSimulation", terminateSimulation))
        return fmi2Error;
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    BEGIN(F_SetTime);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_set_time(in, CALL(F_SetTime), time);
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    BEGIN(F_SetContinuousStates);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_set_states(in, CALL(F_SetContinuousStates), x, nx);
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
    BEGIN(F_GetDerivatives);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_get_vector(in, CALL(F_GetDerivatives), VEC_DERIVATIVES, "derivatives", "nx", derivatives, nx);
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) {
    BEGIN(F_GetEventIndicators);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_get_vector(in, CALL(F_GetEventIndicators), VEC_INDICATORS, "eventIndicators", "ni",
                                      eventIndicators, ni);
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    BEGIN(F_GetContinuousStates);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_get_vector(in, CALL(F_GetContinuousStates), VEC_STATES, "x", "nx", x, nx);
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    BEGIN(F_GetNominalsOfContinuousStates);
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_get_vector(in, CALL(F_GetNominalsOfContinuousStates), VEC_NOMINALS, "x_nominal", "nx",
                                      x_nominal, nx);
}

/* ----------------------------------------------------------------------------------------- */
/* Co-simulation                                                                              */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    BEGIN(F_SetRealInputDerivatives);
    (void)vr;
    (void)order;
    (void)value;
    if (!in) return fmi2Error;
    if (nvr == 0) return fmi2OK;
    return (fmi2Status)fmu_fail(in, "fmi2SetRealInputDerivatives: not supported (canInterpolateInputs = false): "
                                    "inputs are held constant over a communication step");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    BEGIN(F_GetRealOutputDerivatives);
    (void)vr;
    (void)order;
    (void)value;
    if (!in) return fmi2Error;
    if (nvr == 0) return fmi2OK;
    return (fmi2Status)fmu_fail(in, "fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder = 0)");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentCommunicationPoint) {
    BEGIN(F_DoStep);
    FmuStepResult result;
    (void)noSetFMUStatePriorToCurrentCommunicationPoint;
    if (!in) return fmi2Error;
    return (fmi2Status)fmu_do_step(in, CALL(F_DoStep), currentCommunicationPoint, communicationStepSize, 0, 0, &result);
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    BEGIN(F_CancelStep);
    if (!in) return fmi2Error;
    return fmi2OK; /* unreachable: doStep never returns fmi2Pending */
}

static fmi2Status not_available(FmuInstance *in, FunctionId f, int kind) {
    fmu_log(in, FMU_DISCARD, LOG_STATUS_DISCARD, "%s: status kind %d is not available (fmi2DoStep is synchronous)",
            FN[f].name, kind);
    return fmi2Discard;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    BEGIN(F_GetStatus);
    if (!in) return fmi2Error;
    if (fmu_null(in, CALL(F_GetStatus), "value", value)) return fmi2Error;
    return not_available(in, F_GetStatus, (int)s);
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    BEGIN(F_GetRealStatus);
    if (!in) return fmi2Error;
    if (fmu_null(in, CALL(F_GetRealStatus), "value", value)) return fmi2Error;
    if (s != fmi2LastSuccessfulTime) return not_available(in, F_GetRealStatus, (int)s);
    *value = in->model.d.time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    BEGIN(F_GetIntegerStatus);
    if (!in) return fmi2Error;
    if (fmu_null(in, CALL(F_GetIntegerStatus), "value", value)) return fmi2Error;
    return not_available(in, F_GetIntegerStatus, (int)s);
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    BEGIN(F_GetBooleanStatus);
    if (!in) return fmi2Error;
    if (fmu_null(in, CALL(F_GetBooleanStatus), "value", value)) return fmi2Error;
    if (s != fmi2Terminated) return not_available(in, F_GetBooleanStatus, (int)s);
    *value = in->state == S_STEP_FAILED ? fmi2True : fmi2False; /* after a discarded step: stop here */
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    BEGIN(F_GetStringStatus);
    if (!in) return fmi2Error;
    if (fmu_null(in, CALL(F_GetStringStatus), "value", value)) return fmi2Error;
    return not_available(in, F_GetStringStatus, (int)s);
}
