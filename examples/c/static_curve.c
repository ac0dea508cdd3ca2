/*
 * The static stiffness curve of the 6-link beam (the paper's Fig. 11) through the native C
 * API: tip deflection under tip loads T_r from -4 N to 6 N (positive pushes the tip down),
 * gravity included. Below the preload (about 3 N, where every joint of the prototype yields)
 * the beam is stiff; beyond it the deflection grows fast.
 *
 * Output: "T_r <N> deflection <m>" per load, then the secant stiffness below and above the
 * yield load. Run by tests/c_programs.rs.
 */
#include "sstruct.h"

#include <stdio.h>

#define POINTS 21

int main(void)
{
    SstructModel *m = sstruct_new(6);
    if (m == NULL) {
        fprintf(stderr, "static_curve: %s\n", sstruct_last_error(NULL));
        return 1;
    }
    double t_r[POINTS], deflection[POINTS];
    for (int k = 0; k < POINTS; k++) {
        t_r[k] = -4.0 + 0.5 * k;
    }
    int code = sstruct_static_curve(m, t_r, POINTS, deflection);
    if (code != SSTRUCT_OK) {
        fprintf(stderr, "static_curve: %d %s\n", code, sstruct_last_error(m));
        sstruct_free(m);
        return 1;
    }
    for (int k = 0; k < POINTS; k++) {
        printf("T_r %.17g deflection %.17g\n", t_r[k], deflection[k]);
    }
    /* secant stiffness T_r / |deflection| (N/m) at 2 N (index 12) and 6 N (index 20) */
    printf("stiffness_2N %.17g\n", t_r[12] / -deflection[12]);
    printf("stiffness_6N %.17g\n", t_r[20] / -deflection[20]);
    sstruct_free(m);
    return 0;
}
