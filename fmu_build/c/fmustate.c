/* fmustate.c: FMU states (fmi2GetFMUstate...) and their serialisation.
 *
 * A state is a Snapshot: plain values, no pointers. Its serialised form is written field by
 * field (no padding bytes), native byte order:
 *
 *   "FMI2STAT" | u32 version | u32 byte-order mark | u64 layout hash (of the GUID) |
 *   u32 total size | i32 interface type | the fields | u64 FNV-1a checksum of all before
 *
 * Restoring checks the size, the marker, the version, the byte order, the layout hash, the
 * interface type, the checksum and then every value (finite numbers, a valid medium and
 * calling-sequence state): corrupt or foreign bytes are rejected with fmi2Error.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "instance.h"

#define FORMAT_VERSION 1u
#define BYTE_ORDER_MARK 0x01020304u
static const char MARKER[8] = {'F', 'M', 'I', '2', 'S', 'T', 'A', 'T'};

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

size_t fmu_serialized_size(void) {
    Cursor c = {NULL, NULL, 0};
    Snapshot s;
    memset(&s, 0, sizeof s);
    fields(&c, &s);
    return HEADER + c.pos + 8;
}

static Snapshot *as_snapshot(Instance *in, const char *fn, fmi2FMUstate state) {
    Snapshot *s = (Snapshot *)state;
    if (!s) {
        fmu_log(in, fmi2Error, LOG_STATUS_ERROR, "%s: FMUstate is NULL", fn);
        return NULL;
    }
    if (s->magic != SNAPSHOT_MAGIC) {
        fmu_log(in, fmi2Error, LOG_STATUS_ERROR, "%s: FMUstate is not a state of this FMU (bad marker)", fn);
        return NULL;
    }
    return s;
}

static Snapshot *allocate(Instance *in, const char *fn, fmi2FMUstate *state) {
    Snapshot *s;
    if (*state) return as_snapshot(in, fn, *state);
    s = (Snapshot *)in->cb.allocateMemory(1, sizeof(Snapshot));
    if (!s) {
        fmu_log(in, fmi2Error, LOG_STATUS_ERROR, "%s: out of memory (%lu bytes)", fn, (unsigned long)sizeof(Snapshot));
        return NULL;
    }
    s->magic = SNAPSHOT_MAGIC;
    *state = s;
    return s;
}

fmi2Status fmu_get_state(Instance *in, fmi2FMUstate *state) {
    Snapshot *s;
    if (!state) {
        fmu_log(in, fmi2Error, LOG_STATUS_ERROR, "fmi2GetFMUstate: argument FMUstate is NULL");
        return fmi2Error;
    }
    if (!(s = allocate(in, "fmi2GetFMUstate", state))) return fmi2Error;
    s->type = (int)in->type;
    s->state = in->state;
    s->stop_defined = in->stop_defined;
    s->stop_time = in->stop_time;
    s->d = in->model.d;
    return fmi2OK;
}

fmi2Status fmu_set_state(Instance *in, fmi2FMUstate state) {
    Snapshot *s = as_snapshot(in, "fmi2SetFMUstate", state);
    if (!s) return fmi2Error;
    if (s->type != (int)in->type) {
        fmu_log(in, fmi2Error, LOG_STATUS_ERROR, "fmi2SetFMUstate: expected a state of a %s instance but it is of a %s one",
                in->type == fmi2ModelExchange ? "ModelExchange" : "CoSimulation",
                s->type == fmi2ModelExchange ? "ModelExchange" : "CoSimulation");
        return fmi2Error;
    }
    in->model.d = s->d;
    in->state = s->state;
    in->stop_defined = s->stop_defined;
    in->stop_time = s->stop_time;
    model_invalidate(&in->model);
    return fmi2OK;
}

fmi2Status fmu_free_state(Instance *in, fmi2FMUstate *state) {
    Snapshot *s;
    if (!state) {
        fmu_log(in, fmi2Error, LOG_STATUS_ERROR, "fmi2FreeFMUstate: argument FMUstate is NULL");
        return fmi2Error;
    }
    if (!*state) return fmi2OK;
    if (!(s = as_snapshot(in, "fmi2FreeFMUstate", *state))) return fmi2Error;
    s->magic = 0;
    in->cb.freeMemory(s);
    *state = NULL;
    return fmi2OK;
}

fmi2Status fmu_serialize(Instance *in, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
    const size_t expected = fmu_serialized_size();
    Snapshot *s = as_snapshot(in, "fmi2SerializeFMUstate", state);
    Cursor c;
    uint32_t u32;
    int32_t i32;
    uint64_t u64;
    if (!s) return fmi2Error;
    if (!bytes) {
        fmu_log(in, fmi2Error, LOG_STATUS_ERROR, "fmi2SerializeFMUstate: argument serializedState is NULL");
        return fmi2Error;
    }
    if (size != expected) {
        fmu_log(in, fmi2Error, LOG_STATUS_ERROR, "fmi2SerializeFMUstate: expected size = %lu (fmi2SerializedFMUstateSize) but was %lu",
                (unsigned long)expected, (unsigned long)size);
        return fmi2Error;
    }
    c.out = (unsigned char *)bytes;
    c.in = NULL;
    c.pos = 0;
    io(&c, (void *)MARKER, sizeof MARKER);
    u32 = FORMAT_VERSION;
    io(&c, &u32, 4);
    u32 = BYTE_ORDER_MARK;
    io(&c, &u32, 4);
    u64 = layout_hash();
    io(&c, &u64, 8);
    u32 = (uint32_t)expected;
    io(&c, &u32, 4);
    i32 = (int32_t)s->type;
    io(&c, &i32, 4);
    fields(&c, s);
    u64 = fnv1a((const unsigned char *)bytes, c.pos, 14695981039346656037ull);
    io(&c, &u64, 8);
    return fmi2OK;
}

static int finite_all(const double *v, int n) {
    int i;
    for (i = 0; i < n; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

/* Why the values of a decoded snapshot cannot be a state of this FMU, or NULL. */
static const char *invalid_values(const Snapshot *s) {
    const ModelData *d = &s->d;
    const int me = S_INSTANTIATED | S_INITIALIZATION | S_EVENT | S_CONTINUOUS | S_TERMINATED | S_ERROR;
    const int cs = S_INSTANTIATED | S_INITIALIZATION | S_STEP_COMPLETE | S_STEP_FAILED | S_TERMINATED | S_ERROR;
    int legal = s->type == fmi2ModelExchange ? me : cs;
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
    return NULL;
}

