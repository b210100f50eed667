/* fmu.h: the generic FMU instance and the FMI functions' common machinery, shared by the FMI 2.0
 * wrapper (fmi2_wrapper.c) and the FMI 3.0 one (fmi3_*.c). Knows FMI's concepts (the
 * calling-sequence state machine, statuses, value references, logging) but no FMI header: each
 * wrapper maps its own types and names onto this one and keeps only what its version differs in.
 *
 *   calls.c      calling-sequence checks (a mask of states per function), argument checks,
 *                status escalation
 *   logging.c    messages through the wrapper's sink, log categories
 *   lifecycle.c  instantiation, initialisation, reset
 *   values.c     get and set by value reference (arrays: several elements per reference)
 *   exchange.c   model exchange: time, states, derivatives, event indicators, events
 *   stepping.c   co-simulation: one communication step, the delayed inputs in sub-intervals
 *   sensitivity.c directional derivatives
 *   fmustate.c   FMU states and their serialisation
 *
 * The model adapter (model.h), the integrator (cosim.h) and the history of the delayed inputs
 * (delay.h) never see an instance.
 */
#ifndef FMU_H
#define FMU_H

#include <stddef.h>

#include "model.h"
#include "cosim.h"
#include "delay.h"

/* Statuses: the values of fmi2Status and fmi3Status (fmi2Pending is never returned). */
typedef enum { FMU_OK = 0, FMU_WARNING = 1, FMU_DISCARD = 2, FMU_ERROR = 3, FMU_FATAL = 4 } FmuStatus;

/* Interface types: the values of fmi2Type. */
typedef enum { FMU_ME = 0, FMU_CS = 1 } FmuInterface;

/* The interfaces a function belongs to (bits). */
#define IF_ME 1
#define IF_CS 2
#define IF_BOTH (IF_ME | IF_CS)

/* States of the calling sequence, one bit each (masks combine them). FMI 3.0's Step Mode is
 * S_STEP_COMPLETE (FMI 2.0's name for it); FMI 3.0 has no Error state: an error leaves its
 * instances Terminated. */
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

#define INSTANCE_MAGIC 0x464D5549u /* tags a live instance */
#define SNAPSHOT_MAGIC 0x464D5553u /* tags an FMU state */

/* One FMI function: its name, the states it may be called in, its interfaces. */
typedef struct {
    const char *name;
    int mask;
    int iface;
} FmuCall;

typedef struct FmuInstance FmuInstance;

/* Delivers a finished message to the importer (the wrapper's: it knows the callback). */
typedef void (*FmuSink)(FmuInstance *in, FmuStatus status, const char *category, const char *message);

/* An FMU state: plain data, copied in and out of an instance, and its own copy of the
 * history of the delayed inputs (a buffer from the instance's allocator). */
typedef struct {
    unsigned int magic;
    int iface;
    int state;
    int stop_defined;
    double stop_time;
    ModelData d;
    DelayLine delay;
} Snapshot;

/* The instance. A wrapper allocates a larger struct that starts with this one (its callbacks
 * follow) and passes its size to fmu_create. */
struct FmuInstance {
    unsigned int magic;
    int version;     /* 2 or 3: the FMI version of the wrapper                              */
    int iface;       /* FMU_ME or FMU_CS                                                   */
    int state;
    int error_state; /* where an error leaves the instance: S_ERROR (2.0), S_TERMINATED (3.0) */
    int logging_on;
    unsigned int categories; /* bit i: log category i enabled                                */
    int stop_defined;
    double stop_time;
    int event_mode_used;      /* FMI 3.0 co-simulation: the importer handles events           */
    int early_return_allowed; /* FMI 3.0 co-simulation: fmi3DoStep may stop at an event       */
    FmuSink sink;
    void *(*alloc)(size_t n, size_t size);
    void (*release)(void *p);
    char *name;
    const VarInfo *first[3]; /* row of the first value reference of the last GetReal, SetReal,
                                GetInteger: masters pass the same lists every step */
    Model model;
    CosimWork cosim;
    DelayLine delay;          /* co-simulation: the delayed inputs set at the communication points */
    double delay_warned;      /* model exchange: the input delay last warned about (0: none)   */
    char message[1024];
};

/* calls.c ------------------------------------------------------------------------------------ */

/* The live instance behind c if function f may be called on it now, else NULL (logged). */
FmuInstance *fmu_begin(void *c, const FmuCall *f);
/* Status escalation: an Error leaves the instance in its error state, a Fatal in Fatal. */
FmuStatus fmu_finish(FmuInstance *in, FmuStatus status);
/* Log an error (printf format) and escalate; returns FMU_ERROR. */
#if defined(__GNUC__)
#define FMU_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define FMU_PRINTF(a, b)
#endif
FmuStatus fmu_fail(FmuInstance *in, const char *fmt, ...) FMU_PRINTF(2, 3);
/* 1 (and an error) if the pointer argument `arg` of f is NULL. */
int fmu_null(FmuInstance *in, const FmuCall *f, const char *arg, const void *p);
/* FMU_OK if got == expected, else an error naming the argument. */
FmuStatus fmu_check_size(FmuInstance *in, const FmuCall *f, const char *arg, size_t got, size_t expected);
const char *fmu_state_name(const FmuInstance *in, int state);
const char *fmu_interface_name(int iface);

/* logging.c ---------------------------------------------------------------------------------- */

/* Messages with status Warning, Discard, Error or Fatal are always sent; others only with
 * logging on and their category enabled. */
void fmu_log(FmuInstance *in, FmuStatus status, int category, const char *fmt, ...) FMU_PRINTF(4, 5);
int fmu_log_enabled(const FmuInstance *in, int category);
const char *fmu_category_name(int category);
/* Copy in to out (size bytes, size >= 1, always terminated), writing every `special` twice:
 * '%' for an FMI 2.0 logger (a printf format), '#' for FMI 3.0 (#<valueReference># names). */
