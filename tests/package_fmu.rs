//! The `.fmu` archive and the `sstruct-fmu` command: zip layout, contents, the library check
//! (against a real C compiler's shared objects and binutils' `nm`), and the error messages.

use sstruct::description::{self, model_description};
use sstruct::package::{self, elf, platform, PackageError};
use std::collections::BTreeSet;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A fresh directory for one test, removed when the test ends.
struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn scratch(name: &str) -> Scratch {
    let dir = std::env::temp_dir().join(format!("sstruct-package-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    Scratch(dir)
}

/// Compiles a C shared library with the system compiler; `body` is the C source.
fn c_library(dir: &Path, body: &str) -> PathBuf {
    let src = dir.join("lib.c");
    let lib = dir.join("libsstruct.so");
    std::fs::write(&src, body).unwrap();
    let out = Command::new("cc")
        .args(["-shared", "-fPIC", "-O0", "-o"])
        .arg(&lib)
        .arg(&src)
        .output()
        .expect("a C compiler (cc) is needed for the packaging tests");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    lib
}

/// A shared library exporting `names` as functions (the packager checks symbols, not behaviour;
/// the FMU that runs is tested with the real library in tests/python).
/// Every FMI 2.0 function the packager requires (Co-Simulation and Model Exchange).
fn fmi2_names() -> Vec<&'static str> {
    package::fmi2_functions().collect()
}

fn exporting(dir: &Path, names: &[&str]) -> PathBuf {
    let body: String = names
        .iter()
        .map(|n| format!("void {n}(void) {{}}\n"))
        .collect();
    c_library(dir, &body)
}

#[test]
fn elf_reader_agrees_with_nm() {
    let dir = scratch("nm");
    let lib = c_library(
        &dir,
        r#"
        #include <stdio.h>
        void fmi2Instantiate(void) { puts("x"); }
        __attribute__((weak)) void weak_one(void) {}
        __attribute__((visibility("hidden"))) void hidden_one(void) {}
        __attribute__((visibility("protected"))) void protected_one(void) {}
        static void static_one(void) {}
        void (*keep)(void) = static_one;
        int exported_data = 3;
        "#,
    );
    let ours: BTreeSet<String> = elf::exported_functions(&std::fs::read(&lib).unwrap())
        .unwrap()
        .into_iter()
        .collect();
    let nm = Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(&lib)
        .output()
        .expect("binutils nm");
    assert!(nm.status.success());
    // function symbols are T (text) or W (weak); data (D/B) and hidden ones are not functions
    // the loader exports
    let theirs: BTreeSet<String> = String::from_utf8_lossy(&nm.stdout)
        .lines()
        .filter_map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            (f.len() == 3 && (f[1] == "T" || f[1] == "W")).then(|| f[2].to_string())
        })
        .collect();
    assert_eq!(ours, theirs);
    for expected in ["fmi2Instantiate", "weak_one", "protected_one"] {
        assert!(ours.contains(expected), "{expected}");
    }
    for absent in ["hidden_one", "static_one", "exported_data", "puts"] {
        assert!(!ours.contains(absent), "{absent}");
    }
}

