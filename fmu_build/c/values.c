/* values.c: get and set variables by value reference. A value reference names one table row;
 * an array row (FMI 3.0) takes `count` consecutive values. A set is all or nothing: every
 * value is checked before any is stored. */
#include <math.h>
#include <stdio.h>

#include "fmu.h"

static const char *type_label(VarType t) {
    return t == TYPE_REAL ? "Real" : "Integer";
}

/* FMI 3.0 names its types by size */
static const char *type_name(const FmuInstance *in, VarType t) {
    if (in->version >= 3) return t == TYPE_REAL ? "Float64" : "Int32";
    return type_label(t);
}

/* `hint`: the row found for the previous value reference of the list, or NULL. */
static const VarInfo *lookup_near(FmuInstance *in, const FmuCall *f, VarType t, unsigned int vr, const VarInfo *hint) {
    const VarInfo *v = model_find_near(t, vr, hint);
    const VarInfo *other;
    if (v) return v;
    other = model_find(t == TYPE_REAL ? TYPE_INTEGER : TYPE_REAL, vr);
    if (other)
        fmu_fail(in, "%s: value reference %u is the %s variable '%s', not a %s", f->name, vr,
                 type_name(in, (VarType)other->type), other->name, type_name(in, t));
    else
        fmu_fail(in, "%s: unknown value reference %u (no %s variable has it)", f->name, vr, type_name(in, t));
    return NULL;
}

const VarInfo *fmu_lookup(FmuInstance *in, const FmuCall *f, VarType t, unsigned int vr) {
    return lookup_near(in, f, t, vr, NULL);
}

/* The row of the first value reference of a list, remembered per function in `slot`. */
static const VarInfo *lookup_first(FmuInstance *in, const FmuCall *f, VarType t, unsigned int vr, int slot) {
    const VarInfo *v = in->first[slot];
    if (v && v->vr == vr && v->type == (unsigned char)t) return v;
    v = lookup_near(in, f, t, vr, NULL);
    in->first[slot] = v;
    return v;
}

/* The number of values the list refers to, checked against nvalues (FMI 3.0 arrays), or
 * (size_t)-1 after an error. */
static size_t count_values(FmuInstance *in, const FmuCall *f, VarType t, const unsigned int vr[], size_t nvr,
                           size_t nvalues, int slot) {
    const VarInfo *v = NULL;
    size_t i, total = 0;
    for (i = 0; i < nvr; i++) {
        v = i == 0 ? lookup_first(in, f, t, vr[0], slot) : lookup_near(in, f, t, vr[i], v);
        if (!v) return (size_t)-1;
        total += (size_t)v->count;
    }
    if (total != nvalues) {
        fmu_fail(in, "%s: expected nValues = %lu (the elements of the %lu value references) but was %lu", f->name,
                 (unsigned long)total, (unsigned long)nvr, (unsigned long)nvalues);
        return (size_t)-1;
    }
    return total;
}

/* Only parameters, inputs and the independent variable have a value before initialisation. */
static int before_values(const FmuInstance *in, const VarInfo *v) {
    return in->state == S_INSTANTIATED && v->causality != CAUS_PARAMETER && v->causality != CAUS_INPUT;
}

FmuStatus fmu_get_real(FmuInstance *in, const FmuCall *f, const unsigned int vr[], size_t nvr, double value[],
                       size_t nvalues) {
    const VarInfo *v = NULL;
    size_t i, j = 0;
    int k;
    if (nvr > 0 && (fmu_null(in, f, "vr", vr) || fmu_null(in, f, "value", value))) return FMU_ERROR;
    if (in->version >= 3 && count_values(in, f, TYPE_REAL, vr, nvr, nvalues, 0) == (size_t)-1) return FMU_ERROR;
    for (i = 0; i < nvr; i++) {
        v = i == 0 ? lookup_first(in, f, TYPE_REAL, vr[0], 0) : lookup_near(in, f, TYPE_REAL, vr[i], v);
        if (!v) return FMU_ERROR;
        if (before_values(in, v))
            return fmu_fail(in, "%s: '%s' (vr %u) is computed by the FMU: get it from fmi3EnterInitializationMode on",
                            f->name, v->name, vr[i]);
        for (k = 0; k < v->count; k++, j++) {
            value[j] = model_get_real(&in->model, v, k);
            if (!isfinite(value[j]))
                return fmu_fail(in, "%s: '%s' (vr %u) is not finite (%g)", f->name, v->name, vr[i], value[j]);
        }
    }
    return FMU_OK;
}

FmuStatus fmu_get_integer(FmuInstance *in, const FmuCall *f, const unsigned int vr[], size_t nvr, int value[],
                          size_t nvalues) {
    size_t i;
    if (nvr > 0 && (fmu_null(in, f, "vr", vr) || fmu_null(in, f, "value", value))) return FMU_ERROR;
    if (in->version >= 3 && count_values(in, f, TYPE_INTEGER, vr, nvr, nvalues, 2) == (size_t)-1) return FMU_ERROR;
    for (i = 0; i < nvr; i++) {
        const VarInfo *v = i == 0 ? lookup_first(in, f, TYPE_INTEGER, vr[0], 2) : fmu_lookup(in, f, TYPE_INTEGER, vr[i]);
        if (!v) return FMU_ERROR;
        if (before_values(in, v))
            return fmu_fail(in, "%s: '%s' (vr %u) is computed by the FMU: get it from fmi3EnterInitializationMode on",
                            f->name, v->name, vr[i]);
        value[i] = model_get_integer(&in->model, v); /* the Integer variables are scalars */
    }
    return FMU_OK;
}

