//! Every capability flag that `modelDescription.xml` declares on `<CoSimulation>`, read back
//! from the generated XML, checked against what the exported functions actually do. A flag
//! added to the XML without a check here fails the test.

mod fmi_support;
#[path = "common/xml.rs"]
mod xml;

use fmi_support::{bits, Fmu};
use sstruct::description;
use sstruct::fmi2::functions::*;
use sstruct::fmi2::types::*;
use sstruct::log_categories::Category;
use std::collections::BTreeMap;
use std::ptr;

fn co_simulation_flags(n: usize) -> BTreeMap<String, String> {
    let root = xml::parse(&description::model_description(n));
    let cs = root.child("CoSimulation").expect("<CoSimulation>");
    cs.attrs.iter().cloned().collect()
}

/// A short run with varying step sizes; the Real values after each step, as bits.
fn varied_run(fmu: &Fmu, t0: f64) -> Vec<u64> {
    let mut t = t0;
    let mut out = Vec::new();
    for h in [1e-3, 3e-4, 2.2e-3, 1e-5] {
        assert_eq!(fmu.step(t, h), fmi2OK, "h = {h}: {:?}", fmu.log().last());
        t += h;
        out.extend(bits(&fmu.all_reals()));
    }
    out
}

#[test]
fn every_declared_capability_is_what_the_binary_does() {
    let flags = co_simulation_flags(6);
    let mut checked = vec!["modelIdentifier"];
    assert_eq!(flags["modelIdentifier"], description::MODEL_IDENTIFIER);
    let flag = |name: &'static str, checked: &mut Vec<&'static str>| -> String {
        checked.push(name);
        flags
            .get(name)
            .cloned()
            .unwrap_or_else(|| panic!("{name} not declared"))
    };

    // instantiation passes NULL allocateMemory/freeMemory (the harness does)
    assert_eq!(
        flag("canNotUseMemoryManagementFunctions", &mut checked),
        "true"
    );
    let fmu = Fmu::new(6);
    assert_eq!(flag("needsExecutionTool", &mut checked), "false"); // only resources/ needed
    fmu.init(0.0, None);

    assert_eq!(
        flag("canHandleVariableCommunicationStepSize", &mut checked),
        "true"
    );
    let mut s: fmi2FMUstate = ptr::null_mut();
    assert_eq!(flag("canGetAndSetFMUstate", &mut checked), "true");
    unsafe { assert_eq!(fmi2GetFMUstate(fmu.c, &mut s), fmi2OK) };
    let first = varied_run(&fmu, 0.0);
    unsafe { assert_eq!(fmi2SetFMUstate(fmu.c, s), fmi2OK) };
    assert_eq!(varied_run(&fmu, 0.0), first);

    assert_eq!(flag("canSerializeFMUstate", &mut checked), "true");
    let mut size = 0;
    unsafe { assert_eq!(fmi2SerializedFMUstateSize(fmu.c, s, &mut size), fmi2OK) };
    let mut bytes = vec![0 as fmi2Byte; size];
    unsafe {
        assert_eq!(
            fmi2SerializeFMUstate(fmu.c, s, bytes.as_mut_ptr(), size),
            fmi2OK
        );
        assert_eq!(fmi2FreeFMUstate(fmu.c, &mut s), fmi2OK);
    }
    // canBeInstantiatedOnlyOncePerProcess = false: a second live instance, restored from
    // the bytes, continues exactly as the first did
    assert_eq!(
        flag("canBeInstantiatedOnlyOncePerProcess", &mut checked),
        "false"
    );
    let second = Fmu::new(6);
    let mut s2: fmi2FMUstate = ptr::null_mut();
    unsafe {
        assert_eq!(
            fmi2DeSerializeFMUstate(second.c, bytes.as_ptr(), size, &mut s2),
            fmi2OK
        );
        assert_eq!(fmi2SetFMUstate(second.c, s2), fmi2OK);
        assert_eq!(fmi2FreeFMUstate(second.c, &mut s2), fmi2OK);
    }
    assert_eq!(varied_run(&second, 0.0), first);

    // the unsupported ones each return fmi2Error with the flag named in the reason
    type Call = fn(fmi2Component) -> fmi2Status;
    let unsupported: [(&'static str, &str, Call); 4] = [
        ("providesDirectionalDerivative", "false", |c| unsafe {
            fmi2GetDirectionalDerivative(
                c,
                ptr::null(),
                0,
                ptr::null(),
                0,
                ptr::null(),
                ptr::null_mut(),
            )
        }),
        ("canInterpolateInputs", "false", |c| unsafe {
            fmi2SetRealInputDerivatives(c, ptr::null(), 0, ptr::null(), ptr::null())
        }),
        ("maxOutputDerivativeOrder", "0", |c| unsafe {
            fmi2GetRealOutputDerivatives(c, ptr::null(), 0, ptr::null(), ptr::null_mut())
        }),
        ("canRunAsynchronuously", "false", |c| unsafe {
            fmi2CancelStep(c)
        }),
    ];
    for (name, value, call) in unsupported {
        assert_eq!(flag(name, &mut checked), value);
        let f = Fmu::new(2);
        f.init(0.0, None);
        assert_eq!(call(f.c), fmi2Error, "{name}");
        let why = f.last().message;
        assert!(why.contains("not supported"), "{name}: {why}");
    }
    let mut status = fmi2OK;
    let f = Fmu::new(2);
    f.init(0.0, None);
    unsafe { assert_eq!(fmi2GetStatus(f.c, fmi2DoStepStatus, &mut status), fmi2Error) };

    let unchecked: Vec<&String> = flags
        .keys()
        .filter(|k| !checked.contains(&k.as_str()))
        .collect();
    assert!(
        unchecked.is_empty(),
        "declared but not verified here: {unchecked:?}"
    );
}

#[test]
fn declared_log_categories_are_the_ones_logged_under() {
    let root = xml::parse(&description::model_description(2));
    let declared: Vec<String> = root
        .child("LogCategories")
        .expect("<LogCategories>")
        .all("Category")
        .map(|c| c.attr("name").unwrap().to_string())
        .collect();
    let ours: Vec<String> = Category::ALL.iter().map(|c| c.name().to_string()).collect();
    assert_eq!(declared, ours);
    // and what the instance actually sends is among them
    let fmu = Fmu::with_logging(2, true);
    assert_eq!(fmu.step(0.0, 1e-3), fmi2Error);
    let discard = Fmu::new(2);
    discard.init(0.0, None);
    discard.set_real("T_r", f64::NAN);
    assert_eq!(discard.step(0.0, 1e-3), fmi2Discard);
    let sent: Vec<String> = fmu
        .log()
        .into_iter()
        .chain(discard.log())
        .map(|e| e.category)
        .collect();
    assert!(sent.iter().any(|c| c == "logCalls") && sent.iter().any(|c| c == "logStatusError"));
    assert!(sent.iter().any(|c| c == "logStatusWarning"));
    for c in &sent {
        assert!(declared.contains(c), "{c} is not declared");
    }
}
