//! FMI 2.0 Model Exchange through the exported `fmi2*` functions, in process: the state
//! machine, the derivative the Co-Simulation core integrates (bit for bit at the same state),
//! event indicators and mode switching, refusals; and a fixed-step RK4 importer with event
//! location written here against the FMI API alone, which must reproduce the located core.

mod common;
mod fmi_support;

use fmi_support::*;
use sstruct::fmi2::functions::*;
use sstruct::fmi2::types::*;
use sstruct::integrate::exchange::{continuous_state_count, event_indicator_count, exchanged};
use sstruct::model::chain::Chain;
use sstruct::{Loads, Params, Simulation};

/// The ME instance's continuous states.
fn states(f: &Fmu) -> Vec<f64> {
    let mut x = vec![f64::NAN; continuous_state_count(f.n)];
    assert_eq!(
        unsafe { fmi2GetContinuousStates(f.c, x.as_mut_ptr(), x.len()) },
        fmi2OK
    );
    x
}

/// Sets the states at time `t` and returns the derivatives.
fn derivatives_at(f: &Fmu, t: f64, x: &[f64]) -> Vec<f64> {
    let mut dx = vec![f64::NAN; x.len()];
    unsafe {
        assert_eq!(fmi2SetTime(f.c, t), fmi2OK);
        assert_eq!(fmi2SetContinuousStates(f.c, x.as_ptr(), x.len()), fmi2OK);
        assert_eq!(
            fmi2GetDerivatives(f.c, dx.as_mut_ptr(), dx.len()),
            fmi2OK,
            "{:?}",
            f.log().last()
        );
    }
    dx
}

/// The event indicators at the states as set.
fn indicators(f: &Fmu) -> Vec<f64> {
    let mut z = vec![f64::NAN; event_indicator_count(f.n)];
    assert_eq!(
        unsafe { fmi2GetEventIndicators(f.c, z.as_mut_ptr(), z.len()) },
        fmi2OK
    );
    z
}

/// Event Mode: `fmi2NewDiscreteStates` once (the FMU asks for no iteration), then
/// Continuous-Time Mode; returns the event info.
fn handle_event(f: &Fmu) -> fmi2EventInfo {
    let mut info = fmi2EventInfo::default();
    unsafe {
        assert_eq!(fmi2NewDiscreteStates(f.c, &mut info), fmi2OK);
        assert_eq!(info.newDiscreteStatesNeeded, fmi2False);
        assert_eq!(fmi2EnterContinuousTimeMode(f.c), fmi2OK);
    }
    info
}

/// The paper's rig (impactor on) as an ME instance, initialised, in Continuous-Time Mode.
fn rig(locate: bool) -> Fmu {
    let f = Fmu::model_exchange(6);
    assert_eq!(f.set_bool("impactor", true), fmi2OK);
    if locate {
        assert_eq!(f.set_bool("locate_events", true), fmi2OK);
    }
    f.init(0.0, None);
    handle_event(&f);
    f
}

#[test]
fn the_derivative_is_the_one_the_co_simulation_core_integrates_bit_for_bit() {
    let f = rig(false);
    let p = Params {
        impactor: true,
        ..Params::defaults(6)
    };
    // the same initial state as the core's
    let mut sim = Simulation::new(p.clone(), Loads::default(), 0.0).unwrap();
    let m = continuous_state_count(6);
    assert_eq!(bits(&states(&f)), bits(&exchanged(6, sim.state())));
    // at states of the core along the rig's run (cable slack, then taut), in the mode the laws
    // give there (an event switches it), the derivative is Chain::derivative's, every bit
    let chain = Chain::new(&p).unwrap();
    for t in [0.1, 0.23, 0.26, 0.3] {
        sim.advance_to(t).unwrap();
        let x = exchanged(6, sim.state());
        unsafe {
            assert_eq!(fmi2SetTime(f.c, t), fmi2OK);
            assert_eq!(fmi2SetContinuousStates(f.c, x.as_ptr(), m), fmi2OK);
            assert_eq!(fmi2EnterEventMode(f.c), fmi2OK);
        }
        handle_event(&f);
        let dx = derivatives_at(&f, t, &x);
        let mut want = vec![0.0; sim.state().len()];
        chain.derivative(sim.state(), Loads::default(), &mut want);
        assert_eq!(bits(&dx), bits(&exchanged(6, &want)), "t = {t}");
        // the outputs are those of the state as set
        assert_eq!(f.real("y_tip").to_bits(), x[6].to_bits());
    }
}

