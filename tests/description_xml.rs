//! The generated modelDescription.xml, read back as an importer reads it: structure, names,
//! ModelStructure, start values, units, GUID, and the committed copy.

mod common;

use common::xml::{parse, Element};
use sstruct::description::{self, guid, model_description, Fnv1a128};
use sstruct::model::params::Params;
use sstruct::variables::{start_value, Causality, Initial, Table, Unit};
use std::collections::{HashMap, HashSet};

const SIZES: [usize; 4] = [2, 3, 6, 50];

fn variables(root: &Element) -> Vec<&Element> {
    root.child("ModelVariables")
        .expect("ModelVariables")
        .all("ScalarVariable")
        .collect()
}

/// Child elements of the root, in the order the FMI 2.0 XSD requires (a sequence).
#[test]
fn root_attributes_and_element_order_follow_the_xsd() {
    let order = [
        "ModelExchange",
        "CoSimulation",
        "UnitDefinitions",
        "TypeDefinitions",
        "LogCategories",
        "DefaultExperiment",
        "VendorAnnotations",
        "ModelVariables",
        "ModelStructure",
    ];
    for n in SIZES {
        let root = parse(&model_description(n));
        assert_eq!(root.name, "fmiModelDescription");
        assert_eq!(root.attr("fmiVersion"), Some("2.0"));
        assert_eq!(root.attr("modelName"), Some("sstruct"));
        assert_eq!(root.attr("variableNamingConvention"), Some("structured"));
        let indicators = (n + 4).to_string();
        assert_eq!(
            root.attr("numberOfEventIndicators"),
            Some(indicators.as_str())
        );
        assert_eq!(root.attr("guid"), Some(guid(n).as_str()));
        assert!(root.attr("generationDateAndTime").is_none());
        let positions: Vec<usize> = root
            .children
            .iter()
            .map(|c| {
                order
                    .iter()
                    .position(|o| *o == c.name)
                    .unwrap_or_else(|| panic!("element {} not in the schema", c.name))
            })
            .collect();
        assert!(positions.windows(2).all(|w| w[0] < w[1]), "{positions:?}");
        let me = root
            .child("ModelExchange")
            .expect("Model Exchange beside CS");
        for (k, v) in [
            ("modelIdentifier", "sstruct"),
            ("needsExecutionTool", "false"),
            ("completedIntegratorStepNotNeeded", "false"),
            ("canBeInstantiatedOnlyOncePerProcess", "false"),
            ("canNotUseMemoryManagementFunctions", "true"),
            ("canGetAndSetFMUstate", "true"),
            ("canSerializeFMUstate", "true"),
            ("providesDirectionalDerivative", "true"),
        ] {
            assert_eq!(me.attr(k), Some(v), "ModelExchange {k}");
        }
        let cs = root.child("CoSimulation").unwrap();
        for (k, v) in [
            ("modelIdentifier", "sstruct"),
            ("canHandleVariableCommunicationStepSize", "true"),
            ("canGetAndSetFMUstate", "true"),
            ("canSerializeFMUstate", "true"),
            ("canNotUseMemoryManagementFunctions", "true"),
            ("canBeInstantiatedOnlyOncePerProcess", "false"),
            ("canInterpolateInputs", "false"),
            ("maxOutputDerivativeOrder", "0"),
            ("providesDirectionalDerivative", "false"),
            ("needsExecutionTool", "false"),
        ] {
            assert_eq!(cs.attr(k), Some(v), "{k}");
        }
        let de = root.child("DefaultExperiment").unwrap();
        let num = |k| de.attr(k).unwrap().parse::<f64>().unwrap();
        assert_eq!(
            (num("startTime"), num("stopTime"), num("stepSize")),
            (0.0, 1.0, 1e-3)
        );
        // no empty containers (pain point 6)
        for c in &root.children {
            if !["ModelExchange", "CoSimulation", "DefaultExperiment"].contains(&c.name.as_str()) {
                assert!(!c.children.is_empty(), "empty <{}>", c.name);
            }
            for g in &c.children {
                if ["Outputs", "InitialUnknowns", "Derivatives"].contains(&g.name.as_str()) {
                    assert!(!g.children.is_empty(), "empty <{}>", g.name);
                }
            }
        }
    }
}

