/*
 * A minimal FMI 2.0 Model Exchange importer, after the Reference-FMUs' fmusim: loads
 * binaries/linux64/<modelIdentifier>.so (on Windows binaries/win64/<modelIdentifier>.dll) from
 * an unpacked FMU with dlopen (LoadLibrary), and integrates the paper's impact rig itself:
 *
 *   instantiate (fmi2ModelExchange) -> setup experiment -> set impactor -> enter/exit
 *   initialization -> event iteration -> Continuous-Time Mode -> 0.3 s of fixed-step RK4
 *   (h = 1e-5 s) through fmi2SetTime / fmi2SetContinuousStates / fmi2GetDerivatives, with the
 *   event indicators checked after every step; at a sign change the event time is bisected to
 *   1e-14 s on the RK4 step from the step's start, Event Mode is entered there, the event
 *   iteration run, Continuous-Time Mode re-entered and the rest of the step taken;
 *   fmi2CompletedIntegratorStep after every step -> terminate -> free -> unload.
 *
 * The bisection keeps the far side: the state just past the switch, where the indicator has
 * changed sign and fmi2NewDiscreteStates gives the new mode. terminateSimulation, from the
 * event iteration or fmi2CompletedIntegratorStep, ends the run early ("terminated t"); an
 * enterEventMode request from fmi2CompletedIntegratorStep is honoured at the step's end.
 *
 * What it reads from modelDescription.xml: the GUID, the modelIdentifier (of <ModelExchange>,
 * or of <CoSimulation> where the description declares no Model Exchange: the binary is the
 * same), the value references of `impactor` and `y_tip`, and the number of links N as the
 * start value of the variable `N`. From N: nx = 2 (N + 1) + 12 continuous states (p_0..p_N,
 * v_0..v_N, y_m, v_m, E_diss, W_ext, y_H, v_H, the robot's six) and nz = N + 4 event indicators. The states are
 * not declared in the description's <Derivatives> yet, so these counts are the FMU's
 * documented ones; fmi2GetInteger(N) in Initialization Mode must agree with the XML.
 *
 * Usage: me_importer <unpacked FMU directory>
 * Output, machine-readable: "nx", "nz", "N" and "guid" lines; "event t" at each located event
 * (t with 17 digits); "y_tip t value" every 1 ms from t = 0 (y_tip is continuous state N,
 * 0-based; it must equal the output y_tip read with fmi2GetReal, bit for bit); at the end
 * "steps S", "events K", "t_end t", "failures F" (every call whose status is not fmi2OK is
 * printed as "FAIL ..." and counted, and the run stops after the step where one occurred).
 * "log ..." lines echo the FMU's log (logging is off: only what it logs regardless, such as
 * errors). Exit status 0 only if failures is 0.
 * Builds with the system compiler and, for Windows, with MinGW-w64 (x86_64-w64-mingw32-gcc).
 */
#define _XOPEN_SOURCE 700 /* realpath, dlopen */

#include "fmi2_importer.h"

/* ---- the FMU's functions that a Model Exchange importer calls ---- */
#define FMI2_ME_FUNCTIONS(X)                                                                     \
    X(GetTypesPlatform) X(GetVersion) X(Instantiate) X(FreeInstance) X(SetupExperiment)          \
    X(EnterInitializationMode) X(ExitInitializationMode) X(Terminate) X(GetReal) X(GetInteger)   \
    X(SetBoolean) X(EnterEventMode) X(NewDiscreteStates) X(EnterContinuousTimeMode)              \
    X(CompletedIntegratorStep) X(SetTime) X(SetContinuousStates) X(GetDerivatives)               \
    X(GetEventIndicators) X(GetContinuousStates)

FMI2_FUNCTION_TABLE(FMI2_ME_FUNCTIONS)

/* ---- checks ---- */
static int failures = 0;

/* Whether `status` is fmi2OK; otherwise prints and counts it. */
static int ok(fmi2Status status, const char *what, double t)
{
    if (status == fmi2OK) {
        return 1;
    }
    printf("FAIL %s returned status %d at t = %.17g\n", what, (int)status, t);
    failures++;
    return 0;
}

/* ---- the run ---- */
static const double T_STOP = 0.3; /* s */
static const double H = 1e-5;     /* s, the RK4 step */
static const int STEPS = 30000;   /* T_STOP / H */
static const int SAMPLE = 100;    /* steps between "y_tip" lines: 1 ms */
static const double T_TOL = 1e-14; /* s, the bisection's width */

