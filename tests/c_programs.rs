//! The C and C++ programs of `examples/c/`, compiled by the system compiler with warnings as
//! errors against the committed `include/sstruct.h`, linked to the real `libsstruct.so`, run,
//! and their output checked against the Rust core.

mod c_support;

use c_support::{build, declarations, field, lib_dir, root, run, Lang};
use sstruct::{Loads, Params, Simulation};
use std::process::Command;

/// Peak cable force, its time, lowest tip height and its time over `steps` steps of `dt` of
/// the paper's rig, stepped by the Rust core exactly as `impact.c` steps the C API.
fn rust_impact(dt: f64, steps: u64) -> (f64, f64, f64, f64) {
    let mut sim = Simulation::new(Params::paper_rig(), Loads::default(), 0.0).expect("valid rig");
    let o = sim.outputs();
    let (mut peak, mut t_peak, mut y_min, mut t_min) = (o.f_d, 0.0, o.y_tip, 0.0);
    for _ in 0..steps {
        sim.advance(dt).expect("the paper's rig is stable");
        let o = sim.outputs();
        if o.f_d > peak {
            (peak, t_peak) = (o.f_d, sim.time());
        }
        if o.y_tip < y_min {
            (y_min, t_min) = (o.y_tip, sim.time());
        }
    }
    (peak, t_peak, y_min, t_min)
}

