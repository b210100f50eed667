/* fmi2_wrapper.c: the FMI 2.0 functions (model exchange and co-simulation).
 *
 * Knows only FMI: each function checks that its instance is live, that it is called for the
 * right interface type and in a state its mask allows (the calling-sequence state machine of
 * FMI 2.0, as in the Reference-FMUs), checks its arguments, calls the model adapter or the
 * integrator, and escalates: fmi2Error moves the instance to the Error state, where only
 * getters, FMU-state functions, fmi2Reset and fmi2FreeInstance are allowed. Every problem is
 * logged, naming what was expected and what was given.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "instance.h"

/* ----------------------------------------------------------------------------------------- */
/* Calling-sequence masks                                                                     */

#define ME 1
#define CS 2
#define BOTH (ME | CS)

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

static const struct {
    const char *name;
    int mask;
    int iface;
} FN[F_COUNT] = {
    [F_SetDebugLogging] = {"fmi2SetDebugLogging", M_ALL_LIVE, BOTH},
    [F_FreeInstance] = {"fmi2FreeInstance", M_FREE, BOTH},
    [F_SetupExperiment] = {"fmi2SetupExperiment", S_INSTANTIATED, BOTH},
    [F_EnterInitializationMode] = {"fmi2EnterInitializationMode", S_INSTANTIATED, BOTH},
    [F_ExitInitializationMode] = {"fmi2ExitInitializationMode", S_INITIALIZATION, BOTH},
    [F_Terminate] = {"fmi2Terminate", S_EVENT | S_CONTINUOUS | S_STEP_COMPLETE | S_STEP_FAILED, BOTH},
    [F_Reset] = {"fmi2Reset", M_RESET, BOTH},
    [F_GetReal] = {"fmi2GetReal", M_GET, BOTH},
    [F_GetInteger] = {"fmi2GetInteger", M_GET, BOTH},
    [F_GetBoolean] = {"fmi2GetBoolean", M_GET, BOTH},
    [F_GetString] = {"fmi2GetString", M_GET, BOTH},
    [F_SetReal] = {"fmi2SetReal", M_SET_REAL, BOTH},
    [F_SetInteger] = {"fmi2SetInteger", M_SET_OTHER, BOTH},
    [F_SetBoolean] = {"fmi2SetBoolean", M_SET_OTHER, BOTH},
    [F_SetString] = {"fmi2SetString", M_SET_OTHER, BOTH},
    [F_GetFMUstate] = {"fmi2GetFMUstate", M_RESET, BOTH},
    [F_SetFMUstate] = {"fmi2SetFMUstate", M_RESET, BOTH},
    [F_FreeFMUstate] = {"fmi2FreeFMUstate", M_RESET, BOTH},
    [F_SerializedFMUstateSize] = {"fmi2SerializedFMUstateSize", M_RESET, BOTH},
    [F_SerializeFMUstate] = {"fmi2SerializeFMUstate", M_RESET, BOTH},
    [F_DeSerializeFMUstate] = {"fmi2DeSerializeFMUstate", M_RESET, BOTH},
    [F_GetDirectionalDerivative] = {"fmi2GetDirectionalDerivative", M_GET, BOTH},
    [F_EnterEventMode] = {"fmi2EnterEventMode", S_EVENT | S_CONTINUOUS, ME},
    [F_NewDiscreteStates] = {"fmi2NewDiscreteStates", S_EVENT, ME},
    [F_EnterContinuousTimeMode] = {"fmi2EnterContinuousTimeMode", S_EVENT, ME},
    [F_CompletedIntegratorStep] = {"fmi2CompletedIntegratorStep", S_CONTINUOUS, ME},
    [F_SetTime] = {"fmi2SetTime", S_EVENT | S_CONTINUOUS, ME},
    [F_SetContinuousStates] = {"fmi2SetContinuousStates", S_EVENT | S_CONTINUOUS, ME},
    [F_GetEventIndicators] = {"fmi2GetEventIndicators", M_ME_GET, ME},
    [F_GetContinuousStates] = {"fmi2GetContinuousStates", M_ME_GET, ME},
    [F_GetDerivatives] = {"fmi2GetDerivatives", M_ME_GET, ME},
    [F_GetNominalsOfContinuousStates] = {"fmi2GetNominalsOfContinuousStates", S_INSTANTIATED | M_ME_GET, ME},
    [F_SetRealInputDerivatives] = {"fmi2SetRealInputDerivatives", S_INSTANTIATED | S_INITIALIZATION | S_STEP_COMPLETE, CS},
    [F_GetRealOutputDerivatives] = {"fmi2GetRealOutputDerivatives",
                                    S_STEP_COMPLETE | S_STEP_FAILED | S_STEP_CANCELED | S_TERMINATED | S_ERROR, CS},
    [F_DoStep] = {"fmi2DoStep", S_STEP_COMPLETE, CS},
    [F_CancelStep] = {"fmi2CancelStep", S_STEP_IN_PROGRESS, CS},
    [F_GetStatus] = {"fmi2GetStatus", M_CS_STATUS, CS},
    [F_GetRealStatus] = {"fmi2GetRealStatus", M_CS_STATUS, CS},
    [F_GetIntegerStatus] = {"fmi2GetIntegerStatus", M_CS_STATUS, CS},
    [F_GetBooleanStatus] = {"fmi2GetBooleanStatus", M_CS_STATUS, CS},
    [F_GetStringStatus] = {"fmi2GetStringStatus", M_CS_STATUS, CS},
};