typedef struct {
    const Fmu *f;
    fmi2Component c;
    size_t nx, nz, n;
    double *k1, *k2, *k3, *k4, *tmp, *z0, *z;
} Model;

/* Sets time t and states x, and writes the derivatives to dx. */
static void derivatives(const Model *m, double t, const double *x, double *dx)
{
    ok(m->f->SetTime(m->c, t), "fmi2SetTime", t);
    ok(m->f->SetContinuousStates(m->c, x, m->nx), "fmi2SetContinuousStates", t);
    ok(m->f->GetDerivatives(m->c, dx, m->nx), "fmi2GetDerivatives", t);
}

/* One classical RK4 step of length h from (t, x) into out (which may not alias x), the mode
 * held over the step; out is then the state set in the FMU, at time t + h. */
static void rk4(const Model *m, double t, const double *x, double h, double *out)
{
    size_t i, nx = m->nx;
    derivatives(m, t, x, m->k1);
    for (i = 0; i < nx; i++) {
        m->tmp[i] = x[i] + 0.5 * h * m->k1[i];
    }
    derivatives(m, t + 0.5 * h, m->tmp, m->k2);
    for (i = 0; i < nx; i++) {
        m->tmp[i] = x[i] + 0.5 * h * m->k2[i];
    }
    derivatives(m, t + 0.5 * h, m->tmp, m->k3);
    for (i = 0; i < nx; i++) {
        m->tmp[i] = x[i] + h * m->k3[i];
    }
    derivatives(m, t + h, m->tmp, m->k4);
    for (i = 0; i < nx; i++) {
        out[i] = x[i] + h / 6.0 * (m->k1[i] + 2.0 * m->k2[i] + 2.0 * m->k3[i] + m->k4[i]);
    }
    ok(m->f->SetTime(m->c, t + h), "fmi2SetTime", t + h);
    ok(m->f->SetContinuousStates(m->c, out, nx), "fmi2SetContinuousStates", t + h);
}

/* Whether an event indicator at the states as set has changed sign from m->z0 (the values at
 * the step's start); the indicators go to m->z. */
static int crossed(const Model *m, double t)
{
    ok(m->f->GetEventIndicators(m->c, m->z, m->nz), "fmi2GetEventIndicators", t);
    for (size_t i = 0; i < m->nz; i++) {
        if ((m->z[i] >= 0.0) != (m->z0[i] >= 0.0)) {
            return 1;
        }
    }
    return 0;
}

/* Event Mode at the time and states as set: fmi2NewDiscreteStates until no new discrete
 * states are needed; returns terminateSimulation. The caller enters Event Mode first, except
 * after initialisation, where the FMU is in it. */
static int event_iteration(const Model *m, double t)
{
    fmi2EventInfo info;
    int passes = 0;
    do {
        memset(&info, 0, sizeof info);
        ok(m->f->NewDiscreteStates(m->c, &info), "fmi2NewDiscreteStates", t);
        if (info.terminateSimulation) {
            printf("terminated %.17g\n", t);
            return 1;
        }
        if (++passes > 100) {
            printf("FAIL the event iteration did not converge in 100 passes at t = %.17g\n", t);
            failures++;
            return 1;
        }
    } while (info.newDiscreteStatesNeeded);
    return 0;
}

/* Event Mode as entered (after initialisation, or by event_at): the event iteration, then
 * Continuous-Time Mode, the states read back into x (they never jump here,
 * valuesOfContinuousStatesChanged is false, but an importer reads them after an event) and the
 * indicators there as the new reference for sign changes. Returns terminateSimulation. */
static int after_event(const Model *m, double t, double *x)
{
    if (event_iteration(m, t)) {
        return 1;
    }
    ok(m->f->EnterContinuousTimeMode(m->c), "fmi2EnterContinuousTimeMode", t);
    ok(m->f->GetContinuousStates(m->c, x, m->nx), "fmi2GetContinuousStates", t);
    ok(m->f->GetEventIndicators(m->c, m->z0, m->nz), "fmi2GetEventIndicators", t);
    return 0;
}

/* An event at time t and states x: both set, Event Mode entered, "event t" printed and counted,
 * then after_event. Returns terminateSimulation. */
