/* stress.c: a randomised FMI 2.0 call-sequence harness, run by the tests under valgrind.
 *
 *   stress random N SEED   N random calls (valid and invalid, any order) on a pool of
 *                          instances of both types, FMU states and serialised states
 *   stress cycles N        N instantiate / initialise / step / serialise / free cycles
 *
 * Links against the FMU's shared library; includes the generated variable table to draw value
 * references. Checks that every status is a valid fmi2Status, that every fmi2Error and
 * fmi2Discard on a live instance (and every failed fmi2Instantiate) is logged, and frees
 * everything at the end. Exit code 0: all checks held; 1: a check failed.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fuzz.h"

#define POOL 3
#define STATES 4

typedef struct {
    fmi2Component c;
    fmi2Type type;
    double time;
} Slot;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    LogCount *count = (LogCount *)env;
    (void)name;
    (void)status;
    if (!category || !message) count->failures++;
    count->messages++;
}

static void *allocate(size_t n, size_t size) {
    return calloc(n, size);
}

static void release(void *p) {
    free(p);
}

static long statuses[6];
static long other_variant_steps; /* successful fmi2DoStep calls on a right-hand side variant > 0 */
static long delayed_steps;       /* successful fmi2DoStep calls with an input delay > 0 */

/* The variant an instance integrates (the table's KIND_VARIANT variable), or 0. */
static int variant_of(fmi2Component c) {
    int i;
    fmi2Integer v = 0;
    for (i = 0; i < MODEL_NVARS; i++)
        if (MODEL_VARS[i].kind == KIND_VARIANT && fmi2GetInteger(c, &MODEL_VARS[i].vr, 1, &v) != fmi2OK) return 0;
    return (int)v;
}
static const fmi2CallbackFunctions callbacks = {logger, allocate, release, NULL, &counts};

/* After a successful step: count it by what it integrated. */
static void count_step(fmi2Component c) {
    const VarInfo *d = delay_row();
    fmi2Real delay = 0.0;
    if (variant_of(c) > 0) other_variant_steps++;
    if (d && fmi2GetReal(c, &d->vr, 1, &delay) == fmi2OK && delay > 0.0) delayed_steps++;
}

static int check(const char *what, fmi2Status s, long before, int live) {
    if ((int)s < (int)fmi2OK || (int)s > (int)fmi2Pending) {
        fprintf(stderr, "%s returned an invalid status %d\n", what, (int)s);
        return 1;
    }
    if (live && (s == fmi2Error || s == fmi2Discard) && counts.messages == before) {
        fprintf(stderr, "%s returned %d without a log message\n", what, (int)s);
        return 1;
    }
    return 0;
}

static fmi2Component instantiate(fmi2Type type, int bad) {
    const char *guid = MODEL_GUID;
    const char *name = "stress";
    if (bad == 1) guid = "{wrong}";
    if (bad == 2) name = NULL;
    if (bad == 3) name = "";
    return fmi2Instantiate(name, type, guid, NULL, &callbacks, fmi2False, (fmi2Boolean)pick(2));
}