static const char *type_name(fmi2Type t) {
    return t == fmi2ModelExchange ? "ModelExchange" : "CoSimulation";
}

/* Status escalation: an Error leaves the instance in the Error state, a Fatal in Fatal. */
static fmi2Status finish(Instance *in, fmi2Status status) {
    if (status == fmi2Fatal) {
        in->state = S_FATAL;
    } else if (status == fmi2Error && in->state != S_FATAL) {
        in->state = S_ERROR;
    }
    return status;
}

#define FAIL(in, ...) (fmu_log((in), fmi2Error, LOG_STATUS_ERROR, __VA_ARGS__), finish((in), fmi2Error))

/* The live instance behind c if function f may be called on it now, else NULL (logged). */
static Instance *begin(fmi2Component c, FunctionId f) {
    Instance *in = (Instance *)c;
    if (!in || in->magic != INSTANCE_MAGIC) return NULL;
    if (fmu_log_enabled(in, LOG_CALLS)) fmu_log(in, fmi2OK, LOG_CALLS, "%s (state %s)", FN[f].name, fmu_state_name(in->state));
    if (!(FN[f].iface & (in->type == fmi2ModelExchange ? ME : CS))) {
        FAIL(in, "%s: not available for an instance of type %s (it belongs to %s)", FN[f].name, type_name(in->type),
              FN[f].iface == ME ? "ModelExchange" : "CoSimulation");
        return NULL;
    }
    if (!(in->state & FN[f].mask)) {
        FAIL(in, "%s: illegal call sequence: not allowed in state %s", FN[f].name, fmu_state_name(in->state));
        return NULL;
    }
    return in;
}

static int null_arg(Instance *in, FunctionId f, const char *arg, const void *p) {
    if (p) return 0;
    FAIL(in, "%s: argument %s is NULL", FN[f].name, arg);
    return 1;
}

static fmi2Status check_size(Instance *in, FunctionId f, const char *arg, size_t got, size_t expected) {
    if (got == expected) return fmi2OK;
    return FAIL(in, "%s: expected %s = %lu but was %lu", FN[f].name, arg, (unsigned long)expected, (unsigned long)got);
}

/* ----------------------------------------------------------------------------------------- */
/* Instance life cycle                                                                        */

const char *fmi2GetTypesPlatform(void) {
    return fmi2TypesPlatform;
}

