/* fmustate.c: FMU states (fmi2GetFMUstate, fmi3GetFMUState...) and their serialisation.
 *
 * A state is a Snapshot: plain values and its own copy of the history of the delayed inputs
 * (delay.h; a buffer from the instance's allocator, released by fmu_free_state). Its serialised
 * form is written field by field (no padding bytes, fixed-size fields), little-endian on every
 * platform the FMU ships for (linux64 and win64 alike, so a state saved by one continues in the
 * other):
 *
 *   "FMI2STAT" (or "FMI3STAT") | u32 version | u32 byte-order mark | u64 layout hash (of the
 *   GUID) | u32 total size | i32 interface type | the fields | u32 number of delayed commands |
 *   the commands (time and MODEL_ND values each) | u64 FNV-1a checksum of all before
 *
 * The size therefore depends on the state (its history). Restoring checks the size, the marker,
 * the version, the byte order, the layout hash, the interface type, the checksum and then every
 * value (finite numbers, a valid medium and calling-sequence state, commands in time order):
 * corrupt or foreign bytes are rejected with an error.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "fmu.h"

#define FORMAT_VERSION 2u
#define BYTE_ORDER_MARK 0x01020304u

/* "FMI2STAT" or "FMI3STAT": a state of one FMI version's FMU is not one of the other's. */
static void marker(const FmuInstance *in, char out[8]) {
    memcpy(out, "FMI2STAT", 8);
    out[3] = (char)('0' + in->version);
}

typedef struct {
    unsigned char *out;      /* writing: destination (NULL when only counting) */
    const unsigned char *in; /* reading: source */
    size_t pos;
} Cursor;

static void io(Cursor *c, void *value, size_t size) {
    if (c->out) memcpy(c->out + c->pos, value, size);
    if (c->in) memcpy(value, c->in + c->pos, size);
    c->pos += size;
}

/* Every field of a snapshot, in serialisation order (one list for reading and writing). */
static void fields(Cursor *c, Snapshot *s) {
    ModelData *d = &s->d;
    io(c, &s->state, sizeof s->state);
    io(c, &s->stop_defined, sizeof s->stop_defined);
    io(c, &s->stop_time, sizeof s->stop_time);
    io(c, &d->time, sizeof d->time);
    io(c, d->x, sizeof(double) * MODEL_NX);
    io(c, d->u, sizeof(double) * MODEL_NU);
    io(c, d->p, sizeof(double) * MODEL_NP);
    io(c, d->s, sizeof(double) * MODEL_NS);
    io(c, d->set, sizeof(double) * MODEL_NSET);
    io(c, &d->t_switch, sizeof d->t_switch);
    io(c, &d->n_rhs, sizeof d->n_rhs);
    io(c, &d->h_next, sizeof d->h_next);
    io(c, &d->medium, sizeof d->medium);
    io(c, &d->n_switch, sizeof d->n_switch);
    io(c, &d->from_start, sizeof d->from_start);
}

static const size_t HEADER = 8 + 4 + 4 + 8 + 4 + 4;

static uint64_t fnv1a(const unsigned char *p, size_t n, uint64_t h) {
    size_t i;
    for (i = 0; i < n; i++) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h;
}

static uint64_t layout_hash(void) {
    return fnv1a((const unsigned char *)MODEL_GUID, strlen(MODEL_GUID), 14695981039346656037ull);
}

static const size_t COMMAND_BYTES = sizeof(double) * DELAY_WIDTH;

/* The size of a state with `commands` delayed commands. */
static size_t serialized_size(size_t commands) {
    Cursor c = {NULL, NULL, 0};
    Snapshot s;
    memset(&s, 0, sizeof s);
    fields(&c, &s);
    return HEADER + c.pos + 4 + commands * COMMAND_BYTES + 8;
}

static Snapshot *as_snapshot(FmuInstance *in, const FmuCall *f, void *state) {
    Snapshot *s = (Snapshot *)state;
    if (!s) {
        fmu_fail(in, "%s: FMUstate is NULL", f->name);
        return NULL;
    }
    if (s->magic != SNAPSHOT_MAGIC) {
        fmu_fail(in, "%s: FMUstate is not a state of this FMU (bad marker)", f->name);
        return NULL;
    }
    return s;
}

static Snapshot *allocate(FmuInstance *in, const FmuCall *f, void **state) {
    Snapshot *s;
    if (*state) return as_snapshot(in, f, *state);
    s = (Snapshot *)in->alloc(1, sizeof(Snapshot));
    if (!s) {
        fmu_fail(in, "%s: out of memory (%lu bytes)", f->name, (unsigned long)sizeof(Snapshot));
        return NULL;
    }
    s->magic = SNAPSHOT_MAGIC;
    delay_init(&s->delay);
    *state = s;
    return s;
}

