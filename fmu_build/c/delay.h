/* delay.h: the history of a co-simulation instance's delayed inputs (an input transport delay).
 *
 * An entry is a command: the values of the MODEL_ND delayed inputs set at a communication point,
 * held from its time until the next entry's. At time s, with delay D, the plant gets the entry in
 * force at s - D: the latest whose time is <= s - D, or the oldest one kept if s - D lies before
 * every kept entry (before the first communication point: the first command). An entry is
 * forgotten once its successor has reached the plant (its time + D <= s): commands reach the
 * plant in the order they were set, and one that has been overtaken never comes back.
 *
 * The entries live in one buffer from the instance's allocator, oldest first; it grows (doubling)
 * as needed, up to DELAY_MAX_ENTRIES: about the delay over the smallest communication step, since
 * a command equal to the one before it adds no entry. Plain numbers: no FMI, no model.
 */
#ifndef DELAY_H
#define DELAY_H

#include <stddef.h>

#include "model.h"

/* One entry: its time, then the MODEL_ND values. */
#define DELAY_WIDTH (MODEL_ND + 1)
/* At most this many entries (48 MB with 5 delayed inputs): a longer history is refused (a test
 * builds the FMU with a smaller one). */
#ifndef DELAY_MAX_ENTRIES
#define DELAY_MAX_ENTRIES 1000000
#endif

typedef struct {
    double *buf;  /* cap entries of DELAY_WIDTH doubles; the live ones are head .. head + n - 1 */
    size_t head, n, cap;
} DelayLine;

typedef enum { DELAY_OK = 0, DELAY_NO_MEMORY = 1, DELAY_FULL = 2 } DelayStatus;
typedef void *(*DelayAlloc)(size_t n, size_t size);
typedef void (*DelayRelease)(void *p);

/* An empty line without a buffer. */
void delay_init(DelayLine *d);
/* Release the buffer; the line is empty again. */
void delay_free(DelayLine *d, DelayRelease release);
/* Forget every entry (the buffer is kept). */
void delay_clear(DelayLine *d);
/* Times closer than this to t are the same time (communication points and arrivals computed
 * by different sums of the same steps). */
double delay_slack(double t);
/* Entry j (0: the oldest kept): [0] its time, [1 .. MODEL_ND] its values. */
const double *delay_entry(const DelayLine *d, size_t j);
/* The command u set at time t (>= every entry's time): a new entry, replacing one at the same
 * time (a step retried after a rollback), none if u equals the last command. */
DelayStatus delay_record(DelayLine *d, double t, const double *u, DelayAlloc alloc, DelayRelease release);
/* Without a delay, with one entry kept: make it (t, u), as delay_forget and delay_record with
 * delay 0 would (the fast path of a step without delay); returns 0 (nothing done) otherwise. */
int delay_only(DelayLine *d, double t, const double *u);
/* Forget the entries whose successor has reached the plant by time t with delay `delay`. */
void delay_forget(DelayLine *d, double t, double delay);
/* dst = src (dst's buffer reused or grown; src unchanged). */
DelayStatus delay_copy(DelayLine *dst, const DelayLine *src, DelayAlloc alloc, DelayRelease release);
/* Make room for n entries (empty; for reading a serialised line): a pointer to them, or NULL. */
double *delay_reserve(DelayLine *d, size_t n, DelayAlloc alloc, DelayRelease release);
/* Why the entries are not a valid history ending at or before `time`, or NULL. */
const char *delay_invalid(const DelayLine *d, double time);

#endif
