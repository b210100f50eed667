/* replay.c: replay a recorded co-simulation (start values, then one command row per step) in a
 * C master, timing only the FMI calls (benchmark: the FMU's cost with warm caches).
 *
 *   replay FILE DT REPEATS
 *
 * FILE: first line the 12 values x_start .. r_start, then rows "omega1 omega2 omega3 omega4
 * beta". Prints "inside_ms <best over the repeats>" and the final outputs (%.17g) on a second
 * line, so the caller can check that the replay is the recorded flight.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"
#include "model.h"
#include "model_table.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env;
    (void)name;
    (void)category;
    if (status >= fmi2Discard) fprintf(stderr, "FMU: %s\n", message);
}

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static fmi2ValueReference vr_of(const char *name) {
    int i;
    for (i = 0; i < MODEL_NVARS; i++)
        if (strcmp(MODEL_VARS[i].name, name) == 0) return MODEL_VARS[i].vr;
    fprintf(stderr, "no variable %s\n", name);
    exit(2);
}

int main(int argc, char **argv) {
    static const char *const OUT[12] = {"x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"};
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2ValueReference out[12], start[12], in[5], medium_vr;
    double s0[12], y[12], dt, best = 1e300, clock_pair = 0.0;
    double *u = NULL;
    long n = 0, cap = 0, k;
    int i, rep, repeats, medium = 0;
    FILE *f;
    char name[32];
    if (argc < 4 || !(f = fopen(argv[1], "r"))) {
        fprintf(stderr, "usage: replay FILE DT REPEATS\n");
        return 2;
    }
    dt = atof(argv[2]);
    repeats = atoi(argv[3]);
    for (i = 0; i < 12; i++) {
        if (fscanf(f, "%lf", &s0[i]) != 1) return 2;
        out[i] = vr_of(OUT[i]);
        snprintf(name, sizeof name, "%s_start", OUT[i]);
        start[i] = vr_of(name);
    }
    for (i = 0; i < 4; i++) {
        snprintf(name, sizeof name, "omega[%d]", i + 1);
        in[i] = vr_of(name);
    }
    in[4] = vr_of("beta");
    medium_vr = vr_of("medium");
    for (;;) {
        if (n == cap) {
            cap = cap ? 2 * cap : 1024;
            u = (double *)realloc(u, sizeof(double) * 5 * (size_t)cap);
        }
        if (fscanf(f, "%lf %lf %lf %lf %lf", &u[5 * n], &u[5 * n + 1], &u[5 * n + 2], &u[5 * n + 3], &u[5 * n + 4]) != 5)
            break;
        n++;
    }
    fclose(f);
    {   /* the cost of one pair of clock reads, subtracted per step */
        double a, b = 0.0;
        for (k = 0; k < 100000; k++) {
            a = now();
            b += now() - a;
        }
        clock_pair = b / 100000;
    }
    for (rep = 0; rep < repeats; rep++) {
        double inside = -clock_pair * (double)(n + 1), a;
        fmi2Component c = fmi2Instantiate("replay", fmi2CoSimulation, MODEL_GUID, NULL, &cb, fmi2False, fmi2False);
        if (!c || fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK ||
            fmi2SetReal(c, start, 12, s0) != fmi2OK || fmi2EnterInitializationMode(c) != fmi2OK ||
            fmi2ExitInitializationMode(c) != fmi2OK)
            return 1;
        a = now();
        if (fmi2GetReal(c, out, 12, y) != fmi2OK || fmi2GetInteger(c, &medium_vr, 1, &medium) != fmi2OK) return 1;
        inside += now() - a;
        for (k = 0; k < n; k++) {
            a = now();
            if (fmi2SetReal(c, in, 5, u + 5 * k) != fmi2OK || fmi2DoStep(c, (double)k * dt, dt, fmi2True) != fmi2OK ||
                fmi2GetReal(c, out, 12, y) != fmi2OK || fmi2GetInteger(c, &medium_vr, 1, &medium) != fmi2OK)
                return 1;
            inside += now() - a;
        }
        fmi2FreeInstance(c);
        if (inside < best) best = inside;
    }
    printf("inside_ms %.6f\n", best * 1e3);
    for (i = 0; i < 12; i++) printf("%.17g ", y[i]);
    printf("%d\n", medium);
    free(u);
    return 0;
}
