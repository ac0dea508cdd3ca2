//! What goes wrong, through the exported functions: illegal call order (sticky Error), NaN and
//! diverging inputs (Discard), invalid parameters, bad instantiation arguments, NULL pointers,
//! unsupported functions. Every failure returns the documented status with a logged reason.

mod fmi_support;

use fmi_support::{bits, Fmu, Importer, Resources};
use sstruct::description;
use sstruct::fmi2::functions::*;
use sstruct::fmi2::types::*;
use std::os::raw::c_int;
use std::ptr;

#[test]
fn illegal_call_order_is_an_error_and_sticky() {
    let fmu = Fmu::new(6);
    assert_eq!(fmu.step(0.0, 1e-3), fmi2Error);
    let e = fmu.last();
    assert_eq!(e.message, "fmi2DoStep: illegal call in state Instantiated");
    assert_eq!(
        (e.status, e.category.as_str(), e.name.as_str()),
        (fmi2Error, "logStatusError", "beam")
    );
    // sticky: what was legal before is now refused
    unsafe { assert_eq!(fmi2EnterInitializationMode(fmu.c), fmi2Error) };
    assert_eq!(
        fmu.last().message,
        "fmi2EnterInitializationMode: illegal call in state Error"
    );
    assert_eq!(fmu.set_real("T_r", 1.0), fmi2Error);
    // still allowed: get, status, reset
    assert_eq!(fmu.get_real("y_tip").0, fmi2OK);
    let mut t = f64::NAN;
    unsafe {
        assert_eq!(
            fmi2GetRealStatus(fmu.c, fmi2LastSuccessfulTime, &mut t),
            fmi2OK
        )
    };
    unsafe { assert_eq!(fmi2Reset(fmu.c), fmi2OK) };
    fmu.init(0.0, None);
    assert_eq!(fmu.step(0.0, 1e-3), fmi2OK);
}

#[test]
fn every_state_refuses_what_the_standard_forbids() {
    let fmu = Fmu::new(2);
    // Instantiated: no get, no exit, no terminate
    assert_eq!(fmu.get_real("y_tip").0, fmi2Error);
    assert_eq!(
        fmu.last().message,
        "fmi2GetReal: illegal call in state Instantiated"
    );
    let fmu = Fmu::new(2);
    unsafe { assert_eq!(fmi2Terminate(fmu.c), fmi2Error) };
    // InitializationMode: no second setup, no step
    let fmu = Fmu::new(2);
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(fmu.c), fmi2OK);
        assert_eq!(fmi2SetupExperiment(fmu.c, 0, 0.0, 0.0, 0, 0.0), fmi2Error);
    }
    assert_eq!(
        fmu.last().message,
        "fmi2SetupExperiment: illegal call in state InitializationMode"
    );
    // Terminated: no step
    let fmu = Fmu::new(2);
    fmu.init(0.0, None);
    unsafe { assert_eq!(fmi2Terminate(fmu.c), fmi2OK) };
    assert_eq!(fmu.step(0.0, 1e-3), fmi2Error);
    assert_eq!(
        fmu.last().message,
        "fmi2DoStep: illegal call in state Terminated"
    );
}

