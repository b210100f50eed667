/* delay.c: the history of the delayed inputs (delay.h). */
#include <math.h>
#include <string.h>

#include "delay.h"

#define FIRST_CAPACITY 16

void delay_init(DelayLine *d) {
    d->buf = NULL;
    d->head = d->n = d->cap = 0;
}

void delay_free(DelayLine *d, DelayRelease release) {
    if (d->buf) release(d->buf);
    delay_init(d);
}

void delay_clear(DelayLine *d) {
    d->head = d->n = 0;
}

double delay_slack(double t) {
    return 1e-12 * fmax(1.0, fabs(t));
}

const double *delay_entry(const DelayLine *d, size_t j) {
    return d->buf + (d->head + j) * DELAY_WIDTH;
}

/* A buffer of at least `need` entries holding the live ones from its start (head = 0). */
static DelayStatus ensure(DelayLine *d, size_t need, DelayAlloc alloc, DelayRelease release) {
    size_t cap = d->cap ? d->cap : FIRST_CAPACITY;
    double *buf;
    if (need > DELAY_MAX_ENTRIES) return DELAY_FULL;
    if (need <= d->cap) {
        if (d->head > 0) memmove(d->buf, d->buf + d->head * DELAY_WIDTH, sizeof(double) * d->n * DELAY_WIDTH);
        d->head = 0;
        return DELAY_OK;
    }
    while (cap < need) cap *= 2;
    if (cap > DELAY_MAX_ENTRIES) cap = DELAY_MAX_ENTRIES;
    buf = (double *)alloc(cap * DELAY_WIDTH, sizeof(double));
    if (!buf) return DELAY_NO_MEMORY;
    if (d->n > 0) memcpy(buf, d->buf + d->head * DELAY_WIDTH, sizeof(double) * d->n * DELAY_WIDTH);
    if (d->buf) release(d->buf);
    d->buf = buf;
    d->cap = cap;
    d->head = 0;
    return DELAY_OK;
}

static int same_values(const double *a, const double *b) {
    int i;
    for (i = 0; i < MODEL_ND; i++)
        if (a[i] != b[i]) return 0;
    return 1;
}

DelayStatus delay_record(DelayLine *d, double t, const double *u, DelayAlloc alloc, DelayRelease release) {
    double *e;
    if (d->n > 0 && delay_entry(d, d->n - 1)[0] >= t - delay_slack(t)) d->n--; /* the same point again */
    if (d->n > 0 && same_values(delay_entry(d, d->n - 1) + 1, u)) return DELAY_OK; /* held: nothing new */
    if (d->head + d->n == d->cap) {
        /* full to the end: move the live entries to the front while they fill at most half
           the buffer (amortised O(1) per entry), else grow */
        DelayStatus rc = ensure(d, 2 * d->n < d->cap ? d->cap : 2 * (d->n + 1), alloc, release);
        if (rc == DELAY_FULL && d->n + 1 <= DELAY_MAX_ENTRIES) rc = ensure(d, d->n + 1, alloc, release);
        if (rc != DELAY_OK) return rc;
    }
    e = d->buf + (d->head + d->n) * DELAY_WIDTH;
    e[0] = t;
    memcpy(e + 1, u, sizeof(double) * MODEL_ND);
    d->n++;
    return DELAY_OK;
}

int delay_only(DelayLine *d, double t, const double *u) {
    double *e;
    if (d->n != 1) return 0;
    e = d->buf + d->head * DELAY_WIDTH;
    e[0] = t;
    memcpy(e + 1, u, sizeof(double) * MODEL_ND);
    return 1;
}

void delay_forget(DelayLine *d, double t, double delay) {
    const double limit = t + delay_slack(t);
    while (d->n >= 2 && delay_entry(d, 1)[0] + delay <= limit) {
        d->head++;
        d->n--;
    }
}

DelayStatus delay_copy(DelayLine *dst, const DelayLine *src, DelayAlloc alloc, DelayRelease release) {
    DelayStatus rc;
    dst->n = 0;
    dst->head = 0;
    if (src->n == 0) return DELAY_OK;
    if ((rc = ensure(dst, src->n, alloc, release)) != DELAY_OK) return rc;
    memcpy(dst->buf, delay_entry(src, 0), sizeof(double) * src->n * DELAY_WIDTH);
    dst->n = src->n;
    return DELAY_OK;
}

double *delay_reserve(DelayLine *d, size_t n, DelayAlloc alloc, DelayRelease release) {
    d->n = 0;
    d->head = 0;
    if (n == 0) return d->buf;
    if (ensure(d, n, alloc, release) != DELAY_OK) return NULL;
    d->n = n;
    return d->buf;
}

const char *delay_invalid(const DelayLine *d, double time) {
    size_t j;
    int i;
    for (j = 0; j < d->n; j++) {
        const double *e = delay_entry(d, j);
        if (!isfinite(e[0])) return "time of a delayed command";
        if (j > 0 && !(e[0] > delay_entry(d, j - 1)[0])) return "order of the delayed commands";
        for (i = 1; i <= MODEL_ND; i++)
            if (!isfinite(e[i])) return "delayed command";
    }
    if (d->n > 0 && delay_entry(d, d->n - 1)[0] > time + delay_slack(time)) return "time of the last delayed command";
    return NULL;
}
