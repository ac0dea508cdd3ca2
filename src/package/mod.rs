//! Packaging: writes the `.fmu` archive (model description, binary, documentation, resources).
//!
//! Layout (FMI 2.0 §2.3), every path relative with `/` separators:
//! - `modelDescription.xml` — [`crate::description::model_description`]`(N)`;
//! - `binaries/linux64/sstruct.so`, `binaries/win64/sstruct.dll` — the crate's cdylib for each
//!   [`platform::Platform`], renamed to the `modelIdentifier` (importers look for exactly this
//!   name), each checked by [`check_binary`];
//! - `documentation/index.html` — [`documentation_html`]`(N)`, the variable list generated from
//!   the same table as the XML;
//! - `resources/sstruct.cfg` — [`resource_cfg`], from which the binary learns `N`, its GUID and
//!   its default substep (the [`Stamp`] computed here once).

mod bytes;
pub mod elf;
pub mod fmi3;
pub mod pe;
pub mod platform;

use crate::description::{self, LinksError, Stamp, MODEL_IDENTIFIER, RESOURCE_FILE};
use crate::model::params::Params;
use crate::variables::Table;
use platform::{Format, Platform};
use std::fmt;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;
use zip::CompressionMethod;

/// The 34 FMI 2.0 functions an FMU for Co-Simulation must export (25 common, 9 CS): importers
/// such as FMPy load every one by name, whatever the capability flags say.
pub const FMI2_CS_FUNCTIONS: [&str; 34] = [
    // common
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    // co-simulation
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// The 10 FMI 2.0 functions of Model Exchange, which the same binary exports
/// (`<ModelExchange>` beside `<CoSimulation>`).
pub const FMI2_ME_FUNCTIONS: [&str; 10] = [
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
];

/// Every FMI 2.0 function the binary exports: [`FMI2_CS_FUNCTIONS`], then
/// [`FMI2_ME_FUNCTIONS`].
pub fn fmi2_functions() -> impl Iterator<Item = &'static str> {
    FMI2_CS_FUNCTIONS.into_iter().chain(FMI2_ME_FUNCTIONS)
}

/// The system libraries a shipped Linux binary may need: [`platform::LINUX_SYSTEM_LIBRARIES`].
pub const ALLOWED_LIBRARIES: [&str; 7] = platform::LINUX_SYSTEM_LIBRARIES;

/// Path of the linux64 binary inside an FMI 2.0 archive.
pub fn binary_entry() -> String {
    format!("binaries/linux64/{MODEL_IDENTIFIER}.so")
}

/// Why an FMU could not be written.
#[derive(Debug)]
pub enum PackageError {
    /// The structure size is out of range.
    Links(LinksError),
    /// A file could not be read or written.
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: io::Error,
    },
    /// The library is not a shared library of its platform.
    NotALibrary {
        /// The platform it was given for.
        platform: Platform,
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        why: String,
    },
    /// The library needs a shared library (or DLL) that is not part of every system of its
    /// platform.
    UnexpectedDependencies {
        /// The platform.
        platform: Platform,
        /// The file.
        path: PathBuf,
        /// The libraries outside [`ALLOWED_LIBRARIES`] (Linux) or
        /// [`platform::WINDOWS_SYSTEM_DLLS`] (Windows).
        libraries: Vec<String>,
    },
    /// The Linux library needs a glibc newer than [`platform::GLIBC_FLOOR`].
    GlibcTooNew {
        /// The file.
        path: PathBuf,
        /// The newest `GLIBC_x.y` it needs.
        newest: (u32, u32),
    },
    /// The Windows library exports functions beyond the FMI and the C API.
    UnexpectedExports {
        /// The file.
        path: PathBuf,
        /// The exports that are neither one of [`fmi2_functions`] nor `sstruct_*`.
        exports: Vec<String>,
    },
    /// A platform cannot be packaged: FMI 2.0 has no directory for it, it is given twice, or
    /// its binary could not be built.
    Platform(String),
    /// The library does not export every FMI 2.0 function (Co-Simulation and Model Exchange).
    MissingFunctions {
        /// The file.
        path: PathBuf,
        /// The missing function names, in [`fmi2_functions`] order.
        missing: Vec<&'static str>,
    },
}

