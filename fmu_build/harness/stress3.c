/* stress3.c: a randomised FMI 3.0 call-sequence harness, run by the tests under valgrind (the
 * FMI 3.0 counterpart of stress.c; fuzz.h holds what they share).
 *
 *   stress3 random N SEED   N random calls (valid and invalid, any order) on a pool of
 *                           instances of both interfaces (co-simulation with and without event
 *                           mode and early return), FMU states and serialised states; arrays
 *                           with right and wrong value counts
 *   stress3 cycles N        N instantiate / initialise / step / serialise / free cycles
 *
 * Checks that every status is a valid fmi3Status, that every fmi3Error and fmi3Discard on a
 * live instance (and every failed instantiation) is logged, and frees everything at the end.
 * Exit code 0: all checks held; 1: a check failed.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "fuzz.h"

#define POOL 3
#define STATES 4
#define NV 64 /* value slots: 4 value references of at most MODEL's largest array */

typedef struct {
    fmi3Instance c;
    int cs, event_mode, early;
    double time;
} Slot;

static long statuses[6];
static long early_returns, events_reported;
static long delayed_steps; /* successful fmi3DoStep calls with an input delay > 0 */

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    LogCount *count = (LogCount *)env;
    (void)status;
    if (!category || !message) count->failures++;
    count->messages++;
}

static int check(const char *what, fmi3Status s, long before, int live) {
    if ((int)s < (int)fmi3OK || (int)s > (int)fmi3Fatal) {
        fprintf(stderr, "%s returned an invalid status %d\n", what, (int)s);
        return 1;
    }
    if (live && (s == fmi3Error || s == fmi3Discard) && counts.messages == before) {
        fprintf(stderr, "%s returned %d without a log message\n", what, (int)s);
        return 1;
    }
    return 0;
}

/* The number of values n value references stand for (an unknown one: 1), sometimes wrong. */
static size_t values_of(const fmi3ValueReference vr[], size_t n, VarType type) {
    size_t i, total = 0;
    for (i = 0; i < n; i++) {
        const VarInfo *v = row_of(type, vr[i]);
        total += v ? (size_t)v->count : 1;
    }
    if (pick(12) == 0) return total + 1;
    if (pick(12) == 0 && total > 0) return total - 1;
    return total;
}

static fmi3Instance instantiate(Slot *slot, int bad) {
    const char *token = MODEL_GUID, *name = "stress3";
    if (bad == 1) token = "{wrong}";
    if (bad == 2) name = NULL;
    if (bad == 3) name = " ";
    if (!slot->cs) return fmi3InstantiateModelExchange(name, token, NULL, fmi3False, (fmi3Boolean)pick(2), &counts, logger);
    return fmi3InstantiateCoSimulation(name, token, NULL, fmi3False, (fmi3Boolean)pick(2), (fmi3Boolean)slot->event_mode,
                                       (fmi3Boolean)slot->early, NULL, 0, &counts, logger, NULL);
}

/* After a step that asked for event mode: handle the event as a master does. */
static fmi3Status handle_event(fmi3Instance c) {
    fmi3Boolean a, b, d, e, f;
    fmi3Float64 t;
    fmi3Status s = fmi3EnterEventMode(c);
    if (s == fmi3OK) s = fmi3UpdateDiscreteStates(c, &a, &b, &d, &e, &f, &t);
    if (s == fmi3OK) s = fmi3EnterStepMode(c);
    return s;
}

static fmi3Status step(Slot *slot, double t, double h) {
    fmi3Boolean event = fmi3False, terminate = fmi3False, early = fmi3False;
    fmi3Float64 last = t;
    fmi3Status s = fmi3DoStep(slot->c, t, h, fmi3True, &event, &terminate, &early, &last);
    if (s == fmi3OK) {
        const VarInfo *d = delay_row();
        fmi3Float64 delay = 0.0;
        slot->time = last;
        early_returns += early;
        events_reported += event;
        if (d && fmi3GetFloat64(slot->c, &d->vr, 1, &delay, 1) == fmi3OK && delay > 0.0) delayed_steps++;
        if (event && pick(4)) s = handle_event(slot->c);
    }
    return s;
}

