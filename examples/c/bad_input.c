/*
 * Bad input through the native C API: every misuse gets its documented SstructStatus code and
 * a message naming the cause, never a crash, and leaves the model usable.
 *
 * Prints one "ok <case>" line per check passed and "FAIL <case> ..." otherwise; exits with
 * status 1 if any check failed. Run by tests/c_programs.rs (and clean under valgrind).
 */
#include "sstruct.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

static int failures = 0;
static int passed = 0;

static void report(int good, const char *what, const char *detail)
{
    if (good) {
        passed++;
        printf("ok %s\n", what);
    } else {
        failures++;
        printf("FAIL %s: %s\n", what, detail);
    }
}

/* `code` is `expected`; for a failure, the message of `m` also names the function and
 * contains `needle` (successful calls leave the last failure's message unchanged). */
static void expect(const SstructModel *m, int code, int expected, const char *needle,
                   const char *what)
{
    char detail[1024];
    const char *msg = sstruct_last_error(m);
    int good = code == expected && msg != NULL;
    if (good && expected != SSTRUCT_OK) {
        good = strncmp(msg, "sstruct_", 8) == 0 && strstr(msg, needle) != NULL;
    }
    snprintf(detail, sizeof detail, "code %d (expected %d), message \"%s\" (expected to contain \"%s\")",
             code, expected, msg ? msg : "(null)", needle);
    report(good, what, detail);
}

static void expect_true(int cond, const char *what)
{
    report(cond, what, "condition false");
}

