/* ode.c: one Dormand-Prince 5(4) step with error estimate, and its dense output. */
#include <math.h>

#include "ode.h"

/* Butcher tableau of DOPRI5 (the 5th-order weights are the last row, FSAL). The system is
 * autonomous (inputs are held over a communication step), so the nodes c_i are not needed. */
static const double A21 = 1.0 / 5.0;
static const double A31 = 3.0 / 40.0, A32 = 9.0 / 40.0;
static const double A41 = 44.0 / 45.0, A42 = -56.0 / 15.0, A43 = 32.0 / 9.0;
static const double A51 = 19372.0 / 6561.0, A52 = -25360.0 / 2187.0, A53 = 64448.0 / 6561.0,
                    A54 = -212.0 / 729.0;
static const double A61 = 9017.0 / 3168.0, A62 = -355.0 / 33.0, A63 = 46732.0 / 5247.0,
                    A64 = 49.0 / 176.0, A65 = -5103.0 / 18656.0;
static const double A71 = 35.0 / 384.0, A73 = 500.0 / 1113.0, A74 = 125.0 / 192.0,
                    A75 = -2187.0 / 6784.0, A76 = 11.0 / 84.0;
/* error estimate: 5th-order minus embedded 4th-order weights */
static const double E1 = 71.0 / 57600.0, E3 = -71.0 / 16695.0, E4 = 71.0 / 1920.0,
                    E5 = -17253.0 / 339200.0, E6 = 22.0 / 525.0, E7 = -1.0 / 40.0;
/* dense output (Hairer's CONTD5) */
static const double D1 = -12715105075.0 / 11282082432.0, D3 = 87487479700.0 / 32700410799.0,
                    D4 = -10690763975.0 / 1880347072.0, D5 = 701980252875.0 / 199316789632.0,
                    D6 = -1453857185.0 / 822651844.0, D7 = 69997945.0 / 29380423.0;

int dopri5_step(OdeRhs f, void *ctx, int n, double h, const double *x0, const Dopri5Work *w,
                double rtol, double atol, const double *nominal, double *err) {
    double *const *k = w->k;
    double *y = w->tmp, sum = 0.0;
    int i, rc;
    for (i = 0; i < n; i++) y[i] = x0[i] + h * A21 * k[0][i];
    if ((rc = f(ctx, y, k[1])) != 0) return rc;
    for (i = 0; i < n; i++) y[i] = x0[i] + h * (A31 * k[0][i] + A32 * k[1][i]);
    if ((rc = f(ctx, y, k[2])) != 0) return rc;
    for (i = 0; i < n; i++) y[i] = x0[i] + h * (A41 * k[0][i] + A42 * k[1][i] + A43 * k[2][i]);
    if ((rc = f(ctx, y, k[3])) != 0) return rc;
    for (i = 0; i < n; i++)
        y[i] = x0[i] + h * (A51 * k[0][i] + A52 * k[1][i] + A53 * k[2][i] + A54 * k[3][i]);
    if ((rc = f(ctx, y, k[4])) != 0) return rc;
    for (i = 0; i < n; i++)
        y[i] = x0[i] + h * (A61 * k[0][i] + A62 * k[1][i] + A63 * k[2][i] + A64 * k[3][i] + A65 * k[4][i]);
    if ((rc = f(ctx, y, k[5])) != 0) return rc;
    for (i = 0; i < n; i++)
        w->x1[i] = x0[i] + h * (A71 * k[0][i] + A73 * k[2][i] + A74 * k[3][i] + A75 * k[4][i] + A76 * k[5][i]);
    if ((rc = f(ctx, w->x1, k[6])) != 0) return rc;
    for (i = 0; i < n; i++) {
        double e = h * (E1 * k[0][i] + E3 * k[2][i] + E4 * k[3][i] + E5 * k[4][i] + E6 * k[5][i] + E7 * k[6][i]);
        double sc = atol * nominal[i] + rtol * fmax(fabs(x0[i]), fabs(w->x1[i]));
        sum += (e / sc) * (e / sc);
    }
    *err = sqrt(sum / n);
    return 0;
}

void dopri5_dense_prepare(int n, double h, const double *x0, const Dopri5Work *w) {
    double *const *k = w->k;
    int i;
    for (i = 0; i < n; i++) {
        double dy = w->x1[i] - x0[i];
        double bspl = h * k[0][i] - dy;
        w->rc[0][i] = x0[i];
        w->rc[1][i] = dy;
        w->rc[2][i] = bspl;
        w->rc[3][i] = dy - h * k[6][i] - bspl;
        w->rc[4][i] = h * (D1 * k[0][i] + D3 * k[2][i] + D4 * k[3][i] + D5 * k[4][i] + D6 * k[5][i] + D7 * k[6][i]);
    }
}

void dopri5_dense_eval(int n, double theta, const Dopri5Work *w, double *x) {
    double t1 = 1.0 - theta;
    int i;
    if (theta >= 1.0) { /* exactly the step's end point */
        for (i = 0; i < n; i++) x[i] = w->x1[i];
        return;
    }
    for (i = 0; i < n; i++)
        x[i] = w->rc[0][i] + theta * (w->rc[1][i] + t1 * (w->rc[2][i] + theta * (w->rc[3][i] + t1 * w->rc[4][i])));
}
