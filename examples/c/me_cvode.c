/*
 * me_cvode: the paper's impact rig through the FMU's FMI 2.0 Model Exchange interface,
 * integrated by SUNDIALS CVode — what FMPy's simulate_fmu(fmi_type="ModelExchange",
 * solver="CVode") does, without an interpreter between the solver and the FMU:
 *
 *   BDF with Newton iterations and a dense LU (below); the Jacobian column by column from
 *   fmi2GetDirectionalDerivative (the FMU's analytic Jacobian-vector product, seeded with each
 *   state in turn); tolerances rtol and atol_i = rtol * nominal_i
 *   (fmi2GetNominalsOfContinuousStates), as FMPy sets them; the event indicators as CVode's
 *   root functions: at a root, Event Mode, the event iteration, Continuous-Time Mode, and
 *   CVode restarted (CVodeReInit) from the states read back; output every 1 ms, where the
 *   FMU is set to CVode's interpolated state and fmi2CompletedIntegratorStep is called (as
 *   FMPy does: the running maxima are sampled there and at events).
 *
 * Everything it needs from the unpacked FMU's modelDescription.xml: the GUID, the
 * modelIdentifier of <ModelExchange>, numberOfEventIndicators, the continuous states and their
 * derivatives from <ModelStructure><Derivatives> (each derivative's `derivative` attribute
 * names its state), and the value references of `impactor`, `y_tip`, `locate_events`, `h_int`.
 *
 * Usage: me_cvode <unpacked FMU directory> [rtol]           (default rtol 1e-10)
 *   prints "nx", "nz", "rtol", "event t" at each event (17 digits), "y_tip t value" every
 *   1 ms over 1 s, then CVode's counts "steps", "rhs", "jacobians", "root_evals", and
 *   "failures F" (every call that does not return fmi2OK / CV_SUCCESS is printed as
 *   "FAIL ..." and counted). Exit status 0 only if failures is 0.
 * Usage: me_cvode <unpacked FMU directory> --bench R
 *   the benchmark of issue 16 item 6: the same FMU as Co-Simulation with located switches
 *   (fmi2DoStep every 1 ms, h_int = 4e-5 s and 1e-5 s) and as Model Exchange with CVode
 *   (rtol 1e-8 ... 1e-12), each run R times, interleaved, the minimum wall time kept; the
 *   accuracy of each is the largest |y_tip - y_ref| over the 1 ms grid, y_ref the located
 *   Co-Simulation at h_int = 1e-6 s (fourth order: 2e-15 m from the converged solution).
 */
#define _XOPEN_SOURCE 700 /* realpath, dlopen, clock_gettime */

#include "fmi2_importer.h"

#include <math.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <time.h>

#define FMI2_CVODE_FUNCTIONS(X)                                                                  \
    X(Instantiate) X(FreeInstance) X(SetupExperiment) X(EnterInitializationMode)                 \
    X(ExitInitializationMode) X(Terminate) X(GetReal) X(SetReal) X(SetBoolean) X(DoStep)         \
    X(EnterEventMode) X(NewDiscreteStates) X(EnterContinuousTimeMode)                            \
    X(CompletedIntegratorStep) X(SetTime) X(SetContinuousStates) X(GetDerivatives)               \
    X(GetEventIndicators) X(GetContinuousStates) X(GetNominalsOfContinuousStates)                \
    X(GetDirectionalDerivative)

FMI2_FUNCTION_TABLE(FMI2_CVODE_FUNCTIONS)

static const double T_STOP = 1.0;      /* s */
static const double DT_OUT = 1e-3;     /* s, the output grid */
#define SAMPLES 1001                   /* t = 0, 1 ms, ..., 1 s */
#define MAX_EVENTS 256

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

/* What the description says, and the loaded FMU. */
typedef struct {
    Fmu f;
    char guid[128], resources[3 * PATH_LEN + 64];
    size_t nx, nz;
    fmi2ValueReference *x_vr, *dx_vr; /* the states and their derivatives, in state order */
    fmi2ValueReference vr_impactor, vr_y_tip, vr_locate, vr_h_int;
} Setup;

/* One run's result: y_tip on the output grid, the events, CVode's counts. */
typedef struct {
    double y_tip[SAMPLES];
    double events[MAX_EVENTS];
    int n_events;
    long steps, rhs, jacobians, root_evals;
} Run;