static int random_call(Slot *pool, fmi3FMUState *states, fmi3Byte **bytes, size_t *sizes) {
    Slot *slot = &pool[pick(POOL)];
    fmi3Instance c = slot->c;
    long before = counts.messages;
    int live = c != NULL, bad = 0, i, op = pick(40);
    fmi3Status s = fmi3OK;
    fmi3ValueReference vr[4];
    double values[NV], more[NV];
    fmi3Int32 ints[NV];
    size_t n = (size_t)pick(4), nv;
    const char *what = "?";
    for (i = 0; i < 4; i++) vr[i] = random_vr(pick(5) ? TYPE_REAL : TYPE_INTEGER);
    switch (op) {
    case 0:
        if (c) return 0;
        bad = pick(8) == 0 ? 1 + pick(3) : 0;
        slot->cs = pick(3) != 0;
        slot->event_mode = pick(2);
        slot->early = pick(2);
        slot->c = instantiate(slot, bad);
        slot->time = 0.0;
        if (!slot->c && counts.messages == before) {
            fprintf(stderr, "fmi3Instantiate failed without a log message\n");
            return 1;
        }
        if (bad && slot->c) {
            fprintf(stderr, "fmi3Instantiate accepted bad arguments (case %d)\n", bad);
            return 1;
        }
        return 0;
    case 1:
        if (pick(4)) return 0; /* free less often than the others */
        fmi3FreeInstance(c);
        slot->c = NULL;
        return 0;
    case 2:
        what = "fmi3EnterInitializationMode";
        s = fmi3EnterInitializationMode(c, (fmi3Boolean)pick(2), pick(6) ? 1e-6 : -1.0, pick(8) ? 0.0 : NAN,
                                        (fmi3Boolean)pick(2), pick(4) ? 50.0 : -1.0);
        if (s == fmi3OK) slot->time = 0.0;
        break;
    case 3: what = "fmi3ExitInitializationMode"; s = fmi3ExitInitializationMode(c); break;
    case 4: what = "fmi3Terminate"; s = fmi3Terminate(c); break;
    case 5:
        what = "fmi3Reset";
        s = fmi3Reset(c);
        slot->time = 0.0;
        break;
    case 6:
        what = "fmi3GetFloat64";
        nv = values_of(vr, n, TYPE_REAL);
        s = fmi3GetFloat64(c, pick(10) ? vr : NULL, n, pick(10) ? values : NULL, nv < NV ? nv : NV);
        break;
    case 7:
        what = "fmi3GetInt32";
        nv = values_of(vr, n, TYPE_INTEGER);
        s = fmi3GetInt32(c, vr, n, pick(10) ? ints : NULL, nv < NV ? nv : NV);
        break;
    case 8: {
        fmi3Boolean b[4];
        fmi3UInt64 u[4];
        what = "fmi3Get/Set of absent types";
        switch (pick(4)) {
        case 0: s = fmi3GetBoolean(c, vr, n, b, n); break;
        case 1: s = fmi3GetUInt64(c, vr, n, u, n); break;
        case 2: s = fmi3SetInt8(c, vr, n, (const fmi3Int8 *)b, n); break;
        default: s = fmi3GetClock(c, vr, n, b); break;
        }
        break;
    }
    case 9:
    case 10:
    case 11: {
        const VarInfo *v = &MODEL_VARS[pick(MODEL_NVARS)];
        fmi3ValueReference one = pick(30) ? v->vr : (fmi3ValueReference)rnd();
        size_t k, count = (size_t)v->count + (pick(15) == 0 ? 1 : 0);
        for (k = 0; k < count && k < NV; k++) values[k] = random_value(v);
        what = "fmi3SetFloat64";
        s = fmi3SetFloat64(c, &one, 1, values, count);
        break;
    }
    case 12: {
        fmi3Int32 value = pick(3);
        what = "fmi3SetInt32";
        s = fmi3SetInt32(c, vr, n > 0 ? 1 : 0, &value, 1);
        break;
    }
    case 13:
    case 14:
    case 15:
    case 16: {
        double ccp = pick(12) ? slot->time : (pick(2) ? slot->time + 1.0 : NAN);
        what = "fmi3DoStep";
        if (!c) {
            s = step(slot, ccp, random_step());
            live = 0;
        } else {
            s = step(slot, ccp, random_step());
        }
        break;
    }
    case 17: {
        size_t nx = pick(6) ? MODEL_NX : (size_t)pick(MODEL_NX + 2);
        what = "fmi3Get(ME vectors)";
        switch (pick(5)) {
        case 0: s = fmi3GetContinuousStateDerivatives(c, pick(10) ? values : NULL, nx); break;
        case 1: s = fmi3GetEventIndicators(c, values, pick(4) ? MODEL_NZ : nx); break;
        case 2: s = fmi3GetContinuousStates(c, values, nx); break;
        case 3: s = fmi3GetNominalsOfContinuousStates(c, values, nx); break;
        default: s = fmi3GetNumberOfContinuousStates(c, pick(10) ? &nx : NULL); break;
        }
        break;
    }
    case 18:
        what = "fmi3SetContinuousStates";
        if (c && fmi3GetContinuousStates(c, values, MODEL_NX) == fmi3OK) {
            before = counts.messages;
            values[pick(MODEL_NX)] += pick(8) ? uniform(-0.01, 0.01) : NAN;
            s = fmi3SetContinuousStates(c, values, pick(10) ? MODEL_NX : MODEL_NX - 1);
        } else {
            before = counts.messages;
            s = fmi3SetContinuousStates(c, NULL, MODEL_NX);
        }
        break;
    case 19: what = "fmi3EnterEventMode"; s = fmi3EnterEventMode(c); break;
    case 20: {
        fmi3Boolean a, b, d, e, f;
        fmi3Float64 t;
        what = "fmi3UpdateDiscreteStates";
        s = fmi3UpdateDiscreteStates(c, &a, &b, &d, pick(10) ? &e : NULL, &f, &t);
        break;
    }
    case 21: what = "fmi3EnterContinuousTimeMode"; s = fmi3EnterContinuousTimeMode(c); break;
    case 22: {
        fmi3Boolean e, t;
        what = "fmi3CompletedIntegratorStep";
        s = fmi3CompletedIntegratorStep(c, fmi3True, &e, pick(10) ? &t : NULL);
        break;
    }
    case 23:
        what = "fmi3SetTime";
        s = fmi3SetTime(c, pick(10) ? uniform(0.0, 1.0) : NAN);
        break;
    case 24: what = "fmi3EnterStepMode"; s = fmi3EnterStepMode(c); break;
    case 25: {
        int k = pick(STATES);
        what = "fmi3GetFMUState";
        s = pick(2) ? fmi3GetFMUState(c, &states[k]) : fmi3FreeFMUState(c, &states[k]);
        break;
    }
    case 26:
        what = "fmi3SetFMUState";
        s = fmi3SetFMUState(c, states[pick(STATES)]);
        if (s == fmi3OK) (void)fmi3GetFloat64(c, &MODEL_VARS[0].vr, 0, values, 0);
        if (s == fmi3OK) slot->time = -1.0; /* unknown: the next step re-reads it */
        break;
    case 27: {
        int k = pick(STATES);
        size_t size = 0;
        what = "fmi3SerializeFMUState";
        if (!states[k]) return 0;
        s = fmi3SerializedFMUStateSize(c, states[k], &size);
        if (s != fmi3OK) break;
        free(bytes[k]);
        bytes[k] = (fmi3Byte *)calloc(size, 1); /* initialised: a failed serialisation leaves zeros */
        sizes[k] = size;
        before = counts.messages;
        s = fmi3SerializeFMUState(c, states[k], bytes[k], pick(10) ? size : size - 1);
        break;
    }
    case 28: {
        int k = pick(STATES), j = pick(STATES);
        size_t size = sizes[k];
        what = "fmi3DeserializeFMUState";
        if (!bytes[k]) return 0;
        if (pick(3) == 0) bytes[k][pick((int)size)] ^= (fmi3Byte)(1 + pick(255)); /* corrupt a byte */
        if (pick(10) == 0) size -= 1;
        s = fmi3DeserializeFMUState(c, bytes[k], size, &states[j]);
        break;
    }
    case 29: {
        double dv[NV];
        size_t nk = (size_t)pick(4), k, ns = values_of(vr + 1, nk, TYPE_REAL), nu = values_of(vr, n, TYPE_REAL);
        for (k = 0; k < NV; k++) dv[k] = pick(20) ? uniform(-1.0, 1.0) : NAN;
        what = "fmi3GetDirectionalDerivative";
        s = fmi3GetDirectionalDerivative(c, vr, n, vr + 1, nk, pick(10) ? dv : NULL, ns < NV ? ns : NV, more,
                                         nu < NV ? nu : NV);
        break;
    }
    case 30: {
        fmi3String cats[2] = {"logEvents", pick(4) ? "logStatusError" : "noSuchCategory"};
        what = "fmi3SetDebugLogging";
        s = fmi3SetDebugLogging(c, (fmi3Boolean)pick(2), (size_t)pick(3), cats);
        break;
    }
    case 31: {
        fmi3Int32 order = 1;
        size_t k;
        what = "fmi3 features not provided";
        switch (pick(6)) {
        case 0: s = fmi3GetOutputDerivatives(c, vr, n, &order, values, n); break;
        case 1: s = fmi3EnterConfigurationMode(c); break;
        case 2: s = fmi3GetAdjointDerivative(c, vr, n, vr, n, values, n, more, n); break;
        case 3: s = fmi3GetNumberOfVariableDependencies(c, vr[0], &k); break;
        case 4: s = fmi3EvaluateDiscreteStates(c); break;
        default: s = fmi3GetShiftDecimal(c, vr, n, values); break;
        }
        break;
    }
    case 32:
    case 33:
    case 34:
    case 35: /* back to a running instance: reset, initialise, run */
        what = "reset and initialise";
        if (!c) return 0;
        s = fmi3Reset(c);
        if (s == fmi3OK) { /* start near the surface, so that steps cross it */
            const VarInfo *z = row_named("z_start");
            values[0] = uniform(-0.3, 0.3);
            if (z) s = fmi3SetFloat64(c, &z->vr, 1, values, 1);
        }
        if (s == fmi3OK && pick(2)) { /* and switch on a parameter that is off (0) by default */
            const VarInfo *off = random_off_parameter();
            values[0] = uniform(0.0, 0.2);
            if (off) s = fmi3SetFloat64(c, &off->vr, 1, values, 1);
        }
        if (s == fmi3OK && pick(3) == 0) { /* and the input delay, often: its history runs */
            const VarInfo *d = delay_row();
            values[0] = uniform(0.0, 0.05);
            if (d) s = fmi3SetFloat64(c, &d->vr, 1, values, 1);
        }
        if (s == fmi3OK) s = fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0);
        if (s == fmi3OK) s = fmi3ExitInitializationMode(c);
        slot->time = 0.0;
        if (s == fmi3OK && (!slot->cs || slot->event_mode)) {
            fmi3Boolean a, b, d, e, f;
            fmi3Float64 t;
            s = fmi3UpdateDiscreteStates(c, &a, &b, &d, &e, &f, &t);
            if (s == fmi3OK && !slot->cs && pick(2)) s = fmi3EnterContinuousTimeMode(c);
            if (s == fmi3OK && slot->cs) s = fmi3EnterStepMode(c);
        }
        for (i = 0; s == fmi3OK && slot->cs && i < 5; i++) s = step(slot, slot->time, uniform(1e-3, 0.05));
        break;
    default: { /* a short model-exchange integration: explicit Euler with the derivatives */
        fmi3Boolean e, t;
        what = "model-exchange Euler step";
        if (!c || slot->cs) return 0;
        if (fmi3GetContinuousStates(c, values, MODEL_NX) != fmi3OK) return 0;
        if (fmi3GetContinuousStateDerivatives(c, more, MODEL_NX) != fmi3OK) return 0;
        for (i = 0; i < MODEL_NX; i++) values[i] += 1e-3 * more[i];
        slot->time += 1e-3;
        before = counts.messages;
        s = fmi3SetTime(c, slot->time);
        if (s == fmi3OK) s = fmi3SetContinuousStates(c, values, MODEL_NX);
        if (s == fmi3OK) s = fmi3CompletedIntegratorStep(c, fmi3True, &e, &t);
        break;
    }
    }
    if (slot->time < 0.0 && slot->c) { /* after a restored state: the FMU's own time */
        const VarInfo *t = row_named("time");
        if (!t || fmi3GetFloat64(slot->c, &t->vr, 1, &slot->time, 1) != fmi3OK) slot->time = 0.0;
        before = counts.messages; /* that read is not the call under test */
    }
    statuses[s >= fmi3OK && s <= fmi3Fatal ? s : 5]++;
    return check(what, s, before, live);
}

