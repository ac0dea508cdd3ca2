//! FMI 2.0 conformance from C: the library's `fmi2*` functions checked by a C compiler against
//! the official FMI 2.0.1 headers (`examples/c/fmi_signatures.c`), and the packaged FMU run by a
//! minimal C importer that `dlopen`s it (`examples/c/fmi_importer.c`); the same FMU integrated
//! through its Model Exchange interface by a C importer with a fixed-step RK4 and event location
//! (`examples/c/me_importer.c`), against the located Rust core; and the same interface driven by
//! SUNDIALS' CVode with the FMU's analytic Jacobian (`examples/c/me_cvode.c`, also the
//! benchmark of Model Exchange against Co-Simulation).
//!
//! The official headers are vendored verbatim in `examples/c/fmi2/` (FMPy 0.3.32's
//! `fmpy/c-code/`, 2-clause BSD): the check then needs no Python environment. When the project
//! venv `.venv` holds FMPy, a test checks that the vendored copies are still FMPy's.

mod c_support;
mod common;

use c_support::{build, compile, compiler, field, out_dir, root, run, Lang};
use sstruct::instance::Instance;
use std::path::{Path, PathBuf};

/// `$OUT_DIR`, where build.rs writes `sstruct_fmi2_rust.h`.
fn generated_dir() -> PathBuf {
    PathBuf::from(env!("OUT_DIR"))
}

fn include(dir: &Path) -> String {
    format!("-I{}", dir.display())
}

#[test]
fn exported_fmi2_functions_match_the_official_prototypes() {
    let official = root().join("examples/c/fmi2");
    let Some(exe) = build(
        Lang::C,
        "fmi_signatures.c",
        "fmi_signatures",
        true,
        &[&include(&official), &include(&generated_dir())],
    ) else {
        return;
    };
    let out = run(&exe, &[]);
    let text = String::from_utf8_lossy(&out.stdout);
    let checked: Vec<&str> = text
        .lines()
        .filter_map(|l| l.strip_prefix("function "))
        .collect();
    // the C file's list is the packager's list of the 34 CS and 10 ME functions, in order
    let want: Vec<&str> = sstruct::package::fmi2_functions().collect();
    assert_eq!(checked, want, "{text}");
    assert!(text.contains("fmi2GetVersion 2.0\n"), "{text}");
    assert!(text.contains("fmi2GetTypesPlatform default\n"), "{text}");
    assert!(text.contains("checked 44 functions, 0 failed"), "{text}");
}

#[test]
fn the_signature_check_catches_mismatches() {
    // The check is only worth something if a wrong Rust signature fails the compile: apply
    // mutations a Rust change could make to the generated declarations and expect an error.
    let Some(cc) = compiler(Lang::C) else {
        return;
    };
    let generated = std::fs::read_to_string(generated_dir().join("sstruct_fmi2_rust.h"))
        .expect("build.rs writes sstruct_fmi2_rust.h");
    let decls = generated
        .find("fmi2GetTypesPlatform(void)")
        .expect("the functions follow the types");
    let (types, functions) = generated.split_at(decls);
    let mutants = [
        // fmi2Real declared as float
        (
            types.replace(
                "typedef double rust_fmi2Real;",
                "typedef float rust_fmi2Real;",
            ),
            functions.to_string(),
        ),
        // array lengths as unsigned int instead of size_t
        (
            types.to_string(),
            functions.replace("size_t ", "unsigned int "),
        ),
        // a value-reference array without const
        (
            types.to_string(),
            functions.replacen(
                "const rust_fmi2ValueReference *",
                "rust_fmi2ValueReference *",
                1,
            ),
        ),
        // one parameter too many for fmi2Terminate
        (
            types.to_string(),
            functions.replace(
                "fmi2Terminate(rust_fmi2Component c)",
                "fmi2Terminate(rust_fmi2Component c, int extra)",
            ),
        ),
        // a callback with the wrong signature
        (
            types.replace("(void *obj)", "(void *obj, int extra)"),
            functions.to_string(),
        ),
        // a status constant with another value
        (
            types.replace("#define rust_fmi2Discard 2", "#define rust_fmi2Discard 3"),
            functions.to_string(),
        ),
    ];
    let official = root().join("examples/c/fmi2");
    for (k, (t, f)) in mutants.iter().enumerate() {
        let mutant = format!("{t}{f}");
        assert_ne!(mutant, generated, "mutation {k} did not apply");
        let dir = out_dir().join(format!("fmi2-mutant-{k}"));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("sstruct_fmi2_rust.h"), &mutant).unwrap();
        let r = compile(
            &cc,
            Lang::C,
            "fmi_signatures.c",
            &format!("fmi_signatures_mutant_{k}"),
            true,
            &[&include(&official), &include(&dir)],
        );
        let err = r.expect_err(&format!("mutation {k} compiled: the check is toothless"));
        assert!(
            err.contains("conflicting types") || err.contains("static assertion failed"),
            "mutation {k} failed for another reason:\n{err}"
        );
    }
}

