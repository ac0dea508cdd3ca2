/*
 * A minimal FMI 2.0 Co-Simulation importer: loads binaries/linux64/<modelIdentifier>.so from
 * an unpacked FMU with dlopen, as a simulation tool does, and runs the paper's impact rig
 * through the standard API only:
 *
 *   instantiate -> setup experiment -> set impactor -> enter/exit initialization ->
 *   100 doSteps of 5 ms, saving the FMU state after 50 (mid-impact) -> set that state and replay 50..100 ->
 *   serialize the state, deserialize it into a new one, set it and replay again ->
 *   a refused doStep (negative step size, logged) -> reset -> initialize again, one step ->
 *   terminate -> free -> unload; then load, instantiate, free and unload three more times.
 *
 * The logger is a real C-variadic function that formats the FMU's printf-style message with
 * vsnprintf, as FMPy's does. Value references and the GUID are read from modelDescription.xml.
 *
 * Usage: fmi_importer <unpacked FMU directory>
 * Output: "key value" lines checked by tests/c_programs.rs; "log ..." lines echo the FMU's log.
 * Exit status 0 only if every call behaved as the standard requires. Clean under valgrind.
 */
#define _XOPEN_SOURCE 700 /* realpath, dlopen */

#include "fmi2FunctionTypes.h"

#include <dlfcn.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- the FMU's functions, loaded by name with their official types ---- */
#define FMI2_CS_FUNCTIONS(X)                                                                     \
    X(GetTypesPlatform) X(GetVersion) X(SetDebugLogging) X(Instantiate) X(FreeInstance)          \
    X(SetupExperiment) X(EnterInitializationMode) X(ExitInitializationMode) X(Terminate)         \
    X(Reset) X(GetReal) X(GetInteger) X(GetBoolean) X(GetString) X(SetReal) X(SetInteger)        \
    X(SetBoolean) X(SetString) X(GetFMUstate) X(SetFMUstate) X(FreeFMUstate)                     \
    X(SerializedFMUstateSize) X(SerializeFMUstate) X(DeSerializeFMUstate)                        \
    X(GetDirectionalDerivative) X(SetRealInputDerivatives) X(GetRealOutputDerivatives)           \
    X(DoStep) X(CancelStep) X(GetStatus) X(GetRealStatus) X(GetIntegerStatus)                    \
    X(GetBooleanStatus) X(GetStringStatus)

typedef struct {
#define FIELD(f) fmi2##f##TYPE *f;
    FMI2_CS_FUNCTIONS(FIELD)
#undef FIELD
} Fmu;

/* dlsym returns void*; POSIX guarantees it converts to a function pointer */
static int load(void *lib, Fmu *fmu)
{
    int missing = 0;
#define LOAD(f)                                                                                  \
    *(void **)(&fmu->f) = dlsym(lib, "fmi2" #f);                                                 \
    if (fmu->f == NULL) {                                                                        \
        printf("FAIL missing symbol fmi2" #f "\n");                                             \
        missing++;                                                                               \
    }
    FMI2_CS_FUNCTIONS(LOAD)
#undef LOAD
    return missing;
}

/* ---- the logger ---- */
typedef struct {
    int messages;
    int errors; /* messages with status Discard, Error or Fatal */
} LogCounts;

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    static const char *const names[] = {"OK", "Warning", "Discard", "Error", "Fatal", "Pending"};
    char text[2048];
    va_list args;
    va_start(args, message);
    vsnprintf(text, sizeof text, message ? message : "(null)", args);
    va_end(args);
    LogCounts *counts = env;
    counts->messages++;
    if (status >= fmi2Discard) {
        counts->errors++;
    }
    printf("log [%s] %s %s: %s\n", (unsigned)status <= fmi2Pending ? names[status] : "?",
           instance ? instance : "(null)", category ? category : "(null)", text);
}

/* ---- a minimal modelDescription.xml reader ---- */
static char *read_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        return NULL;
    }
    char *text = NULL;
    if (fseek(f, 0, SEEK_END) == 0) {
        long size = ftell(f);
        if (size >= 0 && fseek(f, 0, SEEK_SET) == 0 && (text = malloc((size_t)size + 1))) {
            size_t got = fread(text, 1, (size_t)size, f);
            text[got] = '\0';
        }
    }
    fclose(f);
    return text;
}

/* Copies the value of attribute `attr` of the element starting at or before `at` (searching
 * forward to the element's '>') into `out`; returns 0 if absent. */
static int attribute(const char *at, const char *attr, char *out, size_t len)
{
    char key[64];
    snprintf(key, sizeof key, " %s=\"", attr);
    const char *end = strchr(at, '>');
    const char *p = strstr(at, key);
    if (p == NULL || (end != NULL && p > end)) {
        return 0;
    }
    p += strlen(key);
    const char *q = strchr(p, '"');
    if (q == NULL || (size_t)(q - p) >= len) {
        return 0;
    }
    memcpy(out, p, (size_t)(q - p));
    out[q - p] = '\0';
    return 1;
}