static FmuStatus copy_line(FmuInstance *in, const FmuCall *f, DelayLine *dst, const DelayLine *src) {
    if (delay_copy(dst, src, in->alloc, in->release) == DELAY_OK) return FMU_OK;
    return fmu_fail(in, "%s: out of memory for the history of the delayed inputs (%lu commands)", f->name,
                    (unsigned long)src->n);
}

FmuStatus fmu_get_state(FmuInstance *in, const FmuCall *f, void **state) {
    Snapshot *s;
    if (fmu_null(in, f, "FMUstate", state)) return FMU_ERROR;
    if (!(s = allocate(in, f, state))) return FMU_ERROR;
    s->iface = in->iface;
    s->state = in->state;
    s->stop_defined = in->stop_defined;
    s->stop_time = in->stop_time;
    s->d = in->model.d;
    return copy_line(in, f, &s->delay, &in->delay);
}

FmuStatus fmu_set_state(FmuInstance *in, const FmuCall *f, void *state) {
    Snapshot *s = as_snapshot(in, f, state);
    if (!s) return FMU_ERROR;
    if (s->iface != in->iface)
        return fmu_fail(in, "%s: expected a state of a %s instance but it is of a %s one", f->name,
                        fmu_interface_name(in->iface), fmu_interface_name(s->iface));
    if (copy_line(in, f, &in->delay, &s->delay) != FMU_OK) return FMU_ERROR;
    in->model.d = s->d;
    in->state = s->state;
    in->stop_defined = s->stop_defined;
    in->stop_time = s->stop_time;
    model_invalidate(&in->model);
    return FMU_OK;
}

FmuStatus fmu_free_state(FmuInstance *in, const FmuCall *f, void **state) {
    Snapshot *s;
    if (fmu_null(in, f, "FMUstate", state)) return FMU_ERROR;
    if (!*state) return FMU_OK;
    if (!(s = as_snapshot(in, f, *state))) return FMU_ERROR;
    s->magic = 0;
    delay_free(&s->delay, in->release);
    in->release(s);
    *state = NULL;
    return FMU_OK;
}

FmuStatus fmu_serialized_size(FmuInstance *in, const FmuCall *f, void *state, size_t *size) {
    if (fmu_null(in, f, "FMUstate", state) || fmu_null(in, f, "size", size)) return FMU_ERROR;
    if (!as_snapshot(in, f, state)) return FMU_ERROR;
    *size = serialized_size(((Snapshot *)state)->delay.n);
    return FMU_OK;
}

FmuStatus fmu_serialize(FmuInstance *in, const FmuCall *f, void *state, unsigned char bytes[], size_t size) {
    Snapshot *s = as_snapshot(in, f, state);
    size_t expected;
    char mark[8];
    Cursor c;
    uint32_t u32;
    int32_t i32;
    uint64_t u64;
    if (!s) return FMU_ERROR;
    expected = serialized_size(s->delay.n);
    if (fmu_null(in, f, "serializedState", bytes)) return FMU_ERROR;
    if (size != expected)
        return fmu_fail(in, "%s: expected size = %lu (the serialized size) but was %lu", f->name,
                        (unsigned long)expected, (unsigned long)size);
    c.out = bytes;
    c.in = NULL;
    c.pos = 0;
    marker(in, mark);
    io(&c, mark, sizeof mark);
    u32 = FORMAT_VERSION;
    io(&c, &u32, 4);
    u32 = BYTE_ORDER_MARK;
    io(&c, &u32, 4);
    u64 = layout_hash();
    io(&c, &u64, 8);
    u32 = (uint32_t)expected;
    io(&c, &u32, 4);
    i32 = (int32_t)s->iface;
    io(&c, &i32, 4);
    fields(&c, s);
    u32 = (uint32_t)s->delay.n;
    io(&c, &u32, 4);
    if (s->delay.n > 0) io(&c, (void *)delay_entry(&s->delay, 0), s->delay.n * COMMAND_BYTES);
    u64 = fnv1a(bytes, c.pos, 14695981039346656037ull);
    io(&c, &u64, 8);
    return FMU_OK;
}