#[test]
fn nan_input_is_discarded_with_the_last_successful_time() {
    let fmu = Fmu::new(6);
    fmu.init(0.0, None);
    assert_eq!(fmu.step(0.0, 0.01), fmi2OK);
    let before = fmu.all_reals();
    assert_eq!(fmu.set_real("T_r", f64::NAN), fmi2OK); // inputs are accepted, checked by the step
    assert_eq!(fmu.step(0.01, 0.01), fmi2Discard);
    let e = fmu.last();
    assert_eq!(
        (e.status, e.category.as_str()),
        (fmi2Discard, "logStatusWarning")
    );
    assert!(
        e.message.contains("input T_r = NaN is not finite"),
        "{}",
        e.message
    );
    let (mut t, mut term) = (f64::NAN, fmi2True);
    unsafe {
        assert_eq!(
            fmi2GetRealStatus(fmu.c, fmi2LastSuccessfulTime, &mut t),
            fmi2OK
        );
        assert_eq!(
            fmi2GetBooleanStatus(fmu.c, fmi2Terminated, &mut term),
            fmi2OK
        );
    }
    assert_eq!((t, term), (0.01, fmi2False));
    // outputs are those of the last good time; T_r reads back as set; what T_r feeds through
    // to (a_tip, and now the state derivatives der(v[k]), der(W_ext)) is left out here: it is
    // not a plain read of the last good state (a_tip is checked below)
    let t_r = fmu.vr("T_r");
    let fed = |v: &sstruct::variables::Variable| {
        v.family.feedthrough.contains(&sstruct::variables::Var::TR)
    };
    assert!(fmu.get_real("T_r").1.is_nan());
    let reals = fmu
        .table
        .iter()
        .filter(|v| v.family.ty == sstruct::variables::VarType::Real);
    for (v, b) in reals.zip(&before) {
        if v.vr != t_r && !fed(&v) {
            let (st, a) = fmu.get_real(&v.name());
            assert_eq!((st, a.to_bits()), (fmi2OK, b.to_bits()), "{}", v.name());
        }
    }
    // StepFailed: no further step
    assert_eq!(fmu.step(0.01, 0.01), fmi2Error);
    assert_eq!(
        fmu.last().message,
        "fmi2DoStep: illegal call in state StepFailed"
    );
    // the tip acceleration, a direct feedthrough of T_r, would be NaN: refused, not published
    unsafe { fmi2Reset(fmu.c) };
    fmu.init(0.0, None);
    assert_eq!(fmu.set_real("T_r", f64::NAN), fmi2OK);
    assert_eq!(fmu.get_real("a_tip").0, fmi2Error);
    assert!(
        fmu.last().message.contains("a_tip = NaN is not finite"),
        "{}",
        fmu.last().message
    );
}

#[test]
fn diverging_state_is_discarded_and_rolled_back() {
    let fmu = Fmu::new(6);
    fmu.init(0.0, None);
    assert_eq!(fmu.step(0.0, 0.01), fmi2OK);
    let y = fmu.real("y_tip");
    // 1 MN at the tip of a 0.6 m beam of 0.6 kg: the links swing past pi/2 within the step
    assert_eq!(fmu.set_real("T_r", 1e6), fmi2OK);
    assert_eq!(fmu.step(0.01, 0.05), fmi2Discard);
    assert!(
        fmu.last().message.contains("diverged") || fmu.last().message.contains("non-finite"),
        "{}",
        fmu.last().message
    );
    let mut t = f64::NAN;
    unsafe {
        assert_eq!(
            fmi2GetRealStatus(fmu.c, fmi2LastSuccessfulTime, &mut t),
            fmi2OK
        )
    };
    assert_eq!(t, 0.01);
    assert_eq!(fmu.real("y_tip"), y);
    unsafe { assert_eq!(fmi2Terminate(fmu.c), fmi2OK) };
}

#[test]
fn invalid_parameter_is_an_error_naming_it() {
    let fmu = Fmu::new(6);
    assert_eq!(fmu.set_real("m", -1.0), fmi2Error);
    let e = fmu.last();
    assert!(
        e.message.starts_with("fmi2SetReal: m = -1"),
        "{}",
        e.message
    );
    assert_eq!(e.category, "logStatusError");
    // Error is sticky
    assert_eq!(fmu.set_real("m", 1.0), fmi2Error);
    for (name, v) in [("M0[2]", f64::NAN), ("h_int", 0.0), ("c0", -0.1)] {
        let fmu = Fmu::new(6);
        assert_eq!(fmu.set_real(name, v), fmi2Error);
        assert!(fmu.last().message.contains(name), "{}", fmu.last().message);
    }
    // h_int above the stability limit is found at initialisation
    let fmu = Fmu::new(6);
    assert_eq!(fmu.set_real("h_int", 1.0), fmi2OK);
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(fmu.c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(fmu.c), fmi2Error);
    }
    assert!(
        fmu.last().message.contains("h_int"),
        "{}",
        fmu.last().message
    );
}