/// `readelf -d`'s NEEDED entries and `readelf -V`'s required versions of `lib`.
fn readelf_dependencies(lib: &Path) -> (Vec<String>, BTreeSet<String>) {
    let run = |flag: &str| {
        let out = Command::new("readelf")
            .args([flag, "--wide"])
            .arg(lib)
            .output()
            .expect("binutils readelf");
        assert!(out.status.success());
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let needed = run("-d")
        .lines()
        .filter(|l| l.contains("(NEEDED)"))
        .filter_map(|l| Some(l.split('[').nth(1)?.trim_end_matches(']').to_string()))
        .collect();
    let versions = run("-V");
    let needs = versions.split("Version needs section").nth(1).unwrap_or("");
    let versions = needs
        .lines()
        .filter(|l| l.contains("Flags:"))
        .filter_map(|l| {
            Some(
                l.split("Name: ")
                    .nth(1)?
                    .split_whitespace()
                    .next()?
                    .to_string(),
            )
        })
        .collect();
    (needed, versions)
}

#[test]
fn dependency_reader_agrees_with_readelf() {
    let dir = scratch("readelf");
    let lib = dir.join("libwithm.so");
    let src = dir.join("m.c");
    std::fs::write(
        &src,
        "#include <math.h>\n#include <stdio.h>\ndouble f(double x) { printf(\"%g\", x); return atan(x); }\n",
    )
    .unwrap();
    let ok = Command::new("cc")
        .args(["-shared", "-fPIC", "-o"])
        .arg(&lib)
        .arg(&src)
        .arg("-lm")
        .status()
        .unwrap();
    assert!(ok.success());
    let deps = elf::dependencies(&std::fs::read(&lib).unwrap()).unwrap();
    let (needed, versions) = readelf_dependencies(&lib);
    assert_eq!(deps.libraries, needed);
    assert!(deps.libraries.contains(&"libc.so.6".to_string()));
    assert_eq!(
        deps.versions.iter().cloned().collect::<BTreeSet<_>>(),
        versions
    );
    assert!(deps.min_glibc().is_some_and(|v| v >= (2, 2)), "{deps:?}");
}

#[test]
fn a_library_needing_a_non_system_library_is_refused() {
    let dir = scratch("extradep");
    let helper = dir.join("libhelper.so");
    std::fs::write(dir.join("h.c"), "int helper(void) { return 1; }\n").unwrap();
    assert!(Command::new("cc")
        .args(["-shared", "-fPIC", "-o"])
        .arg(&helper)
        .arg(dir.join("h.c"))
        .status()
        .unwrap()
        .success());
    let body: String = package::fmi2_functions()
        .map(|n| format!("int helper(void); int {n}(void) {{ return helper(); }}\n"))
        .collect();
    std::fs::write(dir.join("lib.c"), body).unwrap();
    let lib = dir.join("libsstruct.so");
    assert!(Command::new("cc")
        .args(["-shared", "-fPIC", "-o"])
        .arg(&lib)
        .arg(dir.join("lib.c"))
        .arg(format!("-L{}", dir.display()))
        .arg("-lhelper")
        .status()
        .unwrap()
        .success());
    match package::write_fmu(6, &lib, &dir.join("x.fmu")) {
        Err(PackageError::UnexpectedDependencies { libraries, .. }) => {
            assert_eq!(libraries, ["libhelper.so"])
        }
        other => panic!("expected UnexpectedDependencies, got {other:?}"),
    }
}

/// The cdylib cargo built for this test run (`target/<profile>/deps/libsstruct.so`, beside this
/// test executable) exports every FMI function and needs only system libraries, but it is
/// linked against this machine's glibc: where that is newer than the 2.17 floor (Debian 12:
/// 2.36, symbol versions up to GLIBC_2.34) the packager refuses it, naming the version; the
/// FMU ships the zig-linked build instead (tests/platform_binaries.rs checks that one).
#[test]
fn the_crates_own_library_exports_the_fmi_and_its_glibc_is_judged_by_the_floor() {
    let exe = std::env::current_exe().unwrap();
    let lib = exe.parent().unwrap().join("libsstruct.so");
    let bytes = std::fs::read(&lib).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (cargo builds the cdylib with the tests)",
            lib.display()
        )
    });
    let exported: BTreeSet<String> = elf::exported_functions(&bytes)
        .unwrap()
        .into_iter()
        .collect();
    for f in package::fmi2_functions() {
        assert!(exported.contains(f), "{f}");
    }
    let (needed, versions) = readelf_dependencies(&lib);
    let newest = versions
        .iter()
        .filter_map(|v| {
            let (a, b) = v.strip_prefix("GLIBC_")?.split_once('.')?;
            Some((
                a.parse::<u32>().ok()?,
                b.split('.').next()?.parse::<u32>().ok()?,
            ))
        })
        .max()
        .expect("a Rust cdylib needs some glibc symbol version");
    match package::check_library(&lib, &bytes) {
        Ok(deps) => {
            assert!(newest <= platform::GLIBC_FLOOR, "accepted glibc {newest:?}");
            assert_eq!(deps.libraries, needed);
        }
        Err(e @ PackageError::GlibcTooNew { newest: n, .. }) => {
            assert!(newest > platform::GLIBC_FLOOR, "refused glibc {newest:?}");
            assert_eq!(n, newest);
            let msg = e.to_string();
            assert!(
                msg.contains(&format!("GLIBC_{}.{}", n.0, n.1)) && msg.contains("2.17"),
                "{msg}"
            );
        }
        Err(e) => panic!("unexpected refusal: {e}"),
    }
}

