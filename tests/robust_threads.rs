//! Threads (issue 6, item 4): 8 threads, each with its own instance (different parameters and
//! inputs, so that any cross-talk would show), step concurrently for 10,000 communication
//! steps through the exported FMI functions. Each thread's trajectory — every Real variable
//! after every step — must be identical, bit for bit, to the same run done alone on one thread
//! beforehand: instances share no mutable state, and nothing in a step depends on timing.

#[path = "robust/fmi2.rs"]
mod fmi2;

use fmi2::*;
use std::io::Write;
use std::sync::{Arc, Barrier};
use std::time::Instant;

const THREADS: usize = 8;
/// 10,000 in the release build the test command runs; a tenth in a debug build (iteration),
/// which is some 30 times slower.
const STEPS: usize = if cfg!(debug_assertions) {
    1_000
} else {
    10_000
};
/// Communication step (s): 10,000 steps are 10 s of beam time, 100 RK4 substeps each.
const H: f64 = 1e-3;

/// One run of instance `k`: a 64-bit FNV-1a hash of the bits of every Real variable after every
/// step, and the final tip height. `barrier` lines the threads up before the first step.
fn run(k: usize, barrier: Option<&Barrier>) -> (u64, f64) {
    let mut fmu = Fmu::new(&format!("thread{k}"), 6);
    let vr = |f: &Fmu, name: &str| f.vr(name);
    // each thread its own beam: preload, damping, impactor on half of them
    let (m0, c0, imp) = (vr(&fmu, "M0[1]"), vr(&fmu, "c0"), vr(&fmu, "impactor"));
    assert_eq!(fmu.set_real(m0, 2.0 + 0.1 * k as f64), OK);
    assert_eq!(fmu.set_real(c0, 0.2 + 0.02 * k as f64), OK);
    let on = (k % 2) as i32;
    // SAFETY: one value reference, one value, live instance.
    assert_eq!(unsafe { fmi2SetBoolean(fmu.c, &imp, 1, &on) }, OK);
    fmu.initialize();
    let t_r = vr(&fmu, "T_r");
    let y_tip = vr(&fmu, "y_tip");
    let reals = fmu.real_vrs();
    if let Some(b) = barrier {
        b.wait();
    }
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    let mut t = 0.0;
    for step in 0..STEPS {
        // a load that changes with time and thread: a slow square wave
        let load = if (step / 500 + k) % 2 == 0 { 0.5 } else { -0.3 } * (1.0 + k as f64 / 8.0);
        assert_eq!(fmu.set_real(t_r, load), OK);
        let s = fmu.do_step(t, H);
        assert_eq!(s, OK, "thread {k} step {step}: {}", fmu.take_log());
        t = (step + 1) as f64 * H;
        let (s, values) = fmu.get_reals(&reals);
        assert_eq!(s, OK);
        for v in values {
            for b in v.to_bits().to_le_bytes() {
                hash ^= u64::from(b);
                hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
    }
    let (_, y) = fmu.get_real(y_tip);
    (hash, y)
}

#[test]
fn eight_threads_step_exactly_as_alone() {
    let t0 = Instant::now();
    let alone: Vec<(u64, f64)> = (0..THREADS).map(|k| run(k, None)).collect();
    let t_alone = t0.elapsed();
    // the runs differ from each other, so equality below is not trivial
    for a in 0..THREADS {
        for b in a + 1..THREADS {
            assert_ne!(
                alone[a].0, alone[b].0,
                "threads {a} and {b} have the same trajectory"
            );
        }
    }
    let t1 = Instant::now();
    let barrier = Arc::new(Barrier::new(THREADS));
    let handles: Vec<_> = (0..THREADS)
        .map(|k| {
            let b = Arc::clone(&barrier);
            std::thread::spawn(move || run(k, Some(&b)))
        })
        .collect();
    let together: Vec<(u64, f64)> = handles
        .into_iter()
        .map(|h| h.join().expect("a stepping thread panicked"))
        .collect();
    let t_together = t1.elapsed();
    for k in 0..THREADS {
        assert_eq!(
            together[k].0, alone[k].0,
            "thread {k}: the concurrent trajectory differs from the run alone (y_tip {} vs {})",
            together[k].1, alone[k].1
        );
        assert_eq!(together[k].1.to_bits(), alone[k].1.to_bits());
    }
    let _ = writeln!(
        std::io::stderr(),
        "robust_threads: {THREADS} threads x {STEPS} steps: every trajectory (all Real variables \
         after every step) bit-identical to its run alone ({:.1} s alone, {:.1} s concurrent)",
        t_alone.as_secs_f64(),
        t_together.as_secs_f64()
    );
}
