/* model.h: the small internal interface between the FMI wrappers (fmu.h) and the model adapter.
 *
 * Nothing here knows FMI. The sizes and the variable table come from the generated
 * model_vars.h and model_table.h (fmu_build/describe.py, from model/variables.py); the
 * physics comes from the generated casadi_model.c (fmu_build/codegen.py). No global
 * mutable state: everything lives in a Model, one per FMU instance.
 */
#ifndef MODEL_H
#define MODEL_H

#include <stddef.h>

/* What a variable maps to; the codes are written by fmu_build/describe.py (KIND_CODES). */
typedef enum {
    KIND_PARAM = 0,      /* element `index` of the parameter vector p            */
    KIND_START = 1,      /* element `index` of the initial-state vector s        */
    KIND_SOLVER = 2,     /* co-simulation solver setting `index`                  */
    KIND_INPUT = 3,      /* element `index` of the input vector u                 */
    KIND_OUTPUT = 4,     /* element `index` of y = outputs(x, u, p)               */
    KIND_STATE = 5,      /* continuous state `index` that is not an output        */
    KIND_DERIVATIVE = 6, /* derivative of continuous state `index`                */
    KIND_MEDIUM = 7,     /* the medium (discrete state)                           */
    KIND_N_SWITCH = 8,   /* number of medium changes                              */
    KIND_T_SWITCH = 9,   /* time of the latest medium change                      */
    KIND_N_RHS = 10,     /* number of right-hand side evaluations                 */
    KIND_VARIANT = 11,   /* the right-hand side variant in use                    */
    KIND_TIME = 12,      /* the independent variable (FMI 3.0)                    */
    KIND_INDICATOR = 13  /* event indicator `index` (FMI 3.0)                     */
} VarKind;

typedef enum { TYPE_REAL = 0, TYPE_INTEGER = 1 } VarType;
typedef enum { CAUS_PARAMETER = 0, CAUS_INPUT = 1, CAUS_OUTPUT = 2, CAUS_LOCAL = 3, CAUS_INDEPENDENT = 4 } VarCausality;
typedef enum { VARI_FIXED = 0, VARI_TUNABLE = 1, VARI_DISCRETE = 2, VARI_CONTINUOUS = 3 } VarVariability;
typedef enum { DOM_ANY = 0, DOM_POSITIVE = 1, DOM_NONNEGATIVE = 2, DOM_NEGATIVE = 3, DOM_NONPOSITIVE = 4 } VarDomain;

/* One row of the variable table. An array (FMI 3.0) is one row of `count` elements: elements
 * index .. index + count - 1 of the vector of its kind. */
typedef struct {
    unsigned int vr;
    unsigned char type, kind, causality, variability, domain, has_min, has_max;
    int index; /* element in the vector of its kind (derivative: the state)    */
    int count; /* number of elements: 1 for a scalar                           */
    int state; /* continuous state index, -1 if the variable is not a state   */
    double min, max;
    const char *name;
} VarInfo;

#include "model_vars.h" /* generated: sizes, GUID, solver setting indices */

/* A model whose inputs co-simulation delays says how many in its model_vars.h (and which, in
 * model_table.h); one that does not delays none, and needs not provide the model_*delay*
 * functions below. */
#ifndef MODEL_ND
#define MODEL_ND 0
#define MODEL_ND_ALLOC 1
#define MODEL_DELAY_NAME ""
#endif

/* A model without model exchange (a sampled controller: co-simulation only) says so in its
 * model_vars.h; the plant's has both interfaces. */
#ifndef MODEL_HAS_MODEL_EXCHANGE
#define MODEL_HAS_MODEL_EXCHANGE 1
#endif

/* Everything that determines the future of an instance: plain values, no pointers, so an
 * FMU state is a copy of it and its serialisation is field by field. */
typedef struct {
    double time;
    double x[MODEL_NX_ALLOC];    /* continuous states                               */
    double u[MODEL_NU_ALLOC];    /* inputs                                          */
    double p[MODEL_NP_ALLOC];    /* model parameters                                */
    double s[MODEL_NS_ALLOC];    /* initial-state parameters                        */
    double set[MODEL_NSET_ALLOC];/* solver settings                                 */
    double t_switch;             /* time of the latest medium change                */
    double n_rhs;                /* right-hand side evaluations (a count)           */
    double h_next;               /* co-simulation: proposed next internal step (s)  */
    int medium;                  /* the discrete state, 0 .. MODEL_NMEDIA - 1       */
    int n_switch;                /* medium changes since initialisation             */
    int from_start;              /* 1 until initialisation ends: x follows s and p  */
} ModelData;