/* The `index`-th (1-based) <ScalarVariable> of <ModelVariables>, or NULL. */
static const char *variable_at(const char *xml, long index)
{
    const char *p = strstr(xml, "<ModelVariables");
    for (long k = 0; p != NULL && k < index; k++) {
        p = strstr(p + 1, "<ScalarVariable");
    }
    return p;
}

/* The value reference of the variable whose element starts at `var`, or UINT_MAX. */
static fmi2ValueReference vr_at(const char *var)
{
    char vr[32];
    return var != NULL && attribute(var, "valueReference", vr, sizeof vr)
               ? (fmi2ValueReference)strtoul(vr, NULL, 10)
               : UINT_MAX;
}

/* Reads the description of the unpacked FMU in `dir` and loads its binary; 0 on success. */
static int setup(const char *dir, Setup *s, Library *lib)
{
    char path[PATH_LEN + 256], id[128], nz_text[32];
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    char *xml = read_file(path);
    const char *root = xml ? strstr(xml, "<fmiModelDescription") : NULL;
    const char *me = xml ? strstr(xml, "<ModelExchange") : NULL;
    const char *ders = xml ? strstr(xml, "<Derivatives>") : NULL;
    const char *ders_end = ders ? strstr(ders, "</Derivatives>") : NULL;
    if (root == NULL || me == NULL || ders_end == NULL ||
        !attribute(root, "guid", s->guid, sizeof s->guid) ||
        !attribute(me, "modelIdentifier", id, sizeof id) ||
        !attribute(root, "numberOfEventIndicators", nz_text, sizeof nz_text)) {
        fprintf(stderr, "me_cvode: %s declares no Model Exchange with derivatives\n", path);
        free(xml);
        return 1;
    }
    s->nz = (size_t)strtoul(nz_text, NULL, 10);
    s->nx = 0;
    for (const char *u = strstr(ders, "<Unknown"); u != NULL && u < ders_end;
         u = strstr(u + 1, "<Unknown")) {
        s->nx++;
    }
    s->x_vr = calloc(s->nx, sizeof *s->x_vr);
    s->dx_vr = calloc(s->nx, sizeof *s->dx_vr);
    size_t i = 0;
    for (const char *u = strstr(ders, "<Unknown"); u != NULL && u < ders_end && i < s->nx;
         u = strstr(u + 1, "<Unknown"), i++) {
        char index[32], state[32];
        const char *der = attribute(u, "index", index, sizeof index)
                              ? variable_at(xml, strtol(index, NULL, 10))
                              : NULL;
        s->dx_vr[i] = vr_at(der);
        const char *real = der != NULL ? strstr(der, "<Real") : NULL; /* holds `derivative` */
        s->x_vr[i] = real != NULL && attribute(real, "derivative", state, sizeof state)
                         ? vr_at(variable_at(xml, strtol(state, NULL, 10)))
                         : UINT_MAX;
        if (s->dx_vr[i] == UINT_MAX || s->x_vr[i] == UINT_MAX) {
            fprintf(stderr, "me_cvode: derivative %u of %s names no state\n", (unsigned)i, path);
            free(xml);
            return 1;
        }
    }
    s->vr_impactor = value_reference(xml, "impactor");
    s->vr_y_tip = value_reference(xml, "y_tip");
    s->vr_locate = value_reference(xml, "locate_events");
    s->vr_h_int = value_reference(xml, "h_int");
    free(xml);
    if (s->nx == 0 || s->vr_impactor == UINT_MAX || s->vr_y_tip == UINT_MAX ||
        s->vr_locate == UINT_MAX || s->vr_h_int == UINT_MAX) {
        fprintf(stderr, "me_cvode: impactor, y_tip, locate_events, h_int or states missing\n");
        return 1;
    }
    char res_dir[PATH_LEN + 16];
    snprintf(res_dir, sizeof res_dir, "%s/resources", dir);
    file_uri(res_dir, s->resources, sizeof s->resources);
    snprintf(path, sizeof path, "%s/binaries/" PLATFORM_DIR "/%s" LIBRARY_SUFFIX, dir, id);
    *lib = library_open(path);
    if (*lib == NULL) {
        fprintf(stderr, "me_cvode: cannot load %s: %s\n", path, library_error());
        return 1;
    }
    return load(*lib, &s->f);
}

static LogCounts counts = {0, 0};
static fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, &counts};