#[test]
fn setting_rules_per_state_and_type() {
    let fmu = Fmu::new(6);
    assert_eq!(fmu.set_real("y_tip", 1.0), fmi2Error);
    assert!(
        fmu.last()
            .message
            .contains("y_tip is an output and cannot be set in state Instantiated"),
        "{}",
        fmu.last().message
    );
    let fmu = Fmu::new(6);
    assert_eq!(fmu.set_real("impactor", 1.0), fmi2Error); // a Boolean through SetReal
    assert!(
        fmu.last().message.contains("is Boolean, not Real"),
        "{}",
        fmu.last().message
    );
    let fmu = Fmu::new(6);
    let vr = [fmu.vr("N")];
    unsafe {
        assert_eq!(
            fmi2SetInteger(fmu.c, vr.as_ptr(), 1, [7].as_ptr()),
            fmi2Error
        )
    };
    assert!(
        fmu.last().message.contains("N is a constant"),
        "{}",
        fmu.last().message
    );
    let fmu = Fmu::new(6);
    fmu.init(0.0, None);
    assert_eq!(fmu.set_real("T_r", 1.0), fmi2OK);
    assert_eq!(fmu.set_real("l", 0.2), fmi2Error);
    assert!(
        fmu.last().message.contains(
            "l is a fixed parameter and cannot be set in state StepComplete (only inputs can)"
        ),
        "{}",
        fmu.last().message
    );
    // Integer N and String access
    let fmu = Fmu::new(6);
    fmu.init(0.0, None);
    let (vr, mut n) = ([fmu.vr("N")], [0]);
    unsafe {
        assert_eq!(
            fmi2GetInteger(fmu.c, vr.as_ptr(), 1, n.as_mut_ptr()),
            fmi2OK
        )
    };
    assert_eq!(n[0], 6);
    let mut s = [ptr::null::<fmi2Char>()];
    unsafe {
        assert_eq!(
            fmi2GetString(fmu.c, ptr::null(), 0, ptr::null_mut()),
            fmi2OK
        );
        assert_eq!(
            fmi2GetString(fmu.c, vr.as_ptr(), 1, s.as_mut_ptr()),
            fmi2Error
        );
    }
    assert!(fmu.last().message.contains("no String variables"));
}

#[test]
fn null_pointers_are_refused_not_dereferenced() {
    unsafe {
        assert_eq!(fmi2DoStep(ptr::null_mut(), 0.0, 1e-3, 0), fmi2Error);
        assert_eq!(fmi2Reset(ptr::null_mut()), fmi2Error);
        fmi2FreeInstance(ptr::null_mut());
    }
    let fmu = Fmu::new(2);
    fmu.init(0.0, None);
    let vr = [fmu.vr("y_tip")];
    unsafe {
        assert_eq!(
            fmi2GetReal(fmu.c, vr.as_ptr(), 1, ptr::null_mut()),
            fmi2Error
        );
        assert!(fmu.last().message.contains("value is NULL"));
        fmi2Reset(fmu.c);
        assert_eq!(fmi2GetFMUstate(fmu.c, ptr::null_mut()), fmi2Error);
        fmi2Reset(fmu.c);
        assert_eq!(fmi2SetFMUstate(fmu.c, ptr::null_mut()), fmi2Error);
        fmi2Reset(fmu.c);
        assert_eq!(
            fmi2GetRealStatus(fmu.c, fmi2LastSuccessfulTime, ptr::null_mut()),
            fmi2Error
        );
        // an FMU state passed as the instance is recognised as foreign
        fmi2Reset(fmu.c);
        let mut s: fmi2FMUstate = ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(fmu.c, &mut s), fmi2OK);
        assert_eq!(fmi2Terminate(s), fmi2Error);
        assert_eq!(fmi2FreeFMUstate(fmu.c, &mut s), fmi2OK);
        assert!(s.is_null());
    }
}

