//! `cargo bench`: the cost of the hot path, measured against a C yardstick in the same run.
//!
//! - ns per RK4 step for N = 6 … 60000 links (constant tip load 1 N, default preloads, from the
//!   static equilibrium under gravity), Rust and C interleaved repetition by repetition;
//! - the wall time of the paper's impact run (N = 6, 1 s, h = 1e-5 s, impactor on).
//!
//! The yardstick `benches/c/yardstick.c` is the same O(N) scheme written by hand in C; it is
//! compiled here with `gcc -O2 -lm`, loaded with `dlopen`, and its trajectories are checked
//! against Rust's before any time is reported (they must agree to 1e-12 relative; in practice
//! they are bit-identical). Each timing is repeated; min and median are reported.

use sstruct::integrate::{LoadedChain, Rk4};
use sstruct::model::chain::Chain;
use sstruct::model::statics;
use sstruct::{Loads, Params, Simulation};
use std::ffi::{c_char, c_int, c_long, c_void, CString};
use std::hint::black_box;
use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

type YsNew =
    unsafe extern "C" fn(c_int, *const f64, *const f64, *const f64, *const f64) -> *mut c_void;
type YsFree = unsafe extern "C" fn(*mut c_void);
type YsSteps = unsafe extern "C" fn(*mut c_void, *mut f64, c_long, f64, f64, f64) -> c_long;

/// The C yardstick, compiled and loaded.
struct Yardstick {
    new: YsNew,
    free: YsFree,
    steps: YsSteps,
}

impl Yardstick {
    fn build() -> Yardstick {
        let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("benches/c/yardstick.c");
        let lib = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("libyardstick.so");
        let status = Command::new("gcc")
            .args(["-O2", "-shared", "-fPIC", "-o"])
            .arg(&lib)
            .arg(&src)
            .arg("-lm")
            .status()
            .expect("gcc must be installed to build the C yardstick");
        assert!(status.success(), "gcc failed on {}", src.display());
        let path = CString::new(lib.to_str().unwrap()).unwrap();
        // SAFETY: a freshly built shared library of our own; the symbols have the C signatures
        // declared above (see yardstick.c) and the handle is never closed.
        unsafe {
            let handle = libc::dlopen(path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL);
            assert!(!handle.is_null(), "dlopen {}", lib.display());
            let sym = |name: &str| {
                let c = CString::new(name).unwrap();
                let p = libc::dlsym(handle, c.as_ptr() as *const c_char);
                assert!(!p.is_null(), "missing symbol {name}");
                p
            };
            Yardstick {
                new: std::mem::transmute::<*mut c_void, YsNew>(sym("ys_new")),
                free: std::mem::transmute::<*mut c_void, YsFree>(sym("ys_free")),
                steps: std::mem::transmute::<*mut c_void, YsSteps>(sym("ys_steps")),
            }
        }
    }

    /// A C chain for `p` (freed on drop).
    fn chain(&self, p: &Params) -> CChain<'_> {
        let s = [
            p.l,
            p.m,
            p.j,
            p.c0,
            p.g,
            p.k_gnd_l,
            p.k_gnd_r,
            f64::from(u8::from(p.impactor)),
            p.m_d,
            p.k_d,
            p.c_d,
            p.l_d,
        ];
        // SAFETY: the arrays outlive the call; ys_new copies what it keeps.
        let raw = unsafe {
            (self.new)(
                p.n as c_int,
                s.as_ptr(),
                p.m0.as_ptr(),
                p.k.as_ptr(),
                p.f.as_ptr(),
            )
        };
        assert!(!raw.is_null());
        CChain { ys: self, raw }
    }
}

struct CChain<'a> {
    ys: &'a Yardstick,
    raw: *mut c_void,
}

impl CChain<'_> {
    /// `steps` RK4 steps in place; returns the steps done.
    fn steps(&self, x: &mut [f64], steps: usize, h: f64, loads: Loads) -> usize {
        // SAFETY: x has the chain's state dimension (checked by the caller's layout).
        unsafe {
            (self.ys.steps)(
                self.raw,
                x.as_mut_ptr(),
                steps as c_long,
                h,
                loads.t_r,
                loads.m_r,
            ) as usize
        }
    }
}