fmi2Status fmu_deserialize(Instance *in, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state) {
    const char *fn = "fmi2DeSerializeFMUstate";
    const size_t expected = fmu_serialized_size();
    Snapshot tmp, *s;
    Cursor c;
    char marker[8] = {0};
    uint32_t version = 0, bom = 0, total = 0;
    int32_t type = 0;
    uint64_t layout = 0, sum = 0;
    const char *bad;
    if (!bytes || !state) {
        fmu_log(in, fmi2Error, LOG_STATUS_ERROR, "%s: argument %s is NULL", fn, bytes ? "FMUstate" : "serializedState");
        return fmi2Error;
    }
    if (size != expected) {
        fmu_log(in, fmi2Error, LOG_STATUS_ERROR, "%s: expected size = %lu but was %lu: not a state of this FMU",
                fn, (unsigned long)expected, (unsigned long)size);
        return fmi2Error;
    }
    memset(&tmp, 0, sizeof tmp);
    c.out = NULL;
    c.in = (const unsigned char *)bytes;
    c.pos = 0;
    io(&c, marker, 8);
    io(&c, &version, 4);
    io(&c, &bom, 4);
    io(&c, &layout, 8);
    io(&c, &total, 4);
    io(&c, &type, 4);
    if (memcmp(marker, MARKER, 8) != 0) {
        fmu_log(in, fmi2Error, LOG_STATUS_ERROR, "%s: the bytes do not start with the marker FMI2STAT", fn);
        return fmi2Error;
    }
    if (version != FORMAT_VERSION || bom != BYTE_ORDER_MARK) {
        fmu_log(in, fmi2Error, LOG_STATUS_ERROR, "%s: expected format version %u (byte order %x) but got %u (%x)", fn,
                FORMAT_VERSION, BYTE_ORDER_MARK, (unsigned)version, (unsigned)bom);
        return fmi2Error;
    }
    if (layout != layout_hash() || total != (uint32_t)expected) {
        fmu_log(in, fmi2Error, LOG_STATUS_ERROR, "%s: the state was saved by another build of the FMU (GUID differs)", fn);
        return fmi2Error;
    }
    if (type != (int32_t)in->type) {
        fmu_log(in, fmi2Error, LOG_STATUS_ERROR, "%s: expected a state of a %s instance", fn,
                in->type == fmi2ModelExchange ? "ModelExchange" : "CoSimulation");
        return fmi2Error;
    }
    tmp.type = (int)type;
    fields(&c, &tmp);
    io(&c, &sum, 8);
    if (sum != fnv1a((const unsigned char *)bytes, expected - 8, 14695981039346656037ull)) {
        fmu_log(in, fmi2Error, LOG_STATUS_ERROR, "%s: checksum mismatch: the serialized state is corrupt", fn);
        return fmi2Error;
    }
    if ((bad = invalid_values(&tmp)) != NULL) {
        fmu_log(in, fmi2Error, LOG_STATUS_ERROR, "%s: invalid %s in the serialized state", fn, bad);
        return fmi2Error;
    }
    if (!(s = allocate(in, fn, state))) return fmi2Error;
    tmp.magic = SNAPSHOT_MAGIC;
    *s = tmp;
    return fmi2OK;
}
