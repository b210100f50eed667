/* master.c: a minimal FMI 2.0 co-simulation master for MirsAlioth.fmu, on Linux and Windows.
 *
 * Build (Linux):    unzip MirsAlioth.fmu -d MirsAlioth
 *                   gcc -std=c99 -IMirsAlioth/sources master.c -o master -ldl
 * Build (Windows):  x86_64-w64-mingw32-gcc -std=c99 -IMirsAlioth/sources master.c -o master.exe
 *                   (or: cl /I MirsAlioth\sources master.c)
 * Run:              ./master MirsAlioth          (Windows: master.exe MirsAlioth)
 *
 * Loads binaries/linux64/MirsAlioth.so (dlopen) or binaries\win64\MirsAlioth.dll (LoadLibrary),
 * then flies 3 s with 10 ms communication steps: the drop from 0.5 m above the water with the
 * motors off (1 s), then one manoeuvre under water (2 s: a dive, then a yaw turn). It prints every medium change with the time the FMU located it at, then the final
 * state. The value references are those of modelDescription.xml (listed in docs/fmu.md).
 *
 * Options (after the folder):
 *   --trace        also print every communication point: t, the inputs of the step that ended
 *                  there (omega[1..4], beta) and the outputs x .. r, medium (%.17g)
 *   --save FILE K  after step K, write the FMU state (fmi2SerializeFMUstate) to FILE
 *   --load FILE    start from the FMU state in FILE (written by --save, on any platform)
 *                  instead of initialising, and fly on from its time to the end
 *   --delay S      the commands reach the vehicle S seconds late (delay_s, command_delay; the
 *                  FMU keeps their history, which an FMU state carries)
 */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

/* The library, and the address of one of its functions stored into a function pointer of any
 * type (fn, of size bytes): memcpy, as ISO C converts no object pointer to a function pointer. */
#if defined(_WIN32)
#include <windows.h>
#define LIBRARY "\\binaries\\win64\\MirsAlioth.dll"
typedef HMODULE Library;
static Library open_library(const char *path) { return LoadLibraryA(path); }
static void close_library(Library lib) { FreeLibrary(lib); }
static int load_symbol(Library lib, const char *name, void *fn, size_t size) {
    FARPROC p = GetProcAddress(lib, name);
    if (!p || size != sizeof p) return 1;
    memcpy(fn, &p, sizeof p);
    return 0;
}
#else
#include <dlfcn.h>
#define LIBRARY "/binaries/linux64/MirsAlioth.so"
typedef void *Library;
static Library open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void close_library(Library lib) { dlclose(lib); }
static int load_symbol(Library lib, const char *name, void *fn, size_t size) {
    void *p = dlsym(lib, name);
    if (!p || size != sizeof p) return 1;
    memcpy(fn, &p, sizeof p);
    return 0;
}
#endif

enum { VR_Z_START = 1403, VR_T_SWITCH = 1603, VR_MEDIUM = 1601, VR_DELAY_S = 75 };
static const fmi2ValueReference OUTPUTS[12] = {1101, 1102, 1103, 1104, 1105, 1106, 1107, 1108, 1109, 1110, 1111, 1112};
static const fmi2ValueReference INPUTS[5] = {1001, 1002, 1003, 1004, 1005}; /* omega[1..4], beta */
#define H 0.01
#define STEPS 300

/* The inputs of step k: motors off for 1 s (the drop), then under water a dive (the four
 * motors at 40 rad/s, the units tilted by -0.3 rad: thrust pushes down), and from 2 s a yaw
 * turn (motors 1 and 2 at 45 rad/s, 3 and 4 at 35 rad/s). */
static void schedule(int k, double u[5]) {
    const double t = k * H;
    int i;
    for (i = 0; i < 5; i++) u[i] = 0.0;
    if (t >= 1.0 - 1e-9) {
        for (i = 0; i < 4; i++) u[i] = 40.0;
        u[4] = -0.3;
    }
    if (t >= 2.0 - 1e-9) {
        u[0] = u[1] = 45.0;
        u[2] = u[3] = 35.0;
    }
}

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    va_list ap;
    (void)env;
    fprintf(stderr, "[%s %s %d] ", name, category, (int)status);
    va_start(ap, message);
    vfprintf(stderr, message, ap);
    va_end(ap);
    fputc('\n', stderr);
}

