//! The model description of an FMU for `N` links, generated from the variable table, and its
//! GUID (a hash of the description). Owned by the packaging work; the FMI layer calls [`guid`]
//! at `fmi2Instantiate` to check that the binary and the XML it was shipped with agree.

/// Largest `N` an FMU can be packaged for (the XML grows as 11 N variables).
pub const MAX_FMU_LINKS: usize = 10_000;

/// File under the FMU's `resources/` that tells the binary its structure size, one line
/// `links = N`.
pub const RESOURCE_FILE: &str = "sstruct.cfg";

/// GUID of the FMU for `n` links: a hash of its generated model description.
pub fn guid(n: usize) -> String {
    // Placeholder until the generator lands: unique per N, so the FMI layer can be built on it.
    format!("{{sstruct-{n:08}-0000-0000-000000000000}}")
}
