//! Invalid parameters give the specific `ParamError` (name and reason), never a panic —
//! directly, through `Simulation::new`, and for absurd structure sizes.

mod model_support;

use model_support::SplitMix64;
use sstruct::integrate::{InitError, StepError, MAX_STEP_WORK};
use sstruct::model::params::{ParamError, Rule, MAX_LINKS, RULES};
use sstruct::{Loads, Params, Simulation};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Sets the real parameter `name` (FMU name) to `v`; per-joint families at joint `joint`
/// (0-based).
fn set(p: &mut Params, name: &str, joint: usize, v: f64) {
    match name {
        "l" => p.l = v,
        "m" => p.m = v,
        "J" => p.j = v,
        "c0" => p.c0 = v,
        "g" => p.g = v,
        "k_gnd_l" => p.k_gnd_l = v,
        "k_gnd_r" => p.k_gnd_r = v,
        "k" => p.k[joint] = v,
        "M0" => p.m0[joint] = v,
        "f" => p.f[joint] = v,
        "h_int" => p.h_int = v,
        "m_d" => p.m_d = v,
        "k_d" => p.k_d = v,
        "c_d" => p.c_d = v,
        "drop_height" => p.drop_height = v,
        "L_d" => p.l_d = v,
        "m_H" => p.m_h = v,
        "K_H" => p.k_h = v,
        "v_H" => p.v_h = v,
        "d_H" => p.d_h = v,
        "alpha_stop" => p.alpha_stop[joint] = v,
        "k_stop" => p.k_stop = v,
        "m_R" => p.m_r = v,
        "v_R" => p.v_r = v,
        "omega_R" => p.omega_r = v,
        "F_R_max" => p.f_r_max = v,
        "F_detect" => p.f_detect = v,
        "alpha_detect" => p.alpha_detect = v,
        "t_react" => p.t_react = v,
        "a_brake" => p.a_brake = v,
        other => panic!("test does not know parameter {other}"),
    }
}

fn is_per_joint(name: &str) -> bool {
    matches!(name, "k" | "M0" | "f" | "alpha_stop")
}

/// Every rule of every parameter, violated each way it can be, gives exactly the expected
/// variant naming exactly that parameter (1-based joint index), both from `validate` and
/// through `Simulation::new`.
#[test]
fn each_violation_gives_its_specific_error() {
    let mut checked = 0;
    for &(name, rule) in RULES {
        let mut bad: Vec<(f64, &str)> = vec![
            (f64::NAN, "NotFinite"),
            (f64::INFINITY, "NotFinite"),
            (f64::NEG_INFINITY, "NotFinite"),
        ];
        match rule {
            Rule::Positive => bad.extend([
                (0.0, "NotPositive"),
                (-0.0, "NotPositive"),
                (-1.0, "NotPositive"),
            ]),
            Rule::NonNegative => bad.extend([(-1e-300, "Negative"), (-2.5, "Negative")]),
            Rule::Finite => {}
        }
        for (v, variant) in bad {
            let mut p = Params::paper_rig();
            let joint = 2;
            set(&mut p, name, joint, v);
            let expected_name = if is_per_joint(name) {
                format!("{name}[{}]", joint + 1)
            } else {
                name.to_string()
            };
            let e = p.validate().unwrap_err();
            let got_variant = match &e {
                ParamError::NotFinite { value, .. }
                | ParamError::NotPositive { value, .. }
                | ParamError::Negative { value, .. } => {
                    assert!(value.to_bits() == v.to_bits() || (value.is_nan() && v.is_nan()));
                    format!("{e:?}")
                        .split_whitespace()
                        .next()
                        .unwrap()
                        .to_string()
                }
                other => panic!("{name} = {v}: unexpected {other:?}"),
            };
            assert_eq!(got_variant, variant, "{name} = {v}");
            assert_eq!(e.name(), expected_name);
            assert!(e.to_string().starts_with(&expected_name), "{e}");
            match Simulation::new(p, Loads::default(), 0.0) {
                Err(InitError::Param(e2)) => assert_eq!(e2.to_string(), e.to_string()),
                other => panic!("{name} = {v}: Simulation::new gave {other:?}"),
            }
            checked += 1;
        }
    }
    assert!(checked >= 60, "only {checked} cases");
}

