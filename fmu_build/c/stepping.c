/* stepping.c: one co-simulation communication step through the integrator (cosim.c), with
 * the argument checks, the stop time, and what a failed step leaves behind.
 *
 * Delayed inputs (MODEL_ND > 0): the inputs set for this step join the history (delay.h); the
 * step is cut at each time a delayed command reaches the plant (its time + the delay), and each
 * piece is integrated by the integrator with the command in force there, so the internal steps
 * end at the switches. The inputs as set are back in place after the step (getters read them).
 * The delay is the one the parameters give at the step's start (parameters change between
 * steps only). */
#include <math.h>

#include "fmu.h"

static void on_event(void *ctx, double t, int from, int to) {
    fmu_log_switch((FmuInstance *)ctx, t, from, to);
}

/* Integrate from the FMU's time to t_end, the delayed inputs from the history. An error that
 * is not the integrator's (no memory, a history too long, a bad delay) is FMU_ERROR, logged,
 * with *rc untouched. */
static FmuStatus advance(FmuInstance *in, const FmuCall *f, double t_end, int stop_at_event, CosimStatus *rc,
                         char *message, size_t size) {
    Model *m = &in->model;
#if MODEL_ND == 0
    (void)f;
    *rc = cosim_step(m, &in->cosim, t_end, stop_at_event, on_event, in, message, size);
    return FMU_OK;
#else
    DelayLine *line = &in->delay;
    double set[MODEL_ND_ALLOC], delay;
    DelayStatus ds;
    size_t j = 0;
    int switches;
    delay = model_input_delay(m);
    if (!(delay >= 0.0 && isfinite(delay)))
        return fmu_fail(in, "%s: expected an input delay >= 0 but %s gives %g s", f->name, MODEL_DELAY_NAME, delay);
    model_get_delayed_inputs(m, set);
    if (delay == 0.0 && delay_only(line, m->d.time, set)) { /* no delay, the usual case: as set */
        *rc = cosim_step(m, &in->cosim, t_end, stop_at_event, on_event, in, message, size);
        return FMU_OK;
    }
    delay_forget(line, m->d.time, delay);
    ds = delay_record(line, m->d.time, set, in->alloc, in->release);
    if (ds == DELAY_NO_MEMORY)
        return fmu_fail(in, "%s: out of memory for the history of the delayed inputs (%lu commands)", f->name,
                        (unsigned long)line->n + 1);
    if (ds == DELAY_FULL)
        return fmu_fail(in, "%s: the input delay %s = %g s spans more than %d commands at communication steps of %g s: "
                            "expected a shorter delay or longer steps", f->name, MODEL_DELAY_NAME, delay,
                        DELAY_MAX_ENTRIES, t_end - m->d.time);
    *rc = COSIM_OK;
    while (*rc == COSIM_OK && m->d.time < t_end) {
        const double a = m->d.time;
        double b = t_end;
        /* the command in force at a - delay, and when the next one arrives (an arrival within
           the slack of the step's end belongs to the next step) */
        while (j + 1 < line->n && delay_entry(line, j + 1)[0] + delay <= a + delay_slack(a)) j++;
        if (j + 1 < line->n) {
            const double arrival = delay_entry(line, j + 1)[0] + delay;
            if (arrival < t_end - delay_slack(t_end)) b = arrival;
        }
        model_set_delayed_inputs(m, delay_entry(line, j) + 1);
        switches = m->d.n_switch;
        *rc = cosim_step(m, &in->cosim, b, stop_at_event, on_event, in, message, size);
        /* a medium change located at the end of a piece is one before the step's end */
        if (*rc == COSIM_OK && stop_at_event && b < t_end && m->d.n_switch != switches && m->d.t_switch == b)
            *rc = COSIM_EVENT;
    }
    model_set_delayed_inputs(m, set);
    if (*rc == COSIM_OK) delay_forget(line, t_end, delay);
    return FMU_OK;
#endif
}

FmuStatus fmu_do_step(FmuInstance *in, const FmuCall *f, double t, double h, int stop_at_event, int rollback,
                      FmuStepResult *result) {
    char message[256];
    const double now = in->model.d.time;
    const int n_switch = in->model.d.n_switch;
    double t_end;
    CosimStatus rc = COSIM_OK;
    ModelData before;
    result->events = 0;
    result->early = 0;
    result->reached = now;
    if (!isfinite(t)) return fmu_fail(in, "%s: expected a finite currentCommunicationPoint but was %g", f->name, t);
    if (!isfinite(h) || !(h > 0.0))
        return fmu_fail(in, "%s: expected a finite communicationStepSize > 0 but was %g", f->name, h);
    if (fabs(t - now) > 1e-9 * fmax(1.0, fabs(now)))
        return fmu_fail(in, "%s: expected currentCommunicationPoint = %.17g (the FMU's time) but was %.17g", f->name,
                        now, t);
    t_end = t + h;
    if (!(t_end > t))
        return fmu_fail(in, "%s: communicationStepSize %g is too small to advance from t = %.17g", f->name, h, t);
    if (in->stop_defined && t_end > in->stop_time + 1e-9 * fmax(1.0, fabs(in->stop_time)))
        return fmu_fail(in, "%s: the step ends at %.17g, past stopTime = %.17g", f->name, t_end, in->stop_time);
    if (rollback) before = in->model.d;
    in->model.d.time = t; /* adopt the master's clock */
    if (advance(in, f, t_end, stop_at_event, &rc, message, sizeof message) != FMU_OK) return FMU_ERROR;
    result->events = in->model.d.n_switch - n_switch;
    result->reached = in->model.d.time;
    if (rc == COSIM_DISCARD) {
        if (rollback) {
            fmu_log(in, FMU_DISCARD, LOG_STATUS_DISCARD, "%s: %s; the FMU is back at t = %.17g, where the step began",
                    f->name, message, now);
            in->model.d = before;
            model_invalidate(&in->model);
            result->events = 0;
            result->reached = now;
        } else {
            fmu_log(in, FMU_DISCARD, LOG_STATUS_DISCARD, "%s: %s; the FMU stopped at t = %.17g", f->name, message,
                    in->model.d.time);
            in->state = S_STEP_FAILED;
        }
        return FMU_DISCARD;
    }
    if (rc == COSIM_ERROR) return fmu_fail(in, "%s: %s", f->name, message);
    result->early = rc == COSIM_EVENT;
    return FMU_OK;
}
