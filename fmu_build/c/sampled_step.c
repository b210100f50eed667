/* sampled_step.c: the co-simulation step of a sampled model, in place of the integrator
 * (cosim.c, ode.c), behind the same interface (cosim.h).
 *
 * A communication step from t to t_end is one sample: the model's memory takes the value its
 * update computes from the inputs at t (those its outputs showed since the last step), and
 * its time becomes t_end. The outputs then follow the inputs the master sets at t_end (direct
 * feedthrough): a master that sets the inputs before it reads the outputs closes the loop with
 * no delay. There are no events: stop_at_event never stops a step early.
 */
#include "cosim.h"
#include "sampled.h"

void cosim_init(CosimWork *w) {
    (void)w; /* no integrator */
}

CosimStatus cosim_step(Model *m, CosimWork *w, double t_end, int stop_at_event, CosimEventHook hook, void *ctx,
                       char *message, size_t message_size) {
    (void)w;
    (void)stop_at_event;
    (void)hook;
    (void)ctx;
    if (model_check_parameters(m, message, message_size)) return COSIM_ERROR;
    return sampled_commit(m, t_end, message, message_size) ? COSIM_DISCARD : COSIM_OK;
}