#[test]
fn a_library_without_the_fmi_functions_is_refused_with_their_names() {
    let dir = scratch("missing");
    let lib = exporting(&dir, &["fmi2Instantiate", "fmi2DoStep"]);
    let out = dir.join("x.fmu");
    match package::write_fmu(6, &lib, &out) {
        Err(PackageError::MissingFunctions { missing, .. }) => {
            assert_eq!(missing.len(), 42);
            assert!(!missing.contains(&"fmi2Instantiate"));
            assert!(missing.contains(&"fmi2GetDirectionalDerivative"));
            assert!(missing.contains(&"fmi2GetDerivatives"));
        }
        other => panic!("expected MissingFunctions, got {other:?}"),
    }
    assert!(!out.exists(), "no FMU written");
    assert!(!dir.join("x.fmu.partial").exists());
}

#[test]
fn a_file_that_is_not_a_shared_library_is_refused() {
    let dir = scratch("notelf");
    let fake = dir.join("libsstruct.so");
    std::fs::write(&fake, b"#!/bin/sh\necho not a library\n").unwrap();
    let err = package::write_fmu(6, &fake, &dir.join("x.fmu")).unwrap_err();
    assert!(matches!(err, PackageError::NotALibrary { .. }), "{err}");
    // an executable is ELF but the check still reads it without panicking
    let err = package::write_fmu(
        6,
        Path::new("/nonexistent/libsstruct.so"),
        &dir.join("x.fmu"),
    )
    .unwrap_err();
    assert!(matches!(err, PackageError::Io { .. }), "{err}");
}

#[test]
fn sizes_out_of_range_are_refused_before_the_library_is_read() {
    let missing = Path::new("/nonexistent/libsstruct.so");
    for n in [0, 1, description::MAX_FMU_LINKS + 1, usize::MAX] {
        let err = package::write_fmu(n, missing, Path::new("/nonexistent/x.fmu")).unwrap_err();
        assert!(matches!(err, PackageError::Links(_)), "{n}: {err}");
    }
}

