/* rhs_timing.c: the raw cost of the generated right-hand side, per medium (benchmark floor).
 *
 *   rhs_timing N    prints, per right-hand side variant j, a line
 *                   "rhs_ns <m0> <m1> <m2> ..." (j = 0) or "rhs_ns_v<j> <m0> ..." (j > 0),
 *                   the best of 5 runs of N evaluations each
 *
 * Evaluates gen_rhs_v<j>_m<k> of casadi_model.c (linked in through casadi_unit.c) at a
 * hovering state with the default parameters, perturbing the state slightly between calls.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "model.h"
#include "casadi_model.h"
#include "model_table.h"

typedef int (*Rhs)(const double **, double **, long long int *, double *, int);

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(int argc, char **argv) {
    static const Rhs RHS[MODEL_NVARIANTS][MODEL_NMEDIA] = MODEL_RHS_FUNCTIONS;
    long n = argc > 1 ? atol(argv[1]) : 1000000, i;
    double x[MODEL_NX_ALLOC], u[MODEL_NU_ALLOC], xdot[MODEL_NX_ALLOC], w[MODEL_SZ_W_ALLOC], sink = 0.0;
    long long int iw[MODEL_SZ_IW_ALLOC];
    const double *arg[MODEL_SZ_ARG];
    double *res[MODEL_SZ_RES];
    int k, rep, j, v;
    for (j = 0; j < MODEL_NX; j++) x[j] = 0.01 * (double)(j % 5);
    x[3] = 1.0; /* a unit quaternion, about level */
    for (j = 0; j < MODEL_NU; j++) u[j] = j < 4 ? 800.0 + 10.0 * j : 0.0;
    if (MODEL_NU > 4) u[4] = 1.2;
    arg[0] = x;
    arg[1] = u;
    arg[2] = MODEL_P_DEFAULT;
    res[0] = xdot;
    for (v = 0; v < MODEL_NVARIANTS; v++) {
        if (v == 0) {
            printf("rhs_ns");
        } else {
            printf("rhs_ns_v%d", v);
        }
        for (k = 0; k < MODEL_NMEDIA; k++) {
            double best = 1e300;
            for (rep = 0; rep < 5; rep++) {
                double a = now();
                for (i = 0; i < n; i++) {
                    x[0] += 1e-12;
                    RHS[v][k](arg, res, iw, w, 0);
                    sink += xdot[7];
                }
                a = (now() - a) / (double)n;
                if (a < best) best = a;
            }
            printf(" %.2f", best * 1e9);
        }
        printf("\n");
    }
    return sink == 12345.0; /* keep the work */
}