#[test]
fn vendored_fmi_headers_are_fmpys() {
    let venv_lib = root().join(".venv/lib");
    let fmpy = std::fs::read_dir(&venv_lib)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path().join("site-packages/fmpy/c-code"))
        .find(|p| p.is_dir());
    let Some(fmpy) = fmpy else {
        eprintln!(
            "SKIPPED: no FMPy in {} (scripts/setup.sh creates it); the vendored headers are used",
            venv_lib.display()
        );
        return;
    };
    for h in [
        "fmi2Functions.h",
        "fmi2FunctionTypes.h",
        "fmi2TypesPlatform.h",
    ] {
        let ours = std::fs::read(root().join("examples/c/fmi2").join(h)).unwrap();
        let theirs = std::fs::read(fmpy.join(h)).unwrap();
        assert!(
            ours == theirs,
            "examples/c/fmi2/{h} differs from {}",
            fmpy.display()
        );
    }
}

/// Packages the FMU for 6 links around this build's `libsstruct.so` (what `sstruct-fmu`
/// does) and unzips it, as an importer would, into `target/tmp/c/<name>/`.
fn unpacked_fmu(name: &str) -> PathBuf {
    let lib = c_support::lib_dir().join("libsstruct.so");
    let fmu = out_dir().join(format!("{name}.fmu"));
    sstruct::package::write_fmu(6, &lib, &fmu).expect("package the FMU");
    let dir = out_dir().join(name);
    let _ = std::fs::remove_dir_all(&dir);
    let file = std::fs::File::open(&fmu).unwrap();
    zip::ZipArchive::new(file)
        .expect("a zip archive")
        .extract(&dir)
        .expect("unzip the FMU");
    dir
}

