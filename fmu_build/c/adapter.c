/* adapter.c: the thin model adapter between the FMI wrappers and CasADi's generated C.
 *
 * It maps table rows (model_table.h) to storage, evaluates lazily (setters mark what depends
 * on them, the first getter evaluates once) and calls the generated functions of
 * casadi_model.c. Sizes come from the generated headers only.
 */
#include <math.h>
#include <string.h>

#include "model.h"
#include "casadi_model.h"
#include "model_table.h"

typedef int (*CasadiFunction)(const double **arg, double **res, long long int *iw, double *w, int mem);

/* per variant and medium: the rhs' parts without the state (once per input, parameter or
   medium change) and the rest (each evaluation); per variant: its directional derivative and
   the number of states it integrates */
static const CasadiFunction PREP[MODEL_NVARIANTS][MODEL_NMEDIA] = MODEL_PREP_FUNCTIONS;
static const CasadiFunction STAGE[MODEL_NVARIANTS][MODEL_NMEDIA] = MODEL_STAGE_FUNCTIONS;
static const CasadiFunction RHS_JVP[MODEL_NVARIANTS] = MODEL_RHS_JVP_FUNCTIONS;
static const int ACTIVE_STATES[MODEL_NVARIANTS] = MODEL_ACTIVE_STATES;

/* Evaluate a generated function with n_in inputs and one output (every generated function
 * has exactly n_in <= MODEL_SZ_ARG inputs and one output). */
static void eval(Model *m, CasadiFunction f, int n_in, const double *const *in, double *out) {
    int i;
    for (i = 0; i < n_in; i++) m->arg[i] = in[i];
    m->res[0] = out;
    (void)f(m->arg, m->res, m->iw, m->w, 0);
}

