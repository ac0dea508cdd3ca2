//! The node mass matrix's solve, `M_p x = b`, by a twisted ("burn at both ends") factorization.
//!
//! `M_p` is tridiagonal with a constant off-diagonal `e` and a mirror-symmetric diagonal
//! (`d_k = d_{N−k}`: the end nodes carry half a link, the interior ones two halves). Classic
//! Thomas elimination runs one sweep from node 0 to node N and one back, and each sweep is a
//! chain of dependent multiply–subtracts: its latency, not the arithmetic, bounds the solve
//! (issue 12's profile: 28 % of an RK4 step at N = 600). Eliminating from **both** ends at once
//! and meeting at the twist node `m = ⌈N/2⌉` gives two independent chains of half the length
//! (a twisted factorization, as in Parlett & Dhillon, *Linear Algebra Appl.* 309, 2000), and the
//! mirror symmetry makes the lower chain's factors the upper chain's, node `N − j` using those of
//! node `j`:
//!
//! ```text
//! u_0 = d_0,  c_j = e/u_j,  u_j = d_j − e c_{j−1}          pivots from the top (j < m)
//! y_j = b_j − c_{j−1} y_{j−1},   ȳ_{N−j} = b_{N−j} − c_{j−1} ȳ_{N−j+1}   both sweeps
//! x_m = (b_m − c_{m−1} y_{m−1} − c_{N−m−1} ȳ_{m+1}) / (d_m − e (c_{m−1} + c_{N−m−1}))
//! x_j = y_j/u_j − c_j x_{j+1},   x_{N−j} = ȳ_{N−j}/u_j − c_j x_{N−j−1}     back, outwards
//! ```
//!
//! A beam of at most [`DENSE_MAX`] links skips the sweeps altogether: [`MassSolver`] keeps
//! `M_p⁻¹` (at most 9 × 9, its columns solved once by the twisted factorization) and multiplies
//! by it, all products at once and two short sums per row: the rig's RK4 stages wait on the
//! solve, and a product has a fraction of a sweep's latency.
//!
//! `M_p` is symmetric positive definite and diagonally dominant (`2|e| ≤ d` in the interior),
//! so in exact arithmetic every pivot is positive and the elimination is as stable from either
//! end; in floating point a pivot can still overflow or be lost to round-off, and then the
//! matrix is refused ([`NotPositiveDefinite`]). No allocation;
//! the same operations in the same order for every caller, so the result is the same bits
//! whether `N` is known at compile time or not.

/// The factors of a mirror-symmetric tridiagonal matrix of `N + 1` rows, for [`Twisted::solve`].
#[derive(Clone, Debug)]
pub struct Twisted {
    /// `c_{j−1}` of row `j` (`j < m`; 0 for `j = 0`): the forward sweeps' multipliers.
    lower: Vec<f64>,
    /// `1/u_j` (`j < m`), per row.
    inv_pivot: Vec<f64>,
    /// `c_j = e/u_j` (`j < m`), per row: the back substitution's multipliers.
    upper: Vec<f64>,
    /// `c_{N−m−1}`, the lower sweep's multiplier into the twist row.
    lower_at_twist: f64,
    /// `1/γ_m`, the reciprocal pivot of the twist row.
    inv_twist: f64,
}

/// Why a matrix cannot be factored: a pivot, its reciprocal or a multiplier was not finite, or
/// a pivot not positive. The beam's matrix is positive definite for `m, J > 0` in exact
/// arithmetic (link k adds `[[a+b, a−b], [a−b, a+b]]`, `a = m/4`, `b = J/l²`, with eigenvalues
/// `2a` and `2b`), so in double precision this means an overflow or one term lost against the
/// other.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NotPositiveDefinite;