static int event_at(const Model *m, double t, double *x, int *events)
{
    ok(m->f->SetTime(m->c, t), "fmi2SetTime", t);
    ok(m->f->SetContinuousStates(m->c, x, m->nx), "fmi2SetContinuousStates", t);
    ok(m->f->EnterEventMode(m->c), "fmi2EnterEventMode", t);
    (*events)++;
    printf("event %.17g\n", t);
    return after_event(m, t, x);
}

/* Prints "y_tip t value" from the continuous state N and checks it against the output. */
static void sample(const Model *m, fmi2ValueReference vr_y_tip, double t, const double *x)
{
    fmi2Real y = 0.0;
    ok(m->f->GetReal(m->c, &vr_y_tip, 1, &y), "fmi2GetReal(y_tip)", t);
    if (memcmp(&y, &x[m->n], sizeof y) != 0) {
        printf("FAIL output y_tip %.17g differs from continuous state %u, %.17g, at t = %.17g\n",
               y, (unsigned)m->n, x[m->n], t);
        failures++;
    }
    printf("y_tip %.17g %.17g\n", t, x[m->n]);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: me_importer <unpacked FMU directory>\n");
        return 2;
    }
    char dir[PATH_LEN], path[PATH_LEN + 256], resources[3 * PATH_LEN + 64];
    if (!absolute_path(argv[1], dir)) {
        fprintf(stderr, "me_importer: no directory %s\n", argv[1]);
        return 2;
    }
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    char *xml = read_file(path);
    char guid[128], id[128], n_text[32];
    const char *root = xml ? strstr(xml, "<fmiModelDescription") : NULL;
    const char *me = xml ? strstr(xml, "<ModelExchange") : NULL;
    const char *kind = me != NULL ? me : xml ? strstr(xml, "<CoSimulation") : NULL;
    const char *var_n = xml ? scalar_variable(xml, "N") : NULL;
    const char *int_n = var_n ? strstr(var_n, "<Integer") : NULL;
    if (root == NULL || kind == NULL || !attribute(root, "guid", guid, sizeof guid) ||
        !attribute(kind, "modelIdentifier", id, sizeof id) || int_n == NULL ||
        !attribute(int_n, "start", n_text, sizeof n_text)) {
        fprintf(stderr, "me_importer: cannot read the GUID, modelIdentifier and N of %s\n", path);
        free(xml);
        return 2;
    }
    fmi2ValueReference vr_impactor = value_reference(xml, "impactor");
    fmi2ValueReference vr_y_tip = value_reference(xml, "y_tip");
    fmi2ValueReference vr_n = value_reference(xml, "N");
    free(xml);
    long n = strtol(n_text, NULL, 10);
    if (vr_impactor == UINT_MAX || vr_y_tip == UINT_MAX || n < 1 || n > 100000) {
        fprintf(stderr, "me_importer: impactor, y_tip or a valid N not in the model description\n");
        return 2;
    }
    Model m = {0};
    m.n = (size_t)n;
    m.nx = 2 * (m.n + 1) + 12;
    m.nz = m.n + 4;
    printf("guid %s\n", guid);
    printf("N %ld\n", n);
    printf("nx %u\n", (unsigned)m.nx);
    printf("nz %u\n", (unsigned)m.nz);

    snprintf(path, sizeof path, "%s/binaries/" PLATFORM_DIR "/%s" LIBRARY_SUFFIX, dir, id);
    char res_dir[PATH_LEN + 16];
    snprintf(res_dir, sizeof res_dir, "%s/resources", dir);
    file_uri(res_dir, resources, sizeof resources);
    Library lib = library_open(path);
    if (lib == NULL) {
        fprintf(stderr, "me_importer: cannot load %s: %s\n", path, library_error());
        return 2;
    }
    Fmu fmu;
    int missing = load(lib, &fmu);
    if (missing) {
        library_close(lib);
        return 1;
    }
    printf("version %s\n", fmu.GetVersion());

    LogCounts counts = {0, 0};
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, &counts};
    fmi2Component c = fmu.Instantiate("me_importer", fmi2ModelExchange, guid, resources,
                                      &callbacks, fmi2False, fmi2False);
    if (c == NULL) {
        printf("instantiate NULL\n");
        library_close(lib);
        return 3;
    }
    m.f = &fmu;
    m.c = c;
    double *x = calloc(m.nx, sizeof *x), *x1 = calloc(m.nx, sizeof *x1),
           *x_far = calloc(m.nx, sizeof *x_far);
    double *work = calloc(5 * m.nx + 2 * m.nz, sizeof *work);
    if (x == NULL || x1 == NULL || x_far == NULL || work == NULL) {
        fprintf(stderr, "me_importer: out of memory\n");
        return 2;
    }
    m.k1 = work;
    m.k2 = m.k1 + m.nx;
    m.k3 = m.k2 + m.nx;
    m.k4 = m.k3 + m.nx;
    m.tmp = m.k4 + m.nx;
    m.z0 = m.tmp + m.nx;
    m.z = m.z0 + m.nz;

    double t = 0.0;
    int events = 0, steps = 0, stop = 0;
    ok(fmu.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, T_STOP), "fmi2SetupExperiment", t);
    fmi2Boolean on = fmi2True;
    ok(fmu.SetBoolean(c, &vr_impactor, 1, &on), "fmi2SetBoolean(impactor)", t);
    ok(fmu.EnterInitializationMode(c), "fmi2EnterInitializationMode", t);
    fmi2Integer n_fmu = -1;
    if (vr_n != UINT_MAX && ok(fmu.GetInteger(c, &vr_n, 1, &n_fmu), "fmi2GetInteger(N)", t) &&
        n_fmu != n) {
        printf("FAIL the FMU has N = %d, its description %ld\n", (int)n_fmu, n);
        failures++;
    }
    ok(fmu.ExitInitializationMode(c), "fmi2ExitInitializationMode", t);
    /* the FMU is in Event Mode: the initial event iteration */
    stop = after_event(&m, t, x);
    sample(&m, vr_y_tip, t, x);

    for (int k = 1; k <= STEPS && !stop && failures == 0; k++) {
        double t_end = k * H;
        /* the step from t to t_end, cut at each located event */
        while (t_end - t > 1e-15) {
            double span = t_end - t;
            rk4(&m, t, x, span, x1);
            if (!crossed(&m, t_end)) {
                t = t_end;
                memcpy(x, x1, m.nx * sizeof *x);
                break;
            }
            /* bisect on the RK4 step from (t, x): lo keeps every sign, hi has a change */
            double lo = 0.0, hi = span;
            memcpy(x_far, x1, m.nx * sizeof *x_far);
            while (hi - lo > T_TOL) {
                double mid = 0.5 * (lo + hi);
                rk4(&m, t, x, mid, x1);
                if (crossed(&m, t + mid)) {
                    hi = mid;
                    memcpy(x_far, x1, m.nx * sizeof *x_far);
                } else {
                    lo = mid;
                }
            }
            t += hi;
            memcpy(x, x_far, m.nx * sizeof *x);
            if ((stop = event_at(&m, t, x, &events)) != 0) {
                break;
            }
        }
        if (stop) {
            break;
        }
        /* the accepted step: the FMU at its end, then the step completed */
        ok(fmu.SetTime(c, t), "fmi2SetTime", t);
        ok(fmu.SetContinuousStates(c, x, m.nx), "fmi2SetContinuousStates", t);
        fmi2Boolean enter = fmi2False, terminate = fmi2False;
        ok(fmu.CompletedIntegratorStep(c, fmi2True, &enter, &terminate),
           "fmi2CompletedIntegratorStep", t);
        steps++;
        if (terminate) {
            printf("terminated %.17g\n", t);
            break;
        }
        if (enter) {
            /* a step event: Event Mode at the step's end */
            if ((stop = event_at(&m, t, x, &events)) != 0) {
                break;
            }
        } else {
            /* the indicators at the accepted state: the next step's reference */
            ok(fmu.GetEventIndicators(c, m.z0, m.nz), "fmi2GetEventIndicators", t);
        }
        if (k % SAMPLE == 0) {
            sample(&m, vr_y_tip, t, x);
        }
    }
    printf("steps %d\n", steps);
    printf("events %d\n", events);
    printf("t_end %.17g\n", t);
    ok(fmu.Terminate(c), "fmi2Terminate", t);
    fmu.FreeInstance(c);
    library_close(lib);
    free(x);
    free(x1);
    free(x_far);
    free(work);
    printf("log_errors %d\n", counts.errors);
    printf("failures %d\n", failures);
    return failures == 0 ? 0 : 1;
}