/// `structured` naming: identifier `[a-zA-Z_][a-zA-Z0-9_]*` with an optional `[unsigned]`, or
/// `der(` such a name `)` (the subset of the FMI 2.0 grammar our names use; FMPy's Lark
/// grammar is the full check).
fn structured_legal(name: &str) -> bool {
    let name = match name.strip_prefix("der(") {
        Some(rest) => match rest.strip_suffix(')') {
            Some(inner) => inner,
            None => return false,
        },
        None => name,
    };
    let (base, index) = match name.find('[') {
        Some(i) => match name[i + 1..].strip_suffix(']') {
            Some(idx) => (&name[..i], Some(idx)),
            None => return false,
        },
        None => (name, None),
    };
    let mut chars = base.chars();
    let first_ok = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_');
    first_ok
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && index.map_or(true, |i| {
            !i.is_empty() && i.bytes().all(|b| b.is_ascii_digit())
        })
}

#[test]
fn every_table_variable_is_listed_once_in_value_reference_order() {
    for n in SIZES {
        let table = Table::new(n);
        let root = parse(&model_description(n));
        let vars = variables(&root);
        assert_eq!(vars.len(), table.len());
        let mut names = HashSet::new();
        for (sv, v) in vars.iter().zip(table.iter()) {
            let name = sv.attr("name").unwrap();
            assert_eq!(name, v.name());
            assert!(structured_legal(name), "{name}");
            assert!(names.insert(name.to_string()), "duplicate {name}");
            assert_eq!(sv.attr("valueReference"), Some(v.vr.to_string().as_str()));
            assert_eq!(sv.attr("description"), Some(v.description().as_str()));
            assert!(!v.description().contains("{i}"));
        }
        assert!(
            structured_legal("theta[12]") && !structured_legal("1x") && !structured_legal("a[]")
        );
        assert!(structured_legal("der(p[0])") && !structured_legal("der(p)[0]"));
    }
}

/// The legal (causality, variability, initial) table of FMI 2.0 (FMPy `validation.py`), with
/// the default `initial` filled in where the attribute is omitted.
#[test]
fn causality_variability_initial_and_start_values_are_legal() {
    let legal: HashSet<(&str, &str, Option<&str>)> = [
        ("parameter", "fixed", Some("exact")),
        ("parameter", "tunable", Some("exact")),
        ("calculatedParameter", "fixed", Some("calculated")),
        ("calculatedParameter", "fixed", Some("approx")),
        ("calculatedParameter", "tunable", Some("calculated")),
        ("calculatedParameter", "tunable", Some("approx")),
        ("input", "discrete", Some("exact")),
        ("input", "continuous", Some("exact")),
        ("output", "constant", Some("exact")),
        ("output", "discrete", Some("calculated")),
        ("output", "discrete", Some("exact")),
        ("output", "discrete", Some("approx")),
        ("output", "continuous", Some("calculated")),
        ("output", "continuous", Some("exact")),
        ("output", "continuous", Some("approx")),
        ("local", "constant", Some("exact")),
        ("local", "continuous", Some("calculated")),
        ("independent", "continuous", None),
    ]
    .into_iter()
    .collect();
    for n in SIZES {
        let root = parse(&model_description(n));
        let mut independent = 0;
        for sv in variables(&root) {
            let name = sv.attr("name").unwrap();
            let c = sv.attr("causality").unwrap_or("local");
            let v = sv.attr("variability").unwrap_or("continuous");
            let initial = sv.attr("initial").or(match (c, v) {
                ("input", _) | (_, "constant") | ("parameter", _) => Some("exact"),
                ("independent", _) => None,
                _ => Some("calculated"),
            });
            assert!(
                legal.contains(&(c, v, initial)),
                "{name}: {c} {v} {initial:?}"
            );
            assert_eq!(sv.children.len(), 1, "{name}: one type element");
            let ty = &sv.children[0];
            if v == "continuous" {
                assert_eq!(ty.name, "Real", "{name}: only Reals are continuous");
            }
            let start = ty.attr("start");
            let needs_start = matches!(initial, Some("exact") | Some("approx")) || c == "input";
            assert_eq!(start.is_some(), needs_start, "{name}: start {start:?}");
            if c == "independent" {
                independent += 1;
                assert_eq!(ty.name, "Real");
            }
        }
        assert_eq!(independent, 1, "exactly one independent variable");
    }
}

