//! The shipped FMU's two binaries (issue 9), as `sstruct-fmu` builds them by default:
//!
//! - `binaries/linux64/sstruct.so`: glibc floor 2.17 the way auditwheel checks it (`objdump -T`:
//!   no `GLIBC_` symbol version newer than 2.17; `objdump -p`: no library beyond libc, libm,
//!   libgcc_s, libdl, libpthread, ld-linux);
//! - `binaries/win64/sstruct.dll`: `x86_64-w64-mingw32-objdump -p` shows only system DLLs
//!   imported and exactly the 44 `fmi2*` and 75 `fmi3*` functions plus the `sstruct_*` functions of
//!   `include/sstruct.h` exported;
//! - the N = 6 FMU is at most 1.5 MB;
//! - under Wine (`/usr/lib/wine/wine64`, `WINEDEBUG=-all`, a `WINEPREFIX` in this test's scratch
//!   folder, headless): the FMI importer `examples/c/fmi_importer.c` built with MinGW-w64 runs
//!   the paper rig (1 s, 1 ms steps) with state save/restore and serialize/deserialize from the
//!   unzipped FMU, every output at every point bit for bit equal to the linux64 run; the C API
//!   examples linked against `sstruct.dll` print the same numbers and error codes as against the
//!   linux64 binary; the Model Exchange importer `examples/c/me_importer.c` (fixed-step RK4 with
//!   located events, 0.3 s) prints the same event times and tip heights as on linux64, to the
//!   bit; `fmuResourceLocation` as `file:///C:/...` and `file:///Z:/...` with spaces
//!   and percent-encoded non-ASCII works, and a bad one gives a logged error and a NULL instance.
//!
//! Wine 8 lacks `ProcessPrng`, which Rust's standard library imports from
//! `bcryptprimitives.dll` (Windows 10+): `tests/wine/bcryptprimitives.c`, a one-function shim
//! over `RtlGenRandom`, is built next to the test executables, never into the FMU.
//!
//! Needs what `scripts/setup-toolchains.sh` installs. Without it the tests fail with what is
//! missing; only outside CI (`CI` unset) and with `SSTRUCT_SKIP_CROSS=1` do they skip, saying so.

mod c_support;

use c_support::{field, root};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

const WINE: &str = "/usr/lib/wine/wine64";
const MINGW_CC: &str = "x86_64-w64-mingw32-gcc";
const MINGW_OBJDUMP: &str = "x86_64-w64-mingw32-objdump";

/// Whether the cross tools are here; if not, panics (CI, or not allowed to skip) or says why
/// it skips.
fn tools_present() -> bool {
    let missing: Vec<&str> = [WINE, MINGW_CC, MINGW_OBJDUMP, "objdump"]
        .into_iter()
        .filter(|t| {
            Command::new(t)
                .arg("--version")
                .env("WINEDEBUG", "-all")
                .output()
                .map_or(true, |o| !o.status.success())
        })
        .collect();
    if missing.is_empty() {
        return true;
    }
    let ci = std::env::var("CI").is_ok_and(|v| v == "true");
    let skip = std::env::var("SSTRUCT_SKIP_CROSS").is_ok_and(|v| v == "1");
    assert!(
        skip && !ci,
        "missing {} (scripts/setup-toolchains.sh installs them; SSTRUCT_SKIP_CROSS=1 skips \
         these tests outside CI)",
        missing.join(", ")
    );
    eprintln!("SKIPPED: missing {}", missing.join(", "));
    false
}

/// This test binary's scratch folder, `target/tmp/platforms/`.
fn scratch() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("platforms");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Everything the tests share, made once: the FMU as `sstruct-fmu` writes it by default, unzipped,
/// the Wine prefix, the shim, and the importer for both platforms.
struct Setup {
    fmu: PathBuf,
    unzipped: PathBuf,
    prefix: PathBuf,
    /// Folder of the Windows executables (the shim beside them).
    win_bin: PathBuf,
    importer_linux: PathBuf,
    importer_win: PathBuf,
    /// The Model Exchange importer `examples/c/me_importer.c`, for both platforms.
    me_importer_linux: PathBuf,
    me_importer_win: PathBuf,
}