static int run_random(long n, unsigned long long seed) {
    Slot pool[POOL];
    fmi3FMUState states[STATES];
    fmi3Byte *bytes[STATES];
    size_t sizes[STATES];
    long i;
    int k, failures = 0;
    seed_rng(seed);
    memset(pool, 0, sizeof pool);
    memset(states, 0, sizeof states);
    memset(bytes, 0, sizeof bytes);
    memset(sizes, 0, sizeof sizes);
    for (i = 0; i < n; i++) failures += random_call(pool, states, bytes, sizes);
    /* free every FMU state through a live instance, then the instances */
    for (k = 0; k < POOL; k++) {
        if (!pool[k].c) {
            pool[k].cs = 1;
            pool[k].c = instantiate(&pool[k], 0);
        }
    }
    for (k = 0; k < STATES; k++) {
        if (states[k] && fmi3FreeFMUState(pool[0].c, &states[k]) != fmi3OK) {
            (void)fmi3Reset(pool[0].c);
            if (fmi3FreeFMUState(pool[0].c, &states[k]) != fmi3OK) {
                fprintf(stderr, "an FMU state could not be freed\n");
                failures++;
            }
        }
        free(bytes[k]);
    }
    for (k = 0; k < POOL; k++) fmi3FreeInstance(pool[k].c);
    if (counts.failures) failures++;
    printf("random: %ld calls (OK %ld, Warning %ld, Discard %ld, Error %ld), %ld log messages, %d failed checks, "
           "%ld early returns, %ld events reported, %ld steps with an input delay\n", n, statuses[0], statuses[1],
           statuses[2], statuses[3], counts.messages, failures, early_returns, events_reported, delayed_steps);
    return failures ? 1 : 0;
}