const char *fmi2GetVersion(void) {
    return fmi2Version;
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories, const fmi2String categories[]) {
    Instance *in = begin(c, F_SetDebugLogging);
    if (!in) return fmi2Error;
    return finish(in, fmu_set_debug_logging(in, loggingOn, nCategories, categories));
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    Instance *in;
    size_t len;
    (void)fmuResourceLocation; /* the FMU needs no resources */
    (void)visible;
    if (!functions) return NULL;
    if (!functions->allocateMemory || !functions->freeMemory) {
        fmu_log_callbacks(functions, instanceName, "fmi2Instantiate: the callbacks allocateMemory and freeMemory are required");
        return NULL;
    }
    if (!instanceName || !instanceName[0]) {
        fmu_log_callbacks(functions, instanceName, "fmi2Instantiate: expected a non-empty instanceName");
        return NULL;
    }
    if (fmuType != fmi2ModelExchange && fmuType != fmi2CoSimulation) {
        fmu_log_callbacks(functions, instanceName, "fmi2Instantiate: expected fmuType fmi2ModelExchange (0) or fmi2CoSimulation (1) but was %d",
                          (int)fmuType);
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, MODEL_GUID) != 0) {
        fmu_log_callbacks(functions, instanceName, "fmi2Instantiate: expected GUID %s but was %s", MODEL_GUID,
                          fmuGUID ? fmuGUID : "NULL");
        return NULL;
    }
    in = (Instance *)functions->allocateMemory(1, sizeof(Instance));
    len = strlen(instanceName) + 1;
    if (!in || !(in->name = (char *)functions->allocateMemory(len, 1))) {
        if (in) functions->freeMemory(in);
        fmu_log_callbacks(functions, instanceName, "fmi2Instantiate: out of memory");
        return NULL;
    }
    memcpy(in->name, instanceName, len);
    in->cb = *functions;
    in->magic = INSTANCE_MAGIC;
    in->type = fmuType;
    in->state = S_INSTANTIATED;
    in->logging_on = loggingOn ? 1 : 0;
    in->categories = ~0u & ~(1u << LOG_CALLS);
    in->stop_defined = 0;
    in->stop_time = 0.0;
    in->first[0] = in->first[1] = in->first[2] = NULL;
    model_defaults(&in->model);
    cosim_init(&in->cosim);
    return in;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *in = begin(c, F_FreeInstance);
    fmi2CallbackFreeMemory release;
    if (!in) return;
    release = in->cb.freeMemory;
    in->magic = 0;
    release(in->name);
    release(in);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    Instance *in = begin(c, F_SetupExperiment);
    if (!in) return fmi2Error;
    if (!isfinite(startTime)) return FAIL(in, "fmi2SetupExperiment: expected a finite startTime but was %g", startTime);
    if (stopTimeDefined && !(isfinite(stopTime) && stopTime >= startTime))
        return FAIL(in, "fmi2SetupExperiment: expected a finite stopTime >= startTime = %.17g but was %g", startTime, stopTime);
    if (toleranceDefined && !(isfinite(tolerance) && tolerance > 0.0))
        return FAIL(in, "fmi2SetupExperiment: expected a tolerance > 0 but was %g", tolerance);
    in->model.d.time = startTime;
    in->stop_defined = stopTimeDefined ? 1 : 0;
    in->stop_time = stopTimeDefined ? stopTime : 0.0;
    if (toleranceDefined) in->model.d.set[SOLVER_RTOL] = tolerance; /* it sets solver.rtol */
    model_invalidate(&in->model);
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Instance *in = begin(c, F_EnterInitializationMode);
    if (!in) return fmi2Error;
    in->state = S_INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Instance *in = begin(c, F_ExitInitializationMode);
    const double *xdot;
    int i;
    if (!in) return fmi2Error;
    model_finish_initialization(&in->model);
    xdot = model_derivatives(&in->model);
    for (i = 0; i < MODEL_NX; i++)
        if (!isfinite(xdot[i]))
            return FAIL(in, "fmi2ExitInitializationMode: der(%s) is not finite at the initial state: check the parameters",
                         model_state_name(i));
    in->model.d.h_next = 0.0;
    in->state = in->type == fmi2ModelExchange ? S_EVENT : S_STEP_COMPLETE;
    fmu_log(in, fmi2OK, LOG_EVENTS, "initialised at t = %.17g in medium %d", in->model.d.time, in->model.d.medium);
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    Instance *in = begin(c, F_Terminate);
    if (!in) return fmi2Error;
    in->state = S_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    Instance *in = begin(c, F_Reset);
    if (!in) return fmi2Error;
    model_defaults(&in->model);
    in->stop_defined = 0;
    in->stop_time = 0.0;
    in->state = S_INSTANTIATED;
    return fmi2OK;
}

/* ----------------------------------------------------------------------------------------- */
/* Getters and setters                                                                        */

static const char *type_label(VarType t) {
    return t == TYPE_REAL ? "Real" : "Integer";
}

/* The table row of vr as type t, or NULL (logged: unknown, or a variable of another type).
 * `hint`: the row found for the previous value reference of the list, or NULL. */