fn setup() -> &'static Setup {
    static SETUP: OnceLock<Setup> = OnceLock::new();
    SETUP.get_or_init(|| {
        let dir = scratch();
        let fmu = dir.join("sstruct.fmu");
        // the default platforms, built by the packager with the stripped profile (a no-op
        // for cargo when they are up to date)
        let out = Command::new(env!("CARGO_BIN_EXE_sstruct-fmu"))
            .args(["--links", "6", "--out"])
            .arg(&fmu)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "sstruct-fmu failed:\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let unzipped = dir.join("fmu");
        let _ = std::fs::remove_dir_all(&unzipped);
        zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap())
            .unwrap()
            .extract(&unzipped)
            .unwrap();
        let win_bin = dir.join("win-bin");
        std::fs::create_dir_all(&win_bin).unwrap();
        mingw(
            &[
                "-shared",
                "-O2",
                root()
                    .join("tests/wine/bcryptprimitives.c")
                    .to_str()
                    .unwrap(),
                "-ladvapi32",
            ],
            &win_bin.join("bcryptprimitives.dll"),
        );
        let fmi2 = root().join("examples/c/fmi2");
        // (linux, windows) executables of the FMI importer examples/c/<name>.c
        let importer = |name: &str| {
            let src = root().join(format!("examples/c/{name}.c"));
            let win = win_bin.join(format!("{name}.exe"));
            mingw(&["-I", fmi2.to_str().unwrap(), src.to_str().unwrap()], &win);
            let linux = dir.join(name);
            cc(
                &[
                    "-I",
                    fmi2.to_str().unwrap(),
                    src.to_str().unwrap(),
                    "-ldl",
                    "-lm",
                ],
                &linux,
            );
            (linux, win)
        };
        let (importer_linux, importer_win) = importer("fmi_importer");
        let (me_importer_linux, me_importer_win) = importer("me_importer");
        let prefix = dir.join("wineprefix");
        let s = Setup {
            fmu,
            unzipped,
            prefix,
            win_bin,
            importer_linux,
            importer_win,
            me_importer_linux,
            me_importer_win,
        };
        // the first run creates the prefix (about 10 s); later ones take about a second
        let o = s.wine(&s.importer_win, &[]);
        assert_eq!(o.status.code(), Some(2), "usage expected: {o:?}");
        s
    })
}

/// Compiles with MinGW-w64, warnings as errors.
fn mingw(args: &[&str], out: &Path) {
    compile(MINGW_CC, args, out)
}

/// Compiles with the system C compiler, warnings as errors.
fn cc(args: &[&str], out: &Path) {
    compile("cc", args, out)
}

