/*
 * yardstick.c — a careful hand-written C implementation of sstruct's O(N) scheme, the
 * benchmark's yardstick (compiled by benches/rk4.rs with `gcc -O2 -lm`, timed in the same run).
 *
 * The same scheme as src/model/chain.rs and src/integrate.rs, so that the two trajectories
 * agree to rounding (about 1e-14 relative): the same model, state and RK4, written the way the
 * first release was (libm's atan, one Thomas sweep each way), while the Rust core now solves
 * the mass matrix by an explicit inverse (N <= 8) or a twisted factorization and evaluates its
 * own atan, which round differently in the last bits:
 *   state x = [p_0..p_N, v_0..v_N, y_m, v_m, E_diss, W_ext]  (node heights, velocities, drop
 *   mass, dissipated energy, external work);
 *   node mass matrix tridiagonal (diag 2(m/4 + J/l^2), ends half, off-diagonal m/4 - J/l^2),
 *   factored once (Thomas factors c_k, 1/w_k);
 *   joint forces a 3-point stencil, M(alpha) = (2 M0/pi) atan(f alpha) + k alpha + c0 alpha_dot;
 *   ground springs, gravity, tip loads, the pull-only cable of the impactor;
 *   classic RK4 over the whole state, committed only if every entry is finite.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    int n;
    double l, inv_l, m, g, c0, k_gnd_l, k_gnd_r;
    int impactor;
    double m_d, k_d, c_d, l_d;
    double *gain, *f, *k;             /* per joint, n - 1 */
    double mass_off;
    double *thomas_c, *thomas_inv_w;  /* per node, n + 1 */
    int dim;                          /* 2 (n + 1) + 4 */
    double *kx, *acc, *stage, *cur, *next;
} ys_chain;

/* scalars: l, m, J, c0, g, k_gnd_l, k_gnd_r, impactor (0/1), m_d, k_d, c_d, L_d */
ys_chain *ys_new(int n, const double *s, const double *m0, const double *k, const double *f)
{
    ys_chain *c = calloc(1, sizeof *c);
    if (!c || n < 2) { free(c); return NULL; }
    c->n = n;
    c->l = s[0]; c->inv_l = 1.0 / s[0]; c->m = s[1];
    double j = s[2];
    c->c0 = s[3]; c->g = s[4]; c->k_gnd_l = s[5]; c->k_gnd_r = s[6];
    c->impactor = s[7] != 0.0;
    c->m_d = s[8]; c->k_d = s[9]; c->c_d = s[10]; c->l_d = s[11];
    c->dim = 2 * (n + 1) + 4;
    c->gain = malloc((size_t)(n - 1) * sizeof(double));
    c->f = malloc((size_t)(n - 1) * sizeof(double));
    c->k = malloc((size_t)(n - 1) * sizeof(double));
    c->thomas_c = malloc((size_t)(n + 1) * sizeof(double));
    c->thomas_inv_w = malloc((size_t)(n + 1) * sizeof(double));
    c->kx = malloc((size_t)c->dim * sizeof(double));
    c->acc = malloc((size_t)c->dim * sizeof(double));
    c->stage = malloc((size_t)c->dim * sizeof(double));
    c->cur = malloc((size_t)c->dim * sizeof(double));
    c->next = malloc((size_t)c->dim * sizeof(double));
    for (int i = 0; i < n - 1; i++) {
        c->gain[i] = M_2_PI * m0[i];
        c->k[i] = k[i];
        c->f[i] = f[i];
    }
    double a = 0.25 * c->m, b = j / (c->l * c->l);
    c->mass_off = a - b;
    double c_prev = 0.0;
    for (int kk = 0; kk <= n; kk++) {
        double diag = (kk == 0 || kk == n) ? a + b : 2.0 * (a + b);
        double w = diag - c->mass_off * c_prev;
        c->thomas_inv_w[kk] = 1.0 / w;
        c_prev = c->mass_off / w;
        c->thomas_c[kk] = c_prev;
    }
    return c;
}

void ys_free(ys_chain *c)
{
    if (!c) return;
    free(c->gain); free(c->f); free(c->k); free(c->thomas_c); free(c->thomas_inv_w);
    free(c->kx); free(c->acc); free(c->stage); free(c->cur); free(c->next);
    free(c);
}