static const VarInfo *lookup_near(Instance *in, FunctionId f, VarType t, fmi2ValueReference vr, const VarInfo *hint) {
    const VarInfo *v = model_find_near(t, vr, hint);
    const VarInfo *other;
    if (v) return v;
    other = model_find(t == TYPE_REAL ? TYPE_INTEGER : TYPE_REAL, vr);
    if (other)
        FAIL(in, "%s: value reference %u is the %s variable '%s', not a %s", FN[f].name, (unsigned)vr,
              type_label((VarType)other->type), other->name, type_label(t));
    else
        FAIL(in, "%s: unknown value reference %u (no %s variable has it)", FN[f].name, (unsigned)vr, type_label(t));
    return NULL;
}

static const VarInfo *lookup(Instance *in, FunctionId f, VarType t, fmi2ValueReference vr) {
    return lookup_near(in, f, t, vr, NULL);
}

/* The row of the first value reference of a list, remembered per function in `slot`. */
static const VarInfo *lookup_first(Instance *in, FunctionId f, VarType t, fmi2ValueReference vr, int slot) {
    const VarInfo *v = in->first[slot];
    if (v && v->vr == vr && v->type == (unsigned char)t) return v;
    v = lookup_near(in, f, t, vr, NULL);
    in->first[slot] = v;
    return v;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    Instance *in = begin(c, F_GetReal);
    const VarInfo *v = NULL;
    size_t i;
    if (!in) return fmi2Error;
    if (nvr > 0 && (null_arg(in, F_GetReal, "vr", vr) || null_arg(in, F_GetReal, "value", value))) return fmi2Error;
    for (i = 0; i < nvr; i++) {
        v = i == 0 ? lookup_first(in, F_GetReal, TYPE_REAL, vr[0], 0) : lookup_near(in, F_GetReal, TYPE_REAL, vr[i], v);
        if (!v) return fmi2Error;
        value[i] = model_get_real(&in->model, v);
        if (!isfinite(value[i]))
            return FAIL(in, "fmi2GetReal: '%s' (vr %u) is not finite (%g)", v->name, (unsigned)vr[i], value[i]);
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    Instance *in = begin(c, F_GetInteger);
    size_t i;
    if (!in) return fmi2Error;
    if (nvr > 0 && (null_arg(in, F_GetInteger, "vr", vr) || null_arg(in, F_GetInteger, "value", value))) return fmi2Error;
    for (i = 0; i < nvr; i++) {
        const VarInfo *v = i == 0 ? lookup_first(in, F_GetInteger, TYPE_INTEGER, vr[0], 2)
                                  : lookup(in, F_GetInteger, TYPE_INTEGER, vr[i]);
        if (!v) return fmi2Error;
        value[i] = model_get_integer(&in->model, v);
    }
    return fmi2OK;
}

/* The FMU has no Boolean or String variables: any value reference is unknown. */
static fmi2Status no_variables(Instance *in, FunctionId f, const char *type, const fmi2ValueReference vr[], size_t nvr,
                               const void *value) {
    if (nvr == 0) return fmi2OK;
    if (null_arg(in, f, "vr", vr) || null_arg(in, f, "value", value)) return fmi2Error;
    return FAIL(in, "%s: unknown value reference %u (the FMU has no %s variables)", FN[f].name, (unsigned)vr[0], type);
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    Instance *in = begin(c, F_GetBoolean);
    if (!in) return fmi2Error;
    return no_variables(in, F_GetBoolean, "Boolean", vr, nvr, value);
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    Instance *in = begin(c, F_GetString);
    if (!in) return fmi2Error;
    return no_variables(in, F_GetString, "String", vr, nvr, value);
}

/* Why v cannot be set in the current state, or NULL. */
static const char *not_settable(const Instance *in, const VarInfo *v) {
    const int before_init = S_INSTANTIATED | S_INITIALIZATION;
    switch (v->causality) {
    case CAUS_INPUT:
        return NULL; /* SetReal's mask already excludes the states where inputs are fixed */
    case CAUS_PARAMETER:
        if (v->variability == VARI_FIXED && !(in->state & before_init))
            return "it is a fixed parameter: set it before fmi2ExitInitializationMode";
        if (v->variability == VARI_TUNABLE && !(in->state & (before_init | S_EVENT | S_STEP_COMPLETE)))
            return "it is a tunable parameter: set it in event mode or between communication steps";
        return NULL;
    default:
        return "it is computed by the FMU (causality output or local)";
    }
}

/* Why value is not acceptable for v, written into buf, or NULL. */
static const char *bad_value(const VarInfo *v, double value, char *buf, size_t size) {
    static const char *const DOMAIN_TEXT[] = {"finite", "> 0", ">= 0", "< 0", "<= 0"};
    int ok;
    if (!isfinite(value)) {
        snprintf(buf, size, "expected a finite value but got %g", value);
        return buf;
    }
    switch (v->domain) {
    case DOM_POSITIVE: ok = value > 0.0; break;
    case DOM_NONNEGATIVE: ok = value >= 0.0; break;
    case DOM_NEGATIVE: ok = value < 0.0; break;
    case DOM_NONPOSITIVE: ok = value <= 0.0; break;
    default: ok = 1;
    }
    if (!ok) {
        snprintf(buf, size, "expected %s but got %.17g", DOMAIN_TEXT[v->domain], value);
        return buf;
    }
    /* bounds with a 1e-12 relative margin: a master's rounding (pi/2 + 1 ulp) is not an error */
    if ((v->has_min && value < v->min - 1e-12 * fmax(1.0, fabs(v->min))) ||
        (v->has_max && value > v->max + 1e-12 * fmax(1.0, fabs(v->max)))) {
        snprintf(buf, size, "expected a value in [%.17g, %.17g] but got %.17g", v->has_min ? v->min : -HUGE_VAL,
                 v->has_max ? v->max : HUGE_VAL, value);
        return buf;
    }
    return NULL;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    Instance *in = begin(c, F_SetReal);
    const VarInfo *v = NULL;
    char buf[160];
    size_t i;
    if (!in) return fmi2Error;
    if (nvr > 0 && (null_arg(in, F_SetReal, "vr", vr) || null_arg(in, F_SetReal, "value", value))) return fmi2Error;
    for (i = 0; i < nvr; i++) { /* all or nothing: check every value before setting any */
        const char *why;
        v = i == 0 ? lookup_first(in, F_SetReal, TYPE_REAL, vr[0], 1) : lookup_near(in, F_SetReal, TYPE_REAL, vr[i], v);
        if (!v) return fmi2Error;
        if ((why = not_settable(in, v)) != NULL)
            return FAIL(in, "fmi2SetReal: cannot set '%s' (vr %u) in state %s: %s", v->name, (unsigned)vr[i],
                         fmu_state_name(in->state), why);
        if ((why = bad_value(v, value[i], buf, sizeof buf)) != NULL)
            return FAIL(in, "fmi2SetReal: '%s' (vr %u): %s", v->name, (unsigned)vr[i], why);
    }
    for (i = 0, v = NULL; i < nvr; i++) {
        v = i == 0 ? in->first[1] : model_find_near(TYPE_REAL, vr[i], v);
        model_set_real(&in->model, v, value[i]);
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    Instance *in = begin(c, F_SetInteger);
    const VarInfo *v;
    const char *why;
    if (!in) return fmi2Error;
    if (nvr == 0) return fmi2OK;
    if (null_arg(in, F_SetInteger, "vr", vr) || null_arg(in, F_SetInteger, "value", value)) return fmi2Error;
    if (!(v = lookup(in, F_SetInteger, TYPE_INTEGER, vr[0]))) return fmi2Error;
    /* the Integer variables are all computed by the FMU (medium, n_switch) */
    why = not_settable(in, v);
    return FAIL(in, "fmi2SetInteger: cannot set '%s' (vr %u): %s", v->name, (unsigned)vr[0],
                why ? why : "the FMU has no settable Integer variables");
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    Instance *in = begin(c, F_SetBoolean);
    if (!in) return fmi2Error;
    return no_variables(in, F_SetBoolean, "Boolean", vr, nvr, value);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    Instance *in = begin(c, F_SetString);
    if (!in) return fmi2Error;
    return no_variables(in, F_SetString, "String", vr, nvr, value);
}

/* ----------------------------------------------------------------------------------------- */
/* FMU states                                                                                 */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Instance *in = begin(c, F_GetFMUstate);
    if (!in) return fmi2Error;
    return finish(in, fmu_get_state(in, FMUstate));
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    Instance *in = begin(c, F_SetFMUstate);
    if (!in) return fmi2Error;
    return finish(in, fmu_set_state(in, FMUstate));
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Instance *in = begin(c, F_FreeFMUstate);
    if (!in) return fmi2Error;
    return finish(in, fmu_free_state(in, FMUstate));
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    Instance *in = begin(c, F_SerializedFMUstateSize);
    if (!in) return fmi2Error;
    if (null_arg(in, F_SerializedFMUstateSize, "FMUstate", FMUstate) ||
        null_arg(in, F_SerializedFMUstateSize, "size", size))
        return fmi2Error;
    if (((Snapshot *)FMUstate)->magic != SNAPSHOT_MAGIC)
        return FAIL(in, "fmi2SerializedFMUstateSize: FMUstate is not a state of this FMU (bad marker)");
    *size = fmu_serialized_size();
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    Instance *in = begin(c, F_SerializeFMUstate);
    if (!in) return fmi2Error;
    return finish(in, fmu_serialize(in, FMUstate, serializedState, size));
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size, fmi2FMUstate *FMUstate) {
    Instance *in = begin(c, F_DeSerializeFMUstate);
    if (!in) return fmi2Error;
    return finish(in, fmu_deserialize(in, serializedState, size, FMUstate));
}

/* ----------------------------------------------------------------------------------------- */
/* Directional derivatives: exact, from CasADi's forward mode                                 */

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    const FunctionId f = F_GetDirectionalDerivative;
    Instance *in = begin(c, f);
    double dx[MODEL_NX_ALLOC], du[MODEL_NU_ALLOC], dxdot[MODEL_NX_ALLOC], dy[MODEL_NY_ALLOC];
    size_t i;
    if (!in) return fmi2Error;
    if (nKnown > 0 && (null_arg(in, f, "vKnown_ref", vKnown_ref) || null_arg(in, f, "dvKnown", dvKnown))) return fmi2Error;
    if (nUnknown > 0 && (null_arg(in, f, "vUnknown_ref", vUnknown_ref) || null_arg(in, f, "dvUnknown", dvUnknown)))
        return fmi2Error;
    memset(dx, 0, sizeof dx);
    memset(du, 0, sizeof du);
    for (i = 0; i < nKnown; i++) {
        const VarInfo *v = lookup(in, f, TYPE_REAL, vKnown_ref[i]);
        if (!v) return fmi2Error;
        if (!isfinite(dvKnown[i]))
            return FAIL(in, "%s: dvKnown[%lu] for '%s': expected a finite value but got %g", FN[f].name,
                         (unsigned long)i, v->name, dvKnown[i]);
        if (v->state >= 0 && v->kind != KIND_DERIVATIVE) {
            dx[v->state] += dvKnown[i];
        } else if (v->kind == KIND_INPUT) {
            du[v->index] += dvKnown[i];
        } else {
            return FAIL(in, "%s: known '%s' (vr %u): derivatives are provided with respect to states and inputs only",
                         FN[f].name, v->name, (unsigned)vKnown_ref[i]);
        }
    }
    for (i = 0; i < nUnknown; i++) { /* check every unknown before evaluating */
        const VarInfo *v = lookup(in, f, TYPE_REAL, vUnknown_ref[i]);
        if (!v) return fmi2Error;
        if (v->kind != KIND_DERIVATIVE && v->kind != KIND_OUTPUT && v->kind != KIND_STATE && v->kind != KIND_T_SWITCH)
            return FAIL(in, "%s: unknown '%s' (vr %u): expected a derivative, an output or a state", FN[f].name, v->name,
                         (unsigned)vUnknown_ref[i]);
    }
    model_jvp(&in->model, dx, du, dxdot, dy);
    for (i = 0; i < nUnknown; i++) {
        const VarInfo *v = model_find(TYPE_REAL, vUnknown_ref[i]);
        switch (v->kind) {
        case KIND_DERIVATIVE: dvUnknown[i] = dxdot[v->index]; break;
        case KIND_OUTPUT: dvUnknown[i] = dy[v->index]; break;
        case KIND_STATE: dvUnknown[i] = dx[v->index]; break;
        default: dvUnknown[i] = 0.0; /* a discrete output: piecewise constant */
        }
    }
    return fmi2OK;
}