/* An instance of `kind` with the impactor on, in Initialization Mode and out of it. */
static fmi2Component start(const Setup *s, fmi2Type kind, double h_int)
{
    fmi2Component c = s->f.Instantiate("me_cvode", kind, s->guid, s->resources, &callbacks,
                                       fmi2False, fmi2False);
    if (c == NULL) {
        printf("FAIL fmi2Instantiate returned NULL\n");
        failures++;
        return NULL;
    }
    fmi2Boolean on = fmi2True;
    ok(s->f.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, T_STOP), "fmi2SetupExperiment", 0);
    ok(s->f.SetBoolean(c, &s->vr_impactor, 1, &on), "fmi2SetBoolean(impactor)", 0);
    if (kind == fmi2CoSimulation) {
        ok(s->f.SetBoolean(c, &s->vr_locate, 1, &on), "fmi2SetBoolean(locate_events)", 0);
        ok(s->f.SetReal(c, &s->vr_h_int, 1, &h_int), "fmi2SetReal(h_int)", 0);
    }
    ok(s->f.EnterInitializationMode(c), "fmi2EnterInitializationMode", 0);
    ok(s->f.ExitInitializationMode(c), "fmi2ExitInitializationMode", 0);
    return c;
}

/* The located Co-Simulation run at `h_int`, y_tip every 1 ms. */
static void run_cs(const Setup *s, double h_int, Run *r)
{
    memset(r, 0, sizeof *r);
    fmi2Component c = start(s, fmi2CoSimulation, h_int);
    if (c == NULL) {
        return;
    }
    ok(s->f.GetReal(c, &s->vr_y_tip, 1, &r->y_tip[0]), "fmi2GetReal(y_tip)", 0);
    for (int k = 1; k < SAMPLES && failures == 0; k++) {
        double t = (k - 1) * DT_OUT;
        ok(s->f.DoStep(c, t, DT_OUT, fmi2True), "fmi2DoStep", t);
        ok(s->f.GetReal(c, &s->vr_y_tip, 1, &r->y_tip[k]), "fmi2GetReal(y_tip)", t + DT_OUT);
    }
    ok(s->f.Terminate(c), "fmi2Terminate", T_STOP);
    s->f.FreeInstance(c);
}

/* What CVode's callbacks need. */
typedef struct {
    const Setup *s;
    fmi2Component c;
} Model;

/* The FMU at time t and states y (CVode's vector). */
static int set_state(const Model *m, double t, N_Vector y)
{
    return ok(m->s->f.SetTime(m->c, t), "fmi2SetTime", t) &&
           ok(m->s->f.SetContinuousStates(m->c, N_VGetArrayPointer(y), m->s->nx),
              "fmi2SetContinuousStates", t);
}

/* CVode's right-hand side: the FMU's derivatives at (t, y). */
static int rhs(sunrealtype t, N_Vector y, N_Vector dy, void *user)
{
    const Model *m = user;
    return set_state(m, t, y) &&
                   ok(m->s->f.GetDerivatives(m->c, N_VGetArrayPointer(dy), m->s->nx),
                      "fmi2GetDerivatives", t)
               ? 0
               : -1;
}

/* CVode's root functions: the FMU's event indicators at (t, y). */
static int roots(sunrealtype t, N_Vector y, sunrealtype *g, void *user)
{
    const Model *m = user;
    return set_state(m, t, y) &&
                   ok(m->s->f.GetEventIndicators(m->c, g, m->s->nz), "fmi2GetEventIndicators", t)
               ? 0
               : -1;
}

/* CVode's dense Jacobian: column j is the directional derivative along state j. */
static int jacobian(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *user,
                    N_Vector tmp1, N_Vector tmp2, N_Vector tmp3)
{
    (void)fy, (void)tmp1, (void)tmp2, (void)tmp3;
    const Model *m = user;
    const Setup *s = m->s;
    if (!set_state(m, t, y)) {
        return -1;
    }
    const fmi2Real one = 1.0;
    for (size_t j = 0; j < s->nx; j++) {
        if (!ok(s->f.GetDirectionalDerivative(m->c, s->dx_vr, s->nx, &s->x_vr[j], 1, &one,
                                              SUNDenseMatrix_Column(J, (sunindextype)j)),
                "fmi2GetDirectionalDerivative", t)) {
            return -1;
        }
    }
    return 0;
}

/* Event Mode as entered: the event iteration, then Continuous-Time Mode, the states read back
 * into y. Returns terminateSimulation. */
