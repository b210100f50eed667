/* sampled_adapter.c: the model adapter of a sampled model (a discrete-time controller such as
 * the pilot), in place of adapter.c, behind the same interface (model.h).
 *
 * A sampled model is y = output(t, u, x, p, w) and x_next = update(t, u, x, p, w): x is its
 * memory (ModelData.x; the table's "state" rows, discrete locals), u its inputs, p its
 * parameters and w = prep(p) what depends on the parameters only. One generated function,
 * gen_step, computes both y and x_next (cached together until the time, an input, the memory
 * or a parameter changes); the co-simulation step (sampled_step.c) commits x_next. There are
 * no continuous states, derivatives or event indicators: model exchange is not offered
 * (MODEL_HAS_MODEL_EXCHANGE 0), and the functions of that interface see an empty model.
 * No global mutable state: everything lives in the Model.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "model.h"
#include "casadi_model.h"
#include "model_table.h"
#include "sampled.h"

typedef int (*CasadiFunction)(const double **arg, double **res, long long int *iw, double *w, int mem);

/* The rates of a memory that only changes at samples. */
static const double ZERO_RATES[MODEL_NX_ALLOC] = {0.0};

static void eval(Model *m, CasadiFunction f, int n_in, const double *const *in, int n_out, double *const *out) {
    int i;
    for (i = 0; i < n_in; i++) m->arg[i] = in[i];
    for (i = 0; i < n_out; i++) m->res[i] = out[i];
    (void)f(m->arg, m->res, m->iw, m->w, 0);
}

const VarInfo *model_find(VarType type, unsigned int vr) {
    int lo = 0, hi = MODEL_NVARS - 1;
    while (lo <= hi) {
        int mid = lo + (hi - lo) / 2;
        const VarInfo *v = &MODEL_VARS[mid];
        if (v->type == (unsigned char)type && v->vr == vr) return v;
        if (v->type < (unsigned char)type || (v->type == (unsigned char)type && v->vr < vr)) {
            lo = mid + 1;
        } else {
            hi = mid - 1;
        }
    }
    return NULL;
}

const VarInfo *model_find_near(VarType type, unsigned int vr, const VarInfo *hint) {
    if (hint && hint + 1 < MODEL_VARS + MODEL_NVARS && hint[1].vr == vr && hint[1].type == (unsigned char)type)
        return hint + 1;
    return model_find(type, vr);
}

const VarInfo *model_variable(int i) {
    return (i >= 0 && i < MODEL_NVARS) ? &MODEL_VARS[i] : NULL;
}

double model_nominal(int state) {
    (void)state;
    return 1.0;
}

void model_invalidate(Model *m) {
    m->ok_x = m->ok_xdot = m->ok_y = m->ok_ind = m->ok_pre = m->ok_variant = 0;
}

void model_defaults(Model *m) {
    memset(&m->d, 0, sizeof m->d);
    memcpy(m->d.p, MODEL_P_DEFAULT, sizeof MODEL_P_DEFAULT);
    memcpy(m->d.u, MODEL_U_DEFAULT, sizeof MODEL_U_DEFAULT);
    memcpy(m->d.x, MODEL_X_START, sizeof MODEL_X_START);
    m->d.from_start = 1;
    model_invalidate(m);
    m->ok_x = 1;
}

/* w = prep(p), once per parameter change. */
static const double *prepared(Model *m) {
    if (!m->ok_pre) {
        const double *in[1];
        double *out[1];
        in[0] = m->d.p;
        out[0] = m->pre;
        eval(m, gen_prep, 1, in, 1, out);
        m->ok_pre = 1;
    }
    return m->pre;
}

/* y and x_next at the current time, inputs, memory and parameters (xdot holds x_next). */
static void evaluate(Model *m) {
    if (!m->ok_y || !m->ok_xdot) {
        const double *in[5];
        double *out[2];
        in[0] = &m->d.time;
        in[1] = m->d.u;
        in[2] = m->d.x;
        in[3] = m->d.p;
        in[4] = prepared(m);
        out[0] = m->y;
        out[1] = m->xdot;
        eval(m, gen_step, 5, in, 2, out);
        m->d.n_rhs += 1.0;
        m->ok_y = m->ok_xdot = 1;
    }
}

