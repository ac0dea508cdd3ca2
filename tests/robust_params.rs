//! Bad parameters and sizes (issue 6, item 6).
//!
//! Every parameter of the variable table, set outside its valid range (`RULES`) in every state
//! where parameters are settable (Instantiated, Initialization Mode), gives `fmi2Error` and a
//! message naming it; in Step Complete, where no parameter is settable, any value gives
//! `fmi2Error` naming it. An absurd structure size — asked of the packager, or claimed by a
//! resources file — is refused with a clear message before anything is allocated.

#[path = "robust/fmi2.rs"]
mod fmi2;

use fmi2::*;
use sstruct::model::params::{rule_of, Rule};
use sstruct::variables::{Causality, Table, VarType, Variability};
use std::ffi::{c_int, CString};
use std::process::Command;

/// Values that break `rule`.
fn invalid_values(rule: Rule) -> &'static [f64] {
    match rule {
        Rule::Finite => &[f64::NAN, f64::INFINITY, f64::NEG_INFINITY],
        Rule::Positive => &[0.0, -0.0, -1.0, f64::NAN, f64::INFINITY, -1e300],
        Rule::NonNegative => &[-1e-12, -1.0, f64::NAN, f64::NEG_INFINITY],
    }
}

/// Brings `fmu` to `state` (0 Instantiated, 1 Initialization Mode, 2 Step Complete) from a reset.
fn goto(fmu: &mut Fmu, state: u8) {
    // SAFETY: live instance.
    unsafe {
        assert_eq!(fmi2Reset(fmu.c), OK);
        if state >= 1 {
            assert_eq!(fmi2SetupExperiment(fmu.c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(fmu.c), OK);
        }
        if state >= 2 {
            assert_eq!(fmi2ExitInitializationMode(fmu.c), OK, "{}", fmu.take_log());
        }
    }
    fmu.take_log();
}

#[test]
fn every_parameter_out_of_range_in_every_settable_state_is_refused_by_name() {
    for n in [6, 2] {
        let mut fmu = Fmu::new(&format!("params{n}"), n);
        let table = Table::new(n);
        let params: Vec<_> = table
            .iter()
            .filter(|v| {
                v.family.causality == Causality::Parameter
                    && v.family.variability != Variability::Constant
            })
            .collect();
        // N = 6: 9 scalars, 3 x 5 per-joint laws, 2 Booleans, 2 + 5 start coordinates, the
        // impactor's 5: many, each checked
        assert!(params.len() > 20, "{}", params.len());
        let mut checked = 0;
        for v in &params {
            let name = v.name();
            for state in 0..3u8 {
                let refusals: Vec<(f64, c_int)> = match v.family.ty {
                    // an fmi2Boolean has no out-of-range value: like C and the FMI headers this
                    // FMU reads any non-zero int as fmi2True, so a Boolean parameter is refused
                    // only where it is not settable (and through the wrong type, below)
                    VarType::Boolean if state == 2 => vec![(f64::NAN, 1), (f64::NAN, 0)],
                    VarType::Boolean => vec![],
                    _ if state == 2 => vec![(1.0, 0)], // even a valid value
                    _ => invalid_values(rule_of(v.family.name))
                        .iter()
                        .map(|&x| (x, 0))
                        .collect(),
                };
                for (x, b) in refusals {
                    goto(&mut fmu, state);
                    let vr = v.vr;
                    // SAFETY: one value reference, one value.
                    let s = unsafe {
                        match v.family.ty {
                            VarType::Boolean => fmi2SetBoolean(fmu.c, &vr, 1, &b),
                            _ => fmi2SetReal(fmu.c, &vr, 1, &x),
                        }
                    };
                    let log = fmu.take_log();
                    assert_eq!(
                        s, ERROR,
                        "{name} = {x}/{b} in state {state} accepted: {log}"
                    );
                    assert!(
                        log.contains(&name),
                        "the message for {name} = {x} in state {state} does not name it: {log}"
                    );
                    checked += 1;
                }
            }
            // through the wrong type it is refused by name too
            if v.family.ty == VarType::Boolean {
                goto(&mut fmu, 0);
                let log = {
                    assert_eq!(fmu.set_real(v.vr, 1.0), ERROR);
                    fmu.take_log()
                };
                assert!(log.contains(&name), "{log}");
                checked += 1;
            }
            // and a valid value is accepted where parameters are settable
            if v.family.ty == VarType::Real {
                goto(&mut fmu, 0);
                let (s, x) = {
                    // SAFETY: live instance; Initialization Mode to read the start value.
                    unsafe {
                        assert_eq!(fmi2SetupExperiment(fmu.c, 0, 0.0, 0.0, 0, 0.0), OK);
                        assert_eq!(fmi2EnterInitializationMode(fmu.c), OK);
                    }
                    fmu.get_real(v.vr)
                };
                assert_eq!(s, OK);
                assert_eq!(
                    fmu.set_real(v.vr, x),
                    OK,
                    "{name} = {x}: {}",
                    fmu.take_log()
                );
            }
        }
        eprintln!("N = {n}: {checked} refused parameter settings");
    }
}

#[test]
fn values_that_pass_each_rule_but_break_the_model_are_refused_at_initialisation() {
    // h_int valid as a number but beyond stability: caught at Exit, named (see
    // robust_numerics); here a huge stiffness that makes h_stable < h_int.
    let mut fmu = Fmu::new("params-init", 6);
    goto(&mut fmu, 1);
    let k = fmu.vr("k[1]");
    assert_eq!(fmu.set_real(k, 1e12), OK);
    // SAFETY: live instance.
    let s = unsafe { fmi2ExitInitializationMode(fmu.c) };
    let log = fmu.take_log();
    assert_eq!(s, ERROR, "{log}");
    assert!(log.contains("h_int"), "{log}");
}

/// A resources folder whose `sstruct.cfg` holds `cfg`.
fn resources_with(name: &str, cfg: &[u8]) -> CString {
    let d = scratch(&format!("cfg-{name}")).join("resources");
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join(sstruct::description::RESOURCE_FILE), cfg).unwrap();
    CString::new(file_uri(&d)).unwrap()
}

