//! Call-sequence fuzzing of the exported FMI 3.0 Co-Simulation functions (issue 10), the FMI 3.0
//! counterpart of `robust_fuzz.rs`.
//!
//! Random sequences of calls — instantiation (valid and hostile), Configuration Mode and the
//! structural parameter `N` (in and out of bounds, in and out of Configuration Mode), array
//! parameters of the right and the wrong size, inputs (finite and NaN), getters of every output
//! (right and wrong `nValues`), initialization, steps (valid, wrong time, bad sizes), terminate,
//! reset, FMU states (get, set, free, serialize round trips, corrupted bytes, states of another
//! `N`), dependencies, and functions this FMU does not offer — are run in-process through the C
//! ABI next to a reference model of the FMI 3.0 CS state machine written from the standard
//! (Instantiated, Configuration Mode, Initialization Mode, Step Mode, Terminated, Error).
//! Invariants checked after every call:
//! - no call returns `fmi3Fatal` (reserved for a caught panic) and every status is a valid one;
//! - a call not allowed in the model's state returns `fmi3Error`; every `fmi3Error` comes with a
//!   logged reason and moves the model to Error, whose restrictions later calls must respect;
//! - valid calls succeed where the model says they must, `N` changes only in Configuration Mode,
//!   arrays always have the length of the configured `N`, a step either completes
//!   (`lastSuccessfulTime = t + h`) or is discarded at the last good time (a NaN input), a
//!   restored state brings back its FMI state and time, a state of another `N` is refused;
//! - every value read is finite (an input reads back as set).
//!
//! `ROBUST_FUZZ3_CASES` sequences (default 100 000 in release, 3 000 in a debug build); counts,
//! time and state coverage are printed on stderr.

#[path = "robust/seeded.rs"]
mod seeded;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError};
use sstruct::description3;
use sstruct::fmi3::functions::*;
use sstruct::fmi3::types::*;
use sstruct::variables::{Causality, Var};
use sstruct::variables3::{self as v3, N_JOINTS_VR};
use std::cell::RefCell;
use std::collections::BTreeSet;
use std::ffi::{c_char, c_void, CStr, CString};
use std::io::Write;
use std::ptr::{null, null_mut};
use std::time::Instant;

/// The states of the reference model (Fatal is never expected).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum St {
    Instantiated,
    Configuration,
    Initialization,
    Step,
    Terminated,
    Error,
}

/// What the fuzzer calls.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum F {
    Instantiate,
    Free,
    SetDebugLogging,
    EnterConfig,
    ExitConfig,
    SetN,
    SetParam,
    SetInput,
    GetOutputs,
    GetStructural,
    EnterInit,
    ExitInit,
    DoStep,
    Terminate,
    Reset,
    GetState,
    SetState,
    FreeState,
    Serialize,
    Dependencies,
    NotOffered,
}

/// The reference state machine (FMI 3.0 §2.3, §4.2; the Reference-FMUs' masks), written
/// independently of `src/fmi3/machine.rs`. Getters are also allowed in Error (the brief: FMI 3.0
/// lets an importer inspect an instance before it resets or frees it).
fn allowed(f: F, s: St) -> bool {
    use St::*;
    match f {
        F::Instantiate | F::Free | F::SetDebugLogging | F::Reset | F::Dependencies => true,
        F::NotOffered | F::FreeState => true,
        F::EnterConfig => matches!(s, Instantiated | Step),
        F::ExitConfig => s == Configuration,
        F::SetN | F::SetParam | F::SetInput => {
            matches!(s, Instantiated | Configuration | Initialization | Step)
        }
        F::GetOutputs | F::GetStructural => matches!(s, Initialization | Step | Terminated | Error),
        F::EnterInit => s == Instantiated,
        F::ExitInit => s == Initialization,
        F::DoStep | F::Terminate => s == Step,
        F::GetState | F::SetState | F::Serialize => s != Configuration,
    }
}