#[test]
fn impact_c_agrees_with_the_rust_core() {
    let Some(exe) = build(Lang::C, "impact.c", "impact", true, &[]) else {
        return;
    };
    let out = run(&exe, &["1", "1e-4"]);
    let text = String::from_utf8_lossy(&out.stdout);
    eprintln!("impact.c:\n{text}{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(field(&text, "steps"), 10_000.0);
    let (peak, t_peak, y_min, t_min) = rust_impact(1e-4, 10_000);
    // The C program runs the very same compiled Rust code (Instance over Simulation) with the
    // same sequence of floating-point operations, so the results agree to rounding; 1e-12
    // relative leaves room only for printing/parsing (17 significant digits round-trip exactly).
    for (key, rust) in [
        ("peak_F_d", peak),
        ("t_peak", t_peak),
        ("min_y_tip", y_min),
        ("t_min", t_min),
    ] {
        let c = field(&text, key);
        assert!(
            (c - rust).abs() <= 1e-12 * rust.abs().max(1e-3),
            "{key}: C API {c:e} vs Rust core {rust:e}"
        );
    }
    // and it is the impact, not a quiet beam: the cable goes taut at the paper's impact time
    // t = 0.225 s (drop_height = g 0.225²/2), so the peak comes after it and the tip dips below
    // its initial static height
    assert!(peak > 1.0, "peak F_d = {peak} N");
    assert!(t_peak > 0.225 && t_peak < 1.0, "t_peak = {t_peak} s");
    assert!(y_min < field(&text, "y_tip_0"), "min y_tip {y_min} m");
    assert!((field(&text, "t_final") - 1.0).abs() < 1e-9);
}

#[test]
fn collision_c_sets_the_new_variables_by_name_and_agrees_with_the_rust_core() {
    let Some(exe) = build(Lang::C, "collision.c", "collision", true, &[]) else {
        return;
    };
    let out = run(&exe, &["0.6", "75000", "3", "0.05"]);
    let text = String::from_utf8_lossy(&out.stdout);
    let err = String::from_utf8_lossy(&out.stderr);
    eprintln!("collision.c:\n{text}{err}");
    assert!(
        err.contains("v_H"),
        "the refusal names the parameter: {err}"
    );
    // the same run in the Rust core
    let p = Params {
        contact: true,
        m_h: 0.6,
        k_h: 75e3,
        v_h: 3.0,
        alpha_stop: vec![0.05; 5],
        ..Params::defaults(6)
    };
    let mut sim = Simulation::new(p, Loads::default(), 0.0).unwrap();
    for k in 1..=30 {
        sim.set_loads(Loads {
            y_base: 1e-4 * k as f64,
            ..Loads::default()
        });
        sim.advance(1e-3).unwrap();
    }
    let o = sim.outputs();
    // same compiled code, same operations: equal to printing (17 significant digits)
    for (key, rust) in [
        ("F_c_max", o.f_c_max),
        ("theta_max", o.theta_max),
        ("alpha_max", o.alpha_max),
        ("F_base", o.f_base),
        ("M_base", o.m_base),
        ("y_l", o.y_l),
        ("E_balance", o.energies.balance()),
    ] {
        let c = field(&text, key);
        assert!(
            (c - rust).abs() <= 1e-12 * rust.abs().max(1e-3),
            "{key}: C API {c:e} vs Rust core {rust:e}"
        );
    }
    // a real collision, below the energy bound, held by the stops
    let bound = field(&text, "bound");
    assert!(field(&text, "F_c_max") > 0.1 * bound && field(&text, "F_c_max") <= bound);
    assert!(field(&text, "alpha_max") > 0.05);
}

#[test]
fn every_exported_sstruct_symbol_is_declared_in_the_header() {
    let lib = lib_dir().join("libsstruct.so");
    let nm = match Command::new("nm")
        .arg("-D")
        .arg("--defined-only")
        .arg(&lib)
        .output()
    {
        Ok(o) if o.status.success() => o,
        other => panic!("cannot run nm -D on {}: {other:?}", lib.display()),
    };
    let exported: std::collections::BTreeSet<String> = String::from_utf8_lossy(&nm.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().last())
        .filter(|s| s.starts_with("sstruct_"))
        .map(str::to_string)
        .collect();
    let header = std::fs::read_to_string(root().join("include/sstruct.h")).expect("header");
    let declared: std::collections::BTreeSet<String> = declarations(&header).into_iter().collect();
    assert_eq!(
        exported, declared,
        "libsstruct.so exports (left) and sstruct.h declares (right) different sstruct_* functions"
    );
}

#[test]
fn bad_input_c_gets_documented_codes_and_messages() {
    let Some(exe) = build(Lang::C, "bad_input.c", "bad_input", true, &[]) else {
        return;
    };
    let out = run(&exe, &[]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(!text.contains("FAIL"), "bad_input.c:\n{text}");
    let ok = text.lines().filter(|l| l.starts_with("ok ")).count();
    // one line per check in bad_input.c; a check silently lost would lower the count
    assert!(ok >= 90, "only {ok} checks ran:\n{text}");
    assert!(text.contains(&format!("{ok} passed, 0 failed")), "{text}");
}

#[test]
fn header_compiles_and_links_as_cpp() {
    let Some(exe) = build(Lang::Cxx, "header_cpp.cpp", "header_cpp", true, &[]) else {
        return;
    };
    let out = run(&exe, &[]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(field(&text, "n_links"), 6.0);
    assert_eq!(field(&text, "n_alpha"), 5.0);
    // step_to(k * 1e-3) lands on the requested time exactly
    assert_eq!(field(&text, "time"), 0.1);
    // the same run in the Rust core: a 1 N tip load from the (loaded) equilibrium, 100 steps
    let mut inst = sstruct::instance::Instance::new(6).unwrap();
    inst.set_by_name("T_r", 1.0).unwrap();
    inst.initialize().unwrap();
    for k in 1..=100 {
        inst.advance(inst.time(), k as f64 * 1e-3).unwrap();
    }
    let y_tip = inst.get_by_name("y_tip").unwrap();
    // same compiled code, same operations: equal to rounding (see impact_c_agrees…)
    assert!(
        (field(&text, "y_tip") - y_tip).abs() <= 1e-12 * y_tip.abs(),
        "{text}"
    );
    assert_eq!(field(&text, "y_tip_clone"), field(&text, "y_tip"));
    for i in 1..=5 {
        let a = inst.get_by_name(&format!("alpha[{i}]")).unwrap();
        let c = field(&text, &format!("alpha_{i}"));
        assert!(
            (c - a).abs() <= 1e-12 * a.abs().max(1e-9),
            "alpha[{i}]: {c} vs {a}"
        );
    }
    // a downward load bends the tip below the unloaded beam's rest height
    assert!(y_tip < 0.0);
}

#[test]
fn distinct_handles_run_in_parallel_threads_independently() {
    let Some(exe) = build(Lang::C, "threads.c", "threads", true, &["-pthread"]) else {
        return;
    };
    let out = run(&exe, &[]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(field(&text, "identical"), 1.0, "{text}");
    // the four loads give four different beams: the threads did not all compute one model
    let y: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("load "))
        .map(|l| l.split_whitespace().nth(3).unwrap_or(""))
        .collect();
    assert_eq!(y.len(), 4, "{text}");
    for i in 0..4 {
        for j in 0..i {
            assert_ne!(y[i], y[j], "{text}");
        }
    }
}

#[test]
fn static_curve_c_is_the_core_statics() {
    let Some(exe) = build(Lang::C, "static_curve.c", "static_curve", true, &[]) else {
        return;
    };
    let out = run(&exe, &[]);
    let text = String::from_utf8_lossy(&out.stdout);
    let points: Vec<(f64, f64)> = text
        .lines()
        .filter_map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            (w.len() == 4 && w[0] == "T_r").then(|| (w[1].parse().unwrap(), w[3].parse().unwrap()))
        })
        .collect();
    assert_eq!(points.len(), 21, "{text}");
    let loads: Vec<f64> = points.iter().map(|p| p.0).collect();
    let chain = sstruct::model::chain::Chain::new(&Params::defaults(6)).unwrap();
    let core = sstruct::model::statics::stiffness_curve(&chain, &loads, 0.0).unwrap();
    for ((t, d), p) in points.iter().zip(&core) {
        // the C API calls this very function (continuation over the same loads)
        assert_eq!(*d, p.deflection, "T_r = {t}");
    }
    // Fig. 11's shape: the deflection decreases with the load through zero at T_r = 0, and the
    // beam is far softer past the preload (≈3 N) than below it
    assert!(points.windows(2).all(|w| w[1].1 < w[0].1), "{text}");
    let soft = field(&text, "stiffness_6N");
    let stiff = field(&text, "stiffness_2N");
    assert!(
        stiff > 10.0 * soft,
        "stiffness below yield {stiff} N/m, above {soft} N/m"
    );
}

#[test]
fn robot_c_sets_the_robot_by_name_refuses_bad_values_and_agrees_with_the_rust_core() {
    let Some(exe) = build(Lang::C, "robot.c", "robot", true, &[]) else {
        return;
    };
    let out = run(&exe, &[]);
    let text = String::from_utf8_lossy(&out.stdout);
    let err = String::from_utf8_lossy(&out.stderr);
    eprintln!("robot.c:\n{text}{err}");
    for name in [
        "m_R",
        "v_R",
        "omega_R",
        "F_R_max",
        "F_detect",
        "alpha_detect",
        "t_react",
        "a_brake",
    ] {
        assert!(
            err.lines()
                .any(|l| l.starts_with(&format!("refused: sstruct_set: {name} = "))),
            "the refusal names {name}: {err}"
        );
    }
    // the same run in the Rust core
    let p = Params {
        contact: true,
        clamped: true,
        m_h: 0.6,
        k_h: 75e3,
        v_h: 0.0,
        d_h: 1e-3,
        k_gnd_l: 1e9,
        k_gnd_r: 1e7,
        g: 0.0,
        robot: true,
        omega_r: 1e4,
        f_r_max: 1e9,
        v_r: 0.05,
        f_detect: 20.0,
        t_react: 0.02,
        a_brake: 5.0,
        h_int: 2e-6,
        locate_events: true,
        k: vec![1e7; 5],
        ..Params::defaults(6)
    };
    let mut sim = Simulation::new(p, Loads::default(), 0.0).unwrap();
    for k in 1..=66 {
        sim.advance_to(1e-3 * k as f64).unwrap();
    }
    let o = sim.outputs();
    for (key, rust) in [
        ("F_c_max", o.f_c_max),
        ("F_c_end", o.robot.f_c_end),
        ("t_detect", o.robot.t_detect),
        ("d_R", o.robot.d_r),
        ("detected", 1.0),
        ("stopped", 1.0),
        ("E_balance", o.energies.balance()),
    ] {
        let c = field(&text, key);
        assert!(
            (c - rust).abs() <= 1e-12 * rust.abs().max(1e-3),
            "{key}: C API {c:e} vs Rust core {rust:e}"
        );
    }
    // the clamped stop's closed form (tests/model_robot.rs argues the 2 %)
    let formula = field(&text, "formula");
    assert!((field(&text, "F_c_end") / formula - 1.0).abs() <= 0.02);
}
