/* fmi3_calls.c: the FMI 3.0 calling-sequence table, the FMI 3.0 instance and its logger. */
#include <stdlib.h>
#include <string.h>

#include "fmi3_calls.h"

const FmuCall FMI3_CALLS[F3_COUNT] = {
    [F3_SetDebugLogging] = {"fmi3SetDebugLogging", M3_LIVE, IF_BOTH},
    [F3_FreeInstance] = {"fmi3FreeInstance", M3_FREE, IF_BOTH},
    [F3_EnterInitializationMode] = {"fmi3EnterInitializationMode", S_INSTANTIATED, IF_BOTH},
    [F3_ExitInitializationMode] = {"fmi3ExitInitializationMode", S_INITIALIZATION, IF_BOTH},
    [F3_EnterEventMode] = {"fmi3EnterEventMode", S_CONTINUOUS | S_STEP_COMPLETE, IF_BOTH},
    [F3_Terminate] = {"fmi3Terminate", S_EVENT | S_CONTINUOUS | S_STEP_COMPLETE, IF_BOTH},
    [F3_Reset] = {"fmi3Reset", M3_LIVE, IF_BOTH},
    [F3_GetFloat32] = {"fmi3GetFloat32", M3_GET, IF_BOTH},
    [F3_GetFloat64] = {"fmi3GetFloat64", M3_GET, IF_BOTH},
    [F3_GetInt8] = {"fmi3GetInt8", M3_GET, IF_BOTH},
    [F3_GetUInt8] = {"fmi3GetUInt8", M3_GET, IF_BOTH},
    [F3_GetInt16] = {"fmi3GetInt16", M3_GET, IF_BOTH},
    [F3_GetUInt16] = {"fmi3GetUInt16", M3_GET, IF_BOTH},
    [F3_GetInt32] = {"fmi3GetInt32", M3_GET, IF_BOTH},
    [F3_GetUInt32] = {"fmi3GetUInt32", M3_GET, IF_BOTH},
    [F3_GetInt64] = {"fmi3GetInt64", M3_GET, IF_BOTH},
    [F3_GetUInt64] = {"fmi3GetUInt64", M3_GET, IF_BOTH},
    [F3_GetBoolean] = {"fmi3GetBoolean", M3_GET, IF_BOTH},
    [F3_GetString] = {"fmi3GetString", M3_GET, IF_BOTH},
    [F3_GetBinary] = {"fmi3GetBinary", M3_GET, IF_BOTH},
    [F3_GetClock] = {"fmi3GetClock", M3_GET, IF_BOTH},
    [F3_SetFloat32] = {"fmi3SetFloat32", M3_SET_FLOAT, IF_BOTH},
    [F3_SetFloat64] = {"fmi3SetFloat64", M3_SET_FLOAT, IF_BOTH},
    [F3_SetInt8] = {"fmi3SetInt8", M3_SET_OTHER, IF_BOTH},
    [F3_SetUInt8] = {"fmi3SetUInt8", M3_SET_OTHER, IF_BOTH},
    [F3_SetInt16] = {"fmi3SetInt16", M3_SET_OTHER, IF_BOTH},
    [F3_SetUInt16] = {"fmi3SetUInt16", M3_SET_OTHER, IF_BOTH},
    [F3_SetInt32] = {"fmi3SetInt32", M3_SET_OTHER, IF_BOTH},
    [F3_SetUInt32] = {"fmi3SetUInt32", M3_SET_OTHER, IF_BOTH},
    [F3_SetInt64] = {"fmi3SetInt64", M3_SET_OTHER, IF_BOTH},
    [F3_SetUInt64] = {"fmi3SetUInt64", M3_SET_OTHER, IF_BOTH},
    [F3_SetBoolean] = {"fmi3SetBoolean", M3_SET_OTHER, IF_BOTH},
    [F3_SetString] = {"fmi3SetString", M3_SET_OTHER, IF_BOTH},
    [F3_SetBinary] = {"fmi3SetBinary", M3_SET_OTHER, IF_BOTH},
    [F3_SetClock] = {"fmi3SetClock", M3_SET_OTHER, IF_BOTH},
    [F3_GetNumberOfVariableDependencies] = {"fmi3GetNumberOfVariableDependencies", M3_LIVE, IF_BOTH},
    [F3_GetVariableDependencies] = {"fmi3GetVariableDependencies", M3_LIVE, IF_BOTH},
    [F3_GetFMUState] = {"fmi3GetFMUState", M3_LIVE, IF_BOTH},
    [F3_SetFMUState] = {"fmi3SetFMUState", M3_LIVE, IF_BOTH},
    [F3_FreeFMUState] = {"fmi3FreeFMUState", M3_LIVE, IF_BOTH},
    [F3_SerializedFMUStateSize] = {"fmi3SerializedFMUStateSize", M3_LIVE, IF_BOTH},
    [F3_SerializeFMUState] = {"fmi3SerializeFMUState", M3_LIVE, IF_BOTH},
    [F3_DeserializeFMUState] = {"fmi3DeserializeFMUState", M3_LIVE, IF_BOTH},
    [F3_GetDirectionalDerivative] = {"fmi3GetDirectionalDerivative", M3_DERIVATIVE, IF_BOTH},
    [F3_GetAdjointDerivative] = {"fmi3GetAdjointDerivative", M3_DERIVATIVE, IF_BOTH},
    [F3_EnterConfigurationMode] = {"fmi3EnterConfigurationMode", S_INSTANTIATED | S_EVENT | S_STEP_COMPLETE, IF_BOTH},
    [F3_ExitConfigurationMode] = {"fmi3ExitConfigurationMode", 0, IF_BOTH}, /* never in configuration mode */
    [F3_GetIntervalDecimal] = {"fmi3GetIntervalDecimal", M3_LIVE, IF_BOTH},
    [F3_GetIntervalFraction] = {"fmi3GetIntervalFraction", M3_LIVE, IF_BOTH},
    [F3_GetShiftDecimal] = {"fmi3GetShiftDecimal", M3_LIVE, IF_BOTH},
    [F3_GetShiftFraction] = {"fmi3GetShiftFraction", M3_LIVE, IF_BOTH},
    [F3_SetIntervalDecimal] = {"fmi3SetIntervalDecimal", M3_LIVE, IF_BOTH},
    [F3_SetIntervalFraction] = {"fmi3SetIntervalFraction", M3_LIVE, IF_BOTH},
    [F3_SetShiftDecimal] = {"fmi3SetShiftDecimal", M3_LIVE, IF_BOTH},
    [F3_SetShiftFraction] = {"fmi3SetShiftFraction", M3_LIVE, IF_BOTH},
    [F3_EvaluateDiscreteStates] = {"fmi3EvaluateDiscreteStates", S_EVENT | S_CONTINUOUS, IF_ME},
    [F3_UpdateDiscreteStates] = {"fmi3UpdateDiscreteStates", S_EVENT, IF_BOTH},
    [F3_EnterContinuousTimeMode] = {"fmi3EnterContinuousTimeMode", S_EVENT, IF_ME},
    [F3_CompletedIntegratorStep] = {"fmi3CompletedIntegratorStep", S_CONTINUOUS, IF_ME},
    [F3_SetTime] = {"fmi3SetTime", S_EVENT | S_CONTINUOUS, IF_ME},
    [F3_SetContinuousStates] = {"fmi3SetContinuousStates", S_CONTINUOUS, IF_ME},
    [F3_GetContinuousStateDerivatives] = {"fmi3GetContinuousStateDerivatives", M3_ME_GET, IF_ME},
    [F3_GetEventIndicators] = {"fmi3GetEventIndicators", M3_ME_GET, IF_ME},
    [F3_GetContinuousStates] = {"fmi3GetContinuousStates", M3_ME_GET, IF_ME},
    [F3_GetNominalsOfContinuousStates] = {"fmi3GetNominalsOfContinuousStates", M3_ME_GET, IF_ME},
    [F3_GetNumberOfEventIndicators] = {"fmi3GetNumberOfEventIndicators", S_INSTANTIATED | M3_ME_GET, IF_ME},
    [F3_GetNumberOfContinuousStates] = {"fmi3GetNumberOfContinuousStates", S_INSTANTIATED | M3_ME_GET, IF_ME},
    [F3_EnterStepMode] = {"fmi3EnterStepMode", S_EVENT, IF_CS},
    [F3_GetOutputDerivatives] = {"fmi3GetOutputDerivatives", S_STEP_COMPLETE | S_TERMINATED, IF_CS},
    [F3_DoStep] = {"fmi3DoStep", S_STEP_COMPLETE, IF_CS},
    [F3_ActivateModelPartition] = {"fmi3ActivateModelPartition", 0, 0}, /* scheduled execution only */
};