#[test]
fn unsupported_functions_log_why_and_return_error() {
    let fmu = Fmu::new(2);
    fmu.init(0.0, None);
    type Call = Box<dyn Fn(fmi2Component) -> fmi2Status>;
    let calls: Vec<(&str, Call)> = vec![
        (
            "canInterpolateInputs",
            Box::new(|c| unsafe {
                fmi2SetRealInputDerivatives(c, ptr::null(), 0, ptr::null(), ptr::null())
            }),
        ),
        (
            "maxOutputDerivativeOrder",
            Box::new(|c| unsafe {
                fmi2GetRealOutputDerivatives(c, ptr::null(), 0, ptr::null(), ptr::null_mut())
            }),
        ),
        (
            "no step can be cancelled",
            Box::new(|c| unsafe { fmi2CancelStep(c) }),
        ),
        (
            "fmi2DoStepStatus",
            Box::new(|c| unsafe {
                let mut s = 0;
                fmi2GetStatus(c, fmi2DoStepStatus, &mut s)
            }),
        ),
        (
            "no Integer status",
            Box::new(|c| unsafe {
                let mut s = 0;
                fmi2GetIntegerStatus(c, fmi2LastSuccessfulTime, &mut s)
            }),
        ),
        (
            "fmi2PendingStatus",
            Box::new(|c| unsafe {
                let mut s = ptr::null();
                fmi2GetStringStatus(c, fmi2PendingStatus, &mut s)
            }),
        ),
    ];
    for (why, call) in calls {
        unsafe { fmi2Reset(fmu.c) };
        fmu.init(0.0, None);
        assert_eq!(call(fmu.c), fmi2Error, "{why}");
        let e = fmu.last();
        assert!(
            e.message.contains("not supported") && e.message.contains(why),
            "{}",
            e.message
        );
    }
}

fn instantiate_fails(imp: &Importer, name: &str, guid: &str, uri: Option<&str>) -> String {
    imp.book.clear();
    let c = imp.instantiate(name, guid, uri, false);
    assert!(c.is_null());
    let e = imp.book.last();
    assert_eq!(
        (e.status, e.category.as_str()),
        (fmi2Error, "logStatusError")
    );
    e.message
}

#[test]
fn the_packaged_stamp_is_trusted_only_from_this_build_and_only_for_its_guid() {
    let imp = Importer::new(true);
    let stamp = description::Stamp::compute(6);
    let good = sstruct::package::resource_cfg(&stamp);
    let r = Resources::with_config(&good);
    let c = imp.instantiate("beam", &stamp.guid, Some(&r.uri()), false);
    assert!(!c.is_null(), "{:?}", imp.book.entries());
    unsafe { fmi2FreeInstance(c) };
    // the importer's GUID must be the stamp's: another N's, or a tampered one, is refused
    let m = instantiate_fails(&imp, "beam", &description::guid(7), Some(&r.uri()));
    assert!(
        m.contains("fmuGUID") && m.contains("does not match") && m.contains("for N = 6 links"),
        "{m}"
    );
    let tampered = Resources::with_config(&good.replace(&stamp.guid, &description::guid(7)));
    let m = instantiate_fails(&imp, "beam", &stamp.guid, Some(&tampered.uri()));
    assert!(m.contains("does not match"), "{m}");
    // another build's stamp is refused even when its GUID is the importer's
    let zero = "{00000000-0000-0000-0000-000000000000}";
    let other = Resources::with_config(&good.replace(&stamp.build, zero));
    let m = instantiate_fails(&imp, "beam", &stamp.guid, Some(&other.uri()));
    assert!(m.contains("another build") && m.contains(zero), "{m}");
    // an incomplete or malformed stamp is refused, naming the file
    let h_line = format!("h_int = {:?}\n", stamp.h_int);
    for (cfg, why) in [
        (good.replace(&h_line, ""), "come together"),
        (
            good.replace(&h_line, "h_int = -1e-5\n"),
            "not a positive finite",
        ),
        (
            good.replace(&h_line, "h_int = NaN\n"),
            "not a positive finite",
        ),
        (good.replace(&stamp.guid, "{xyz}"), "is not a GUID"),
        (format!("{good}guid = {zero}\n"), "given twice"),
        (format!("{good}colour = red\n"), "unknown key 'colour'"),
    ] {
        let r = Resources::with_config(&cfg);
        let m = instantiate_fails(&imp, "beam", &stamp.guid, Some(&r.uri()));
        assert!(
            m.contains(why) && m.contains(description::RESOURCE_FILE),
            "{cfg}: {m}"
        );
    }
}

