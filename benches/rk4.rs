//! `cargo bench`: the cost of the hot path, measured against a C yardstick in the same run.
//!
//! - ns per RK4 step for N = 6 … 60000 links (constant tip load 1 N, default preloads, from the
//!   static equilibrium under gravity), Rust and C interleaved repetition by repetition;
//! - the wall time of the paper's impact run (N = 6, 1 s, h = 1e-5 s, impactor on).
//!
//! The yardstick `benches/c/yardstick.c` is the same O(N) scheme written by hand in C; it is
//! compiled here with `gcc -O2 -lm`, loaded with `dlopen`, and its trajectories are checked
//! against Rust's before any time is reported (they must agree to 1e-12 relative; they agree to
//! about 1e-14, the rounding of two different mass solves). Each timing is repeated; min and
//! median are reported.
//!
//! - the issue-12 table (`table`): Rust's core, Rust through its C API (`sstruct_step`, as a
//!   user pays: handle checks, state copy, divergence checks, output-cache invalidation), the
//!   project's C yardstick and the independent C yardstick `sstruct_bench.c` named by
//!   `SSTRUCT_YARDSTICK` (compiled here, run as its own program; "not found" when absent), one
//!   repetition of each in turn, after checking the independent yardstick's trajectories
//!   against Rust's.

use sstruct::integrate::{LoadedChain, Rk4};
use sstruct::model::chain::Chain;
use sstruct::model::stability::rk4_stability_limit;
use sstruct::model::statics;
use sstruct::{Loads, Params, Simulation};

#[path = "support/shared.rs"]
mod shared;
#[path = "support/yardstick.rs"]
mod yardstick;
use std::hint::black_box;
use std::time::{Duration, Instant};
use yardstick::Yardstick;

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
    let pinned = pin_to_one_cpu();
    let ys = Yardstick::build().expect("gcc must be installed to build the C yardstick");
    println!("sstruct RK4 benchmark — Rust vs C yardstick (gcc -O2, libm atan), one run");
    println!("{pinned}");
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
    if wanted("table") {
        issue12_table(&ys);
    }
}

/// Pins the bench's only thread, and so every program it starts (the shared yardstick), to the
/// CPU it runs on, and says which. On a virtual machine one virtual CPU can be slowed by its host while
/// another is not: a Rust repetition on one and the yardstick's on the other then compare the
/// CPUs, not the code (seen here: the in-process columns 40 % slower for a whole run, the
/// separate process not).
fn pin_to_one_cpu() -> String {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: sched_getcpu has no arguments; the set is a plain bit mask on the stack,
        // initialised by CPU_ZERO, and sched_setaffinity only reads it.
        unsafe {
            let cpu = libc::sched_getcpu();
            if cpu >= 0 && (cpu as usize) < 8 * std::mem::size_of::<libc::cpu_set_t>() {
                let mut set: libc::cpu_set_t = std::mem::zeroed();
                libc::CPU_ZERO(&mut set);
                libc::CPU_SET(cpu as usize, &mut set);
                if libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) == 0 {
                    return format!(
                        "every timing on CPU {cpu} (this process and its children pinned)"
                    );
                }
            }
        }
        "not pinned to one CPU (sched_setaffinity failed): timings may span CPUs".to_string()
    }
    #[cfg(not(target_os = "linux"))]
    {
        "not pinned to one CPU (Linux only): timings may span CPUs".to_string()
    }
}

