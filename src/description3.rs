//! The FMI 3.0 model description (`fmiVersion="3.0"`, Model Exchange and Co-Simulation), generated from the same
//! table as the FMI 2.0 one through its FMI 3.0 view ([`crate::variables3`]), and its
//! instantiation token (a hash of the description, as [`crate::description::guid`]).
//!
//! One description serves every `N`: arrays carry `<Dimension valueReference>` of the structural
//! parameters `N`, `N_joints` and `N_nodes`, start values are those of the default `N` = 6, so the document
//! (≈ 30 kB) and the token cost the same whatever `N` the user configures. Units, display units
//! and declared types are those of the FMI 2.0 description; `ModelStructure` lists every output
//! with the same dependencies as FMI 2.0 (whole variables' value references instead of indices;
//! per element through `fmi3GetVariableDependencies`), the state
//! derivatives `der(p)`, `der(v)`, `der(y_m)`, … in the order of the continuous states, the same
//! initial unknowns, and the event indicators `z`.

use crate::description::{
    format_guid, units_used, write_default_experiment, write_log_categories, write_units, Fnv1a128,
    MODEL_IDENTIFIER,
};
use crate::log_categories::FmiVersion;
use crate::model::params::{Params, DEFAULT_LINKS};
use crate::variables::{derivative_of, start_value, Table, Var, VarType};
use crate::variables3::{self as v3, Variable3, MAX_FMI3_LINKS};
use quick_xml::events::{BytesDecl, Event};
use quick_xml::Writer;
use std::io::{self, Write};

/// The FMI 3.0 `modelDescription.xml` (UTF-8, two-space indent), carrying [`token`].
pub fn model_description() -> String {
    let token = token();
    let bytes =
        write_description(Some(&token), Vec::new()).expect("writing into a Vec cannot fail");
    String::from_utf8(bytes).expect("quick-xml writes UTF-8 from &str")
}

/// The instantiation token: the FNV-1a 128-bit hash of the description written without it,
/// formatted like a GUID. The same for every `N`, so it is computed once per process (streamed
/// into the hasher, about 0.2 ms) and kept: an immutable value, not state — every instance of
/// every thread reads the same string.
pub fn token() -> String {
    // inline bytes, no heap: nothing is left allocated when the library is unloaded
    static TOKEN: std::sync::OnceLock<[u8; 38]> = std::sync::OnceLock::new();
    let bytes = TOKEN.get_or_init(|| {
        let hasher = write_description(None, Fnv1a128::new()).expect("hashing cannot fail");
        let mut b = [0u8; 38];
        b.copy_from_slice(format_guid(hasher.finish()).as_bytes());
        b
    });
    String::from_utf8(bytes.to_vec()).expect("a GUID is ASCII")
}

/// The model's one-paragraph description.
pub fn model_summary() -> String {
    format!(
        "Preloaded N-link compliant S-structure for cobots (paper Section 3.1, Eq. 1-15): N rigid \
         links in series, N - 1 preloaded joints (joint 1 at the grounded left end), small-angle \
         planar bending dynamics integrated with fixed-step RK4 (Co-Simulation) or by the \
         importer (Model Exchange: 2 (N + 1) + 12 continuous states, N + 4 event indicators). N is a structural parameter \
         (2 <= N <= {MAX_FMI3_LINKS}, default {DEFAULT_LINKS}) set in Configuration Mode; per-link \
         and per-joint quantities are arrays of N and N - 1 elements. Inputs: tip force T_r \
         (positive pushes the tip down) and tip torque M_r (positive turns the last link \
         clockwise). y up, angles counter-clockwise positive, SI units."
    )
}