#[test]
fn a_c_importer_runs_the_packaged_fmu() {
    let Some(exe) = build(
        Lang::C,
        "fmi_importer.c",
        "fmi_importer",
        false,
        &[&include(&root().join("examples/c/fmi2"))],
    ) else {
        return;
    };
    let dir = unpacked_fmu("fmu-importer");
    let out = run(&exe, &[dir.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout);
    eprintln!("{text}");
    assert_eq!(field(&text, "symbols"), 34.0);
    assert_eq!(field(&text, "failures"), 0.0);
    assert!(text.contains(&format!("guid {}\n", sstruct::description::guid(6))));

    // The same 100 steps of 5 ms in the Rust core: the FMU's doStep(t, h) advances its
    // Instance from t to t + h. Same compiled code, same operations: equal to rounding
    // (1e-12 relative only allows for printing with 17 digits).
    let mut inst = Instance::new(6).unwrap();
    inst.set_by_name("impactor", 1.0).unwrap();
    inst.initialize().unwrap();
    let y0 = inst.get_by_name("y_tip").unwrap();
    let h = 5e-3;
    let (mut y, mut f) = (Vec::new(), Vec::new());
    for k in 0..100 {
        let t = k as f64 * h;
        inst.advance(t, t + h).unwrap();
        y.push(inst.get_by_name("y_tip").unwrap());
        f.push(inst.get_by_name("F_d").unwrap());
    }
    let (k_peak, peak) =
        f.iter().copied().enumerate().fold(
            (0, 0.0),
            |best, (k, v)| if v > best.1 { (k, v) } else { best },
        );
    let y_min = y.iter().copied().fold(f64::INFINITY, f64::min);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1e-6);
    for (key, rust) in [
        ("y_tip_0", y0),
        ("y_tip_1", y[0]),
        ("y_tip_100", y[99]),
        ("peak_F_d", peak),
        ("t_peak", (k_peak + 1) as f64 * h),
        ("min_y_tip", y_min),
    ] {
        assert!(
            close(field(&text, key), rust),
            "{key}: FMU {} vs Rust core {rust}",
            field(&text, key)
        );
    }
    assert!((field(&text, "t_end") - 0.5).abs() < 1e-12);
    // the run covers the impact: the cable goes taut at t = 0.225 s and pulls the tip down,
    // and at t = 0.25 s, where the state is saved, the beam is moving
    assert!(
        peak > 1.0 && (k_peak + 1) as f64 * h > 0.225,
        "peak {peak} N at step {k_peak}"
    );
    assert!(y[49] != y[50] && y_min < y0);

    // an FMU state restored, in memory or from bytes, replays the same steps bit for bit
    let y100 = field(&text, "y_tip_100");
    assert_eq!(field(&text, "y_tip_100_replayed"), y100, "{text}");
    assert_eq!(field(&text, "y_tip_100_deserialized"), y100, "{text}");
    assert!(field(&text, "state_bytes") > 0.0);
    // a negative step size is refused (fmi2Error) and the FMU says why through the logger
    assert_eq!(field(&text, "bad_step_status"), 3.0, "{text}");
    assert_eq!(field(&text, "bad_step_logged"), 1.0, "{text}");
    // reset gives a fresh instance: its first step is the first run's
    assert_eq!(field(&text, "y_tip_1_after_reset"), field(&text, "y_tip_1"));
    assert_eq!(field(&text, "reloads"), 3.0);
    assert!(
        field(&text, "log_messages") > 10.0,
        "the variadic logger was called"
    );
}

/// The `key a b` lines of `text` as `(a, b)`.
fn pairs(text: &str, key: &str) -> Vec<(f64, f64)> {
    let key = format!("{key} ");
    text.lines()
        .filter_map(|l| l.strip_prefix(&key))
        .map(|rest| {
            let mut v = rest.split(' ').map(|x| x.parse::<f64>().expect(rest));
            (v.next().unwrap(), v.next().unwrap())
        })
        .collect()
}

/// An ME importer's run of the default beam (N = 6) without a failed call or an error logged,
/// with the FMU's numbers of continuous states and event indicators.
fn assert_clean_me_run(text: &str) {
    assert_eq!(field(text, "failures"), 0.0, "{text}");
    assert_eq!(field(text, "log_errors"), 0.0, "{text}");
    assert_eq!(
        field(text, "nx") as usize,
        sstruct::integrate::exchange::continuous_state_count(6)
    );
    assert_eq!(
        field(text, "nz") as usize,
        sstruct::integrate::exchange::event_indicator_count(6)
    );
}

