/* ode.h: the Dormand-Prince 5(4) Runge-Kutta pair with its 4th-order dense output
 * (Hairer, Norsett, Wanner, "Solving ODEs I", II.5 and II.6; the coefficients of DOPRI5).
 *
 * Pure numerics: no model, no FMI. The caller owns the work arrays.
 */
#ifndef ODE_H
#define ODE_H

/* x' = f(x); returns 0 if every component of xdot is finite. */
typedef int (*OdeRhs)(void *ctx, const double *x, double *xdot);

typedef struct {
    double *k[7];  /* stage derivatives; k[0] = f(x0) on entry, k[6] = f(x1) after a step */
    double *x1;    /* the 5th-order solution at the end of the step                       */
    double *tmp;   /* stage argument                                                      */
    double *rc[5]; /* dense-output coefficients (after dopri5_dense_prepare)              */
} Dopri5Work;

/* One step of size h from x0 (k[0] = f(x0) given). Writes x1 and k[1..6] and the RMS norm
 * of the error estimate scaled by atol * nominal[i] + rtol * max(|x0[i]|, |x1[i]|) into
 * *err. Returns 0, or the (non-zero) code of the first failed right-hand side evaluation. */
int dopri5_step(OdeRhs f, void *ctx, int n, double h, const double *x0, const Dopri5Work *w,
                double rtol, double atol, const double *nominal, double *err);

/* Prepare the dense output of the step just taken (x0, h, the stages in w). */
void dopri5_dense_prepare(int n, double h, const double *x0, const Dopri5Work *w);

/* The dense output at x0 + theta h, theta in [0, 1]; exact at theta = 0 and 1. */
void dopri5_dense_eval(int n, double theta, const Dopri5Work *w, double *x);

#endif
