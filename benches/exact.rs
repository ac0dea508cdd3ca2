//! `cargo bench --bench exact`: the exact chain (issue 17) beside the small-angle one.
//!
//! - one RK4 step of each kinematics at N = 6 and N = 600, interleaved repetition by
//!   repetition in one run (goals: exact ≤ 1.5× at N = 6, ≤ 2× at N = 600);
//! - one exact derivative evaluation against `pin.aba` (Pinocchio's articulated-body algorithm)
//!   on the same chain through its Python binding, timed in a Python loop minus the same loop
//!   calling a no-op (`benches/support/pin_aba.py`; skipped when `.venv` has no Pinocchio).
//!
//! The state: 2 ms into a swing from a 1 rad bend (the tip link at 1 rad), so both chains move
//! at large angles and the atan of Eq. 1 takes its full path.

use sstruct::integrate::{LoadedChain, Rk4};
use sstruct::model::chain::Chain;
use sstruct::model::params::Kinematics;
use sstruct::{Loads, Params, Simulation};
use std::hint::black_box;
use std::process::Command;
use std::time::Instant;

fn min_med(mut v: Vec<f64>) -> (f64, f64) {
    v.sort_by(f64::total_cmp);
    (v[0], v[v.len() / 2])
}

/// A moving state of `kinematics` at N = `n`: released from a bend of 1 rad at the tip, spread
/// evenly over the joints.
fn moving(n: usize, kinematics: Kinematics) -> (Params, Vec<f64>) {
    let mut p = Params::defaults(n);
    p.kinematics = kinematics;
    p.init_static = false;
    let bend = 1.0 / (n - 1) as f64;
    p.q_start = vec![0.0; n + 1];
    p.q_start[2..].iter_mut().for_each(|a| *a = bend);
    let mut sim = Simulation::new(p.clone(), Loads::default(), 0.0).unwrap();
    sim.advance_to(2e-3).unwrap();
    (p, sim.state().to_vec())
}

fn main() {
    println!("one RK4 step (ns; min / median of 101 repetitions, kinematics interleaved)");
    println!(
        "{:>5} {:>20} {:>20} {:>14}",
        "N", "small_angle", "exact", "exact/small (min)"
    );
    let mut derivative_ns = Vec::new();
    for n in [6usize, 600] {
        let setups: Vec<(Params, Vec<f64>, Chain)> = [Kinematics::SmallAngle, Kinematics::Exact]
            .into_iter()
            .map(|k| {
                let (p, x) = moving(n, k);
                let c = Chain::new(&p).unwrap();
                (p, x, c)
            })
            .collect();
        let loads = Loads::tip(1.0, 0.0);
        let batch = (400_000 / n).max(20);
        let mut times: [Vec<f64>; 3] = Default::default();
        let mut states: Vec<Vec<f64>> = setups.iter().map(|s| s.1.clone()).collect();
        let mut rk4 = Rk4::new(setups[0].1.len());
        let mut out = vec![0.0; setups[0].1.len()];
        for _ in 0..101 {
            for (k, (p, x, chain)) in setups.iter().enumerate() {
                let sys = LoadedChain { chain, loads };
                let t = Instant::now();
                for _ in 0..batch {
                    states[k].copy_from_slice(x);
                    black_box(rk4.step(&sys, &mut states[k], p.h_int));
                }
                times[k].push(t.elapsed().as_secs_f64() * 1e9 / batch as f64);
            }
            let (_, x, chain) = &setups[1];
            let t = Instant::now();
            for _ in 0..batch {
                chain.derivative(black_box(x), loads, &mut out);
                black_box(&out);
            }
            times[2].push(t.elapsed().as_secs_f64() * 1e9 / batch as f64);
        }
        let [s, e, d] = times.map(min_med);
        println!(
            "{n:>5} {:>9.1} {:>9.1} {:>9.1} {:>9.1} {:>14.2}",
            s.0,
            s.1,
            e.0,
            e.1,
            e.0 / s.0
        );
        derivative_ns.push((n, d.0, setups[1].0.clone()));
    }
    println!();
    println!("one exact derivative vs pin.aba (ns, min; pin.aba minus its Python loop's no-op)");
    let python = concat!(env!("CARGO_MANIFEST_DIR"), "/.venv/bin/python");
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/support/pin_aba.py");
    for (n, ours, p) in derivative_ns {
        let run = Command::new(python)
            .arg(script)
            .args([
                n.to_string(),
                p.l.to_string(),
                p.m.to_string(),
                p.j.to_string(),
                p.g.to_string(),
                "21".to_string(),
            ])
            .output();
        match run {
            Ok(o) if o.status.success() => {
                let text = String::from_utf8_lossy(&o.stdout);
                let v: Vec<f64> = text
                    .split_whitespace()
                    .filter_map(|s| s.parse().ok())
                    .collect();
                let (aba, lp) = (v[0], v[1]);
                println!(
                    "N = {n:>4}: exact derivative {ours:.0} ns, pin.aba {aba:.0} ns − loop {lp:.0} ns \
                     = {:.0} ns; ratio ours/pin {:.2}",
                    aba - lp,
                    ours / (aba - lp)
                );
            }
            _ => println!("N = {n}: pin.aba not timed (no Pinocchio in .venv)"),
        }
    }
}