int sampled_commit(Model *m, double t_end, char *message, size_t size) {
    int i;
    evaluate(m);
    for (i = 0; i < MODEL_NX; i++) {
        if (!isfinite(m->xdot[i])) {
            snprintf(message, size, "the memory '%s' would not be finite (%g) after the sample at t = %.17g",
                     model_state_name(i), m->xdot[i], m->d.time);
            return 1;
        }
    }
    memcpy(m->d.x, m->xdot, sizeof(double) * MODEL_NX);
    m->d.time = t_end;
    m->ok_y = m->ok_xdot = 0;
    return 0;
}

int model_check_parameters(Model *m, char *why, size_t size) {
    double bad = 0.0;
    const double *in[1];
    double *out[1];
    int k;
    in[0] = m->d.p;
    out[0] = &bad;
    eval(m, gen_check, 1, in, 1, out);
    k = (int)bad;
    if (k <= 0 || k > MODEL_NP) return 0;
    for (int i = 0; i < MODEL_NVARS; i++) {
        const VarInfo *v = &MODEL_VARS[i];
        if (v->kind == KIND_PARAM && v->index == k - 1) {
            snprintf(why, size, "parameter '%s' = %.17g is not valid: %s", v->name, m->d.p[k - 1], MODEL_CHECK_REASON);
            return 1;
        }
    }
    snprintf(why, size, "parameter %d is not valid: %s", k, MODEL_CHECK_REASON);
    return 1;
}

void model_finish_initialization(Model *m) {
    m->d.from_start = 0;
}

void model_set_states(Model *m, const double *x) {
    memcpy(m->d.x, x, sizeof(double) * MODEL_NX);
    m->ok_y = m->ok_xdot = 0;
}

void model_states_changed(Model *m) {
    m->ok_y = m->ok_xdot = 0;
}

const char *model_state_name(int i) {
    int k;
    for (k = 0; k < MODEL_NVARS; k++)
        if (MODEL_VARS[k].kind == KIND_STATE && MODEL_VARS[k].index == i) return MODEL_VARS[k].name;
    return "?";
}

const double *model_states(Model *m) {
    return m->d.x;
}

const double *model_derivatives(Model *m) {
    (void)m;
    return ZERO_RATES;
}

const double *model_indicators(Model *m) {
    return m->ind; /* MODEL_NZ is 0: never read */
}

int model_variant(Model *m) {
    (void)m;
    return 0;
}

int model_active_states(Model *m) {
    (void)m;
    return 0;
}

int model_rhs(Model *m, const double *x, double *xdot) {
    (void)m;
    (void)x;
    memset(xdot, 0, sizeof(double) * MODEL_NX_ALLOC);
    return 0;
}

void model_eval_indicators(Model *m, const double *x, double *ind) {
    (void)m;
    (void)x;
    (void)ind;
}

int model_next_medium(Model *m, const double *x) {
    (void)x;
    return m->d.medium;
}

int model_update_medium(Model *m) {
    (void)m;
    return 0;
}

void model_switch_medium(Model *m, int to) {
    (void)m;
    (void)to;
}

double model_get_real(Model *m, const VarInfo *v, int k) {
    const int i = v->index + k;
    switch (v->kind) {
    case KIND_PARAM: return m->d.p[i];
    case KIND_INPUT: return m->d.u[i];
    case KIND_OUTPUT: evaluate(m); return m->y[i];
    case KIND_STATE: return m->d.x[i];
    case KIND_N_RHS: return m->d.n_rhs;
    case KIND_TIME: return m->d.time;
    default: return NAN;
    }
}

int model_get_integer(Model *m, const VarInfo *v) {
    return v->kind == KIND_INPUT ? (int)m->d.u[v->index] : 0;
}

void model_set_real(Model *m, const VarInfo *v, int k, double value) {
    const int i = v->index + k;
    switch (v->kind) {
    case KIND_PARAM:
        m->d.p[i] = value;
        m->ok_pre = 0;
        break;
    case KIND_INPUT:
        m->d.u[i] = value;
        break;
    default:
        return;
    }
    m->ok_y = m->ok_xdot = 0;
}

void model_set_integer(Model *m, const VarInfo *v, int value) {
    model_set_real(m, v, 0, (double)value);
}

void model_jvp(Model *m, const double *dx, const double *du, double *dxdot, double *dy) {
    if (dxdot) memset(dxdot, 0, sizeof(double) * MODEL_NX_ALLOC);
    if (dy) {
        const double *in[7];
        double *out[1];
        in[0] = &m->d.time;
        in[1] = m->d.u;
        in[2] = m->d.x;
        in[3] = m->d.p;
        in[4] = prepared(m);
        in[5] = dx;
        in[6] = du;
        out[0] = dy;
        eval(m, gen_jvp, 7, in, 1, out);
    }
}
