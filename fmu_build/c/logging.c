/* logging.c: messages through the wrapper's sink (which calls the importer's logger), with
 * the log categories of modelDescription.xml. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "fmu.h"

static const char *const CATEGORY_NAMES[MODEL_N_LOG_CATEGORIES] = MODEL_LOG_CATEGORY_NAMES;

void fmu_escape(const char *in, char special, char *out, size_t size) {
    size_t j = 0;
    for (; *in && j + 2 < size; in++) {
        out[j++] = *in;
        if (*in == special) out[j++] = special;
    }
    out[j] = '\0';
}

const char *fmu_category_name(int category) {
    return (category >= 0 && category < MODEL_N_LOG_CATEGORIES) ? CATEGORY_NAMES[category] : "logAll";
}

int fmu_log_enabled(const FmuInstance *in, int category) {
    return in->logging_on && (in->categories & (1u << category));
}

void fmu_log(FmuInstance *in, FmuStatus status, int category, const char *fmt, ...) {
    va_list ap;
    if (!in->sink) return;
    if (status < FMU_WARNING && !fmu_log_enabled(in, category)) return;
    va_start(ap, fmt);
    vsnprintf(in->message, sizeof in->message, fmt, ap);
    va_end(ap);
    in->sink(in, status, CATEGORY_NAMES[category], in->message);
}

FmuStatus fmu_set_debug_logging(FmuInstance *in, const FmuCall *f, int on, size_t n, const char *const categories[]) {
    unsigned int mask = 0;
    size_t i;
    int k;
    if (n > 0 && !categories)
        return fmu_fail(in, "%s: nCategories = %lu but categories is NULL", f->name, (unsigned long)n);
    for (i = 0; i < n; i++) {
        int found = -1;
        if (!categories[i]) return fmu_fail(in, "%s: categories[%lu] is NULL", f->name, (unsigned long)i);
        for (k = 0; k < MODEL_N_LOG_CATEGORIES; k++)
            if (strcmp(categories[i], CATEGORY_NAMES[k]) == 0) found = k;
        if (found < 0)
            return fmu_fail(in, "%s: unknown log category \"%s\"; expected one of those in modelDescription.xml "
                                "(logEvents, logStatusError, logAll, ...)", f->name, categories[i]);
        mask |= found == LOG_ALL ? ~0u : (1u << found);
    }
    /* loggingOn false switches debug logging off; true with no categories enables every
       category but the call trace (logCalls, which must be asked for, or logAll) */
    in->logging_on = on ? 1 : 0;
    if (on) in->categories = n == 0 ? (~0u & ~(1u << LOG_CALLS)) : mask;
    return FMU_OK;
}