#[derive(Clone, Copy, Debug)]
enum Op {
    Instantiate(u8),
    Free,
    SetDebugLogging(bool),
    EnterConfig,
    ExitConfig,
    SetN(u64),
    /// M0 with the right number of values (true) or one too few (false)
    SetM0(bool),
    SetInput(bool),
    /// every Float64 output, with the right `nValues` (true) or one more (false)
    GetOutputs(bool),
    GetStructural,
    EnterInit,
    ExitInit,
    /// 0: valid; 1: wrong time; 2: h = 0; 3: h = NaN
    DoStep(u8),
    Terminate,
    Reset,
    GetState(usize),
    SetState(usize),
    FreeState(usize),
    /// serialize slot, deserialize (corrupted if true) into slot
    Serialize(usize, bool),
    /// of a_tip (true) or of a parameter (false)
    Dependencies(bool),
    NotOffered(u8),
}

impl Op {
    fn f(&self) -> F {
        match self {
            Op::Instantiate(_) => F::Instantiate,
            Op::Free => F::Free,
            Op::SetDebugLogging(_) => F::SetDebugLogging,
            Op::EnterConfig => F::EnterConfig,
            Op::ExitConfig => F::ExitConfig,
            Op::SetN(_) => F::SetN,
            Op::SetM0(_) => F::SetParam,
            Op::SetInput(_) => F::SetInput,
            Op::GetOutputs(_) => F::GetOutputs,
            Op::GetStructural => F::GetStructural,
            Op::EnterInit => F::EnterInit,
            Op::ExitInit => F::ExitInit,
            Op::DoStep(_) => F::DoStep,
            Op::Terminate => F::Terminate,
            Op::Reset => F::Reset,
            Op::GetState(_) => F::GetState,
            Op::SetState(_) => F::SetState,
            Op::FreeState(_) => F::FreeState,
            Op::Serialize(..) => F::Serialize,
            Op::Dependencies(_) => F::Dependencies,
            Op::NotOffered(_) => F::NotOffered,
        }
    }
}

fn op() -> impl Strategy<Value = Op> {
    let slot = 0usize..2;
    prop_oneof![
        2 => (0u8..8).prop_map(Op::Instantiate),
        1 => Just(Op::Free),
        1 => any::<bool>().prop_map(Op::SetDebugLogging),
        4 => Just(Op::EnterConfig),
        4 => Just(Op::ExitConfig),
        4 => prop_oneof![Just(2u64), Just(3), Just(6), Just(9), Just(0), Just(1), Just(1_000_001), Just(u64::MAX)]
            .prop_map(Op::SetN),
        3 => (0u8..6).prop_map(|k| Op::SetM0(k != 0)),
        3 => (0u8..8).prop_map(|k| Op::SetInput(k != 0)),
        4 => (0u8..6).prop_map(|k| Op::GetOutputs(k != 0)),
        1 => Just(Op::GetStructural),
        5 => Just(Op::EnterInit),
        5 => Just(Op::ExitInit),
        8 => (0u8..8).prop_map(|k| Op::DoStep(k.saturating_sub(4))),
        3 => Just(Op::Terminate),
        2 => Just(Op::Reset),
        2 => slot.clone().prop_map(Op::GetState),
        2 => slot.clone().prop_map(Op::SetState),
        1 => slot.clone().prop_map(Op::FreeState),
        2 => (slot, any::<bool>()).prop_map(|(s, c)| Op::Serialize(s, c)),
        1 => any::<bool>().prop_map(Op::Dependencies),
        1 => (0u8..6).prop_map(Op::NotOffered),
    ]
}

/// What the logger saw: the number of messages with status Error.
#[derive(Default)]
struct Log {
    errors: u64,
    messages: u64,
}

unsafe extern "C" fn logger(
    env: *mut c_void,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    let log = &*(env as *const RefCell<Log>);
    let mut l = log.borrow_mut();
    l.messages += 1;
    if status == fmi3Error {
        l.errors += 1;
    }
    assert!(!category.is_null() && !message.is_null());
    let _ = CStr::from_ptr(message).to_str().expect("UTF-8 message");
}

/// A saved FMU state and what the model knew when it was taken.
struct Saved {
    ptr: fmi3FMUState,
    state: St,
    n: u64,
    time: f64,
    nan_input: bool,
}