/* The GUID from modelDescription.xml (the master must pass it to fmi2Instantiate). */
static int read_guid(const char *dir, char *guid, size_t size) {
    char path[4096], text[4096];
    const char *p, *q;
    size_t n;
    FILE *f;
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    if (!(f = fopen(path, "r"))) return 1;
    n = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[n] = '\0';
    if (!(p = strstr(text, "guid=\"")) || !(q = strchr(p + 6, '"')) || (size_t)(q - p - 6) >= size) return 1;
    memcpy(guid, p + 6, (size_t)(q - p - 6));
    guid[q - p - 6] = '\0';
    return 0;
}

typedef struct {
    fmi2InstantiateTYPE *Instantiate;
    fmi2FreeInstanceTYPE *FreeInstance;
    fmi2SetupExperimentTYPE *SetupExperiment;
    fmi2EnterInitializationModeTYPE *EnterInitializationMode;
    fmi2ExitInitializationModeTYPE *ExitInitializationMode;
    fmi2SetRealTYPE *SetReal;
    fmi2GetRealTYPE *GetReal;
    fmi2GetIntegerTYPE *GetInteger;
    fmi2DoStepTYPE *DoStep;
    fmi2TerminateTYPE *Terminate;
    fmi2GetRealStatusTYPE *GetRealStatus;
    fmi2GetFMUstateTYPE *GetFMUstate;
    fmi2SetFMUstateTYPE *SetFMUstate;
    fmi2FreeFMUstateTYPE *FreeFMUstate;
    fmi2SerializedFMUstateSizeTYPE *SerializedFMUstateSize;
    fmi2SerializeFMUstateTYPE *SerializeFMUstate;
    fmi2DeSerializeFMUstateTYPE *DeSerializeFMUstate;
} Api;

#define LOAD(name) load_symbol(lib, "fmi2" #name, &api->name, sizeof api->name)

static int load_api(Library lib, Api *api) {
    return LOAD(Instantiate) || LOAD(FreeInstance) || LOAD(SetupExperiment) || LOAD(EnterInitializationMode) ||
           LOAD(ExitInitializationMode) || LOAD(SetReal) || LOAD(GetReal) || LOAD(GetInteger) || LOAD(DoStep) ||
           LOAD(Terminate) || LOAD(GetRealStatus) || LOAD(GetFMUstate) || LOAD(SetFMUstate) || LOAD(FreeFMUstate) ||
           LOAD(SerializedFMUstateSize) || LOAD(SerializeFMUstate) || LOAD(DeSerializeFMUstate);
}

/* Write the FMU state of c to path. */
static int save_state(const Api *api, fmi2Component c, const char *path) {
    fmi2FMUstate state = NULL;
    size_t size = 0;
    char *bytes;
    FILE *f;
    int bad;
    if (api->GetFMUstate(c, &state) != fmi2OK || api->SerializedFMUstateSize(c, state, &size) != fmi2OK) return 1;
    if (!(bytes = (char *)malloc(size))) return 1;
    bad = api->SerializeFMUstate(c, state, bytes, size) != fmi2OK || !(f = fopen(path, "wb"));
    if (!bad) {
        bad = fwrite(bytes, 1, size, f) != size;
        bad |= fclose(f) != 0;
    }
    free(bytes);
    return api->FreeFMUstate(c, &state) != fmi2OK || bad;
}

/* Restore c from the FMU state in path. */
static int load_state(const Api *api, fmi2Component c, const char *path) {
    fmi2FMUstate state = NULL;
    char bytes[1 << 16];
    size_t size;
    FILE *f = fopen(path, "rb");
    if (!f) return 1;
    size = fread(bytes, 1, sizeof bytes, f);
    fclose(f);
    if (api->DeSerializeFMUstate(c, bytes, size, &state) != fmi2OK) return 1;
    if (api->SetFMUstate(c, state) != fmi2OK) return 1;
    return api->FreeFMUstate(c, &state) != fmi2OK;
}

