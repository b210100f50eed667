/* lifecycle.c: instantiation, the experiment, the end of initialisation, reset. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fmu.h"

int fmu_instantiate_problem(const char *fn, const char *name, const char *token, char *why, size_t size) {
    const char *p = name;
    while (p && (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')) p++;
    if (!name || !*p) {
        snprintf(why, size, "%s: expected a non-empty instanceName", fn);
        return 1;
    }
    if (!token || strcmp(token, MODEL_GUID) != 0) {
        snprintf(why, size, "%s: expected GUID %s but was %s", fn, MODEL_GUID, token ? token : "NULL");
        return 1;
    }
    return 0;
}

FmuInstance *fmu_create(size_t size, int version, FmuInterface iface, const char *name, int logging_on,
                        FmuSink sink, void *(*alloc)(size_t, size_t), void (*release)(void *)) {
    FmuInstance *in;
    size_t len = strlen(name) + 1;
    if (size < sizeof(FmuInstance)) return NULL;
    in = (FmuInstance *)alloc(1, size);
    if (!in) return NULL;
    if (!(in->name = (char *)alloc(len, 1))) {
        release(in);
        return NULL;
    }
    memcpy(in->name, name, len);
    in->magic = INSTANCE_MAGIC;
    in->version = version;
    in->iface = iface;
    in->state = S_INSTANTIATED;
    in->error_state = version >= 3 ? S_TERMINATED : S_ERROR;
    in->logging_on = logging_on ? 1 : 0;
    in->categories = ~0u & ~(1u << LOG_CALLS);
    in->stop_defined = 0;
    in->stop_time = 0.0;
    in->event_mode_used = 0;
    in->early_return_allowed = 0;
    in->sink = sink;
    in->alloc = alloc;
    in->release = release;
    in->first[0] = in->first[1] = in->first[2] = NULL;
    model_defaults(&in->model);
    cosim_init(&in->cosim);
    delay_init(&in->delay);
    in->delay_warned = 0.0;
    return in;
}

void fmu_destroy(FmuInstance *in) {
    void (*release)(void *) = in->release;
    in->magic = 0;
    delay_free(&in->delay, release);
    release(in->name);
    release(in);
}

FmuStatus fmu_setup(FmuInstance *in, const FmuCall *f, int tolerance_defined, double tolerance, double start,
                    int stop_defined, double stop) {
    if (!isfinite(start)) return fmu_fail(in, "%s: expected a finite startTime but was %g", f->name, start);
    if (stop_defined && !(isfinite(stop) && stop >= start))
        return fmu_fail(in, "%s: expected a finite stopTime >= startTime = %.17g but was %g", f->name, start, stop);
    if (tolerance_defined && !(isfinite(tolerance) && tolerance > 0.0))
        return fmu_fail(in, "%s: expected a tolerance > 0 but was %g", f->name, tolerance);
    in->model.d.time = start;
    in->stop_defined = stop_defined ? 1 : 0;
    in->stop_time = stop_defined ? stop : 0.0;
    if (tolerance_defined) in->model.d.set[SOLVER_RTOL] = tolerance; /* it sets solver.rtol */
    model_invalidate(&in->model);
    return FMU_OK;
}

FmuStatus fmu_exit_initialization(FmuInstance *in, const FmuCall *f, int next) {
    const double *xdot;
    char why[512];
    int i;
    if (model_check_parameters(&in->model, why, sizeof why)) return fmu_fail(in, "%s: %s", f->name, why);
    model_finish_initialization(&in->model);
    xdot = model_derivatives(&in->model);
    for (i = 0; i < MODEL_NX; i++)
        if (!isfinite(xdot[i]))
            return fmu_fail(in, "%s: der(%s) is not finite at the initial state: check the parameters", f->name,
                            model_state_name(i));
    in->model.d.h_next = 0.0;
    in->state = next;
    fmu_log(in, FMU_OK, LOG_EVENTS, "initialised at t = %.17g in medium %d", in->model.d.time, in->model.d.medium);
    return fmu_warn_input_delay(in, f);
}

void fmu_reset(FmuInstance *in) {
    model_defaults(&in->model);
    delay_clear(&in->delay);
    in->delay_warned = 0.0;
    in->stop_defined = 0;
    in->stop_time = 0.0;
    in->state = S_INSTANTIATED;
}