/// The model of one live instance.
struct Model {
    inst: fmi3Instance,
    state: St,
    n: u64,
    time: f64,
    nan_input: bool,
}

struct World {
    log: Box<RefCell<Log>>,
    token: CString,
    model: Option<Model>,
    slots: [Option<Saved>; 2],
    calls: u64,
    statuses: [u64; 5],
    coverage: BTreeSet<(F, Option<St>)>,
}

const H: f64 = 1e-4;

fn fail(msg: String) -> TestCaseError {
    TestCaseError::fail(msg)
}

impl World {
    fn new() -> World {
        World {
            log: Box::new(RefCell::new(Log::default())),
            token: CString::new(description3::token()).unwrap(),
            model: None,
            slots: [None, None],
            calls: 0,
            statuses: [0; 5],
            coverage: BTreeSet::new(),
        }
    }

    fn env(&self) -> *mut c_void {
        &*self.log as *const RefCell<Log> as *mut c_void
    }

    fn inst(&self) -> fmi3Instance {
        self.model.as_ref().map_or(null_mut(), |m| m.inst)
    }

    fn n(&self) -> usize {
        self.model.as_ref().map_or(6, |m| m.n as usize)
    }

    fn output_vrs_and_size(&self) -> (Vec<u32>, usize) {
        let n = self.n();
        let outs: Vec<v3::Variable3> = v3::all()
            .into_iter()
            .filter(|v| v.is_output() && v.ty() == v3::Type3::Float64)
            .collect();
        let size = outs.iter().map(|v| v.count(n)).sum();
        (outs.iter().map(|v| v.vr).collect(), size)
    }

    /// Checks the status of one call made in model state `before` (None: no instance), then the
    /// Error rules; returns the status.
    fn check(
        &mut self,
        f: F,
        before: Option<St>,
        errors_before: u64,
        st: fmi3Status,
    ) -> Result<fmi3Status, TestCaseError> {
        self.calls += 1;
        if !(fmi3OK..=fmi3Error).contains(&st) {
            return Err(fail(format!("{f:?} returned {st} (Fatal or invalid)")));
        }
        self.statuses[st as usize] += 1;
        self.coverage.insert((f, before));
        if let Some(s) = before {
            if !allowed(f, s) && st != fmi3Error {
                return Err(fail(format!("{f:?} in {s:?} returned {st}, not fmi3Error")));
            }
            if st == fmi3Error {
                if self.log.borrow().errors <= errors_before {
                    return Err(fail(format!(
                        "{f:?} in {s:?} returned fmi3Error without a logged reason"
                    )));
                }
                if let Some(m) = self.model.as_mut() {
                    m.state = St::Error;
                }
            }
        }
        Ok(st)
    }

    /// The status must be `want` (when the model is sure).
    fn expect(
        &self,
        op: &Op,
        before: Option<St>,
        st: fmi3Status,
        want: fmi3Status,
    ) -> Result<(), TestCaseError> {
        if st != want {
            return Err(fail(format!(
                "{op:?} in {before:?} returned {st}, expected {want}"
            )));
        }
        Ok(())
    }

