//! FMI 3.0 Model Exchange through the exported `fmi3*` functions, in process: the derivative
//! the Co-Simulation core integrates (bit for bit at the same state, for the default `N` and
//! an `N` set in Configuration Mode), the counts, the event indicators as functions and as the
//! variable `z`, the directional and adjoint derivatives over whole array variables
//! (⟨w, J d⟩ = ⟨Jᵀ w, d⟩), and refusals across the two interfaces.

use sstruct::description3::{state_derivatives, token};
use sstruct::fmi3::functions::*;
use sstruct::fmi3::types::*;
use sstruct::integrate::exchange::{continuous_state_count, event_indicator_count, exchanged};
use sstruct::model::chain::Chain;
use sstruct::variables::Var;
use sstruct::variables3::{vr_of, Z_VR};
use sstruct::{Loads, Params, Simulation};
use std::cell::RefCell;
use std::ffi::{c_void, CStr, CString};
use std::os::raw::c_char;
use std::ptr;

unsafe extern "C" fn logger(env: *mut c_void, _: fmi3Status, _: *const c_char, msg: *const c_char) {
    let log = &*(env as *const RefCell<Vec<String>>);
    log.borrow_mut()
        .push(CStr::from_ptr(msg).to_string_lossy().into_owned());
}

/// One FMI 3.0 instance and its log.
struct Inst {
    c: fmi3Instance,
    n: usize,
    log: Box<RefCell<Vec<String>>>,
}

impl Drop for Inst {
    fn drop(&mut self) {
        unsafe { fmi3FreeInstance(self.c) }
    }
}