static int random_call(Slot *pool, fmi2FMUstate *states, fmi2Byte **bytes, size_t *sizes) {
    Slot *slot = &pool[pick(POOL)];
    fmi2Component c = slot->c;
    long before = counts.messages;
    int live = c != NULL, bad = 0;
    fmi2Status s = fmi2OK;
    fmi2ValueReference vr[4];
    double values[MODEL_NX_ALLOC + 4], more[MODEL_NX_ALLOC + 4];
    fmi2Integer ints[4];
    size_t n = (size_t)pick(4);
    int i, op = pick(40);
    const char *what = "?";
    for (i = 0; i < 4; i++) vr[i] = random_vr(pick(5) ? TYPE_REAL : TYPE_INTEGER);
    switch (op) {
    case 0:
        if (c) return 0;
        bad = pick(8) == 0 ? 1 + pick(3) : 0;
        slot->type = pick(2) ? fmi2CoSimulation : fmi2ModelExchange;
        slot->c = instantiate(slot->type, bad);
        slot->time = 0.0;
        if (!slot->c && counts.messages == before) {
            fprintf(stderr, "fmi2Instantiate failed without a log message\n");
            return 1;
        }
        if (bad && slot->c) {
            fprintf(stderr, "fmi2Instantiate accepted bad arguments (case %d)\n", bad);
            return 1;
        }
        return 0;
    case 1:
        if (pick(4)) return 0; /* free less often than the others */
        fmi2FreeInstance(c);
        slot->c = NULL;
        return 0;
    case 2:
        what = "fmi2SetupExperiment";
        s = fmi2SetupExperiment(c, (fmi2Boolean)pick(2), pick(6) ? 1e-6 : -1.0, pick(8) ? 0.0 : NAN, (fmi2Boolean)pick(2),
                                pick(4) ? 50.0 : -1.0);
        if (s == fmi2OK) slot->time = 0.0;
        break;
    case 3: what = "fmi2EnterInitializationMode"; s = fmi2EnterInitializationMode(c); break;
    case 4: what = "fmi2ExitInitializationMode"; s = fmi2ExitInitializationMode(c); break;
    case 5: what = "fmi2Terminate"; s = fmi2Terminate(c); break;
    case 6:
        what = "fmi2Reset";
        s = fmi2Reset(c);
        slot->time = 0.0;
        break;
    case 7: what = "fmi2GetReal"; s = fmi2GetReal(c, pick(10) ? vr : NULL, n, pick(10) ? values : NULL); break;
    case 8: what = "fmi2GetInteger"; s = fmi2GetInteger(c, vr, n, pick(10) ? ints : NULL); break;
    case 9: {
        fmi2Boolean b[4];
        fmi2String str[4];
        what = "fmi2GetBoolean/String";
        s = pick(2) ? fmi2GetBoolean(c, vr, n, b) : fmi2GetString(c, vr, n, str);
        break;
    }
    case 10:
    case 11:
    case 12: {
        const VarInfo *v = &MODEL_VARS[pick(MODEL_NVARS)];
        fmi2ValueReference one = pick(30) ? v->vr : (fmi2ValueReference)rnd();
        double value = random_value(v);
        what = "fmi2SetReal";
        s = fmi2SetReal(c, &one, 1, &value);
        break;
    }
    case 13: {
        fmi2Integer value = pick(3);
        what = "fmi2SetInteger";
        s = fmi2SetInteger(c, vr, n > 0 ? 1 : 0, &value);
        break;
    }
    case 14:
    case 15:
    case 16:
    case 17: {
        double ccp = pick(12) ? slot->time : (pick(2) ? slot->time + 1.0 : NAN);
        double h = random_step();
        what = "fmi2DoStep";
        s = fmi2DoStep(c, ccp, h, fmi2True);
        if (s == fmi2OK) slot->time = ccp + h;
        if (s == fmi2OK) count_step(c);
        if (s == fmi2Discard && c) (void)fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &slot->time);
        break;
    }
    case 18: {
        size_t nx = pick(6) ? MODEL_NX : (size_t)pick(MODEL_NX + 2);
        what = "fmi2Get(ME vectors)";
        switch (pick(4)) {
        case 0: s = fmi2GetDerivatives(c, pick(10) ? values : NULL, nx); break;
        case 1: s = fmi2GetEventIndicators(c, values, pick(4) ? MODEL_NZ : nx); break;
        case 2: s = fmi2GetContinuousStates(c, values, nx); break;
        default: s = fmi2GetNominalsOfContinuousStates(c, values, nx); break;
        }
        break;
    }
    case 19: {
        what = "fmi2SetContinuousStates";
        if (c && fmi2GetContinuousStates(c, values, MODEL_NX) == fmi2OK) {
            before = counts.messages;
            values[pick(MODEL_NX)] += pick(8) ? uniform(-0.01, 0.01) : NAN;
            s = fmi2SetContinuousStates(c, values, pick(10) ? MODEL_NX : MODEL_NX - 1);
        } else {
            before = counts.messages;
            s = fmi2SetContinuousStates(c, NULL, MODEL_NX);
        }
        break;
    }
    case 20: what = "fmi2EnterEventMode"; s = fmi2EnterEventMode(c); break;
    case 21: {
        fmi2EventInfo info;
        what = "fmi2NewDiscreteStates";
        s = fmi2NewDiscreteStates(c, pick(10) ? &info : NULL);
        break;
    }
    case 22: what = "fmi2EnterContinuousTimeMode"; s = fmi2EnterContinuousTimeMode(c); break;
    case 23: {
        fmi2Boolean e, t;
        what = "fmi2CompletedIntegratorStep";
        s = fmi2CompletedIntegratorStep(c, fmi2True, &e, pick(10) ? &t : NULL);
        break;
    }
    case 24:
        what = "fmi2SetTime";
        s = fmi2SetTime(c, pick(10) ? uniform(0.0, 1.0) : NAN);
        break;
    case 25: {
        int k = pick(STATES);
        what = "fmi2GetFMUstate";
        if (pick(2)) {
            s = fmi2GetFMUstate(c, &states[k]);
        } else {
            s = fmi2FreeFMUstate(c, &states[k]);
        }
        break;
    }
    case 26:
        what = "fmi2SetFMUstate";
        s = fmi2SetFMUstate(c, states[pick(STATES)]);
        if (s == fmi2OK) (void)fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &slot->time);
        break;
    case 27: {
        int k = pick(STATES);
        size_t size = 0;
        what = "fmi2SerializeFMUstate";
        if (!states[k]) return 0;
        s = fmi2SerializedFMUstateSize(c, states[k], &size);
        if (s != fmi2OK) break;
        free(bytes[k]);
        bytes[k] = (fmi2Byte *)calloc(size, 1); /* initialised: a failed serialisation leaves zeros */
        sizes[k] = size;
        before = counts.messages;
        s = fmi2SerializeFMUstate(c, states[k], bytes[k], pick(10) ? size : size - 1);
        break;
    }
    case 28: {
        int k = pick(STATES), j = pick(STATES);
        size_t size = sizes[k];
        what = "fmi2DeSerializeFMUstate";
        if (!bytes[k]) return 0;
        if (pick(3) == 0) bytes[k][pick((int)size)] ^= (fmi2Byte)(1 + pick(255)); /* corrupt a byte */
        if (pick(10) == 0) size -= 1;
        s = fmi2DeSerializeFMUstate(c, bytes[k], size, &states[j]);
        break;
    }
    case 29: {
        double dv[4] = {1.0, -0.5, 0.25, 2.0};
        if (pick(10) == 0) dv[pick(4)] = NAN;
        what = "fmi2GetDirectionalDerivative";
        s = fmi2GetDirectionalDerivative(c, vr, n, vr + 1, (size_t)pick(4), pick(10) ? dv : NULL, more);
        break;
    }
    case 30: {
        fmi2String cats[2] = {"logEvents", pick(4) ? "logStatusError" : "noSuchCategory"};
        what = "fmi2SetDebugLogging";
        s = fmi2SetDebugLogging(c, (fmi2Boolean)pick(2), (size_t)pick(3), cats);
        break;
    }
    case 31: {
        fmi2Status st;
        fmi2Real r;
        fmi2Integer in;
        fmi2Boolean b;
        fmi2String str;
        fmi2StatusKind kind = (fmi2StatusKind)pick(4);
        what = "fmi2Get*Status";
        switch (pick(5)) {
        case 0: s = fmi2GetStatus(c, kind, &st); break;
        case 1: s = fmi2GetRealStatus(c, kind, pick(10) ? &r : NULL); break;
        case 2: s = fmi2GetIntegerStatus(c, kind, &in); break;
        case 3: s = fmi2GetBooleanStatus(c, kind, &b); break;
        default: s = fmi2GetStringStatus(c, kind, &str); break;
        }
        break;
    }
    case 32: {
        fmi2Integer order = 1;
        double value = 1.0;
        what = "fmi2Set/GetReal*Derivatives, fmi2CancelStep";
        switch (pick(3)) {
        case 0: s = fmi2SetRealInputDerivatives(c, vr, n, &order, &value); break;
        case 1: s = fmi2GetRealOutputDerivatives(c, vr, n, &order, values); break;
        default: s = fmi2CancelStep(c); break;
        }
        break;
    }
    case 33:
    case 34:
    case 35:
    case 36: /* back to a running instance: reset, initialise, run */
        what = "reset and initialise";
        if (!c) return 0;
        s = fmi2Reset(c);
        if (s == fmi2OK) s = fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
        if (s == fmi2OK) { /* start near the surface, so that steps cross it */
            const VarInfo *z = row_named("z_start");
            values[0] = uniform(-0.3, 0.3);
            if (z) s = fmi2SetReal(c, &z->vr, 1, values);
        }
        if (s == fmi2OK && pick(2)) { /* and switch on a parameter that is off (0) by default */
            const VarInfo *off = random_off_parameter();
            values[0] = uniform(0.0, 0.2);
            if (off) s = fmi2SetReal(c, &off->vr, 1, values);
        }
        if (s == fmi2OK && pick(3) == 0) { /* and the input delay, often: its history runs */
            const VarInfo *d = delay_row();
            values[0] = uniform(0.0, 0.05);
            if (d) s = fmi2SetReal(c, &d->vr, 1, values);
        }
        if (s == fmi2OK) s = fmi2EnterInitializationMode(c);
        if (s == fmi2OK) s = fmi2ExitInitializationMode(c);
        slot->time = 0.0;
        if (s == fmi2OK && slot->type == fmi2ModelExchange) {
            fmi2EventInfo info;
            s = fmi2NewDiscreteStates(c, &info);
            if (s == fmi2OK && pick(2)) s = fmi2EnterContinuousTimeMode(c);
        }
        for (i = 0; s == fmi2OK && slot->type == fmi2CoSimulation && i < 5; i++) {
            double h = uniform(1e-3, 0.05);
            s = fmi2DoStep(c, slot->time, h, fmi2True);
            slot->time += h;
            if (s == fmi2OK) count_step(c);
        }
        break;
    default: { /* a short model-exchange integration: explicit Euler with the derivatives */
        fmi2Boolean e, t;
        what = "model-exchange Euler step";
        if (!c || slot->type != fmi2ModelExchange) return 0;
        if (fmi2GetContinuousStates(c, values, MODEL_NX) != fmi2OK) return 0;
        if (fmi2GetDerivatives(c, more, MODEL_NX) != fmi2OK) return 0;
        for (i = 0; i < MODEL_NX; i++) values[i] += 1e-3 * more[i];
        slot->time += 1e-3;
        before = counts.messages;
        s = fmi2SetTime(c, slot->time);
        if (s == fmi2OK) s = fmi2SetContinuousStates(c, values, MODEL_NX);
        if (s == fmi2OK) s = fmi2CompletedIntegratorStep(c, fmi2True, &e, &t);
        break;
    }
    }
    statuses[s >= fmi2OK && s <= fmi2Pending ? s : 5]++;
    return check(what, s, before, live);
}