#[test]
fn the_archive_has_the_fmi_layout_and_the_generated_contents() {
    let dir = scratch("layout");
    let lib = exporting(&dir, &fmi2_names());
    for n in [2, 6, 50] {
        let out = dir.join(format!("nested/dir/sstruct{n}.fmu"));
        let summary = package::write_fmu(n, &lib, &out).unwrap();
        assert_eq!(summary.links, n);
        assert_eq!(summary.guid, description::guid(n));
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&out).unwrap()).unwrap();
        let names: Vec<String> = (0..zip.len())
            .map(|i| zip.by_index(i).unwrap().name().unwrap().to_string())
            .collect();
        assert_eq!(
            names,
            [
                "modelDescription.xml",
                "binaries/linux64/sstruct.so",
                "documentation/index.html",
                "resources/sstruct.cfg"
            ]
        );
        assert_eq!(names, summary.entries);
        for name in &names {
            // FMPy and fmusim reject backslashes, leading '/' or '.'
            assert!(
                !name.contains('\\') && !name.starts_with(['/', '.']),
                "{name}"
            );
        }
        let read = |zip: &mut zip::ZipArchive<std::fs::File>, name: &str| {
            let mut v = Vec::new();
            zip.by_name(name).unwrap().read_to_end(&mut v).unwrap();
            v
        };
        let xml = read(&mut zip, "modelDescription.xml");
        assert_eq!(
            String::from_utf8(xml.clone()).unwrap(),
            model_description(n)
        );
        assert_eq!(
            read(&mut zip, "binaries/linux64/sstruct.so"),
            std::fs::read(&lib).unwrap()
        );
        assert_eq!(
            zip.by_name("binaries/linux64/sstruct.so")
                .unwrap()
                .unix_mode()
                .map(|m| m & 0o777),
            Some(0o755)
        );
        // the stamp in the resources: the GUID is the hash of the XML actually packaged (with
        // its guid attribute taken out again, as the GUID is defined), the build id this
        // build's, the substep the defaults' own
        let cfg = String::from_utf8(read(&mut zip, "resources/sstruct.cfg")).unwrap();
        let stamp = sstruct::fmi2::resource::parse(&cfg).unwrap().stamp.unwrap();
        let packaged = String::from_utf8(xml.clone()).unwrap();
        let attribute = format!(" guid=\"{}\"", stamp.guid);
        assert_eq!(packaged.matches(&attribute).count(), 1, "{attribute}");
        let mut hasher = description::Fnv1a128::new();
        hasher.update(packaged.replacen(&attribute, "", 1).as_bytes());
        assert_eq!(stamp.guid, description::format_guid(hasher.finish()));
        assert_eq!(stamp.links, n);
        assert_eq!(stamp.build, description::build_id());
        assert_eq!(
            stamp.h_int.to_bits(),
            sstruct::Params::defaults(n).h_int.to_bits()
        );
        assert_eq!(cfg, package::resource_cfg(&stamp));
        let html = String::from_utf8(read(&mut zip, "documentation/index.html")).unwrap();
        let table = sstruct::variables::Table::new(n);
        for v in table.iter() {
            let cell = format!("<tr><td><code>{}</code></td><td>{}</td>", v.name(), v.vr);
            assert!(html.contains(&cell), "documentation lacks {}", v.name());
        }
        assert_eq!(html.matches("<tr><td><code>").count(), table.len());
        assert!(html.contains(&description::guid(n)));
        assert!(html.contains("Sign conventions") && html.contains("Joint numbering"));
        assert!(html.contains("<h2>Binary</h2>") && html.contains("<h2>Numerics</h2>"));
        // every size runs with its defaults: h_int below h_stable
        let (h_stable, h_int) = package::default_step(n).unwrap();
        assert!(h_int <= h_stable, "{n}: {h_int} > {h_stable}");
        for l in &summary.binary.libraries {
            assert!(html.contains(l.as_str()), "{l}");
        }
        // writing the same FMU twice gives the same bytes (no timestamps)
        let again = dir.join("again.fmu");
        package::write_fmu(n, &lib, &again).unwrap();
        assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&again).unwrap());
    }
}

fn sstruct_fmu(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_sstruct-fmu"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_size_whose_paper_step_is_too_large_gets_a_stable_default() {
    // the design-rule preloads grow with N, and with them the joints' stiffness 2 M0 f/pi: at
    // 1000 links 1e-5 s is beyond the stiffest mode's limit, so the default step is lowered
    let (h_stable, h_int) = package::default_step(1000).unwrap();
    assert!(
        h_int <= h_stable && h_stable < 1e-5,
        "{h_int} vs {h_stable}"
    );
    let html = package::documentation_html(1000);
    assert!(html.contains("lowered from the paper's 1e-5 s"));
    let (h_stable, h_int) = package::default_step(6).unwrap();
    assert!(h_int == 1e-5 && h_int < h_stable);
    assert!(package::documentation_html(6).contains("the paper's step"));
}

