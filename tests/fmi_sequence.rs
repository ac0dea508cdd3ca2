//! The FMI 2.0 Co-Simulation calling sequence through the exported functions, compared with the
//! same beam driven directly through `sstruct::instance::Instance`.

mod fmi_support;

use fmi_support::{bits, Fmu};
use sstruct::fmi2::functions::*;
use sstruct::fmi2::types::*;
use sstruct::instance::Instance;
use sstruct::integrate::MAX_STEP_WORK;
use std::ffi::CStr;

#[test]
fn platform_and_version() {
    unsafe {
        assert_eq!(
            CStr::from_ptr(fmi2GetTypesPlatform()).to_str(),
            Ok("default")
        );
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_str(), Ok("2.0"));
    }
}

#[test]
fn callback_struct_has_the_c_layout() {
    // five pointers of 8 bytes on linux64, in header order
    assert_eq!(
        std::mem::size_of::<fmi2CallbackFunctions>(),
        5 * std::mem::size_of::<usize>()
    );
    assert_eq!(
        std::mem::offset_of!(fmi2CallbackFunctions, componentEnvironment),
        4 * 8
    );
}

/// The whole sequence with the impactor, as FMPy's `simulateCS` runs it; the master
/// accumulates `t += h`, so its communication points drift by ulps from the FMU's `k h`.
#[test]
fn full_sequence_matches_the_core_bit_for_bit() {
    let fmu = Fmu::new(6);
    assert_eq!(fmu.set_bool("impactor", true), fmi2OK);
    fmu.init(0.0, Some(0.4));
    // the same beam without FMI
    let mut core = Instance::new(6).unwrap();
    core.set_by_name("impactor", 1.0).unwrap();
    core.initialize().unwrap();

    let h = 1e-3;
    let mut t = 0.0;
    let mut max_fd: f64 = 0.0;
    for _ in 0..400 {
        assert_eq!(fmu.step(t, h), fmi2OK, "{:?}", fmu.log().last());
        core.advance(t, t + h).unwrap();
        t += h;
        for name in ["y_tip", "v_tip", "F_d", "alpha[1]", "theta[6]", "E_balance"] {
            let (a, b) = (fmu.real(name), core.get_by_name(name).unwrap());
            assert_eq!(a.to_bits(), b.to_bits(), "{name} at t = {t}: {a} vs {b}");
        }
        max_fd = max_fd.max(fmu.real("F_d"));
    }
    // the cable goes taut at 0.225 s (the default drop height): a real impact happened
    assert!(max_fd > 1.0, "max F_d = {max_fd} N");
    assert!(fmu.all_reals().iter().all(|x| x.is_finite()));
    assert!((fmu.real("time") - 0.4).abs() < 1e-12);
    unsafe { assert_eq!(fmi2Terminate(fmu.c), fmi2OK) };
    // values stay readable after termination
    assert!(fmu.real("y_tip").is_finite());
}

#[test]
fn communication_points_within_tolerance_are_accepted_and_re_anchored() {
    let fmu = Fmu::new(3);
    fmu.init(0.0, None);
    assert_eq!(fmu.step(0.0, 0.1), fmi2OK);
    // the classic drift: 0.1 + 2.8e-17
    assert_eq!(fmu.step(0.100_000_000_000_000_03, 0.1), fmi2OK);
    assert_eq!(fmu.real("time"), 0.100_000_000_000_000_03 + 0.1);
    // a real mismatch is refused, with the two times in the message
    assert_eq!(fmu.step(0.3, 0.1), fmi2Error);
    let e = fmu.last();
    assert_eq!(e.category, "logStatusError");
    assert!(
        e.message
            .starts_with("fmi2DoStep: currentCommunicationPoint = 0.3"),
        "{}",
        e.message
    );
}