#[test]
fn a_stamped_fmu_behaves_bit_for_bit_like_one_that_computes_its_defaults() {
    // N = 100: the defaults' substep comes from the stability analysis (N > 64), which the
    // stamped FMU does not run; outputs, parameters and a step must agree bit for bit, and so
    // after fmi2Reset
    let n = 100;
    let stamp = description::Stamp::compute(n);
    let stamped = Fmu::with_resources(n, Resources::stamped(&stamp), &stamp.guid, false);
    let plain = Fmu::new(n);
    let same = || {
        assert_eq!(
            stamped.real("h_int").to_bits(),
            plain.real("h_int").to_bits()
        );
        assert_eq!(
            fmi_support::bits(&stamped.all_reals()),
            fmi_support::bits(&plain.all_reals())
        );
    };
    for round in 0..2 {
        for fmu in [&stamped, &plain] {
            if round == 1 {
                assert_eq!(unsafe { fmi2Reset(fmu.c) }, fmi2OK);
            }
            fmu.init(0.0, None);
        }
        same();
        for fmu in [&stamped, &plain] {
            assert_eq!(fmu.step(0.0, 1e-3), fmi2OK);
        }
        same();
    }
}

#[test]
fn bad_instantiation_returns_null_with_a_logged_reason() {
    let imp = Importer::new(true);
    let res = Resources::links(6);
    let uri = res.uri();
    let m = instantiate_fails(&imp, "beam", "{not-the-guid}", Some(&uri));
    assert!(
        m.starts_with("fmi2Instantiate: fmuGUID '{not-the-guid}' does not match"),
        "{m}"
    );
    assert_eq!(imp.book.last().name, "beam");
    // the GUID of another N
    let m = instantiate_fails(&imp, "beam", &description::guid(7), Some(&uri));
    assert!(m.contains("for N = 6 links"), "{m}");
    let m = instantiate_fails(&imp, "", &description::guid(6), Some(&uri));
    assert!(m.contains("instanceName is NULL or empty"), "{m}");
    for (cfg, why) in [
        ("links = 1", "outside 2..=10000"),
        ("links = 20000", "outside 2..=10000"),
        ("links = six", "not a whole number"),
        ("\u{1}\u{2}garbage", "expected 'links = N'"),
    ] {
        let r = Resources::with_config(cfg);
        let m = instantiate_fails(&imp, "beam", &description::guid(6), Some(&r.uri()));
        assert!(m.contains(why), "{cfg}: {m}");
    }
    let m = instantiate_fails(
        &imp,
        "beam",
        &description::guid(6),
        Some("file:///no/such/dir"),
    );
    assert!(
        m.contains("cannot open resource file /no/such/dir/sstruct.cfg"),
        "{m}"
    );
    let m = instantiate_fails(
        &imp,
        "beam",
        &description::guid(6),
        Some("http://example.com/r"),
    );
    assert!(m.contains("only file: URIs"), "{m}");
    // an interface type that is neither Model Exchange nor Co-Simulation is refused, by value
    unsafe {
        let c = fmi2Instantiate(
            c"beam".as_ptr(),
            7,
            c"g".as_ptr(),
            ptr::null(),
            &imp.callbacks,
            0,
            0,
        );
        assert!(c.is_null());
        let m = imp.book.last().message;
        assert!(
            m.contains("fmuType = 7 is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"),
            "{m}"
        );
        // NULL callbacks: nothing to log through, but no crash
        let g = std::ffi::CString::new(description::guid(6)).unwrap();
        let c = fmi2Instantiate(
            c"beam".as_ptr(),
            fmi2CoSimulation,
            g.as_ptr(),
            ptr::null(),
            ptr::null(),
            0,
            0,
        );
        assert!(c.is_null());
    }
}