static int run_random(long n, unsigned long long seed) {
    Slot pool[POOL];
    fmi2FMUstate states[STATES];
    fmi2Byte *bytes[STATES];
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
        if (!pool[k].c) pool[k].c = instantiate(fmi2CoSimulation, 0);
    }
    for (k = 0; k < STATES; k++) {
        if (states[k] && fmi2FreeFMUstate(pool[0].c, &states[k]) != fmi2OK) {
            (void)fmi2Reset(pool[0].c);
            if (fmi2FreeFMUstate(pool[0].c, &states[k]) != fmi2OK) {
                fprintf(stderr, "an FMU state could not be freed\n");
                failures++;
            }
        }
        free(bytes[k]);
    }
    for (k = 0; k < POOL; k++) fmi2FreeInstance(pool[k].c);
    if (counts.failures) failures++;
    printf("random: %ld calls (OK %ld, Warning %ld, Discard %ld, Error %ld), %ld log messages, %d failed checks, "
           "%ld steps on variants > 0, %ld steps with an input delay\n", n,
           statuses[0], statuses[1], statuses[2], statuses[3], counts.messages, failures, other_variant_steps,
           delayed_steps);
    return failures ? 1 : 0;
}

/* Every fourth cycle of each type with an input delay (model exchange: warned about), a
 * co-simulation with it steps with new commands each time, so the state carries a history. */