/// RK4 over `h` from `(t, x)` through the FMI calls alone.
fn rk4(f: &Fmu, t: f64, x: &[f64], h: f64) -> Vec<f64> {
    let axpy = |a: &[f64], s: f64, k: &[f64]| -> Vec<f64> {
        a.iter().zip(k).map(|(a, k)| a + s * k).collect()
    };
    let k1 = derivatives_at(f, t, x);
    let k2 = derivatives_at(f, t + 0.5 * h, &axpy(x, 0.5 * h, &k1));
    let k3 = derivatives_at(f, t + 0.5 * h, &axpy(x, 0.5 * h, &k2));
    let k4 = derivatives_at(f, t + h, &axpy(x, h, &k3));
    (0..x.len())
        .map(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
        .collect()
}

#[test]
fn a_fixed_step_importer_with_event_location_reproduces_the_located_core() {
    // the importer: RK4 at the core's h_int, the mode frozen over each step; where an event
    // indicator turns negative, the event time is bisected to 1e-14 s, the far side taken,
    // Event Mode switches the mode, and the step goes on — what the located core does
    let f = rig(false);
    let h = 1e-5;
    let (mut t, mut x) = (0.0, states(&f));
    let mut events = Vec::new();
    let mut samples = Vec::new();
    for k in 1..=30_000u32 {
        let t_end = f64::from(k) * h;
        while t_end - t > 1e-15 {
            let span = t_end - t;
            let x1 = rk4(&f, t, &x, span);
            unsafe { fmi2SetContinuousStates(f.c, x1.as_ptr(), x1.len()) };
            if indicators(&f).iter().all(|&z| z >= 0.0) {
                (t, x) = (t_end, x1);
                break;
            }
            let (mut lo, mut hi) = (0.0, span);
            let mut far = x1;
            while hi - lo > 1e-14 {
                let mid = 0.5 * (lo + hi);
                let xm = rk4(&f, t, &x, mid);
                unsafe { fmi2SetContinuousStates(f.c, xm.as_ptr(), xm.len()) };
                if indicators(&f).iter().all(|&z| z >= 0.0) {
                    lo = mid;
                } else {
                    (hi, far) = (mid, xm);
                }
            }
            (t, x) = (t + hi, far);
            unsafe {
                fmi2SetTime(f.c, t);
                fmi2SetContinuousStates(f.c, x.as_ptr(), x.len());
                assert_eq!(fmi2EnterEventMode(f.c), fmi2OK);
            }
            let info = handle_event(&f);
            assert_eq!(info.terminateSimulation, fmi2False);
            events.push(t);
            assert!(indicators(&f).iter().all(|&z| z >= 0.0), "t = {t}");
        }
        unsafe {
            let (mut enter, mut stop) = (fmi2True, fmi2True);
            fmi2SetContinuousStates(f.c, x.as_ptr(), x.len());
            assert_eq!(
                fmi2CompletedIntegratorStep(f.c, fmi2True, &mut enter, &mut stop),
                fmi2OK
            );
            assert_eq!((enter, stop), (fmi2False, fmi2False));
        }
        if k % 100 == 0 {
            samples.push((t, x[6]));
        }
    }
    // the located core, sampled at the same 1 ms points
    let (worst, located) = common::located::difference_to_located_core(&samples);
    // both are RK4 at 1e-5 s with the switches located: the located core is 2.3e-11 m from
    // the converged solution here (docs/model.md), and bisection to 1e-14 s moves a switch by
    // far less than that; 1e-9 m leaves room for neither to be hiding a first-order error (the
    // plain scheme is 1e-5 m off)
    assert!(worst <= 1e-9, "y_tip differs by up to {worst:e} m");
    assert_eq!(events.len() as u64, located, "{events:?}");
    // the cable goes taut at t = 0.225 s (drop height g 0.225²/2)
    assert!((events[0] - 0.225).abs() < 1e-3, "{events:?}");
    // the running maxima were sampled at the steps: theta_max is at least every |theta| seen
    assert!(f.real("theta_max") >= f.real("theta[6]").abs());
    println!("ME importer vs located core: {worst:e} m, events at {events:?}");
}

#[test]
fn calls_out_of_sequence_and_bad_arguments_are_refused_with_a_reason() {
    let f = Fmu::model_exchange(6);
    let m = continuous_state_count(6);
    let mut x = vec![0.0; m];
    unsafe {
        // before initialisation: no states yet, but the nominals are known
        assert_eq!(fmi2GetDerivatives(f.c, x.as_mut_ptr(), m), fmi2Error);
        assert!(f.last().message.contains("illegal call"), "{:?}", f.last());
    }
    let f = Fmu::model_exchange(6);
    unsafe {
        assert_eq!(
            fmi2GetNominalsOfContinuousStates(f.c, x.as_mut_ptr(), m),
            fmi2OK
        );
        assert!(x.iter().all(|v| v.is_finite() && *v > 0.0), "{x:?}");
    }
    f.init(0.0, None);
    unsafe {
        // in Event Mode: no states may be set, no step taken
        assert_eq!(fmi2SetContinuousStates(f.c, x.as_ptr(), m), fmi2Error);
    }
    let f = Fmu::model_exchange(6);
    f.init(0.0, None);
    unsafe {
        assert_eq!(fmi2DoStep(f.c, 0.0, 1e-3, fmi2True), fmi2Error);
        assert!(f.last().message.contains("fmi2DoStep"), "{:?}", f.last());
    }
    let f = Fmu::model_exchange(6);
    f.init(0.0, None);
    handle_event(&f);
    unsafe {
        // wrong sizes, named
        assert_eq!(fmi2GetDerivatives(f.c, x.as_mut_ptr(), m - 1), fmi2Error);
        let msg = f.last().message;
        assert!(
            msg.contains(&format!(
                "{} values asked for, this instance has {m}",
                m - 1
            )),
            "{msg}"
        );
    }
    let f = Fmu::model_exchange(6);
    f.init(0.0, None);
    handle_event(&f);
    let good = states(&f);
    unsafe {
        // a non-finite state: Discard, nothing taken
        let mut bad = good.clone();
        bad[3] = f64::NAN;
        assert_eq!(fmi2SetContinuousStates(f.c, bad.as_ptr(), m), fmi2Discard);
        assert_eq!(bits(&states(&f)), bits(&good));
        // a non-finite input: the derivatives are Discarded, every output still reads
        assert_eq!(f.set_real("T_r", f64::NAN), fmi2OK);
        assert_eq!(fmi2GetDerivatives(f.c, x.as_mut_ptr(), m), fmi2Discard);
        let (st, a) = f.get_real("a_tip");
        assert!(st == fmi2OK || st == fmi2Warning, "{st}");
        assert!(a.is_finite());
        assert_eq!(f.set_real("T_r", 0.5), fmi2OK);
        assert_eq!(fmi2GetDerivatives(f.c, x.as_mut_ptr(), m), fmi2OK);
        // NULL pointers with a length are refused, never dereferenced
        assert_eq!(
            fmi2GetEventIndicators(f.c, std::ptr::null_mut(), 8),
            fmi2Error
        );
    }
}

#[test]
fn an_fmu_state_of_one_interface_is_refused_by_the_other() {
    let me = Fmu::model_exchange(6);
    me.init(0.0, None);
    let cs = Fmu::new(6);
    cs.init(0.0, None);
    unsafe {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(me.c, &mut s), fmi2OK);
        assert_eq!(fmi2SetFMUstate(cs.c, s), fmi2Error);
        assert!(
            cs.last().message.contains("Model Exchange state EventMode"),
            "{:?}",
            cs.last()
        );
        // in its own interface it restores
        let me2 = Fmu::model_exchange(6);
        assert_eq!(fmi2SetFMUstate(me2.c, s), fmi2OK);
        assert_eq!(bits(&states(&me2)), bits(&states(&me)));
        fmi2FreeFMUstate(me.c, &mut s);
    }
}