    fn run(&mut self, op: &Op) -> Result<(), TestCaseError> {
        let before = self.model.as_ref().map(|m| m.state);
        let e0 = self.log.borrow().errors;
        let c = self.inst();
        let f = op.f();
        // without an instance (NULL), every call but instantiation is an error, silently
        if c.is_null() && !matches!(op, Op::Instantiate(_) | Op::Free) {
            let st = unsafe { self.call(op, c) };
            self.calls += 1;
            self.coverage.insert((f, None));
            return if st == fmi3Error {
                Ok(())
            } else {
                Err(fail(format!("{op:?} on NULL returned {st}")))
            };
        }
        let allowed_now = before.is_some_and(|s| allowed(f, s));
        // a serialize round trip needs a saved state, of the configured N to be read back
        let slot_state = match *op {
            Op::Serialize(k, _) => self.slots[k].as_ref().map(|s| s.n == self.n() as u64),
            _ => None,
        };
        let st = unsafe { self.call(op, c) };
        let st = self.check(f, before, e0, st)?;
        let Some(s) = before else {
            return Ok(());
        };
        if !allowed_now {
            return Ok(());
        }
        // the model's expectations for allowed calls
        let m = self.model.as_mut();
        match *op {
            Op::SetN(n) => {
                let ok = s == St::Configuration && (2..=1_000_000).contains(&n);
                self.expect(op, before, st, if ok { fmi3OK } else { fmi3Error })?;
                if ok {
                    let m = self.model.as_mut().unwrap();
                    if m.n != n {
                        m.nan_input = false; // a new beam: the defaults, inputs zero
                    }
                    m.n = n;
                }
            }
            Op::SetM0(right) => {
                let ok = right && matches!(s, St::Instantiated | St::Initialization);
                self.expect(op, before, st, if ok { fmi3OK } else { fmi3Error })?;
            }
            Op::SetInput(finite) => {
                let ok = s != St::Configuration;
                self.expect(op, before, st, if ok { fmi3OK } else { fmi3Error })?;
                if ok {
                    self.model.as_mut().unwrap().nan_input = !finite;
                }
            }
            Op::GetOutputs(right) => {
                // with a NaN input the outputs that depend on it are not published (an error),
                // unless the last step was discarded: then they read at the last finite inputs
                // (a warning, issue 16 item 5); the status is not modelled here
                let nan = m.is_some_and(|m| m.nan_input);
                if !right || !nan {
                    self.expect(op, before, st, if right { fmi3OK } else { fmi3Error })?;
                }
            }
            Op::GetStructural | Op::SetDebugLogging(_) => self.expect(op, before, st, fmi3OK)?,
            Op::EnterConfig => {
                let ok = s == St::Instantiated;
                self.expect(op, before, st, if ok { fmi3OK } else { fmi3Error })?;
                if ok {
                    self.model.as_mut().unwrap().state = St::Configuration;
                }
            }
            Op::ExitConfig => {
                self.expect(op, before, st, fmi3OK)?;
                self.model.as_mut().unwrap().state = St::Instantiated;
            }
            Op::EnterInit => {
                self.expect(op, before, st, fmi3OK)?;
                let m = self.model.as_mut().unwrap();
                m.state = St::Initialization;
                m.time = 0.0;
            }
            Op::ExitInit => {
                // a NaN start input makes the static equilibrium fail: an error, allowed
                let nan = m.is_some_and(|m| m.nan_input);
                if !nan {
                    self.expect(op, before, st, fmi3OK)?;
                }
                if st == fmi3OK {
                    self.model.as_mut().unwrap().state = St::Step;
                }
            }
            Op::DoStep(kind) => {
                let nan = m.is_some_and(|m| m.nan_input);
                let want = match (kind, nan) {
                    (0, false) => fmi3OK,
                    (0, true) => fmi3Discard,
                    _ => fmi3Error,
                };
                self.expect(op, before, st, want)?;
                if st == fmi3OK {
                    self.model.as_mut().unwrap().time += H;
                }
            }
            Op::Terminate => {
                self.expect(op, before, st, fmi3OK)?;
                self.model.as_mut().unwrap().state = St::Terminated;
            }
            Op::Reset => {
                self.expect(op, before, st, fmi3OK)?;
                let m = self.model.as_mut().unwrap();
                (m.state, m.n, m.time, m.nan_input) = (St::Instantiated, 6, 0.0, false);
            }
            Op::GetState(_) => self.expect(op, before, st, fmi3OK)?,
            Op::Serialize(_, corrupt) => {
                let want = match slot_state {
                    Some(true) if !corrupt => fmi3OK,
                    _ => fmi3Error,
                };
                self.expect(op, before, st, want)?;
            }
            Op::Dependencies(output) => {
                self.expect(op, before, st, if output { fmi3OK } else { fmi3Error })?
            }
            Op::NotOffered(_) => self.expect(op, before, st, fmi3Error)?,
            _ => {}
        }
        Ok(())
    }