int main(void)
{
    /* ---- construction ---- */
    expect_true(sstruct_new(0) == NULL, "sstruct_new(0) is NULL");
    expect_true(sstruct_new(1) == NULL, "sstruct_new(1) is NULL");
    expect_true(sstruct_new((size_t)SSTRUCT_MAX_LINKS + 1) == NULL, "sstruct_new(MAX+1) is NULL");
    expect_true(sstruct_new(SIZE_MAX) == NULL, "sstruct_new(SIZE_MAX) is NULL, nothing allocated");
    expect_true(strstr(sstruct_last_error(NULL), "NULL") != NULL, "sstruct_last_error(NULL) explains");

    /* ---- NULL handle ---- */
    double v = 42.0;
    uint32_t vr = 7;
    size_t len = 9;
    expect_true(sstruct_set(NULL, "T_r", 1.0) == SSTRUCT_ERR_NULL, "set(NULL handle)");
    expect_true(sstruct_get(NULL, "y_tip", &v) == SSTRUCT_ERR_NULL && v == 42.0, "get(NULL handle)");
    expect_true(sstruct_initialize(NULL) == SSTRUCT_ERR_NULL, "initialize(NULL handle)");
    expect_true(sstruct_step(NULL, 1e-3) == SSTRUCT_ERR_NULL, "step(NULL handle)");
    expect_true(sstruct_step_to(NULL, 1e-3) == SSTRUCT_ERR_NULL, "step_to(NULL handle)");
    expect_true(isnan(sstruct_time(NULL)), "time(NULL handle) is NaN");
    expect_true(sstruct_vr(NULL, "y_tip", &vr) == SSTRUCT_ERR_NULL && vr == 7, "vr(NULL handle)");
    expect_true(sstruct_get_vr(NULL, 0, &v) == SSTRUCT_ERR_NULL, "get_vr(NULL handle)");
    expect_true(sstruct_set_vr(NULL, 0, 1.0) == SSTRUCT_ERR_NULL, "set_vr(NULL handle)");
    expect_true(sstruct_array_len(NULL, "theta", &len) == SSTRUCT_ERR_NULL && len == 9, "array_len(NULL handle)");
    expect_true(sstruct_get_array(NULL, "theta", &v, 1) == SSTRUCT_ERR_NULL, "get_array(NULL handle)");
    expect_true(sstruct_set_array(NULL, "M0", &v, 1) == SSTRUCT_ERR_NULL, "set_array(NULL handle)");
    expect_true(sstruct_n_links(NULL) == 0 && sstruct_n_variables(NULL) == 0, "counts(NULL handle) are 0");
    expect_true(sstruct_variable_name(NULL, 0) == NULL, "variable_name(NULL handle)");
    expect_true(sstruct_variable_description(NULL, 0) == NULL, "variable_description(NULL handle)");
    expect_true(sstruct_variable_unit(NULL, 0) == NULL, "variable_unit(NULL handle)");
    expect_true(sstruct_variable_causality(NULL, 0) == NULL, "variable_causality(NULL handle)");
    expect_true(sstruct_static_curve(NULL, &v, 1, &v) == SSTRUCT_ERR_NULL, "static_curve(NULL handle)");
    expect_true(sstruct_clone(NULL) == NULL, "clone(NULL handle)");
    expect_true(sstruct_reset(NULL) == SSTRUCT_ERR_NULL, "reset(NULL handle)");
    expect_true(sstruct_is_initialized(NULL) == SSTRUCT_ERR_NULL, "is_initialized(NULL handle)");
    sstruct_free(NULL);
    expect_true(1, "free(NULL) is a no-op");

    SstructModel *m = sstruct_new(6);
    if (m == NULL) {
        printf("FAIL sstruct_new(6) returned NULL: %s\n", sstruct_last_error(NULL));
        return 1;
    }
    expect_true(strcmp(sstruct_last_error(m), "") == 0, "a fresh handle has no message");

    /* ---- NULL arguments ---- */
    expect(m, sstruct_set(m, NULL, 1.0), SSTRUCT_ERR_NULL, "name is NULL", "set(NULL name)");
    expect(m, sstruct_get(m, NULL, &v), SSTRUCT_ERR_NULL, "name is NULL", "get(NULL name)");
    expect(m, sstruct_get(m, "y_tip", NULL), SSTRUCT_ERR_NULL, "value is NULL", "get(NULL value)");
    expect(m, sstruct_vr(m, "y_tip", NULL), SSTRUCT_ERR_NULL, "vr is NULL", "vr(NULL out)");
    expect(m, sstruct_get_vr(m, 0, NULL), SSTRUCT_ERR_NULL, "value is NULL", "get_vr(NULL value)");
    expect(m, sstruct_array_len(m, NULL, &len), SSTRUCT_ERR_NULL, "base is NULL", "array_len(NULL base)");
    expect(m, sstruct_get_array(m, "theta", NULL, 6), SSTRUCT_ERR_NULL, "theta is NULL", "get_array(NULL out)");
    expect(m, sstruct_set_array(m, "M0", NULL, 5), SSTRUCT_ERR_NULL, "values is NULL", "set_array(NULL values)");
    expect(m, sstruct_static_curve(m, NULL, 3, &v), SSTRUCT_ERR_NULL, "t_r is NULL", "static_curve(NULL t_r)");
    expect(m, sstruct_static_curve(m, &v, 1, NULL), SSTRUCT_ERR_NULL, "deflection is NULL", "static_curve(NULL deflection)");

    /* ---- unknown names ---- */
    expect(m, sstruct_set(m, "nope", 1.0), SSTRUCT_ERR_UNKNOWN_NAME, "nope", "set(unknown name)");
    expect(m, sstruct_get(m, "nope", &v), SSTRUCT_ERR_UNKNOWN_NAME, "nope", "get(unknown name)");
    expect(m, sstruct_get(m, "M0[0]", &v), SSTRUCT_ERR_UNKNOWN_NAME, "M0[0]", "get(index 0)");
    expect(m, sstruct_get(m, "M0[6]", &v), SSTRUCT_ERR_UNKNOWN_NAME, "M0[6]", "get(index past the joints)");
    expect(m, sstruct_get(m, "theta[7]", &v), SSTRUCT_ERR_UNKNOWN_NAME, "theta[7]", "get(index past the links)");
    expect(m, sstruct_get(m, "y_tip[1]", &v), SSTRUCT_ERR_UNKNOWN_NAME, "y_tip[1]", "get(index on a scalar)");
    expect(m, sstruct_get(m, "\xff\xfe", &v), SSTRUCT_ERR_UNKNOWN_NAME, "UTF-8", "get(invalid UTF-8)");
    expect(m, sstruct_vr(m, "nope", &vr), SSTRUCT_ERR_UNKNOWN_NAME, "nope", "vr(unknown name)");
    uint32_t n_vars = (uint32_t)sstruct_n_variables(m);
    expect(m, sstruct_get_vr(m, n_vars, &v), SSTRUCT_ERR_UNKNOWN_NAME, "value reference", "get_vr(vr out of range)");
    expect(m, sstruct_set_vr(m, UINT32_MAX, 1.0), SSTRUCT_ERR_UNKNOWN_NAME, "value reference", "set_vr(vr out of range)");
    expect_true(sstruct_variable_name(m, n_vars) == NULL, "variable_name(vr out of range) is NULL");
    expect(m, SSTRUCT_ERR_UNKNOWN_NAME, SSTRUCT_ERR_UNKNOWN_NAME, "value reference", "variable_name(vr out of range) explains");
    expect(m, sstruct_get_array(m, "theta[1]", &v, 1), SSTRUCT_ERR_UNKNOWN_NAME, "without an index", "get_array(indexed name)");

    /* ---- not settable ---- */
    expect(m, sstruct_set(m, "y_tip", 1.0), SSTRUCT_ERR_NOT_SETTABLE, "output", "set(an output)");
    expect(m, sstruct_set(m, "theta[2]", 0.1), SSTRUCT_ERR_NOT_SETTABLE, "output", "set(an indexed output)");
    expect(m, sstruct_set(m, "h_stable", 1e-6), SSTRUCT_ERR_NOT_SETTABLE, "calculated", "set(a calculated parameter)");
    expect(m, sstruct_set(m, "N", 7.0), SSTRUCT_ERR_NOT_SETTABLE, "sstruct_new", "set(N)");
    expect(m, sstruct_set(m, "time", 1.0), SSTRUCT_ERR_NOT_SETTABLE, "independent", "set(time)");

    /* ---- invalid values ---- */
    expect(m, sstruct_set(m, "T_r", NAN), SSTRUCT_ERR_INVALID_VALUE, "finite", "set(input NaN)");
    expect(m, sstruct_set(m, "M_r", INFINITY), SSTRUCT_ERR_INVALID_VALUE, "finite", "set(input +inf)");
    expect(m, sstruct_set(m, "M0[1]", -INFINITY), SSTRUCT_ERR_INVALID_VALUE, "finite", "set(parameter -inf)");
    expect(m, sstruct_set(m, "m", -1.0), SSTRUCT_ERR_INVALID_VALUE, "m", "set(negative mass)");
    expect(m, sstruct_set(m, "impactor", 0.5), SSTRUCT_ERR_INVALID_VALUE, "Boolean", "set(Boolean 0.5)");
    double t_r[3] = {1.0, NAN, 2.0};
    double out[3] = {7.0, 7.0, 7.0};
    expect(m, sstruct_static_curve(m, t_r, 3, out), SSTRUCT_ERR_INVALID_VALUE, "t_r[1]", "static_curve(NaN load)");
    expect_true(out[0] == 7.0 && out[2] == 7.0, "static_curve writes nothing on failure");
    double m0_bad[5] = {2.72, 1.91, -1.0, 0.80, 0.39};
    expect(m, sstruct_set_array(m, "M0", m0_bad, 5), SSTRUCT_ERR_INVALID_VALUE, "M0[3]", "set_array(one bad element)");
    sstruct_get(m, "M0[1]", &v);
    expect_true(v == 2.72, "set_array is all or nothing");

    /* ---- lengths ---- */
    double theta[6];
    expect(m, sstruct_get_array(m, "theta", theta, 5), SSTRUCT_ERR_LENGTH, "6 elements", "get_array(short buffer)");
    expect(m, sstruct_set_array(m, "M0", m0_bad, 4), SSTRUCT_ERR_LENGTH, "5 elements", "set_array(wrong length)");

    /* ---- wrong state ---- */
    expect(m, sstruct_step(m, 1e-3), SSTRUCT_ERR_NOT_INITIALIZED, "sstruct_initialize", "step before initialize");
    expect(m, sstruct_step_to(m, 1e-3), SSTRUCT_ERR_NOT_INITIALIZED, "sstruct_initialize", "step_to before initialize");
    expect_true(sstruct_is_initialized(m) == 0, "is_initialized is 0 before");

    /* an inconsistent model is refused at initialisation, naming the parameter */
    expect(m, sstruct_set(m, "h_int", 1e-2), SSTRUCT_OK, "", "set(h_int = 1e-2) is accepted alone");
    expect(m, sstruct_initialize(m), SSTRUCT_ERR_INVALID_MODEL, "h_int", "initialize(h_int above the stability limit)");
    expect(m, sstruct_set(m, "h_int", 1e-5), SSTRUCT_OK, "", "set(h_int back) succeeds");
    expect_true(strstr(sstruct_last_error(m), "h_int") != NULL, "a success keeps the last failure's message");

    expect(m, sstruct_initialize(m), SSTRUCT_OK, "", "initialize");
    expect(m, sstruct_initialize(m), SSTRUCT_ERR_ALREADY_INITIALIZED, "already", "initialize twice");
    expect(m, sstruct_set(m, "M0[2]", 2.0), SSTRUCT_ERR_NOT_SETTABLE, "after initialisation", "set(parameter after initialize)");
    expect(m, sstruct_set(m, "T_r", 0.5), SSTRUCT_OK, "", "set(input after initialize)");

    /* ---- bad steps ---- */
    double t0 = sstruct_time(m);
    expect(m, sstruct_step(m, -1e-3), SSTRUCT_ERR_INVALID_VALUE, "dt", "step(negative dt)");
    expect(m, sstruct_step(m, 0.0), SSTRUCT_ERR_INVALID_VALUE, "dt", "step(zero dt)");
    expect(m, sstruct_step(m, NAN), SSTRUCT_ERR_INVALID_VALUE, "dt", "step(NaN dt)");
    expect(m, sstruct_step(m, INFINITY), SSTRUCT_ERR_INVALID_VALUE, "dt", "step(infinite dt)");
    expect(m, sstruct_step(m, 1e300), SSTRUCT_ERR_INVALID_VALUE, "substeps", "step(absurdly long dt)");
    expect(m, sstruct_step_to(m, t0), SSTRUCT_ERR_INVALID_VALUE, "t_end", "step_to(the current time)");
    expect_true(sstruct_time(m) == t0, "refused steps leave the time alone");

    /* divergence: a 1 MN tip load bends the beam past pi/2 within one step */
    expect(m, sstruct_step(m, 1e-3), SSTRUCT_OK, "", "a good step");
    double t1 = sstruct_time(m), y1, y2;
    sstruct_get(m, "y_tip", &y1);
    expect(m, sstruct_set(m, "T_r", 1e6), SSTRUCT_OK, "", "set(T_r = 1e6 N)");
    expect(m, sstruct_step(m, 1e-2), SSTRUCT_ERR_STEP_FAILED, "restored", "step(diverging)");
    sstruct_get(m, "y_tip", &y2);
    expect_true(sstruct_time(m) == t1 && y2 == y1, "a failed step restores the state and time");
    expect(m, sstruct_set(m, "T_r", 0.0), SSTRUCT_OK, "", "set(T_r = 0) after the failure");
    expect(m, sstruct_step(m, 1e-3), SSTRUCT_OK, "", "the model steps again after a failed step");

    /* ---- reset makes it new ---- */
    expect(m, sstruct_reset(m), SSTRUCT_OK, "", "reset");
    expect_true(strcmp(sstruct_last_error(m), "") == 0, "reset forgets the message");
    expect_true(sstruct_is_initialized(m) == 0 && sstruct_time(m) == 0.0, "reset: not initialised, t = 0");
    expect(m, sstruct_set(m, "M0[2]", 2.0), SSTRUCT_OK, "", "reset: parameters settable again");

    sstruct_free(m);
    printf("%d passed, %d failed\n", passed, failures);
    return failures == 0 ? 0 : 1;
}