impl fmt::Display for PackageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PackageError::Links(e) => e.fmt(f),
            PackageError::Io { path, source } => write!(f, "{}: {source}", path.display()),
            PackageError::NotALibrary {
                platform,
                path,
                why,
            } => write!(
                f,
                "{} is not a {platform} shared library: {why}",
                path.display()
            ),
            PackageError::UnexpectedDependencies {
                platform,
                path,
                libraries,
            } => {
                let allowed = if platform.format() == Format::Pe {
                    platform::WINDOWS_SYSTEM_DLLS.join(", ") + ", api-ms-win-*.dll"
                } else {
                    ALLOWED_LIBRARIES.join(", ")
                };
                write!(
                    f,
                    "{} needs {}, which an importer's machine may not have (allowed: {allowed})",
                    path.display(),
                    libraries.join(", "),
                )
            }
            PackageError::GlibcTooNew { path, newest } => write!(
                f,
                "{} needs glibc {}.{} (symbol version GLIBC_{}.{}), newer than the floor {}.{} \
                 (manylinux2014): link it against glibc {}.{} (cargo zigbuild --target \
                 x86_64-unknown-linux-gnu.{}.{}), as sstruct-fmu does when it builds the binary",
                path.display(),
                newest.0,
                newest.1,
                newest.0,
                newest.1,
                platform::GLIBC_FLOOR.0,
                platform::GLIBC_FLOOR.1,
                platform::GLIBC_FLOOR.0,
                platform::GLIBC_FLOOR.1,
                platform::GLIBC_FLOOR.0,
                platform::GLIBC_FLOOR.1,
            ),
            PackageError::UnexpectedExports { path, exports } => write!(
                f,
                "{} exports {}, which are neither FMI 2.0 functions nor the sstruct_* C API",
                path.display(),
                exports.join(", ")
            ),
            PackageError::Platform(why) => f.write_str(why),
            PackageError::MissingFunctions { path, missing } => write!(
                f,
                "{} does not export {} of the {} FMI 2.0 functions an importer loads ({}); is \
                 it the sstruct cdylib built with the FMI layer?",
                path.display(),
                missing.len(),
                fmi2_functions().count(),
                missing.join(", ")
            ),
        }
    }
}

impl std::error::Error for PackageError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            PackageError::Io { source, .. } => Some(source),
            PackageError::Links(e) => Some(e),
            _ => None,
        }
    }
}

impl From<LinksError> for PackageError {
    fn from(e: LinksError) -> Self {
        PackageError::Links(e)
    }
}

/// What [`write_fmu`] wrote.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FmuSummary {
    /// Number of links.
    pub links: usize,
    /// The GUID in the model description.
    pub guid: String,
    /// The archive's entries, in order.
    pub entries: Vec<String>,
    /// Size of `modelDescription.xml` in bytes.
    pub description_bytes: usize,
    /// Size of the archive in bytes.
    pub fmu_bytes: u64,
    /// What the shipped linux64 binary needs at load time (empty if there is none).
    pub binary: elf::Dependencies,
    /// Every shipped binary: its platform, archive entry and what it needs.
    pub binaries: Vec<(Platform, String, BinaryInfo)>,
}

/// What a checked binary needs from the system at load time.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BinaryInfo {
    /// An ELF shared object: needed libraries and symbol versions.
    Elf(elf::Dependencies),
    /// A PE DLL: imported DLLs with their functions, and the exported names.
    Pe {
        /// The import table.
        imports: Vec<pe::Import>,
        /// The exported names, in table order.
        exports: Vec<String>,
    },
}

impl BinaryInfo {
    /// The libraries or DLLs it needs, in order.
    pub fn libraries(&self) -> Vec<String> {
        match self {
            BinaryInfo::Elf(d) => d.libraries.clone(),
            BinaryInfo::Pe { imports, .. } => imports.iter().map(|i| i.dll.clone()).collect(),
        }
    }
}