/* The value reference of the variable `name`, or UINT_MAX. */
static fmi2ValueReference value_reference(const char *xml, const char *name)
{
    char key[128], vr[32];
    snprintf(key, sizeof key, "name=\"%s\"", name);
    const char *p = strstr(xml, key);
    if (p == NULL) {
        return UINT_MAX;
    }
    while (p > xml && *p != '<') {
        p--;
    }
    return attribute(p, "valueReference", vr, sizeof vr) ? (fmi2ValueReference)strtoul(vr, NULL, 10)
                                                         : UINT_MAX;
}

/* ---- checks ---- */
static int failures = 0;

static void expect_ok(fmi2Status status, const char *what)
{
    if (status != fmi2OK) {
        printf("FAIL %s returned status %d\n", what, (int)status);
        failures++;
    }
}

#define STEPS 100
#define SAVE_AFTER 50
static const double h = 5e-3; /* 100 steps: 0.5 s, the impact at 0.225 s included */

/* Steps k = from .. to-1 (from t = k h to (k+1) h), returning y_tip at the end; records y_tip
 * and F_d after each step when the arrays are given. */
static double run_steps(const Fmu *fmu, fmi2Component c, int from, int to,
                        fmi2ValueReference vr[2], double y_tip[], double f_d[])
{
    fmi2Real out[2] = {NAN, NAN};
    for (int k = from; k < to; k++) {
        expect_ok(fmu->DoStep(c, k * h, h, fmi2False), "fmi2DoStep");
        expect_ok(fmu->GetReal(c, vr, 2, out), "fmi2GetReal");
        if (y_tip != NULL) {
            y_tip[k] = out[0];
            f_d[k] = out[1];
        }
    }
    return out[0];
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: fmi_importer <unpacked FMU directory>\n");
        return 2;
    }
    char dir[PATH_MAX], path[PATH_MAX + 256], resources[PATH_MAX + 64];
    if (realpath(argv[1], dir) == NULL) {
        fprintf(stderr, "fmi_importer: no directory %s\n", argv[1]);
        return 2;
    }
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    char *xml = read_file(path);
    char guid[128], id[128];
    const char *cs = xml ? strstr(xml, "<CoSimulation") : NULL;
    const char *root = xml ? strstr(xml, "<fmiModelDescription") : NULL;
    if (cs == NULL || root == NULL || !attribute(root, "guid", guid, sizeof guid) ||
        !attribute(cs, "modelIdentifier", id, sizeof id)) {
        fprintf(stderr, "fmi_importer: cannot read the GUID and modelIdentifier of %s\n", path);
        free(xml);
        return 2;
    }
    fmi2ValueReference vr_out[2] = {value_reference(xml, "y_tip"), value_reference(xml, "F_d")};
    fmi2ValueReference vr_impactor = value_reference(xml, "impactor");
    free(xml);
    if (vr_out[0] == UINT_MAX || vr_out[1] == UINT_MAX || vr_impactor == UINT_MAX) {
        fprintf(stderr, "fmi_importer: y_tip, F_d or impactor not in the model description\n");
        return 2;
    }
    printf("guid %s\n", guid);
    printf("vr_y_tip %u\n", vr_out[0]);

    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", dir, id);
    snprintf(resources, sizeof resources, "file://%s/resources", dir);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (lib == NULL) {
        fprintf(stderr, "fmi_importer: dlopen: %s\n", dlerror());
        return 2;
    }
    Fmu fmu;
    int missing = load(lib, &fmu);
    printf("symbols %d\n", 34 - missing);
    if (missing) {
        dlclose(lib);
        return 1;
    }
    printf("version %s\n", fmu.GetVersion());
    printf("types_platform %s\n", fmu.GetTypesPlatform());

    LogCounts counts = {0, 0};
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, &counts};
    fmi2Component c = fmu.Instantiate("importer", fmi2CoSimulation, guid, resources, &callbacks,
                                      fmi2False, fmi2True);
    if (c == NULL) {
        printf("FAIL fmi2Instantiate returned NULL\n");
        dlclose(lib);
        return 1;
    }
    expect_ok(fmu.SetDebugLogging(c, fmi2True, 0, NULL), "fmi2SetDebugLogging");
    expect_ok(fmu.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, 1.0), "fmi2SetupExperiment");
    fmi2Boolean on = fmi2True;
    expect_ok(fmu.SetBoolean(c, &vr_impactor, 1, &on), "fmi2SetBoolean(impactor)");
    expect_ok(fmu.EnterInitializationMode(c), "fmi2EnterInitializationMode");
    expect_ok(fmu.ExitInitializationMode(c), "fmi2ExitInitializationMode");

    double y_tip[STEPS], f_d[STEPS];
    fmi2Real out[2];
    expect_ok(fmu.GetReal(c, vr_out, 2, out), "fmi2GetReal(initial)");
    printf("y_tip_0 %.17g\n", out[0]);
    run_steps(&fmu, c, 0, SAVE_AFTER, vr_out, y_tip, f_d);
    fmi2FMUstate saved = NULL, copy = NULL;
    expect_ok(fmu.GetFMUstate(c, &saved), "fmi2GetFMUstate");
    run_steps(&fmu, c, SAVE_AFTER, STEPS, vr_out, y_tip, f_d);

    double peak = 0.0, t_peak = 0.0, y_min = INFINITY;
    for (int k = 0; k < STEPS; k++) {
        if (f_d[k] > peak) {
            peak = f_d[k];
            t_peak = (k + 1) * h;
        }
        if (y_tip[k] < y_min) {
            y_min = y_tip[k];
        }
    }
    fmi2Real t_now = NAN;
    expect_ok(fmu.GetRealStatus(c, fmi2LastSuccessfulTime, &t_now), "fmi2GetRealStatus");
    printf("t_end %.17g\n", t_now);
    printf("y_tip_1 %.17g\n", y_tip[0]);
    printf("y_tip_100 %.17g\n", y_tip[STEPS - 1]);
    printf("peak_F_d %.17g\n", peak);
    printf("t_peak %.17g\n", t_peak);
    printf("min_y_tip %.17g\n", y_min);

    /* back to the saved state, replay */
    expect_ok(fmu.SetFMUstate(c, saved), "fmi2SetFMUstate");
    printf("y_tip_100_replayed %.17g\n", run_steps(&fmu, c, SAVE_AFTER, STEPS, vr_out, NULL, NULL));

    /* serialize, deserialize into a new state, set it, replay */
    size_t size = 0;
    expect_ok(fmu.SerializedFMUstateSize(c, saved, &size), "fmi2SerializedFMUstateSize");
    printf("state_bytes %zu\n", size);
    fmi2Byte *bytes = size ? malloc(size) : NULL;
    if (bytes != NULL) {
        expect_ok(fmu.SerializeFMUstate(c, saved, bytes, size), "fmi2SerializeFMUstate");
        expect_ok(fmu.DeSerializeFMUstate(c, bytes, size, &copy), "fmi2DeSerializeFMUstate");
        free(bytes);
        expect_ok(fmu.SetFMUstate(c, copy), "fmi2SetFMUstate(deserialized)");
        printf("y_tip_100_deserialized %.17g\n",
               run_steps(&fmu, c, SAVE_AFTER, STEPS, vr_out, NULL, NULL));
    } else {
        printf("FAIL no serialized state\n");
        failures++;
    }
    expect_ok(fmu.FreeFMUstate(c, &saved), "fmi2FreeFMUstate");
    expect_ok(fmu.FreeFMUstate(c, &copy), "fmi2FreeFMUstate(deserialized)");
    if (saved != NULL || copy != NULL) {
        printf("FAIL fmi2FreeFMUstate did not set the state to NULL\n");
        failures++;
    }

    /* a refused call: the step size must be > 0; the FMU says why through the logger */
    int errors_before = counts.errors;
    fmi2Status bad = fmu.DoStep(c, STEPS * h, -h, fmi2True);
    printf("bad_step_status %d\n", (int)bad);
    printf("bad_step_logged %d\n", counts.errors > errors_before);

    /* reset: a fresh instance again; one step reproduces the first run's first step */
    expect_ok(fmu.Reset(c), "fmi2Reset");
    expect_ok(fmu.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "fmi2SetupExperiment");
    expect_ok(fmu.SetBoolean(c, &vr_impactor, 1, &on), "fmi2SetBoolean(impactor)");
    expect_ok(fmu.EnterInitializationMode(c), "fmi2EnterInitializationMode");
    expect_ok(fmu.ExitInitializationMode(c), "fmi2ExitInitializationMode");
    expect_ok(fmu.DoStep(c, 0.0, h, fmi2True), "fmi2DoStep");
    expect_ok(fmu.GetReal(c, vr_out, 2, out), "fmi2GetReal");
    printf("y_tip_1_after_reset %.17g\n", out[0]);
    expect_ok(fmu.Terminate(c), "fmi2Terminate");
    fmu.FreeInstance(c);
    dlclose(lib);

    /* load, instantiate, free, unload again: importers such as FMPy unload on free */
    int reloads = 0;
    for (int r = 0; r < 3; r++) {
        void *again = dlopen(path, RTLD_NOW | RTLD_LOCAL);
        Fmu f2;
        if (again == NULL || load(again, &f2) != 0) {
            printf("FAIL reload %d\n", r);
            failures++;
            if (again) {
                dlclose(again);
            }
            continue;
        }
        fmi2Component c2 = f2.Instantiate("reload", fmi2CoSimulation, guid, resources,
                                          &callbacks, fmi2False, fmi2False);
        if (c2 != NULL) {
            reloads++;
            f2.FreeInstance(c2);
        }
        dlclose(again);
    }
    printf("reloads %d\n", reloads);
    printf("log_messages %d\n", counts.messages);
    printf("failures %d\n", failures);
    return failures == 0 ? 0 : 1;
}