/// ns per RK4 step at N links: constant tip load 1 N from the gravity equilibrium.
fn bench_steps(ys: &Yardstick, n: usize) {
    let mut p = Params::defaults(n);
    let chain = Chain::new(&p).unwrap();
    // the default h_int is beyond the stability limit for large N (the default preloads grow as
    // d², and with them the stiff zone's stiffness); stay well inside it
    let h = 1e-5f64.min(0.5 * rk4_stability_limit(&chain));
    p.h_int = h;
    let lay = chain.layout();
    let mut x0 = vec![0.0; lay.dim()];
    if let Ok(sol) = statics::equilibrium(&chain, Loads::default(), None) {
        x0[..=n].copy_from_slice(&sol.p);
    }
    let loads = Loads::tip(1.0, 0.0);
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
///
/// A 30 ms run is rarely left alone on a shared 2-core machine, so besides the whole run's min
/// and median it is also timed as 1000 communication intervals of 1 ms (100 steps each, as an
/// FMU master drives it): the sum over intervals of each interval's minimum over the
/// repetitions is the undisturbed run time.
fn bench_impact(ys: &Yardstick) {
    let p = Params::paper_rig();
    let start = Simulation::new(p.clone(), Loads::default(), 0.0).unwrap();
    let c = ys.chain(&p);
    let x0 = start.state().to_vec();
    let reps = 21;
    let (mut whole, mut tc) = (Vec::new(), Vec::new());
    let (mut best_r, mut best_c) = (vec![Duration::MAX; 1000], vec![Duration::MAX; 1000]);
    let (mut xr, mut xr2) = (Vec::new(), Vec::new());
    let mut xc = x0.clone();
    for _ in 0..reps {
        let mut sim = start.clone();
        let t = Instant::now();
        sim.advance_to(1.0).unwrap();
        whole.push(t.elapsed());
        xr = sim.state().to_vec();

        xc.copy_from_slice(&x0);
        let t = Instant::now();
        assert_eq!(c.steps(&mut xc, 100_000, 1e-5, Loads::default()), 100_000);
        tc.push(t.elapsed());

        // interval by interval, Rust and C interleaved
        let mut sim = start.clone();
        let mut xk = x0.clone();
        for k in 1..=1000u32 {
            let t = Instant::now();
            sim.advance_to(f64::from(k) * 1e-3).unwrap();
            best_r[k as usize - 1] = best_r[k as usize - 1].min(t.elapsed());
            let t = Instant::now();
            c.steps(&mut xk, 100, 1e-5, Loads::default());
            best_c[k as usize - 1] = best_c[k as usize - 1].min(t.elapsed());
        }
        xr2 = sim.state().to_vec();
    }
    // the yardstick integrates the first release's state (beam, drop mass, E_diss, W_ext); the
    // body region and the running maxima that follow it are Simulation's own
    let yard = start.chain().layout().y_h();
    let d = rel_diff(&xr[..yard], &xc[..yard]);
    assert!(d <= 1e-12, "impact run: Rust and C differ by {d:e}");
    let (w, cs) = (stats(whole), stats(tc));
    let (sum_r, sum_c): (Duration, Duration) = (best_r.iter().sum(), best_c.iter().sum());
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!();
    println!("paper impact run (N = 6, 1 s, h = 1e-5 s, impactor on, {reps} reps):");
    println!(
        "  whole run, min / median:      Rust {:6.2} / {:6.2} ms   C {:6.2} / {:6.2} ms   Rust/C {:.3} / {:.3}",
        ms(w.min),
        ms(w.median),
        ms(cs.min),
        ms(cs.median),
        ms(w.min) / ms(cs.min),
        ms(w.median) / ms(cs.median)
    );
    println!(
        "  1000 × 1 ms, Σ per-interval min: Rust {:6.2} ms   C {:6.2} ms   Rust/C {:.3}",
        ms(sum_r),
        ms(sum_c),
        ms(sum_r) / ms(sum_c)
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

/// Per-RK4-step times (ns) of the four implementations, one repetition of each in turn.
#[derive(Default)]
struct Row {
    core: Vec<f64>,
    capi: Vec<f64>,
    project_c: Vec<f64>,
    shared: Vec<f64>,
}

fn min_med(v: &[f64]) -> (f64, f64) {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    (s[0], s[s.len() / 2])
}

fn print_row(label: &str, reps: usize, r: &Row) {
    let (core, capi, pc) = (min_med(&r.core), min_med(&r.capi), min_med(&r.project_c));
    let cell = |x: (f64, f64)| format!("{:>9.1} {:>9.1}", x.0, x.1);
    let (shared, ratios) = if r.shared.is_empty() {
        (format!("{:>19}", "not found"), String::new())
    } else {
        let sh = min_med(&r.shared);
        (
            cell(sh),
            format!(
                "{:>6.3} {:>6.3} | {:>6.3} {:>6.3}",
                core.0 / sh.0,
                core.1 / sh.1,
                capi.0 / sh.0,
                capi.1 / sh.1
            ),
        )
    };
    println!(
        "{label:>14} {reps:>4} | {} | {} | {} | {shared} | {:>6.3} | {ratios}",
        cell(core),
        cell(capi),
        cell(pc),
        core.0 / pc.0,
    );
}

/// A C-API handle with parameters set by name (and arrays by base name), initialised.
fn capi_model(
    n: usize,
    set: &[(&str, f64)],
    arrays: &[(&str, &[f64])],
) -> *mut sstruct::capi::SstructModel {
    use sstruct::capi::*;
    let m = sstruct_new(n);
    assert!(!m.is_null());
    // SAFETY: `m` is a live handle; the names are NUL-terminated, the arrays as long as given.
    unsafe {
        for (name, v) in set {
            let c = std::ffi::CString::new(*name).unwrap();
            assert_eq!(sstruct_set(m, c.as_ptr(), *v), 0, "sstruct_set {name}");
        }
        for (name, v) in arrays {
            let c = std::ffi::CString::new(*name).unwrap();
            assert_eq!(
                sstruct_set_array(m, c.as_ptr(), v.as_ptr(), v.len()),
                0,
                "{name}"
            );
        }
        assert_eq!(sstruct_initialize(m), 0);
    }
    m
}

fn capi_get(m: *mut sstruct::capi::SstructModel, name: &str) -> f64 {
    let c = std::ffi::CString::new(name).unwrap();
    let mut v = f64::NAN;
    // SAFETY: live handle, NUL-terminated name, writable double.
    assert_eq!(
        unsafe { sstruct::capi::sstruct_get(m, c.as_ptr(), &mut v) },
        0
    );
    v
}

/// Issue 12's table: the paper rig, and N = 60, 600, 6000 links under a 1 N tip load (g = 0,
/// the project's default stable `h_int`, preloads by the design rule without gravity).
fn issue12_table(ys: &Yardstick) {
    use sstruct::capi::{sstruct_clone, sstruct_free, sstruct_step};
    let shared = shared::Shared::build();
    println!();
    println!(
        "issue 12: ns per RK4 step, one interleaved run (min / median); shared yardstick: {}",
        match &shared {
            Ok(_) => format!("{} built with gcc -O2", std::env::var(shared::ENV).unwrap()),
            Err(e) => e.clone(),
        }
    );
    println!(
        "{:>14} {:>4} | {:>19} | {:>19} | {:>19} | {:>19} | {:>6} | {:>13} | {:>13}",
        "case",
        "reps",
        "Rust core",
        "Rust C API",
        "project C",
        "shared C",
        "core/C",
        "core/shared",
        "C API/shared"
    );
    let shared = shared.ok();

    // --- the paper rig: N = 6, impactor on, 1 s at 1e-5 s -------------------------------------
    let p = Params::paper_rig();
    let start = Simulation::new(p.clone(), Loads::default(), 0.0).unwrap();
    // trajectories first, substep by substep (bit-identical to one 1 s call)
    let mut sim = start.clone();
    let (mut peak, mut y_min) = (0.0f64, f64::INFINITY);
    let mut samples = Vec::new();
    for k in 1..=100_000u32 {
        sim.advance_to(f64::from(k) * 1e-5).unwrap();
        // sampled every 0.1 ms, as the yardstick's CSV and the paper's figures
        if k % 10 == 0 {
            let o = sim.outputs();
            peak = peak.max(o.f_d);
            y_min = y_min.min(o.y_tip);
            samples.push(o.y_tip);
        }
    }
    let x_samples = sim.state().to_vec();
    let mut sim = start.clone();
    sim.advance_to(1.0).unwrap();
    let x_end = sim.state().to_vec();
    // sampling splits the run differently (substeps of (t_k − t_(k−1))/10, not exactly 1e-5 s)
    println!(
        "{:>14} 0.1 ms samples vs one 1 s call: y_tip {:.1e} m apart",
        "",
        (x_samples[6] - x_end[6]).abs()
    );
    if let Some(sh) = &shared {
        let imp = sh.impact();
        // the yardstick prints 6 decimals: agreement to half a unit of the last one
        assert!(
            (imp.peak_f_d - peak).abs() <= 5e-7 && (imp.min_y_tip - y_min).abs() <= 5e-7,
            "shared yardstick: peak F_d {} vs Rust {peak}, min y_tip {} vs Rust {y_min}",
            imp.peak_f_d,
            imp.min_y_tip
        );
        assert_eq!(imp.y_tip.len(), samples.len() + 1);
        let dy = imp.y_tip[1..]
            .iter()
            .zip(&samples)
            .fold(0.0f64, |m, ((_, a), b)| m.max((a - b).abs()));
        // both start from their own static solve (equal to round-off, ~1e-19 m); the rig's
        // 1 s is not chaotic, so the curves must agree far below the model's mm scale
        assert!(
            dy <= 1e-9,
            "shared yardstick's y_tip differs from Rust's by {dy:e} m"
        );
        println!(
            "{:>14} trajectories: peak F_d {:.6} N, min y_tip {:.6} m as Rust; y_tip every 0.1 ms within {dy:.1e} m",
            "rig check", imp.peak_f_d, imp.min_y_tip
        );
    }
    let c = ys.chain(&p);
    let m0 = capi_model(6, &[("impactor", 1.0)], &[]);
    let mut row = Row::default();
    let reps = 11;
    for rep in 0..reps + 1 {
        let mut sim = start.clone();
        let t = Instant::now();
        sim.advance_to(1.0).unwrap();
        let core = t.elapsed();
        assert!(bit_identical(sim.state(), &x_end));

        // SAFETY: `m0` is live; the clone is freed below.
        let m = unsafe { sstruct_clone(m0) };
        let t = Instant::now();
        for k in 0..1000 {
            // SAFETY: live handle
            assert_eq!(unsafe { sstruct_step(m, 1e-3) }, 0, "step {k}");
        }
        let capi = t.elapsed();
        // 1 ms calls, the time accumulated as t + dt: equal to round-off
        let dy = (capi_get(m, "y_tip") - sim.outputs().y_tip).abs();
        assert!(dy <= 1e-9, "C API vs core y_tip {dy:e} m");
        // SAFETY: `m` is not used after this
        unsafe { sstruct_free(m) };

        let mut xc = start.state().to_vec();
        let t = Instant::now();
        assert_eq!(c.steps(&mut xc, 100_000, 1e-5, Loads::default()), 100_000);
        let pc = t.elapsed();
        // the yardstick's state is the first release's (beam, drop mass, E_diss, W_ext)
        let yard = start.chain().layout().y_h();
        assert!(rel_diff(&xc[..yard], &x_end[..yard]) <= 1e-12);

        let sh = shared.as_ref().map(|s| s.impact().ns_per_step);
        if rep > 0 {
            let per = |d: Duration| d.as_secs_f64() * 1e9 / 1e5;
            row.core.push(per(core));
            row.capi.push(per(capi));
            row.project_c.push(per(pc));
            row.shared.extend(sh);
        }
    }
    // SAFETY: not used after this
    unsafe { sstruct_free(m0) };
    print_row("N = 6 rig", reps, &row);

    // --- long beams: g = 0, 1 N tip load from the (zero) equilibrium --------------------------
    for (n, steps, reps) in [
        (60usize, 10_000usize, 11usize),
        (600, 1000, 11),
        (6000, 100, 7),
    ] {
        let mut p = Params::defaults(n);
        p.g = 0.0;
        // the design rule M0_i = T* d_i + m g d_i²/(2 l), d_i = (N − i) l, with g = 0
        p.m0 = (1..n).map(|i| 2.977 * ((n - i) as f64 * p.l)).collect();
        let h = p.h_int;
        let chain = Chain::new(&p).unwrap();
        let lay = chain.layout();
        let mut x0 = vec![0.0; lay.dim()];
        let sol = statics::equilibrium(&chain, Loads::default(), None).unwrap();
        x0[..=n].copy_from_slice(&sol.p);
        x0[lay.y_m()] = sol.p[n] - p.l_d + p.drop_height;
        let loads = Loads::tip(1.0, 0.0);
        let sys = LoadedChain {
            chain: &chain,
            loads,
        };
        let mut rk4 = Rk4::new(lay.dim());
        let mut xr = x0.clone();
        for _ in 0..steps {
            rk4.step(&sys, &mut xr, h);
        }
        let x_end = xr.clone();
        let deflection = x_end[n] - x0[n];
        if let Some(sh) = &shared {
            let s = sh.scale(n, steps, 0.0, h);
            // printed to 9 significant digits: agreement to 1e-8 relative
            let rel = (s.tip_deflection - deflection).abs() / deflection.abs();
            assert!(
                rel <= 1e-8,
                "N = {n}: shared yardstick's tip deflection {} vs Rust {deflection}",
                s.tip_deflection
            );
        }
        let m0 = capi_model(n, &[("g", 0.0), ("h_int", h)], &[("M0", &p.m0)]);
        // SAFETY: live handle, NUL-terminated name
        assert_eq!(
            unsafe { sstruct::capi::sstruct_set(m0, c"T_r".as_ptr(), 1.0) },
            0
        );
        let c = ys.chain(&p);
        let mut row = Row::default();
        let per_call = 100;
        for rep in 0..reps + 1 {
            xr.copy_from_slice(&x0);
            let t = Instant::now();
            for _ in 0..steps {
                rk4.step(&sys, &mut xr, h);
            }
            let core = t.elapsed();
            assert!(bit_identical(&xr, &x_end));

            // SAFETY: `m0` is live; the clone is freed below.
            let m = unsafe { sstruct_clone(m0) };
            let t = Instant::now();
            for _ in 0..steps / per_call {
                // SAFETY: live handle
                assert_eq!(unsafe { sstruct_step(m, per_call as f64 * h) }, 0);
            }
            let capi = t.elapsed();
            let y_tip = capi_get(m, "y_tip");
            assert!(
                (y_tip - x_end[n]).abs() <= 1e-12 * x_end[n].abs().max(1e-9),
                "N = {n}: C API y_tip {y_tip} vs core {}",
                x_end[n]
            );
            // SAFETY: `m` is not used after this
            unsafe { sstruct_free(m) };

            let mut xc = x0.clone();
            let t = Instant::now();
            assert_eq!(c.steps(&mut xc, steps, h, loads), steps);
            let pc = t.elapsed();
            assert!(rel_diff(&xc, &x_end) <= 1e-12);

            let sh = shared
                .as_ref()
                .map(|s| s.scale(n, steps, 0.0, h).ns_per_step);
            if rep > 0 {
                let per = |d: Duration| d.as_secs_f64() * 1e9 / steps as f64;
                row.core.push(per(core));
                row.capi.push(per(capi));
                row.project_c.push(per(pc));
                row.shared.extend(sh);
            }
        }
        // SAFETY: not used after this
        unsafe { sstruct_free(m0) };
        print_row(&format!("N = {n} h={h:.0e}"), reps, &row);
    }
}