/// The [`fmi2_functions`] missing from `exported`, or an error naming them.
fn check_fmi_exports(path: &Path, exported: &[String]) -> Result<(), PackageError> {
    let exported: std::collections::HashSet<&str> = exported.iter().map(String::as_str).collect();
    let missing: Vec<&'static str> = fmi2_functions().filter(|f| !exported.contains(f)).collect();
    if missing.is_empty() {
        Ok(())
    } else {
        Err(PackageError::MissingFunctions {
            path: path.to_path_buf(),
            missing,
        })
    }
}

/// Checks that `bytes` (read from `path`) are an x86-64 ELF shared library that exports every
/// function of [`fmi2_functions`], needs no library outside [`ALLOWED_LIBRARIES`] and no
/// glibc newer than [`platform::GLIBC_FLOOR`]: [`check_binary`] for linux64.
pub fn check_library(path: &Path, bytes: &[u8]) -> Result<elf::Dependencies, PackageError> {
    match check_binary(Platform::X86_64Linux, path, bytes)? {
        BinaryInfo::Elf(d) => Ok(d),
        BinaryInfo::Pe { .. } => unreachable!("linux64 binaries are ELF"),
    }
}

/// Checks that `bytes` (read from `path`) are a shared library of `platform` that an importer
/// there can load: the right format and machine, every function of [`fmi2_functions`]
/// exported, only system libraries needed — for Linux [`ALLOWED_LIBRARIES`] and glibc at most
/// [`platform::GLIBC_FLOOR`]; for Windows [`platform::is_windows_system_dll`] DLLs and no export
/// beyond the FMI functions and the `sstruct_*` C API. Returns what it needs.
pub fn check_binary(
    platform: Platform,
    path: &Path,
    bytes: &[u8],
) -> Result<BinaryInfo, PackageError> {
    check_binary_with(platform, path, bytes, true)
}

/// [`check_binary`], with the glibc floor checked only if `glibc_floor`.
fn check_binary_with(
    platform: Platform,
    path: &Path,
    bytes: &[u8],
    glibc_floor: bool,
) -> Result<BinaryInfo, PackageError> {
    let not_a_library = |why: String| PackageError::NotALibrary {
        platform,
        path: path.to_path_buf(),
        why,
    };
    let unexpected_dependencies = |libraries: Vec<String>| PackageError::UnexpectedDependencies {
        platform,
        path: path.to_path_buf(),
        libraries,
    };
    match platform.format() {
        Format::Elf { machine } => {
            let found = elf::machine(bytes).map_err(|e| not_a_library(e.0))?;
            if found != machine {
                return Err(not_a_library(format!(
                    "built for ELF machine {found}, not {machine} ({})",
                    platform.rust_target()
                )));
            }
            let exported = elf::exported_functions(bytes).map_err(|e| not_a_library(e.0))?;
            check_fmi_exports(path, &exported)?;
            let deps = elf::dependencies(bytes).map_err(|e| not_a_library(e.0))?;
            let unexpected: Vec<String> = deps
                .libraries
                .iter()
                .filter(|l| !ALLOWED_LIBRARIES.contains(&l.as_str()))
                .cloned()
                .collect();
            if !unexpected.is_empty() {
                return Err(unexpected_dependencies(unexpected));
            }
            if let Some(newest) = deps
                .min_glibc()
                .filter(|&v| glibc_floor && v > platform::GLIBC_FLOOR)
            {
                return Err(PackageError::GlibcTooNew {
                    path: path.to_path_buf(),
                    newest,
                });
            }
            Ok(BinaryInfo::Elf(deps))
        }
        Format::Pe => {
            let (exports, _) = pe::exported_functions(bytes).map_err(|e| not_a_library(e.0))?;
            check_fmi_exports(path, &exports)?;
            let extra: Vec<String> = exports
                .iter()
                .filter(|e| {
                    !fmi2_functions().any(|f| f == e.as_str())
                        && !fmi3::FMI3_FUNCTIONS.contains(&e.as_str())
                        && !e.starts_with("sstruct_")
                })
                .cloned()
                .collect();
            if !extra.is_empty() {
                return Err(PackageError::UnexpectedExports {
                    path: path.to_path_buf(),
                    exports: extra,
                });
            }
            let imports = pe::imports(bytes).map_err(|e| not_a_library(e.0))?;
            let unexpected: Vec<String> = imports
                .iter()
                .filter(|i| !platform::is_windows_system_dll(&i.dll))
                .map(|i| i.dll.clone())
                .collect();
            if !unexpected.is_empty() {
                return Err(unexpected_dependencies(unexpected));
            }
            Ok(BinaryInfo::Pe { imports, exports })
        }
    }
}