/* Generalised node forces (N) into q; returns the joint damper power c0 sum alpha_dot^2 (W). */
static double forces(const ys_chain *c, const double *p, const double *v, double t_tip,
                     double m_r, double *q)
{
    const int n = c->n;
    const double inv_l = c->inv_l, c0 = c->c0, w = c->m * c->g;
    double power = 0.0, s_prev = 0.0, s_cur = 0.0;
    q[0] = -0.5 * w;
    for (int i = 1; i < n; i++) {
        double alpha = (p[i + 1] - 2.0 * p[i] + p[i - 1]) * inv_l;
        double alpha_dot = (v[i + 1] - 2.0 * v[i] + v[i - 1]) * inv_l;
        double damping = c0 * alpha_dot;
        power += damping * alpha_dot;
        double s = (c->gain[i - 1] * atan(c->f[i - 1] * alpha) + c->k[i - 1] * alpha + damping)
                   * inv_l;
        q[i - 1] += 2.0 * s_cur - s_prev - s;
        s_prev = s_cur;
        s_cur = s;
        q[i] = -w;
    }
    q[n - 1] += 2.0 * s_cur - s_prev;
    q[n] = -0.5 * w - s_cur;
    double r = c->k_gnd_r * (p[1] - p[0]) * inv_l * inv_l;
    q[0] += r - c->k_gnd_l * p[0];
    q[1] -= r;
    double mr = m_r * inv_l;
    q[n] -= t_tip + mr;
    q[n - 1] += mr;
    return power;
}

/* Solves M_p x = b in place with the precomputed Thomas factors. */
static void solve_mass(const ys_chain *c, double *b)
{
    const int n = c->n;
    const double e = c->mass_off;
    double prev = 0.0;
    for (int kk = 0; kk <= n; kk++) {
        prev = (b[kk] - e * prev) * c->thomas_inv_w[kk];
        b[kk] = prev;
    }
    double next = b[n];
    for (int kk = n - 1; kk >= 0; kk--) {
        next = b[kk] - c->thomas_c[kk] * next;
        b[kk] = next;
    }
}

static void derivative(const ys_chain *c, const double *x, double t_r, double m_r, double *dx)
{
    const int n = c->n;
    const double *p = x, *v = x + n + 1;
    double *dp = dx, *a = dx + n + 1, *dext = dx + 2 * (n + 1);
    memcpy(dp, v, (size_t)(n + 1) * sizeof(double));
    double y_m = x[2 * (n + 1)], v_m = x[2 * (n + 1) + 1];
    double f_d = 0.0, dissipation = 0.0, dv_m = 0.0;
    if (c->impactor) {
        double e = p[n] - y_m - c->l_d;
        double e_dot = v[n] - v_m;
        if (e > 0.0) {
            f_d = c->k_d * e + c->c_d * e_dot;
            if (f_d < 0.0) f_d = 0.0;
        }
        double stored = c->k_d * (e > 0.0 ? e : 0.0);
        dissipation = (f_d - stored) * e_dot;
        dv_m = f_d / c->m_d - c->g;
    }
    double joint_power = forces(c, p, v, t_r + f_d, m_r, a);
    solve_mass(c, a);
    double omega_tip = (v[n] - v[n - 1]) * c->inv_l;
    dext[0] = c->impactor ? v_m : 0.0;
    dext[1] = dv_m;
    dext[2] = joint_power + dissipation;
    dext[3] = -t_r * v[n] - m_r * omega_tip;
}

/* `steps` classic RK4 steps of size h (s) from x, in place, under constant tip loads. A step
 * whose result is not finite is not committed and ends the run. Returns the steps done. */
long ys_steps(ys_chain *c, double *x, long steps, double h, double t_r, double m_r)
{
    const int d = c->dim;
    const double half = 0.5 * h, sixth = h / 6.0;
    double *k = c->kx, *acc = c->acc, *stage = c->stage;
    memcpy(c->cur, x, (size_t)d * sizeof(double));
    long done = 0;
    for (; done < steps; done++) {
        double *xc = c->cur, *nx = c->next;
        derivative(c, xc, t_r, m_r, k);
        for (int i = 0; i < d; i++) {
            acc[i] = k[i];
            stage[i] = xc[i] + half * k[i];
        }
        derivative(c, stage, t_r, m_r, k);
        for (int i = 0; i < d; i++) {
            acc[i] += 2.0 * k[i];
            stage[i] = xc[i] + half * k[i];
        }
        derivative(c, stage, t_r, m_r, k);
        for (int i = 0; i < d; i++) {
            acc[i] += 2.0 * k[i];
            stage[i] = xc[i] + h * k[i];
        }
        derivative(c, stage, t_r, m_r, k);
        double flag = 0.0;
        for (int i = 0; i < d; i++) {
            double vi = xc[i] + sixth * (acc[i] + k[i]);
            nx[i] = vi;
            flag += vi - vi;
        }
        if (flag != 0.0) break;
        c->cur = nx;
        c->next = xc;
    }
    memcpy(x, c->cur, (size_t)d * sizeof(double));
    return done;
}