#[test]
fn variable_step_sizes() {
    let fmu = Fmu::new(6);
    fmu.init(0.0, None);
    let mut core = Instance::new(6).unwrap();
    core.initialize().unwrap();
    fmu.set_real("T_r", 2.0);
    core.set_by_name("T_r", 2.0).unwrap();
    let mut t = 0.0;
    for h in [1e-3, 2.5e-4, 3.7e-3, 1e-5, 3e-6, 0.02] {
        assert_eq!(fmu.step(t, h), fmi2OK);
        core.advance(t, t + h).unwrap();
        t += h;
        assert_eq!(
            fmu.real("y_tip").to_bits(),
            core.get_by_name("y_tip").unwrap().to_bits()
        );
    }
    for bad in [0.0, -1e-3, f64::NAN, f64::INFINITY, 1e7, 1e300] {
        let fmu = Fmu::new(2);
        fmu.init(0.0, None);
        assert_eq!(fmu.step(0.0, bad), fmi2Error, "h = {bad}");
        assert!(fmu.last().message.contains("communicationStepSize"));
    }
    // 1e7 s at h_int = 1e-5 s would be 1e12 substeps, days of work: refused, not hung
    let fmu = Fmu::new(2);
    fmu.init(0.0, None);
    assert_eq!(fmu.step(0.0, 1e7), fmi2Error);
    let m = fmu.last().message;
    assert!(m.contains("needs 1000000000000 RK4 substeps"), "{m}");
    // the bound is on work, substeps × (N + 1): at N = 50 a step just above the largest
    // allowed one is refused (the allowed one itself is not run here: a minute of work)
    let fmu = Fmu::new(50);
    fmu.init(0.0, None);
    let h_max = (MAX_STEP_WORK / 51) as f64 * 1e-5;
    assert_eq!(fmu.step(0.0, h_max * 1.001), fmi2Error);
    let m = fmu.last().message;
    assert!(m.contains("with N + 1 = 51 nodes"), "{m}");
    let fmu = Fmu::new(2);
    let st = unsafe { fmi2SetupExperiment(fmu.c, fmi2True, f64::NAN, 0.0, fmi2False, 0.0) };
    assert_eq!(st, fmi2Error);
    assert!(fmu.last().message.contains("tolerance = NaN is not finite"));
}

#[test]
fn stop_time_is_honoured_with_tolerance() {
    let fmu = Fmu::new(2);
    fmu.init(0.0, Some(0.01));
    let mut t = 0.0;
    for _ in 0..10 {
        // 10 × 0.001 accumulates to 0.010000000000000002 > 0.01: accepted
        assert_eq!(fmu.step(t, 0.001), fmi2OK, "{:?}", fmu.log().last());
        t += 0.001;
    }
    assert!(t > 0.01);
    assert_eq!(fmu.step(t, 0.001), fmi2Error);
    assert!(
        fmu.last().message.contains("after the stop time 0.01"),
        "{}",
        fmu.last().message
    );
}

#[test]
fn first_step_starts_at_the_start_time() {
    let fmu = Fmu::new(2);
    fmu.init(0.5, None);
    assert_eq!(fmu.real("time"), 0.5);
    assert_eq!(fmu.step(0.0, 0.01), fmi2Error);
    let fmu = Fmu::new(2);
    fmu.init(0.5, None);
    assert_eq!(fmu.step(0.5, 0.01), fmi2OK);
}

fn run_default(fmu: &Fmu) -> Vec<u64> {
    fmu.init(0.0, None);
    let mut out = Vec::new();
    let mut t = 0.0;
    for k in 0..50 {
        fmu.set_real("T_r", 0.5 * (k as f64 * 0.1).sin());
        assert_eq!(fmu.step(t, 2e-3), fmi2OK);
        t += 2e-3;
        out.extend(bits(&fmu.all_reals()));
    }
    out
}

#[test]
fn reset_is_a_fresh_instance() {
    let a = Fmu::new(6);
    // disturb everything: parameters, inputs, experiment, time, state machine, even an error
    assert_eq!(a.set_real("m", 0.2), fmi2OK);
    assert_eq!(a.set_bool("impactor", true), fmi2OK);
    a.init(0.3, Some(1.0));
    a.set_real("T_r", 5.0);
    assert_eq!(a.step(0.3, 0.05), fmi2OK);
    assert_eq!(a.set_real("l", 1.0), fmi2Error); // a parameter after initialisation
    unsafe { assert_eq!(fmi2Reset(a.c), fmi2OK) };
    let fresh = Fmu::new(6);
    assert_eq!(run_default(&a), run_default(&fresh));
}