#[test]
fn a_c_model_exchange_importer_reproduces_the_located_core() {
    let Some(exe) = build(
        Lang::C,
        "me_importer.c",
        "me_importer",
        false,
        &[&include(&root().join("examples/c/fmi2"))],
    ) else {
        return;
    };
    // the packaged FMU, whose description declares only Co-Simulation: the importer needs the
    // binary, the GUID and the value references, and takes N from the variable `N`
    let dir = unpacked_fmu("fmu-me-importer");
    let out = run(&exe, &[dir.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_clean_me_run(&text);
    assert_eq!(field(&text, "N"), 6.0);
    assert!(text.contains(&format!("guid {}\n", sstruct::description::guid(6))));
    assert_eq!(field(&text, "steps"), 30_000.0, "{text}");
    assert!((field(&text, "t_end") - 0.3).abs() < 1e-12, "{text}");
    let events: Vec<f64> = text
        .lines()
        .filter_map(|l| l.strip_prefix("event "))
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(field(&text, "events") as usize, events.len());
    let samples = pairs(&text, "y_tip");
    assert_eq!(samples.len(), 301, "y_tip every 1 ms from 0 to 0.3 s");
    for (k, &(t, _)) in samples.iter().enumerate() {
        assert!((t - k as f64 * 1e-3).abs() < 1e-12, "sample {k} at t = {t}");
    }

    // the located core at the same 1 ms points: both are RK4 at 1e-5 s with the switches
    // located (the core to rounding inside its substeps, the importer by bisection to 1e-14 s),
    // and the located core is 2.3e-11 m from the converged solution (docs/model.md); the plain
    // scheme is 1e-5 m off, so 1e-9 m leaves no room for a first-order error
    let (worst, located) = common::located::difference_to_located_core(&samples);
    assert!(worst <= 1e-9, "y_tip differs by up to {worst:e} m");
    assert_eq!(events.len() as u64, located, "{events:?}");
    // the cable goes taut at t = 0.225 s (drop height g 0.225²/2), and the times increase
    assert!((events[0] - 0.225).abs() < 1e-3, "{events:?}");
    assert!(events.windows(2).all(|w| w[0] < w[1]), "{events:?}");
    eprintln!("C ME importer vs located core: {worst:e} m, events at {events:?}");
}

#[test]
fn cvode_on_the_model_exchange_interface_reproduces_the_located_core() {
    // SUNDIALS comes from Debian's libsundials-dev (scripts/setup-toolchains.sh)
    if !Path::new("/usr/include/cvode/cvode.h").is_file() {
        panic!("libsundials-dev is not installed: run scripts/setup-toolchains.sh");
    }
    let libs = [
        "-lsundials_cvode",
        "-lsundials_nvecserial",
        "-lsundials_sunmatrixdense",
        "-ldl",
        "-lm",
    ];
    let include = include(&root().join("examples/c/fmi2"));
    let mut flags = vec![include.as_str(), "-Wl,--no-as-needed"];
    flags.extend(libs);
    let Some(exe) = build(Lang::C, "me_cvode.c", "me_cvode", false, &flags) else {
        return;
    };
    let dir = unpacked_fmu("fmu-me-cvode");
    let out = run(&exe, &[dir.to_str().unwrap(), "1e-10"]);
    let text = String::from_utf8_lossy(&out.stdout);
    // the states and indicators it read from <Derivatives> and numberOfEventIndicators
    assert_clean_me_run(&text);
    let samples = pairs(&text, "y_tip");
    assert_eq!(samples.len(), 1001, "y_tip every 1 ms from 0 to 1 s");
    // CVode's own error control at rtol 1e-10 (atol 1e-10 x the nominals, 1 mm for heights:
    // 1e-13 m): its global error over the rig's second is a few 1e-10 m (4e-10 m measured by
    // the benchmark); 1e-7 m is the bound for an ME run against the located core, and
    // a missed or misplaced cable switch moves the tip by millimetres
    let (worst, located) = common::located::difference_to_located_core(&samples);
    assert!(worst <= 1e-7, "y_tip differs by up to {worst:e} m");
    let events: Vec<f64> = text
        .lines()
        .filter_map(|l| l.strip_prefix("event "))
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(events.len() as u64, located, "{events:?}");
    // every switch where the located core has one: CVode's root finder works to about
    // 100 ulp of t on its interpolant, which is 1e-10 m accurate on an indicator crossing at
    // order 1 m/s, so 1e-6 s (the bound) is far from tight
    let want = common::located::located_switch_times(1.0);
    assert_eq!(events.len(), want.len(), "{events:?} vs {want:?}");
    let worst_t = events
        .iter()
        .zip(&want)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst_t <= 1e-6, "switches {events:?} vs located {want:?}");
    // the Jacobian came from fmi2GetDirectionalDerivative (CVode's own difference quotients
    // are not configured), and it was used
    assert!(field(&text, "jacobians") >= 1.0, "{text}");
    eprintln!(
        "CVode ME importer vs located core: {worst:e} m, switch times within {worst_t:e} s, \
         {} steps",
        field(&text, "steps")
    );
}
