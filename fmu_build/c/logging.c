/* logging.c: messages through the importer's logger callback, with categories. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "instance.h"

static const char *const CATEGORY_NAMES[MODEL_N_LOG_CATEGORIES] = MODEL_LOG_CATEGORY_NAMES;

/* The logger takes a printf format: double every '%' of the finished message. */
static void escape(const char *in, char *out, size_t size) {
    size_t j = 0;
    for (; *in && j + 2 < size; in++) {
        out[j++] = *in;
        if (*in == '%') out[j++] = '%';
    }
    out[j] = '\0';
}

int fmu_log_enabled(const Instance *in, int category) {
    return in->logging_on && (in->categories & (1u << category));
}

void fmu_log(Instance *in, fmi2Status status, int category, const char *fmt, ...) {
    va_list ap;
    if (!in->cb.logger) return;
    if (status < fmi2Discard && !fmu_log_enabled(in, category)) return;
    va_start(ap, fmt);
    vsnprintf(in->message, sizeof in->message, fmt, ap);
    va_end(ap);
    escape(in->message, in->escaped, sizeof in->escaped);
    in->cb.logger(in->cb.componentEnvironment, in->name, status, CATEGORY_NAMES[category], in->escaped);
}

void fmu_log_callbacks(const fmi2CallbackFunctions *cb, fmi2String name, const char *fmt, ...) {
    char message[512], escaped[1025];
    va_list ap;
    if (!cb || !cb->logger) return;
    va_start(ap, fmt);
    vsnprintf(message, sizeof message, fmt, ap);
    va_end(ap);
    escape(message, escaped, sizeof escaped);
    cb->logger(cb->componentEnvironment, name ? name : "?", fmi2Error, CATEGORY_NAMES[LOG_STATUS_ERROR], escaped);
}

fmi2Status fmu_set_debug_logging(Instance *in, fmi2Boolean on, size_t n, const fmi2String categories[]) {
    unsigned int mask = 0;
    size_t i;
    int k;
    if (n > 0 && !categories) {
        fmu_log(in, fmi2Error, LOG_STATUS_ERROR, "fmi2SetDebugLogging: nCategories = %lu but categories is NULL",
                (unsigned long)n);
        return fmi2Error;
    }
    for (i = 0; i < n; i++) {
        int found = -1;
        if (!categories[i]) {
            fmu_log(in, fmi2Error, LOG_STATUS_ERROR, "fmi2SetDebugLogging: categories[%lu] is NULL", (unsigned long)i);
            return fmi2Error;
        }
        for (k = 0; k < MODEL_N_LOG_CATEGORIES; k++)
            if (strcmp(categories[i], CATEGORY_NAMES[k]) == 0) found = k;
        if (found < 0) {
            fmu_log(in, fmi2Error, LOG_STATUS_ERROR,
                    "fmi2SetDebugLogging: unknown log category \"%s\"; expected one of those in modelDescription.xml "
                    "(logEvents, logStatusError, logAll, ...)", categories[i]);
            return fmi2Error;
        }
        mask |= found == LOG_ALL ? ~0u : (1u << found);
    }
    /* FMI 2.0: loggingOn false switches debug logging off; true with no categories enables
       every category but the call trace (logCalls, which must be asked for, or logAll) */
    in->logging_on = on ? 1 : 0;
    if (on) in->categories = n == 0 ? (~0u & ~(1u << LOG_CALLS)) : mask;
    return fmi2OK;
}

const char *fmu_state_name(int state) {
    switch (state) {
    case S_START_END: return "StartAndEnd";
    case S_INSTANTIATED: return "Instantiated";
    case S_INITIALIZATION: return "InitializationMode";
    case S_EVENT: return "EventMode";
    case S_CONTINUOUS: return "ContinuousTimeMode";
    case S_STEP_COMPLETE: return "StepComplete";
    case S_STEP_IN_PROGRESS: return "StepInProgress";
    case S_STEP_FAILED: return "StepFailed";
    case S_STEP_CANCELED: return "StepCanceled";
    case S_TERMINATED: return "Terminated";
    case S_ERROR: return "Error";
    case S_FATAL: return "Fatal";
    default: return "unknown";
    }
}