/* ----------------------------------------------------------------------------------------- */
/* Model exchange                                                                             */

static void log_switch(Instance *in, double t, int from, int to) {
    fmu_log(in, fmi2OK, LOG_EVENTS, "t = %.17g: medium %d -> %d", t, from, to);
}

fmi2Status fmi2EnterEventMode(fmi2Component c) {
    Instance *in = begin(c, F_EnterEventMode);
    if (!in) return fmi2Error;
    in->state = S_EVENT;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *eventInfo) {
    Instance *in = begin(c, F_NewDiscreteStates);
    int from;
    if (!in) return fmi2Error;
    if (null_arg(in, F_NewDiscreteStates, "eventInfo", eventInfo)) return fmi2Error;
    from = in->model.d.medium;
    if (model_update_medium(&in->model)) log_switch(in, in->model.d.time, from, in->model.d.medium);
    /* the switching logic is idempotent: one iteration reaches the fixed point */
    eventInfo->newDiscreteStatesNeeded = fmi2False;
    eventInfo->terminateSimulation = fmi2False;
    eventInfo->nominalsOfContinuousStatesChanged = fmi2False;
    eventInfo->valuesOfContinuousStatesChanged = fmi2False;
    eventInfo->nextEventTimeDefined = fmi2False;
    eventInfo->nextEventTime = 0.0;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    Instance *in = begin(c, F_EnterContinuousTimeMode);
    if (!in) return fmi2Error;
    in->state = S_CONTINUOUS;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    Instance *in = begin(c, F_CompletedIntegratorStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!in) return fmi2Error;
    if (null_arg(in, F_CompletedIntegratorStep, "enterEventMode", enterEventMode) ||
        null_arg(in, F_CompletedIntegratorStep, "terminateSimulation", terminateSimulation))
        return fmi2Error;
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    Instance *in = begin(c, F_SetTime);
    if (!in) return fmi2Error;
    if (!isfinite(time)) return FAIL(in, "fmi2SetTime: expected a finite time but was %g", time);
    in->model.d.time = time;
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    Instance *in = begin(c, F_SetContinuousStates);
    size_t i;
    if (!in) return fmi2Error;
    if (check_size(in, F_SetContinuousStates, "nx", nx, MODEL_NX) != fmi2OK) return fmi2Error;
    if (null_arg(in, F_SetContinuousStates, "x", x)) return fmi2Error;
    for (i = 0; i < nx; i++)
        if (!isfinite(x[i]))
            return FAIL(in, "fmi2SetContinuousStates: x[%lu] ('%s'): expected a finite value but got %g", (unsigned long)i,
                         model_state_name((int)i), x[i]);
    model_set_states(&in->model, x);
    return fmi2OK;
}