#[test]
fn start_values_round_trip_exactly() {
    for n in SIZES {
        let table = Table::new(n);
        let defaults = Params::defaults(n);
        let root = parse(&model_description(n));
        let mut checked = 0;
        for (sv, v) in variables(&root).into_iter().zip(table.iter()) {
            let ty = &sv.children[0];
            let Some(text) = ty.attr("start") else {
                assert!(start_value(&v, &defaults).is_none());
                continue;
            };
            let expected = start_value(&v, &defaults).expect("start written from the table");
            let got = match ty.name.as_str() {
                "Real" => text.parse::<f64>().unwrap(),
                "Integer" | "Enumeration" => text.parse::<i64>().unwrap() as f64,
                "Boolean" => match text {
                    "true" => 1.0,
                    "false" => 0.0,
                    other => panic!("boolean start {other}"),
                },
                other => panic!("type {other}"),
            };
            assert_eq!(got.to_bits(), expected.to_bits(), "{}: {text}", v.name());
            checked += 1;
        }
        assert!(checked > 20);
        // M0 has long decimals for N ≠ 6 (the design rule), f everywhere: both survive
        if n != 6 {
            let m0 = table.by_name("M0[1]").unwrap();
            assert_ne!(defaults.m0[0], (defaults.m0[0] as f32) as f64);
            assert!(start_value(&m0, &defaults).is_some());
        }
    }
}

#[test]
fn units_and_declared_types_are_all_defined() {
    for n in SIZES {
        let root = parse(&model_description(n));
        let units: HashMap<&str, &Element> = root
            .child("UnitDefinitions")
            .unwrap()
            .all("Unit")
            .map(|u| (u.attr("name").unwrap(), u))
            .collect();
        let types: HashMap<&str, &Element> = root
            .child("TypeDefinitions")
            .unwrap()
            .all("SimpleType")
            // the Real types; the one Enumeration type (kinematics) has no unit
            .filter_map(|t| Some((t.attr("name").unwrap(), t.child("Real")?)))
            .collect();
        let enumeration = root
            .child("TypeDefinitions")
            .unwrap()
            .all("SimpleType")
            .find_map(|t| t.child("Enumeration"))
            .expect("the kinematics Enumeration type");
        let items: Vec<(&str, &str)> = enumeration
            .all("Item")
            .map(|i| (i.attr("name").unwrap(), i.attr("value").unwrap()))
            .collect();
        assert_eq!(items, [("small_angle", "1"), ("exact", "2")]);
        for u in Unit::ALL {
            if let Some(def) = units.get(u.name()) {
                let base = def.child("BaseUnit").expect("BaseUnit");
                let e = |k| base.attr(k).map_or(0, |v| v.parse::<i32>().unwrap());
                assert_eq!(
                    (e("kg"), e("m"), e("s"), e("rad")),
                    u.exponents(),
                    "{}",
                    u.name()
                );
                if let Some((d, factor)) = u.display() {
                    let du = def
                        .all("DisplayUnit")
                        .find(|x| x.attr("name") == Some(d))
                        .unwrap();
                    assert_eq!(du.attr("factor").unwrap().parse::<f64>().unwrap(), factor);
                }
            }
        }
        assert_eq!(
            units["rad"].child("DisplayUnit").unwrap().attr("factor"),
            Some("57.29577951308232")
        );
        let mut used_types = HashSet::new();
        for (name, real) in &types {
            let unit = real.attr("unit").unwrap();
            assert!(
                units.contains_key(unit),
                "type {name}: unit {unit} undefined"
            );
            if let Some(d) = real.attr("displayUnit") {
                assert!(
                    units[unit]
                        .all("DisplayUnit")
                        .any(|x| x.attr("name") == Some(d)),
                    "{name}: display unit {d}"
                );
            }
        }
        for sv in variables(&root) {
            let ty = &sv.children[0];
            if ty.name != "Real" {
                continue;
            }
            let dt = ty
                .attr("declaredType")
                .expect("every Real has a declared type");
            used_types.insert(dt);
            let real = types
                .get(dt)
                .unwrap_or_else(|| panic!("type {dt} undefined"));
            let unit = ty.attr("unit").or(real.attr("unit")).unwrap();
            assert_eq!(real.attr("unit"), Some(unit));
            assert!(units.contains_key(unit));
        }
        // no unused definitions either
        assert_eq!(used_types.len(), types.len());
        assert_eq!(units.len(), types.len());
    }
}

