//! The RK4 stability analysis and the default step: a room above the chain (it reads the
//! assembled beam, [`Chain`], and the laws' stiffness bounds; nothing below imports it).
//!
//! [`rk4_stability_limit`] bounds the largest stable RK4 step of a beam in every state;
//! [`Params::defaults`] uses it to choose the default `h_int` of a long beam, and
//! [`crate::integrate::Simulation`] to refuse a step beyond it.

use super::banded::Pentadiagonal;
use super::chain::Chain;
use super::params::{step_below, Params, PAPER_STEP_STABLE_UP_TO};

impl Params {
    /// MODEL.md's defaults for `n` links: Table 1 for `n = 6`; otherwise every joint yields at the
    /// same tip load `T* = 2.977 N`: `M0_i = T* d_i + m g d_i²/(2 l)`, `d_i = (n − i) l`.
    /// `h_int` is the paper's 1e-5 s wherever RK4 is stable with it; the rule's preloads grow as
    /// `d_i²`, so beyond about 96 links 1e-5 s exceeds the stability limit of the stiffest mode,
    /// and the default is then the largest 1-2-5 step below that limit (MODEL.md keeps 1e-5 s for
    /// every `N`, which would make the defaults refuse to run).
    /// `n` is not checked here; [`Params::validate`] does.
    pub fn defaults(n: usize) -> Params {
        let mut p = Params::defaults_at_step(n, 1e-5);
        // the stability analysis costs milliseconds, and every fmi2Instantiate, fmi2Reset and
        // fmi2DeSerializeFMUstate builds the defaults: skip it where 1e-5 s is known stable
        if n <= PAPER_STEP_STABLE_UP_TO {
            return p;
        }
        if let Ok(chain) = Chain::new(&p) {
            let limit = rk4_stability_limit(&chain);
            if p.h_int > limit {
                p.h_int = step_below(limit);
            }
        }
        p
    }
}

/// Largest stable RK4 step (s) for the beam linearised where every joint is stiffest
/// (`alpha = 0`, tangent stiffness `2 M0 f/pi + k`, plus `k_stop` on a joint with an end
/// stop: the stop engages only where the atan is softer, so the sum bounds the tangent
/// stiffness everywhere), with the joint dampers, the ground springs and, when on, the
/// impactor's taut cable and the body region's compressed contact spring.
///
/// Every eigenvalue `lambda` of the linearised `M ẍ + S ẋ + K x = 0` solves
/// `lambda² + s lambda + w = 0` with the Rayleigh quotients `s = x*Sx/x*Mx` and
/// `w = x*Kx/x*Mx` of its own eigenvector, so `s ∈ [0, sigma_max]`, `w ∈ [0, omega2_max]`,
/// the top eigenvalues of `M⁻¹S` and `M⁻¹K` (bisection on the inertia, from above). [`rk4_limit_bounded`] keeps
/// every root of that box inside the RK4 region. Because a joint's tangent stiffness is
/// largest at `alpha = 0`, the bound holds in every state. Both extremes matter: with the
/// default preloads the stiff joints' zig-zag mode limits the step; with small preloads the
/// overdamped joint modes (`lambda ≈ −sigma_max`) do.
///
/// With the robot on (issue 18) the limit is also that of the robot alone on the ground spring
/// under its servo, `m_R ÿ + m_R omega_R ẏ + k_gnd_l y = 0` (`w ≤ 2 k_gnd_l/m_R` as for the
/// cable, `s = omega_R`); its coupling to node 0 raises that node's mode by the factor
/// `1 + m_node/m_R`, a few parts in 10⁴ for any arm heavier than a kilogram.
///
/// **The exact chain** (`kinematics = exact`, issue 17) takes the same limit. Its stiffness in
/// the unrolled coordinates `y*_k = y_l + l Σ_{j≤k} delta theta_j` is this very `K` (the joint
/// laws act on `alpha_i = Δtheta`, the clamp springs on `y_l`, `theta_1`; the tangent is again
/// largest at `alpha = 0`), and its kinetic energy keeps the links' rotation `J Σ omega²`
/// exactly while only turning the barycentres' velocities: the stiff zig-zag modes that set the
/// limit keep their inertia. The large-angle terms the linearisation adds — gravity's and the
/// tip loads' `l sin theta (…)`, the rates' `omega² l` — are of order `g/l`, `omega²`, five
/// orders below the joints' `(2 M0 f/pi)/J`. Not a proof for every state: checked at random
/// large-angle states (|theta| to 1.3 rad, rates to 10 rad/s, stops engaged) against every
/// eigenvalue of the exact Jacobian (tests/model_exact.rs), where no decaying mode leaves the
/// RK4 region at this limit.
pub fn rk4_stability_limit(chain: &Chain) -> f64 {
    let beam = beam_stability_limit(chain);
    match chain.robot() {
        Some(r) => {
            let (k_gnd_l, _) = chain.ground();
            beam.min(rk4_limit_bounded(2.0 * k_gnd_l / r.m_r, r.rate_bound()))
        }
        None => beam,
    }
}