static int finite_all(const double *v, int n) {
    int i;
    for (i = 0; i < n; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

/* Why the values of a decoded snapshot cannot be a state of this FMU, or NULL. */
static const char *invalid_values(const FmuInstance *in, const Snapshot *s) {
    const ModelData *d = &s->d;
    const int me = S_INSTANTIATED | S_INITIALIZATION | S_EVENT | S_CONTINUOUS | S_TERMINATED | in->error_state;
    const int cs = S_INSTANTIATED | S_INITIALIZATION | S_STEP_COMPLETE | S_TERMINATED | in->error_state |
                   (in->version >= 3 ? S_EVENT : S_STEP_FAILED);
    int legal = s->iface == FMU_ME ? me : cs;
    if (s->state <= 0 || (s->state & (s->state - 1)) != 0 || !(s->state & legal)) return "calling-sequence state";
    if (s->stop_defined != 0 && s->stop_defined != 1) return "stop-time flag";
    if (!isfinite(s->stop_time) || !isfinite(d->time)) return "time";
    if (!finite_all(d->x, MODEL_NX)) return "continuous states";
    if (!finite_all(d->u, MODEL_NU)) return "inputs";
    if (!finite_all(d->p, MODEL_NP)) return "parameters";
    if (!finite_all(d->s, MODEL_NS)) return "start values";
    if (!finite_all(d->set, MODEL_NSET)) return "solver settings";
    if (!isfinite(d->t_switch) || !isfinite(d->h_next) || !(d->n_rhs >= 0.0) || !isfinite(d->n_rhs)) return "solver state";
    if (d->medium < 0 || d->medium >= MODEL_NMEDIA) return "medium";
    if (d->n_switch < 0) return "medium change count";
    if (d->from_start != 0 && d->from_start != 1) return "initialisation flag";
    return delay_invalid(&s->delay, d->time);
}

FmuStatus fmu_deserialize(FmuInstance *in, const FmuCall *f, const unsigned char bytes[], size_t size, void **state) {
    const size_t least = serialized_size(0);
    size_t expected;
    Snapshot tmp, *s;
    Cursor c;
    char mark[8] = {0}, want[8];
    uint32_t version = 0, bom = 0, total = 0, commands = 0;
    int32_t iface = 0;
    uint64_t layout = 0, sum;
    double *entries;
    const char *bad;
    if (fmu_null(in, f, "serializedState", bytes) || fmu_null(in, f, "FMUstate", state)) return FMU_ERROR;
    if (size < least)
        return fmu_fail(in, "%s: expected size >= %lu but was %lu: not a state of this FMU", f->name,
                        (unsigned long)least, (unsigned long)size);
    memset(&tmp, 0, sizeof tmp);
    c.out = NULL;
    c.in = bytes;
    c.pos = 0;
    io(&c, mark, 8);
    io(&c, &version, 4);
    io(&c, &bom, 4);
    io(&c, &layout, 8);
    io(&c, &total, 4);
    io(&c, &iface, 4);
    marker(in, want);
    if (memcmp(mark, want, 8) != 0)
        return fmu_fail(in, "%s: the bytes do not start with the marker %.8s", f->name, want);
    if (version != FORMAT_VERSION || bom != BYTE_ORDER_MARK)
        return fmu_fail(in, "%s: expected format version %u (byte order %x) but got %u (%x)", f->name, FORMAT_VERSION,
                        BYTE_ORDER_MARK, (unsigned)version, (unsigned)bom);
    if (layout != layout_hash())
        return fmu_fail(in, "%s: the state was saved by another build of the FMU (GUID differs)", f->name);
    if (iface != (int32_t)in->iface)
        return fmu_fail(in, "%s: expected a state of a %s instance", f->name, fmu_interface_name(in->iface));
    tmp.iface = (int)iface;
    fields(&c, &tmp);
    io(&c, &commands, 4);
    if (commands > DELAY_MAX_ENTRIES)
        return fmu_fail(in, "%s: expected at most %d delayed commands but the bytes record %lu: not a state of this FMU",
                        f->name, DELAY_MAX_ENTRIES, (unsigned long)commands);
    expected = serialized_size(commands);
    if (expected != size || total != (uint32_t)size)
        return fmu_fail(in, "%s: expected size = %lu (with %lu delayed commands), as recorded in the bytes, but was %lu "
                        "(recorded: %lu): not a state of this FMU", f->name, (unsigned long)expected,
                        (unsigned long)commands, (unsigned long)size, (unsigned long)total);
    memcpy(&sum, bytes + expected - 8, 8);
    if (sum != fnv1a(bytes, expected - 8, 14695981039346656037ull))
        return fmu_fail(in, "%s: checksum mismatch: the serialized state is corrupt", f->name);
    delay_init(&tmp.delay);
    if (!(entries = delay_reserve(&tmp.delay, commands, in->alloc, in->release)) && commands > 0)
        return fmu_fail(in, "%s: out of memory for the history of the delayed inputs (%lu commands)", f->name,
                        (unsigned long)commands);
    if (commands > 0) io(&c, entries, commands * COMMAND_BYTES);
    if ((bad = invalid_values(in, &tmp)) != NULL) {
        delay_free(&tmp.delay, in->release);
        return fmu_fail(in, "%s: invalid %s in the serialized state", f->name, bad);
    }
    if (!(s = allocate(in, f, state))) {
        delay_free(&tmp.delay, in->release);
        return FMU_ERROR;
    }
    delay_free(&s->delay, in->release); /* a state reused: its old history goes */
    tmp.magic = SNAPSHOT_MAGIC;
    *s = tmp;
    return FMU_OK;
}