/// The `start` attribute of `v` for the default `N`: one value per element, space-separated;
/// Floats in Rust's shortest round-trip form, Booleans `true`/`false`.
pub fn start_attribute(v: &Variable3) -> Option<String> {
    if !v.has_start() {
        return None;
    }
    let n = DEFAULT_LINKS;
    let Some(f) = v.family() else {
        return v.structural_value(n).map(|x| x.to_string()); // N_joints, N_nodes
    };
    if f.var == Var::N {
        return Some(n.to_string());
    }
    let table = Table::new(n);
    let defaults = Params::defaults(n);
    let values: Vec<String> = (0..v.count(n))
        .map(|e| {
            let index = e + f.shape.first_index();
            let var = crate::variables::Variable {
                family: f,
                index,
                vr: table.vr_of(f.var, index),
            };
            let x = start_value(&var, &defaults).expect("has_start");
            match f.ty {
                VarType::Real => format!("{x:?}"),
                VarType::Integer | VarType::Enumeration => format!("{}", x as i64),
                VarType::Boolean => (if x != 0.0 { "true" } else { "false" }).to_string(),
            }
        })
        .collect();
    Some(values.join(" "))
}

/// Whether `v` is an `InitialUnknown` (the FMI 2.0 rule: an output with initial calculated,
/// a calculated parameter, or a continuous state or state derivative with initial
/// calculated — `p`, `v`, `der(...)`; the event indicators `z` are not).
pub fn is_initial_unknown(v: &Variable3) -> bool {
    !v.is_structural()
        && v.family()
            .is_some_and(crate::description::is_initial_unknown)
}

/// The state derivatives, in the order of the continuous states (`der(p)`, `der(v)`,
/// `der(y_m)`, `der(v_m)`, `der(E_diss)`, `der(W_ext)`, `der(y_H)`, `der(v_H_now)`): the
/// `<ContinuousStateDerivative>` elements, whose order FMI 3.0 makes the states' order.
pub fn state_derivatives() -> Vec<Variable3> {
    let n = DEFAULT_LINKS;
    let table = Table::new(n);
    let mut ders: Vec<(usize, Variable3)> = v3::all()
        .into_iter()
        .filter_map(|v| {
            let f = v.family()?;
            derivative_of(f.var)?;
            let index = f.shape.first_index();
            let var = crate::variables::Variable {
                family: f,
                index,
                vr: table.vr_of(f.var, index),
            };
            Some((crate::variables::derivative_index(&var, n)?, v))
        })
        .collect();
    ders.sort_by_key(|(i, _)| *i);
    ders.into_iter().map(|(_, v)| v).collect()
}

