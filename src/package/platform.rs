//! The platforms an FMU ships a binary for, and how each binary is built and checked.
//!
//! One [`Platform`] knows its Rust target triple, its directory under `binaries/` in FMI 2.0
//! (`linux64`, `win64`; FMI 2.0 has no name for aarch64) and FMI 3.0 (`x86_64-linux`,
//! `x86_64-windows`, `aarch64-linux`), the file name of the library inside the FMU, the cargo
//! invocation that builds it (profile [`FMU_PROFILE`]: release without debug info, stripped), the
//! toolchain that invocation needs, and what the built file must look like (ELF or PE, its
//! machine, its exports, the system libraries it may need).
//!
//! The Linux binaries are linked by zig through cargo-zigbuild against glibc [`GLIBC_FLOOR`]
//! (target `x86_64-unknown-linux-gnu.2.17`): the manylinux2014 floor, so that RHEL/Rocky 8,
//! Ubuntu 20.04 and older cluster images load them. The Windows DLL is linked by MinGW-w64 with
//! the GCC runtime static (Rust's default for `x86_64-pc-windows-gnu`), so it needs only DLLs
//! that ship with Windows 10 and later. `scripts/setup-toolchains.sh` installs every toolchain.

use std::fmt;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The cargo profile FMU binaries are built with (`Cargo.toml`: release without debug info,
/// symbols stripped; release and bench keep debug info for profiling).
pub const FMU_PROFILE: &str = "fmu";

/// The newest glibc symbol version a Linux binary may need, `(major, minor)`: 2.17, the
/// manylinux2014 policy.
pub const GLIBC_FLOOR: (u32, u32) = (2, 17);

/// The shared libraries a Linux binary may need: glibc's parts and the GCC runtime, present on
/// every Linux distribution (the manylinux2014 policy, restricted to what a C-ABI library uses);
/// anything else would make the FMU fail to load elsewhere (FMI-NOTES pain point 3).
pub const LINUX_SYSTEM_LIBRARIES: [&str; 7] = [
    "libc.so.6",
    "libm.so.6",
    "libgcc_s.so.1",
    "libdl.so.2",
    "libpthread.so.0",
    "ld-linux-x86-64.so.2",
    "ld-linux-aarch64.so.1",
];

/// The DLLs the Windows binary may import: parts of every Windows 10 or later (compared without
/// regard to case). `api-ms-win-*` API sets are also allowed ([`is_windows_system_dll`]).
/// `bcryptprimitives.dll` provides `ProcessPrng` (Windows 10 and later), which Rust's standard
/// library imports.
pub const WINDOWS_SYSTEM_DLLS: [&str; 9] = [
    "kernel32.dll",
    "ntdll.dll",
    "msvcrt.dll",
    "advapi32.dll",
    "userenv.dll",
    "ws2_32.dll",
    "bcryptprimitives.dll",
    "user32.dll",
    "dbghelp.dll",
];

/// Whether a DLL named `dll` ships with Windows 10 and later: one of [`WINDOWS_SYSTEM_DLLS`] or
/// an `api-ms-win-*` API set.
pub fn is_windows_system_dll(dll: &str) -> bool {
    let d = dll.to_ascii_lowercase();
    WINDOWS_SYSTEM_DLLS.contains(&d.as_str())
        || (d.starts_with("api-ms-win-") && d.ends_with(".dll"))
}

/// A platform an FMU can carry a binary for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Platform {
    /// x86-64 Linux, glibc ≥ 2.17 (FMI 2.0 `linux64`, FMI 3.0 `x86_64-linux`).
    X86_64Linux,
    /// x86-64 Windows 10 or later (FMI 2.0 `win64`, FMI 3.0 `x86_64-windows`).
    X86_64Windows,
    /// 64-bit ARM Linux, glibc ≥ 2.17 (FMI 3.0 `aarch64-linux`; FMI 2.0 has no name for it).
    Aarch64Linux,
}

/// The object format of a platform's shared library.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// ELF shared object with this `e_machine`.
    Elf {
        /// `e_machine` (62 = x86-64, 183 = AArch64).
        machine: u16,
    },
    /// PE32+ x86-64 DLL.
    Pe,
}

/// How a platform's binary is linked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Linker {
    /// `cargo zigbuild` with zig as the linker, against glibc `(major, minor)`.
    Zig {
        /// The glibc version linked against.
        glibc: (u32, u32),
    },
    /// Plain `cargo`, with the linker named in `.cargo/config.toml` (a GCC driver).
    Gcc {
        /// The linker program, e.g. `x86_64-w64-mingw32-gcc`.
        program: &'static str,
        /// The Debian package that provides it.
        package: &'static str,
    },
}

