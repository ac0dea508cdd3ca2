//! `cargo bench --bench jacobian`: what Model Exchange will cost per call (issue 16 item 6) —
//! one right-hand side (what `GetDerivatives` evaluates), one directional derivative (`J v`)
//! and one adjoint (`Jᵀ w`) — against one RK4 stage of the Co-Simulation core (a quarter of
//! its step) at N = 6, 60, 600, interleaved in one run: each repetition times a batch of every
//! kind in turn, and the minimum over repetitions is reported with the median.

use sstruct::integrate::{LoadedChain, Rk4};
use sstruct::model::chain::{Chain, Regimes};
use sstruct::model::jacobian::{adjoint_derivative, directional_derivative};
use sstruct::{Loads, Params, Simulation};
use std::hint::black_box;
use std::time::Instant;

fn main() {
    println!("one evaluation (ns; min / median of 41 repetitions, kinds interleaved)");
    println!(
        "{:>6} {:>16} {:>16} {:>16} {:>16} {:>9} {:>9}",
        "N", "RK4 stage", "derivative", "J v", "Jᵀ w", "Jv/stage", "Jᵀw/stage"
    );
    for n in [6usize, 60, 600] {
        let mut p = Params::defaults(n);
        p.g = 0.0;
        let loads = Loads::tip(1.0, 0.0);
        // a state in motion: 2 ms after a 1 N tip load is applied
        let mut sim = Simulation::new(p.clone(), Loads::default(), 0.0).unwrap();
        sim.set_loads(loads);
        sim.advance_to(2e-3).unwrap();
        let chain = Chain::new(&p).unwrap();
        let x = sim.state().to_vec();
        let dim = x.len();
        let mut regimes = Regimes::default();
        chain.regimes_at(&x, &mut regimes);
        let d: Vec<f64> = (0..dim)
            .map(|i| ((i * 7919) % 13) as f64 / 13.0 - 0.5)
            .collect();
        let (mut out, mut state) = (vec![0.0; dim], x.clone());
        let mut rk4 = Rk4::new(dim);
        let sys = LoadedChain {
            chain: &chain,
            loads,
        };
        let batch = (200_000 / n).max(20);
        let h = p.h_int;
        let mut times: [Vec<f64>; 4] = Default::default();
        for _ in 0..41 {
            let mut time = |k: usize, f: &mut dyn FnMut()| {
                let t = Instant::now();
                for _ in 0..batch {
                    f();
                }
                times[k].push(t.elapsed().as_secs_f64() * 1e9 / batch as f64);
            };
            // an RK4 step is four stages: its time over 4
            time(0, &mut || {
                state.copy_from_slice(&x);
                black_box(rk4.step(&sys, &mut state, h));
            });
            time(1, &mut || chain.derivative(black_box(&x), loads, &mut out));
            time(2, &mut || {
                directional_derivative(
                    &chain,
                    black_box(&x),
                    loads,
                    &regimes,
                    &d,
                    Loads::default(),
                    &mut out,
                )
            });
            time(3, &mut || {
                black_box(adjoint_derivative(
                    &chain,
                    black_box(&x),
                    loads,
                    &regimes,
                    &d,
                    &mut out,
                ));
            });
        }
        let stat = |v: &mut Vec<f64>, scale: f64| {
            v.sort_by(f64::total_cmp);
            (v[0] * scale, v[v.len() / 2] * scale)
        };
        let stage = stat(&mut times[0], 0.25);
        let [_, t1, t2, t3] = &mut times;
        let (der, jv, jtw) = (stat(t1, 1.0), stat(t2, 1.0), stat(t3, 1.0));
        let cell = |(a, b): (f64, f64)| format!("{a:.0} / {b:.0}");
        println!(
            "{n:>6} {:>16} {:>16} {:>16} {:>16} {:>9.2} {:>9.2}",
            cell(stage),
            cell(der),
            cell(jv),
            cell(jtw),
            jv.0 / stage.0,
            jtw.0 / stage.0
        );
    }
}
