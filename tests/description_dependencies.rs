//! The ModelStructure's `dependencies` are what the FMU does. After a step, changing an input
//! (without stepping) changes exactly the outputs and state derivatives the XML says depend on
//! it, bit for bit; changing one continuous state (`Simulation::set_continuous_states`, as
//! `fmi2SetContinuousStates` will) never changes an unknown that does not declare it, and every
//! declared state dependency is seen to act in at least one of the configurations at N = 6.

mod common;

use common::state_names;
use sstruct::description::model_description;
use sstruct::instance::Instance;
use sstruct::variables::Causality;
use std::collections::HashSet;

/// `(name, declared dependencies by name)` of every `<Unknown>` in `tag` of the generated XML.
fn declared(xml: &str, names: &[String], tag: &str) -> Vec<(String, Vec<String>)> {
    let open = format!("<{tag}>");
    let close = format!("</{tag}>");
    let part = &xml[xml.find(&open).unwrap()..xml.find(&close).unwrap()];
    part.lines()
        .filter_map(|l| {
            let index: usize = l
                .split("index=\"")
                .nth(1)?
                .split('"')
                .next()?
                .parse()
                .ok()?;
            let deps = l.split("dependencies=\"").nth(1)?.split('"').next()?;
            let deps = deps
                .split_whitespace()
                .map(|d| names[d.parse::<usize>().unwrap() - 1].clone())
                .collect();
            Some((names[index - 1].clone(), deps))
        })
        .collect()
}

/// The outputs and then the state derivatives with their declared dependencies.
fn unknowns(n: usize) -> Vec<(String, Vec<String>)> {
    let xml = model_description(n);
    let names: Vec<String> = xml
        .lines()
        .filter_map(|l| {
            let rest = l.trim_start().strip_prefix("<ScalarVariable name=\"")?;
            Some(rest[..rest.find('"')?].to_string())
        })
        .collect();
    let mut u = declared(&xml, &names, "Outputs");
    u.extend(declared(&xml, &names, "Derivatives"));
    u
}