/// [`rk4_stability_limit`] of the beam and the bodies on its tip, memoised.
fn beam_stability_limit(chain: &Chain) -> f64 {
    let input = Input::of(chain);
    // the limit is a function of exactly these numbers: the analysis runs once per beam and
    // process, however many times `Params::defaults` and `Simulation::new` ask for it
    let key = input.key(chain);
    if let Some(limit) = memo::get(key) {
        return limit;
    }
    let omega2 = top_eigenvalue(chain, &input.k)
        .max(input.drop_mode.0)
        .max(input.body_mode);
    let sigma = top_eigenvalue(chain, &input.s).max(input.drop_mode.1);
    let limit = rk4_limit_bounded(omega2, sigma);
    #[cfg(test)]
    memo::RUNS.with(|r| r.set(r.get() + 1));
    memo::put(key, limit);
    limit
}

/// What the analysis reads of a beam: its stiffness and damping operators and the modes of the
/// bodies hung on the tip.
struct Input {
    /// `K` at `alpha = 0` with the tip's share of the cable and the contact (N/m).
    k: Pentadiagonal,
    /// `S` with the cable's damper on the tip (N s/m).
    s: Pentadiagonal,
    /// The drop mass alone on its cable, `(2 k_d/m_d, 2 c_d/m_d)` (1/s², 1/s).
    drop_mode: (f64, f64),
    /// The body region alone on its spring, `2 K_H/m_H` (1/s²).
    body_mode: f64,
}

impl Input {
    /// The analysis' input for `chain`.
    fn of(chain: &Chain) -> Input {
        // The cable couples the tip and the drop mass; `k_d |x_tip − x_m|² ≤ 2 k_d (|x_tip|² +
        // |x_m|²)` bounds its share by 2 k_d on the tip node or 2 k_d/m_d on the drop mass
        // alone.
        let ((mut k_tip, c_tip), drop_mode) = match chain.impactor() {
            Some(imp) => imp.stiffness_bound(),
            None => ((0.0, 0.0), (0.0, 0.0)),
        };
        // the contact spring likewise: 2 K_H on the tip node, or 2 K_H/m_H on the body alone
        let body_mode = match chain.contact() {
            Some(c) => {
                let (on_tip, alone) = c.stiffness_bound();
                k_tip += on_tip;
                alone
            }
            None => 0.0,
        };
        Input {
            k: stiffness(chain, k_tip),
            s: damping(chain, c_tip),
            drop_mode,
            body_mode,
        }
    }

