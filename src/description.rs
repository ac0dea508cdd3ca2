//! The model description of an FMU for `N` links, generated from the variable table, and its
//! GUID (a hash of the description). The packager hashes the description once and records the
//! GUID in the FMU's resources with a [`Stamp`]; at `fmi2Instantiate` the FMI layer checks that the
//! stamp is its own build's ([`build_id`]) and that the importer's GUID is the stamp's, so the
//! binary and the XML it was shipped with agree (resources without a stamp: [`guid`] is hashed).
//!
//! Everything in the XML comes from [`crate::variables`]: the variables, their units (and so
//! `UnitDefinitions` and `TypeDefinitions`), their start values and which outputs have direct
//! feedthrough (and so `ModelStructure`). The output is deterministic: no date, no host name, no
//! hash-map order, so the same `N` always gives the same bytes and the same GUID.

use crate::integrate::exchange::event_indicator_count;
use crate::log_categories::{Category, FmiVersion};
use crate::model::params::{Kinematics, Params};
use crate::variables::{
    derivative_index, derivative_of, state_dependencies, Causality, Family, Initial, Table, Unit,
    Var, VarType, Variability, Variable,
};
use quick_xml::events::{BytesDecl, Event};
use quick_xml::Writer;
use std::collections::BTreeSet;
use std::fmt;
use std::io::{self, Write};

/// Largest `N` an FMU can be packaged for (the XML has about 15 N variables; dependency lists
/// are bounded by [`MAX_LISTED_DEPENDENCIES`], so it grows as N).
pub const MAX_FMU_LINKS: usize = 10_000;

/// Smallest `N` an FMU can be packaged for (one preloaded joint).
pub const MIN_FMU_LINKS: usize = 2;

/// File under the FMU's `resources/` that tells the binary its structure size, one line
/// `links = N`.
pub const RESOURCE_FILE: &str = "sstruct.cfg";

/// The FMU's `modelIdentifier`: the binary is `binaries/<platform>/sstruct.so`.
pub const MODEL_IDENTIFIER: &str = "sstruct";

/// `DefaultExperiment` `(startTime, stopTime, stepSize)` in s.
pub const DEFAULT_EXPERIMENT: (f64, f64, f64) = (0.0, 1.0, 1e-3);

/// Why an FMU cannot be made for a structure size.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LinksError {
    /// Fewer than [`MIN_FMU_LINKS`] links.
    TooFew(u64),
    /// More than [`MAX_FMU_LINKS`] links.
    TooMany(u64),
}

impl fmt::Display for LinksError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LinksError::TooFew(n) => write!(
                f,
                "N = {n} links is too few: the beam needs at least {MIN_FMU_LINKS} links (one joint)"
            ),
            LinksError::TooMany(n) => write!(
                f,
                "N = {n} links is too many: an FMU is packaged for at most {MAX_FMU_LINKS} links \
                 (its modelDescription.xml has about 15 N variables)"
            ),
        }
    }
}

impl std::error::Error for LinksError {}

/// Checks that an FMU can be made for `n` links, `MIN_FMU_LINKS ≤ n ≤ MAX_FMU_LINKS`, before
/// anything is allocated for it.
pub fn check_fmu_links(n: u64) -> Result<usize, LinksError> {
    if n < MIN_FMU_LINKS as u64 {
        Err(LinksError::TooFew(n))
    } else if n > MAX_FMU_LINKS as u64 {
        Err(LinksError::TooMany(n))
    } else {
        Ok(n as usize)
    }
}

/// The `modelDescription.xml` of the FMU for `n` links (UTF-8, two-space indent), carrying
/// `guid(n)`. Panics if `n < 2` (call [`check_fmu_links`] first).
pub fn model_description(n: usize) -> String {
    model_description_with_guid(n, &guid(n))
}

/// [`model_description`] with its GUID already computed (`guid` must be [`guid`]`(n)`: the
/// packager hashes once for the XML and the resources).
pub fn model_description_with_guid(n: usize, guid: &str) -> String {
    let bytes =
        write_description(n, Some(guid), Vec::new()).expect("writing into a Vec cannot fail");
    String::from_utf8(bytes).expect("quick-xml writes UTF-8 from &str")
}

