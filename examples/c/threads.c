/*
 * Distinct handles are independent: four threads, each with its own SstructModel and its own
 * tip load, step the impact rig at the same time, and each gets bit for bit what the same
 * model gives when run alone. (A single handle is not thread-safe and is never shared here.)
 *
 * Output: "load <T_r> serial <y_tip> threaded <y_tip>" per model, then "identical <0|1>".
 * Run by tests/c_programs.rs; clean under valgrind --tool=helgrind.
 */
#define _POSIX_C_SOURCE 200809L

#include "sstruct.h"

#include <pthread.h>
#include <stdio.h>
#include <string.h>

#define MODELS 4
#define STEPS 300
static const double dt = 1e-3;

typedef struct {
    double t_r;   /* tip load (N), positive down */
    double y_tip; /* tip height after STEPS steps (m), NaN-free on success */
    int code;     /* first failing status, or SSTRUCT_OK */
} Run;

static void *simulate(void *arg)
{
    Run *run = arg;
    SstructModel *m = sstruct_new(6);
    run->code = m == NULL ? SSTRUCT_ERR_NULL : SSTRUCT_OK;
    if (run->code == SSTRUCT_OK) {
        run->code = sstruct_set(m, "impactor", 1.0);
    }
    if (run->code == SSTRUCT_OK) {
        run->code = sstruct_set(m, "T_r", run->t_r);
    }
    if (run->code == SSTRUCT_OK) {
        run->code = sstruct_initialize(m);
    }
    for (int k = 1; k <= STEPS && run->code == SSTRUCT_OK; k++) {
        run->code = sstruct_step_to(m, k * dt);
    }
    if (run->code == SSTRUCT_OK) {
        run->code = sstruct_get(m, "y_tip", &run->y_tip);
    }
    sstruct_free(m);
    return NULL;
}

int main(void)
{
    Run serial[MODELS], threaded[MODELS];
    for (int i = 0; i < MODELS; i++) {
        serial[i] = (Run){.t_r = 0.5 * i, .y_tip = 0.0, .code = SSTRUCT_OK};
        threaded[i] = serial[i];
        simulate(&serial[i]);
    }
    pthread_t threads[MODELS];
    int started = 0;
    for (int i = 0; i < MODELS; i++) {
        if (pthread_create(&threads[i], NULL, simulate, &threaded[i]) == 0) {
            started++;
        } else {
            threaded[i].code = SSTRUCT_ERR_PANIC;
            break;
        }
    }
    for (int i = 0; i < started; i++) {
        pthread_join(threads[i], NULL);
    }
    int identical = started == MODELS;
    for (int i = 0; i < MODELS; i++) {
        printf("load %g serial %.17g threaded %.17g codes %d %d\n", serial[i].t_r, serial[i].y_tip,
               threaded[i].y_tip, serial[i].code, threaded[i].code);
        identical = identical && serial[i].code == SSTRUCT_OK && threaded[i].code == SSTRUCT_OK &&
                    memcmp(&serial[i].y_tip, &threaded[i].y_tip, sizeof(double)) == 0;
    }
    printf("identical %d\n", identical);
    return identical ? 0 : 1;
}