/* Copy n = expected values into out[] (the argument `name`, its size argument `size_name`). */
static fmi2Status get_vector(Instance *in, FunctionId f, const char *name, const char *size_name, double out[],
                             size_t n, size_t expected, const double *values, int check_finite) {
    size_t i;
    if (check_size(in, f, size_name, n, expected) != fmi2OK) return fmi2Error;
    if (n > 0 && null_arg(in, f, name, out)) return fmi2Error;
    for (i = 0; i < n; i++) {
        out[i] = values[i];
        if (check_finite && !isfinite(out[i]))
            return FAIL(in, "%s: der(%s) is not finite (%g)", FN[f].name, model_state_name((int)i), out[i]);
    }
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
    Instance *in = begin(c, F_GetDerivatives);
    if (!in) return fmi2Error;
    return get_vector(in, F_GetDerivatives, "derivatives", "nx", derivatives, nx, MODEL_NX, model_derivatives(&in->model), 1);
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) {
    Instance *in = begin(c, F_GetEventIndicators);
    if (!in) return fmi2Error;
    return get_vector(in, F_GetEventIndicators, "eventIndicators", "ni", eventIndicators, ni, MODEL_NZ, model_indicators(&in->model), 0);
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    Instance *in = begin(c, F_GetContinuousStates);
    if (!in) return fmi2Error;
    return get_vector(in, F_GetContinuousStates, "x", "nx", x, nx, MODEL_NX, model_states(&in->model), 0);
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    Instance *in = begin(c, F_GetNominalsOfContinuousStates);
    size_t i;
    if (!in) return fmi2Error;
    if (check_size(in, F_GetNominalsOfContinuousStates, "nx", nx, MODEL_NX) != fmi2OK) return fmi2Error;
    if (null_arg(in, F_GetNominalsOfContinuousStates, "x_nominal", x_nominal)) return fmi2Error;
    for (i = 0; i < nx; i++) x_nominal[i] = model_nominal((int)i);
    return fmi2OK;
}