    /// The memo's key: every number the analysis reads, the mass matrix's bands included.
    fn key(&self, chain: &Chain) -> memo::Key {
        let (m_diag, m_off) = chain.mass_bands();
        let (k, s) = (&self.k, &self.s);
        memo::Key::of(
            [&k.d0, &k.d1, &k.d2, &s.d0, &s.d1, &s.d2, m_diag],
            [m_off, self.drop_mode.0, self.drop_mode.1, self.body_mode],
        )
    }
}

/// The last few stability limits of this process, keyed by every number the analysis reads.
/// A fixed array in a static (no heap block to leak when an importer unloads the library).
mod memo {
    use std::hash::Hasher;
    use std::sync::Mutex;

    /// 128 bits of the analysis' inputs: SipHash (std's fixed-key `DefaultHasher`) and FNV-1a
    /// over the same bits, two independent hashes, so that distinct beams share a key with
    /// probability about 2⁻¹²⁸.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub struct Key(u64, u64);

    impl Key {
        /// The key of the bands `vectors` and the scalars `scalars` (bit patterns, lengths
        /// included).
        pub fn of(vectors: [&[f64]; 7], scalars: [f64; 4]) -> Key {
            let mut sip = std::collections::hash_map::DefaultHasher::new();
            let mut fnv = 0xcbf2_9ce4_8422_2325u64;
            let mut put = |word: u64| {
                sip.write_u64(word);
                for byte in word.to_le_bytes() {
                    fnv = (fnv ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
                }
            };
            for v in vectors {
                put(v.len() as u64);
                v.iter().for_each(|x| put(x.to_bits()));
            }
            scalars.iter().for_each(|x| put(x.to_bits()));
            Key(sip.finish(), fnv)
        }
    }

    /// Entries kept; a round-robin replacement.
    const SLOTS: usize = 8;

    /// The kept `(key, limit)` pairs and the next slot to replace.
    struct Slots {
        entries: [Option<(Key, f64)>; SLOTS],
        next: usize,
    }

    static LIMITS: Mutex<Slots> = Mutex::new(Slots {
        entries: [None; SLOTS],
        next: 0,
    });

    /// The limit (s) computed for `key`, if it is still kept.
    pub fn get(key: Key) -> Option<f64> {
        let memo = LIMITS.lock().ok()?;
        memo.entries
            .iter()
            .flatten()
            .find(|(k, _)| *k == key)
            .map(|(_, h)| *h)
    }

    /// Keeps the `limit` (s) computed for `key`.
    pub fn put(key: Key, limit: f64) {
        if let Ok(mut memo) = LIMITS.lock() {
            let slot = memo.next;
            memo.entries[slot] = Some((key, limit));
            memo.next = (slot + 1) % SLOTS;
        }
    }