const VarInfo *model_find_near(VarType type, unsigned int vr, const VarInfo *hint) {
    /* masters pass the same, usually sorted, lists every step: try the row after the last */
    if (hint && hint + 1 < MODEL_VARS + MODEL_NVARS && hint[1].vr == vr && hint[1].type == (unsigned char)type)
        return hint + 1;
    return model_find(type, vr);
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

const VarInfo *model_variable(int i) {
    return (i >= 0 && i < MODEL_NVARS) ? &MODEL_VARS[i] : NULL;
}

double model_nominal(int state) {
    return (state >= 0 && state < MODEL_NX) ? MODEL_X_NOMINAL[state] : 1.0;
}

void model_invalidate(Model *m) {
    m->ok_x = m->ok_xdot = m->ok_y = m->ok_ind = m->ok_pre = m->ok_variant = m->ok_delay = 0;
}

void model_defaults(Model *m) {
    memset(&m->d, 0, sizeof m->d);
    memcpy(m->d.p, MODEL_P_DEFAULT, sizeof MODEL_P_DEFAULT);
    memcpy(m->d.s, MODEL_S_DEFAULT, sizeof MODEL_S_DEFAULT);
    memcpy(m->d.set, MODEL_SET_DEFAULT, sizeof MODEL_SET_DEFAULT);
    memcpy(m->d.u, MODEL_U_DEFAULT, sizeof MODEL_U_DEFAULT);
    m->d.from_start = 1;
    model_invalidate(m);
}

/* The integer code nearest value, in [0, n - 1]. */
static int clamp_code(double value, int n) {
    int k = (int)floor(value + 0.5);
    if (k < 0) k = 0;
    if (k > n - 1) k = n - 1;
    return k;
}

int model_variant(Model *m) {
    if (!m->ok_variant) {
        double k = 0.0;
        const double *in[1];
        in[0] = m->d.p;
        eval(m, gen_select, 1, in, &k);
        m->variant = clamp_code(k, MODEL_NVARIANTS);
        m->ok_variant = 1;
    }
    return m->variant;
}

int model_active_states(Model *m) {
    return ACTIVE_STATES[model_variant(m)];
}

double model_input_delay(Model *m) {
    if (!m->ok_delay) {
        const double *in[1];
        in[0] = m->d.p;
        eval(m, gen_input_delay, 1, in, &m->delay);
        m->ok_delay = 1;
    }
    return m->delay;
}

void model_get_delayed_inputs(const Model *m, double *out) {
    int i;
    for (i = 0; i < MODEL_ND; i++) out[i] = m->d.u[MODEL_DELAYED_INPUTS[i]];
}

void model_set_delayed_inputs(Model *m, const double *values) {
    int i;
    for (i = 0; i < MODEL_ND; i++) m->d.u[MODEL_DELAYED_INPUTS[i]] = values[i];
    if (m->d.from_start) m->ok_x = 0; /* as model_set_real: the initial state may follow the inputs */
    m->ok_xdot = m->ok_y = m->ok_pre = 0;
}

int model_next_medium(Model *m, const double *x) {
    double medium = (double)m->d.medium, next = 0.0;
    const double *in[3];
    in[0] = &medium;
    in[1] = x;
    in[2] = m->d.p;
    eval(m, gen_next_medium, 3, in, &next);
    return clamp_code(next, MODEL_NMEDIA);
}

const double *model_states(Model *m) {
    if (m->d.from_start && !m->ok_x) {
        const double *in[3];
        in[0] = m->d.s;
        in[1] = m->d.p;
        in[2] = m->d.u; /* states may start at the inputs given during initialisation */
        eval(m, gen_initial_state, 3, in, m->d.x);
        /* the initial medium: the switching logic's choice coming from medium 0 (the
           memoryless medium of the initial state) */
        m->d.medium = 0;
        m->d.medium = model_next_medium(m, m->d.x);
        m->d.t_switch = m->d.time;
        m->ok_x = 1;
        m->ok_xdot = m->ok_y = m->ok_ind = m->ok_pre = 0;
    }
    return m->d.x;
}

void model_finish_initialization(Model *m) {
    (void)model_states(m);
    m->d.from_start = 0;
    m->ok_x = 1;
}

void model_set_states(Model *m, const double *x) {
    memcpy(m->d.x, x, sizeof(double) * MODEL_NX);
    m->ok_x = 1;
    m->ok_xdot = m->ok_y = m->ok_ind = 0;
}

void model_states_changed(Model *m) {
    m->ok_x = 1;
    m->ok_xdot = m->ok_y = m->ok_ind = 0;
}

const char *model_state_name(int i) {
    int k;
    for (k = 0; k < MODEL_NVARS; k++) {
        const VarInfo *v = &MODEL_VARS[k];
        if (v->state == i && v->kind != KIND_DERIVATIVE) return v->name;
    }
    return "?";
}

int model_rhs(Model *m, const double *x, double *xdot) {
    const double *in[4];
    const int v = m->ok_variant ? m->variant : model_variant(m);
    int i;
    in[0] = x;
    in[1] = m->d.u;
    in[2] = m->d.p;
    in[3] = m->pre;
    if (!m->ok_pre) {
        eval(m, PREP[v][m->d.medium], 2, in + 1, m->pre);
        m->ok_pre = 1;
    }
    eval(m, STAGE[v][m->d.medium], 4, in, xdot);
    m->d.n_rhs += 1.0;
    for (i = 0; i < ACTIVE_STATES[v]; i++) { /* the others are structurally zero in this variant */
        if (!isfinite(xdot[i])) return 1 + i;
    }
    return 0;
}

void model_eval_indicators(Model *m, const double *x, double *ind) {
    const double *in[2];
    in[0] = x;
    in[1] = m->d.p;
    eval(m, gen_indicators, 2, in, ind);
}

const double *model_derivatives(Model *m) {
    const double *x = model_states(m);
    if (!m->ok_xdot) {
        (void)model_rhs(m, x, m->xdot);
        m->ok_xdot = 1;
    }
    return m->xdot;
}

const double *model_indicators(Model *m) {
    const double *x = model_states(m);
    if (!m->ok_ind) {
        model_eval_indicators(m, x, m->ind);
        m->ok_ind = 1;
    }
    return m->ind;
}

static const double *outputs(Model *m) {
    const double *x = model_states(m);
    if (!m->ok_y) {
        const double *in[3];
        in[0] = x;
        in[1] = m->d.u;
        in[2] = m->d.p;
        eval(m, gen_outputs, 3, in, m->y);
        m->ok_y = 1;
    }
    return m->y;
}

void model_switch_medium(Model *m, int to) {
    m->d.medium = to;
    m->d.n_switch += 1;
    m->d.t_switch = m->d.time;
    m->ok_xdot = m->ok_pre = 0;
}

int model_update_medium(Model *m) {
    int next = model_next_medium(m, model_states(m));
    if (next == m->d.medium) return 0;
    model_switch_medium(m, next);
    return 1;
}

double model_get_real(Model *m, const VarInfo *v, int k) {
    const int i = v->index + k;
    switch (v->kind) {
    case KIND_PARAM: return m->d.p[i];
    case KIND_START: return m->d.s[i];
    case KIND_SOLVER: return m->d.set[i];
    case KIND_INPUT: return m->d.u[i];
    case KIND_OUTPUT: return outputs(m)[i];
    case KIND_STATE: return model_states(m)[i];
    case KIND_DERIVATIVE: return model_derivatives(m)[i];
    case KIND_INDICATOR: return model_indicators(m)[i];
    case KIND_T_SWITCH: (void)model_states(m); return m->d.t_switch;
    case KIND_N_RHS: return m->d.n_rhs;
    case KIND_TIME: return m->d.time;
    default: return NAN;
    }
}

int model_get_integer(Model *m, const VarInfo *v) {
    switch (v->kind) {
    case KIND_INPUT: return (int)m->d.u[v->index];
    case KIND_MEDIUM: (void)model_states(m); return m->d.medium;
    case KIND_N_SWITCH: return m->d.n_switch;
    case KIND_VARIANT: return model_variant(m);
    default: return 0;
    }
}

void model_set_real(Model *m, const VarInfo *v, int k, double value) {
    const int i = v->index + k;
    switch (v->kind) {
    case KIND_PARAM:
        m->d.p[i] = value;
        break;
    case KIND_START:
        m->d.s[i] = value;
        break;
    case KIND_SOLVER:
        m->d.set[i] = value;
        return;
    case KIND_INPUT:
        m->d.u[i] = value;
        if (m->d.from_start) m->ok_x = 0; /* the initial state may follow the inputs */
        m->ok_xdot = m->ok_y = m->ok_pre = 0;
        return;
    default:
        return;
    }
    /* a parameter: everything derived may change (the variant too), and while the states
       follow the start values, the states too */
    if (m->d.from_start) m->ok_x = 0;
    m->ok_xdot = m->ok_y = m->ok_ind = m->ok_pre = 0;
    if (v->kind == KIND_PARAM) m->ok_variant = m->ok_delay = 0;
}

void model_set_integer(Model *m, const VarInfo *v, int value) {
    model_set_real(m, v, 0, (double)value); /* an Integer input is stored in u as a whole number */
}

int model_check_parameters(Model *m, char *why, size_t size) {
    (void)m; /* every parameter is checked on its own when it is set (domain, bounds) */
    if (size > 0) why[0] = '\0';
    return 0;
}

void model_jvp(Model *m, const double *dx, const double *du, double *dxdot, double *dy) {
    double medium = (double)m->d.medium;
    const double *x = model_states(m);
    if (dxdot) {
        const double *in[7];
        in[0] = x;
        in[1] = m->d.u;
        in[2] = m->d.p;
        in[3] = &medium;
        in[4] = dx;
        in[5] = du;
        in[6] = NULL; /* no parameter seed: CasADi reads a NULL argument as zeros */
        eval(m, RHS_JVP[model_variant(m)], 7, in, dxdot);
    }
    if (dy) {
        const double *in[6];
        in[0] = x;
        in[1] = m->d.u;
        in[2] = m->d.p;
        in[3] = dx;
        in[4] = du;
        in[5] = NULL;
        eval(m, gen_outputs_jvp, 6, in, dy);
    }
}