FmuStatus fmu_no_variables(FmuInstance *in, const FmuCall *f, const char *type, const unsigned int vr[], size_t nvr,
                           const void *value) {
    if (nvr == 0) return FMU_OK;
    if (fmu_null(in, f, "vr", vr) || fmu_null(in, f, "value", value)) return FMU_ERROR;
    return fmu_fail(in, "%s: unknown value reference %u (the FMU has no %s variables)", f->name, vr[0], type);
}

/* Why v cannot be set in the current state, or NULL. */
static const char *not_settable(const FmuInstance *in, const VarInfo *v) {
    const int before_init = S_INSTANTIATED | S_INITIALIZATION;
    switch (v->causality) {
    case CAUS_INPUT:
        if (in->state == S_CONTINUOUS && v->variability != VARI_CONTINUOUS)
            return "only continuous inputs can be set in continuous-time mode";
        return NULL; /* the function's mask already excludes the states where inputs are fixed */
    case CAUS_PARAMETER:
        if (v->variability == VARI_FIXED && !(in->state & before_init))
            return in->version >= 3 ? "it is a fixed parameter: set it before fmi3ExitInitializationMode"
                                    : "it is a fixed parameter: set it before fmi2ExitInitializationMode";
        if (v->variability == VARI_TUNABLE && !(in->state & (before_init | S_EVENT | S_STEP_COMPLETE)))
            return "it is a tunable parameter: set it in event mode or between communication steps";
        return NULL;
    case CAUS_INDEPENDENT:
        return in->version >= 3 ? "it is the independent variable: fmi3SetTime (model exchange) and fmi3DoStep "
                                  "(co-simulation) advance it"
                                : "it is the independent variable";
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

FmuStatus fmu_set_real(FmuInstance *in, const FmuCall *f, const unsigned int vr[], size_t nvr, const double value[],
                       size_t nvalues) {
    const VarInfo *v = NULL;
    char buf[160];
    size_t i, j = 0;
    int k;
    if (nvr > 0 && (fmu_null(in, f, "vr", vr) || fmu_null(in, f, "value", value))) return FMU_ERROR;
    if (in->version >= 3 && count_values(in, f, TYPE_REAL, vr, nvr, nvalues, 1) == (size_t)-1) return FMU_ERROR;
    for (i = 0; i < nvr; i++) {
        const char *why;
        v = i == 0 ? lookup_first(in, f, TYPE_REAL, vr[0], 1) : lookup_near(in, f, TYPE_REAL, vr[i], v);
        if (!v) return FMU_ERROR;
        if ((why = not_settable(in, v)) != NULL)
            return fmu_fail(in, "%s: cannot set '%s' (vr %u) in state %s: %s", f->name, v->name, vr[i],
                            fmu_state_name(in, in->state), why);
        for (k = 0; k < v->count; k++, j++) {
            if ((why = bad_value(v, value[j], buf, sizeof buf)) == NULL) continue;
            if (v->count > 1)
                return fmu_fail(in, "%s: '%s[%d]' (vr %u, value %lu): %s", f->name, v->name, k + 1, vr[i],
                                (unsigned long)j, why);
            return fmu_fail(in, "%s: '%s' (vr %u): %s", f->name, v->name, vr[i], why);
        }
    }
    for (i = 0, j = 0, v = NULL; i < nvr; i++) {
        v = i == 0 ? in->first[1] : model_find_near(TYPE_REAL, vr[i], v);
        for (k = 0; k < v->count; k++, j++) model_set_real(&in->model, v, k, value[j]);
    }
    /* model exchange after initialisation (before: fmu_exit_initialization warns) */
    if (in->state == S_EVENT) return fmu_warn_input_delay(in, f);
    return FMU_OK;
}

FmuStatus fmu_set_integer(FmuInstance *in, const FmuCall *f, const unsigned int vr[], size_t nvr, const int value[]) {
    const VarInfo *v;
    const char *why;
    size_t i;
    if (nvr == 0) return FMU_OK;
    if (fmu_null(in, f, "vr", vr) || fmu_null(in, f, "value", value)) return FMU_ERROR;
    for (i = 0; i < nvr; i++) { /* all or nothing: every value checked before any is stored */
        if (!(v = fmu_lookup(in, f, TYPE_INTEGER, vr[i]))) return FMU_ERROR;
        why = not_settable(in, v);
        if (why || v->causality != CAUS_INPUT) /* the Integer variables but inputs are computed by the FMU */
            return fmu_fail(in, "%s: cannot set '%s' (vr %u): %s", f->name, v->name, vr[i],
                            why ? why : "the FMU has no settable Integer variables");
        if ((v->has_min && value[i] < (int)v->min) || (v->has_max && value[i] > (int)v->max))
            return fmu_fail(in, "%s: '%s' (vr %u): expected a value in [%d, %d] but got %d", f->name, v->name,
                            vr[i], (int)v->min, (int)v->max, value[i]);
    }
    for (i = 0; i < nvr; i++) model_set_integer(&in->model, model_find(TYPE_INTEGER, vr[i]), value[i]);
    return FMU_OK;
}
