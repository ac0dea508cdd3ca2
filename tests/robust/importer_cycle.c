/* A C importer run under valgrind (issue 6, item 2).
 *
 *   importer_cycle SO RESOURCE_URI GUID CYCLES VR_T_R VR_Y_TIP VR_M0_1
 *
 * Each cycle, in one process: dlopen -> fmi2Instantiate (with a printf-style logger) ->
 * parameters -> setup, initialise -> steps -> fmi2GetFMUstate -> more steps -> fmi2SetFMUstate
 * (the restored run must repeat the same y_tip bit for bit) -> serialize, free, deserialize,
 * set, step again (same result) -> a few refused calls (wrong state, garbage state bytes: the
 * error paths log and must not leak) -> fmi2Reset -> initialise and step again (the same result
 * as the first run) -> terminate -> free the states and the instance -> dlclose.
 * Exits non-zero on any failure; valgrind's --error-exitcode catches memory errors and
 * definite leaks. */
#define _GNU_SOURCE
#include "fmi2_min.h"
#include "logger.c"
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FAIL(...) do { fprintf(stderr, "importer_cycle: " __VA_ARGS__); fputc('\n', stderr); \
                       fprintf(stderr, "log:\n%s\n", sink.text); exit(1); } while (0)
#define OKAY(call) do { fmi2Status s_ = (call); if (s_ > fmi2Warning) FAIL("%s -> %d", #call, s_); } while (0)
#define REFUSED(call) do { fmi2Status s_ = (call); if (s_ != fmi2Error) FAIL("%s -> %d, expected fmi2Error", #call, s_); } while (0)

static robust_sink sink = {ROBUST_SINK_MAGIC, 0, 0, 0, 0, {0}};

static void *sym(void *h, const char *name) {
    void *p = dlsym(h, name);
    if (!p) FAIL("missing symbol %s: %s", name, dlerror());
    return p;
}
#define F(name) ((name##TYPE *)sym(h, #name))

static double run_steps(void *h, fmi2Component c, double t0, int n, fmi2ValueReference vr_y) {
    double y = 0.0, t = t0;
    int k;
    for (k = 0; k < n; k++, t = t0 + (k * 1e-3))
        OKAY(F(fmi2DoStep)(c, t, 1e-3, 0));
    OKAY(F(fmi2GetReal)(c, &vr_y, 1, &y));
    return y;
}

int main(int argc, char **argv) {
    const char *so, *uri, *guid;
    int cycles, k;
    fmi2ValueReference vr_t_r, vr_y, vr_m0;
    if (argc != 8) { fprintf(stderr, "usage: importer_cycle SO URI GUID CYCLES VR_T_R VR_Y_TIP VR_M0_1\n"); return 2; }
    so = argv[1]; uri = argv[2]; guid = argv[3]; cycles = atoi(argv[4]);
    vr_t_r = (fmi2ValueReference)strtoul(argv[5], NULL, 10);
    vr_y = (fmi2ValueReference)strtoul(argv[6], NULL, 10);
    vr_m0 = (fmi2ValueReference)strtoul(argv[7], NULL, 10);
    for (k = 0; k < cycles; k++) {
        void *h = dlopen(so, RTLD_NOW | RTLD_LOCAL);
        fmi2CallbackFunctions cb = {(fmi2CallbackLogger)robust_logger, calloc, free, NULL, &sink};
        fmi2Component c;
        fmi2FMUstate s1 = NULL, s2 = NULL, junk = NULL;
        double y_a, y_b, y_c, y_d, t_r = 2.0, m0 = 2.5;
        size_t size = 0, f;
        char *bytes;
        const char garbage[] = "not a state %s%n";
        const fmi2String cats[] = {"logAll"};
        if (!h) FAIL("dlopen: %s", dlerror());
        for (f = 0; f < FMI2_ALL_FUNCTIONS; f++) sym(h, fmi2_all_functions[f]);
        c = F(fmi2Instantiate)("importer %s", fmi2CoSimulation, guid, uri, &cb, 0, 1);
        if (!c) FAIL("fmi2Instantiate returned NULL");
        OKAY(F(fmi2SetDebugLogging)(c, 1, 1, cats));
        OKAY(F(fmi2SetReal)(c, &vr_m0, 1, &m0));
        OKAY(F(fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0));
        OKAY(F(fmi2EnterInitializationMode)(c));
        OKAY(F(fmi2ExitInitializationMode)(c));
        OKAY(F(fmi2SetReal)(c, &vr_t_r, 1, &t_r));
        y_a = run_steps(h, c, 0.0, 50, vr_y);
        OKAY(F(fmi2GetFMUstate)(c, &s1));
        y_b = run_steps(h, c, 0.05, 50, vr_y);
        OKAY(F(fmi2SetFMUstate)(c, s1));
        if (run_steps(h, c, 0.05, 50, vr_y) != y_b) FAIL("the restored state does not repeat the run");
        OKAY(F(fmi2SerializedFMUstateSize)(c, s1, &size));
        bytes = malloc(size);
        OKAY(F(fmi2SerializeFMUstate)(c, s1, bytes, size));
        OKAY(F(fmi2FreeFMUstate)(c, &s1));
        OKAY(F(fmi2DeSerializeFMUstate)(c, bytes, size, &s2));
        OKAY(F(fmi2GetFMUstate)(c, &s2)); /* reuse of an existing state */
        OKAY(F(fmi2DeSerializeFMUstate)(c, bytes, size, &s2));
        free(bytes);
        OKAY(F(fmi2SetFMUstate)(c, s2));
        if (run_steps(h, c, 0.05, 50, vr_y) != y_b) FAIL("the deserialized state does not repeat the run");
        /* error paths: they log (through vsnprintf) and must neither crash nor leak */
        REFUSED(F(fmi2DeSerializeFMUstate)(c, garbage, sizeof garbage, &junk));
        REFUSED(F(fmi2EnterInitializationMode)(c));
        OKAY(F(fmi2Reset)(c));
        OKAY(F(fmi2SetReal)(c, &vr_m0, 1, &m0));
        OKAY(F(fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0));
        OKAY(F(fmi2EnterInitializationMode)(c));
        OKAY(F(fmi2ExitInitializationMode)(c));
        OKAY(F(fmi2SetReal)(c, &vr_t_r, 1, &t_r));
        y_c = run_steps(h, c, 0.0, 50, vr_y);
        if (y_c != y_a) FAIL("after fmi2Reset the run differs: %.17g vs %.17g", y_c, y_a);
        y_d = run_steps(h, c, 0.05, 50, vr_y);
        if (y_d != y_b) FAIL("after fmi2Reset the run differs: %.17g vs %.17g", y_d, y_b);
        OKAY(F(fmi2Terminate)(c));
        OKAY(F(fmi2FreeFMUstate)(c, &s2));
        OKAY(F(fmi2FreeFMUstate)(c, &junk)); /* NULL: ignored */
        F(fmi2FreeInstance)(c);
        if (dlclose(h)) FAIL("dlclose: %s", dlerror());
        sink.len = 0;
        sink.text[0] = 0;
    }
    printf("importer_cycle: %d cycles, %lu messages logged\n", cycles, sink.count);
    return 0;
}