/// RK4 stability limit `(h_stable, h_int)` in s of the beam with its default parameters for `n`
/// links, and the default substep; the FMU refuses to initialise while `h_int > h_stable`.
pub fn default_step(n: usize) -> Option<(f64, f64)> {
    let p = Params::defaults(n);
    let chain = crate::model::chain::Chain::new(&p).ok()?;
    Some((
        crate::model::stability::rk4_stability_limit(&chain),
        p.h_int,
    ))
}

/// Contents of `resources/sstruct.cfg` for the FMU stamped `stamp`: `links = N`, then the GUID,
/// the build id and the defaults' substep computed at packaging (read back by
/// `fmi2::resource::parse`; `h_int` in Rust's shortest round-trip form, so it parses back exactly).
pub fn resource_cfg(stamp: &Stamp) -> String {
    format!(
        "links = {}\n\
         # computed when this FMU was packaged, so that fmi2Instantiate need not hash the\n\
         # model description or rerun the stability analysis: do not edit\n\
         guid = {}\n\
         build = {}\n\
         h_int = {:?}\n",
        stamp.links, stamp.guid, stamp.build, stamp.h_int
    )
}

/// Escapes text for HTML.
fn html(s: &str) -> String {
    quick_xml::escape::escape(s).into_owned()
}

/// `documentation/index.html` for `n` links: the model, its sign conventions, the joint
/// numbering, and a table of every variable generated from the same table as the XML.
pub fn documentation_html(n: usize) -> String {
    documentation(n, &description::guid(n), None)
}

/// The shipped binaries: platform, archive entry, what it needs.
type Shipped = [(Platform, String, BinaryInfo)];