#[test]
fn model_structure_points_at_the_right_variables_with_real_dependencies() {
    for n in SIZES {
        let table = Table::new(n);
        let root = parse(&model_description(n));
        let vars = variables(&root);
        let index_of = |name: &str| {
            1 + vars
                .iter()
                .position(|sv| sv.attr("name") == Some(name))
                .unwrap_or_else(|| panic!("no variable {name}"))
        };
        let name_at = |i: usize| vars[i - 1].attr("name").unwrap();
        let ms = root.child("ModelStructure").unwrap();
        let unknowns = |tag| -> Vec<(usize, Option<String>)> {
            ms.child(tag)
                .unwrap()
                .all("Unknown")
                .map(|u| {
                    (
                        u.attr("index").unwrap().parse().unwrap(),
                        u.attr("dependencies").map(str::to_string),
                    )
                })
                .collect()
        };
        // the continuous states, in the order of fmi2GetContinuousStates, are what the
        // `derivative` attributes point at, in the order of the Derivatives list
        let states = common::state_names(n);
        let derivatives = unknowns("Derivatives");
        assert_eq!(derivatives.len(), states.len());
        for ((i, _), state) in derivatives.iter().zip(&states) {
            assert_eq!(name_at(*i), format!("der({state})"));
            let real = &vars[i - 1].children[0];
            let d: usize = real.attr("derivative").unwrap().parse().unwrap();
            assert_eq!(name_at(d), state, "der attribute of {}", name_at(*i));
        }
        let with_derivative = vars
            .iter()
            .filter(|sv| sv.children[0].attr("derivative").is_some())
            .count();
        assert_eq!(with_derivative, states.len());
        let is_state = |d: usize| states.iter().any(|s| s == name_at(d));
        // dependencies: ascending, each a state or an input; (inputs, states) by name
        let split = |deps: &Option<String>, who: &str| -> (Vec<String>, Vec<String>) {
            let deps = deps
                .as_deref()
                .unwrap_or_else(|| panic!("{who} states its dependencies"));
            let idx: Vec<usize> = deps
                .split_whitespace()
                .map(|d| d.parse().unwrap())
                .collect();
            assert!(idx.windows(2).all(|w| w[0] < w[1]), "{who}: {deps}");
            let (mut inputs, mut st) = (vec![], vec![]);
            for d in idx {
                if vars[d - 1].attr("causality") == Some("input") {
                    inputs.push(name_at(d).to_string());
                } else {
                    assert!(
                        is_state(d),
                        "{who} depends on {}, neither input nor state",
                        name_at(d)
                    );
                    st.push(name_at(d).to_string());
                }
            }
            (inputs, st)
        };
        let outputs = unknowns("Outputs");
        // exactly the outputs, in ModelVariables order, each index at an output
        let expected: Vec<usize> = vars
            .iter()
            .enumerate()
            .filter(|(_, sv)| sv.attr("causality") == Some("output"))
            .map(|(i, _)| i + 1)
            .collect();
        assert_eq!(outputs.iter().map(|o| o.0).collect::<Vec<_>>(), expected);
        // the outputs with direct feedthrough, and of which inputs (names in ascending index
        // order): the tip acceleration of every load and of the base (through M⁻¹), the
        // reactions of their own anchor input, the energies holding the ground springs of both
        let all4 = vec!["T_r", "M_r", "y_base", "theta_base"];
        let base = ["y_base", "theta_base"];
        let expected_inputs = |name: &str| -> Vec<&str> {
            match name {
                "a_tip" => all4.clone(),
                "F_base" => vec!["y_base"],
                "M_base" => vec!["theta_base"],
                "E_pot" | "E_ground" | "E_balance" => base.to_vec(),
                _ => vec![],
            }
        };
        let p = |k: usize| format!("p[{k}]");
        let v = |k: usize| format!("v[{k}]");
        let all_p: Vec<String> = (0..=n).map(p).collect();
        let dense: Vec<String> = all_p
            .iter()
            .cloned()
            .chain((0..=n).map(v))
            .chain(["y_m".into(), "v_m".into(), "y_H".into(), "y_R".into()])
            .collect();
        let ordered = |mut s: Vec<String>| {
            s.sort_by_key(|x| index_of(x));
            s
        };
        for (i, deps) in &outputs {
            let var = table.by_vr((*i - 1) as u32).unwrap();
            let name = var.name();
            assert_eq!(name_at(*i), name);
            let (inputs, st) = split(deps, &name);
            assert_eq!(
                inputs,
                expected_inputs(&name),
                "input dependencies of {name}"
            );
            // spot checks of the state part (the runtime test checks all of them)
            let want: Option<Vec<String>> = match name.as_str() {
                // in kinematics = exact the tip height is y_l + l sum sin theta_k: every p
                "y_tip" => Some(all_p.clone()),
                "y_l" => Some(vec![p(0)]),
                "F_base" => Some(vec![p(0), "y_R".into()]),
                "theta[1]" => Some(vec![p(0), p(1)]),
                "a_tip" => Some(dense.clone()),
                "E_grav" | "E_joint" | "eps_rel" => Some(all_p.clone()),
                "y_m" | "v_m" | "E_diss" | "W_ext" | "y_H" | "v_H_now" | "y_R" | "v_R_now"
                | "W_drive" => Some(vec![name.clone()]),
                "N" | "theta_valid" | "F_c_max" | "theta_max" | "alpha_max" => Some(vec![]),
                _ => None,
            };
            if let Some(want) = want {
                assert_eq!(st, ordered(want), "state dependencies of {name}");
            }
        }
        // the derivatives' dependencies, in full
        for ((i, deps), state) in derivatives.iter().zip(&states) {
            let name = name_at(*i).to_string();
            let (inputs, st) = split(deps, &name);
            let (want_inputs, want_states): (Vec<&str>, Vec<String>) = match state.as_str() {
                s if s.starts_with("p[") => (vec![], vec![format!("v{}", &s[1..])]),
                s if s.starts_with("v[") => (all4.clone(), dense.clone()),
                "y_m" => (vec![], vec!["v_m".into()]),
                // the tip's height and velocity read every p and v in kinematics = exact (the
                // XML declares the union of both kinematics' dependencies)
                "v_m" | "E_diss" => (
                    vec![],
                    all_p
                        .iter()
                        .cloned()
                        .chain((0..=n).map(v))
                        .chain(["y_m".into(), "v_m".into()])
                        .collect(),
                ),
                "W_ext" => (
                    vec!["T_r", "M_r"],
                    (1..=n).map(p).chain((0..=n).map(v)).collect(),
                ),
                "y_H" => (vec![], vec!["v_H_now".into()]),
                "v_H_now" => (
                    vec![],
                    all_p.iter().cloned().chain(["y_H".into()]).collect(),
                ),
                // the robot (issue 18): its servo on v_cmd − v_R_now, its reaction F_base
                "y_R" => (vec![], vec!["v_R_now".into()]),
                "v_R_now" => (
                    vec!["y_base"],
                    vec![p(0), "y_R".into(), "v_R_now".into(), "v_cmd".into()],
                ),
                "W_drive" => (vec![], vec!["v_R_now".into(), "v_cmd".into()]),
                "v_cmd" | "t_since_detect" | "t_clock" => (vec![], vec![]),
                other => panic!("unexpected state {other}"),
            };
            assert_eq!(inputs, want_inputs, "input dependencies of {name}");
            assert_eq!(st, ordered(want_states), "state dependencies of {name}");
        }
        // InitialUnknowns = FMPy's rule (validation.py): outputs with initial approx or
        // calculated, plus calculated parameters, plus every state and derivative with initial
        // approx or calculated (fmi-rs wants every derivative: all are calculated)
        let initial = unknowns("InitialUnknowns");
        let expected: Vec<usize> = vars
            .iter()
            .enumerate()
            .filter(|(i, sv)| {
                let c = sv.attr("causality");
                let init = sv.attr("initial").unwrap_or("calculated");
                let calculated = init == "approx" || init == "calculated";
                let state_or_der = is_state(i + 1) || sv.children[0].attr("derivative").is_some();
                (c == Some("output") && calculated)
                    || c == Some("calculatedParameter")
                    || (state_or_der && calculated)
            })
            .map(|(i, _)| i + 1)
            .collect();
        assert_eq!(initial.iter().map(|u| u.0).collect::<Vec<_>>(), expected);
        // and the table agrees
        for (i, _) in &initial {
            let f = table.by_vr((*i - 1) as u32).unwrap().family;
            assert!(
                f.causality == Causality::CalculatedParameter
                    || f.initial == Some(Initial::Calculated)
            );
        }
        for d in &derivatives {
            assert!(
                initial.iter().any(|u| u.0 == d.0),
                "{} initial",
                name_at(d.0)
            );
        }
        assert!(initial.iter().any(|u| u.0 == index_of("h_stable")));
        assert!(initial.iter().any(|u| u.0 == index_of("p[0]")));
        assert!(
            !initial.iter().any(|u| u.0 == index_of("N")),
            "constant output"
        );
    }
}

