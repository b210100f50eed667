/* instance.h: the FMI 2.0 instance, private to the wrapper (fmi2_wrapper.c, logging.c,
 * fmustate.c). The model adapter and the integrator never see it.
 */
#ifndef INSTANCE_H
#define INSTANCE_H

#include <stddef.h>

#include "fmi2Functions.h"
#include "model.h"
#include "cosim.h"

/* States of the FMI 2.0 calling sequence, one bit each (masks combine them). */
enum {
    S_START_END = 1 << 0,
    S_INSTANTIATED = 1 << 1,
    S_INITIALIZATION = 1 << 2,
    S_EVENT = 1 << 3,
    S_CONTINUOUS = 1 << 4,
    S_STEP_COMPLETE = 1 << 5,
    S_STEP_IN_PROGRESS = 1 << 6,
    S_STEP_FAILED = 1 << 7,
    S_STEP_CANCELED = 1 << 8,
    S_TERMINATED = 1 << 9,
    S_ERROR = 1 << 10,
    S_FATAL = 1 << 11
};

#define INSTANCE_MAGIC 0x46324D49u /* tags a live instance */
#define SNAPSHOT_MAGIC 0x46324D53u /* tags an FMU state */

/* An FMU state (fmi2FMUstate): plain data, copied in and out of an instance. */
typedef struct {
    unsigned int magic;
    int type;
    int state;
    int stop_defined;
    double stop_time;
    ModelData d;
} Snapshot;

typedef struct {
    unsigned int magic;
    fmi2Type type;
    int state;
    int logging_on;
    unsigned int categories; /* bit i: log category i enabled */
    int stop_defined;
    double stop_time;
    fmi2CallbackFunctions cb;
    char *name;
    const VarInfo *first[3]; /* row of the first value reference of the last GetReal, SetReal,
                                GetInteger: masters pass the same lists every step */
    Model model;
    CosimWork cosim;
    char message[1024];
    char escaped[2 * 1024 + 1];
} Instance;

/* logging.c */
#if defined(__GNUC__)
#define FMU_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define FMU_PRINTF(a, b)
#endif
/* Log through the callback. Messages with status Discard, Error or Fatal are always sent;
 * others only with logging on and their category enabled. */
void fmu_log(Instance *in, fmi2Status status, int category, const char *fmt, ...) FMU_PRINTF(4, 5);
/* Log before an instance exists (fmi2Instantiate). */
void fmu_log_callbacks(const fmi2CallbackFunctions *cb, fmi2String name, const char *fmt, ...) FMU_PRINTF(3, 4);
int fmu_log_enabled(const Instance *in, int category);
fmi2Status fmu_set_debug_logging(Instance *in, fmi2Boolean on, size_t n, const fmi2String categories[]);
const char *fmu_state_name(int state);

/* fmustate.c */
fmi2Status fmu_get_state(Instance *in, fmi2FMUstate *state);
fmi2Status fmu_set_state(Instance *in, fmi2FMUstate state);
fmi2Status fmu_free_state(Instance *in, fmi2FMUstate *state);
size_t fmu_serialized_size(void);
fmi2Status fmu_serialize(Instance *in, fmi2FMUstate state, fmi2Byte bytes[], size_t size);
fmi2Status fmu_deserialize(Instance *in, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state);

#endif