int main(int argc, char **argv) {
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    const fmi2ValueReference z_start = VR_Z_START, t_switch = VR_T_SWITCH, medium_vr = VR_MEDIUM, delay_vr = VR_DELAY_S;
    const char *save = NULL, *load = NULL;
    char path[4096], guid[128];
    double z0 = -0.5, delay = 0.0, y[12], u[5], ts = 0.0, t = 0.0;
    int medium = -1, last = -1, trace = 0, save_at = -1, k, k0 = 0, i;
    fmi2Component c;
    Library lib;
    Api api;
    if (argc < 2) {
        fprintf(stderr, "usage: %s <unzipped FMU folder> [--trace] [--save FILE K] [--load FILE] [--delay S]\n",
                argv[0]);
        return 2;
    }
    for (i = 2; i < argc; i++) {
        if (strcmp(argv[i], "--trace") == 0) {
            trace = 1;
        } else if (strcmp(argv[i], "--save") == 0 && i + 2 < argc) {
            save = argv[++i];
            save_at = atoi(argv[++i]);
        } else if (strcmp(argv[i], "--load") == 0 && i + 1 < argc) {
            load = argv[++i];
        } else if (strcmp(argv[i], "--delay") == 0 && i + 1 < argc) {
            delay = atof(argv[++i]);
        } else {
            fprintf(stderr, "unknown or incomplete option %s\n", argv[i]);
            return 2;
        }
    }
    snprintf(path, sizeof path, "%s%s", argv[1], LIBRARY);
    if (!(lib = open_library(path)) || read_guid(argv[1], guid, sizeof guid)) {
        fprintf(stderr, "cannot load %s or read its GUID\n", path);
        return 1;
    }
    if (load_api(lib, &api)) {
        fprintf(stderr, "missing fmi2 function\n");
        return 1;
    }
    c = api.Instantiate("flight", fmi2CoSimulation, guid, NULL, &cb, fmi2False, fmi2False);
    if (!c) return 1;
    if (load) {
        if (load_state(&api, c, load) || api.GetRealStatus(c, fmi2LastSuccessfulTime, &t) != fmi2OK) {
            fprintf(stderr, "cannot restore the FMU state in %s\n", load);
            return 1;
        }
        k0 = (int)(t / H + 0.5);
    } else if (api.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, STEPS * H) != fmi2OK ||
               api.SetReal(c, &z_start, 1, &z0) != fmi2OK ||
               (delay != 0.0 && api.SetReal(c, &delay_vr, 1, &delay) != fmi2OK) ||
               api.EnterInitializationMode(c) != fmi2OK || api.ExitInitializationMode(c) != fmi2OK) {
        return 1;
    }
    for (k = k0; k < STEPS; k++) {
        schedule(k, u);
        if (api.SetReal(c, INPUTS, 5, u) != fmi2OK || api.DoStep(c, k * H, H, fmi2True) != fmi2OK) return 1;
        t = (k + 1) * H;
        if (api.GetReal(c, OUTPUTS, 12, y) != fmi2OK || api.GetReal(c, &t_switch, 1, &ts) != fmi2OK ||
            api.GetInteger(c, &medium_vr, 1, &medium) != fmi2OK)
            return 1;
        if (medium != last && last >= 0) printf("medium %d -> %d at t = %.9f s (step ending %.2f s)\n", last, medium, ts, t);
        last = medium;
        if (trace) {
            printf("trace %.17g", t);
            for (i = 0; i < 5; i++) printf(" %.17g", u[i]);
            for (i = 0; i < 12; i++) printf(" %.17g", y[i]);
            printf(" %d\n", medium);
        }
        if (save && k + 1 == save_at && save_state(&api, c, save)) {
            fprintf(stderr, "cannot write the FMU state to %s\n", save);
            return 1;
        }
    }
    printf("t = %.2f s: z = %.6f m, w = %.6f m/s, psi = %.6f rad, medium %d\n", t, y[2], y[8], y[5], medium);
    api.Terminate(c);
    api.FreeInstance(c);
    close_library(lib);
    return 0;
}
