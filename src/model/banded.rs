//! Symmetric pentadiagonal matrices in node heights: the tangent stiffness and damping of the
//! beam (every joint a 3-point stencil), built once per use by [`super::statics`] (Newton's
//! tangent, solved by banded Cholesky) and [`super::stability`] (the top eigenvalue of the
//! pencil with the mass matrix, by its inertia).

/// A symmetric pentadiagonal matrix in node heights: `d0[k]` on the diagonal, `d1[k]` at
/// `(k, k + 1)`, `d2[k]` at `(k, k + 2)`, each of the nodes' length (the entries past the band
/// are 0): the shape of every joint's 3-point stencil `EᵀE`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Pentadiagonal {
    /// The diagonal.
    pub d0: Vec<f64>,
    /// The first super-diagonal (its last entry 0).
    pub d1: Vec<f64>,
    /// The second super-diagonal (its last two entries 0).
    pub d2: Vec<f64>,
}

impl Pentadiagonal {
    /// The zero matrix on `nodes` nodes.
    pub fn zeros(nodes: usize) -> Pentadiagonal {
        Pentadiagonal {
            d0: vec![0.0; nodes],
            d1: vec![0.0; nodes],
            d2: vec![0.0; nodes],
        }
    }

    /// Sets every entry to 0.
    pub fn clear(&mut self) {
        for v in [&mut self.d0, &mut self.d1, &mut self.d2] {
            v.iter_mut().for_each(|x| *x = 0.0);
        }
    }

    /// Adds the clamp's ground springs (Eq. 15): `k_gnd_l` (N/m) on node 0, `k_gnd_r il2`
    /// (`il2 = 1/l²`) on the first link's angle `(p_1 − p_0)/l`.
    pub fn add_ground(&mut self, k_gnd_l: f64, k_gnd_r: f64, il2: f64) {
        let r = k_gnd_r * il2;
        self.d0[0] += k_gnd_l + r;
        self.d0[1] += r;
        self.d1[0] -= r;
    }

    /// Adds `s eᵀe` of the stencil `e = (1, −2, 1)` on nodes `i − 1, i, i + 1` (a joint's
    /// stiffness `s` = tangent/l², or its damper).
    pub fn add_stencil(&mut self, i: usize, s: f64) {
        self.d0[i - 1] += s;
        self.d0[i] += 4.0 * s;
        self.d0[i + 1] += s;
        self.d1[i - 1] -= 2.0 * s;
        self.d1[i] -= 2.0 * s;
        self.d2[i - 1] += s;
    }

    /// `y = A x`.
    pub fn times(&self, x: &[f64], y: &mut [f64]) {
        let n = self.d0.len() - 1;
        for k in 0..=n {
            let mut s = self.d0[k] * x[k];
            if k >= 1 {
                s += self.d1[k - 1] * x[k - 1];
            }
            if k >= 2 {
                s += self.d2[k - 2] * x[k - 2];
            }
            if k < n {
                s += self.d1[k] * x[k + 1];
            }
            if k + 1 < n {
                s += self.d2[k] * x[k + 2];
            }
            y[k] = s;
        }
    }

    /// Number of eigenvalues of the pencil `(A, M)` below `sigma` (`M` tridiagonal with
    /// diagonal `m_diag` and constant off-diagonal `m_off`, positive definite): by Sylvester's
    /// law of inertia, the number of negative pivots of the `LDLᵀ` factorization of
    /// `A − sigma M`, O(N). `None` if a pivot is not finite.
    pub fn count_below(&self, m_diag: &[f64], m_off: f64, sigma: f64) -> Option<usize> {
        let n = self.d0.len() - 1;
        let mut negative = 0;
        // the last two columns' pivots d and multipliers l1 = L(j+1, j), l2 = L(j+2, j)
        let (mut d1, mut l1_1, mut l2_1) = (1.0, 0.0, 0.0); // column j − 1
        let (mut d2, mut l2_2) = (1.0, 0.0); // column j − 2
        for (j, (&a_jj, &m_jj)) in self.d0.iter().zip(m_diag).enumerate() {
            let a0 = a_jj - sigma * m_jj;
            let mut d = a0 - l1_1 * l1_1 * d1 - l2_2 * l2_2 * d2;
            if d == 0.0 {
                // an eigenvalue at sigma itself: count it as below (the bisection keeps an
                // upper bound), and go on with a pivot of the right sign
                d = -f64::EPSILON * (a0.abs() + f64::MIN_POSITIVE);
            }
            if !d.is_finite() {
                return None;
            }
            if d < 0.0 {
                negative += 1;
            }
            let (l1, l2) = if j < n {
                let a1 = self.d1[j] - sigma * m_off;
                let l1 = (a1 - l2_1 * l1_1 * d1) / d;
                let l2 = if j + 1 < n { self.d2[j] / d } else { 0.0 };
                (l1, l2)
            } else {
                (0.0, 0.0)
            };
            (d2, l2_2) = (d1, l2_1);
            (d1, l1_1, l2_1) = (d, l1, l2);
        }
        Some(negative)
    }

    /// Banded Cholesky `K = L Lᵀ` (bandwidth 2), then solves `K x = b` in place.
    pub fn factor_and_solve(&mut self, b: &mut [f64]) {
        let n = self.d0.len();
        // L's diagonal, first and second sub-diagonals overwrite d0, d1, d2.
        for i in 0..n {
            let e1m = if i >= 1 { self.d1[i - 1] } else { 0.0 };
            let e2m = if i >= 2 { self.d2[i - 2] } else { 0.0 };
            let e2m1 = if i >= 1 { self.d2[i - 1] } else { 0.0 };
            let dii = (self.d0[i] - e1m * e1m - e2m * e2m).sqrt();
            self.d0[i] = dii;
            self.d1[i] = (self.d1[i] - e2m1 * e1m) / dii;
            self.d2[i] /= dii;
        }
        for i in 0..n {
            let mut y = b[i];
            if i >= 1 {
                y -= self.d1[i - 1] * b[i - 1];
            }
            if i >= 2 {
                y -= self.d2[i - 2] * b[i - 2];
            }
            b[i] = y / self.d0[i];
        }
        for i in (0..n).rev() {
            let mut x = b[i];
            if i + 1 < n {
                x -= self.d1[i] * b[i + 1];
            }
            if i + 2 < n {
                x -= self.d2[i] * b[i + 2];
            }
            b[i] = x / self.d0[i];
        }
    }
}
