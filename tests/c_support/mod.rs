//! Compiling and running the C/C++ programs of `examples/c/` against the real `libsstruct.so`
//! with the system compiler (shared by the `tests/c_*.rs` test crates).
//!
//! - The library: `$SSTRUCT_LIB_DIR`, else `target/<profile>/deps/`, beside this test
//!   executable, where cargo builds the cdylib together with the rlib the tests link, so it is
//!   always the current code.
//! - The compiler: `$CC` / `$CXX`, else `cc` / `c++`. A missing compiler fails the test unless
//!   `SSTRUCT_SKIP_C=1` says to skip (CI has gcc: a silent skip would hide a broken toolchain).
//! - Outputs go to `target/tmp/c/`, one file per program and test, so tests can run in parallel.

#![allow(dead_code)] // each test crate uses a different subset

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Which compiler driver and language standard.
#[derive(Clone, Copy, Debug)]
pub enum Lang {
    /// `cc -std=c11`.
    C,
    /// `c++ -std=c++17`.
    Cxx,
}

/// The crate root (where `examples/`, `include/` live).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Directory holding `libsstruct.so`: `$SSTRUCT_LIB_DIR`, else the `deps/` directory of this
/// test executable, where cargo builds the cdylib in the same run as the tests. (Not
/// `target/<profile>/`: cargo copies the library there only on `cargo build`, so that copy may
/// be missing or stale under `cargo test`.)
pub fn lib_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("SSTRUCT_LIB_DIR") {
        return PathBuf::from(dir);
    }
    let exe = std::env::current_exe().expect("test executable path");
    let deps = exe
        .parent()
        .expect("the test executable lives in target/<profile>/deps")
        .to_path_buf();
    assert!(
        deps.join("libsstruct.so").exists(),
        "libsstruct.so not found in {} (set SSTRUCT_LIB_DIR)",
        deps.display()
    );
    deps
}

/// Where compiled programs go.
pub fn out_dir() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("c");
    std::fs::create_dir_all(&dir).expect("create target/tmp/c");
    dir
}

/// The compiler command for `lang`, or `None` if it is absent and `SSTRUCT_SKIP_C=1` allows
/// skipping (the caller then prints why and returns). Panics if it is absent otherwise.
pub fn compiler(lang: Lang) -> Option<String> {
    let (var, default) = match lang {
        Lang::C => ("CC", "cc"),
        Lang::Cxx => ("CXX", "c++"),
    };
    let cmd = std::env::var(var).unwrap_or_else(|_| default.to_string());
    match Command::new(&cmd).arg("--version").output() {
        Ok(o) if o.status.success() => Some(cmd),
        other => {
            let skip = std::env::var("SSTRUCT_SKIP_C").is_ok_and(|v| v == "1");
            assert!(
                skip,
                "no working {lang:?} compiler `{cmd}` ({other:?}); install gcc/g++ or set \
                 {var}, or set SSTRUCT_SKIP_C=1 to skip the C programs"
            );
            eprintln!("SKIPPED: no {lang:?} compiler `{cmd}` and SSTRUCT_SKIP_C=1");
            None
        }
    }
}

/// Compiles `examples/c/<source>` (plus `extra` flags) into `target/tmp/c/<exe>`, with
/// warnings as errors, against `include/sstruct.h`; links `-lsstruct` when `link_sstruct`.
/// Returns the executable, or `None` when skipping for lack of a compiler; panics with the
/// compiler's output if it fails.
pub fn build(
    lang: Lang,
    source: &str,
    exe: &str,
    link_sstruct: bool,
    extra: &[&str],
) -> Option<PathBuf> {
    let cc = compiler(lang)?;
    Some(compile(&cc, lang, source, exe, link_sstruct, extra).unwrap_or_else(|e| panic!("{e}")))
}

/// The compilation of [`build`] with the compiler `cc`: the executable, or the compiler's
/// complaint.
pub fn compile(
    cc: &str,
    lang: Lang,
    source: &str,
    exe: &str,
    link_sstruct: bool,
    extra: &[&str],
) -> Result<PathBuf, String> {
    let out = out_dir().join(exe);
    let src = root().join("examples").join("c").join(source);
    let mut cmd = Command::new(cc);
    match lang {
        Lang::C => cmd.args(["-std=c11", "-pedantic"]),
        Lang::Cxx => cmd.args(["-std=c++17"]),
    };
    cmd.args(["-Wall", "-Wextra", "-Werror", "-g", "-O1"])
        .args(extra)
        .arg("-I")
        .arg(root().join("include"))
        .arg(&src)
        .arg("-o")
        .arg(&out);
    if link_sstruct {
        let lib = lib_dir();
        cmd.arg(format!("-L{}", lib.display()))
            .arg("-lsstruct")
            .arg(format!("-Wl,-rpath,{}", lib.display()))
            // DT_RPATH, not DT_RUNPATH: cargo test puts target/<profile> on LD_LIBRARY_PATH,
            // which overrides a RUNPATH and would load a stale copy of the library left there
            // by an earlier `cargo build`.
            .arg("-Wl,--disable-new-dtags");
    }
    cmd.args(["-lm", "-ldl"]);
    let o = cmd.output().map_err(|e| format!("cannot run {cc}: {e}"))?;
    if o.status.success() {
        Ok(out)
    } else {
        Err(format!(
            "compiling {} failed ({:?}):\n{}{}",
            src.display(),
            cmd,
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        ))
    }
}

/// Runs `exe` with `args`; panics with its output unless it exits with status 0.
pub fn run(exe: &Path, args: &[&str]) -> Output {
    let o = Command::new(exe)
        .args(args)
        .env_remove("LD_LIBRARY_PATH")
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", exe.display()));
    assert!(
        o.status.success(),
        "{} {args:?} failed ({}):\n--- stdout\n{}--- stderr\n{}",
        exe.display(),
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// The value of the `key value` line `key` of `text`.
pub fn field(text: &str, key: &str) -> f64 {
    text.lines()
        .find_map(|l| l.strip_prefix(key).and_then(|r| r.strip_prefix(' ')))
        .unwrap_or_else(|| panic!("no line `{key} …` in output:\n{text}"))
        .trim()
        .parse()
        .unwrap_or_else(|e| panic!("line `{key}` does not hold a number ({e}):\n{text}"))
}

/// Names of the functions declared in a C header (comments and preprocessor lines removed).
pub fn declarations(header: &str) -> Vec<String> {
    let mut code = String::new();
    let mut rest = header;
    while let Some(start) = rest.find("/*") {
        code.push_str(&rest[..start]);
        rest = rest[start..]
            .find("*/")
            .map_or("", |end| &rest[start + end + 2..]);
    }
    code.push_str(rest);
    let code: String = code
        .lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .filter(|l| !l.trim_start().starts_with('#'))
        .collect::<Vec<_>>()
        .join(" ");
    code.split(';')
        .filter_map(|decl| {
            let open = decl.find('(')?;
            let name = decl[..open].trim_end().rsplit([' ', '*']).next()?;
            Some(name.to_string())
        })
        .filter(|n| !n.is_empty())
        .collect()
}