#[test]
fn guid_is_the_hash_of_the_description_without_it() {
    for n in SIZES {
        let xml = model_description(n);
        let g = guid(n);
        let attr = format!(" guid=\"{g}\"");
        assert_eq!(xml.matches(&attr).count(), 1);
        let without = xml.replacen(&attr, "", 1);
        let mut h = Fnv1a128::new();
        h.update(without.as_bytes());
        let hex = format!("{:032x}", h.finish());
        let expected = format!(
            "{{{}-{}-{}-{}-{}}}",
            &hex[..8],
            &hex[8..12],
            &hex[12..16],
            &hex[16..20],
            &hex[20..]
        );
        assert_eq!(g, expected);
    }
}

#[test]
fn guid_and_description_are_deterministic_and_differ_between_sizes() {
    let guids: Vec<String> = (2..=40).map(guid).collect();
    let unique: HashSet<&String> = guids.iter().collect();
    assert_eq!(unique.len(), guids.len());
    for n in [2, 6, 50] {
        assert_eq!(guid(n), guid(n));
        assert_eq!(model_description(n), model_description(n));
    }
    let g = guid(6);
    assert_eq!(g.len(), 38);
    assert!(g.starts_with('{') && g.ends_with('}'));
}

#[test]
fn links_out_of_range_are_refused() {
    assert!(description::check_fmu_links(1).is_err());
    assert!(description::check_fmu_links(0).is_err());
    assert!(description::check_fmu_links(description::MAX_FMU_LINKS as u64 + 1).is_err());
    assert!(description::check_fmu_links(u64::MAX).is_err());
}

