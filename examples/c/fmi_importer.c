/*
 * A minimal FMI 2.0 Co-Simulation importer: loads binaries/linux64/<modelIdentifier>.so (on
 * Windows binaries/win64/<modelIdentifier>.dll) from an unpacked FMU with dlopen (LoadLibrary),
 * as a simulation tool does, and runs the paper's impact rig through the standard API only:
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
 * Usage: fmi_importer [--trace] [--resources URI] <unpacked FMU directory>
 *   --trace          the paper rig as the demonstration runs it: 1000 steps of 1 ms (1 s),
 *                    state saved after 500, and every output variable after every step of the
 *                    run, the replay and the deserialized replay printed as "trace", "replay",
 *                    "deser" lines of the outputs' IEEE-754 bits in hex (compared bit for bit
 *                    between platforms by tests/wine.rs)
 *   --resources URI  fmuResourceLocation to pass (default: file URI of <dir>/resources,
 *                    percent-encoded); if fmi2Instantiate returns NULL, prints
 *                    "instantiate NULL" and exits with status 3
 * Output: "key value" lines checked by tests/c_fmi.rs; "log ..." lines echo the FMU's log.
 * Exit status 0 only if every call behaved as the standard requires. Clean under valgrind.
 * Builds with the system compiler and, for Windows, with MinGW-w64 (x86_64-w64-mingw32-gcc).
 */
#define _XOPEN_SOURCE 700 /* realpath, dlopen */

#include "fmi2_importer.h"

#include <math.h>
#include <stdint.h>

/* The IEEE-754 bits of x, for exact comparisons across platforms and C libraries. */
static unsigned long long bits(double x)
{
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    return (unsigned long long)u;
}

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

FMI2_FUNCTION_TABLE(FMI2_CS_FUNCTIONS)

/* ---- checks ---- */
static int failures = 0;

static void expect_ok(fmi2Status status, const char *what)
{
    if (status != fmi2OK) {
        printf("FAIL %s returned status %d\n", what, (int)status);
        failures++;
    }
}

/* The run: 100 steps of 5 ms (0.5 s, the impact at 0.225 s included), the state saved after
 * 50; with --trace the demonstration's 1000 steps of 1 ms, saved after 500. */
static int steps = 100, save_after = 50;
static double h = 5e-3;

/* Every output variable (causality="output", Real), read after every step with --trace. */
#define MAX_OUTPUTS 4096
static fmi2ValueReference trace_vr[MAX_OUTPUTS];
static size_t n_trace = 0;

/* Prints "<label> k bits..." of every Real output after step k. */
static void trace_outputs(const Fmu *fmu, fmi2Component c, const char *label, int k)
{
    static fmi2Real v[MAX_OUTPUTS];
    expect_ok(fmu->GetReal(c, trace_vr, n_trace, v), "fmi2GetReal(outputs)");
    printf("%s %d", label, k);
    for (size_t i = 0; i < n_trace; i++) {
        printf(" %016llx", bits(v[i]));
    }
    printf("\n");
}

/* Steps k = from .. to-1 (from t = k h to (k+1) h), returning y_tip at the end; records y_tip
 * and F_d after each step when the arrays are given, and traces every output under `label`
 * when it is not NULL. */
static double run_steps(const Fmu *fmu, fmi2Component c, int from, int to,
                        fmi2ValueReference vr[2], double y_tip[], double f_d[], const char *label)
{
    fmi2Real out[2] = {NAN, NAN};
    for (int k = from; k < to; k++) {
        expect_ok(fmu->DoStep(c, k * h, h, fmi2False), "fmi2DoStep");
        expect_ok(fmu->GetReal(c, vr, 2, out), "fmi2GetReal");
        if (y_tip != NULL) {
            y_tip[k] = out[0];
            f_d[k] = out[1];
        }
        if (label != NULL) {
            trace_outputs(fmu, c, label, k + 1);
        }
    }
    return out[0];
}