fn compile(compiler: &str, args: &[&str], out: &Path) {
    let o = Command::new(compiler)
        .args([
            "-std=c11",
            "-pedantic",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-O1",
        ])
        .args(args)
        .arg("-o")
        .arg(out)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {compiler}: {e}"));
    assert!(
        o.status.success(),
        "{compiler} {args:?} failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

impl Setup {
    /// Runs the Windows program `exe` under Wine, headless, in this test's prefix. The shim
    /// beside it is preferred to Wine's builtin bcryptprimitives.dll.
    fn wine(&self, exe: &Path, args: &[&str]) -> Output {
        Command::new(WINE)
            .arg(exe)
            .args(args)
            .env("WINEPREFIX", &self.prefix)
            .env("WINEDEBUG", "-all")
            .env("WINEDLLOVERRIDES", "bcryptprimitives=n,b;mscoree,mshtml=")
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .output()
            .unwrap_or_else(|e| panic!("cannot run {WINE}: {e}"))
    }

    /// The Windows path of the Linux path `p` through Wine's `Z:` drive (the file system root).
    fn z_path(p: &Path) -> String {
        format!("Z:{}", p.display()).replace('/', "\\")
    }
}

/// Standard output, with Windows' text-mode line ends `\r\n` as `\n`.
fn text(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).replace("\r\n", "\n")
}

fn ok(o: &Output, what: &str) -> String {
    assert!(
        o.status.success(),
        "{what} failed ({}):\n--- stdout\n{}\n--- stderr\n{}",
        o.status,
        text(o),
        String::from_utf8_lossy(&o.stderr)
    );
    text(o)
}

/// The lines of an importer's output that are results (not the FMU's log, not the resource URI,
/// which names a platform-specific path).
fn results(s: &str) -> Vec<&str> {
    s.lines()
        .filter(|l| !l.starts_with("log ") && !l.starts_with("resources "))
        .collect()
}

#[test]
fn linux64_binary_has_the_glibc_2_17_floor_and_only_system_libraries() {
    if !tools_present() {
        return;
    }
    let so = setup().unzipped.join("binaries/linux64/sstruct.so");
    let t = Command::new("objdump").arg("-T").arg(&so).output().unwrap();
    let symbols = ok(&t, "objdump -T");
    let versions: BTreeSet<(u32, u32, u32)> = symbols
        .split_whitespace()
        .filter_map(|w| w.trim_matches(['(', ')']).strip_prefix("GLIBC_"))
        .filter_map(|v| {
            let mut p = v.split('.').map(|x| x.parse::<u32>().ok());
            Some((p.next()??, p.next()??, p.next().flatten().unwrap_or(0)))
        })
        .collect();
    let newest = *versions.iter().max().expect("the library uses glibc");
    eprintln!("linux64: glibc symbol versions {versions:?}");
    assert!(
        newest <= (2, 17, 0),
        "sstruct.so needs GLIBC_{}.{}: newer than the 2.17 floor",
        newest.0,
        newest.1
    );
    let p = ok(
        &Command::new("objdump").arg("-p").arg(&so).output().unwrap(),
        "objdump -p",
    );
    let needed: Vec<&str> = p
        .lines()
        .filter_map(|l| l.trim().strip_prefix("NEEDED"))
        .map(str::trim)
        .collect();
    eprintln!("linux64: NEEDED {needed:?}");
    let allowed = [
        "libc.so.6",
        "libm.so.6",
        "libgcc_s.so.1",
        "libdl.so.2",
        "libpthread.so.0",
        "ld-linux-x86-64.so.2",
    ];
    assert!(needed.contains(&"libc.so.6"), "{needed:?}");
    for lib in &needed {
        assert!(allowed.contains(lib), "sstruct.so needs {lib}");
    }
    // the binary is stripped: no symbol table, no DWARF
    let h = ok(
        &Command::new("objdump").arg("-h").arg(&so).output().unwrap(),
        "objdump -h",
    );
    assert!(
        !h.contains(".debug_"),
        "debug sections in the shipped binary"
    );
}

#[test]
fn win64_dll_imports_only_system_dlls_and_exports_exactly_the_api() {
    if !tools_present() {
        return;
    }
    let dll = setup().unzipped.join("binaries/win64/sstruct.dll");
    let p = ok(
        &Command::new(MINGW_OBJDUMP)
            .arg("-p")
            .arg(&dll)
            .output()
            .unwrap(),
        "x86_64-w64-mingw32-objdump -p",
    );
    let imports: Vec<&str> = p
        .lines()
        .filter_map(|l| l.trim().strip_prefix("DLL Name:"))
        .map(str::trim)
        .collect();
    eprintln!("win64: imports {imports:?}");
    assert!(imports
        .iter()
        .any(|d| d.eq_ignore_ascii_case("kernel32.dll")));
    for dll in &imports {
        assert!(
            sstruct::package::platform::is_windows_system_dll(dll),
            "sstruct.dll imports {dll}, which is not part of Windows (to ship alongside?)"
        );
        let d = dll.to_ascii_lowercase();
        assert!(
            !d.starts_with("libgcc") && !d.starts_with("libwinpthread"),
            "{dll}"
        );
    }
    // the export name table: lines "[ n] name" after "[Ordinal/Name Pointer] Table"
    let table = p
        .split("[Ordinal/Name Pointer] Table")
        .nth(1)
        .expect("an export table");
    let exports: BTreeSet<String> = table
        .lines()
        .skip(1)
        .take_while(|l| l.trim_start().starts_with('['))
        .filter_map(|l| l.split(']').nth(1))
        .map(|n| n.trim().to_string())
        .collect();
    let header = std::fs::read_to_string(root().join("include/sstruct.h")).unwrap();
    let mut want: BTreeSet<String> = c_support::declarations(&header)
        .into_iter()
        .filter(|n| n.starts_with("sstruct_"))
        .collect();
    let c_api = want.len();
    want.extend(sstruct::package::fmi2_functions().map(|s| s.to_string()));
    // one cdylib serves both FMUs: the 75 fmi3* functions of the FMI 3.0 FMU too
    want.extend(
        sstruct::package::fmi3::FMI3_FUNCTIONS
            .iter()
            .map(|s| s.to_string()),
    );
    eprintln!(
        "win64: {} exports (44 fmi2* + 75 fmi3* + {c_api} sstruct_*)",
        exports.len()
    );
    assert_eq!(
        exports, want,
        "exports differ from the FMI functions + include/sstruct.h"
    );
    assert!(c_api > 20);
    // and the packager's own PE reader sees the same
    let bytes = std::fs::read(&dll).unwrap();
    let (names, count) = sstruct::package::pe::exported_functions(&bytes).unwrap();
    assert_eq!(names.into_iter().collect::<BTreeSet<_>>(), want);
    assert_eq!(count, want.len(), "no export by ordinal only");
    let ours: Vec<String> = sstruct::package::pe::imports(&bytes)
        .unwrap()
        .into_iter()
        .map(|i| i.dll)
        .collect();
    assert_eq!(ours, imports);
    // stripped: no DWARF sections (rustc's strip = true keeps them on windows-gnu; the packager
    // links with --strip-all)
    let h = ok(
        &Command::new(MINGW_OBJDUMP)
            .arg("-h")
            .arg(&dll)
            .output()
            .unwrap(),
        "x86_64-w64-mingw32-objdump -h",
    );
    assert!(!h.contains(".debug_"), "debug sections in the shipped DLL");
}

#[test]
fn the_fmu_with_both_platforms_is_at_most_1_5_mb() {
    if !tools_present() {
        return;
    }
    let s = setup();
    let zipped = std::fs::metadata(&s.fmu).unwrap().len();
    let mut archive = zip::ZipArchive::new(std::fs::File::open(&s.fmu).unwrap()).unwrap();
    let mut unpacked = 0;
    let mut names = Vec::new();
    for i in 0..archive.len() {
        let f = archive.by_index(i).unwrap();
        unpacked += f.size();
        names.push(f.name().unwrap().to_string());
    }
    eprintln!("sstruct.fmu (N = 6): {zipped} bytes zipped, {unpacked} bytes unpacked: {names:?}");
    assert!(names.contains(&"binaries/linux64/sstruct.so".to_string()));
    assert!(names.contains(&"binaries/win64/sstruct.dll".to_string()));
    assert!(
        !names.iter().any(|n| n.contains("bcryptprimitives")),
        "the Wine shim must never be shipped"
    );
    assert!(zipped <= 1_500_000, "{zipped} bytes zipped");
}

#[test]
fn the_importer_under_wine_matches_linux64_bit_for_bit() {
    if !tools_present() {
        return;
    }
    let s = setup();
    let dir = s.unzipped.to_str().unwrap();
    let linux = ok(
        &Command::new(&s.importer_linux)
            .args(["--trace", dir])
            .output()
            .unwrap(),
        "fmi_importer (linux64)",
    );
    let windows = ok(
        &s.wine(&s.importer_win, &["--trace", &Setup::z_path(&s.unzipped)]),
        "fmi_importer.exe under Wine (win64)",
    );
    for text in [&linux, &windows] {
        assert_eq!(field(text, "symbols"), 34.0);
        assert_eq!(field(text, "failures"), 0.0, "{text}");
        assert_eq!(field(text, "reloads"), 3.0);
        assert_eq!(field(text, "t_end"), 1.0);
    }
    let (l, w) = (results(&linux), results(&windows));
    // 1001 points of the run (t = 0 .. 1 s), 500 of the replay, 500 of the deserialized replay
    let points = l
        .iter()
        .filter(|x| x.starts_with("trace ") || x.starts_with("replay ") || x.starts_with("deser "))
        .count();
    let outputs = field(&linux, "outputs") as usize;
    assert_eq!(points, 1001 + 500 + 500);
    assert!(outputs >= 40, "{outputs} outputs");
    assert!(l.iter().any(|x| x.starts_with("state_hex ")));
    assert_eq!(l.len(), w.len(), "different output lengths");
    for (a, b) in l.iter().zip(&w) {
        assert_eq!(
            a, b,
            "linux64 and win64 differ (the line shows IEEE-754 bits of every output)"
        );
    }
    eprintln!(
        "Wine: {points} points x {outputs} outputs and the serialized state equal bit for bit"
    );
}

#[test]
fn the_model_exchange_importer_under_wine_matches_linux64_bit_for_bit() {
    if !tools_present() {
        return;
    }
    let s = setup();
    let linux = ok(
        &Command::new(&s.me_importer_linux)
            .arg(&s.unzipped)
            .output()
            .unwrap(),
        "me_importer (linux64)",
    );
    let windows = ok(
        &s.wine(&s.me_importer_win, &[&Setup::z_path(&s.unzipped)]),
        "me_importer.exe under Wine (win64)",
    );
    for text in [&linux, &windows] {
        assert_eq!(field(text, "failures"), 0.0, "{text}");
        assert_eq!(field(text, "steps"), 30_000.0, "{text}");
        assert!(field(text, "events") >= 1.0, "{text}");
    }
    // every event time and y_tip every 1 ms, printed with 17 digits: the same doubles
    let (l, w) = (results(&linux), results(&windows));
    let samples = l.iter().filter(|x| x.starts_with("y_tip ")).count();
    assert_eq!(samples, 301, "y_tip every 1 ms from 0 to 0.3 s");
    assert_eq!(l, w, "linux64 and win64 differ");
    eprintln!("Wine: the Model Exchange run's {} lines equal", l.len());
}

/// Builds `examples/c/<name>.c` for Linux against the FMU's linux64 `sstruct.so` and for Windows
/// against its `sstruct.dll`, runs both (the Windows one under Wine) with `args`, and returns
/// `(linux output, windows output)`.
fn c_example_both(name: &str, args: &[&str]) -> (Output, Output) {
    let s = setup();
    let include = root().join("include");
    let src = root().join(format!("examples/c/{name}.c"));
    // Linux: link the shipped file itself (its soname-less name via -l:)
    let linux_dir = scratch().join("linux-bin");
    std::fs::create_dir_all(&linux_dir).unwrap();
    std::fs::copy(
        s.unzipped.join("binaries/linux64/sstruct.so"),
        linux_dir.join("sstruct.so"),
    )
    .unwrap();
    let exe = linux_dir.join(name);
    cc(
        &[
            "-I",
            include.to_str().unwrap(),
            src.to_str().unwrap(),
            "-L",
            linux_dir.to_str().unwrap(),
            "-l:sstruct.so",
            &format!("-Wl,-rpath,{}", linux_dir.display()),
            "-lm",
        ],
        &exe,
    );
    // Windows: GNU ld links against the DLL directly; the DLL sits beside the executable
    std::fs::copy(
        s.unzipped.join("binaries/win64/sstruct.dll"),
        s.win_bin.join("sstruct.dll"),
    )
    .unwrap();
    let exe_win = s.win_bin.join(format!("{name}.exe"));
    mingw(
        &[
            "-I",
            include.to_str().unwrap(),
            src.to_str().unwrap(),
            s.win_bin.join("sstruct.dll").to_str().unwrap(),
        ],
        &exe_win,
    );
    let linux = Command::new(&exe)
        .args(args)
        .env_remove("LD_LIBRARY_PATH")
        .output()
        .unwrap();
    let windows = s.wine(&exe_win, args);
    (linux, windows)
}

#[test]
fn the_c_api_examples_under_wine_give_the_same_numbers_and_codes() {
    if !tools_present() {
        return;
    }
    for (name, args) in [
        ("impact", &["1", "1e-4"][..]),
        ("static_curve", &[][..]),
        ("bad_input", &[][..]),
    ] {
        let (linux, windows) = c_example_both(name, args);
        let (l, w) = (
            ok(&linux, name),
            ok(&windows, &format!("{name}.exe under Wine")),
        );
        assert!(l.lines().count() > 3, "{name}: {l}");
        // every line: numbers printed with 17 digits and error codes with their messages
        assert_eq!(l, w, "{name}: linux64 and win64 differ");
        assert_eq!(
            String::from_utf8_lossy(&linux.stderr),
            String::from_utf8_lossy(&windows.stderr).replace("\r\n", "\n"),
            "{name}: stderr differs"
        );
        eprintln!("{name}: {} lines equal under Wine", l.lines().count());
    }
}

/// Percent-encodes a path for a file URI (RFC 3986 unreserved characters, `/` and `:` kept).
fn percent(path: &str) -> String {
    let mut s = String::new();
    for b in path.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/:".contains(&b) {
            s.push(b as char);
        } else {
            s.push_str(&format!("%{b:02X}"));
        }
    }
    s
}

