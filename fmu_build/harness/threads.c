/* threads.c: four co-simulation instances stepped in four threads must give the results of
 * four serial runs, bit for bit (the FMU has no global mutable state).
 *
 *   threads STEPS   prints "identical" and exits 0, or names the first difference and exits 1
 */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "model.h"
#include "model_table.h"

#define RUNS 4

typedef struct {
    int k;      /* scenario */
    long steps;
    double *out; /* steps x MODEL_NVARS Real values (unused slots 0) */
    int *medium;
    int failed;
} Run;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env;
    (void)name;
    (void)category;
    if (status >= fmi2Discard) fprintf(stderr, "FMU: %s\n", message);
}

static const VarInfo *by_name(const char *name) {
    int i;
    for (i = 0; i < MODEL_NVARS; i++)
        if (strcmp(MODEL_VARS[i].name, name) == 0) return &MODEL_VARS[i];
    return NULL;
}

static void *run(void *arg) {
    Run *r = (Run *)arg;
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2ValueReference out[MODEL_NVARS], omega[4], medium_vr;
    size_t n_out = 0;
    double z0 = -0.25 + 0.1 * r->k, t = 0.0;
    long s;
    int i;
    fmi2Component c = fmi2Instantiate("thread", fmi2CoSimulation, MODEL_GUID, NULL, &cb, fmi2False, fmi2False);
    if (!c) {
        r->failed = 1;
        return NULL;
    }
    for (i = 0; i < MODEL_NVARS; i++)
        if (MODEL_VARS[i].type == TYPE_REAL && MODEL_VARS[i].causality == CAUS_OUTPUT) out[n_out++] = MODEL_VARS[i].vr;
    for (i = 0; i < 4; i++) {
        char name[16];
        snprintf(name, sizeof name, "omega[%d]", i + 1);
        omega[i] = by_name(name)->vr;
    }
    medium_vr = by_name("medium")->vr;
    r->failed |= fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK;
    r->failed |= fmi2SetReal(c, &by_name("z_start")->vr, 1, &z0) != fmi2OK;
    r->failed |= fmi2EnterInitializationMode(c) != fmi2OK;
    r->failed |= fmi2ExitInitializationMode(c) != fmi2OK;
    for (s = 0; s < r->steps && !r->failed; s++) {
        double w[4];
        for (i = 0; i < 4; i++) w[i] = 700.0 + 150.0 * r->k + 300.0 * ((s / (40 + 7 * i)) % 2);
        r->failed |= fmi2SetReal(c, omega, 4, w) != fmi2OK;
        r->failed |= fmi2DoStep(c, t, 0.01, fmi2True) != fmi2OK;
        t += 0.01;
        r->failed |= fmi2GetReal(c, out, n_out, r->out + s * MODEL_NVARS) != fmi2OK;
        r->failed |= fmi2GetInteger(c, &medium_vr, 1, r->medium + s) != fmi2OK;
    }
    fmi2FreeInstance(c);
    return NULL;
}

int main(int argc, char **argv) {
    long steps = argc > 1 ? atol(argv[1]) : 500;
    Run par[RUNS], ser[RUNS];
    pthread_t th[RUNS];
    int k, switches = 0;
    long s;
    for (k = 0; k < RUNS; k++) {
        Run *rs[2] = {&par[k], &ser[k]};
        int j;
        for (j = 0; j < 2; j++) {
            rs[j]->k = k;
            rs[j]->steps = steps;
            rs[j]->out = (double *)calloc((size_t)(steps * MODEL_NVARS), sizeof(double));
            rs[j]->medium = (int *)calloc((size_t)steps, sizeof(int));
            rs[j]->failed = 0;
        }
    }
    for (k = 0; k < RUNS; k++) pthread_create(&th[k], NULL, run, &par[k]);
    for (k = 0; k < RUNS; k++) pthread_join(th[k], NULL);
    for (k = 0; k < RUNS; k++) run(&ser[k]);
    for (k = 0; k < RUNS; k++) {
        if (par[k].failed || ser[k].failed) {
            printf("run %d failed\n", k);
            return 1;
        }
        if (memcmp(par[k].out, ser[k].out, sizeof(double) * (size_t)(steps * MODEL_NVARS)) != 0 ||
            memcmp(par[k].medium, ser[k].medium, sizeof(int) * (size_t)steps) != 0) {
            printf("run %d: the threaded results differ from the serial ones\n", k);
            return 1;
        }
        for (s = 1; s < steps; s++) switches += par[k].medium[s] != par[k].medium[s - 1];
        free(par[k].out);
        free(ser[k].out);
        free(par[k].medium);
        free(ser[k].medium);
    }
    /* the runs differ from each other (different scenarios) */
    printf("identical: %d runs x %ld steps, %d medium changes seen\n", RUNS, steps, switches);
    return 0;
}
