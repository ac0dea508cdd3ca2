//! The dense reference formulation: Eq. 6–13 transcribed with the paper's matrices.
//!
//! Coordinates `q = (y_l, theta_1, alpha_1 … alpha_{N−1})` (m, rad), dimension `N + 1`.
//! This is the readable transcription used to check the O(N) path in [`super::chain`]; it costs
//! O(N³) per evaluation and is never used to integrate.
//!
//! MODEL.md's corrections applied here: the joint law of Eq. 1 uses `2 M0/pi`; the gravity term
//! `(AB)ᵀ mu g` sits inside the bracket of Eq. 13; the 4th row of `D` is `[0 1 1 … 1]` in `q`
//! (the paper multiplies it by `B` again); `T_ext = (k_gnd_l y_l, k_gnd_r theta_1, T_r, M_r)`.

use super::loads::Loads;
use super::params::Params;
use nalgebra::{DMatrix, DVector};

/// The matrices of Section 3.1 for one set of parameters.
#[derive(Clone, Debug)]
pub struct DenseModel {
    /// Parameters the matrices were built from.
    pub params: Params,
    /// `A` (N × (N+1)): barycenter heights from `(y_l, theta_1 … theta_N)`, Eq. 6.
    pub a: DMatrix<f64>,
    /// `B` ((N+1) × (N+1)): `(y_l, theta_1 … theta_N)` from `q`, Eq. 7.
    pub b: DMatrix<f64>,
    /// `C` (N × (N+1)): absolute angles from `q`, Eq. 9.
    pub c: DMatrix<f64>,
    /// `D` (4 × (N+1)): `(y_l, theta_1, y_tip, theta_tip)` from `q`, Eq. 12.
    pub d: DMatrix<f64>,
    /// `E` ((N−1) × (N+1)): joint angles from `q`.
    pub e: DMatrix<f64>,
    /// Mass matrix `H = m (AB)ᵀ(AB) + J CᵀC` (Eq. 10), kg and kg m² blocks.
    pub h: DMatrix<f64>,
    /// Damping matrix `S = c0 EᵀE` (Eq. 13).
    pub s: DMatrix<f64>,
}

impl DenseModel {
    /// Builds the matrices exactly as the paper prints them (with MODEL.md's corrections).
    pub fn new(params: &Params) -> DenseModel {
        let n = params.n;
        let (l, nq) = (params.l, n + 1);
        // Eq. 6: y_k = y_l + l Σ_{j<k} theta_j + (l/2) theta_k
        let a = DMatrix::from_fn(n, nq, |r, col| match col {
            0 => 1.0,
            c if c < r + 1 => l,
            c if c == r + 1 => l / 2.0,
            _ => 0.0,
        });
        // Eq. 7: theta_k = theta_1 + Σ_{j<k} alpha_j
        let b = DMatrix::from_fn(nq, nq, |r, col| match (r, col) {
            (0, 0) => 1.0,
            (0, _) | (_, 0) => 0.0,
            (_, 1) => 1.0,
            (r, c) if c <= r => 1.0,
            _ => 0.0,
        });
        // Eq. 9: C is B without its first row
        let c = b.rows(1, n).into_owned();
        // Eq. 12: rows y_l, theta_1, y_tip = [1 l … l] B q, theta_tip = [0 1 … 1] q
        let mut tip_row = DMatrix::from_element(1, nq, l);
        tip_row[(0, 0)] = 1.0;
        let y_tip = &tip_row * &b;
        let d = DMatrix::from_fn(4, nq, |r, col| match r {
            0 => f64::from(col == 0),
            1 => f64::from(col == 1),
            2 => y_tip[(0, col)],
            _ => f64::from(col >= 1),
        });
        let e = DMatrix::from_fn(n - 1, nq, |r, col| f64::from(col == r + 2));
        let ab = &a * &b;
        let h = params.m * ab.transpose() * &ab + params.j * c.transpose() * &c;
        let s = params.c0 * e.transpose() * &e;
        DenseModel {
            params: params.clone(),
            a,
            b,
            c,
            d,
            e,
            h,
            s,
        }
    }

    /// Accelerations `q̈` from Eq. 13 at `(q, q̇)` with the total downward tip force `t_tip` (N)
    /// and tip torque `m_r` (N m): `H q̈ = −(S q̇ + Eᵀ M̄(E q) + Dᵀ T_ext + (AB)ᵀ mu g)`.
    pub fn accelerations(
        &self,
        q: &DVector<f64>,
        q_dot: &DVector<f64>,
        loads: Loads,
    ) -> DVector<f64> {
        let p = &self.params;
        let alpha = &self.e * q;
        let m_bar = DVector::from_fn(p.n - 1, |i, _| p.joint(i).torque(alpha[i]));
        let t_ext = DVector::from_vec(vec![
            p.k_gnd_l * q[0],
            p.k_gnd_r * q[1],
            loads.t_r,
            loads.m_r,
        ]);
        let mu_g = DVector::from_element(p.n, p.m * p.g);
        let ab = &self.a * &self.b;
        let rhs = -(&self.s * q_dot
            + self.e.transpose() * m_bar
            + self.d.transpose() * t_ext
            + ab.transpose() * mu_g);
        self.h
            .clone()
            .lu()
            .solve(&rhs)
            .expect("H is symmetric positive definite")
    }

    /// 2-norm condition number of `H`.
    pub fn cond_h(&self) -> f64 {
        let ev = self.h.clone().symmetric_eigen().eigenvalues;
        ev.max() / ev.min()
    }
}

/// Node heights `p` from coordinates `q` (Eq. 6 at the nodes): `p_0 = y_l`, `p_k = p_{k−1} + l theta_k`.
pub fn nodes_from_q(q: &[f64], l: f64) -> Vec<f64> {
    let n = q.len() - 1;
    let mut p = vec![0.0; n + 1];
    p[0] = q[0];
    let mut theta = q[1];
    for kk in 1..=n {
        if kk > 1 {
            theta += q[kk];
        }
        p[kk] = p[kk - 1] + l * theta;
    }
    p
}

/// Coordinates `q` from node heights `p`: `y_l = p_0`, `theta_1 = (p_1 − p_0)/l`,
/// `alpha_i = (p_{i+1} − 2 p_i + p_{i−1})/l`. Linear, so it maps velocities and accelerations too.
pub fn q_from_nodes(p: &[f64], l: f64) -> Vec<f64> {
    let n = p.len() - 1;
    let mut q = vec![0.0; n + 1];
    q[0] = p[0];
    q[1] = (p[1] - p[0]) / l;
    for i in 1..n {
        q[i + 1] = (p[i + 1] - 2.0 * p[i] + p[i - 1]) / l;
    }
    q
}