#[test]
fn resource_spellings_and_no_resources() {
    let imp = Importer::new(true);
    let res = Resources::links(9);
    let path = res.root.join("resources");
    let p = path.to_str().unwrap().replace(' ', "%20");
    for uri in [
        res.uri(),
        format!("file:{p}"),
        format!("file://{p}"),
        format!("file://localhost{p}"),
    ] {
        let c = imp.instantiate("beam", &description::guid(9), Some(&uri), false);
        assert!(!c.is_null(), "{uri}: {:?}", imp.book.entries());
        unsafe { fmi2FreeInstance(c) };
    }
    // no resource location: N = 6, decided by the GUID
    for uri in [None, Some("")] {
        let c = imp.instantiate("beam", &description::guid(6), uri, false);
        assert!(!c.is_null());
        unsafe { fmi2FreeInstance(c) };
    }
}

#[test]
fn a_null_logger_still_works() {
    let imp = Importer::new(false);
    let res = Resources::links(3);
    assert!(imp
        .instantiate("beam", "{bad}", Some(&res.uri()), true)
        .is_null());
    let c = imp.instantiate("beam", &description::guid(3), Some(&res.uri()), true);
    assert!(!c.is_null());
    unsafe {
        assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 0), fmi2Error); // logged nowhere
        assert_eq!(fmi2Reset(c), fmi2OK);
        fmi2FreeInstance(c);
    }
}

/// Every Integer and Boolean variable of `fmu`, read in one call each (which must be `fmi2OK`).
fn all_discrete(fmu: &Fmu) -> (Vec<c_int>, Vec<c_int>) {
    use sstruct::variables::VarType;
    let read = |ty: VarType| {
        let vrs: Vec<u32> = fmu
            .table
            .iter()
            .filter(|v| v.family.ty == ty)
            .map(|v| v.vr)
            .collect();
        let mut out: Vec<c_int> = vec![-7; vrs.len()];
        let st = unsafe {
            match ty {
                VarType::Integer => {
                    fmi2GetInteger(fmu.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
                }
                _ => fmi2GetBoolean(fmu.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()),
            }
        };
        assert_eq!(st, fmi2OK, "{:?}", fmu.log().last());
        out
    };
    (read(VarType::Integer), read(VarType::Boolean))
}

/// FMI 2.0 allows the getters in the Error state so that a host can log the values: they return
/// `fmi2OK` and the values of the last good state, bit for bit those read before the failure.
/// A failed advance rolls the beam back to the start of its interval; an input set to NaN reads
/// as its last finite value, and the outputs that feed through it (a_tip) as before; every other
/// function keeps refusing.
#[test]
fn getters_in_the_error_state_read_the_last_good_state() {
    // (1) a NaN input: the step is discarded, a second step is illegal in StepFailed → Error
    let fmu = Fmu::new(6);
    assert_eq!(fmu.set_bool("impactor", true), fmi2OK);
    fmu.init(0.0, None);
    assert_eq!(fmu.set_real("T_r", 0.5), fmi2OK);
    assert_eq!(fmu.step(0.0, 0.25), fmi2OK);
    let before = fmu.all_reals();
    let discrete = all_discrete(&fmu);
    assert_eq!(fmu.set_real("T_r", f64::NAN), fmi2OK);
    assert_eq!(fmu.step(0.25, 0.01), fmi2Discard);
    assert_eq!(fmu.step(0.25, 0.01), fmi2Error);
    assert_eq!(bits(&fmu.all_reals()), bits(&before));
    assert_eq!(all_discrete(&fmu), discrete);
    assert_eq!(fmu.real("T_r"), 0.5); // the last finite value, not NaN
    let (vr, mut text) = ([fmu.vr("N")], [ptr::null::<std::os::raw::c_char>()]);
    // no String variables: an empty read succeeds, a Real's vr through GetString is refused
    unsafe {
        assert_eq!(
            fmi2GetString(fmu.c, vr.as_ptr(), 0, text.as_mut_ptr()),
            fmi2OK
        );
    }
    // everything else still refused
    assert_eq!(fmu.step(0.25, 0.01), fmi2Error);
    assert_eq!(fmu.set_real("T_r", 0.0), fmi2Error);
    unsafe { assert_eq!(fmi2Terminate(fmu.c), fmi2Error) };
    assert_eq!(
        fmu.last().message,
        "fmi2Terminate: illegal call in state Error"
    );

    // (2) a diverging step (Discard, rolled back) then an error-causing call
    let fmu = Fmu::new(6);
    fmu.init(0.0, None);
    assert_eq!(fmu.step(0.0, 0.01), fmi2OK);
    assert_eq!(fmu.set_real("T_r", 1e6), fmi2OK);
    let before = fmu.all_reals();
    assert_eq!(fmu.step(0.01, 0.05), fmi2Discard);
    assert_eq!(fmu.set_real("T_r", 0.0), fmi2Error); // no set in StepFailed
    assert_eq!(bits(&fmu.all_reals()), bits(&before));

    // (3) a bad call in StepComplete: the state is untouched
    let fmu = Fmu::new(6);
    fmu.init(0.0, None);
    assert_eq!(fmu.step(0.0, 0.01), fmi2OK);
    let before = fmu.all_reals();
    assert_eq!(fmu.step(0.5, 0.01), fmi2Error); // not the FMU's time
    assert_eq!(bits(&fmu.all_reals()), bits(&before));

    // (4) a feedthrough output refused with a NaN input (→ Error) reads as before the NaN
    let fmu = Fmu::new(6);
    fmu.init(0.0, None);
    let a_tip = fmu.real("a_tip");
    assert_eq!(fmu.set_real("M_r", f64::NAN), fmi2OK);
    assert_eq!(fmu.get_real("a_tip").0, fmi2Error);
    assert_eq!(fmu.get_real("a_tip"), (fmi2OK, a_tip));
    assert_eq!(fmu.real("M_r"), 0.0);

    // (5) no good state at all: an initialisation that fails leaves nothing to compute outputs
    // from; parameters still read, outputs are refused with the reason
    let fmu = Fmu::new(6);
    assert_eq!(fmu.set_real("h_int", 1.0), fmi2OK);
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(fmu.c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(fmu.c), fmi2Error);
    }
    assert_eq!(fmu.get_real("h_int"), (fmi2OK, 1.0));
    assert_eq!(fmu.get_real("y_tip").0, fmi2Error);
    assert!(
        fmu.last().message.contains("h_int"),
        "{}",
        fmu.last().message
    );
}