static int event_iteration(const Model *m, double t, N_Vector y)
{
    fmi2EventInfo info;
    int passes = 0;
    do {
        memset(&info, 0, sizeof info);
        ok(m->s->f.NewDiscreteStates(m->c, &info), "fmi2NewDiscreteStates", t);
        if (info.terminateSimulation || ++passes > 100) {
            printf("FAIL the event iteration terminated or did not converge at t = %.17g\n", t);
            failures++;
            return 1;
        }
    } while (info.newDiscreteStatesNeeded);
    ok(m->s->f.EnterContinuousTimeMode(m->c), "fmi2EnterContinuousTimeMode", t);
    ok(m->s->f.GetContinuousStates(m->c, N_VGetArrayPointer(y), m->s->nx),
       "fmi2GetContinuousStates", t);
    return 0;
}

/* Whether a CVode call returned a non-negative flag; otherwise prints and counts it. */
static int cv_ok(int flag, const char *what, double t)
{
    if (flag >= 0) {
        return 1;
    }
    printf("FAIL %s returned %d at t = %.17g\n", what, flag, t);
    failures++;
    return 0;
}

/* ---- the Newton matrix's LU, compiled with this program ----
 * Debian's SUNDIALS 6.4.1 (libsundials-dev) is built without optimisation: its dense LU
 * (SUNDlsMat_denseGETRF/GETRS) took 26 % of a run, about 100 000 instructions per 20 x 20
 * solve. This is the same LU with partial pivoting, as a SUNDIALS linear solver, on the
 * column-major SUNDenseMatrix CVode forms (M = I - gamma J), factored in place. */
typedef struct {
    sunindextype n;
    sunindextype *pivot;
} Lu;

static SUNLinearSolver_Type lu_type(SUNLinearSolver ls)
{
    (void)ls;
    return SUNLINEARSOLVER_DIRECT;
}

static int lu_setup(SUNLinearSolver ls, SUNMatrix a)
{
    Lu *lu = ls->content;
    sunindextype n = lu->n;
    double *data = SUNDenseMatrix_Data(a); /* column j at data + j n */
    for (sunindextype k = 0; k < n; k++) {
        double *ck = data + k * n;
        sunindextype p = k;
        for (sunindextype i = k + 1; i < n; i++) {
            if (fabs(ck[i]) > fabs(ck[p])) {
                p = i;
            }
        }
        lu->pivot[k] = p;
        if (ck[p] == 0.0) {
            return (int)k + 1; /* singular: recoverable, CVode retries with a new matrix */
        }
        if (p != k) {
            for (sunindextype j = 0; j < n; j++) {
                double *cj = data + j * n, swap = cj[k];
                cj[k] = cj[p];
                cj[p] = swap;
            }
        }
        double inv = 1.0 / ck[k];
        for (sunindextype i = k + 1; i < n; i++) {
            ck[i] *= inv;
        }
        for (sunindextype j = k + 1; j < n; j++) {
            double *cj = data + j * n, akj = cj[k];
            for (sunindextype i = k + 1; i < n; i++) {
                cj[i] -= ck[i] * akj;
            }
        }
    }
    return 0;
}

static int lu_solve(SUNLinearSolver ls, SUNMatrix a, N_Vector x, N_Vector b, sunrealtype tol)
{
    (void)tol;
    Lu *lu = ls->content;
    sunindextype n = lu->n;
    const double *data = SUNDenseMatrix_Data(a);
    double *y = N_VGetArrayPointer(x);
    memcpy(y, N_VGetArrayPointer(b), (size_t)n * sizeof *y);
    for (sunindextype k = 0; k < n; k++) { /* the row swaps, then L (unit diagonal) */
        double swap = y[k];
        y[k] = y[lu->pivot[k]];
        y[lu->pivot[k]] = swap;
    }
    for (sunindextype k = 0; k < n; k++) {
        const double *ck = data + k * n;
        for (sunindextype i = k + 1; i < n; i++) {
            y[i] -= ck[i] * y[k];
        }
    }
    for (sunindextype k = n - 1; k >= 0; k--) { /* U */
        const double *ck = data + k * n;
        y[k] /= ck[k];
        for (sunindextype i = 0; i < k; i++) {
            y[i] -= ck[i] * y[k];
        }
    }
    return 0;
}

static int lu_free(SUNLinearSolver ls)
{
    if (ls != NULL) {
        Lu *lu = ls->content;
        if (lu != NULL) {
            free(lu->pivot);
            free(lu);
        }
        ls->content = NULL;
        SUNLinSolFreeEmpty(ls);
    }
    return 0;
}