/// GUID of the FMU for `n` links: the FNV-1a 128-bit hash of its model description generated
/// without the `guid` attribute, formatted `{8-4-4-4-12}` in lower-case hex. Streams the XML
/// into the hasher, so it allocates only per variable, never the whole document. Panics if
/// `n < 2`.
pub fn guid(n: usize) -> String {
    let hasher = write_description(n, None, Fnv1a128::new()).expect("hashing cannot fail");
    format_guid(hasher.finish())
}

/// This build's identity: [`guid`] of its [`MIN_FMU_LINKS`]-link description, hashed once per
/// process (≈ 0.1 ms). Everything the generator writes for every `N` (variables, units, names,
/// descriptions, the crate version in `generationTool`) enters it, so two builds whose FMUs
/// could differ have different build ids. The packager records it in the resources beside the
/// GUID ([`Stamp`]), so that the binary can tell its own resources from another build's
/// without hashing an `N`-sized description.
pub fn build_id() -> &'static str {
    // the bytes inline in the static, not a heap `String`: a heap block there would leak each
    // time an importer unloads the library
    static ID: std::sync::OnceLock<[u8; 38]> = std::sync::OnceLock::new();
    let id = ID.get_or_init(|| {
        let g = guid(MIN_FMU_LINKS);
        let mut bytes = [0u8; 38];
        bytes.copy_from_slice(g.as_bytes());
        bytes
    });
    std::str::from_utf8(id).expect("a GUID is ASCII")
}

/// What the packager computes once for an FMU of `links` links and keeps in
/// `resources/sstruct.cfg`, so that instantiation costs no `N`-sized work: the GUID (FMI 2.0
/// `guid`, the FMI 3.0 `instantiationToken`), the packaging build's [`build_id`], and the
/// default substep of [`Params::defaults`] (its stability analysis is O(N) power iterations).
#[derive(Clone, Debug, PartialEq)]
pub struct Stamp {
    /// Number of links `N`.
    pub links: usize,
    /// [`guid`]`(links)`, the hash of the description shipped with the FMU.
    pub guid: String,
    /// [`build_id`] of the build that packaged the FMU.
    pub build: String,
    /// `Params::defaults(links).h_int` (s).
    pub h_int: f64,
}

impl Stamp {
    /// Computes the stamp for `n` links (hashes the whole description: packaging time only).
    /// Panics if `n < 2`.
    pub fn compute(n: usize) -> Stamp {
        Stamp {
            links: n,
            guid: guid(n),
            build: build_id().to_string(),
            h_int: Params::defaults(n).h_int,
        }
    }

    /// Checks that the stamp was written by this build; the error says why not.
    pub fn check_build(&self) -> Result<(), String> {
        if self.build == build_id() {
            Ok(())
        } else {
            Err(format!(
                "the FMU's resources were packaged by another build (build id '{}', this \
                 binary's is '{}'): the resources and the binary come from different builds",
                self.build,
                build_id()
            ))
        }
    }

    /// The defaults of the FMU's `N` with the recorded substep (bit for bit
    /// `Params::defaults(links)` when the stamp is this build's own).
    pub fn defaults(&self) -> Params {
        Params::defaults_at_step(self.links, self.h_int)
    }
}

/// Formats 128 bits as `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`, the GUID form of a hash.
pub fn format_guid(h: u128) -> String {
    let x = format!("{h:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &x[0..8],
        &x[8..12],
        &x[12..16],
        &x[16..20],
        &x[20..32]
    )
}

/// The 128-bit FNV-1a hash (Fowler–Noll–Vo, IETF draft-eastlake-fnv), as an [`io::Write`] sink
/// so documents can be hashed while they are written.
#[derive(Clone, Copy, Debug)]
pub struct Fnv1a128 {
    state: u128,
}