/* FMI 3.0 messages may name variables as #<valueReference>#: a literal '#' is written "##". */
static void sink(FmuInstance *in, FmuStatus status, const char *category, const char *message) {
    Instance3 *in3 = (Instance3 *)in;
    if (!in3->log) return;
    fmu_escape(message, '#', in3->escaped, sizeof in3->escaped);
    in3->log(in3->env, (fmi3Status)status, category, in3->escaped);
}

void fmi3_log_early(fmi3InstanceEnvironment env, fmi3LogMessageCallback logMessage, const char *message) {
    char escaped[1025];
    if (!logMessage) return;
    fmu_escape(message, '#', escaped, sizeof escaped);
    logMessage(env, fmi3Error, fmu_category_name(LOG_STATUS_ERROR), escaped);
}

Instance3 *fmi3_create(const char *fn, FmuInterface iface, fmi3String instanceName, fmi3String instantiationToken,
                       fmi3Boolean loggingOn, fmi3InstanceEnvironment env, fmi3LogMessageCallback logMessage) {
    char why[512];
    Instance3 *in;
    if (fmu_instantiate_problem(fn, instanceName, instantiationToken, why, sizeof why)) {
        fmi3_log_early(env, logMessage, why);
        return NULL;
    }
    in = (Instance3 *)fmu_create(sizeof(Instance3), 3, iface, instanceName, loggingOn, sink, calloc, free);
    if (!in) {
        fmi3_log_early(env, logMessage, "out of memory");
        return NULL;
    }
    in->log = logMessage;
    in->env = env;
    return in;
}
