//! Numerical faults (issue 6, item 5).
//!
//! Choice (documented in the variable table and `Simulation::new`): an `h_int` beyond the RK4
//! stability limit of the stiffest mode is *refused* at initialisation, not warned about — a
//! run past the limit is garbage from the first substep, and a warning is easy to miss. The
//! limit is the calculated parameter `h_stable`, computed from the largest joint stiffness
//! `2 M0 f/pi + k` at `alpha = 0` and the smallest inertia (`model::stability::rk4_stability_limit`).
//! A state that blows up anyway (a huge input) gives `fmi2Discard` with the last good time,
//! and the outputs stay finite.

#[path = "robust/fmi2.rs"]
mod fmi2;

use fmi2::*;
use std::ffi::c_int;

/// Reads `h_stable` in Initialization Mode (a calculated parameter, readable from there).
fn h_stable(fmu: &mut Fmu) -> f64 {
    let vr = fmu.vr("h_stable");
    let (s, h) = fmu.get_real(vr);
    assert_eq!(s, OK, "{}", fmu.take_log());
    assert!(h.is_finite() && h > 0.0, "h_stable = {h}");
    h
}

fn enter(fmu: &mut Fmu) {
    // SAFETY: live instance.
    unsafe {
        assert_eq!(fmi2SetupExperiment(fmu.c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(fmu.c), OK);
    }
}

#[test]
fn h_int_beyond_the_stability_limit_is_refused_naming_the_limit() {
    let mut fmu = Fmu::new("hint", 6);
    enter(&mut fmu);
    let limit = h_stable(&mut fmu);
    // the default h_int = 1e-5 s is within the limit: a limit below it would refuse the default
    assert!(limit > 1e-5, "h_stable = {limit}");
    let h_int = fmu.vr("h_int");
    assert_eq!(fmu.set_real(h_int, 1.5 * limit), OK);
    fmu.take_log();
    // SAFETY: live instance.
    let s = unsafe { fmi2ExitInitializationMode(fmu.c) };
    let log = fmu.take_log();
    assert_eq!(s, ERROR, "{log}");
    let limit_text = format!("{limit:.3e}");
    assert!(
        log.contains("h_int") && log.contains(&limit_text) && log.contains("stability limit"),
        "the message must name h_int and the limit {limit_text}: {log}"
    );
}

#[test]
fn h_int_just_under_the_limit_runs_stable() {
    // The limit is real, not a guess: at 0.9 h_stable a default beam (gravity, no input) runs
    // 0.2 s and stays at rest near its equilibrium (no step is discarded, outputs finite).
    let mut fmu = Fmu::new("hint-under", 6);
    enter(&mut fmu);
    let limit = h_stable(&mut fmu);
    let h_int = fmu.vr("h_int");
    assert_eq!(fmu.set_real(h_int, 0.9 * limit), OK);
    // SAFETY: live instance.
    assert_eq!(
        unsafe { fmi2ExitInitializationMode(fmu.c) },
        OK,
        "{}",
        fmu.take_log()
    );
    let y_tip = fmu.vr("y_tip");
    let (_, y0) = fmu.get_real(y_tip);
    for k in 0..200 {
        assert_eq!(fmu.do_step(k as f64 * 1e-3, 1e-3), OK, "{}", fmu.take_log());
    }
    let (_, y1) = fmu.get_real(y_tip);
    // started at the static equilibrium: the tip moves by far less than a millimetre
    assert!((y1 - y0).abs() < 1e-3, "y_tip {y0} -> {y1}");
}

/// Steps with input `t_r` until the FMU discards one; checks the Discard contract.
fn blow_up(name: &str, t_r: f64, h_int_factor: f64) {
    let mut fmu = Fmu::new(name, 6);
    enter(&mut fmu);
    let limit = h_stable(&mut fmu);
    let h_int = fmu.vr("h_int");
    assert_eq!(fmu.set_real(h_int, h_int_factor * limit), OK);
    // SAFETY: live instance.
    assert_eq!(
        unsafe { fmi2ExitInitializationMode(fmu.c) },
        OK,
        "{}",
        fmu.take_log()
    );
    // a few good steps, then the absurd load
    let mut t = 0.0;
    for _ in 0..5 {
        assert_eq!(fmu.do_step(t, 1e-3), OK);
        t += 1e-3;
    }
    let reals = fmu.real_vrs();
    let (_, before) = fmu.get_reals(&reals);
    let vr_t_r = fmu.vr("T_r");
    assert_eq!(fmu.set_real(vr_t_r, t_r), OK);
    fmu.take_log();
    let mut status = OK;
    let mut steps = 0;
    while status == OK && steps < 2000 {
        status = fmu.do_step(t, 1e-3);
        if status == OK {
            t += 1e-3;
            steps += 1;
        }
    }
    let log = fmu.take_log();
    assert_eq!(
        status, DISCARD,
        "T_r = {t_r}: expected a discarded step; log: {log}"
    );
    assert!(log.contains("fmi2LastSuccessfulTime"), "{log}");
    // the last good time is the start of the refused step
    let mut last = f64::NAN;
    // SAFETY: live instance, valid out-pointer.
    assert_eq!(
        unsafe { fmi2GetRealStatus(fmu.c, LAST_SUCCESSFUL_TIME, &mut last) },
        OK
    );
    assert!(
        (last - t).abs() <= 1e-12,
        "fmi2LastSuccessfulTime = {last}, expected {t}"
    );
    let mut terminated: c_int = -1;
    // SAFETY: as above.
    assert_eq!(
        unsafe { fmi2GetBooleanStatus(fmu.c, TERMINATED, &mut terminated) },
        OK
    );
    assert!(terminated == 0 || terminated == 1);
    // every output is finite: those of the last good time (the input reads back as set). An
    // output with direct feedthrough of a non-finite input (a_tip) reads as the last finite
    // inputs give it, the first such read with fmi2Warning naming it (issue 16, item 5: a
    // master reading every output in one call must get them all), never as NaN.
    let table = fmu.table();
    let mut after = vec![f64::NAN; reals.len()];
    let mut warnings = 0;
    for (k, &vr) in reals.iter().enumerate() {
        let v = table.by_vr(vr).unwrap();
        let (s, x) = fmu.get_real(vr);
        let log = fmu.take_log();
        after[k] = x;
        if v.family.causality == sstruct::variables::Causality::Input {
            continue;
        }
        assert!(x.is_finite(), "{} = {x}", v.name());
        if s == WARNING {
            warnings += 1;
            assert!(
                log.contains(&v.name()) && log.contains("last finite inputs"),
                "{log}"
            );
        } else {
            assert_eq!(s, OK, "{}: {log}", v.name());
        }
    }
    assert!(
        warnings <= usize::from(!t_r.is_finite()),
        "{warnings} warnings"
    );
    // with a load that diverged in the first refused step, the state is that of time t
    if steps == 0 {
        let y = table.by_name("y_tip").unwrap().vr;
        let i = reals.iter().position(|&r| r == y).unwrap();
        assert!(before[i].is_finite() && after[i].is_finite());
    }
    // StepFailed: no further step, but the master can still terminate or reset
    // SAFETY: live instance.
    assert_eq!(unsafe { fmi2Terminate(fmu.c) }, OK);
    // SAFETY: live instance.
    assert_eq!(unsafe { fmi2Reset(fmu.c) }, OK);
}

#[test]
fn a_huge_input_just_under_the_limit_is_discarded_with_the_last_good_time() {
    blow_up("huge-input", 1e7, 0.99);
}

#[test]
fn an_absurd_input_is_discarded_with_the_last_good_time() {
    blow_up("absurd-input", 1e300, 1.0);
}

#[test]
fn a_non_finite_input_is_discarded_not_propagated() {
    blow_up("nan-input", f64::NAN, 0.5);
    blow_up("inf-input", f64::NEG_INFINITY, 0.5);
}

#[test]
fn after_a_discard_the_master_can_roll_back_and_continue() {
    let mut fmu = Fmu::new("rollback", 6);
    fmu.initialize();
    for k in 0..10 {
        assert_eq!(fmu.do_step(k as f64 * 1e-3, 1e-3), OK);
    }
    let mut saved: FmuState = std::ptr::null_mut();
    // SAFETY: live instance, valid out-pointer.
    assert_eq!(unsafe { fmi2GetFMUstate(fmu.c, &mut saved) }, OK);
    let t_r = fmu.vr("T_r");
    assert_eq!(fmu.set_real(t_r, 1e9), OK);
    assert_eq!(fmu.do_step(0.01, 1e-3), DISCARD);
    // SAFETY: saved is a live state of this instance.
    assert_eq!(
        unsafe { fmi2SetFMUstate(fmu.c, saved) },
        OK,
        "{}",
        fmu.take_log()
    );
    assert_eq!(fmu.set_real(t_r, 0.5), OK);
    for k in 10..20 {
        assert_eq!(fmu.do_step(k as f64 * 1e-3, 1e-3), OK, "{}", fmu.take_log());
    }
    // SAFETY: freed once, then never used.
    assert_eq!(unsafe { fmi2FreeFMUstate(fmu.c, &mut saved) }, OK);
    assert!(saved.is_null());
}

#[test]
fn a_communication_step_too_long_to_compute_is_refused_at_once() {
    // 1e7 s at h_int = 1e-5 s would be 1e12 RK4 substeps (hours): refused, never started
    let mut fmu = Fmu::new("long-step", 6);
    fmu.initialize();
    let t0 = std::time::Instant::now();
    let s = fmu.do_step(0.0, 1e7);
    let log = fmu.take_log();
    assert_eq!(s, ERROR, "{log}");
    assert!(t0.elapsed().as_secs_f64() < 1.0);
    assert!(log.contains("substeps"), "{log}");
}