impl Twisted {
    /// Factors the matrix with diagonal `diag` (`N + 1` entries, `diag[k] = diag[N − k]`) and
    /// constant off-diagonal `off`, `N ≥ 2`.
    pub fn new(diag: &[f64], off: f64) -> Result<Twisted, NotPositiveDefinite> {
        let n = diag.len() - 1;
        assert!(n >= 2, "a twisted factorization needs N >= 2 (3 rows)");
        assert!(
            (0..=n).all(|k| diag[k] == diag[n - k]),
            "diagonal not mirrored"
        );
        let m = twist_row(n);
        let (mut lower, mut inv_pivot, mut upper) = (
            Vec::with_capacity(m),
            Vec::with_capacity(m),
            Vec::with_capacity(m),
        );
        let mut c_prev = 0.0;
        for &d in &diag[..m] {
            let u = d - off * c_prev;
            // a subnormal pivot passes `u > 0` but has an infinite reciprocal
            let (inv_u, c) = (1.0 / u, off / u);
            if !(u > 0.0 && inv_u.is_finite() && c.is_finite()) {
                return Err(NotPositiveDefinite);
            }
            lower.push(c_prev);
            inv_pivot.push(inv_u);
            c_prev = c;
            upper.push(c_prev);
        }
        let lower_at_twist = upper[n - m - 1];
        let gamma = diag[m] - off * (upper[m - 1] + lower_at_twist);
        if !(gamma > 0.0 && (1.0 / gamma).is_finite()) {
            return Err(NotPositiveDefinite);
        }
        Ok(Twisted {
            lower,
            inv_pivot,
            upper,
            lower_at_twist,
            inv_twist: 1.0 / gamma,
        })
    }

    /// Solves `A x = b` in place for `n = N` given by the caller (a constant `n` unrolls the
    /// sweeps); `b` holds at least `N + 1` entries. O(N), no allocation.
    #[inline(always)]
    pub fn solve(&self, n: usize, b: &mut [f64]) {
        let m = twist_row(n);
        let h = n - m; // rows below the twist: the lower sweep's length (m − h is 0 or 1)
        let (top, rest) = b[..=n].split_at_mut(m);
        let (twist, bottom) = rest.split_first_mut().expect("the twist row");
        // row N − j is bottom[h − 1 − j]
        let bottom = &mut bottom[..h];
        let (lower, inv_pivot, upper) = (&self.lower[..m], &self.inv_pivot[..m], &self.upper[..m]);
        // Forward, both ends at once: row j from the top and row N − j from the bottom use the
        // same factors. Each row keeps y_j/u_j (its back substitution's term); the sweeps carry
        // y_j itself.
        let (mut y_top, mut y_bottom) = (0.0, 0.0);
        for j in 0..h {
            y_top = top[j] - lower[j] * y_top;
            y_bottom = bottom[h - 1 - j] - lower[j] * y_bottom;
            top[j] = y_top * inv_pivot[j];
            bottom[h - 1 - j] = y_bottom * inv_pivot[j];
        }
        if m > h {
            // N odd: one more row above the twist than below it
            y_top = top[h] - lower[h] * y_top;
            top[h] = y_top * inv_pivot[h];
        }
        // the twist row: both sweeps end here
        let x_m = (*twist - upper[m - 1] * y_top - self.lower_at_twist * y_bottom) * self.inv_twist;
        *twist = x_m;
        // Back, outwards from the twist: x_j = y_j/u_j − c_j x_{j+1} and its mirror image.
        let mut x_top = x_m;
        if m > h {
            x_top = top[h] - upper[h] * x_m;
            top[h] = x_top;
        }
        let mut x_bottom = x_m;
        for j in (0..h).rev() {
            x_top = top[j] - upper[j] * x_top;
            x_bottom = bottom[h - 1 - j] - upper[j] * x_bottom;
            top[j] = x_top;
            bottom[h - 1 - j] = x_bottom;
        }
    }
}

/// The largest `N` solved by its explicit inverse ([`MassSolver`]).
pub const DENSE_MAX: usize = 8;

/// `M_p x = b` for a beam of any size: the explicit inverse up to [`DENSE_MAX`] links, the
/// twisted factorization above.
#[derive(Clone, Debug)]
pub struct MassSolver {
    /// `N`: the matrix has `N + 1` rows.
    n: usize,
    twisted: Twisted,
    /// `M_p⁻¹` column by column (`(N + 1)²` entries) for `N ≤ DENSE_MAX`, else empty.
    inverse: Vec<f64>,
}

impl MassSolver {
    /// Factors the matrix (see [`Twisted::new`]) and, for `N ≤ DENSE_MAX`, inverts it.
    pub fn new(diag: &[f64], off: f64) -> Result<MassSolver, NotPositiveDefinite> {
        let twisted = Twisted::new(diag, off)?;
        let n = diag.len() - 1;
        let mut inverse = Vec::new();
        if n <= DENSE_MAX {
            for j in 0..=n {
                let mut column = vec![0.0; n + 1];
                column[j] = 1.0;
                twisted.solve(n, &mut column);
                inverse.extend_from_slice(&column);
            }
        }
        Ok(MassSolver {
            n,
            twisted,
            inverse,
        })
    }