    /// Performs the call of `op` on `c` and updates what only the call itself knows (pointers).
    unsafe fn call(&mut self, op: &Op, c: fmi3Instance) -> fmi3Status {
        let n = self.n();
        match *op {
            Op::Instantiate(kind) => {
                self.cleanup_instance();
                let bad = CString::new("{not-the-token}").unwrap();
                let (name, token): (*const c_char, *const c_char) = match kind {
                    0 => (c"fz".as_ptr(), bad.as_ptr()),
                    1 => (null(), self.token.as_ptr()),
                    2 => (c"".as_ptr(), self.token.as_ptr()),
                    _ => (c"fz".as_ptr(), self.token.as_ptr()),
                };
                // a Model Exchange instance with the same arguments is made and freed at once
                // (the same checks; tests/fmi3_exchange.rs exercises the ME machine)
                let me = fmi3InstantiateModelExchange(
                    name,
                    token,
                    null(),
                    false,
                    false,
                    self.env(),
                    Some(logger),
                );
                assert_eq!(me.is_null(), kind < 3, "ME instantiate kind {kind}");
                fmi3FreeInstance(me);
                let inst = fmi3InstantiateCoSimulation(
                    name,
                    token,
                    null(),
                    false,
                    kind == 7,
                    false,
                    false,
                    null(),
                    0,
                    self.env(),
                    Some(logger),
                    None,
                );
                self.calls += 1;
                self.coverage.insert((F::Instantiate, None));
                let valid = kind >= 3;
                assert_eq!(inst.is_null(), !valid, "instantiate kind {kind}");
                if valid {
                    self.model = Some(Model {
                        inst,
                        state: St::Instantiated,
                        n: 6,
                        time: 0.0,
                        nan_input: false,
                    });
                }
                fmi3OK
            }
            Op::Free => {
                self.cleanup_instance();
                fmi3OK
            }
            Op::SetDebugLogging(on) => fmi3SetDebugLogging(c, on, 0, null()),
            Op::EnterConfig => fmi3EnterConfigurationMode(c),
            Op::ExitConfig => fmi3ExitConfigurationMode(c),
            Op::SetN(v) => fmi3SetUInt64(c, &1, 1, &v, 1),
            Op::SetM0(right) => {
                let vr = v3::vr_of(Var::M0);
                let k = if right { n - 1 } else { n - 2 };
                let values = vec![1.5; k];
                fmi3SetFloat64(c, &vr, 1, values.as_ptr(), k)
            }
            Op::SetInput(finite) => {
                let vr = v3::vr_of(Var::TR);
                let x = if finite { 0.5 } else { f64::NAN };
                fmi3SetFloat64(c, &vr, 1, &x, 1)
            }
            Op::GetOutputs(right) => {
                let (vrs, size) = self.output_vrs_and_size();
                let k = if right { size } else { size + 1 };
                let mut out = vec![f64::NAN; k];
                let st = fmi3GetFloat64(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), k);
                if st == fmi3OK {
                    assert!(
                        out.iter().all(|x| x.is_finite()),
                        "a non-finite output was published"
                    );
                }
                st
            }
            Op::GetStructural => {
                let vrs = [1, N_JOINTS_VR];
                let mut out = [0u64; 2];
                let st = fmi3GetUInt64(c, vrs.as_ptr(), 2, out.as_mut_ptr(), 2);
                if st == fmi3OK {
                    assert_eq!(out, [n as u64, n as u64 - 1], "N, N_joints");
                }
                st
            }
            Op::EnterInit => fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            Op::ExitInit => fmi3ExitInitializationMode(c),
            Op::DoStep(kind) => {
                let t = self.model.as_ref().map_or(0.0, |m| m.time);
                let (t, h) = match kind {
                    0 => (t, H),
                    1 => (t + 1.0, H),
                    2 => (t, 0.0),
                    _ => (t, f64::NAN),
                };
                let (mut ev, mut term, mut early, mut last) = (true, true, true, f64::NAN);
                let st = fmi3DoStep(c, t, h, false, &mut ev, &mut term, &mut early, &mut last);
                if st <= fmi3Discard {
                    assert!(!ev && !term && !early, "doStep flags");
                    let want = if st == fmi3OK { t + h } else { t };
                    assert_eq!(last, want, "lastSuccessfulTime after status {st}");
                }
                st
            }
            Op::Terminate => fmi3Terminate(c),
            Op::Reset => fmi3Reset(c),
            Op::GetState(k) => {
                let mut p = self.slots[k].as_ref().map_or(null_mut(), |s| s.ptr);
                let st = fmi3GetFMUState(c, &mut p);
                if let (true, Some(m)) = (st == fmi3OK, self.model.as_ref()) {
                    self.slots[k] = Some(Saved {
                        ptr: p,
                        state: m.state,
                        n: m.n,
                        time: m.time,
                        nan_input: m.nan_input,
                    });
                } else if let Some(s) = self.slots[k].as_mut() {
                    s.ptr = p;
                }
                st
            }
            Op::SetState(k) => {
                let p = self.slots[k].as_ref().map_or(null_mut(), |s| s.ptr);
                let st = fmi3SetFMUState(c, p);
                let Some(m) = self.model.as_ref() else {
                    return st;
                };
                let ok_expected = allowed(F::SetState, m.state)
                    && self.slots[k].as_ref().is_some_and(|s| s.n == m.n);
                assert_eq!(
                    st == fmi3OK,
                    ok_expected,
                    "SetFMUState {:?}",
                    self.slots[k].as_ref().map(|s| s.n)
                );
                if st == fmi3OK {
                    let s = self.slots[k].as_ref().unwrap();
                    let (state, time, nan) = (s.state, s.time, s.nan_input);
                    let m = self.model.as_mut().unwrap();
                    (m.state, m.time, m.nan_input) = (state, time, nan);
                    // the model's state after the check: SetState restores, not Error
                    return fmi3OK;
                }
                st
            }
            Op::FreeState(k) => {
                let mut p = self.slots[k].as_ref().map_or(null_mut(), |s| s.ptr);
                let st = fmi3FreeFMUState(c, &mut p);
                if st == fmi3OK {
                    assert!(p.is_null());
                    self.slots[k] = None;
                }
                st
            }
            Op::Serialize(k, corrupt) => {
                let Some(saved) = self.slots[k].as_ref() else {
                    let mut size = 0usize;
                    return fmi3SerializedFMUStateSize(c, null_mut(), &mut size);
                };
                let mut size = 0usize;
                let st = fmi3SerializedFMUStateSize(c, saved.ptr, &mut size);
                if st != fmi3OK {
                    return st;
                }
                let mut bytes = vec![0u8; size];
                let st = fmi3SerializeFMUState(c, saved.ptr, bytes.as_mut_ptr(), size);
                if st != fmi3OK {
                    return st;
                }
                if corrupt {
                    let i = size / 3;
                    bytes[i] ^= 0x10;
                }
                let mut p = saved.ptr;
                let st = fmi3DeserializeFMUState(c, bytes.as_ptr(), size, &mut p);
                // a state saved at another N cannot be read into this instance
                let Some(m) = self.model.as_ref() else {
                    return st;
                };
                if !corrupt && saved.n != m.n {
                    assert_eq!(
                        st, fmi3Error,
                        "a state of N = {} read at N = {}",
                        saved.n, m.n
                    );
                    return st;
                }
                st
            }
            Op::Dependencies(output) => {
                let vr = if output {
                    v3::vr_of(Var::ATip)
                } else {
                    v3::vr_of(Var::M0)
                };
                let mut count = 0usize;
                let st = fmi3GetNumberOfVariableDependencies(c, vr, &mut count);
                if st != fmi3OK {
                    return st;
                }
                let inputs = v3::all()
                    .iter()
                    .filter(|v| v.family().is_some_and(|f| f.causality == Causality::Input))
                    .count();
                // a_tip: every input, and (Model Exchange's knowns) every node height and
                // velocity, y_m, v_m, y_H and the robot's y_R of the instance's N
                let n = self.model.as_ref().map_or(6, |m| m.n as usize);
                assert_eq!(count, inputs + 2 * (n + 1) + 4);
                let (mut e, mut ind, mut ei, mut kinds) = (
                    vec![9; count],
                    vec![0; count],
                    vec![9; count],
                    vec![0; count],
                );
                let st = fmi3GetVariableDependencies(
                    c,
                    vr,
                    e.as_mut_ptr(),
                    ind.as_mut_ptr(),
                    ei.as_mut_ptr(),
                    kinds.as_mut_ptr(),
                    count,
                );
                assert!(e.iter().all(|&x| x == 0) && kinds.iter().all(|&k| k == fmi3Dependent));
                st
            }
            Op::NotOffered(k) => match k {
                0 => fmi3EnterEventMode(c),
                1 => {
                    let mut x = 0f32;
                    fmi3GetFloat32(c, &0, 1, &mut x, 1)
                }
                2 => fmi3SetTime(c, 0.0),
                3 => fmi3EnterStepMode(c),
                // a Model Exchange function on this Co-Simulation instance (partial derivatives
                // are answered for both interfaces now: tests/fmi3_exchange.rs)
                4 => {
                    let mut count = 0usize;
                    fmi3GetNumberOfContinuousStates(c, &mut count)
                }
                _ => fmi3ActivateModelPartition(c, 0, 0.0),
            },
        }
    }

    fn cleanup_instance(&mut self) {
        if let Some(m) = self.model.take() {
            for s in self.slots.iter_mut() {
                if let Some(saved) = s.take() {
                    let mut p = saved.ptr;
                    unsafe { fmi3FreeFMUState(m.inst, &mut p) };
                }
            }
            unsafe { fmi3FreeInstance(m.inst) };
        }
    }
}