impl Fnv1a128 {
    /// FNV-128 offset basis.
    const OFFSET: u128 = 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d;
    /// FNV-128 prime, 2^88 + 2^8 + 0x3b.
    const PRIME: u128 = 0x0000_0000_0100_0000_0000_0000_0000_013b;

    /// A hasher in its initial state.
    pub fn new() -> Self {
        Fnv1a128 {
            state: Self::OFFSET,
        }
    }

    /// Feeds bytes: `h = (h XOR byte) × prime` for each.
    pub fn update(&mut self, bytes: &[u8]) {
        let mut h = self.state;
        for &b in bytes {
            h ^= u128::from(b);
            h = h.wrapping_mul(Self::PRIME);
        }
        self.state = h;
    }

    /// The hash of everything fed so far.
    pub fn finish(&self) -> u128 {
        self.state
    }
}

impl Default for Fnv1a128 {
    fn default() -> Self {
        Self::new()
    }
}

impl Write for Fnv1a128 {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.update(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// FMI spelling of a causality.
pub fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Independent => "independent",
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    }
}

/// FMI spelling of a variability.
pub fn variability_name(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Continuous => "continuous",
    }
}

/// FMI 2.0 spelling of a family's variability: as [`variability_name`], except that a
/// non-Real `continuous` family (a Boolean output) is `discrete`, as the standard demands.
pub fn family_variability_name(f: &crate::variables::Family) -> &'static str {
    match (f.variability, f.ty) {
        (Variability::Continuous, VarType::Real)
        | (Variability::Constant | Variability::Fixed, _) => variability_name(f.variability),
        (Variability::Continuous, _) => "discrete",
    }
}

/// FMI spelling of an `initial` attribute.
pub fn initial_name(i: Initial) -> &'static str {
    match i {
        Initial::Exact => "exact",
        Initial::Calculated => "calculated",
    }
}

/// FMI element name of a type (`Real`, `Integer`, `Boolean`).
pub fn type_name(t: VarType) -> &'static str {
    match t {
        VarType::Real => "Real",
        VarType::Integer => "Integer",
        VarType::Boolean => "Boolean",
        VarType::Enumeration => "Enumeration",
    }
}

/// The `start` attribute of `v` as written in the XML, if it has one: Reals in Rust's shortest
/// round-trip form (`{:?}`, so parsing it gives back the exact `f64`), Integers in decimal,
/// Booleans as `true`/`false`.
pub fn start_attribute(v: &Variable, defaults: &Params) -> Option<String> {
    let x = crate::variables::start_value(v, defaults)?;
    Some(match v.family.ty {
        VarType::Real => format!("{x:?}"),
        VarType::Integer | VarType::Enumeration => format!("{}", x as i64),
        VarType::Boolean => (if x != 0.0 { "true" } else { "false" }).to_string(),
    })
}

/// Whether `v` is an `InitialUnknown` by FMPy's and fmi-rs' rule for an FMU that supports
/// Model Exchange (FMI 2.0 §2.2.8): an output with initial approx or calculated, a calculated
/// parameter, or a continuous state or state derivative with initial calculated (the states
/// `p`, `v` and every `der(…)`; the other six states are outputs already).
pub fn is_initial_unknown(f: &Family) -> bool {
    let calculated = f.initial == Some(Initial::Calculated);
    (f.causality == Causality::Output && calculated)
        || f.causality == Causality::CalculatedParameter
        || (is_state_or_derivative(f.var) && calculated)
}

/// Whether family `var` is a continuous state or the derivative of one.
fn is_state_or_derivative(var: Var) -> bool {
    derivative_of(var).is_some()
        || crate::variables::FAMILIES
            .iter()
            .filter_map(|f| derivative_of(f.var))
            .any(|s| s == var)
}

/// The units used by the table's Real variables, in [`Unit::ALL`] order.
pub fn units_used(table: &Table) -> Vec<Unit> {
    // families, not variables: the set depends only on which families exist
    let used: BTreeSet<Unit> = crate::variables::FAMILIES
        .iter()
        .filter(|f| f.shape.count(table.links()) > 0)
        .filter_map(|f| f.unit)
        .collect();
    Unit::ALL.into_iter().filter(|u| used.contains(u)).collect()
}