    #[cfg(test)]
    thread_local! {
        /// How many times the analysis itself ran on this thread (tests run one a thread).
        pub static RUNS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
    }
}

/// Largest eigenvalue of `M⁻¹ A` (1/s² or 1/s) for the symmetric positive semidefinite
/// pentadiagonal `A` and the beam's mass matrix `M`, to 1e-13 relative and **from above**:
/// bisection on the inertia of `A − sigma M` ([`Pentadiagonal::count_below`]), started from a
/// Rayleigh quotient (a lower bound) and a bound doubled until every eigenvalue lies below it.
/// Converged at every `N`, in O(N log(1/tol)).
fn top_eigenvalue(chain: &Chain, a: &Pentadiagonal) -> f64 {
    let n = chain.links();
    let dim = n + 1;
    let (m_diag, m_off) = chain.mass_bands();
    // a zig-zag (the stencils' top mode) with an irregular envelope: its Rayleigh quotient is
    // a lower bound close to the top
    let x: Vec<f64> = (0..=n)
        .map(|kk| {
            let sign = if kk % 2 == 0 { 1.0 } else { -1.0 };
            sign * (1.0 + 0.25 * (kk % 3) as f64)
        })
        .collect();
    let (mut ax, mut mx) = (vec![0.0; dim], vec![0.0; dim]);
    a.times(&x, &mut ax);
    chain.mass_times(&x, &mut mx);
    let rq = dot(&x, &ax) / dot(&x, &mx);
    if !rq.is_finite() {
        return f64::INFINITY;
    }
    let all_below = |sigma: f64| a.count_below(m_diag, m_off, sigma).map(|c| c == dim);
    let mut lo = rq.max(0.0);
    let mut hi = lo.max(f64::MIN_POSITIVE);
    // A = 0 (no damping at all, say): the top eigenvalue is 0
    if a.d0.iter().all(|&v| v == 0.0) {
        return 0.0;
    }
    loop {
        match all_below(hi) {
            Some(true) => break,
            Some(false) if hi < f64::MAX / 4.0 => {
                lo = lo.max(0.5 * hi);
                hi *= 2.0;
            }
            _ => return f64::INFINITY,
        }
    }
    lo = lo.min(hi);
    while hi - lo > 1e-13 * hi {
        let mid = 0.5 * (lo + hi);
        if !(mid > lo && mid < hi) {
            break;
        }
        match all_below(mid) {
            Some(true) => hi = mid,
            Some(false) => lo = mid,
            None => return f64::INFINITY,
        }
    }
    hi
}

/// `K`, the tangent stiffness at `alpha = 0` (joints, ground) plus `k_tip` on the tip node
/// (N/m), in node heights.
fn stiffness(chain: &Chain, k_tip: f64) -> Pentadiagonal {
    let n = chain.links();
    let mut k = Pentadiagonal::zeros(n + 1);
    let il2 = chain.inv_l() * chain.inv_l();
    for i in 1..n {
        let kmax =
            chain.joint(i - 1).max_stiffness() + chain.stops().stiffness(i - 1, f64::INFINITY);
        k.add_stencil(i, kmax * il2);
    }
    let g = chain.ground_springs();
    k.add_ground(g.k_gnd_l, g.k_gnd_r, il2);
    k.d0[n] += k_tip;
    k
}

/// `S`, the joint dampers `c0 EᵀE` in node heights plus `c_tip` on the tip node (N s/m).
fn damping(chain: &Chain, c_tip: f64) -> Pentadiagonal {
    let n = chain.links();
    let mut s = Pentadiagonal::zeros(n + 1);
    let s0 = chain.c0() * chain.inv_l() * chain.inv_l();
    for i in 1..n {
        s.add_stencil(i, s0);
    }
    s.d0[n] += c_tip;
    s
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Largest `h` (s) with `|R(h lambda)| ≤ 1` for the mode `lambda² + sigma lambda + omega2 = 0`,
/// `R(z) = 1 + z + z²/2 + z³/6 + z⁴/24` the RK4 amplification factor.
pub fn rk4_limit(omega2: f64, sigma: f64) -> f64 {
    let disc = omega2 - 0.25 * sigma * sigma;
    // lambda = re + i im (take the root of largest modulus for an overdamped mode)
    let (re, im) = if disc >= 0.0 {
        (-0.5 * sigma, disc.sqrt())
    } else {
        (-0.5 * sigma - (-disc).sqrt(), 0.0)
    };
    let amp = |h: f64| {
        let (zr, zi) = (h * re, h * im);
        // Horner in complex arithmetic: 1 + z(1 + z/2(1 + z/3(1 + z/4)))
        let mut ar = 1.0;
        let mut ai = 0.0;
        for d in [4.0, 3.0, 2.0, 1.0] {
            let (mr, mi) = ((ar * zr - ai * zi) / d, (ar * zi + ai * zr) / d);
            ar = 1.0 + mr;
            ai = mi;
        }
        (ar * ar + ai * ai).sqrt()
    };
    let modulus = (re * re + im * im).sqrt();
    // |z| ≤ 2.5 is inside the RK4 region in every direction of the left half plane; beyond
    // 3.0 it is outside on every direction: bisect between the two on this mode's ray.
    let (mut lo, mut hi) = (2.5 / modulus, 3.0 / modulus);
    if amp(hi) <= 1.0 {
        return hi;
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if amp(mid) <= 1.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// First exit of the RK4 region along the ray `z = r e^{i theta}` of the left half plane
/// (`theta ∈ [pi/2, pi]`): the largest `r` with `|R(z)| ≤ 1`, `R(z) = 1 + z + z²/2 + z³/6 + z⁴/24`.
/// It lies between 2.615 (at theta ≈ 122°) and 2.943 (≈ 101°); 2√2 on the imaginary axis,
/// 2.785 on the negative real axis.
pub fn rk4_boundary_radius(theta: f64) -> f64 {
    let (c, s) = (libm::cos(theta), libm::sin(theta));
    let amp = |r: f64| {
        let (zr, zi) = (r * c, r * s);
        // Horner in complex arithmetic: 1 + z(1 + z/2(1 + z/3(1 + z/4)))
        let (mut ar, mut ai) = (1.0, 0.0);
        for d in [4.0, 3.0, 2.0, 1.0] {
            let (mr, mi) = ((ar * zr - ai * zi) / d, (ar * zi + ai * zr) / d);
            ar = 1.0 + mr;
            ai = mi;
        }
        ar * ar + ai * ai
    };
    // |z| ≤ 2.5 is inside the region in every direction of the left half plane, 3.0 outside
    let (mut lo, mut hi) = (2.5, 3.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if amp(mid) <= 1.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Largest `h` (s) keeping `h lambda` inside the RK4 region for every root `lambda` of
/// `lambda² + s lambda + w = 0` with `s ∈ [0, sigma_max]` (1/s), `w ∈ [0, omega2_max]` (1/s²).
///
/// Complex roots have modulus `sqrt(w) ≤ omega` and make the angle `phi` with the negative real
/// axis where `cos phi = s/(2 sqrt(w))`, so at angle `phi` their modulus is at most
/// `min(omega, sigma_max/(2 cos phi))`; real roots lie in `[−sigma_max, 0]`. The limit is the
/// smallest ratio of the region's radius to that modulus, scanned over `phi` (with the kink of
/// the `min` as an extra sample, so the scan is accurate to second order in its spacing).
pub fn rk4_limit_bounded(omega2_max: f64, sigma_max: f64) -> f64 {
    use std::f64::consts::PI;
    let omega = omega2_max.max(0.0).sqrt();
    let sigma = sigma_max.max(0.0);
    let radii = rk4_scan_radii();
    let mut h = f64::INFINITY;
    if sigma > 0.0 {
        h = radii.real_axis / sigma; // real roots
    }
    if omega > 0.0 {
        h = h.min(radii.imaginary_axis / omega); // s = 0: imaginary roots
    }
    let rho = |phi: f64| omega.min(0.5 * sigma / libm::cos(phi));
    for (j, &radius) in radii.scan.iter().enumerate() {
        let r = rho(scan_angle(j + 1));
        if r > 0.0 {
            h = h.min(radius / r);
        }
    }
    let kink = if sigma < 2.0 * omega {
        libm::acos(0.5 * sigma / omega)
    } else {
        0.0
    };
    let r = rho(kink);
    if r > 0.0 {
        h = h.min(rk4_boundary_radius(PI - kink) / r);
    }
    h
}

/// Number of angle intervals over `phi ∈ [0, pi/2]` in [`rk4_limit_bounded`]'s scan.
pub const SCAN_ANGLES: usize = 1024;

/// The scan angle `phi_j = (pi/2) j / SCAN_ANGLES` (rad), measured from the negative real axis.
pub fn scan_angle(j: usize) -> f64 {
    std::f64::consts::FRAC_PI_2 * j as f64 / SCAN_ANGLES as f64
}

/// The RK4 region's radii that [`rk4_limit_bounded`] needs whatever the beam: they depend on
/// nothing but the method, so they are bisected once per process (≈ 1.4 ms) and reused.
#[derive(Clone, Debug, PartialEq)]
pub struct ScanRadii {
    /// `rk4_boundary_radius(pi)`, on the negative real axis.
    pub real_axis: f64,
    /// `rk4_boundary_radius(pi/2)`, on the imaginary axis.
    pub imaginary_axis: f64,
    /// `rk4_boundary_radius(pi − phi_j)` for `j = 1 … SCAN_ANGLES − 1` ([`scan_angle`]).
    /// An array, not a `Vec`: the process's copy lives in a static, and a heap block there
    /// would leak each time an importer unloads the library.
    pub scan: [f64; SCAN_ANGLES - 1],
}

impl ScanRadii {
    /// Bisects every radius of the scan ([`rk4_boundary_radius`]).
    pub fn compute() -> ScanRadii {
        use std::f64::consts::{FRAC_PI_2, PI};
        ScanRadii {
            real_axis: rk4_boundary_radius(PI),
            imaginary_axis: rk4_boundary_radius(FRAC_PI_2),
            scan: std::array::from_fn(|j| rk4_boundary_radius(PI - scan_angle(j + 1))),
        }
    }
}

/// The process's [`ScanRadii`], computed at the first call.
pub fn rk4_scan_radii() -> &'static ScanRadii {
    static RADII: std::sync::OnceLock<ScanRadii> = std::sync::OnceLock::new();
    RADII.get_or_init(ScanRadii::compute)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_step_is_the_papers_where_stable_and_stable_everywhere() {
        assert_eq!(Params::defaults(6).h_int, 1e-5);
        assert_eq!(Params::defaults(50).h_int, 1e-5);
        for n in [100, 600, 3000] {
            let p = Params::defaults(n);
            let limit = rk4_stability_limit(&Chain::new(&p).unwrap());
            assert!(
                p.h_int <= limit && p.h_int > 0.4 * limit,
                "N = {n}: {} vs {limit}",
                p.h_int
            );
        }
        assert_eq!(step_below(1.56e-6), 1e-6);
        assert_eq!(step_below(2.5e-6), 2e-6);
        assert_eq!(step_below(7e-6), 5e-6);
    }

    #[test]
    fn the_papers_step_is_stable_for_every_size_where_the_analysis_is_skipped() {
        for n in 2..=PAPER_STEP_STABLE_UP_TO {
            let p = Params::defaults(n);
            let limit = rk4_stability_limit(&Chain::new(&p).unwrap());
            assert!(p.h_int == 1e-5 && 1e-5 <= limit, "N = {n}: limit {limit}");
        }
    }

    /// The pencil's top eigenvalue by dense linear algebra: `C = L⁻¹ A L⁻ᵀ` with `M = L Lᵀ`.
    fn dense_top(chain: &Chain, a: &Pentadiagonal) -> f64 {
        use nalgebra::DMatrix;
        let dim = chain.links() + 1;
        let (mut am, mut mm) = (DMatrix::zeros(dim, dim), DMatrix::zeros(dim, dim));
        let (mut e, mut col) = (vec![0.0; dim], vec![0.0; dim]);
        for j in 0..dim {
            e.iter_mut().for_each(|v| *v = 0.0);
            e[j] = 1.0;
            a.times(&e, &mut col);
            am.column_mut(j).copy_from_slice(&col);
            chain.mass_times(&e, &mut col);
            mm.column_mut(j).copy_from_slice(&col);
        }
        let l = mm.cholesky().expect("M is positive definite").l();
        let li = l.clone().try_inverse().unwrap();
        let c = &li * am * li.transpose();
        let c = 0.5 * (&c + c.transpose());
        c.symmetric_eigen().eigenvalues.max()
    }

    #[test]
    fn the_top_eigenvalue_agrees_with_the_dense_one() {
        // the defaults and beams with stops, an impactor, a contact, no damping, tiny inertia
        let mut cases: Vec<Params> = [2, 3, 6, 9, 17, 60, 150].map(Params::defaults).to_vec();
        let mut p = Params::defaults(12);
        p.alpha_stop = vec![0.05; 11];
        p.k_stop = 3e3;
        p.impactor = true;
        cases.push(p);
        let mut p = Params::defaults(7);
        p.contact = true;
        p.c0 = 0.0;
        cases.push(p);
        let mut p = Params::defaults(25);
        p.j = 1e-9;
        p.m0.iter_mut()
            .enumerate()
            .for_each(|(i, m)| *m *= 1.0 + 0.3 * (i % 4) as f64);
        cases.push(p);
        for p in cases {
            let chain = Chain::new(&p).unwrap();
            for a in [stiffness(&chain, 800.0), damping(&chain, 1.0)] {
                let (top, dense) = (top_eigenvalue(&chain, &a), dense_top(&chain, &a));
                // both reduce the pencil through M: the dense solver through its Cholesky
                // factor, the inertia count through LDLᵀ of A − sigma M; each is accurate to
                // O(κ(M) ε) relative (κ(M) bounded by Gershgorin's discs), plus the bisection's
                // own 1e-13
                let (m_diag, m_off) = chain.mass_bands();
                let m_max = m_diag.iter().fold(0.0f64, |a, &d| a.max(d)) + 2.0 * m_off.abs();
                let m_min = m_diag
                    .iter()
                    .enumerate()
                    .map(|(k, &d)| d - m_off.abs() * if k == 0 || k == p.n { 1.0 } else { 2.0 })
                    .fold(f64::INFINITY, f64::min);
                let kappa = m_max / m_min;
                let tol = (1e-13 + 64.0 * kappa * f64::EPSILON) * dense.abs();
                assert!(
                    top >= dense - tol && top <= dense + tol,
                    "N = {}: bisection {top:e}, dense {dense:e}",
                    p.n
                );
            }
        }
    }

    #[test]
    fn the_limit_converges_at_every_size() {
        // the old power iteration stopped at its 500-iteration cap for N >= 600, from below;
        // the bisection brackets the top eigenvalue to 1e-13 wherever it is: doubling the
        // tolerance changes the limit by no more than that
        for n in [600, 3000, 6000] {
            let chain = Chain::new(&Params::defaults(n)).unwrap();
            let a = stiffness(&chain, 0.0);
            let top = top_eigenvalue(&chain, &a);
            let (m_diag, m_off) = chain.mass_bands();
            assert_eq!(a.count_below(m_diag, m_off, top), Some(n + 1), "N = {n}");
            assert!(
                a.count_below(m_diag, m_off, top * (1.0 - 1e-12)).unwrap() < n + 1,
                "N = {n}: not tight"
            );
        }
    }

    #[test]
    fn the_analysis_runs_once_per_beam() {
        let runs = || memo::RUNS.with(|r| r.get());
        // a beam no other test builds (N = 613, beyond the sizes where defaults skip it)
        let before = runs();
        let p = Params::defaults(613);
        assert_eq!(runs(), before + 1, "Params::defaults runs the analysis");
        let sim = crate::integrate::Simulation::new(p.clone(), Default::default(), 0.0);
        assert!(sim.is_ok());
        let limit = rk4_stability_limit(&Chain::new(&p).unwrap());
        assert_eq!(runs(), before + 1, "Simulation::new and the call found it");
        assert!(p.h_int <= limit);
        // another beam is analysed afresh, and differs
        let mut q = p.clone();
        q.k_gnd_l *= 1.5;
        let other = rk4_stability_limit(&Chain::new(&q).unwrap());
        assert_eq!(runs(), before + 2);
        assert_ne!(other.to_bits(), limit.to_bits());
        let chain = Chain::new(&p).unwrap();
        assert_eq!(memo::get(Input::of(&chain).key(&chain)), Some(limit));
    }
}