/* Every third cycle with an input delay (model exchange: warned about); a co-simulation with it
 * steps with new commands each time, so the state carries a history. */
static int run_cycles(long n) {
    const VarInfo *d = delay_row(), *command = delayed_input_row();
    const fmi3Float64 delay = 0.015;
    long i, with_delay = 0;
    int k, j;
    for (i = 0; i < n; i++) {
        Slot slot = {NULL, (int)(i % 2 == 0), (int)(i % 4 == 0), (int)(i % 8 == 0), 0.0};
        fmi3FMUState state = NULL, copy = NULL;
        fmi3Byte *bytes;
        size_t size = 0;
        const int delayed = d && command && i % 3 == 0;
        fmi3Float64 speeds[MODEL_NU_ALLOC];
        if (!(slot.c = instantiate(&slot, 0))) return 1;
        if (delayed && fmi3SetFloat64(slot.c, &d->vr, 1, &delay, 1) != fmi3OK) return 1;
        if (fmi3EnterInitializationMode(slot.c, fmi3False, 0.0, 0.0, fmi3False, 0.0) != fmi3OK) return 1;
        if (fmi3ExitInitializationMode(slot.c) != (delayed && !slot.cs ? fmi3Warning : fmi3OK)) return 1;
        with_delay += delayed;
        if (slot.cs && slot.event_mode && fmi3EnterStepMode(slot.c) != fmi3OK) return 1;
        for (k = 0; slot.cs && k < (delayed ? 4 : 1); k++) {
            for (j = 0; delayed && j < command->count; j++) speeds[j] = 100.0 * k;
            if (delayed && fmi3SetFloat64(slot.c, &command->vr, 1, speeds, (size_t)command->count) != fmi3OK) return 1;
            if (step(&slot, slot.time, 0.01) != fmi3OK) return 1;
        }
        if (fmi3GetFMUState(slot.c, &state) != fmi3OK) return 1;
        if (fmi3SerializedFMUStateSize(slot.c, state, &size) != fmi3OK) return 1;
        bytes = (fmi3Byte *)malloc(size);
        if (fmi3SerializeFMUState(slot.c, state, bytes, size) != fmi3OK) return 1;
        if (fmi3DeserializeFMUState(slot.c, bytes, size, &copy) != fmi3OK) return 1;
        if (fmi3SetFMUState(slot.c, copy) != fmi3OK) return 1;
        free(bytes);
        if (fmi3FreeFMUState(slot.c, &state) != fmi3OK || fmi3FreeFMUState(slot.c, &copy) != fmi3OK) return 1;
        if (i % 3 == 0) (void)fmi3Terminate(slot.c);
        fmi3FreeInstance(slot.c);
    }
    printf("cycles: %ld (%ld with an input delay)\n", n, with_delay);
    return 0;
}

int main(int argc, char **argv) {
    if (argc >= 4 && strcmp(argv[1], "random") == 0) return run_random(atol(argv[2]), strtoull(argv[3], NULL, 10));
    if (argc >= 3 && strcmp(argv[1], "cycles") == 0) return run_cycles(atol(argv[2]));
    fprintf(stderr, "usage: stress3 random N SEED | stress3 cycles N\n");
    return 2;
}