#[test]
fn windows_resource_locations_on_c_and_z_drives_and_a_bad_one() {
    if !tools_present() {
        return;
    }
    let s = setup();
    let fmu_dir = Setup::z_path(&s.unzipped);
    let reference = ok(
        &s.wine(&s.importer_win, &[&fmu_dir]),
        "fmi_importer.exe under Wine",
    );
    let y_end = field(&reference, "y_tip_100");
    // resources copied to a folder with a space and non-ASCII characters, on C: (inside the
    // prefix's drive_c) and on Z: (the Linux file system)
    let odd = "sstruct test/r\u{e9}sum\u{e9} \u{3b1}";
    let on_c = s.prefix.join("drive_c").join(odd).join("resources");
    let on_z = scratch().join(odd).join("resources");
    for d in [&on_c, &on_z] {
        std::fs::create_dir_all(d).unwrap();
        std::fs::copy(
            s.unzipped.join("resources/sstruct.cfg"),
            d.join("sstruct.cfg"),
        )
        .unwrap();
    }
    let uris = [
        format!("file:///C:/{}/resources", percent(odd)),
        format!("file:///Z:{}", percent(&on_z.display().to_string())),
        format!("file:///c:/{}/resources/", percent(odd)),
    ];
    for uri in &uris {
        let o = s.wine(&s.importer_win, &["--resources", uri, &fmu_dir]);
        let t = ok(&o, &format!("fmi_importer.exe --resources {uri}"));
        assert!(t.contains(&format!("resources {uri}\n")), "{t}");
        assert_eq!(field(&t, "failures"), 0.0, "{uri}: {t}");
        assert_eq!(field(&t, "y_tip_100"), y_end, "{uri}");
    }
    // a missing folder, a remote host, another scheme, a broken escape: a logged error, NULL
    for (uri, why) in [
        (
            "file:///C:/no%20such%20dir/resources",
            "cannot open resource file",
        ),
        ("file://server/share/resources", "remote host"),
        ("http://example.com/resources", "only file: URIs"),
        ("file:///C:/bad%zzescape", "invalid percent escape"),
    ] {
        let o = s.wine(&s.importer_win, &["--resources", uri, &fmu_dir]);
        let t = text(&o);
        assert_eq!(
            o.status.code(),
            Some(3),
            "{uri}: expected a NULL instance:\n{t}"
        );
        assert!(t.contains("instantiate NULL"), "{uri}: {t}");
        let logged: Vec<&str> = t.lines().filter(|l| l.starts_with("log [Error]")).collect();
        assert!(
            logged.iter().any(|l| l.contains(why)),
            "{uri}: no logged error saying '{why}':\n{t}"
        );
    }
}