void fmu_escape(const char *in, char special, char *out, size_t size);
FmuStatus fmu_set_debug_logging(FmuInstance *in, const FmuCall *f, int on, size_t n, const char *const categories[]);

/* lifecycle.c -------------------------------------------------------------------------------- */

/* Why an instance cannot be created with these arguments (written into why), or 0. */
int fmu_instantiate_problem(const char *fn, const char *name, const char *token, char *why, size_t size);
/* A new instance of `size` bytes (>= sizeof(FmuInstance)) in state Instantiated, or NULL. */
FmuInstance *fmu_create(size_t size, int version, FmuInterface iface, const char *name, int logging_on,
                        FmuSink sink, void *(*alloc)(size_t, size_t), void (*release)(void *));
void fmu_destroy(FmuInstance *in);
/* Check and adopt the experiment (start and stop time, tolerance). */
FmuStatus fmu_setup(FmuInstance *in, const FmuCall *f, int tolerance_defined, double tolerance, double start,
                    int stop_defined, double stop);
/* End of initialisation: the state follows from the start values; then state `next`. */
FmuStatus fmu_exit_initialization(FmuInstance *in, const FmuCall *f, int next);
void fmu_reset(FmuInstance *in);

/* values.c ----------------------------------------------------------------------------------- */

/* nvalues: the number of value slots (the sum of the referenced variables' element counts). */
FmuStatus fmu_get_real(FmuInstance *in, const FmuCall *f, const unsigned int vr[], size_t nvr, double value[],
                       size_t nvalues);
FmuStatus fmu_set_real(FmuInstance *in, const FmuCall *f, const unsigned int vr[], size_t nvr, const double value[],
                       size_t nvalues);
FmuStatus fmu_get_integer(FmuInstance *in, const FmuCall *f, const unsigned int vr[], size_t nvr, int value[],
                          size_t nvalues);
FmuStatus fmu_set_integer(FmuInstance *in, const FmuCall *f, const unsigned int vr[], size_t nvr, const int value[]);
/* A type the FMU has no variables of (Boolean, String...): any value reference is unknown. */
FmuStatus fmu_no_variables(FmuInstance *in, const FmuCall *f, const char *type, const unsigned int vr[], size_t nvr,
                           const void *value);
/* The row of vr (type t), or NULL (logged: unknown, or a variable of another type). */
const VarInfo *fmu_lookup(FmuInstance *in, const FmuCall *f, VarType t, unsigned int vr);

/* exchange.c --------------------------------------------------------------------------------- */

/* The switching logic at the current state (event mode), a switch logged; the medium is the
 * only discrete state and the continuous states never jump. */
void fmu_update_discrete(FmuInstance *in);
FmuStatus fmu_set_time(FmuInstance *in, const FmuCall *f, double time);
FmuStatus fmu_set_states(FmuInstance *in, const FmuCall *f, const double x[], size_t nx);
typedef enum { VEC_DERIVATIVES, VEC_INDICATORS, VEC_STATES, VEC_NOMINALS } FmuVector;
/* Copy one of the model's vectors; `arg` and `size_arg` name the arguments in messages. */
FmuStatus fmu_get_vector(FmuInstance *in, const FmuCall *f, FmuVector which, const char *arg, const char *size_arg,
                         double out[], size_t n);
void fmu_log_switch(FmuInstance *in, double t, int from, int to);
/* Model exchange cannot delay the inputs (the master owns them): FMU_WARNING, logged, when the
 * parameters ask for an input delay > 0 that was not warned about yet; else FMU_OK. */
FmuStatus fmu_warn_input_delay(FmuInstance *in, const FmuCall *f);

/* stepping.c --------------------------------------------------------------------------------- */

typedef struct {
    int events;        /* medium changes during the step                                        */
    int early;         /* the step stopped at a medium change before its end                    */
    double reached;    /* the FMU's time on return                                              */
} FmuStepResult;

/* One communication step from t to t + h. stop_at_event: end the step at the first medium
 * change (FMI 3.0 early return). rollback: on Discard, restore the state at the step's start
 * (FMI 3.0: Discard leaves the FMU as before the call); otherwise the FMU stays where it
 * stopped, in S_STEP_FAILED (FMI 2.0). */
FmuStatus fmu_do_step(FmuInstance *in, const FmuCall *f, double t, double h, int stop_at_event, int rollback,
                      FmuStepResult *result);

/* sensitivity.c ------------------------------------------------------------------------------ */

/* Directional derivative of the unknowns (derivatives, outputs, states) with respect to the
 * knowns (states, inputs): nseed and nsensitivity count elements. */
FmuStatus fmu_directional_derivative(FmuInstance *in, const FmuCall *f, const unsigned int unknowns[], size_t nu,
                                     const unsigned int knowns[], size_t nk, const double seed[], size_t nseed,
                                     double sensitivity[], size_t nsensitivity);

/* fmustate.c --------------------------------------------------------------------------------- */

FmuStatus fmu_get_state(FmuInstance *in, const FmuCall *f, void **state);
FmuStatus fmu_set_state(FmuInstance *in, const FmuCall *f, void *state);
FmuStatus fmu_free_state(FmuInstance *in, const FmuCall *f, void **state);
FmuStatus fmu_serialized_size(FmuInstance *in, const FmuCall *f, void *state, size_t *size);
FmuStatus fmu_serialize(FmuInstance *in, const FmuCall *f, void *state, unsigned char bytes[], size_t size);
FmuStatus fmu_deserialize(FmuInstance *in, const FmuCall *f, const unsigned char bytes[], size_t size, void **state);

#endif