/* Collects the value references of the Real outputs of the model description. */
static void find_outputs(const char *xml)
{
    const char *p = xml;
    while ((p = strstr(p, "<ScalarVariable")) != NULL && n_trace < MAX_OUTPUTS) {
        char causality[32], vr[32];
        const char *body = strchr(p, '>');
        if (body != NULL && attribute(p, "causality", causality, sizeof causality) &&
            strcmp(causality, "output") == 0 && strncmp(body + 1 + strspn(body + 1, " \r\n\t"), "<Real", 5) == 0 &&
            attribute(p, "valueReference", vr, sizeof vr)) {
            trace_vr[n_trace++] = (fmi2ValueReference)strtoul(vr, NULL, 10);
        }
        p++;
    }
}

int main(int argc, char **argv)
{
    int trace = 0;
    const char *resource_arg = NULL;
    int a = 1;
    for (; a < argc - 1; a++) {
        if (strcmp(argv[a], "--trace") == 0) {
            trace = 1;
        } else if (strcmp(argv[a], "--resources") == 0 && a + 1 < argc - 1) {
            resource_arg = argv[++a];
        } else {
            break;
        }
    }
    if (a != argc - 1) {
        fprintf(stderr, "usage: fmi_importer [--trace] [--resources URI] <unpacked FMU directory>\n");
        return 2;
    }
    if (trace) {
        steps = 1000;
        save_after = 500;
        h = 1e-3;
    }
    char dir[PATH_LEN], path[PATH_LEN + 256], resources[3 * PATH_LEN + 64];
    if (!absolute_path(argv[a], dir)) {
        fprintf(stderr, "fmi_importer: no directory %s\n", argv[a]);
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
    find_outputs(xml);
    free(xml);
    if (vr_out[0] == UINT_MAX || vr_out[1] == UINT_MAX || vr_impactor == UINT_MAX) {
        fprintf(stderr, "fmi_importer: y_tip, F_d or impactor not in the model description\n");
        return 2;
    }
    printf("guid %s\n", guid);
    printf("vr_y_tip %u\n", vr_out[0]);
    printf("outputs %u\n", (unsigned)n_trace);

    snprintf(path, sizeof path, "%s/binaries/" PLATFORM_DIR "/%s" LIBRARY_SUFFIX, dir, id);
    if (resource_arg != NULL) {
        snprintf(resources, sizeof resources, "%s", resource_arg);
    } else {
        char res_dir[PATH_LEN + 16];
        snprintf(res_dir, sizeof res_dir, "%s/resources", dir);
        file_uri(res_dir, resources, sizeof resources);
    }
    printf("resources %s\n", resources);
    Library lib = library_open(path);
    if (lib == NULL) {
        fprintf(stderr, "fmi_importer: cannot load %s: %s\n", path, library_error());
        return 2;
    }
    Fmu fmu;
    int missing = load(lib, &fmu);
    printf("symbols %d\n", 34 - missing);
    if (missing) {
        library_close(lib);
        return 1;
    }
    printf("version %s\n", fmu.GetVersion());
    printf("types_platform %s\n", fmu.GetTypesPlatform());

    LogCounts counts = {0, 0};
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, &counts};
    fmi2Component c = fmu.Instantiate("importer", fmi2CoSimulation, guid, resources, &callbacks,
                                      fmi2False, fmi2True);
    if (c == NULL) {
        printf("instantiate NULL\n");
        printf("log_errors %d\n", counts.errors);
        library_close(lib);
        return 3;
    }
    expect_ok(fmu.SetDebugLogging(c, fmi2True, 0, NULL), "fmi2SetDebugLogging");
    expect_ok(fmu.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, steps * h), "fmi2SetupExperiment");
    fmi2Boolean on = fmi2True;
    expect_ok(fmu.SetBoolean(c, &vr_impactor, 1, &on), "fmi2SetBoolean(impactor)");
    expect_ok(fmu.EnterInitializationMode(c), "fmi2EnterInitializationMode");
    expect_ok(fmu.ExitInitializationMode(c), "fmi2ExitInitializationMode");

    double *y_tip = calloc((size_t)steps, sizeof *y_tip), *f_d = calloc((size_t)steps, sizeof *f_d);
    if (y_tip == NULL || f_d == NULL) {
        fprintf(stderr, "fmi_importer: out of memory\n");
        return 2;
    }
    fmi2Real out[2];
    expect_ok(fmu.GetReal(c, vr_out, 2, out), "fmi2GetReal(initial)");
    printf("y_tip_0 %.17g\n", out[0]);
    if (trace) {
        trace_outputs(&fmu, c, "trace", 0);
    }
    run_steps(&fmu, c, 0, save_after, vr_out, y_tip, f_d, trace ? "trace" : NULL);
    fmi2FMUstate saved = NULL, copy = NULL;
    expect_ok(fmu.GetFMUstate(c, &saved), "fmi2GetFMUstate");
    run_steps(&fmu, c, save_after, steps, vr_out, y_tip, f_d, trace ? "trace" : NULL);

    double peak = 0.0, t_peak = 0.0, y_min = INFINITY;
    for (int k = 0; k < steps; k++) {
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
    printf("y_tip_100 %.17g\n", y_tip[steps - 1]);
    printf("peak_F_d %.17g\n", peak);
    printf("t_peak %.17g\n", t_peak);
    printf("min_y_tip %.17g\n", y_min);

    /* back to the saved state, replay */
    expect_ok(fmu.SetFMUstate(c, saved), "fmi2SetFMUstate");
    printf("y_tip_100_replayed %.17g\n",
           run_steps(&fmu, c, save_after, steps, vr_out, NULL, NULL, trace ? "replay" : NULL));

    /* serialize, deserialize into a new state, set it, replay */
    size_t size = 0;
    expect_ok(fmu.SerializedFMUstateSize(c, saved, &size), "fmi2SerializedFMUstateSize");
    printf("state_bytes %lu\n", (unsigned long)size);
    fmi2Byte *bytes = size ? malloc(size) : NULL;
    if (bytes != NULL) {
        expect_ok(fmu.SerializeFMUstate(c, saved, bytes, size), "fmi2SerializeFMUstate");
        if (trace) {
            /* the serialized state itself, byte for byte */
            printf("state_hex ");
            for (size_t i = 0; i < size; i++) {
                printf("%02x", (unsigned)(unsigned char)bytes[i]);
            }
            printf("\n");
        }
        expect_ok(fmu.DeSerializeFMUstate(c, bytes, size, &copy), "fmi2DeSerializeFMUstate");
        free(bytes);
        expect_ok(fmu.SetFMUstate(c, copy), "fmi2SetFMUstate(deserialized)");
        printf("y_tip_100_deserialized %.17g\n",
               run_steps(&fmu, c, save_after, steps, vr_out, NULL, NULL, trace ? "deser" : NULL));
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
    free(y_tip);
    free(f_d);

    /* a refused call: the step size must be > 0; the FMU says why through the logger */
    int errors_before = counts.errors;
    fmi2Status bad = fmu.DoStep(c, steps * h, -h, fmi2True);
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
    library_close(lib);

    /* load, instantiate, free, unload again: importers such as FMPy unload on free */
    int reloads = 0;
    for (int r = 0; r < 3; r++) {
        Library again = library_open(path);
        Fmu f2;
        if (again == NULL || load(again, &f2) != 0) {
            printf("FAIL reload %d\n", r);
            failures++;
            if (again) {
                library_close(again);
            }
            continue;
        }
        fmi2Component c2 = f2.Instantiate("reload", fmi2CoSimulation, guid, resources,
                                          &callbacks, fmi2False, fmi2False);
        if (c2 != NULL) {
            reloads++;
            f2.FreeInstance(c2);
        }
        library_close(again);
    }
    printf("reloads %d\n", reloads);
    printf("log_messages %d\n", counts.messages);
    printf("failures %d\n", failures);
    return failures == 0 ? 0 : 1;
}