#[test]
fn an_absurd_size_in_the_resources_is_refused_with_a_clear_message() {
    let cases: &[(&str, &[u8], &str)] = &[
        ("1e9", b"links = 1000000000\n", "1000000000"),
        (
            "max",
            b"links = 18446744073709551615\n",
            "18446744073709551615",
        ),
        ("overflow", b"links = 99999999999999999999999999\n", "links"),
        ("one", b"links = 1\n", "links"),
        ("zero", b"links = 0\n", "links"),
        ("negative", b"links = -6\n", "links"),
        ("text", b"links = six\n", "links"),
        ("empty", b"", "links"),
        ("binary", b"\xff\xfe\x00\x01links", "UTF-8"),
    ];
    for &(name, cfg, must_mention) in cases {
        let uri = resources_with(name, cfg);
        let mut sink = Sink::new();
        let cb = callbacks(&mut sink);
        // the GUID this FMU would have for N = 6, and one it could never have
        let never = CString::new("{sstruct-1000000000-links}").unwrap();
        for g in [guid(6), never] {
            // SAFETY: valid strings and callbacks for the call.
            let c = unsafe {
                fmi2Instantiate(
                    c"absurd".as_ptr(),
                    CO_SIMULATION,
                    g.as_ptr(),
                    uri.as_ptr(),
                    &cb,
                    0,
                    0,
                )
            };
            let log = sink.text();
            sink.clear();
            if !c.is_null() {
                // SAFETY: just created.
                unsafe { fmi2FreeInstance(c) };
                panic!("resources '{name}' accepted");
            }
            assert!(
                log.contains(must_mention) && log.contains(sstruct::description::RESOURCE_FILE),
                "resources '{name}': the message must mention {must_mention} and the file: {log}"
            );
        }
    }
    // the file missing altogether
    let d = scratch("cfg-missing").join("resources");
    std::fs::create_dir_all(&d).unwrap();
    let uri = CString::new(file_uri(&d)).unwrap();
    let mut sink = Sink::new();
    let cb = callbacks(&mut sink);
    // SAFETY: as above.
    let c = unsafe {
        fmi2Instantiate(
            c"nocfg".as_ptr(),
            CO_SIMULATION,
            guid(6).as_ptr(),
            uri.as_ptr(),
            &cb,
            0,
            0,
        )
    };
    assert!(c.is_null());
    assert!(
        sink.text().contains(sstruct::description::RESOURCE_FILE),
        "{}",
        sink.text()
    );
}

#[test]
fn an_absurd_size_asked_of_the_packager_is_refused_before_allocating() {
    let out_dir = scratch("pack-absurd");
    for links in [
        "1000000000",
        "10001",
        "1",
        "0",
        "-3",
        "many",
        "99999999999999999999999",
    ] {
        let out = out_dir.join(format!("x{links}.fmu"));
        let t0 = std::time::Instant::now();
        let o = Command::new(env!("CARGO_BIN_EXE_sstruct-fmu"))
            .args(["--links", links, "--out"])
            .arg(&out)
            .output()
            .expect("run sstruct-fmu");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "--links {links} accepted");
        // a clear refusal, not an abort from a failed allocation (signal, "memory allocation")
        assert!(
            o.status.code().is_some_and(|c| c != 101),
            "--links {links}: killed by a signal or panicked ({}): {err}",
            o.status
        );
        assert!(!err.contains("memory allocation"), "{err}");
        assert!(
            err.contains("links") || err.contains("N"),
            "--links {links}: {err}"
        );
        assert!(!out.exists(), "--links {links} wrote {}", out.display());
        assert!(t0.elapsed().as_secs_f64() < 10.0);
    }
}

#[test]
fn the_library_refuses_absurd_sizes_without_allocating() {
    for n in [0, 1, 1_000_000_001, usize::MAX] {
        let e = sstruct::instance::Instance::new(n).unwrap_err();
        assert_eq!(e.name(), "N", "{e}");
        assert!(e.to_string().contains(&n.to_string()), "{e}");
    }
}