/* ----------------------------------------------------------------------------------------- */
/* Co-simulation                                                                              */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    Instance *in = begin(c, F_SetRealInputDerivatives);
    (void)vr;
    (void)order;
    (void)value;
    if (!in) return fmi2Error;
    if (nvr == 0) return fmi2OK;
    return FAIL(in, "fmi2SetRealInputDerivatives: not supported (canInterpolateInputs = false): inputs are held "
                     "constant over a communication step");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    Instance *in = begin(c, F_GetRealOutputDerivatives);
    (void)vr;
    (void)order;
    (void)value;
    if (!in) return fmi2Error;
    if (nvr == 0) return fmi2OK;
    return FAIL(in, "fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder = 0)");
}

static void cosim_event(void *ctx, double t, int from, int to) {
    log_switch((Instance *)ctx, t, from, to);
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentCommunicationPoint) {
    Instance *in = begin(c, F_DoStep);
    const double t = currentCommunicationPoint, h = communicationStepSize;
    char message[256];
    double now, t_end;
    CosimStatus rc;
    (void)noSetFMUStatePriorToCurrentCommunicationPoint;
    if (!in) return fmi2Error;
    now = in->model.d.time;
    if (!isfinite(t)) return FAIL(in, "fmi2DoStep: expected a finite currentCommunicationPoint but was %g", t);
    if (!isfinite(h) || !(h > 0.0))
        return FAIL(in, "fmi2DoStep: expected a finite communicationStepSize > 0 but was %g", h);
    if (fabs(t - now) > 1e-9 * fmax(1.0, fabs(now)))
        return FAIL(in, "fmi2DoStep: expected currentCommunicationPoint = %.17g (the FMU's time) but was %.17g", now, t);
    t_end = t + h;
    if (!(t_end > t)) return FAIL(in, "fmi2DoStep: communicationStepSize %g is too small to advance from t = %.17g", h, t);
    if (in->stop_defined && t_end > in->stop_time + 1e-9 * fmax(1.0, fabs(in->stop_time)))
        return FAIL(in, "fmi2DoStep: the step ends at %.17g, past stopTime = %.17g", t_end, in->stop_time);
    in->model.d.time = t; /* adopt the master's clock */
    rc = cosim_step(&in->model, &in->cosim, t_end, cosim_event, in, message, sizeof message);
    if (rc == COSIM_DISCARD) {
        fmu_log(in, fmi2Discard, LOG_STATUS_DISCARD, "fmi2DoStep: %s; the FMU stopped at t = %.17g", message,
                in->model.d.time);
        in->state = S_STEP_FAILED;
        return fmi2Discard;
    }
    if (rc == COSIM_ERROR) return FAIL(in, "fmi2DoStep: %s", message);
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    Instance *in = begin(c, F_CancelStep);
    if (!in) return fmi2Error;
    return fmi2OK; /* unreachable: doStep never returns fmi2Pending */
}