/// The committed `modelDescription/modelDescription.xml` is the generator's output for N = 6.
#[test]
fn committed_model_description_is_up_to_date() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/modelDescription/modelDescription.xml"
    );
    let committed = std::fs::read_to_string(path).unwrap_or_default();
    let generated = model_description(6);
    if committed != generated {
        let first = committed
            .lines()
            .zip(generated.lines())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| committed.lines().count().min(generated.lines().count()));
        panic!(
            "{path} is out of date (first difference at line {}:\n  committed: {:?}\n  generated: {:?})\n\
             regenerate it with:\n  cargo run --bin sstruct-fmu -- --xml --out modelDescription/modelDescription.xml",
            first + 1,
            committed.lines().nth(first).unwrap_or("<end of file>"),
            generated.lines().nth(first).unwrap_or("<end of file>"),
        );
    }
}

#[test]
fn dependency_lists_are_exact_up_to_their_bound_and_all_knowns_past_it() {
    // der(v[0]) depends on 2 (N + 1) + 4 states and 4 inputs: listed at N = 200 (410 + 4), left
    // out (= every known) at N = 300 (610 + 4 > MAX_LISTED_DEPENDENCIES)
    for (n, listed) in [(200, true), (300, false)] {
        let xml = model_description(n);
        let root = parse(&xml);
        let table = Table::new(n);
        let index = (table.by_name("der(v[0])").unwrap().vr + 1).to_string();
        let row = root
            .child("ModelStructure")
            .and_then(|s| s.child("Derivatives"))
            .expect("Derivatives")
            .all("Unknown")
            .find(|u| u.attr("index") == Some(index.as_str()))
            .expect("der(v[0]) is a Derivatives row");
        match row.attr("dependencies") {
            Some(d) => {
                assert!(listed, "N = {n}");
                let count = d.split_whitespace().count();
                assert_eq!(count, 2 * (n + 1) + 4 + 4);
                assert!(count <= description::MAX_LISTED_DEPENDENCIES);
            }
            None => assert!(!listed, "N = {n}: dependencies missing"),
        }
    }
}