/// Structure sizes: too few and absurdly many links are refused by `Params::for_links` before
/// anything is allocated (`usize::MAX` would abort the process if it were), and inconsistent
/// vector lengths name the vector.
#[test]
fn structure_size_and_lengths_are_checked() {
    for n in [0, 1] {
        assert_eq!(
            Params::for_links(n).unwrap_err(),
            ParamError::TooFewLinks(n)
        );
    }
    for n in [MAX_LINKS + 1, usize::MAX / 2, usize::MAX] {
        let e = Params::for_links(n).unwrap_err();
        assert_eq!(e, ParamError::TooManyLinks(n));
        assert_eq!(e.name(), "N");
    }
    assert_eq!(Params::for_links(2).unwrap().joints(), 1);
    assert_eq!(
        Params::for_links(MAX_LINKS).unwrap().m0.len(),
        MAX_LINKS - 1
    );
    // a hand-edited N with the 6-link vectors
    for (n, err) in [
        (usize::MAX, ParamError::TooManyLinks(usize::MAX)),
        (1, ParamError::TooFewLinks(1)),
        (
            7,
            ParamError::WrongLength {
                name: "k",
                expected: 6,
                got: 5,
            },
        ),
    ] {
        let p = Params {
            n,
            ..Params::defaults(6)
        };
        match Simulation::new(p, Loads::default(), 0.0) {
            Err(InitError::Param(e)) => assert_eq!(e, err),
            other => panic!("N = {n}: {other:?}"),
        }
    }
    let mut p = Params::defaults(6);
    p.q_start.push(0.0);
    assert_eq!(
        p.validate().unwrap_err(),
        ParamError::WrongLength {
            name: "q_start",
            expected: 7,
            got: 8
        }
    );
}

/// Non-finite start loads or start time, and non-finite or backward advances, are refused with
/// their own errors.
#[test]
fn non_finite_inputs_are_refused() {
    let p = Params::defaults(6);
    for (loads, t0, name) in [
        (Loads::tip(f64::NAN, 0.0), 0.0, "T_r"),
        (Loads::tip(0.0, f64::INFINITY), 0.0, "M_r"),
        (Loads::default(), f64::NAN, "time"),
    ] {
        match Simulation::new(p.clone(), loads, t0) {
            Err(InitError::NonFiniteInput(n, _)) => assert_eq!(n, name),
            other => panic!("{other:?}"),
        }
    }
    let mut sim = Simulation::new(p, Loads::default(), 0.0).unwrap();
    let x0 = sim.state().to_vec();
    for t_end in [f64::NAN, f64::INFINITY, 0.0, -1.0] {
        assert!(matches!(
            sim.advance_to(t_end),
            Err(StepError::BadInterval { .. })
        ));
    }
    sim.set_loads(Loads::tip(f64::NAN, 0.0));
    assert!(matches!(
        sim.advance_to(1e-3),
        Err(StepError::NonFiniteInput("T_r", _))
    ));
    assert_eq!(sim.state(), &x0[..]);
    assert_eq!(sim.time(), 0.0);
}

