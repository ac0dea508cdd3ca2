//! Packaging of the FMI 3.0 FMU, `fmu/sstruct-fmi3.fmu` (FMI 3.0 §2.5), every path relative with
//! `/` separators:
//! - `modelDescription.xml` — [`crate::description3::model_description`], one for every `N`;
//! - `binaries/<platform>/sstruct.<so|dll>` — the same cdylib as the FMI 2.0 FMU's (it exports
//!   both function sets), once per platform (`x86_64-linux`, `x86_64-windows`, `aarch64-linux`);
//! - `documentation/index.html` — the FMI 3.0 variables, generated from the same table.
//!
//! No `resources/`: `N` is a structural parameter, set by the importer, not read from a file.

use super::platform::{Format, Platform};
use super::{check_binary, elf, pe, write_fmu_zip, BinaryInfo, PackageError, DOC_STYLE};
use crate::description::MODEL_IDENTIFIER;
use crate::description3;
use crate::variables3 as v3;
use std::io;
use std::path::Path;

/// The 75 functions of the official `fmi3Functions.h`, in its order: importers such as FMPy
/// load every one by name (the binary exports them all; those not offered answer with an error).
pub const FMI3_FUNCTIONS: [&str; 75] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];

/// What [`write_fmu3`] wrote.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Fmu3Summary {
    /// The instantiation token.
    pub token: String,
    /// The archive's entries, in order.
    pub entries: Vec<String>,
    /// Size of `modelDescription.xml` in bytes.
    pub description_bytes: usize,
    /// Size of the archive in bytes.
    pub fmu_bytes: u64,
    /// Per platform: its archive entry and what the binary needs.
    pub binaries: Vec<(Platform, String, BinaryInfo)>,
}

/// The functions of [`FMI3_FUNCTIONS`] that the library `bytes` of `platform` does not export.
pub fn missing_fmi3_functions(
    platform: Platform,
    bytes: &[u8],
) -> Result<Vec<&'static str>, String> {
    let exported = match platform.format() {
        Format::Elf { .. } => elf::exported_functions(bytes).map_err(|e| e.0)?,
        Format::Pe => pe::exported_functions(bytes).map_err(|e| e.0)?.0,
    };
    let exported: std::collections::HashSet<&str> = exported.iter().map(String::as_str).collect();
    Ok(FMI3_FUNCTIONS
        .iter()
        .copied()
        .filter(|f| !exported.contains(f))
        .collect())
}

/// Escapes text for HTML.
fn html(s: &str) -> String {
    quick_xml::escape::escape(s).into_owned()
}

/// `documentation/index.html`: how to choose `N`, and every FMI 3.0 variable.
pub fn documentation_html(platforms: &[&str]) -> String {
    let version = env!("CARGO_PKG_VERSION");
    let mut s = format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>sstruct {version}: preloaded N-link S-structure (FMI 3.0 Co-Simulation)</title>
{DOC_STYLE}
</head>
<body>
<h1>sstruct {version}: preloaded N-link S-structure (FMI 3.0)</h1>
<p>{summary}</p>
<p>FMI 3.0 Co-Simulation, <code>modelIdentifier="{MODEL_IDENTIFIER}"</code>, instantiation token
<code>{token}</code>, binaries for {platforms}.</p>
<h2>Choosing N</h2>
<p>After <code>fmi3InstantiateCoSimulation</code>, call <code>fmi3EnterConfigurationMode</code>, set
the structural parameter <code>N</code> (vr 1) with <code>fmi3SetUInt64</code>, and call
<code>fmi3ExitConfigurationMode</code>. Every array then has its new length (<code>N</code> per link,
<code>N_joints = N &#8722; 1</code> per joint) and the defaults for that N; then set parameters, enter
and exit Initialization Mode and step as usual. Without Configuration Mode, N = 6 (the paper's
prototype, Table 1). The same physics as the FMI 2.0 FMU packaged for that N, bit for bit.</p>
<h2>Variables</h2>
<table>
<tr><th>name</th><th>value reference</th><th>type</th><th>causality</th><th>variability</th><th>unit</th><th>size</th><th>start (N = 6)</th><th>description</th></tr>
"#,
        summary = html(&description3::model_summary()),
        token = description3::token(),
        platforms = html(&platforms.join(", ")),
    );
    for v in v3::all() {
        let size = v.size_formula();
        s.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            html(v.name()),
            v.vr,
            v.ty().name(),
            v.causality(),
            v.variability(),
            html(v.family().and_then(|f| f.unit).map_or("", |u| u.name())),
            size,
            html(&description3::start_attribute(&v).unwrap_or_default()),
            html(&v.description()),
        ));
    }
    s.push_str("</table>\n</body>\n</html>\n");
    s
}

/// Writes the FMI 3.0 FMU to `out_path` with one library per platform (at least one), each
/// checked as for the FMI 2.0 FMU ([`check_binary`]: format, machine, system libraries only,
/// glibc floor) and to export every FMI 3.0 function. Writes a temporary file beside `out_path`
/// and renames it, so a failed run never leaves a half-written FMU.
pub fn write_fmu3(
    binaries: &[(Platform, &Path)],
    out_path: &Path,
) -> Result<Fmu3Summary, PackageError> {
    let io_err = |path: &Path| {
        let path = path.to_path_buf();
        move |source| PackageError::Io { path, source }
    };
    if binaries.is_empty() {
        return Err(PackageError::Io {
            path: out_path.to_path_buf(),
            source: io::Error::other("an FMU needs at least one binary"),
        });
    }
    let mut libs = Vec::with_capacity(binaries.len());
    let mut shipped = Vec::with_capacity(binaries.len());
    for &(platform, path) in binaries {
        let bytes = std::fs::read(path).map_err(io_err(path))?;
        let info = check_binary(platform, path, &bytes)?;
        let not_a_library = |why: String| PackageError::NotALibrary {
            platform,
            path: path.to_path_buf(),
            why,
        };
        let missing = missing_fmi3_functions(platform, &bytes).map_err(not_a_library)?;
        if !missing.is_empty() {
            return Err(not_a_library(format!(
                "it does not export {} of the {} FMI 3.0 functions ({})",
                missing.len(),
                FMI3_FUNCTIONS.len(),
                missing.join(", ")
            )));
        }
        shipped.push((platform, platform.fmi3_entry(MODEL_IDENTIFIER), info));
        libs.push(bytes);
    }
    let xml = description3::model_description();
    let platforms: Vec<&str> = binaries.iter().map(|(p, _)| p.fmi3_dir()).collect();
    let docs = documentation_html(&platforms);
    let mut files: Vec<(String, &[u8], u32)> =
        vec![("modelDescription.xml".into(), xml.as_bytes(), 0o644)];
    for ((_, entry, _), lib) in shipped.iter().zip(&libs) {
        files.push((entry.clone(), lib, 0o755));
    }
    files.push(("documentation/index.html".into(), docs.as_bytes(), 0o644));
    let fmu_bytes = write_fmu_zip(out_path, &files)?;
    Ok(Fmu3Summary {
        token: description3::token(),
        entries: files.iter().map(|(name, _, _)| name.clone()).collect(),
        description_bytes: xml.len(),
        fmu_bytes,
        binaries: shipped,
    })
}
