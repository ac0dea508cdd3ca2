/*
 * The paper's impact rig (Section 3.3) through the native C API: a 0.220 kg mass dropped on a
 * pull-only cable hanging from the tip of the 6-link beam (impactor = 1, every other parameter
 * at its default), stepped for 1 s in steps of 1e-4 s (10 RK4 substeps of h_int = 1e-5 s each).
 * Prints the peak cable force F_d and when it occurs, and the lowest tip height y_tip and when.
 *
 * Usage: impact [t_end_s [dt_s]]   (defaults 1 and 1e-4)
 * Output: one "key value" line per result, values with 17 significant digits so that the test
 * (tests/c_programs.rs) can compare them with the Rust core's to rounding.
 */
#include "sstruct.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static void check(SstructModel *m, int code, const char *what)
{
    if (code != SSTRUCT_OK) {
        fprintf(stderr, "impact: %s failed with code %d: %s\n", what, code, sstruct_last_error(m));
        sstruct_free(m);
        exit(EXIT_FAILURE);
    }
}

int main(int argc, char **argv)
{
    double t_end = argc > 1 ? atof(argv[1]) : 1.0;
    double dt = argc > 2 ? atof(argv[2]) : 1e-4;
    if (!(t_end > 0.0 && dt > 0.0)) {
        fprintf(stderr, "usage: impact [t_end_s [dt_s]] with both > 0\n");
        return EXIT_FAILURE;
    }

    SstructModel *m = sstruct_new(6);
    if (m == NULL) {
        fprintf(stderr, "impact: sstruct_new: %s\n", sstruct_last_error(NULL));
        return EXIT_FAILURE;
    }
    check(m, sstruct_set(m, "impactor", 1.0), "sstruct_set(impactor)");
    check(m, sstruct_initialize(m), "sstruct_initialize");

    /* value references once, then the hot loop reads by number */
    uint32_t vr_f_d, vr_y_tip;
    check(m, sstruct_vr(m, "F_d", &vr_f_d), "sstruct_vr(F_d)");
    check(m, sstruct_vr(m, "y_tip", &vr_y_tip), "sstruct_vr(y_tip)");

    double f_d, y_tip;
    check(m, sstruct_get_vr(m, vr_f_d, &f_d), "sstruct_get_vr(F_d)");
    check(m, sstruct_get_vr(m, vr_y_tip, &y_tip), "sstruct_get_vr(y_tip)");
    double y_tip_0 = y_tip;
    double peak = f_d, t_peak = sstruct_time(m);
    double y_min = y_tip, t_min = sstruct_time(m);

    long steps = lround(t_end / dt);
    for (long k = 1; k <= steps; k++) {
        check(m, sstruct_step(m, dt), "sstruct_step");
        check(m, sstruct_get_vr(m, vr_f_d, &f_d), "sstruct_get_vr(F_d)");
        check(m, sstruct_get_vr(m, vr_y_tip, &y_tip), "sstruct_get_vr(y_tip)");
        if (f_d > peak) {
            peak = f_d;
            t_peak = sstruct_time(m);
        }
        if (y_tip < y_min) {
            y_min = y_tip;
            t_min = sstruct_time(m);
        }
    }

    printf("steps %ld\n", steps);
    printf("dt %.17g\n", dt);
    printf("t_final %.17g\n", sstruct_time(m));
    printf("y_tip_0 %.17g\n", y_tip_0);
    printf("peak_F_d %.17g\n", peak);
    printf("t_peak %.17g\n", t_peak);
    printf("min_y_tip %.17g\n", y_min);
    printf("t_min %.17g\n", t_min);
    fprintf(stderr, "peak F_d = %.4f N at t = %.4f s; min y_tip = %.2f mm at t = %.4f s\n",
            peak, t_peak, 1e3 * y_min, t_min);
    sstruct_free(m);
    return EXIT_SUCCESS;
}
