//! Memory (issue 6, item 2): the C importer `tests/robust/importer_cycle.c` run under valgrind
//! over instantiate → simulate → FMU state save/restore → serialize/deserialize → refused calls
//! → reset → free → dlclose, several cycles in one process: zero memory errors and zero
//! definitely lost bytes (`--errors-for-leak-kinds=definite` makes a definite leak an error).
//! Skipped only when valgrind is missing outside CI (`scripts/test.sh` installs it).

#[path = "robust/fmi2.rs"]
mod fmi2;

use fmi2::*;
use std::io::Write;
use std::process::Command;

#[test]
fn importer_cycles_under_valgrind_are_clean() {
    let n = 6;
    let dir = unpacked_fmu("memory", n);
    let exe = scratch("memory").join("importer_cycle");
    compile_c(&["tests/robust/importer_cycle.c"], &exe, &["-ldl"]);
    let table = sstruct::variables::Table::new(n);
    let vr = |name: &str| table.by_name(name).unwrap().vr.to_string();
    let args = [
        dir.join("binaries/linux64/sstruct.so")
            .display()
            .to_string(),
        file_uri(&dir.join("resources")),
        sstruct::description::guid(n),
        "3".to_string(),
        vr("T_r"),
        vr("y_tip"),
        vr("M0[1]"),
    ];
    // the program itself must pass without valgrind too
    let plain = Command::new(&exe)
        .args(&args)
        .output()
        .expect("run importer_cycle");
    assert!(
        plain.status.success(),
        "importer_cycle failed:\n{}{}",
        String::from_utf8_lossy(&plain.stdout),
        String::from_utf8_lossy(&plain.stderr)
    );
    if !valgrind_available() {
        let _ = writeln!(
            std::io::stderr(),
            "robust_memory: valgrind missing, skipped"
        );
        return;
    }
    let log = scratch("memory").join("valgrind.log");
    let out = Command::new("valgrind")
        .args([
            "--error-exitcode=1",
            "--leak-check=full",
            "--errors-for-leak-kinds=definite",
            "--show-leak-kinds=definite",
        ])
        .arg(format!("--log-file={}", log.display()))
        .arg(&exe)
        .args(&args)
        .output()
        .expect("run valgrind");
    let report = std::fs::read_to_string(&log).unwrap_or_default();
    let summary: Vec<&str> = report
        .lines()
        .filter(|l| {
            [
                "ERROR SUMMARY",
                "definitely lost",
                "in use at exit",
                "total heap usage",
            ]
            .iter()
            .any(|k| l.contains(k))
        })
        .collect();
    let _ = writeln!(
        std::io::stderr(),
        "robust_memory (valgrind, 3 cycles): {}",
        summary.join(" | ")
    );
    assert!(
        out.status.success(),
        "valgrind found errors or definite leaks ({}):\n{report}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
}