#[test]
fn the_directional_derivative_matches_central_differences_of_get_derivatives() {
    // J v through fmi2GetDirectionalDerivative, every derivative as unknown and every state
    // and T_r as knowns, against (f(x + h v) − f(x − h v))/2h through fmi2GetDerivatives at a
    // state of the rig's run with the cable taut (mode frozen between the two evaluations:
    // both are at states of the same mode); h as in tests/model_jacobian.rs
    let f = rig(false);
    let p = Params {
        impactor: true,
        ..Params::defaults(6)
    };
    let mut sim = Simulation::new(p, Loads::default(), 0.0).unwrap();
    sim.advance_to(0.26).unwrap();
    let m = continuous_state_count(6);
    let x = exchanged(6, sim.state());
    unsafe {
        fmi2SetContinuousStates(f.c, x.as_ptr(), m);
        assert_eq!(fmi2EnterEventMode(f.c), fmi2OK);
    }
    handle_event(&f);
    let table = &f.table;
    let mut unknowns: Vec<(usize, u32)> = table
        .iter()
        .filter_map(|v| Some((sstruct::variables::derivative_index(&v, 6)?, v.vr)))
        .collect();
    unknowns.sort();
    let unknowns: Vec<u32> = unknowns.into_iter().map(|(_, vr)| vr).collect();
    // the states' value references in the state order (the table lists y_m … v_H_now, outputs
    // of old, before p and v)
    let mut states: Vec<(usize, u32)> = table
        .iter()
        .filter_map(|v| Some((sstruct::variables::state_index(&v, 6)?, v.vr)))
        .collect();
    states.sort();
    let states: Vec<u32> = states.into_iter().map(|(_, vr)| vr).collect();
    assert_eq!((unknowns.len(), states.len()), (m, m));
    // a direction: node heights by ~3e-4 m per unit (joint angles of 3e-3 rad), the rest O(1)
    let dir: Vec<f64> = (0..m)
        .map(|i| {
            let u = ((i * 7919) % 13) as f64 / 13.0 - 0.5;
            if i <= 6 {
                3e-4 * u
            } else {
                u
            }
        })
        .collect();
    let mut knowns = states.clone();
    knowns.push(f.vr("T_r"));
    let mut seeds = dir.clone();
    seeds.push(0.7);
    let mut jv = vec![f64::NAN; m];
    unsafe {
        assert_eq!(
            fmi2GetDirectionalDerivative(
                f.c,
                unknowns.as_ptr(),
                m,
                knowns.as_ptr(),
                knowns.len(),
                seeds.as_ptr(),
                jv.as_mut_ptr()
            ),
            fmi2OK,
            "{:?}",
            f.last()
        );
    }
    let h = 1e-5;
    let at = |s: f64| {
        let xs: Vec<f64> = x.iter().zip(&dir).map(|(a, d)| a + s * d).collect();
        assert_eq!(f.set_real("T_r", 0.7 * s), fmi2OK);
        derivatives_at(&f, 0.26, &xs)
    };
    let (fp, fm) = (at(h), at(-h));
    let scale = jv.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for i in 0..m {
        let fd = (fp[i] - fm[i]) / (2.0 * h);
        assert!(
            (fd - jv[i]).abs() <= 1e-6 * scale,
            "state {i}: J v = {:e}, central difference {fd:e}",
            jv[i]
        );
    }
    // an output as unknown, or a derivative as known, is refused by name
    let y_tip = [f.vr("y_tip")];
    let mut out = [0.0];
    unsafe {
        let st = fmi2GetDirectionalDerivative(
            f.c,
            y_tip.as_ptr(),
            1,
            knowns.as_ptr(),
            1,
            seeds.as_ptr(),
            out.as_mut_ptr(),
        );
        assert_eq!(st, fmi2Error);
        assert!(f.last().message.contains("y_tip"), "{:?}", f.last());
    }
}