impl Platform {
    /// Every platform that can be built here.
    pub const ALL: [Platform; 3] = [
        Platform::X86_64Linux,
        Platform::X86_64Windows,
        Platform::Aarch64Linux,
    ];

    /// The platforms of the FMI 2.0 FMU by default.
    pub const FMI2_DEFAULT: [Platform; 2] = [Platform::X86_64Linux, Platform::X86_64Windows];

    /// The Rust target triple.
    pub fn rust_target(self) -> &'static str {
        match self {
            Platform::X86_64Linux => "x86_64-unknown-linux-gnu",
            Platform::X86_64Windows => "x86_64-pc-windows-gnu",
            Platform::Aarch64Linux => "aarch64-unknown-linux-gnu",
        }
    }

    /// The directory under `binaries/` in an FMI 2.0 FMU, if FMI 2.0 names the platform.
    pub fn fmi2_dir(self) -> Option<&'static str> {
        match self {
            Platform::X86_64Linux => Some("linux64"),
            Platform::X86_64Windows => Some("win64"),
            Platform::Aarch64Linux => None,
        }
    }

    /// The directory under `binaries/` in an FMI 3.0 FMU (FMI 3.0 §2.5.1.1 platform tuple).
    pub fn fmi3_dir(self) -> &'static str {
        match self {
            Platform::X86_64Linux => "x86_64-linux",
            Platform::X86_64Windows => "x86_64-windows",
            Platform::Aarch64Linux => "aarch64-linux",
        }
    }

    /// The name used on the command line and in messages: the FMI 2.0 name where there is one,
    /// else the FMI 3.0 one.
    pub fn name(self) -> &'static str {
        self.fmi2_dir().unwrap_or(self.fmi3_dir())
    }

    /// The platform named `s` (its FMI 2.0 or FMI 3.0 name, or its Rust target triple).
    pub fn parse(s: &str) -> Result<Platform, String> {
        let s = s.trim();
        Platform::ALL
            .into_iter()
            .find(|p| s == p.fmi3_dir() || s == p.rust_target() || Some(s) == p.fmi2_dir())
            .ok_or_else(|| {
                let names: Vec<&str> = Platform::ALL.iter().map(|p| p.name()).collect();
                format!("unknown platform '{s}' (known: {})", names.join(", "))
            })
    }

    /// A comma-separated list of platforms, e.g. `linux64,win64`; no repeats, not empty.
    pub fn parse_list(s: &str) -> Result<Vec<Platform>, String> {
        let mut out = Vec::new();
        for part in s.split(',') {
            let p = Platform::parse(part)?;
            if out.contains(&p) {
                return Err(format!("platform '{}' is listed twice", p.name()));
            }
            out.push(p);
        }
        Ok(out)
    }

    /// The library's file name inside the FMU: the `modelIdentifier` with the platform's
    /// extension (importers look for exactly this name).
    pub fn library_name(self, model_identifier: &str) -> String {
        match self {
            Platform::X86_64Windows => format!("{model_identifier}.dll"),
            _ => format!("{model_identifier}.so"),
        }
    }

    /// The library's path in an FMI 2.0 archive (`binaries/linux64/sstruct.so`), if FMI 2.0
    /// names the platform.
    pub fn fmi2_entry(self, model_identifier: &str) -> Option<String> {
        let dir = self.fmi2_dir()?;
        Some(format!(
            "binaries/{dir}/{}",
            self.library_name(model_identifier)
        ))
    }

    /// The library's path in an FMI 3.0 archive (`binaries/x86_64-linux/sstruct.so`).
    pub fn fmi3_entry(self, model_identifier: &str) -> String {
        format!(
            "binaries/{}/{}",
            self.fmi3_dir(),
            self.library_name(model_identifier)
        )
    }

    /// The file cargo writes for the crate's cdylib on this platform.
    pub fn cargo_artifact(self) -> &'static str {
        match self {
            Platform::X86_64Windows => "sstruct.dll",
            _ => "libsstruct.so",
        }
    }

    /// What the library must be.
    pub fn format(self) -> Format {
        match self {
            Platform::X86_64Linux => Format::Elf { machine: 62 },
            Platform::Aarch64Linux => Format::Elf { machine: 183 },
            Platform::X86_64Windows => Format::Pe,
        }
    }

    /// How the library is linked.
    pub fn linker(self) -> Linker {
        match self {
            Platform::X86_64Linux | Platform::Aarch64Linux => Linker::Zig { glibc: GLIBC_FLOOR },
            Platform::X86_64Windows => Linker::Gcc {
                program: "x86_64-w64-mingw32-gcc",
                package: "gcc-mingw-w64-x86-64",
            },
        }
    }

    /// The target cargo is given: the triple, with the glibc version for zig
    /// (`x86_64-unknown-linux-gnu.2.17`).
    pub fn cargo_target(self) -> String {
        match self.linker() {
            Linker::Zig { glibc: (a, b) } => format!("{}.{a}.{b}", self.rust_target()),
            Linker::Gcc { .. } => self.rust_target().to_string(),
        }
    }

    /// Where cargo puts the library built by [`Toolchain::build_command`] under `target_dir`.
    pub fn built_library(self, target_dir: &Path) -> PathBuf {
        target_dir
            .join(self.rust_target())
            .join(FMU_PROFILE)
            .join(self.cargo_artifact())
    }
}

