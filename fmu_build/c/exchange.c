/* exchange.c: model exchange. The importer's integrator advances the continuous states; the
 * FMU evaluates derivatives and event indicators at the states and time it is given, and
 * applies the switching logic in event mode. The medium is the only discrete state and no
 * continuous state jumps at an event: a master must restart its integrator after every event
 * on its own (the FMU reports valuesOfContinuousStatesChanged = false, as it must). The inputs
 * are the master's, taken as they are: an input delay (co-simulation only) is warned about. */
#include <math.h>

#include "fmu.h"

void fmu_log_switch(FmuInstance *in, double t, int from, int to) {
    fmu_log(in, FMU_OK, LOG_EVENTS, "t = %.17g: medium %d -> %d", t, from, to);
}

void fmu_update_discrete(FmuInstance *in) {
    const int from = in->model.d.medium;
    if (model_update_medium(&in->model)) fmu_log_switch(in, in->model.d.time, from, in->model.d.medium);
    /* the switching logic is idempotent: one iteration reaches the fixed point */
}

FmuStatus fmu_warn_input_delay(FmuInstance *in, const FmuCall *f) {
#if MODEL_ND == 0
    (void)in;
    (void)f;
    return FMU_OK;
#else
    double delay;
    if (in->iface != FMU_ME) return FMU_OK;
    delay = model_input_delay(&in->model);
    if (!(delay > 0.0)) in->delay_warned = 0.0; /* off: a delay set again is warned about again */
    if (!(delay > 0.0) || delay == in->delay_warned) return FMU_OK;
    in->delay_warned = delay;
    fmu_log(in, FMU_WARNING, LOG_STATUS_WARNING,
            "%s: %s = %g s asks for an input delay, which model exchange cannot apply (the master integrates and "
            "owns the inputs): the inputs act at once; delay them in the master, or use co-simulation",
            f->name, MODEL_DELAY_NAME, delay);
    return FMU_WARNING;
#endif
}

FmuStatus fmu_set_time(FmuInstance *in, const FmuCall *f, double time) {
    if (!isfinite(time)) return fmu_fail(in, "%s: expected a finite time but was %g", f->name, time);
    in->model.d.time = time;
    return FMU_OK;
}

FmuStatus fmu_set_states(FmuInstance *in, const FmuCall *f, const double x[], size_t nx) {
    size_t i;
    if (fmu_check_size(in, f, in->version >= 3 ? "nContinuousStates" : "nx", nx, MODEL_NX) != FMU_OK) return FMU_ERROR;
    if (fmu_null(in, f, in->version >= 3 ? "continuousStates" : "x", x)) return FMU_ERROR;
    for (i = 0; i < nx; i++)
        if (!isfinite(x[i]))
            return fmu_fail(in, "%s: x[%lu] ('%s'): expected a finite value but got %g", f->name, (unsigned long)i,
                            model_state_name((int)i), x[i]);
    model_set_states(&in->model, x);
    return FMU_OK;
}

FmuStatus fmu_get_vector(FmuInstance *in, const FmuCall *f, FmuVector which, const char *arg, const char *size_arg,
                         double out[], size_t n) {
    const size_t expected = which == VEC_INDICATORS ? (size_t)MODEL_NZ : (size_t)MODEL_NX;
    const double *values = NULL;
    size_t i;
    if (fmu_check_size(in, f, size_arg, n, expected) != FMU_OK) return FMU_ERROR;
    if (n > 0 && fmu_null(in, f, arg, out)) return FMU_ERROR;
    switch (which) {
    case VEC_DERIVATIVES: values = model_derivatives(&in->model); break;
    case VEC_INDICATORS: values = model_indicators(&in->model); break;
    case VEC_STATES: values = model_states(&in->model); break;
    case VEC_NOMINALS: break;
    }
    for (i = 0; i < n; i++) {
        out[i] = values ? values[i] : model_nominal((int)i);
        if (which == VEC_DERIVATIVES && !isfinite(out[i]))
            return fmu_fail(in, "%s: der(%s) is not finite (%g)", f->name, model_state_name((int)i), out[i]);
    }
    return FMU_OK;
}
