//! Load/unload cycles from C (issue 6, item 3): `tests/robust/dlcycle.c` dlopens the FMU binary,
//! instantiates, steps, frees and dlcloses it 1,000 times in one process, half of the cycles
//! with the FMU work on a thread that outlives the `dlclose`. It checks that the library is
//! really unmapped after every `dlclose` (`/proc/self/maps`), that every cycle gives the same
//! result bit for bit, and that the resident set grows by at most 10 MiB from the first cycle
//! to the last.

#[path = "robust/fmi2.rs"]
mod fmi2;

use fmi2::*;
use std::process::Command;

/// 1,000 with the release library the test command builds; 100 with a debug one (iteration).
const CYCLES: usize = if cfg!(debug_assertions) { 100 } else { 1000 };

#[test]
fn thousand_dlopen_dlclose_cycles_from_c() {
    let n = 6;
    let dir = unpacked_fmu("dlcycle", n);
    let exe = scratch("dlcycle").join("dlcycle");
    compile_c(&["tests/robust/dlcycle.c"], &exe, &["-ldl", "-lpthread"]);
    let table = sstruct::variables::Table::new(n);
    let vr = |name: &str| table.by_name(name).unwrap().vr.to_string();
    let so = dir.join("binaries/linux64/sstruct.so");
    let out = Command::new(&exe)
        .arg(&so)
        .arg(file_uri(&dir.join("resources")))
        .arg(sstruct::description::guid(n))
        .args([&CYCLES.to_string(), "20", &vr("T_r"), &vr("y_tip")])
        .output()
        .expect("run dlcycle");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "dlcycle failed ({}):\n{stdout}{stderr}",
        out.status
    );
    // recorded in the test output (stderr is not captured when written directly)
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "robust_dlcycle (C): {}", stdout.trim());
    let drift: i64 = stdout
        .split_whitespace()
        .find_map(|w| w.strip_prefix("drift_kib="))
        .and_then(|s| s.parse().ok())
        .expect("drift_kib in the output");
    assert!(drift <= 10 * 1024, "RSS drift {drift} KiB");
}

/// The shipped binary must not be marked `-z nodelete` (DF_1_NODELETE): that would hide every
/// unload problem instead of fixing it.
#[test]
fn the_library_is_not_marked_nodelete() {
    let out = Command::new("readelf").args(["-d"]).arg(cdylib()).output();
    let Ok(out) = out else {
        eprintln!("readelf not available; the maps check of the cycle test covers this");
        return;
    };
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "readelf failed");
    assert!(
        !text.contains("NODELETE"),
        "the library is linked -z nodelete:\n{text}"
    );
}