impl fmt::Display for Platform {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a platform's library could not be built.
#[derive(Debug)]
pub enum BuildError {
    /// A toolchain the platform needs is not installed.
    MissingToolchain {
        /// The platform.
        platform: Platform,
        /// What is missing, and how to install it.
        missing: String,
    },
    /// The build command ran and failed.
    Failed {
        /// The platform.
        platform: Platform,
        /// The command line.
        command: String,
        /// Its exit status (or why it did not start).
        status: String,
    },
}

impl fmt::Display for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BuildError::MissingToolchain { platform, missing } => write!(
                f,
                "cannot build the {platform} binary: {missing} (scripts/setup-toolchains.sh \
                 installs every toolchain; or leave {platform} out with --platforms)"
            ),
            BuildError::Failed {
                platform,
                command,
                status,
            } => write!(
                f,
                "building the {platform} binary failed ({status}): {command}"
            ),
        }
    }
}

impl std::error::Error for BuildError {}

/// The tools found for building, where they live.
#[derive(Clone, Debug)]
pub struct Toolchain {
    /// The crate root (where `Cargo.toml` is).
    pub root: PathBuf,
    /// The `cargo` executable.
    pub cargo: PathBuf,
    /// The target directory.
    pub target_dir: PathBuf,
}

impl Toolchain {
    /// The tools for the crate at `root`: `cargo` from `$CARGO` (set when run by cargo) or the
    /// `PATH`, target directory from `$CARGO_TARGET_DIR` or `root/target`.
    pub fn new(root: &Path) -> Toolchain {
        let cargo = std::env::var_os("CARGO").map_or_else(|| PathBuf::from("cargo"), PathBuf::from);
        let target_dir =
            std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root.join("target"), PathBuf::from);
        Toolchain {
            root: root.to_path_buf(),
            cargo,
            target_dir,
        }
    }

    /// `cargo-zigbuild` and a zig for it: the project venv's (`.venv/bin`, installed from
    /// `requirements.txt` by `scripts/setup.sh`), else the `PATH`'s.
    fn zig_tools(&self) -> Option<(PathBuf, Option<PathBuf>)> {
        let venv = self.root.join(".venv/bin");
        let zigbuild = Some(venv.join("cargo-zigbuild"))
            .filter(|p| p.is_file())
            .or_else(|| find_on_path("cargo-zigbuild"))?;
        // cargo-zigbuild runs `zig`, else `python3 -m ziglang`; the venv's `python-zig` wrapper
        // is neither, so it is named explicitly
        let zig = Some(venv.join("python-zig")).filter(|p| p.is_file());
        if zig.is_none() && find_on_path("zig").is_none() {
            return None;
        }
        Some((zigbuild, zig))
    }

    /// Whether the Rust standard library for `target` is installed (`rustup target add`).
    fn has_rust_target(&self, target: &str) -> bool {
        let sysroot = Command::new("rustc")
            .args(["--print", "sysroot"])
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| PathBuf::from(String::from_utf8_lossy(&o.stdout).trim()));
        sysroot.is_some_and(|s| s.join("lib/rustlib").join(target).join("lib").is_dir())
    }

    /// The command that builds `platform`'s library, or what is missing for it. The crate's
    /// cdylib alone (`cargo rustc --lib --crate-type cdylib`), profile [`FMU_PROFILE`]; for
    /// Windows `--strip-all` is passed to the linker, because rustc's `strip = true` keeps the
    /// COFF symbol table there (0.6 MB).
    pub fn build_command(&self, platform: Platform) -> Result<Command, BuildError> {
        let missing = |what: String| BuildError::MissingToolchain {
            platform,
            missing: what,
        };
        if !self.has_rust_target(platform.rust_target()) {
            return Err(missing(format!(
                "the Rust target {t} is not installed (rustup target add {t})",
                t = platform.rust_target()
            )));
        }
        let mut cmd = match platform.linker() {
            Linker::Zig { .. } => {
                let (zigbuild, zig) = self.zig_tools().ok_or_else(|| {
                    missing(
                        "cargo-zigbuild and zig are not installed (PyPI packages cargo-zigbuild \
                         and ziglang, pinned in requirements.txt; scripts/setup.sh puts them \
                         into .venv)"
                            .to_string(),
                    )
                })?;
                let mut c = Command::new(zigbuild);
                if let Some(zig) = zig {
                    c.env("CARGO_ZIGBUILD_ZIG_PATH", zig);
                }
                c.env("CARGO", &self.cargo);
                c.arg("rustc");
                c
            }
            Linker::Gcc { program, package } => {
                if find_on_path(program).is_none() {
                    return Err(missing(format!(
                        "the linker {program} is not installed (Debian package {package})"
                    )));
                }
                let mut c = Command::new(&self.cargo);
                c.arg("rustc");
                c
            }
        };
        cmd.current_dir(&self.root)
            .args(["--lib", "--crate-type", "cdylib", "--profile"])
            .arg(FMU_PROFILE)
            .arg("--target")
            .arg(platform.cargo_target())
            .arg("--target-dir")
            .arg(&self.target_dir);
        if platform == Platform::X86_64Windows {
            cmd.args(["--", "-C", "link-arg=-Wl,--strip-all"]);
        }
        Ok(cmd)
    }

    /// Builds `platform`'s library and returns its path. Cargo's progress goes to stderr.
    pub fn build(&self, platform: Platform) -> Result<PathBuf, BuildError> {
        let mut cmd = self.build_command(platform)?;
        let shown = format!("{cmd:?}");
        let status = cmd.status().map_err(|e| BuildError::Failed {
            platform,
            command: shown.clone(),
            status: format!("cannot start: {e}"),
        })?;
        if !status.success() {
            return Err(BuildError::Failed {
                platform,
                command: shown,
                status: status.to_string(),
            });
        }
        Ok(platform.built_library(&self.target_dir))
    }
}