impl Drop for CChain<'_> {
    fn drop(&mut self) {
        // SAFETY: raw came from ys_new and is freed once.
        unsafe { (self.ys.free)(self.raw) }
    }
}

/// Min and median of a set of durations.
#[derive(Clone, Copy)]
struct Stats {
    min: Duration,
    median: Duration,
}

fn stats(mut t: Vec<Duration>) -> Stats {
    t.sort();
    Stats {
        min: t[0],
        median: t[t.len() / 2],
    }
}

/// Largest relative difference of two states, relative to the larger state's max-norm.
fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let scale = a.iter().chain(b).fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

fn bit_identical(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// FNV-1a over the bits of a state: shows run-to-run bit stability at a glance.
fn checksum(x: &[f64]) -> u64 {
    x.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, v| {
        (h ^ v.to_bits()).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn main() {
    // `cargo bench --bench rk4 -- 6 60 impact` runs only those parts; no filter runs all
    let filter: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let wanted = |what: &str| filter.is_empty() || filter.iter().any(|f| f == what);
    let ys = Yardstick::build();
    println!("sstruct RK4 benchmark — Rust vs C yardstick (gcc -O2, libm atan), one run");
    println!(
        "{:>6} {:>8} {:>5} {:>4} | {:>9} {:>9} | {:>9} {:>9} | {:>7} {:>7} | {:>7} {:>7} | C vs Rust",
        "N", "h (s)", "steps", "reps", "Rust min", "Rust med", "C min", "C med", "R/C min",
        "R/C med", "Rust/N", "C/N",
    );
    for n in [6usize, 60, 600, 6000, 60000] {
        if wanted(&n.to_string()) {
            bench_steps(&ys, n);
        }
    }
    if wanted("impact") {
        bench_impact(&ys);
    }
}

/// ns per RK4 step at N links: constant tip load 1 N from the gravity equilibrium.
fn bench_steps(ys: &Yardstick, n: usize) {
    let mut p = Params::defaults(n);
    let chain = Chain::new(&p).unwrap();
    // the default h_int is beyond the stability limit for large N (the default preloads grow as
    // d², and with them the stiff zone's stiffness); stay well inside it
    let h = 1e-5f64.min(0.5 * chain.rk4_stability_limit());
    p.h_int = h;
    let lay = chain.layout();
    let mut x0 = vec![0.0; lay.dim()];
    if let Ok(sol) = statics::equilibrium(&chain, Loads::default(), None) {
        x0[..=n].copy_from_slice(&sol.p);
    }
    let loads = Loads { t_r: 1.0, m_r: 0.0 };
    let sys = LoadedChain {
        chain: &chain,
        loads,
    };
    let mut rk4 = Rk4::new(lay.dim());
    let c = ys.chain(&p);
    // ≈ 1 ms per repetition (at least one step), many repetitions: on a shared machine the
    // minimum over short repetitions is the undisturbed cost, the median shows the noise
    let steps = (1e-3 / (45e-9 * n as f64)).ceil() as usize;
    let reps = if n <= 6000 { 301 } else { 61 };
    let (mut tr, mut tc) = (Vec::new(), Vec::new());
    let (mut xr, mut xc) = (x0.clone(), x0.clone());
    for rep in 0..reps + 2 {
        xr.copy_from_slice(&x0);
        let t = Instant::now();
        for _ in 0..steps {
            rk4.step(&sys, &mut xr, h);
        }
        let dr = t.elapsed();
        black_box(&xr);
        xc.copy_from_slice(&x0);
        let t = Instant::now();
        let done = c.steps(&mut xc, steps, h, loads);
        let dc = t.elapsed();
        assert_eq!(done, steps, "C run stopped (non-finite state)");
        if rep >= 2 {
            // two warm-up repetitions
            tr.push(dr);
            tc.push(dc);
        }
    }
    let d = rel_diff(&xr, &xc);
    assert!(
        d <= 1e-12,
        "N = {n}: Rust and C trajectories differ by {d:e}"
    );
    assert!(xr.iter().all(|v| v.is_finite()));
    let (r, cs) = (stats(tr), stats(tc));
    let per = |d: Duration| d.as_secs_f64() * 1e9 / steps as f64;
    println!(
        "{:>6} {:>8.2e} {:>5} {:>4} | {:>7.1}ns {:>7.1}ns | {:>7.1}ns {:>7.1}ns | {:>7.3} {:>7.3} | {:>5.2}ns {:>5.2}ns | {}",
        n,
        h,
        steps,
        reps,
        per(r.min),
        per(r.median),
        per(cs.min),
        per(cs.median),
        per(r.min) / per(cs.min),
        per(r.median) / per(cs.median),
        per(r.min) / n as f64,
        per(cs.min) / n as f64,
        if bit_identical(&xr, &xc) {
            "bit-identical".to_string()
        } else {
            format!("rel diff {d:.1e}")
        }
    );
}

/// The paper's impact run: N = 6, impactor on, 1 s at h = 1e-5 s (1e5 RK4 steps).
fn bench_impact(ys: &Yardstick) {
    let p = Params::paper_rig();
    let start = Simulation::new(p.clone(), Loads::default(), 0.0).unwrap();
    let c = ys.chain(&p);
    let x0 = start.state().to_vec();
    let reps = 21;
    let (mut whole, mut comm, mut tc) = (Vec::new(), Vec::new(), Vec::new());
    let (mut xr, mut xr2) = (Vec::new(), Vec::new());
    let mut xc = x0.clone();
    for _ in 0..reps {
        let mut sim = start.clone();
        let t = Instant::now();
        sim.advance_to(1.0).unwrap();
        whole.push(t.elapsed());
        xr = sim.state().to_vec();

        // as an FMU master drives it: 1000 communication steps of 1 ms
        let mut sim = start.clone();
        let t = Instant::now();
        for k in 1..=1000 {
            sim.advance_to(f64::from(k) * 1e-3).unwrap();
        }
        comm.push(t.elapsed());
        xr2 = sim.state().to_vec();

        xc.copy_from_slice(&x0);
        let t = Instant::now();
        assert_eq!(c.steps(&mut xc, 100_000, 1e-5, Loads::default()), 100_000);
        tc.push(t.elapsed());
    }
    let d = rel_diff(&xr, &xc);
    assert!(d <= 1e-12, "impact run: Rust and C differ by {d:e}");
    let (w, cm, cs) = (stats(whole), stats(comm), stats(tc));
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!();
    println!("paper impact run (N = 6, 1 s, h = 1e-5 s, impactor on, {reps} reps):");
    println!(
        "  Rust advance_to(1.0):        min {:7.2} ms  median {:7.2} ms  ({:.3}× / {:.3}× C)",
        ms(w.min),
        ms(w.median),
        ms(w.min) / ms(cs.min),
        ms(w.median) / ms(cs.median)
    );
    println!(
        "  Rust 1000 × advance_to(1ms): min {:7.2} ms  median {:7.2} ms  ({:.3}× / {:.3}× C)",
        ms(cm.min),
        ms(cm.median),
        ms(cm.min) / ms(cs.min),
        ms(cm.median) / ms(cs.median)
    );
    println!(
        "  C ys_steps(1e5):             min {:7.2} ms  median {:7.2} ms",
        ms(cs.min),
        ms(cs.median)
    );
    println!(
        "  trajectories: Rust vs C {}; 1 ms vs 1 s calls {}; final-state checksum {:016x}",
        if bit_identical(&xr, &xc) {
            "bit-identical".to_string()
        } else {
            format!("rel diff {d:.1e}")
        },
        if bit_identical(&xr, &xr2) {
            "bit-identical".to_string()
        } else {
            format!("rel diff {:.1e}", rel_diff(&xr, &xr2))
        },
        checksum(&xr)
    );
}