#[test]
fn two_instances_with_different_parameters_do_not_interfere() {
    let a = Fmu::new(6);
    let b = Fmu::new(6);
    assert_eq!(a.set_real("m", 0.2), fmi2OK);
    assert_eq!(b.set_real("c0", 0.05), fmi2OK);
    a.init(0.0, None);
    b.init(0.0, None);
    // interleaved
    let (mut ya, mut yb) = (Vec::new(), Vec::new());
    let mut t = 0.0;
    for _ in 0..40 {
        a.set_real("T_r", 1.0);
        b.set_real("T_r", -1.0);
        assert_eq!(a.step(t, 1e-3), fmi2OK);
        assert_eq!(b.step(t, 1e-3), fmi2OK);
        t += 1e-3;
        ya.push(a.real("y_tip").to_bits());
        yb.push(b.real("y_tip").to_bits());
    }
    // each alone
    let solo = |param: &str, v: f64, load: f64| {
        let f = Fmu::new(6);
        assert_eq!(f.set_real(param, v), fmi2OK);
        f.init(0.0, None);
        let mut y = Vec::new();
        let mut t = 0.0;
        for _ in 0..40 {
            f.set_real("T_r", load);
            assert_eq!(f.step(t, 1e-3), fmi2OK);
            t += 1e-3;
            y.push(f.real("y_tip").to_bits());
        }
        y
    };
    assert_eq!(ya, solo("m", 0.2, 1.0));
    assert_eq!(yb, solo("c0", 0.05, -1.0));
    assert_ne!(ya, yb);
}

#[test]
fn call_logging_follows_logging_on_and_categories() {
    let quiet = Fmu::with_logging(2, false);
    quiet.init(0.0, None);
    assert_eq!(quiet.step(0.0, 1e-3), fmi2OK);
    assert!(quiet.log().is_empty(), "{:?}", quiet.log());

    let loud = Fmu::with_logging(2, true);
    // the callbacks struct given to fmi2Instantiate was a temporary, freed right after the
    // call: every message here went through the FMU's own copy
    let first = &loud.log()[0];
    assert!(
        first
            .message
            .starts_with("fmi2Instantiate(instanceName = \"beam\", fmuType = 1"),
        "{}",
        first.message
    );
    loud.init(0.0, None);
    assert_eq!(loud.step(0.0, 1e-3), fmi2OK);
    let e = loud.last();
    assert_eq!(
        (e.category.as_str(), e.status, e.name.as_str()),
        ("logCalls", fmi2OK, "beam")
    );
    assert!(
        e.message
            .starts_with("fmi2DoStep(currentCommunicationPoint = 0, communicationStepSize = 0.001"),
        "{}",
        e.message
    );
    assert_eq!(fmi_support::wrong_env_calls(), 0);
    // with call logging, every value read or written is logged by name
    loud.imp.book.clear();
    assert_eq!(loud.set_real("T_r", 0.5), fmi2OK);
    let y = loud.real("y_tip");
    let lines: Vec<String> = loud.log().into_iter().map(|e| e.message).collect();
    let vr = loud.vr("T_r");
    assert_eq!(lines[0], "fmi2SetReal(nvr = 1)");
    assert_eq!(lines[1], format!("  T_r := 0.5 (vr {vr})"));
    assert_eq!(lines[3], format!("  y_tip = {y} (vr {})", loud.vr("y_tip")));

    // only errors: calls are no longer logged, errors still are
    let cats = [c"logStatusError".as_ptr()];
    unsafe {
        assert_eq!(
            fmi2SetDebugLogging(loud.c, fmi2True, 1, cats.as_ptr()),
            fmi2OK
        )
    };
    loud.imp.book.clear();
    assert_eq!(loud.step(0.001, 1e-3), fmi2OK);
    assert!(loud.log().is_empty());
    // an unknown category is a warning; its name, with a `%`, reaches the log verbatim
    let cats = [c"100%s%n".as_ptr()];
    unsafe {
        assert_eq!(
            fmi2SetDebugLogging(loud.c, fmi2True, 1, cats.as_ptr()),
            fmi2Warning
        )
    };
    let e = loud.last();
    assert_eq!(e.category, "logStatusWarning");
    assert!(
        e.message
            .contains("unknown log categories ignored: 100%s%n"),
        "{}",
        e.message
    );
}