    /// Solves `A x = b` in place for `n = N` given by the caller (a constant `n` unrolls);
    /// `b` holds at least `N + 1` entries. Which method runs depends on `N` alone, so the result
    /// is the same bits whether `N` is known at compile time or not.
    #[inline(always)]
    pub fn solve(&self, n: usize, b: &mut [f64]) {
        assert_eq!(n, self.n, "solving with another N than the matrix's");
        if n > DENSE_MAX {
            return self.twisted.solve(n, b);
        }
        let rows = n + 1;
        let inverse = &self.inverse[..rows * rows];
        let b = &mut b[..rows];
        // x = Σ_j b_j (column j), the even and the odd columns summed apart: two chains of
        // additions of half the length, then one more
        let (mut even, mut odd) = ([0.0; DENSE_MAX + 1], [0.0; DENSE_MAX + 1]);
        for (j, (column, &b_j)) in inverse.chunks_exact(rows).zip(b.iter()).enumerate() {
            let sum = if j % 2 == 0 { &mut even } else { &mut odd };
            for (s, &a) in sum.iter_mut().zip(column) {
                *s += a * b_j;
            }
        }
        for ((x, e), o) in b.iter_mut().zip(&even).zip(&odd) {
            *x = e + o;
        }
    }
}

/// The twist row of an `N + 1`-row matrix, `m = ⌈N/2⌉`: `m` rows above it, `N − m` below.
#[inline(always)]
const fn twist_row(n: usize) -> usize {
    n - n / 2
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `y = A x` for the tridiagonal matrix (diag, off).
    fn times(diag: &[f64], off: f64, x: &[f64]) -> Vec<f64> {
        let n = diag.len() - 1;
        (0..=n)
            .map(|k| {
                let mut s = diag[k] * x[k];
                if k > 0 {
                    s += off * x[k - 1];
                }
                if k < n {
                    s += off * x[k + 1];
                }
                s
            })
            .collect()
    }

    /// The beam's diagonal: half links at the ends.
    fn beam_diag(n: usize, a: f64) -> Vec<f64> {
        let mut d = vec![2.0 * a; n + 1];
        d[0] = a;
        d[n] = a;
        d
    }

    #[test]
    fn solves_to_round_off_for_even_and_odd_n() {
        // the paper's link: a = m/4 + J/l², e = m/4 − J/l²
        let (m, j, l) = (0.098, 8.167e-5, 0.1);
        let (a, e) = (0.25 * m + j / (l * l), 0.25 * m - j / (l * l));
        for n in [2usize, 3, 4, 5, 6, 7, 8, 9, 60, 601, 6000] {
            let diag = beam_diag(n, a);
            let (f, dense) = (
                Twisted::new(&diag, e).unwrap(),
                MassSolver::new(&diag, e).unwrap(),
            );
            // a smooth and a rough right-hand side
            for b in [
                (0..=n).map(|k| (k as f64 * 0.37).sin()).collect::<Vec<_>>(),
                (0..=n)
                    .map(|k| if k % 2 == 0 { 1.0 } else { -3.0 })
                    .collect(),
            ] {
                for method in ["twisted", "mass solver"] {
                    let mut x = b.clone();
                    if method == "twisted" {
                        f.solve(n, &mut x);
                    } else {
                        dense.solve(n, &mut x);
                    }
                    let r = times(&diag, e, &x);
                    let scale = b.iter().fold(0.0f64, |s, v| s.max(v.abs()));
                    let res = r
                        .iter()
                        .zip(&b)
                        .fold(0.0f64, |s, (r, b)| s.max((r - b).abs()));
                    // a backward-stable solve of a matrix with condition number ≤
                    // (d + 2|e|)/(d − 2|e|) ≈ 3 (Gershgorin) leaves a residual of a few ulps of
                    // |b|; the inverse's product adds a rounding per column, within the bound
                    assert!(
                        res <= 8.0 * f64::EPSILON * scale,
                        "N = {n}, {method}: residual {res:e}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_twist_row_splits_the_rows_evenly() {
        assert_eq!(twist_row(2), 1);
        assert_eq!(twist_row(5), 3);
        assert_eq!(twist_row(6), 3);
    }

    #[test]
    fn an_indefinite_matrix_is_refused() {
        assert_eq!(
            Twisted::new(&[1.0, 1.0, 1.0], 2.0).unwrap_err(),
            NotPositiveDefinite
        );
    }
}