/// Issue 16 item 5: after a refused input (T_r = NaN, the step discarded) every output stays
/// readable in one call, as a master like FMPy reads them: the feedthrough ones (a_tip) as the
/// last finite inputs give them, with one warning; inputs read back as set.
#[test]
fn outputs_read_in_one_call_after_a_discard_use_the_last_finite_inputs() {
    let fmu = Fmu::new(6);
    fmu.init(0.0, None);
    assert_eq!(fmu.set_real("T_r", 0.5), fmi2OK);
    assert_eq!(fmu.step(0.0, 0.01), fmi2OK);
    let outputs: Vec<u32> = fmu
        .table
        .iter()
        .filter(|v| {
            v.family.ty == sstruct::variables::VarType::Real
                && v.family.causality == sstruct::variables::Causality::Output
        })
        .map(|v| v.vr)
        .collect();
    let read = |expect: fmi2Status| {
        let mut out = vec![f64::NAN; outputs.len()];
        let st = unsafe { fmi2GetReal(fmu.c, outputs.as_ptr(), outputs.len(), out.as_mut_ptr()) };
        assert_eq!(st, expect, "{:?}", fmu.last());
        out
    };
    let before = read(fmi2OK);
    assert_eq!(fmu.set_real("T_r", f64::NAN), fmi2OK);
    assert_eq!(fmu.step(0.01, 0.01), fmi2Discard);
    // the first read explains itself once, naming the output and the refused input
    let after = read(fmi2Warning);
    let e = fmu.last();
    assert_eq!(
        (e.status, e.category.as_str()),
        (fmi2Warning, "logStatusWarning")
    );
    assert!(
        e.message.starts_with("fmi2GetReal: ")
            && e.message.contains("after the discarded step")
            && e.message.contains("T_r = NaN read as 0.5"),
        "{}",
        e.message
    );
    assert!(after.iter().all(|x| x.is_finite()), "{after:?}");
    assert_eq!(bits(&after), bits(&before));
    // later reads: the same values, no new warning
    let entries = fmu.log().len();
    assert_eq!(bits(&read(fmi2OK)), bits(&before));
    assert_eq!(
        fmu.get_real("a_tip"),
        (fmi2OK, before[position(&fmu, &outputs, "a_tip")])
    );
    assert_eq!(fmu.log().len(), entries);
    assert!(fmu.get_real("T_r").1.is_nan()); // an input reads back as set
                                             // and after terminating too
    unsafe { assert_eq!(fmi2Terminate(fmu.c), fmi2OK) };
    assert_eq!(bits(&read(fmi2OK)), bits(&before));
}