#[test]
fn unknowns_change_with_an_input_or_a_state_exactly_when_they_declare_it() {
    // (N, impactor, body region with an end stop on every joint, robot, time of the check,
    // kinematics: 1 small_angle, 2 exact)
    let configs = [
        // the short beam settles fast: check it while it still moves
        (2, false, false, false, 0.05, 1.0),
        (6, false, false, false, 0.3, 1.0),
        // the cable taut (from 0.225 s until the mass rebounds)
        (6, true, false, false, 0.25, 1.0),
        // in contact from about 0.1 s (gap 1 mm at 0.01 m/s) until the body rebounds
        (6, false, true, false, 0.12, 1.0),
        // the robot (issue 18) at 0.25 m/s: in contact from 4 ms, the yield detected a few
        // ms later, braking from 5 ms after that for 50 ms; checked while it brakes
        (6, false, true, true, 0.03, 1.0),
        (12, false, false, false, 0.3, 1.0),
        // the exact chain (issue 17), whose tip reads every state: the XML declares the union
        // of both kinematics' dependencies
        (6, false, false, false, 0.3, 2.0),
        (6, true, false, false, 0.25, 2.0),
        (6, false, true, false, 0.12, 2.0),
        (6, false, true, true, 0.03, 2.0),
    ];
    // (unknown, state) pairs seen to act at N = 6, over its configurations
    let mut seen: HashSet<(String, String)> = HashSet::new();
    // the unknowns of the robot (issue 18), constant with it off, and the inputs seen to act
    // on them
    let robot_only = ["der(v_R_now)"];
    let mut seen_inputs: HashSet<(String, String)> = HashSet::new();
    for (n, impactor, contact, robot, t_check, kinematics) in configs {
        let mut inst = Instance::new(n).unwrap();
        inst.set_by_name("kinematics", kinematics).unwrap();
        if impactor {
            inst.set_by_name("impactor", 1.0).unwrap();
        }
        if contact {
            // the stops engaged (0.002 rad)
            inst.set_by_name("contact", 1.0).unwrap();
            inst.set_by_name("v_H", 0.01).unwrap();
            for i in 1..n {
                inst.set_by_name(&format!("alpha_stop[{i}]"), 0.002)
                    .unwrap();
            }
        }
        if robot {
            for (name, value) in [("robot", 1.0), ("alpha_detect", 1e-3), ("t_react", 5e-3)] {
                inst.set_by_name(name, value).unwrap();
            }
        }
        // at rest at the equilibrium under T_r, then a step of the tip torque (so that the
        // power of M_r in der(W_ext) sees omega_tip): the beam moves and every unknown is
        // generic at the check
        inst.set_by_name("T_r", 0.5).unwrap();
        inst.initialize().unwrap();
        inst.set_by_name("M_r", 0.05).unwrap();
        inst.advance(0.0, t_check).unwrap();
        if robot {
            assert_eq!(
                (
                    inst.get_by_name("detected").unwrap(),
                    inst.get_by_name("stopped").unwrap()
                ),
                (1.0, 0.0),
                "the robot brakes at the check"
            );
        }
        // the mode the laws give here (the cable taut, the contact closed), as a Model
        // Exchange importer has it after handling the events: the held mode the derivatives
        // use is the laws' own
        inst.simulation_mut().unwrap().update_mode();
        let unknowns = unknowns(n);
        let table = inst.table().clone();
        let outputs = table
            .iter()
            .filter(|v| v.family.causality == Causality::Output)
            .count();
        let m = sstruct::integrate::exchange::continuous_state_count(n);
        assert_eq!(unknowns.len(), outputs + m);
        let read = |inst: &Instance| -> Vec<f64> {
            unknowns
                .iter()
                .map(|(name, _)| inst.get_by_name(name).unwrap())
                .collect()
        };
        let before = read(&inst);
        for (input, value) in [
            ("T_r", 1.5),
            ("M_r", -0.2),
            ("y_base", 2e-3),
            ("theta_base", -0.01),
        ] {
            let old = inst.get_by_name(input).unwrap();
            inst.set_by_name(input, value).unwrap();
            let after = read(&inst);
            for ((name, deps), (b, a)) in unknowns.iter().zip(before.iter().zip(&after)) {
                if deps.iter().any(|d| d == input) {
                    // a direct feedthrough must be visible, far above rounding: an
                    // acceleration changes by the input over an effective mass, a power by
                    // the input times a velocity (tiny where the beam has come to rest);
                    // the robot's only with the robot on (seen in at least one configuration)
                    let visible = (a - b).abs() > 1e-6 * a.abs().max(b.abs()).max(1.0)
                        || (a - b).abs() > 0.5 * a.abs().max(b.abs());
                    if robot_only.contains(&name.as_str()) {
                        if visible {
                            seen_inputs.insert((name.clone(), input.to_string()));
                        }
                    } else {
                        assert!(
                            visible,
                            "N={n}: {name} declares {input} but did not change ({b} -> {a})"
                        );
                    }
                } else {
                    assert_eq!(
                        a.to_bits(),
                        b.to_bits(),
                        "N={n}: {name} changed with {input} ({b} -> {a}) but declares {deps:?}"
                    );
                }
            }
            inst.set_by_name(input, old).unwrap();
            assert_eq!(
                read(&inst),
                before,
                "restoring {input} restores the unknowns"
            );
        }
        // the continuous states, one at a time
        let mut x = vec![0.0; m];
        inst.simulation().unwrap().continuous_states(&mut x);
        for (s, state) in state_names(n).iter().enumerate() {
            assert_eq!(
                inst.get_by_name(state).unwrap().to_bits(),
                x[s].to_bits(),
                "N={n}: {state}"
            );
            let mut moved = x.clone();
            moved[s] += 1e-6 * x[s].abs().max(1.0);
            let sim = inst.simulation_mut().unwrap();
            sim.set_continuous_states(&moved).unwrap();
            let after = read(&inst);
            for ((name, deps), (b, a)) in unknowns.iter().zip(before.iter().zip(&after)) {
                if deps.iter().any(|d| d == state) {
                    if a.to_bits() != b.to_bits() && n == 6 {
                        seen.insert((name.clone(), state.clone()));
                    }
                } else {
                    assert_eq!(
                        a.to_bits(),
                        b.to_bits(),
                        "N={n}: {name} changed with the state {state} ({b} -> {a}) but \
                         declares {deps:?}"
                    );
                }
            }
            let sim = inst.simulation_mut().unwrap();
            sim.set_continuous_states(&x).unwrap();
            assert_eq!(
                read(&inst),
                before,
                "restoring {state} restores the unknowns"
            );
        }
    }
    // every declared state dependency acts somewhere at N = 6 (the cable's only with the
    // impactor, the contact's and the stops' only with the body region), except the cable's
    // elongation in der(E_diss): its dissipation (F_d - k_d e) de/dt is c_d (de/dt)^2 while
    // the cable pulls and -k_d e de/dt only while its force is clipped at 0 (the drop mass
    // rebounding faster than the cable relaxes), a regime this run never enters
    // Likewise the robot's terms that act only once it has stopped (the run checks it while
    // it brakes): F_c_end, which reads the tip (every p in the exact chain) and y_H; and the
    // exact chain's y_l = p[0], which enters der(E_diss) through e alone
    let only_when_clipped: Vec<String> = [
        "der(E_diss) on p[6]",
        "der(E_diss) on y_m",
        "der(E_diss) on p[0]",
        "F_c_end on y_H",
    ]
    .into_iter()
    .map(String::from)
    .chain((0..=6).map(|k| format!("F_c_end on p[{k}]")))
    .collect();
    let mut unseen = Vec::new();
    for (name, deps) in unknowns(6) {
        for d in deps.iter().filter(|d| state_names(6).contains(d)) {
            let pair = format!("{name} on {d}");
            if !seen.contains(&(name.clone(), d.clone())) && !only_when_clipped.contains(&pair) {
                unseen.push(pair);
            }
        }
    }
    assert!(
        unseen.is_empty(),
        "declared but never seen to act: {unseen:?}"
    );
    assert!(
        seen_inputs.contains(&("der(v_R_now)".to_string(), "y_base".to_string())),
        "der(v_R_now) never seen to feel y_base"
    );
}
