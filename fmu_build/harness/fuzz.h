/* fuzz.h: what the randomised call-sequence harnesses (stress.c for FMI 2.0, stress3.c for
 * FMI 3.0) share: the random number generator, random value references, values and step
 * sizes drawn from the generated variable table, and the log counter. Included once by each
 * harness (static functions). */
#ifndef FUZZ_H
#define FUZZ_H

#include <math.h>
#include <string.h>

#include "model.h"
#include "model_table.h"

static unsigned long long rng_state = 88172645463325252ull;

static void seed_rng(unsigned long long seed) {
    rng_state ^= seed * 2685821657736338717ull;
}

static unsigned long long rnd(void) {
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return rng_state;
}

static int pick(int n) {
    return (int)(rnd() % (unsigned long long)n);
}

static double uniform(double a, double b) {
    return a + (b - a) * (double)(rnd() >> 11) / 9007199254740992.0;
}

/* Log messages seen, and messages without a category or a text (a failure). */
typedef struct {
    long messages;
    long failures;
} LogCount;

static LogCount counts;

/* A value reference: mostly one of the table's (of `type`, sometimes of the other type),
 * sometimes a random number or 0. */
static unsigned int random_vr(VarType type) {
    int k = pick(20);
    if (k == 0) return (unsigned int)rnd();
    if (k == 1) return 0;
    for (;;) {
        const VarInfo *v = &MODEL_VARS[pick(MODEL_NVARS)];
        if (v->type == (unsigned char)type || pick(10) == 0) return v->vr;
    }
}

/* A value for v: mostly plausible, sometimes NaN, infinite, zero, negative or tiny. */
static double random_value(const VarInfo *v) {
    switch (pick(14)) {
    case 0: return NAN;
    case 1: return INFINITY;
    case 2: return -INFINITY;
    case 3: return 0.0;
    case 4: return -uniform(0.0, 2.0);
    case 5: return uniform(0.0, 1e-3);
    default: break;
    }
    if (v->kind == KIND_INPUT && v->index < 4) return uniform(0.0, 1500.0);
    if (v->kind == KIND_INPUT) return uniform(-1.5, 1.5);
    if (v->kind == KIND_SOLVER) return v->index == SOLVER_MAX_STEP ? uniform(0.0, 0.02) : uniform(1e-10, 1e-4);
    if (v->kind == KIND_START) return uniform(-0.5, 0.5);
    /* a parameter whose default is 0 (an effect switched off): switch it on, so that the
       sequence also runs the other right-hand side variants */
    if (v->kind == KIND_PARAM && v->index < MODEL_NP && MODEL_P_DEFAULT[v->index] == 0.0) return uniform(0.0, 0.2);
    return uniform(0.5, 1.5) * (v->kind == KIND_PARAM && v->index < MODEL_NP ? MODEL_P_DEFAULT[v->index] : 1.0);
}

static double random_step(void) {
    switch (pick(20)) {
    case 0: return 0.0;
    case 1: return -0.01;
    case 2: return NAN;
    case 3: return INFINITY;
    case 4: return 0.2;
    default: return uniform(1e-4, 0.03);
    }
}

/* The table row of value reference vr of type t, or NULL (the FMU's own lookup is hidden). */
static inline const VarInfo *row_of(VarType t, unsigned int vr) {
    int i;
    for (i = 0; i < MODEL_NVARS; i++)
        if (MODEL_VARS[i].type == (unsigned char)t && MODEL_VARS[i].vr == vr) return &MODEL_VARS[i];
    return NULL;
}

/* The table row named `name`, or NULL. */
static const VarInfo *row_named(const char *name) {
    int i;
    for (i = 0; i < MODEL_NVARS; i++)
        if (strcmp(MODEL_VARS[i].name, name) == 0) return &MODEL_VARS[i];
    return NULL;
}

/* The parameter that delays the delayed inputs (co-simulation), or NULL without a delay. */
static const VarInfo *delay_row(void) {
    return MODEL_ND > 0 ? row_named(MODEL_DELAY_NAME) : NULL;
}

/* The row of the first delayed input, or NULL (a model without delayed inputs need not
 * declare MODEL_DELAYED_INPUTS). */
static const VarInfo *delayed_input_row(void) {
#if MODEL_ND > 0
    int i;
    for (i = 0; i < MODEL_NVARS; i++)
        if (MODEL_VARS[i].kind == KIND_INPUT && MODEL_VARS[i].index == MODEL_DELAYED_INPUTS[0]) return &MODEL_VARS[i];
#endif
    return NULL;
}

/* A random parameter that is off (0) by default, or NULL. */
static const VarInfo *random_off_parameter(void) {
    const VarInfo *off[MODEL_NVARS];
    int i, n = 0;
    for (i = 0; i < MODEL_NVARS; i++)
        if (MODEL_VARS[i].kind == KIND_PARAM && MODEL_P_DEFAULT[MODEL_VARS[i].index] == 0.0) off[n++] = &MODEL_VARS[i];
    return n > 0 ? off[pick(n)] : NULL;
}

#endif