impl Drop for World {
    fn drop(&mut self) {
        self.cleanup_instance();
    }
}

#[test]
fn random_fmi3_call_sequences_keep_every_invariant() {
    let cases: u32 = std::env::var("ROBUST_FUZZ3_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(if cfg!(debug_assertions) {
            3_000
        } else {
            100_000
        });
    let mut runner = seeded::runner(Config {
        cases,
        failure_persistence: None,
        max_shrink_iters: 2000,
        ..Config::default()
    });
    let totals = RefCell::new((0u64, [0u64; 5], BTreeSet::new()));
    let start = Instant::now();
    let result = runner.run(&proptest::collection::vec(op(), 1..40), |seq| {
        let mut w = World::new();
        // most sequences start with a valid instance
        let mut r = w.run(&Op::Instantiate(3));
        for (k, op) in seq.iter().enumerate() {
            if r.is_err() {
                break;
            }
            r = w.run(op).map_err(|e| fail(format!("op {k} {op:?}: {e}")));
        }
        let mut t = totals.borrow_mut();
        t.0 += w.calls;
        for i in 0..5 {
            t.1[i] += w.statuses[i];
        }
        t.2.extend(w.coverage.iter().copied());
        r
    });
    let (calls, statuses, coverage) = totals.into_inner();
    let mut err = std::io::stderr();
    let _ = writeln!(
        err,
        "robust_fuzz3: {cases} sequences (seed {}), {calls} fmi3 calls in {:.1} s (statuses OK/Warning/Discard/Error: {:?}), {} (function, state) pairs",
        seeded::seed(),
        start.elapsed().as_secs_f64(),
        &statuses[..4],
        coverage.len()
    );
    if let Err(e) = result {
        panic!("{e}");
    }
    let states = [
        St::Instantiated,
        St::Configuration,
        St::Initialization,
        St::Step,
        St::Terminated,
        St::Error,
    ];
    let all_f = [
        F::SetDebugLogging,
        F::EnterConfig,
        F::ExitConfig,
        F::SetN,
        F::SetParam,
        F::SetInput,
        F::GetOutputs,
        F::GetStructural,
        F::EnterInit,
        F::ExitInit,
        F::DoStep,
        F::Terminate,
        F::Reset,
        F::GetState,
        F::SetState,
        F::FreeState,
        F::Serialize,
        F::Dependencies,
        F::NotOffered,
    ];
    let missing: Vec<String> = all_f
        .iter()
        .flat_map(|&f| states.iter().map(move |&s| (f, s)))
        .filter(|&(f, s)| !coverage.contains(&(f, Some(s))))
        .map(|(f, s)| format!("{f:?} in {s:?}"))
        .collect();
    let _ = writeln!(err, "robust_fuzz3: not exercised: {missing:?}");
    assert!(
        missing.is_empty() || cases < 50_000,
        "never exercised: {missing:?}"
    );
}