/* A model instance: its data, caches of derived values, and CasADi work arrays. */
typedef struct {
    ModelData d;
    double xdot[MODEL_NX_ALLOC];
    double y[MODEL_NY_ALLOC];
    double ind[MODEL_NZ_ALLOC];
    double pre[MODEL_NW_ALLOC];      /* the rhs' parts without the state, at the current u, p, medium */
    int variant;                     /* the rhs variant the parameters select (derived from d.p) */
    double delay;                    /* the input delay the parameters give, s (derived from d.p) */
    int ok_x, ok_xdot, ok_y, ok_ind, ok_pre, ok_variant, ok_delay; /* cache flags: set while the value is current */
    const double *arg[MODEL_SZ_ARG];
    double *res[MODEL_SZ_RES];
    long long int iw[MODEL_SZ_IW_ALLOC];
    double w[MODEL_SZ_W_ALLOC];
} Model;

/* The variable table. */
const VarInfo *model_find(VarType type, unsigned int vr);
/* The same, trying first the row after `hint` (a previous result, or NULL). */
const VarInfo *model_find_near(VarType type, unsigned int vr, const VarInfo *hint);
const VarInfo *model_variable(int i); /* i in [0, MODEL_NVARS) */
double model_nominal(int state);

/* Start values of every variable; time 0, medium from the initial depth. */
void model_defaults(Model *m);
/* Forget every cached value (after a state is restored). */
void model_invalidate(Model *m);

/* Values by table row and element k (0 for a scalar); getters evaluate lazily, setters mark
 * what depends on them. */
double model_get_real(Model *m, const VarInfo *v, int k);
int model_get_integer(Model *m, const VarInfo *v);
void model_set_real(Model *m, const VarInfo *v, int k, double value);
/* An Integer input (a sampled model's medium); the caller has checked its bounds. */
void model_set_integer(Model *m, const VarInfo *v, int value);
/* 1 if the parameters cannot be used together (a reason naming the parameter written into
 * why), else 0; checked at the end of initialisation. */
int model_check_parameters(Model *m, char *why, size_t size);

/* End of initialisation: the states stop following the start values. */
void model_finish_initialization(Model *m);

/* Continuous states: set all (invalidates caches). */
void model_set_states(Model *m, const double *x);
/* The states were changed in place (m->d.x, by the integrator): forget what depends on them. */
void model_states_changed(Model *m);
/* Name of the variable holding continuous state i. */
const char *model_state_name(int i);
/* The states, computed from the start values while from_start. */
const double *model_states(Model *m);
/* Derivatives and event indicators at the current states (cached). */
const double *model_derivatives(Model *m);
const double *model_indicators(Model *m);

/* The right-hand side variant in use: the generated selector's choice for the current
 * parameters, evaluated once after each parameter change. It and the medium pick the
 * generated functions that model_rhs and model_jvp call. */
int model_variant(Model *m);
/* Number of states the current variant integrates: states 0 .. n - 1; the others have a
 * derivative that is structurally zero in this variant (they are frozen). */
int model_active_states(Model *m);

/* The input delay (s) the generated input_delay function gives for the current parameters
 * (evaluated once after each parameter change): by how much co-simulation delays the
 * MODEL_ND inputs MODEL_DELAYED_INPUTS of model_table.h. */
double model_input_delay(Model *m);
/* The delayed inputs' values (MODEL_ND of them, in that order): read into out; write from
 * values (what depends on the inputs is recomputed). */
void model_get_delayed_inputs(const Model *m, double *out);
void model_set_delayed_inputs(Model *m, const double *values);

/* Evaluations at a given state with the current inputs, parameters and medium (no cache).
 * model_rhs returns 0 if every derivative is finite, else 1 + the index of the first
 * non-finite one. */
int model_rhs(Model *m, const double *x, double *xdot);
void model_eval_indicators(Model *m, const double *x, double *ind);
/* The medium the switching logic selects at state x, coming from the current medium. */
int model_next_medium(Model *m, const double *x);
/* Apply the switching logic at the current state; returns 1 if the medium changed. */
int model_update_medium(Model *m);
/* Change the medium to `to` at the current time (counts the change, records its time). */
void model_switch_medium(Model *m, int to);

/* Exact directional derivatives at the current point: dxdot = d rhs . (dx, du),
 * dy = d outputs . (dx, du). */
void model_jvp(Model *m, const double *dx, const double *du, double *dxdot, double *dy);

#endif