/// Random absurd parameter sets (each real parameter in turn pushed to an extreme, valid or not,
/// and several at once) never panic: `Simulation::new` either refuses them with an error naming
/// a parameter that was changed (or `h_int`, whose limit they moved, or the statics), or builds
/// a simulation whose first step succeeds, reports divergence, or refuses an interval needing
/// more substeps than one call may take.
#[test]
fn absurd_parameters_never_panic() {
    let extremes = [
        0.0,
        -0.0,
        -1.0,
        1e-300,
        1e-12,
        1e12,
        1e300,
        f64::MAX,
        f64::MIN_POSITIVE,
        f64::NAN,
        f64::INFINITY,
    ];
    let mut rng = SplitMix64::new(0xbad_9a7a);
    for case in 0..400 {
        let mut p = if case % 2 == 0 {
            Params::paper_rig()
        } else {
            Params::defaults(3)
        };
        let mut changed = Vec::new();
        for _ in 0..1 + (rng.next_u64() % 3) {
            let (name, _) = RULES[(rng.next_u64() % RULES.len() as u64) as usize];
            let v = extremes[(rng.next_u64() % extremes.len() as u64) as usize];
            let joint = (rng.next_u64() % p.joints() as u64) as usize;
            set(&mut p, name, joint, v);
            changed.push(name);
        }
        let label = format!("{changed:?} in {p:?}");
        let result = catch_unwind(AssertUnwindSafe(|| {
            match Simulation::new(p.clone(), Loads::tip(1.0, 0.0), 0.0) {
                Err(InitError::Param(e)) => {
                    let family = e.name().split('[').next().unwrap().to_string();
                    // the node mass matrix is a constraint on m, J and l together: its error
                    // names one of them, and one of them must have been changed
                    let mass = matches!(e, ParamError::MassSingular { .. })
                        && ["m", "J", "l"].iter().any(|n| changed.contains(n));
                    assert!(
                        changed.contains(&family.as_str()) || family == "h_int" || mass,
                        "error {e} names an unchanged parameter"
                    );
                }
                Err(InitError::Statics(_)) => {}
                Err(other) => panic!("unexpected {other:?}"),
                Ok(mut sim) => {
                    // 1e-4 s, but never more than 1e5 substeps of work where the call is allowed
                    // (h_int = 1e-12 would be 1e8 substeps, minutes); a refused count stays
                    let h = sim.params().h_int;
                    let nodes = sim.params().n as f64 + 1.0;
                    let allowed = 1e-4 / h * nodes <= MAX_STEP_WORK as f64;
                    let t_end = if allowed { 1e-4f64.min(1e5 * h) } else { 1e-4 };
                    match sim.advance_to(t_end) {
                        // a tiny h_int can make 1e-4 s more substeps than one call may take
                        Ok(_)
                        | Err(
                            StepError::Diverged { .. }
                            | StepError::BadInterval { .. }
                            | StepError::TooMuchWork { .. },
                        ) => {}
                        Err(other) => panic!("unexpected {other:?}"),
                    }
                    let _ = sim.outputs();
                }
            }
        }));
        assert!(result.is_ok(), "panicked on {label}");
    }
}

/// A node mass matrix that double precision cannot factor (each of m, J, l valid on its own) is
/// refused, never integrated into garbage, naming the parameter of the dominant term (`m` for
/// `m/4 ≥ J/l²`, else `J`, or `l` when `l²` underflows) and giving both terms.
#[test]
fn a_mass_matrix_lost_to_round_off_is_refused_by_name() {
    for (name, set) in [
        ("J", (|p: &mut Params| p.j = 1e300) as fn(&mut Params)),
        ("l", |p: &mut Params| p.l = 1e-160),
        // J/l² dominates a vanishing m/4
        ("J", |p: &mut Params| p.m = 1e-300),
        ("m", |p: &mut Params| p.j = 1e-20),
        ("m", |p: &mut Params| p.m = 1.7e308),
        // subnormal pivots: finite and positive, with infinite reciprocals
        ("m", |p: &mut Params| {
            p.m = 4e-310;
            p.j = 1e-312;
        }),
    ] {
        let mut p = Params::paper_rig();
        set(&mut p);
        match Simulation::new(p, Loads::default(), 0.0) {
            Err(InitError::Param(e @ ParamError::MassSingular { .. })) => {
                assert_eq!(e.name(), name, "{e}");
                assert!(
                    e.to_string().contains("singular in double precision")
                        && e.to_string().contains("J/l^2 = "),
                    "{e}"
                );
            }
            Err(other) => panic!("{name}: expected MassSingular, got {other}"),
            Ok(_) => panic!("{name}: a singular mass matrix was accepted"),
        }
    }
}