impl Inst {
    /// A new instance (Model Exchange or Co-Simulation), `N` set in Configuration Mode unless
    /// it is the default 6, `impactor` on.
    fn new(me: bool, n: usize) -> Inst {
        let log = Box::new(RefCell::new(Vec::new()));
        let env = &*log as *const RefCell<Vec<String>> as *mut c_void;
        let token = CString::new(token()).unwrap();
        let c = unsafe {
            if me {
                fmi3InstantiateModelExchange(
                    c"me".as_ptr(),
                    token.as_ptr(),
                    ptr::null(),
                    false,
                    false,
                    env,
                    Some(logger),
                )
            } else {
                fmi3InstantiateCoSimulation(
                    c"cs".as_ptr(),
                    token.as_ptr(),
                    ptr::null(),
                    false,
                    false,
                    false,
                    false,
                    ptr::null(),
                    0,
                    env,
                    Some(logger),
                    None,
                )
            }
        };
        assert!(!c.is_null(), "{:?}", log.borrow());
        let inst = Inst { c, n, log };
        unsafe {
            if n != 6 {
                inst.ok(fmi3EnterConfigurationMode(c));
                let vr = vr_of(Var::N);
                inst.ok(fmi3SetUInt64(c, &vr, 1, &(n as u64), 1));
                inst.ok(fmi3ExitConfigurationMode(c));
            }
            let vr = vr_of(Var::Impactor);
            inst.ok(fmi3SetBoolean(c, &vr, 1, &true, 1));
            inst.ok(fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0));
            inst.ok(fmi3ExitInitializationMode(c));
        }
        inst
    }

    fn ok(&self, st: fmi3Status) {
        assert_eq!(st, fmi3OK, "{:?}", self.log.borrow().last());
    }

    fn last(&self) -> String {
        self.log.borrow().last().cloned().unwrap_or_default()
    }

    /// Event Mode: one update (no iteration asked for), then Continuous-Time Mode.
    fn handle_event(&self) {
        let (mut need, mut term, mut nom, mut val, mut def, mut t) =
            (true, true, true, true, true, f64::NAN);
        unsafe {
            self.ok(fmi3UpdateDiscreteStates(
                self.c, &mut need, &mut term, &mut nom, &mut val, &mut def, &mut t,
            ));
            assert!(!(need || term || nom || val || def));
            self.ok(fmi3EnterContinuousTimeMode(self.c));
        }
    }

    fn states(&self) -> Vec<f64> {
        let mut x = vec![f64::NAN; continuous_state_count(self.n)];
        self.ok(unsafe { fmi3GetContinuousStates(self.c, x.as_mut_ptr(), x.len()) });
        x
    }

    fn derivatives(&self) -> Vec<f64> {
        let mut dx = vec![f64::NAN; continuous_state_count(self.n)];
        self.ok(unsafe { fmi3GetContinuousStateDerivatives(self.c, dx.as_mut_ptr(), dx.len()) });
        dx
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Value references of the states, whole variables in the order of the continuous states.
fn state_vrs() -> Vec<u32> {
    [
        Var::P,
        Var::V,
        Var::YM,
        Var::VM,
        Var::EDiss,
        Var::WExt,
        Var::YH,
        Var::VHNow,
        Var::YR,
        Var::VRNow,
        Var::WDrive,
        Var::VCmd,
        Var::TSinceDetect,
        Var::TClock,
    ]
    .map(vr_of)
    .to_vec()
}

fn derivative_vrs() -> Vec<u32> {
    state_derivatives().iter().map(|v| v.vr).collect()
}

#[test]
fn the_derivative_is_the_co_simulation_cores_bit_for_bit_for_the_default_and_a_configured_n() {
    for n in [6, 10] {
        let f = Inst::new(true, n);
        let mut count = 0usize;
        f.ok(unsafe { fmi3GetNumberOfContinuousStates(f.c, &mut count) });
        assert_eq!(count, 2 * (n + 1) + 12);
        f.ok(unsafe { fmi3GetNumberOfEventIndicators(f.c, &mut count) });
        assert_eq!(count, n + 4);
        f.handle_event();
        let p = Params {
            impactor: true,
            ..Params::defaults(n)
        };
        let mut sim = Simulation::new(p.clone(), Loads::default(), 0.0).unwrap();
        let m = continuous_state_count(n);
        assert_eq!(bits(&f.states()), bits(&exchanged(n, sim.state())));
        let chain = Chain::new(&p).unwrap();
        for t in [0.1, 0.23, 0.26, 0.3] {
            sim.advance_to(t).unwrap();
            let x = exchanged(n, sim.state());
            unsafe {
                f.ok(fmi3SetTime(f.c, t));
                f.ok(fmi3SetContinuousStates(f.c, x.as_ptr(), m));
                f.ok(fmi3EnterEventMode(f.c));
            }
            f.handle_event();
            let mut want = vec![0.0; sim.state().len()];
            chain.derivative(sim.state(), Loads::default(), &mut want);
            assert_eq!(
                bits(&f.derivatives()),
                bits(&exchanged(n, &want)),
                "N = {n}, t = {t}"
            );
            // the event indicators, by function and as the variable z
            let mut z = vec![f64::NAN; event_indicator_count(n)];
            f.ok(unsafe { fmi3GetEventIndicators(f.c, z.as_mut_ptr(), z.len()) });
            assert!(z.iter().all(|&z| z >= 0.0), "{z:?}");
            let mut zv = vec![f64::NAN; n + 4];
            f.ok(unsafe { fmi3GetFloat64(f.c, &Z_VR, 1, zv.as_mut_ptr(), n + 4) });
            assert_eq!(bits(&z), bits(&zv));
        }
    }
}

/// A deterministic pseudo-random vector in [-1, 1).
fn noise(len: usize, seed: u64) -> Vec<f64> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    (0..len)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        })
        .collect()
}

/// `⟨w, J d⟩` from fmi3GetDirectionalDerivative and `⟨Jᵀ w, d⟩` from fmi3GetAdjointDerivative,
/// over every state derivative (unknowns) and every state and input (knowns).
fn both_products(f: &Inst, seed: u64) -> (f64, f64) {
    let unknowns = derivative_vrs();
    let mut knowns = state_vrs();
    knowns.extend([Var::TR, Var::MR, Var::YBase, Var::ThetaBase].map(vr_of));
    let m = continuous_state_count(f.n);
    let (nu, nk) = (m, m + 4);
    let d = noise(nk, seed);
    let w = noise(nu, seed + 1);
    let mut jd = vec![f64::NAN; nu];
    let mut jtw = vec![f64::NAN; nk];
    unsafe {
        f.ok(fmi3GetDirectionalDerivative(
            f.c,
            unknowns.as_ptr(),
            unknowns.len(),
            knowns.as_ptr(),
            knowns.len(),
            d.as_ptr(),
            nk,
            jd.as_mut_ptr(),
            nu,
        ));
        f.ok(fmi3GetAdjointDerivative(
            f.c,
            unknowns.as_ptr(),
            unknowns.len(),
            knowns.as_ptr(),
            knowns.len(),
            w.as_ptr(),
            nu,
            jtw.as_mut_ptr(),
            nk,
        ));
    }
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| a * b).sum::<f64>();
    (dot(&w, &jd), dot(&jtw, &d))
}