/// The first executable file named `name` in a directory of `$PATH`.
fn find_on_path(name: &str) -> Option<PathBuf> {
    std::env::split_paths(&std::env::var_os("PATH")?)
        .map(|d| d.join(name))
        .find(|p| p.is_file())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_fmi2_has_no_aarch64() {
        for p in Platform::ALL {
            assert_eq!(Platform::parse(p.name()), Ok(p));
            assert_eq!(Platform::parse(p.fmi3_dir()), Ok(p));
            assert_eq!(Platform::parse(p.rust_target()), Ok(p));
        }
        assert_eq!(Platform::Aarch64Linux.fmi2_entry("sstruct"), None);
        assert_eq!(
            Platform::X86_64Windows.fmi2_entry("sstruct").as_deref(),
            Some("binaries/win64/sstruct.dll")
        );
        assert_eq!(
            Platform::Aarch64Linux.fmi3_entry("sstruct"),
            "binaries/aarch64-linux/sstruct.so"
        );
        assert_eq!(
            Platform::parse_list("linux64,win64"),
            Ok(Platform::FMI2_DEFAULT.to_vec())
        );
        assert!(Platform::parse_list("linux64,linux64").is_err());
        assert!(Platform::parse("darwin64")
            .unwrap_err()
            .contains("known: linux64, win64"));
        assert_eq!(
            Platform::X86_64Linux.cargo_target(),
            "x86_64-unknown-linux-gnu.2.17"
        );
    }

    #[test]
    fn system_dlls_are_recognised_without_regard_to_case() {
        assert!(is_windows_system_dll("KERNEL32.dll"));
        assert!(is_windows_system_dll("api-ms-win-core-synch-l1-2-0.dll"));
        assert!(!is_windows_system_dll("libgcc_s_seh-1.dll"));
        assert!(!is_windows_system_dll("libwinpthread-1.dll"));
    }
}