fn position(fmu: &Fmu, vrs: &[u32], name: &str) -> usize {
    vrs.iter().position(|&vr| vr == fmu.vr(name)).unwrap()
}

/// The same in FMI 3.0: a Discard leaves the instance in Step Mode, and one `fmi3GetFloat64`
/// of every Float64 output then succeeds with the values of the last finite inputs.
#[test]
fn fmi3_outputs_read_in_one_call_after_a_discard_use_the_last_finite_inputs() {
    use sstruct::fmi3::functions as f3;
    use sstruct::fmi3::types::*;
    use sstruct::variables3::{self as v3, Type3};
    unsafe extern "C" fn logger(
        _: *mut std::ffi::c_void,
        _: c_int,
        _: *const c_char,
        _: *const c_char,
    ) {
    }
    use std::os::raw::c_char;
    let token = std::ffi::CString::new(sstruct::description3::token()).unwrap();
    unsafe {
        let inst = f3::fmi3InstantiateCoSimulation(
            c"beam3".as_ptr(),
            token.as_ptr(),
            ptr::null(),
            false,
            false,
            false,
            false,
            ptr::null(),
            0,
            ptr::null_mut(),
            Some(logger),
            None,
        );
        assert!(!inst.is_null());
        let ok = |st: fmi3Status| assert_eq!(st, fmi3OK);
        ok(f3::fmi3EnterInitializationMode(
            inst, false, 0.0, 0.0, false, 0.0,
        ));
        ok(f3::fmi3ExitInitializationMode(inst));
        let outputs: Vec<_> = v3::all()
            .into_iter()
            .filter(|v| v.is_output() && v.ty() == Type3::Float64)
            .collect();
        let vrs: Vec<u32> = outputs.iter().map(|v| v.vr).collect();
        let n_values: usize = outputs.iter().map(|v| v.count(6)).sum();
        let read = |expect: fmi3Status| {
            let mut out = vec![f64::NAN; n_values];
            let st = f3::fmi3GetFloat64(inst, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), n_values);
            assert_eq!(st, expect);
            out
        };
        let t_r = [v3::vr_of(sstruct::variables::Var::TR)];
        let step = |t: f64| {
            let (mut ev, mut term, mut early, mut last) = (true, true, true, f64::NAN);
            let st = f3::fmi3DoStep(
                inst, t, 0.01, false, &mut ev, &mut term, &mut early, &mut last,
            );
            (st, last)
        };
        ok(f3::fmi3SetFloat64(inst, t_r.as_ptr(), 1, [0.5].as_ptr(), 1));
        assert_eq!(step(0.0), (fmi3OK, 0.01));
        let before = read(fmi3OK);
        ok(f3::fmi3SetFloat64(
            inst,
            t_r.as_ptr(),
            1,
            [f64::NAN].as_ptr(),
            1,
        ));
        assert_eq!(step(0.01), (fmi3Discard, 0.01));
        let after = read(fmi3Warning);
        assert!(after.iter().all(|x| x.is_finite()));
        assert_eq!(bits(&after), bits(&before));
        assert_eq!(bits(&read(fmi3OK)), bits(&before));
        // a finite input again: the next step goes on from the last good time
        ok(f3::fmi3SetFloat64(inst, t_r.as_ptr(), 1, [0.5].as_ptr(), 1));
        assert_eq!(step(0.01), (fmi3OK, 0.02));
        f3::fmi3FreeInstance(inst);
    }
}