fn write_description<W: Write>(token: Option<&str>, out: W) -> io::Result<W> {
    let table = Table::new(DEFAULT_LINKS);
    let mut w = Writer::new_with_indent(out, b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let summary = model_summary();
    let version = env!("CARGO_PKG_VERSION");
    let tool = format!("sstruct-fmu {version} (quick-xml)");
    let mut root = w
        .create_element("fmiModelDescription")
        .with_attribute(("fmiVersion", "3.0"))
        .with_attribute(("modelName", MODEL_IDENTIFIER));
    if let Some(t) = token {
        root = root.with_attribute(("instantiationToken", t));
    }
    root.with_attribute(("description", summary.as_str()))
        .with_attribute(("author", "sstruct developers"))
        .with_attribute(("version", version))
        .with_attribute(("copyright", "Copyright (c) the sstruct developers"))
        .with_attribute(("license", env!("CARGO_PKG_LICENSE")))
        .with_attribute(("generationTool", tool.as_str()))
        .with_attribute(("variableNamingConvention", "structured"))
        .write_inner_content(|w| {
            write_model_exchange(w)?;
            write_cosimulation(w)?;
            write_units(w, &table)?;
            write_types(w, &table)?;
            write_log_categories(w, FmiVersion::Fmi3)?;
            write_default_experiment(w)?;
            write_variables(w)?;
            write_structure(w)
        })?;
    let mut out = w.into_inner();
    out.write_all(b"\n")?;
    Ok(out)
}

fn write_model_exchange<W: Write>(w: &mut Writer<W>) -> io::Result<()> {
    // the right-hand side, its Jacobian and its transpose are analytic
    // (Simulation::directional_derivative, adjoint_derivative); the running maxima are
    // sampled at completed integrator steps; dependencies are given per variable only
    w.create_element("ModelExchange")
        .with_attributes([
            ("modelIdentifier", MODEL_IDENTIFIER),
            ("needsExecutionTool", "false"),
            ("canBeInstantiatedOnlyOncePerProcess", "false"),
            ("canGetAndSetFMUState", "true"),
            ("canSerializeFMUState", "true"),
            ("providesDirectionalDerivatives", "true"),
            ("providesAdjointDerivatives", "true"),
            ("providesPerElementDependencies", "false"),
            ("needsCompletedIntegratorStep", "true"),
            ("providesEvaluateDiscreteStates", "false"),
        ])
        .write_empty()?;
    Ok(())
}

fn write_cosimulation<W: Write>(w: &mut Writer<W>) -> io::Result<()> {
    // every flag states what the binary does: variable steps, FMU state get/set/serialize,
    // per-element dependencies (fmi3GetVariableDependencies); no event mode, no early return, no
    // intermediate update, no derivatives, no input interpolation
    w.create_element("CoSimulation")
        .with_attributes([
            ("modelIdentifier", MODEL_IDENTIFIER),
            ("needsExecutionTool", "false"),
            ("canBeInstantiatedOnlyOncePerProcess", "false"),
            ("canGetAndSetFMUState", "true"),
            ("canSerializeFMUState", "true"),
            ("providesDirectionalDerivatives", "false"),
            ("providesAdjointDerivatives", "false"),
            ("providesPerElementDependencies", "true"),
            ("canHandleVariableCommunicationStepSize", "true"),
            ("maxOutputDerivativeOrder", "0"),
            ("providesIntermediateUpdate", "false"),
            ("mightReturnEarlyFromDoStep", "false"),
            ("canReturnEarlyAfterIntermediateUpdate", "false"),
            ("hasEventMode", "false"),
            ("providesEvaluateDiscreteStates", "false"),
        ])
        .write_empty()?;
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
                let mut el = w
                    .create_element("Float64Type")
                    .with_attribute(("name", name))
                    .with_attribute(("quantity", quantity))
                    .with_attribute(("unit", u.name()));
                if let Some((display, _)) = u.display() {
                    el = el.with_attribute(("displayUnit", display));
                }
                el.write_empty()?;
            }
            // the one Enumeration type, kinematics' (issue 17)
            w.create_element("EnumerationType")
                .with_attribute(("name", crate::description::KINEMATICS_TYPE))
                .write_inner_content(crate::description::write_kinematics_items)?;
            Ok(())
        })?;
    Ok(())
}