static int run_cycles(long n) {
    const VarInfo *d = delay_row(), *command = delayed_input_row();
    const fmi2Real delay = 0.015;
    long i, with_delay = 0;
    int k;
    for (i = 0; i < n; i++) {
        /* both interfaces in turn (a co-simulation-only FMU: co-simulation each time) */
        fmi2Type type = (i % 2 && MODEL_HAS_MODEL_EXCHANGE) ? fmi2ModelExchange : fmi2CoSimulation;
        fmi2Component c = instantiate(type, 0);
        fmi2FMUstate state = NULL, copy = NULL;
        fmi2Byte *bytes;
        size_t size = 0;
        const int delayed = d && command && (i / 2) % 4 == 0;
        fmi2Status init;
        if (!c) return 1;
        if (fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK) return 1;
        if (delayed && fmi2SetReal(c, &d->vr, 1, &delay) != fmi2OK) return 1;
        if (fmi2EnterInitializationMode(c) != fmi2OK) return 1;
        init = fmi2ExitInitializationMode(c);
        if (init != (delayed && type == fmi2ModelExchange ? fmi2Warning : fmi2OK)) return 1;
        with_delay += delayed;
        for (k = 0; type == fmi2CoSimulation && k < (delayed ? 4 : 1); k++) {
            const fmi2Real speed = 100.0 * k;
            if (delayed && fmi2SetReal(c, &command->vr, 1, &speed) != fmi2OK) return 1;
            if (fmi2DoStep(c, 0.01 * k, 0.01, fmi2True) != fmi2OK) return 1;
        }
        if (fmi2GetFMUstate(c, &state) != fmi2OK) return 1;
        if (fmi2SerializedFMUstateSize(c, state, &size) != fmi2OK) return 1;
        bytes = (fmi2Byte *)malloc(size);
        if (fmi2SerializeFMUstate(c, state, bytes, size) != fmi2OK) return 1;
        if (fmi2DeSerializeFMUstate(c, bytes, size, &copy) != fmi2OK) return 1;
        if (fmi2SetFMUstate(c, copy) != fmi2OK) return 1;
        free(bytes);
        if (fmi2FreeFMUstate(c, &state) != fmi2OK || fmi2FreeFMUstate(c, &copy) != fmi2OK) return 1;
        if (i % 3 == 0) (void)fmi2Terminate(c);
        fmi2FreeInstance(c);
    }
    printf("cycles: %ld (%ld with an input delay)\n", n, with_delay);
    return 0;
}

int main(int argc, char **argv) {
    if (argc >= 4 && strcmp(argv[1], "random") == 0) return run_random(atol(argv[2]), strtoull(argv[3], NULL, 10));
    if (argc >= 3 && strcmp(argv[1], "cycles") == 0) return run_cycles(atol(argv[2]));
    fprintf(stderr, "usage: stress random N SEED | stress cycles N\n");
    return 2;
}
