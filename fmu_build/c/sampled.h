/* sampled.h: what the co-simulation step of a sampled model (sampled_step.c) asks of its
 * adapter (sampled_adapter.c), beside model.h. */
#ifndef SAMPLED_H
#define SAMPLED_H

#include <stddef.h>

#include "model.h"

/* The sample at the current time: the memory takes its next value (computed from the current
 * time, inputs, memory and parameters) and the time becomes t_end. Returns 0, or 1 with a
 * one-line reason in message if the next memory is not finite (nothing is changed then). */
int sampled_commit(Model *m, double t_end, char *message, size_t size);

#endif