fn write_variables<W: Write>(w: &mut Writer<W>) -> io::Result<()> {
    w.create_element("ModelVariables")
        .write_inner_content(|w| {
            for v in v3::all() {
                let vr = v.vr.to_string();
                let description = v.description();
                let start = start_attribute(&v);
                let mut el = w
                    .create_element(v.ty().name())
                    .with_attribute(("name", v.name()))
                    .with_attribute(("valueReference", vr.as_str()))
                    .with_attribute(("description", description.as_str()))
                    .with_attribute(("causality", v.causality()))
                    .with_attribute(("variability", v.variability()));
                if let Some(i) = v.initial() {
                    el = el.with_attribute(("initial", i));
                }
                if v.ty() == crate::variables3::Type3::Enumeration {
                    el = el.with_attribute(("declaredType", crate::description::KINEMATICS_TYPE));
                }
                if let Some(u) = v.family().and_then(|f| f.unit) {
                    el = el
                        .with_attribute(("declaredType", u.declared_type().0))
                        .with_attribute(("unit", u.name()));
                }
                if let Some(s) = &start {
                    el = el.with_attribute(("start", s.as_str()));
                }
                // a state derivative names its state's value reference
                let derivative = v
                    .family()
                    .and_then(|f| derivative_of(f.var))
                    .map(|state| v3::vr_of(state).to_string());
                if let Some(d) = &derivative {
                    el = el.with_attribute(("derivative", d.as_str()));
                }
                let (min, max) = match v.kind {
                    _ if v.family().is_some_and(|f| f.var == Var::N) => {
                        (Some("2".to_string()), Some(MAX_FMI3_LINKS.to_string()))
                    }
                    v3::Kind3::NJoints => (
                        Some("1".to_string()),
                        Some((MAX_FMI3_LINKS - 1).to_string()),
                    ),
                    v3::Kind3::NNodes => (
                        Some("3".to_string()),
                        Some((MAX_FMI3_LINKS + 1).to_string()),
                    ),
                    v3::Kind3::NIndicators => (
                        Some("4".to_string()),
                        Some((MAX_FMI3_LINKS + 2).to_string()),
                    ),
                    _ => (None, None),
                };
                if let (Some(min), Some(max)) = (&min, &max) {
                    el = el
                        .with_attribute(("min", min.as_str()))
                        .with_attribute(("max", max.as_str()));
                }
                match v.dimension() {
                    None => {
                        el.write_empty()?;
                    }
                    Some(d) => {
                        let d = d.to_string();
                        el.write_inner_content(|w| {
                            w.create_element("Dimension")
                                .with_attribute(("valueReference", d.as_str()))
                                .write_empty()?;
                            Ok(())
                        })?;
                    }
                }
            }
            Ok(())
        })?;
    Ok(())
}

fn write_structure<W: Write>(w: &mut Writer<W>) -> io::Result<()> {
    let vars = v3::all();
    let outputs: Vec<&Variable3> = vars.iter().filter(|v| v.is_output()).collect();
    let initial: Vec<&Variable3> = vars.iter().filter(|v| is_initial_unknown(v)).collect();
    w.create_element("ModelStructure")
        .write_inner_content(|w| {
            for v in &outputs {
                let vr = v.vr.to_string();
                // the inputs of direct feedthrough and the continuous states (Model
                // Exchange's knowns), ascending; "" = a function of neither
                let deps: Vec<String> = v3::output_dependency_vrs(v)
                    .iter()
                    .map(u32::to_string)
                    .collect();
                let deps = deps.join(" ");
                w.create_element("Output")
                    .with_attribute(("valueReference", vr.as_str()))
                    .with_attribute(("dependencies", deps.as_str()))
                    .write_empty()?;
            }
            for v in state_derivatives() {
                // no `dependencies`: the accelerations couple every node (the inverse mass
                // matrix), so a derivative may depend on every state and input
                let vr = v.vr.to_string();
                w.create_element("ContinuousStateDerivative")
                    .with_attribute(("valueReference", vr.as_str()))
                    .write_empty()?;
            }
            for v in &initial {
                // no `dependencies`: an initial unknown may depend on every parameter and
                // (through the static equilibrium) every input
                let vr = v.vr.to_string();
                w.create_element("InitialUnknown")
                    .with_attribute(("valueReference", vr.as_str()))
                    .write_empty()?;
            }
            let z = v3::Z_VR.to_string();
            w.create_element("EventIndicator")
                .with_attribute(("valueReference", z.as_str()))
                .write_empty()?;
            Ok(())
        })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_description_does_not_depend_on_n_and_names_every_family() {
        let xml = model_description();
        assert_eq!(xml, model_description());
        assert!(xml.contains(&format!("instantiationToken=\"{}\"", token())));
        for f in crate::variables::FAMILIES {
            assert!(xml.contains(&format!("name=\"{}\"", f.name)), "{}", f.name);
        }
        assert!(xml.contains("<Dimension valueReference=\"1000\"/>"));
        let m0 = start_attribute(&v3::by_vr(v3::vr_of(Var::M0)).unwrap()).unwrap();
        assert_eq!(m0, "2.72 1.91 1.32 0.8 0.39");
    }
}