/// The documentation, with a section on the shipped binaries when they are known.
fn documentation(n: usize, guid: &str, binaries: Option<&Shipped>) -> String {
    let table = Table::new(n);
    let defaults = Params::defaults(n);
    let mut s = String::with_capacity(2048 + 260 * table.len());
    let version = env!("CARGO_PKG_VERSION");
    s.push_str(&format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>sstruct {version}: preloaded {n}-link S-structure (FMI 2.0 Co-Simulation)</title>
{DOC_STYLE}
</head>
<body>
<h1>sstruct {version}: preloaded {n}-link S-structure</h1>
<p>{summary}</p>
<p>FMI 2.0 Co-Simulation, <code>modelIdentifier="{MODEL_IDENTIFIER}"</code>, N = {n} links,
GUID <code>{guid}</code>, {count} variables. The structure size N is fixed when the FMU is packaged
(<code>resources/{RESOURCE_FILE}</code>); package another size with
<code>cargo run --release --bin sstruct-fmu -- --links N --out PATH</code>.</p>

<h2>Model</h2>
<p>N rigid links of length <code>l</code>, mass <code>m</code> and inertia <code>J</code> in series,
joined by N&#8722;1 preloaded joints with the torque law (Eq. 1, corrected)
<code>M_i(&#945;) = (2 M0_i/&#960;) atan(f_i &#945;) + k_i &#945;</code> and viscous damping
<code>c0</code>. The left end sits on two ground springs (Eq. 15): <code>k_gnd_l</code> on its height
<code>y_l</code>, <code>k_gnd_r</code> on the first link's angle. Gravity <code>g</code> acts in &#8722;y on
every barycenter. Small-angle kinematics (Eq. 6, 12); horizontal motion is neglected. The equation
of motion is Eq. 13, integrated with fixed-step RK4: every communication step H is split into
<code>ceil(H/h_int)</code> equal substeps and lands exactly on the communication point; inputs are
held over the step. By default the beam starts at its static equilibrium under gravity and the
start values of the inputs (<code>init_static = true</code>). An optional built-in impactor
(<code>impactor = true</code>, Eq. 14) drops the mass <code>m_d</code> on a pull-only cable from the
tip, the paper's test rig.</p>

<h2>Sign conventions</h2>
<ul>
<li>y points up; heights and vertical velocities are positive upwards.</li>
<li>All angles (<code>theta[k]</code>, <code>alpha[i]</code>, <code>theta_tip</code>) are positive
counter-clockwise; <code>alpha[i] = theta[i+1] &#8722; theta[i]</code>.</li>
<li>Input <code>T_r &gt; 0</code> pushes the tip <b>down</b> (&#8722;y): its potential is
<code>+T_r y_tip</code> (paper Eq. 4).</li>
<li>Input <code>M_r &gt; 0</code> turns the last link <b>clockwise</b>: its potential is
<code>+M_r theta_tip</code> (paper Eq. 4).</li>
<li>Joint torque <code>M[i]</code> has the sign of <code>alpha[i]</code>; the cable force
<code>F_d &#8805; 0</code> pulls the tip down.</li>
<li>SI units throughout; angles are displayed in degrees (<code>displayUnit="deg"</code>).</li>
</ul>

<h2>Joint numbering</h2>
<p>Link 1 is at the grounded (left) end, link N carries the free tip. Joint i sits between link i
and link i+1, so joint 1 is at the clamp. The paper's Table 1 numbers its joints from the free
end; in this FMU's order the default preloads of the 6-link prototype are therefore
<code>M0 = (2.72, 1.91, 1.32, 0.80, 0.39) N m</code>: with this numbering every joint yields at about
the same tip load (&#8776; 3 N), the paper's &#8776; 1.5 % small-angle error and its
<code>&#945; &lt; 0.2 rad</code> bound hold, and the impactor's cable goes slack over the interval the
paper singles out (t = 0.65&#8211;0.85 s). For N &#8800; 6 the default preloads follow the same design
rule: every joint yields at the tip load T* = 2.977 N, gravity included.</p>

<h2>Numerics</h2>
<p>{numerics}</p>

{binary}<h2>Variables</h2>
<table>
<tr><th>name</th><th>value reference</th><th>type</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>description</th></tr>
"#,
        summary = html(&description::model_summary(n)),
        binary = binaries.map_or(String::new(), binary_section),
        numerics = numerics(n),
        count = table.len(),
    ));
    for v in table.iter() {
        let f = v.family;
        let start = description::start_attribute(&v, &defaults).unwrap_or_default();
        s.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            html(&v.name()),
            v.vr,
            description::type_name(f.ty),
            description::causality_name(f.causality),
            description::family_variability_name(f),
            html(f.unit.map_or("", |u| u.name())),
            html(&start),
            html(&v.description()),
        ));
    }
    s.push_str("</table>\n</body>\n</html>\n");
    s
}

/// The documentation's paragraph on the step size for the default parameters.
fn numerics(n: usize) -> String {
    match default_step(n) {
        Some((h_stable, h_int)) => {
            let chosen = if h_int < 1e-5 {
                "lowered from the paper's 1e-5 s because the design-rule preloads, and with them \
                 the joints' stiffness, grow with N"
            } else {
                "the paper's step"
            };
            format!(
                "With the default parameters the RK4 stability limit of the stiffest mode is \
                 <code>h_stable = {h_stable:.3e} s</code>; the default substep \
                 <code>h_int = {h_int:e} s</code> ({chosen}) is below it. Stiffer joints (larger \
                 <code>M0</code> or <code>f</code>) lower the limit: initialisation refuses an \
                 <code>h_int</code> above it and names the limit."
            )
        }
        None => "The default parameters are invalid for this N.".to_string(),
    }
}

/// The documentation's section on the shipped binaries: platform, needed libraries, minimum
/// glibc or Windows version.
fn binary_section(binaries: &Shipped) -> String {
    let mut s = String::from("<h2>Binary</h2>\n<ul>\n");
    for (platform, entry, info) in binaries {
        let libraries = info.libraries();
        let needs = if libraries.is_empty() {
            "no shared library".to_string()
        } else {
            format!("only <code>{}</code>", html(&libraries.join(", ")))
        };
        let (what, floor) = match (platform, info) {
            (Platform::X86_64Windows, _) => ("x86-64 Windows", "Windows 10 or newer".to_string()),
            (p, BinaryInfo::Elf(d)) => (
                if *p == Platform::Aarch64Linux {
                    "64-bit ARM Linux"
                } else {
                    "x86-64 Linux"
                },
                d.min_glibc().map_or("any glibc".to_string(), |(a, b)| {
                    format!("glibc {a}.{b} or newer")
                }),
            ),
            (_, BinaryInfo::Pe { .. }) => ("Windows", "Windows 10 or newer".to_string()),
        };
        s.push_str(&format!(
            "<li><code>{entry}</code>: {what} (FMI platform <code>{platform}</code>); it needs \
             {needs}; {floor}.</li>\n"
        ));
    }
    s.push_str("</ul>\n\n");
    s
}

/// Writes a development FMU for `n` links to `out_path`, shipping the shared library `lib_path`
/// (e.g. the `libsstruct.so` of `cargo build`) as its only binary `binaries/linux64/sstruct.so`:
/// [`write_fmu_platforms`] with the one platform linux64 and without the glibc floor, so that
/// tests can package the library they just built, which runs on this machine. What ships
/// (`sstruct-fmu`) goes through [`write_fmu_platforms`], floor included.
pub fn write_fmu(n: usize, lib_path: &Path, out_path: &Path) -> Result<FmuSummary, PackageError> {
    write(n, &[(Platform::X86_64Linux, lib_path)], out_path, false)
}

/// Writes the FMI 2.0 FMU for `n` links to `out_path`, shipping each `(platform, library)` as
/// `binaries/<fmi2_dir>/sstruct.<so|dll>`, in the order given. Checks `n` first (before reading
/// anything), then the platforms (each once, each with an FMI 2.0 directory), then each library
/// with [`check_binary`]. Writes a temporary file beside `out_path` and renames it, so a failed
/// run never leaves a half-written FMU. Creates the parent directory if needed.
pub fn write_fmu_platforms(
    n: usize,
    libraries: &[(Platform, &Path)],
    out_path: &Path,
) -> Result<FmuSummary, PackageError> {
    write(n, libraries, out_path, true)
}

/// [`write_fmu_platforms`], with the glibc floor checked only if `glibc_floor`.
fn write(
    n: usize,
    libraries: &[(Platform, &Path)],
    out_path: &Path,
    glibc_floor: bool,
) -> Result<FmuSummary, PackageError> {
    let n = description::check_fmu_links(n as u64)?;
    let io_err = |path: &Path| {
        let path = path.to_path_buf();
        move |source| PackageError::Io { path, source }
    };
    if libraries.is_empty() {
        return Err(PackageError::Platform(
            "no platform to package: an FMU needs at least one binary".into(),
        ));
    }
    let mut shipped = Vec::with_capacity(libraries.len());
    let mut bytes = Vec::with_capacity(libraries.len());
    for (k, &(platform, lib_path)) in libraries.iter().enumerate() {
        if libraries[..k].iter().any(|(p, _)| *p == platform) {
            return Err(PackageError::Platform(format!(
                "platform {platform} is given twice"
            )));
        }
        let entry = platform.fmi2_entry(MODEL_IDENTIFIER).ok_or_else(|| {
            PackageError::Platform(format!(
                "FMI 2.0 has no binaries/ directory for {platform} (only FMI 3.0 names it)"
            ))
        })?;
        let lib = std::fs::read(lib_path).map_err(io_err(lib_path))?;
        let info = check_binary_with(platform, lib_path, &lib, glibc_floor)?;
        shipped.push((platform, entry, info));
        bytes.push(lib);
    }
    let linux64 = shipped
        .iter()
        .find_map(|(p, _, info)| match (p, info) {
            (Platform::X86_64Linux, BinaryInfo::Elf(d)) => Some(d.clone()),
            _ => None,
        })
        .unwrap_or_default();

    let stamp = Stamp::compute(n);
    let xml = description::model_description_with_guid(n, &stamp.guid);
    let guid = stamp.guid.clone();
    let docs = documentation(n, &guid, Some(&shipped));
    let cfg = resource_cfg(&stamp);
    let mut files: Vec<(String, &[u8], u32)> =
        vec![("modelDescription.xml".into(), xml.as_bytes(), 0o644)];
    for ((_, entry, _), lib) in shipped.iter().zip(&bytes) {
        files.push((entry.clone(), lib, 0o755));
    }
    files.push(("documentation/index.html".into(), docs.as_bytes(), 0o644));
    files.push((format!("resources/{RESOURCE_FILE}"), cfg.as_bytes(), 0o644));
    let fmu_bytes = write_fmu_zip(out_path, &files)?;
    Ok(FmuSummary {
        links: n,
        guid,
        entries: files.iter().map(|(name, _, _)| name.clone()).collect(),
        description_bytes: xml.len(),
        fmu_bytes,
        binary: linux64,
        binaries: shipped,
    })
}

/// The stylesheet of the FMUs' `documentation/index.html`, FMI 2.0's and FMI 3.0's.
pub(crate) const DOC_STYLE: &str = "<style>
body { font-family: sans-serif; max-width: 70em; margin: 1em auto; padding: 0 1em; }
table { border-collapse: collapse; font-size: 0.9em; }
td, th { border: 1px solid #ccc; padding: 0.2em 0.5em; text-align: left; vertical-align: top; }
code { background: #f4f4f4; }
</style>";

/// Writes the FMU archive `files` (`(entry name, bytes, unix mode)`, deflated) to `out_path`,
/// creating its directory: first to a temporary file beside it, renamed into place when
/// complete and removed on failure, so a failed build never leaves a truncated `.fmu`. Returns
/// the archive's size (bytes).
pub(crate) fn write_fmu_zip(
    out_path: &Path,
    files: &[(String, &[u8], u32)],
) -> Result<u64, PackageError> {
    let io_err = |path: &Path| {
        let path = path.to_path_buf();
        move |source| PackageError::Io { path, source }
    };
    if let Some(dir) = out_path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    }
    let tmp = out_path.with_extension("fmu.partial");
    let zip_err = |e: zip::result::ZipError| PackageError::Io {
        path: tmp.clone(),
        source: io::Error::other(e),
    };
    let result = (|| -> Result<u64, PackageError> {
        let file = std::fs::File::create(&tmp).map_err(io_err(&tmp))?;
        let mut zip = zip::ZipWriter::new(io::BufWriter::new(file));
        for (name, data, mode) in files {
            debug_assert!(!name.contains('\\') && !name.starts_with(['/', '.']));
            let options = SimpleFileOptions::default()
                .compression_method(CompressionMethod::Deflated)
                .unix_permissions(*mode);
            zip.start_file(name.as_str(), options).map_err(zip_err)?;
            zip.write_all(data).map_err(io_err(&tmp))?;
        }
        let mut w = zip.finish().map_err(zip_err)?;
        w.flush().map_err(io_err(&tmp))?;
        drop(w);
        std::fs::rename(&tmp, out_path).map_err(io_err(out_path))?;
        Ok(std::fs::metadata(out_path).map_err(io_err(out_path))?.len())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
