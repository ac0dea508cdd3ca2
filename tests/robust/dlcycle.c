/* Load/unload cycles of the FMU binary in one process (issue 6, item 3).
 *
 *   dlcycle SO RESOURCE_URI GUID CYCLES STEPS VR_T_R VR_Y_TIP
 *
 * Each cycle: dlopen the binary -> fmi2Instantiate -> setup, initialise -> STEPS steps of 1 ms
 * under a tip load -> read y_tip -> fmi2FreeInstance -> dlclose, then checks in /proc/self/maps
 * that the binary is really unmapped (no -z nodelete, no thread-local destructor or other
 * reference pinning it). Odd cycles do the FMU work on a second thread that is still alive when
 * the library is closed and exits only afterwards: a thread-local destructor registered by the
 * FMU would then either pin the library (caught by the maps check) or run in unmapped code
 * (a crash). Every cycle must give the same y_tip, bit for bit (no state survives a cycle).
 * Prints the resident set size after the first and the last cycle; exits non-zero on any
 * failure, including RSS growth beyond 10 MiB. */
#define _GNU_SOURCE
#include "fmi2_min.h"
#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define FAIL(...) do { fprintf(stderr, "dlcycle: " __VA_ARGS__); fputc('\n', stderr); exit(1); } while (0)

static const char *so_path, *uri, *guid;
static int steps;
static fmi2ValueReference vr_t_r, vr_y_tip;

/* Quiet logger: the messages of a healthy run are not interesting here; a NULL format is. */
static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status st, fmi2String cat,
                   fmi2String msg, ...) {
    (void)env; (void)st;
    if (!name || !cat || !msg) FAIL("logger called with NULL strings");
}

static long rss_kib(void) {
    long pages = 0, resident = 0;
    FILE *f = fopen("/proc/self/statm", "r");
    if (!f || fscanf(f, "%ld %ld", &pages, &resident) != 2) FAIL("cannot read /proc/self/statm");
    fclose(f);
    return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

/* Whether a mapping of `path` (as the kernel resolves it) is in /proc/self/maps. */
static int mapped(const char *path) {
    char line[4096], real[4096];
    int found = 0;
    if (!realpath(path, real)) FAIL("realpath %s", path);
    FILE *f = fopen("/proc/self/maps", "r");
    if (!f) FAIL("cannot read /proc/self/maps");
    while (fgets(line, sizeof line, f))
        if (strstr(line, real)) found = 1;
    fclose(f);
    return found;
}

#define SYM(h, name) ((name##TYPE *)dlsym_or_die(h, #name))
static void *dlsym_or_die(void *h, const char *name) {
    void *p = dlsym(h, name);
    if (!p) FAIL("missing symbol %s: %s", name, dlerror());
    return p;
}

/* One instance's life on the library `h`; returns y_tip after the steps. */
static double simulate(void *h) {
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c = SYM(h, fmi2Instantiate)("dlcycle", fmi2CoSimulation, guid, uri, &cb, 0, 0);
    fmi2Real t_r = 1.0, y = 0.0, t = 0.0;
    int k;
    if (!c) FAIL("fmi2Instantiate returned NULL");
    if (SYM(h, fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0) > fmi2Warning ||
        SYM(h, fmi2EnterInitializationMode)(c) > fmi2Warning ||
        SYM(h, fmi2ExitInitializationMode)(c) > fmi2Warning)
        FAIL("initialisation failed");
    if (SYM(h, fmi2SetReal)(c, &vr_t_r, 1, &t_r) > fmi2Warning) FAIL("fmi2SetReal T_r failed");
    for (k = 0; k < steps; k++, t += 1e-3)
        if (SYM(h, fmi2DoStep)(c, t, 1e-3, 1) > fmi2Warning) FAIL("fmi2DoStep failed at t = %g", t);
    if (SYM(h, fmi2GetReal)(c, &vr_y_tip, 1, &y) > fmi2Warning) FAIL("fmi2GetReal y_tip failed");
    SYM(h, fmi2Terminate)(c);
    SYM(h, fmi2FreeInstance)(c);
    return y;
}

/* The second-thread variant: simulate, report, then stay alive until told to exit. */
typedef struct {
    void *h;
    double y;
    int done, may_exit;
    pthread_mutex_t m;
    pthread_cond_t cv;
} worker_t;

static void *worker(void *arg) {
    worker_t *w = arg;
    double y = simulate(w->h);
    pthread_mutex_lock(&w->m);
    w->y = y;
    w->done = 1;
    pthread_cond_broadcast(&w->cv);
    while (!w->may_exit) pthread_cond_wait(&w->cv, &w->m);
    pthread_mutex_unlock(&w->m);
    return NULL;
}

int main(int argc, char **argv) {
    int cycles, k;
    long rss_first = 0, rss_last = 0, rss_max = 0;
    double y_first = 0.0;
    if (argc != 8) FAIL("usage: dlcycle SO URI GUID CYCLES STEPS VR_T_R VR_Y_TIP");
    so_path = argv[1]; uri = argv[2]; guid = argv[3];
    cycles = atoi(argv[4]); steps = atoi(argv[5]);
    vr_t_r = (fmi2ValueReference)strtoul(argv[6], NULL, 10);
    vr_y_tip = (fmi2ValueReference)strtoul(argv[7], NULL, 10);
    for (k = 0; k < cycles; k++) {
        double y;
        void *h = dlopen(so_path, RTLD_NOW | RTLD_LOCAL);
        size_t f;
        if (!h) FAIL("dlopen: %s", dlerror());
        for (f = 0; f < FMI2_ALL_FUNCTIONS; f++) dlsym_or_die(h, fmi2_all_functions[f]);
        if (k % 2 == 0) {
            y = simulate(h);
            if (dlclose(h)) FAIL("dlclose: %s", dlerror());
            if (mapped(so_path)) FAIL("cycle %d: the library is still mapped after dlclose", k);
        } else {
            pthread_t th;
            worker_t w = {h, 0.0, 0, 0, PTHREAD_MUTEX_INITIALIZER, PTHREAD_COND_INITIALIZER};
            if (pthread_create(&th, NULL, worker, &w)) FAIL("pthread_create");
            pthread_mutex_lock(&w.m);
            while (!w.done) pthread_cond_wait(&w.cv, &w.m);
            pthread_mutex_unlock(&w.m);
            if (dlclose(h)) FAIL("dlclose: %s", dlerror());
            if (mapped(so_path))
                FAIL("cycle %d: the library stays mapped after dlclose while a thread that "
                     "called it lives (a thread-local destructor pins it)", k);
            pthread_mutex_lock(&w.m);
            w.may_exit = 1;
            pthread_cond_broadcast(&w.cv);
            pthread_mutex_unlock(&w.m);
            pthread_join(th, NULL);
            y = w.y;
        }
        if (k == 0) y_first = y;
        else if (memcmp(&y, &y_first, sizeof y) != 0)
            FAIL("cycle %d: y_tip = %.17g, cycle 0 gave %.17g", k, y, y_first);
        rss_last = rss_kib();
        if (k == 0) rss_first = rss_last;
        if (rss_last > rss_max) rss_max = rss_last;
    }
    printf("cycles=%d y_tip=%.17g rss_first_kib=%ld rss_last_kib=%ld rss_max_kib=%ld drift_kib=%ld\n",
           cycles, y_first, rss_first, rss_last, rss_max, rss_last - rss_first);
    if (rss_last - rss_first > 10 * 1024) FAIL("RSS grew by more than 10 MiB");
    return 0;
}