static fmi2Status not_available(Instance *in, FunctionId f, int kind) {
    fmu_log(in, fmi2Discard, LOG_STATUS_DISCARD, "%s: status kind %d is not available (fmi2DoStep is synchronous)",
            FN[f].name, kind);
    return fmi2Discard;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    Instance *in = begin(c, F_GetStatus);
    if (!in) return fmi2Error;
    if (null_arg(in, F_GetStatus, "value", value)) return fmi2Error;
    return not_available(in, F_GetStatus, (int)s);
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    Instance *in = begin(c, F_GetRealStatus);
    if (!in) return fmi2Error;
    if (null_arg(in, F_GetRealStatus, "value", value)) return fmi2Error;
    if (s != fmi2LastSuccessfulTime) return not_available(in, F_GetRealStatus, (int)s);
    *value = in->model.d.time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    Instance *in = begin(c, F_GetIntegerStatus);
    if (!in) return fmi2Error;
    if (null_arg(in, F_GetIntegerStatus, "value", value)) return fmi2Error;
    return not_available(in, F_GetIntegerStatus, (int)s);
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    Instance *in = begin(c, F_GetBooleanStatus);
    if (!in) return fmi2Error;
    if (null_arg(in, F_GetBooleanStatus, "value", value)) return fmi2Error;
    if (s != fmi2Terminated) return not_available(in, F_GetBooleanStatus, (int)s);
    *value = in->state == S_STEP_FAILED ? fmi2True : fmi2False; /* after a discarded step: stop here */
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    Instance *in = begin(c, F_GetStringStatus);
    if (!in) return fmi2Error;
    if (null_arg(in, F_GetStringStatus, "value", value)) return fmi2Error;
    return not_available(in, F_GetStringStatus, (int)s);
}