#[test]
fn the_command_refuses_bad_sizes_and_a_missing_library_clearly() {
    let (ok, _, err) = sstruct_fmu(&["--links", "1000000000", "--out", "/nonexistent/x.fmu"]);
    assert!(
        !ok && err.contains("too many") && err.contains("10000"),
        "{err}"
    );
    let (ok, _, err) = sstruct_fmu(&["--links", "1", "--out", "/nonexistent/x.fmu"]);
    assert!(!ok && err.contains("too few"), "{err}");
    let (ok, _, err) = sstruct_fmu(&["--links", "six"]);
    assert!(!ok && err.contains("whole number"), "{err}");
    let (ok, _, err) = sstruct_fmu(&["--frobnicate"]);
    assert!(!ok && err.contains("unknown argument"), "{err}");
    let (ok, _, err) = sstruct_fmu(&[
        "--platforms",
        "linux64",
        "--lib",
        "/nonexistent/libsstruct.so",
        "--out",
        "/tmp/x.fmu",
    ]);
    assert!(
        !ok && err.contains("linux64 library /nonexistent/libsstruct.so not found"),
        "{err}"
    );
    let (ok, _, err) = sstruct_fmu(&["--platforms", "linux64,darwin64"]);
    assert!(
        !ok && err.contains("unknown platform 'darwin64'") && err.contains("linux64, win64"),
        "{err}"
    );
    let (ok, _, err) = sstruct_fmu(&["--platforms", "linux64,aarch64-linux"]);
    assert!(
        !ok && err.contains("FMI 2.0 has no binaries/ directory for aarch64-linux"),
        "{err}"
    );
    let (ok, _, err) = sstruct_fmu(&["--platforms", "linux64", "--lib", "win64=/x.dll"]);
    assert!(
        !ok && err.contains("win64 is not among --platforms linux64"),
        "{err}"
    );
}

/// A platform whose toolchain is missing is an error naming the toolchain, never an FMU without
/// that platform: here the MinGW-w64 linker is taken off the PATH (cargo and rustc stay).
#[test]
fn a_missing_toolchain_is_an_error_naming_it() {
    let dir = scratch("notoolchain");
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    for tool in ["cargo", "rustc"] {
        let found = std::env::split_paths(&std::env::var_os("PATH").unwrap())
            .map(|d| d.join(tool))
            .find(|p| p.is_file())
            .unwrap_or_else(|| panic!("{tool} is on the PATH of a cargo test"));
        std::os::unix::fs::symlink(found, bin.join(tool)).unwrap();
    }
    let out = dir.join("x.fmu");
    let res = Command::new(env!("CARGO_BIN_EXE_sstruct-fmu"))
        .args(["--platforms", "win64", "--out"])
        .arg(&out)
        .env("PATH", &bin)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&res.stderr);
    assert!(!res.status.success(), "{err}");
    assert!(
        err.contains("cannot build the win64 binary")
            && err.contains("x86_64-w64-mingw32-gcc")
            && err.contains("gcc-mingw-w64-x86-64")
            && err.contains("scripts/setup-toolchains.sh"),
        "{err}"
    );
    assert!(!out.exists(), "no FMU without its platform");
}

#[test]
fn the_command_writes_an_fmu_and_prints_the_description() {
    let (ok, xml, err) = sstruct_fmu(&["--xml"]);
    assert!(ok, "{err}");
    assert_eq!(xml, model_description(6));
    let (ok, xml, err) = sstruct_fmu(&["--xml", "--links", "3"]);
    assert!(ok, "{err}");
    assert_eq!(xml, model_description(3));

    let dir = scratch("cli");
    let lib = exporting(&dir, &fmi2_names());
    let out = dir.join("beam.fmu");
    let (ok, msg, err) = sstruct_fmu(&[
        "--links",
        "4",
        "--platforms",
        "linux64",
        "--lib",
        lib.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(msg.contains(&description::guid(4)), "{msg}");
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&out).unwrap()).unwrap();
    let mut cfg = String::new();
    zip.by_name("resources/sstruct.cfg")
        .unwrap()
        .read_to_string(&mut cfg)
        .unwrap();
    assert_eq!(cfg, package::resource_cfg(&description::Stamp::compute(4)));
}
