/*
 * The robot at the clamp through the native C API (issue 18): the hand clamped against a wall,
 * the study's rigid link, a stiff servo and force detection, set by name; every bad robot
 * parameter (m_R <= 0, negative speeds and times, a_brake <= 0, NaN) refused by name. Steps to
 * the end of the stop and prints the peak and held contact forces, the detection time and the
 * travel, with the closed form F_detect + K_H v_R t_react + K_H v_R^2/(2 a_brake).
 *
 * Usage: robot
 * Output: one "key value" line per result with 17 significant digits (tests/c_programs.rs
 * compares them with the Rust core's); each refusal's message on stderr.
 */
#include "sstruct.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static void check(SstructModel *m, int code, const char *what)
{
    if (code != SSTRUCT_OK) {
        fprintf(stderr, "robot: %s failed with code %d: %s\n", what, code, sstruct_last_error(m));
        sstruct_free(m);
        exit(EXIT_FAILURE);
    }
}

int main(void)
{
    SstructModel *m = sstruct_new(6);
    if (m == NULL) {
        fprintf(stderr, "robot: sstruct_new: %s\n", sstruct_last_error(NULL));
        return EXIT_FAILURE;
    }
    /* each bad value is refused by name and leaves the model as it was */
    const struct { const char *name; double value; } bad[] = {
        {"m_R", 0.0}, {"m_R", -1.0}, {"v_R", -0.1}, {"omega_R", -1.0}, {"F_R_max", 0.0},
        {"F_detect", -1.0}, {"alpha_detect", NAN}, {"t_react", -0.01}, {"a_brake", 0.0},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        if (sstruct_set(m, bad[i].name, bad[i].value) != SSTRUCT_ERR_INVALID_VALUE) {
            fprintf(stderr, "robot: %s = %g was not refused\n", bad[i].name, bad[i].value);
            return EXIT_FAILURE;
        }
        fprintf(stderr, "refused: %s\n", sstruct_last_error(m));
    }
    const struct { const char *name; double value; } set[] = {
        {"contact", 1}, {"clamped", 1}, {"m_H", 0.6}, {"K_H", 75e3}, {"v_H", 0.0}, {"d_H", 1e-3},
        {"k_gnd_l", 1e9}, {"k_gnd_r", 1e7}, {"g", 0.0}, {"robot", 1}, {"omega_R", 1e4},
        {"F_R_max", 1e9}, {"v_R", 0.05}, {"F_detect", 20.0}, {"t_react", 0.02}, {"a_brake", 5.0},
        {"h_int", 2e-6}, {"locate_events", 1},
    };
    for (size_t i = 0; i < sizeof set / sizeof set[0]; i++)
        check(m, sstruct_set(m, set[i].name, set[i].value), set[i].name);
    char name[16];
    for (int i = 1; i <= 5; i++) {
        snprintf(name, sizeof name, "k[%d]", i);
        check(m, sstruct_set(m, name, 1e7), name);
    }
    check(m, sstruct_initialize(m), "sstruct_initialize");
    for (int k = 1; k <= 66; k++)
        check(m, sstruct_step_to(m, 1e-3 * k), "sstruct_step_to");
    const char *keys[] = {"F_c_max", "F_c_end", "t_detect", "d_R", "detected", "stopped",
                          "E_balance"};
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
        double v;
        check(m, sstruct_get(m, keys[i], &v), keys[i]);
        printf("%s %.17g\n", keys[i], v);
    }
    printf("formula %.17g\n", 20.0 + 75e3 * 0.05 * 0.02 + 75e3 * 0.05 * 0.05 / (2 * 5.0));
    sstruct_free(m);
    return EXIT_SUCCESS;
}