#[test]
fn directional_and_adjoint_derivatives_agree_over_whole_array_variables() {
    for n in [6, 10] {
        let f = Inst::new(true, n);
        f.handle_event();
        // at a state with the cable taut, where the Jacobian has every term
        let p = Params {
            impactor: true,
            ..Params::defaults(n)
        };
        let mut sim = Simulation::new(p, Loads::default(), 0.0).unwrap();
        sim.advance_to(0.26).unwrap();
        let m = continuous_state_count(n);
        unsafe {
            f.ok(fmi3SetTime(f.c, 0.26));
            f.ok(fmi3SetContinuousStates(f.c, sim.state().as_ptr(), m));
            f.ok(fmi3EnterEventMode(f.c));
        }
        f.handle_event();
        for seed in 1..6 {
            let (a, b) = both_products(&f, seed);
            let scale = a.abs().max(b.abs()).max(1.0);
            assert!(
                (a - b).abs() <= 1e-12 * scale,
                "N = {n}: <w, J d> = {a}, <J^T w, d> = {b}"
            );
        }
    }
    // a Co-Simulation instance answers too, in Step Mode
    let cs = Inst::new(false, 6);
    let (a, b) = both_products(&cs, 7);
    assert!((a - b).abs() <= 1e-12 * a.abs().max(1.0), "{a} {b}");
}

#[test]
fn each_interface_refuses_the_others_functions_and_bad_partials_are_refused_by_name() {
    let me = Inst::new(true, 6);
    let (mut ev, mut term, mut early, mut last) = (false, false, false, 0.0);
    assert_eq!(
        unsafe {
            fmi3DoStep(
                me.c, 0.0, 0.01, false, &mut ev, &mut term, &mut early, &mut last,
            )
        },
        fmi3Error
    );
    // a Co-Simulation instance in a state both machines share
    let cs = Inst::new(false, 6);
    unsafe { fmi3Reset(cs.c) };
    cs.ok(unsafe { fmi3EnterInitializationMode(cs.c, false, 0.0, 0.0, false, 0.0) });
    let mut count = 0usize;
    assert_eq!(
        unsafe { fmi3GetNumberOfContinuousStates(cs.c, &mut count) },
        fmi3Error
    );
    assert!(
        cs.last().contains("is a Model Exchange function"),
        "{}",
        cs.last()
    );
    // an output as unknown, a parameter as known, a wrong element count
    let f = Inst::new(true, 6);
    let (y_tip, p, m0) = (vr_of(Var::YTip), vr_of(Var::P), vr_of(Var::M0));
    let der_v = vr_of(Var::DerV);
    let mut out = [0.0; 8];
    let seed = [1.0; 8];
    let st = unsafe {
        fmi3GetDirectionalDerivative(f.c, &y_tip, 1, &p, 1, seed.as_ptr(), 7, out.as_mut_ptr(), 1)
    };
    assert_eq!(st, fmi3Error);
    assert!(
        f.last().contains("y_tip") && f.last().contains("state derivative"),
        "{}",
        f.last()
    );
    let f = Inst::new(true, 6);
    let st = unsafe {
        fmi3GetAdjointDerivative(
            f.c,
            &der_v,
            1,
            &m0,
            1,
            seed.as_ptr(),
            7,
            out.as_mut_ptr(),
            5,
        )
    };
    assert_eq!(st, fmi3Error);
    assert!(f.last().contains("M0"), "{}", f.last());
    let f = Inst::new(true, 6);
    let st = unsafe {
        fmi3GetDirectionalDerivative(f.c, &der_v, 1, &p, 1, seed.as_ptr(), 6, out.as_mut_ptr(), 7)
    };
    assert_eq!(st, fmi3Error);
    assert!(f.last().contains("nSeed = 6"), "{}", f.last());
    // z is calculated: never settable
    let f = Inst::new(true, 6);
    assert_eq!(
        unsafe { fmi3SetFloat64(f.c, &Z_VR, 1, seed.as_ptr(), 8) },
        fmi3Error
    );
}
