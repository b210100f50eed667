/* master.c: a minimal FMI 2.0 co-simulation master for MirsAlioth.fmu.
 *
 * Build (Linux):  unzip MirsAlioth.fmu -d MirsAlioth
 *                 gcc -std=c99 -IMirsAlioth/sources master.c -o master -ldl
 * Run:            ./master MirsAlioth
 *
 * Loads binaries/linux64/MirsAlioth.so, drops the vehicle from 0.5 m above the water with the
 * motors off (the default inputs), steps 2 s with 10 ms communication steps, prints every
 * medium change and the time the FMU located it at, then the final depth. The value
 * references are those of modelDescription.xml (listed in docs/fmu.md).
 */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

enum { VR_Z_START = 1403, VR_Z = 1103, VR_W = 1109, VR_T_SWITCH = 1603, VR_MEDIUM = 1601 };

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

#define LOAD(name) (*(void **)(&name) = dlsym(lib, "fmi2" #name)) == NULL

int main(int argc, char **argv) {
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
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    const fmi2ValueReference z_start = VR_Z_START, outputs[3] = {VR_Z, VR_W, VR_T_SWITCH}, medium_vr = VR_MEDIUM;
    char path[4096], guid[128];
    double z0 = -0.5, y[3], t = 0.0, h = 0.01;
    int medium = -1, last = -1, k;
    fmi2Component c;
    void *lib;
    if (argc < 2) {
        fprintf(stderr, "usage: %s <unzipped FMU folder>\n", argv[0]);
        return 2;
    }
    snprintf(path, sizeof path, "%s/binaries/linux64/MirsAlioth.so", argv[1]);
    if (!(lib = dlopen(path, RTLD_NOW | RTLD_LOCAL)) || read_guid(argv[1], guid, sizeof guid)) {
        fprintf(stderr, "cannot load %s or read its GUID\n", path);
        return 1;
    }
    if (LOAD(Instantiate) || LOAD(FreeInstance) || LOAD(SetupExperiment) || LOAD(EnterInitializationMode) ||
        LOAD(ExitInitializationMode) || LOAD(SetReal) || LOAD(GetReal) || LOAD(GetInteger) || LOAD(DoStep) ||
        LOAD(Terminate)) {
        fprintf(stderr, "missing fmi2 function\n");
        return 1;
    }
    c = Instantiate("drop", fmi2CoSimulation, guid, NULL, &cb, fmi2False, fmi2False);
    if (!c || SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, 2.0) != fmi2OK ||
        SetReal(c, &z_start, 1, &z0) != fmi2OK || EnterInitializationMode(c) != fmi2OK ||
        ExitInitializationMode(c) != fmi2OK)
        return 1;
    for (k = 0; k < 200; k++) {
        if (DoStep(c, t, h, fmi2True) != fmi2OK) return 1;
        t = (k + 1) * h;
        if (GetReal(c, outputs, 3, y) != fmi2OK || GetInteger(c, &medium_vr, 1, &medium) != fmi2OK) return 1;
        if (medium != last && last >= 0) printf("medium %d -> %d at t = %.9f s (step ending %.2f s)\n", last, medium, y[2], t);
        last = medium;
    }
    printf("t = %.2f s: z = %.6f m, w = %.6f m/s, medium %d\n", t, y[0], y[1], medium);
    Terminate(c);
    FreeInstance(c);
    dlclose(lib);
    return 0;
}