/* The LU as a SUNDIALS direct linear solver for n x n matrices, or NULL. */
static SUNLinearSolver lu_new(sunindextype n, SUNContext ctx)
{
    SUNLinearSolver ls = SUNLinSolNewEmpty(ctx);
    Lu *lu = malloc(sizeof *lu);
    sunindextype *pivot = calloc((size_t)n, sizeof *pivot);
    if (ls == NULL || lu == NULL || pivot == NULL) {
        free(lu);
        free(pivot);
        if (ls != NULL) {
            SUNLinSolFreeEmpty(ls);
        }
        return NULL;
    }
    lu->n = n;
    lu->pivot = pivot;
    ls->content = lu;
    ls->ops->gettype = lu_type;
    ls->ops->setup = lu_setup;
    ls->ops->solve = lu_solve;
    ls->ops->free = lu_free;
    return ls;
}

/* The Model Exchange run with CVode at `rtol`, y_tip every 1 ms. */
static void run_me(const Setup *s, double rtol, Run *r)
{
    memset(r, 0, sizeof *r);
    Model m = {s, start(s, fmi2ModelExchange, 0.0)};
    if (m.c == NULL) {
        return;
    }
    SUNContext ctx;
    if (SUNContext_Create(NULL, &ctx) != 0) {
        printf("FAIL SUNContext_Create\n");
        failures++;
        return;
    }
    sunindextype nx = (sunindextype)s->nx;
    N_Vector y = N_VNew_Serial(nx, ctx), atol = N_VNew_Serial(nx, ctx);
    double t = 0.0;
    if (event_iteration(&m, t, y)) { /* the initial event iteration: the FMU is in Event Mode */
        return;
    }
    ok(s->f.GetNominalsOfContinuousStates(m.c, N_VGetArrayPointer(atol), s->nx),
       "fmi2GetNominalsOfContinuousStates", t);
    N_VScale(rtol, atol, atol);
    void *cv = CVodeCreate(CV_BDF, ctx);
    SUNMatrix A = SUNDenseMatrix(nx, nx, ctx);
    SUNLinearSolver ls = lu_new(nx, ctx);
    cv_ok(CVodeInit(cv, rhs, t, y), "CVodeInit", t);
    cv_ok(CVodeSVtolerances(cv, rtol, atol), "CVodeSVtolerances", t);
    cv_ok(CVodeSetUserData(cv, &m), "CVodeSetUserData", t);
    cv_ok(CVodeSetLinearSolver(cv, ls, A), "CVodeSetLinearSolver", t);
    cv_ok(CVodeSetJacFn(cv, jacobian), "CVodeSetJacFn", t);
    cv_ok(CVodeSetMaxNumSteps(cv, 10000000), "CVodeSetMaxNumSteps", t);
    cv_ok(CVodeRootInit(cv, (int)s->nz, roots), "CVodeRootInit", t);
    ok(s->f.GetReal(m.c, &s->vr_y_tip, 1, &r->y_tip[0]), "fmi2GetReal(y_tip)", t);
    int k = 1;
    while (k < SAMPLES && failures == 0) {
        double t_out = k * DT_OUT;
        int flag = CVode(cv, t_out, y, &t, CV_NORMAL);
        if (!cv_ok(flag, "CVode", t)) {
            break;
        }
        if (!set_state(&m, t, y)) {
            break;
        }
        fmi2Boolean enter = fmi2False, terminate = fmi2False;
        ok(s->f.CompletedIntegratorStep(m.c, fmi2True, &enter, &terminate),
           "fmi2CompletedIntegratorStep", t);
        if (flag == CV_ROOT_RETURN || enter) {
            if (r->n_events < MAX_EVENTS) {
                r->events[r->n_events++] = t;
            }
            ok(s->f.EnterEventMode(m.c), "fmi2EnterEventMode", t);
            if (event_iteration(&m, t, y)) {
                break;
            }
            cv_ok(CVodeReInit(cv, t, y), "CVodeReInit", t);
        }
        if (flag == CV_SUCCESS) {
            ok(s->f.GetReal(m.c, &s->vr_y_tip, 1, &r->y_tip[k]), "fmi2GetReal(y_tip)", t);
            k++;
        }
    }
    CVodeGetNumSteps(cv, &r->steps);
    CVodeGetNumRhsEvals(cv, &r->rhs);
    CVodeGetNumJacEvals(cv, &r->jacobians);
    CVodeGetNumGEvals(cv, &r->root_evals);
    CVodeFree(&cv);
    SUNLinSolFree(ls);
    SUNMatDestroy(A);
    N_VDestroy(y);
    N_VDestroy(atol);
    SUNContext_Free(&ctx);
    ok(s->f.Terminate(m.c), "fmi2Terminate", t);
    s->f.FreeInstance(m.c);
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The largest |a - b| over the output grid. */
static double max_difference(const Run *a, const Run *b)
{
    double worst = 0.0;
    for (int k = 0; k < SAMPLES; k++) {
        worst = fmax(worst, fabs(a->y_tip[k] - b->y_tip[k]));
    }
    return worst;
}

static int bench(const Setup *s, int repeats)
{
    enum { CONFIGS = 6 };
    static const char *const names[CONFIGS] = {
        "CS located, h_int = 4e-5 s", "CS located, h_int = 1e-5 s", "ME CVode, rtol = 1e-8",
        "ME CVode, rtol = 1e-10",     "ME CVode, rtol = 1e-11",     "ME CVode, rtol = 1e-12"};
    static const double h_int[CONFIGS] = {4e-5, 1e-5, 0, 0, 0, 0};
    static const double rtol[CONFIGS] = {0, 0, 1e-8, 1e-10, 1e-11, 1e-12};
    static Run ref, run[CONFIGS];
    double best[CONFIGS];
    run_cs(s, 1e-6, &ref);
    for (int c = 0; c < CONFIGS; c++) {
        best[c] = INFINITY;
    }
    for (int r = 0; r < repeats && failures == 0; r++) {
        for (int c = 0; c < CONFIGS; c++) {
            double t0 = now();
            if (h_int[c] > 0) {
                run_cs(s, h_int[c], &run[c]);
            } else {
                run_me(s, rtol[c], &run[c]);
            }
            best[c] = fmin(best[c], now() - t0);
        }
    }
    printf("paper rig, 1 s, output every 1 ms; min wall time of %d interleaved runs\n", repeats);
    for (int c = 0; c < CONFIGS; c++) {
        printf("  %-28s %8.1f ms   max |y_tip error| %.2e m   %.2f x the CS run at 1e-5 s",
               names[c], 1e3 * best[c], max_difference(&run[c], &ref), best[c] / best[1]);
        if (h_int[c] == 0) {
            printf("   (%ld steps, %ld rhs, %ld jacobians, %ld root evals)", run[c].steps,
                   run[c].rhs, run[c].jacobians, run[c].root_evals);
        }
        printf("\n");
    }
    printf("failures %d\n", failures);
    return failures == 0 ? 0 : 1;
}

int main(int argc, char **argv)
{
    if (argc < 2 || argc > 4) {
        fprintf(stderr, "usage: me_cvode <unpacked FMU directory> [rtol | --bench R]\n");
        return 2;
    }
    char dir[PATH_LEN];
    if (!absolute_path(argv[1], dir)) {
        fprintf(stderr, "me_cvode: no directory %s\n", argv[1]);
        return 2;
    }
    static Setup s;
    Library lib = NULL;
    if (setup(dir, &s, &lib) != 0) {
        return 2;
    }
    printf("nx %u\nnz %u\n", (unsigned)s.nx, (unsigned)s.nz);
    int status;
    if (argc == 4 && strcmp(argv[2], "--bench") == 0) {
        status = bench(&s, atoi(argv[3]));
    } else {
        double rtol = argc == 3 ? strtod(argv[2], NULL) : 1e-10;
        static Run r;
        run_me(&s, rtol, &r);
        printf("rtol %.3g\n", rtol);
        for (int e = 0; e < r.n_events; e++) {
            printf("event %.17g\n", r.events[e]);
        }
        for (int k = 0; k < SAMPLES; k++) {
            printf("y_tip %.17g %.17g\n", k * DT_OUT, r.y_tip[k]);
        }
        printf("steps %ld\nrhs %ld\njacobians %ld\nroot_evals %ld\n", r.steps, r.rhs,
               r.jacobians, r.root_evals);
        printf("log_errors %d\nfailures %d\n", counts.errors, failures);
        status = failures == 0 ? 0 : 1;
    }
    free(s.x_vr);
    free(s.dx_vr);
    library_close(lib);
    return status;
}
