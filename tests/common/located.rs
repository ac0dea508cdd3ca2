//! The reference for the Model Exchange importers (`tests/fmi_exchange.rs` in Rust,
//! `examples/c/me_importer.c` in `tests/c_fmi.rs`): the paper's rig in the located Rust core.

use sstruct::{Loads, Params, Simulation};

/// The rig (impactor on, N = 6) in the Rust core with its switches located, `y_tip` compared
/// with an importer's `(t, y_tip)` samples (times increasing from 0): the largest difference
/// (m) and the number of switches the core located.
pub fn difference_to_located_core(samples: &[(f64, f64)]) -> (f64, u64) {
    let p = Params {
        impactor: true,
        locate_events: true,
        ..Params::defaults(6)
    };
    let mut sim = Simulation::new(p, Loads::default(), 0.0).unwrap();
    let mut worst: f64 = 0.0;
    for &(t, y) in samples {
        if t > 0.0 {
            sim.advance_to(t).unwrap();
        }
        worst = worst.max((sim.state()[6] - y).abs());
    }
    (worst, sim.located_events())
}