/// The model's one-paragraph description for `n` links (the `description` attribute).
pub fn model_summary(n: usize) -> String {
    format!(
        "Preloaded {n}-link compliant S-structure for cobots (paper Section 3.1, Eq. 1-15): \
         {n} rigid links in series, {} preloaded joints (joint 1 at the grounded left end), \
         small-angle planar bending dynamics integrated with fixed-step RK4. Inputs: tip force T_r \
         (positive pushes the tip down) and tip torque M_r (positive turns the last link clockwise); \
         the robot's motion y_base, theta_base moving the clamp. Optional: a human body region \
         hitting the tip (ISO/TS 15066 Annex A, parameter contact), joint end stops (alpha_stop). \
         y up, angles counter-clockwise positive, SI units.",
        n - 1
    )
}

/// Writes the description for `n` links into `out`, with `guid` (or without the attribute when
/// `None`, which is what the GUID hashes), and returns the sink.
fn write_description<W: Write>(n: usize, guid: Option<&str>, out: W) -> io::Result<W> {
    let table = Table::new(n);
    let defaults = Params::defaults(n);
    let mut w = Writer::new_with_indent(out, b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;

    let summary = model_summary(n);
    let version = env!("CARGO_PKG_VERSION");
    let tool = format!("sstruct-fmu {version} (quick-xml)");
    let mut root = w
        .create_element("fmiModelDescription")
        .with_attribute(("fmiVersion", "2.0"))
        .with_attribute(("modelName", MODEL_IDENTIFIER));
    if let Some(g) = guid {
        root = root.with_attribute(("guid", g));
    }
    root.with_attribute(("description", summary.as_str()))
        .with_attribute(("author", "sstruct developers"))
        .with_attribute(("version", version))
        .with_attribute(("copyright", "Copyright (c) the sstruct developers"))
        .with_attribute(("license", env!("CARGO_PKG_LICENSE")))
        .with_attribute(("generationTool", tool.as_str()))
        .with_attribute(("variableNamingConvention", "structured"))
        .with_attribute((
            "numberOfEventIndicators",
            event_indicator_count(n).to_string().as_str(),
        ))
        .write_inner_content(|w| {
            write_model_exchange(w)?;
            write_cosimulation(w)?;
            write_units(w, &table)?;
            write_types(w, &table)?;
            write_log_categories(w, FmiVersion::Fmi2)?;
            write_default_experiment(w)?;
            write_variables(w, &table, &defaults)?;
            write_structure(w, &table)
        })?;
    let mut out = w.into_inner();
    out.write_all(b"\n")?;
    Ok(out)
}

fn write_model_exchange<W: Write>(w: &mut Writer<W>) -> io::Result<()> {
    // the same binary as Co-Simulation: the same FMU-state and memory flags; the Jacobian of
    // the right-hand side is there (Simulation::directional_derivative); the running maxima
    // are raised in fmi2CompletedIntegratorStep, so it is needed
    w.create_element("ModelExchange")
        .with_attributes([
            ("modelIdentifier", MODEL_IDENTIFIER),
            ("needsExecutionTool", "false"),
            ("completedIntegratorStepNotNeeded", "false"),
            ("canBeInstantiatedOnlyOncePerProcess", "false"),
            ("canNotUseMemoryManagementFunctions", "true"),
            ("canGetAndSetFMUstate", "true"),
            ("canSerializeFMUstate", "true"),
            ("providesDirectionalDerivative", "true"),
        ])
        .write_empty()?;
    Ok(())
}

fn write_cosimulation<W: Write>(w: &mut Writer<W>) -> io::Result<()> {
    w.create_element("CoSimulation")
        .with_attributes([
            ("modelIdentifier", MODEL_IDENTIFIER),
            ("needsExecutionTool", "false"),
            ("canHandleVariableCommunicationStepSize", "true"),
            ("canInterpolateInputs", "false"),
            ("maxOutputDerivativeOrder", "0"),
            ("canRunAsynchronuously", "false"),
            ("canBeInstantiatedOnlyOncePerProcess", "false"),
            ("canNotUseMemoryManagementFunctions", "true"),
            ("canGetAndSetFMUstate", "true"),
            ("canSerializeFMUstate", "true"),
            ("providesDirectionalDerivative", "false"),
        ])
        .write_empty()?;
    Ok(())
}

pub(crate) fn write_units<W: Write>(w: &mut Writer<W>, table: &Table) -> io::Result<()> {
    let units = units_used(table);
    if units.is_empty() {
        return Ok(());
    }
    w.create_element("UnitDefinitions")
        .write_inner_content(|w| {
            for u in units {
                w.create_element("Unit")
                    .with_attribute(("name", u.name()))
                    .write_inner_content(|w| {
                        let (kg, m, s, rad) = u.exponents();
                        let exps: Vec<(&str, String)> =
                            [("kg", kg), ("m", m), ("s", s), ("rad", rad)]
                                .into_iter()
                                .filter(|&(_, e)| e != 0)
                                .map(|(k, e)| (k, e.to_string()))
                                .collect();
                        w.create_element("BaseUnit")
                            .with_attributes(exps.iter().map(|(k, e)| (*k, e.as_str())))
                            .write_empty()?;
                        if let Some((name, factor)) = u.display() {
                            let factor = format!("{factor:?}");
                            w.create_element("DisplayUnit")
                                .with_attribute(("name", name))
                                .with_attribute(("factor", factor.as_str()))
                                .write_empty()?;
                        }
                        Ok(())
                    })?;
            }
            Ok(())
        })?;
    Ok(())
}

fn write_types<W: Write>(w: &mut Writer<W>, table: &Table) -> io::Result<()> {
    let units = units_used(table);
    if units.is_empty() {
        return Ok(());
    }
    w.create_element("TypeDefinitions")
        .write_inner_content(|w| {
            for u in units {
                let (name, quantity) = u.declared_type();
                w.create_element("SimpleType")
                    .with_attribute(("name", name))
                    .write_inner_content(|w| {
                        let mut real = w
                            .create_element("Real")
                            .with_attribute(("quantity", quantity))
                            .with_attribute(("unit", u.name()));
                        if let Some((display, _)) = u.display() {
                            real = real.with_attribute(("displayUnit", display));
                        }
                        real.write_empty()?;
                        Ok(())
                    })?;
            }
            // the one Enumeration type, kinematics' (issue 17)
            w.create_element("SimpleType")
                .with_attribute(("name", KINEMATICS_TYPE))
                .write_inner_content(|w| {
                    w.create_element("Enumeration")
                        .write_inner_content(write_kinematics_items)?;
                    Ok(())
                })?;
            Ok(())
        })?;
    Ok(())
}

/// The name of the Enumeration type of `kinematics`.
pub const KINEMATICS_TYPE: &str = "Kinematics";

/// The items of the kinematics Enumeration, values 1-based in [`Kinematics::NAMES`] order (the
/// same `<Item>` elements in FMI 2.0 and 3.0).
pub(crate) fn write_kinematics_items<W: Write>(w: &mut Writer<W>) -> io::Result<()> {
    let descriptions = [
        "The paper's small-angle model (Eq. 6, 12): node heights, a constant mass matrix",
        "A geometrically exact planar chain of rigid links, O(N) articulated-body dynamics",
    ];
    for (i, (name, description)) in Kinematics::NAMES.iter().zip(descriptions).enumerate() {
        w.create_element("Item")
            .with_attribute(("name", *name))
            .with_attribute(("value", (i + 1).to_string().as_str()))
            .with_attribute(("description", description))
            .write_empty()?;
    }
    Ok(())
}

/// `LogCategories`: every [`Category`], described with the function names of FMI version `v`
/// (both descriptions write it).
pub(crate) fn write_log_categories<W: Write>(w: &mut Writer<W>, v: FmiVersion) -> io::Result<()> {
    w.create_element("LogCategories").write_inner_content(|w| {
        for c in Category::ALL {
            w.create_element("Category")
                .with_attribute(("name", c.name()))
                .with_attribute(("description", c.description(v).as_str()))
                .write_empty()?;
        }
        Ok(())
    })?;
    Ok(())
}

pub(crate) fn write_default_experiment<W: Write>(w: &mut Writer<W>) -> io::Result<()> {
    let (t0, t1, h) = DEFAULT_EXPERIMENT;
    let (t0, t1, h) = (format!("{t0:?}"), format!("{t1:?}"), format!("{h:?}"));
    w.create_element("DefaultExperiment")
        .with_attribute(("startTime", t0.as_str()))
        .with_attribute(("stopTime", t1.as_str()))
        .with_attribute(("stepSize", h.as_str()))
        .write_empty()?;
    Ok(())
}

fn write_variables<W: Write>(
    w: &mut Writer<W>,
    table: &Table,
    defaults: &Params,
) -> io::Result<()> {
    w.create_element("ModelVariables")
        .write_inner_content(|w| {
            for v in table.iter() {
                let f = v.family;
                let name = v.name();
                let description = v.description();
                let vr = v.vr.to_string();
                let mut sv = w
                    .create_element("ScalarVariable")
                    .with_attribute(("name", name.as_str()))
                    .with_attribute(("valueReference", vr.as_str()))
                    .with_attribute(("description", description.as_str()))
                    .with_attribute(("causality", causality_name(f.causality)))
                    .with_attribute(("variability", family_variability_name(f)));
                if let Some(initial) = f.initial {
                    sv = sv.with_attribute(("initial", initial_name(initial)));
                }
                let start = start_attribute(&v, defaults);
                // a state derivative names its state's 1-based ModelVariables index
                let derivative = derivative_index(&v, table.links())
                    .map(|s| (table.state_variable(s).vr + 1).to_string());
                sv.write_inner_content(|w| {
                    let mut el = w.create_element(type_name(f.ty));
                    if f.ty == VarType::Enumeration {
                        el = el.with_attribute(("declaredType", KINEMATICS_TYPE));
                    }
                    if let Some(u) = f.unit {
                        el = el
                            .with_attribute(("declaredType", u.declared_type().0))
                            .with_attribute(("unit", u.name()));
                    }
                    if let Some(d) = &derivative {
                        el = el.with_attribute(("derivative", d.as_str()));
                    }
                    if let Some(s) = &start {
                        el = el.with_attribute(("start", s.as_str()));
                    }
                    el.write_empty()?;
                    Ok(())
                })?;
            }
            Ok(())
        })?;
    Ok(())
}

/// The ModelStructure `dependencies` of output or state derivative `v`, as 1-based
/// ModelVariables indices in ascending order: the continuous states it is computed from
/// ([`state_dependencies`]; Model Exchange's knowns are the states and the inputs) and the
/// inputs of its direct feedthrough. `""` = a function of neither (a constant, a running
/// maximum, which is not a continuous state).
pub fn dependencies(table: &Table, v: &Variable) -> Vec<usize> {
    let n = table.links();
    let mut deps: Vec<usize> = state_dependencies(v, n)
        .into_iter()
        .map(|s| table.state_variable(s).vr as usize + 1)
        .chain(
            v.family
                .feedthrough
                .iter()
                .map(|&input| table.vr_of(input, 0) as usize + 1),
        )
        .collect();
    deps.sort_unstable();
    deps.dedup();
    deps
}

/// The longest `dependencies` list written. A longer one — the accelerations `der(v[k])`
/// depend on every node (the mass matrix's inverse is dense), `y_exact[k]` on the first `k` —
/// is left out, which FMI 2.0 reads as "depends on every known": a superset (for `der(v[k])`
/// by just `E_diss`, `W_ext` and `v_H_now`), where writing it would make the XML grow as N²
/// (21 MB at N = 1000). So the dependencies are exact for N up to about 250.
pub const MAX_LISTED_DEPENDENCIES: usize = 512;

/// `<Unknown index dependencies>` for variable `v` (1-based index `vr + 1`); `dependencies`
/// left out past [`MAX_LISTED_DEPENDENCIES`].
fn write_unknown<W: Write>(w: &mut Writer<W>, table: &Table, v: &Variable) -> io::Result<()> {
    let index = (v.vr + 1).to_string();
    let listed = dependencies(table, v);
    let element = w
        .create_element("Unknown")
        .with_attribute(("index", index.as_str()));
    if listed.len() > MAX_LISTED_DEPENDENCIES {
        return element.write_empty().map(|_| ());
    }
    let mut deps = String::new();
    for d in listed {
        if !deps.is_empty() {
            deps.push(' ');
        }
        deps.push_str(&d.to_string());
    }
    element
        .with_attribute(("dependencies", deps.as_str()))
        .write_empty()?;
    Ok(())
}

fn write_structure<W: Write>(w: &mut Writer<W>, table: &Table) -> io::Result<()> {
    // ModelVariables lists table.iter() in value-reference order: index = vr + 1
    let n = table.links();
    let outputs: Vec<Variable> = table
        .iter()
        .filter(|v| v.family.causality == Causality::Output)
        .collect();
    // in the order of the continuous states (fmi2GetContinuousStates)
    let mut derivatives: Vec<(usize, Variable)> = table
        .iter()
        .filter_map(|v| derivative_index(&v, n).map(|s| (s, v)))
        .collect();
    derivatives.sort_by_key(|(s, _)| *s);
    let initial: Vec<usize> = table
        .iter()
        .filter(|v| is_initial_unknown(v.family))
        .map(|v| v.vr as usize + 1)
        .collect();
    w.create_element("ModelStructure")
        .write_inner_content(|w| {
            if !outputs.is_empty() {
                w.create_element("Outputs").write_inner_content(|w| {
                    for v in &outputs {
                        write_unknown(w, table, v)?;
                    }
                    Ok(())
                })?;
            }
            if !derivatives.is_empty() {
                w.create_element("Derivatives").write_inner_content(|w| {
                    for (_, v) in &derivatives {
                        write_unknown(w, table, v)?;
                    }
                    Ok(())
                })?;
            }
            if !initial.is_empty() {
                // no `dependencies`: during initialisation an unknown may depend on every
                // parameter and (through the static equilibrium) every input
                w.create_element("InitialUnknowns")
                    .write_inner_content(|w| {
                        for i in &initial {
                            let index = i.to_string();
                            w.create_element("Unknown")
                                .with_attribute(("index", index.as_str()))
                                .write_empty()?;
                        }
                        Ok(())
                    })?;
            }
            Ok(())
        })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_128_matches_the_published_vectors() {
        // draft-eastlake-fnv test vectors for FNV-1a 128
        let h = |s: &str| {
            let mut f = Fnv1a128::new();
            f.update(s.as_bytes());
            f.finish()
        };
        assert_eq!(h(""), 0x6c62272e07bb014262b821756295c58d);
        assert_eq!(h("a"), 0xd228cb696f1a8caf78912b704e4a8964);
        assert_eq!(h("foobar"), 0x343e1662793c64bf6f0d3597ba446f18);
    }

    #[test]
    fn links_are_checked_before_anything_is_built() {
        assert_eq!(check_fmu_links(1), Err(LinksError::TooFew(1)));
        assert_eq!(check_fmu_links(6), Ok(6));
        assert_eq!(
            check_fmu_links(1_000_000_000),
            Err(LinksError::TooMany(1_000_000_000))
        );
    }

    #[test]
    fn guid_is_formatted_like_a_guid() {
        let g = format_guid(0x0123456789abcdef_fedcba9876543210);
        assert_eq!(g, "{01234567-89ab-cdef-fedc-ba9876543210}");
    }
}
