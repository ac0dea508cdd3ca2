//! Call-sequence fuzzing of the exported FMI 2.0 Model Exchange interface (issue 16, item 4), as
//! `tests/robust_fuzz.rs` fuzzes the Co-Simulation one.
//!
//! Random sequences of calls of every `fmi2*` function that takes an instance (44 with the
//! three that take none), on instances made with `fmi2ModelExchange` (and the hostile
//! instantiations), with valid and hostile arguments, run in-process through the C ABI of the
//! standard header with a real printf-style C logger, next to a reference model of the FMI 2.0
//! ME state machine (FMI 2.0 §3.2.3, Reference-FMUs' `MASK_fmi2*`, `src/fmi2/machine.rs`):
//! Instantiated, InitializationMode, EventMode, ContinuousTimeMode, Terminated, Error (Fatal is
//! never expected). The Co-Simulation-only functions (`fmi2DoStep`, `fmi2CancelStep`, the input
//! and output derivatives, the five status getters) are not part of that machine: they must be
//! refused with `fmi2Error` in every state of an ME instance. Invariants checked after every
//! call, besides those of the CS fuzzer (no panic, no `fmi2Fatal`, a valid status, a call the
//! state does not allow refused with `fmi2Error` and a logged reason, the Error state sticky,
//! every value read finite):
//! - `fmi2SetContinuousStates` with the right `nx = 2 (N + 1) + 12` and finite values is taken
//!   and reads back bit for bit; a NaN or infinite value gives `fmi2Discard` and leaves the
//!   states unchanged; a wrong `nx` or a NULL array is an `fmi2Error`; likewise for the
//!   getters of states, derivatives, nominals and the `N + 2` event indicators;
//! - a non-finite time is an `fmi2Error`;
//! - with a non-finite input as set, `fmi2GetDerivatives` and `fmi2GetEventIndicators` give
//!   `fmi2Discard` and write nothing (no NaN is published);
//! - `fmi2NewDiscreteStates` sets `newDiscreteStatesNeeded = fmi2False`, and after it every
//!   event indicator is ≥ 0 (the mode is the laws' own at the state);
//! - `fmi2CompletedIntegratorStep` never asks for an event;
//! - an FMU state restores its FMI state; one taken by a Co-Simulation instance in a
//!   Co-Simulation state (Step Complete) is refused.
//!
//! The number of sequences is `ROBUST_FUZZ_CASES` (100 000 by default in release), from the
//! fixed seed of `robust/seeded.rs`; the figures and the coverage of the (function, state)
//! pairs, all of which must be reached, are printed on stderr.

#[path = "robust/fmi2.rs"]
mod fmi2;
#[path = "robust/fuzz.rs"]
mod fuzz;
#[path = "robust/seeded.rs"]
mod seeded;

use fmi2::*;
use fuzz::*;
use proptest::prelude::*;
use sstruct::variables::Table;
use std::cell::RefCell;
use std::ffi::{c_char, c_int};
use std::ptr::{null, null_mut};

// ---------------------------------------------------------------------------------------------
// The reference model

/// The FMI 2.0 ME states. Fatal is never expected.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum St {
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
}

const STATES: [St; 6] = [
    St::Instantiated,
    St::InitializationMode,
    St::EventMode,
    St::ContinuousTimeMode,
    St::Terminated,
    St::Error,
];

/// The 44 functions of FMI 2.0.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum F {
    GetTypesPlatform,
    GetVersion,
    SetDebugLogging,
    Instantiate,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    // Model Exchange
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
    // Co-Simulation
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

const ALL_F: [F; 44] = [
    F::GetTypesPlatform,
    F::GetVersion,
    F::SetDebugLogging,
    F::Instantiate,
    F::FreeInstance,
    F::SetupExperiment,
    F::EnterInitializationMode,
    F::ExitInitializationMode,
    F::Terminate,
    F::Reset,
    F::GetReal,
    F::GetInteger,
    F::GetBoolean,
    F::GetString,
    F::SetReal,
    F::SetInteger,
    F::SetBoolean,
    F::SetString,
    F::GetFMUstate,
    F::SetFMUstate,
    F::FreeFMUstate,
    F::SerializedFMUstateSize,
    F::SerializeFMUstate,
    F::DeSerializeFMUstate,
    F::GetDirectionalDerivative,
    F::EnterEventMode,
    F::NewDiscreteStates,
    F::EnterContinuousTimeMode,
    F::CompletedIntegratorStep,
    F::SetTime,
    F::SetContinuousStates,
    F::GetDerivatives,
    F::GetEventIndicators,
    F::GetContinuousStates,
    F::GetNominalsOfContinuousStates,
    F::SetRealInputDerivatives,
    F::GetRealOutputDerivatives,
    F::DoStep,
    F::CancelStep,
    F::GetStatus,
    F::GetRealStatus,
    F::GetIntegerStatus,
    F::GetBooleanStatus,
    F::GetStringStatus,
];

/// The Co-Simulation-only functions, in the order of [`Op::CsOnly`]'s selector.
const CS_ONLY: [F; 9] = [
    F::SetRealInputDerivatives,
    F::GetRealOutputDerivatives,
    F::DoStep,
    F::CancelStep,
    F::GetStatus,
    F::GetRealStatus,
    F::GetIntegerStatus,
    F::GetBooleanStatus,
    F::GetStringStatus,
];

/// Whether `f` may be called in state `s` of an ME instance (FMI 2.0 §3.2.3, the masks of
/// `src/fmi2/machine.rs`).
fn allowed(f: F, s: St) -> bool {
    use St::*;
    let states: &[St] = match f {
        F::GetTypesPlatform | F::GetVersion | F::Instantiate | F::FreeInstance => return true,
        F::SetDebugLogging
        | F::Reset
        | F::GetFMUstate
        | F::SetFMUstate
        | F::FreeFMUstate
        | F::SerializedFMUstateSize
        | F::SerializeFMUstate
        | F::DeSerializeFMUstate => &STATES,
        F::SetupExperiment | F::EnterInitializationMode => &[Instantiated],
        F::ExitInitializationMode => &[InitializationMode],
        F::Terminate | F::EnterEventMode | F::SetTime => &[EventMode, ContinuousTimeMode],
        F::GetReal | F::GetInteger | F::GetBoolean | F::GetString | F::GetDirectionalDerivative => {
            &[
                InitializationMode,
                EventMode,
                ContinuousTimeMode,
                Terminated,
                Error,
            ]
        }
        F::SetReal | F::SetInteger | F::SetBoolean | F::SetString => &[
            Instantiated,
            InitializationMode,
            EventMode,
            ContinuousTimeMode,
        ],
        F::NewDiscreteStates | F::EnterContinuousTimeMode => &[EventMode],
        F::CompletedIntegratorStep | F::SetContinuousStates => &[ContinuousTimeMode],
        F::GetDerivatives | F::GetEventIndicators | F::GetContinuousStates => {
            &[EventMode, ContinuousTimeMode, Terminated, Error]
        }
        F::GetNominalsOfContinuousStates => &[
            Instantiated,
            EventMode,
            ContinuousTimeMode,
            Terminated,
            Error,
        ],
        F::SetRealInputDerivatives
        | F::GetRealOutputDerivatives
        | F::DoStep
        | F::CancelStep
        | F::GetStatus
        | F::GetRealStatus
        | F::GetIntegerStatus
        | F::GetBooleanStatus
        | F::GetStringStatus => &[],
    };
    states.contains(&s)
}

// ---------------------------------------------------------------------------------------------
// Operations

#[derive(Clone, Debug)]
enum Op {
    Platform,
    Instantiate {
        slot: Slot,
        variant: u8,
        flags: u8,
    },
    Free {
        slot: Slot,
    },
    Debug {
        slot: Slot,
        on: bool,
        cats: u8,
    },
    Setup {
        slot: Slot,
        args: (u8, u8, bool, u8),
    },
    /// Enter or exit initialisation, terminate, reset, enter Event or Continuous-Time Mode.
    Transition {
        slot: Slot,
        f: u8,
    },
    /// To a running beam: the full initialisation (`full`) or the restore of record `rec`.
    Init {
        slot: Slot,
        rec: u8,
        full: bool,
    },
    Get {
        slot: Slot,
        ty: u8,
        sel: u8,
        pick: u16,
    },
    Set {
        slot: Slot,
        args: (u8, u8, u8, u16),
    },
    GetState {
        slot: Slot,
        into: usize,
        null: bool,
    },
    SetState {
        slot: Slot,
        from: usize,
    },
    FreeState {
        slot: Slot,
        which: usize,
        null: bool,
    },
    SerSize {
        slot: Slot,
        which: usize,
        null: bool,
    },
    Serialize {
        slot: Slot,
        which: usize,
        buf: u8,
    },
    DeSer {
        slot: Slot,
        blob: u8,
        mutation: u8,
        pos: u32,
        into: usize,
    },
    /// A state of the Co-Simulation instance, live or deserialized, set on an ME instance.
    CsState {
        slot: Slot,
        which: u8,
    },
    DirDer {
        slot: Slot,
        null: bool,
    },
    CsOnly {
        slot: Slot,
        f: u8,
        null: bool,
    },
    NewDiscrete {
        slot: Slot,
        null: bool,
    },
    Completed {
        slot: Slot,
        nulls: u8,
        noset: bool,
    },
    SetTime {
        slot: Slot,
        t: u8,
    },
    SetStates {
        slot: Slot,
        variant: u8,
        pos: u32,
    },
    /// Get derivatives (0), event indicators (1), states (2) or nominals (3).
    Vector {
        slot: Slot,
        which: u8,
        variant: u8,
    },
}

impl Op {
    fn kind(&self) -> &'static str {
        match self {
            Op::Platform => "Platform",
            Op::Instantiate { .. } => "Instantiate",
            Op::Free { .. } => "Free",
            Op::Debug { .. } => "Debug",
            Op::Setup { .. } => "Setup",
            Op::Transition { .. } => "Transition",
            Op::Init { .. } => "Init",
            Op::Get { .. } => "Get",
            Op::Set { .. } => "Set",
            Op::GetState { .. } => "GetState",
            Op::SetState { .. } => "SetState",
            Op::FreeState { .. } => "FreeState",
            Op::SerSize { .. } => "SerSize",
            Op::Serialize { .. } => "Serialize",
            Op::DeSer { .. } => "DeSer",
            Op::CsState { .. } => "CsState",
            Op::DirDer { .. } => "DirDer",
            Op::CsOnly { .. } => "CsOnly",
            Op::NewDiscrete { .. } => "NewDiscrete",
            Op::Completed { .. } => "Completed",
            Op::SetTime { .. } => "SetTime",
            Op::SetStates { .. } => "SetStates",
            Op::Vector { .. } => "Vector",
        }
    }
}

/// The transitions of [`Op::Transition`].
const TRANSITIONS: [F; 6] = [
    F::EnterInitializationMode,
    F::ExitInitializationMode,
    F::Terminate,
    F::Reset,
    F::EnterEventMode,
    F::EnterContinuousTimeMode,
];

fn op() -> impl Strategy<Value = Op> {
    let st = 0..STATE_SLOTS;
    let transition = prop_oneof![3 => 0u8..2, 1 => 2u8..4, 4 => 4u8..6];
    prop_oneof![
        1 => Just(Op::Platform),
        2 => (slot(), any::<u8>(), any::<u8>())
            .prop_map(|(slot, variant, flags)| Op::Instantiate { slot, variant, flags }),
        1 => slot().prop_map(|slot| Op::Free { slot }),
        1 => (slot(), any::<bool>(), any::<u8>())
            .prop_map(|(slot, on, cats)| Op::Debug { slot, on, cats }),
        3 => (slot(), any::<(u8, u8, bool, u8)>()).prop_map(|(slot, args)| Op::Setup { slot, args }),
        12 => (slot(), transition).prop_map(|(slot, f)| Op::Transition { slot, f }),
        5 => (slot(), any::<u8>(), proptest::bool::weighted(0.02))
            .prop_map(|(slot, rec, full)| Op::Init { slot, rec, full }),
        6 => (slot(), real_mostly(), any::<u8>(), any::<u16>())
            .prop_map(|(slot, ty, sel, pick)| Op::Get { slot, ty, sel, pick }),
        6 => (slot(), (real_mostly(), any::<u8>(), any::<u8>(), any::<u16>()))
            .prop_map(|(slot, args)| Op::Set { slot, args }),
        3 => (slot(), st.clone(), rare())
            .prop_map(|(slot, into, null)| Op::GetState { slot, into, null }),
        3 => (slot(), st.clone()).prop_map(|(slot, from)| Op::SetState { slot, from }),
        2 => (slot(), st.clone(), rare())
            .prop_map(|(slot, which, null)| Op::FreeState { slot, which, null }),
        1 => (slot(), st.clone(), rare())
            .prop_map(|(slot, which, null)| Op::SerSize { slot, which, null }),
        2 => (slot(), st.clone(), any::<u8>())
            .prop_map(|(slot, which, buf)| Op::Serialize { slot, which, buf }),
        2 => (slot(), any::<u8>(), any::<u8>(), any::<u32>(), st).prop_map(
            |(slot, blob, mutation, pos, into)| Op::DeSer { slot, blob, mutation, pos, into }
        ),
        1 => (slot(), any::<u8>()).prop_map(|(slot, which)| Op::CsState { slot, which }),
        1 => (slot(), any::<bool>()).prop_map(|(slot, null)| Op::DirDer { slot, null }),
        4 => (slot(), 0u8..9, rare()).prop_map(|(slot, f, null)| Op::CsOnly { slot, f, null }),
        5 => (slot(), rare()).prop_map(|(slot, null)| Op::NewDiscrete { slot, null }),
        5 => (slot(), any::<u8>(), any::<bool>())
            .prop_map(|(slot, nulls, noset)| Op::Completed { slot, nulls, noset }),
        3 => (slot(), any::<u8>()).prop_map(|(slot, t)| Op::SetTime { slot, t }),
        8 => (slot(), any::<u8>(), any::<u32>())
            .prop_map(|(slot, variant, pos)| Op::SetStates { slot, variant, pos }),
        10 => (slot(), 0u8..4, any::<u8>())
            .prop_map(|(slot, which, variant)| Op::Vector { slot, which, variant }),
    ]
}

// ---------------------------------------------------------------------------------------------
// The fixed environment

/// What the model knows of an instance or an FMU state: its FMI state and which inputs are
/// not finite as set (bit 0 `T_r`, bit 1 `M_r`, the inputs the setter writes).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Meta {
    st: St,
    bad_inputs: u8,
}

const NO_STATE: Saved = Saved {
    ptr: null_mut(),
    meta: Meta {
        st: St::Error,
        bad_inputs: 0,
    },
};

#[derive(Clone, Copy)]
struct Saved {
    ptr: FmuState,
    meta: Meta,
}

/// Serialized states of running ME beams: Event Mode after initialisation, Continuous-Time
/// Mode, and Continuous-Time Mode of the rig with the impactor at a displaced state.
const RECORDS: [St; 3] = [
    St::EventMode,
    St::ContinuousTimeMode,
    St::ContinuousTimeMode,
];

struct Env {
    res: Resources,
    records: [[Vec<u8>; 3]; 2],
    /// The Co-Simulation instance (N as slot 0), its FMU states in Step Complete and in
    /// Instantiated, and their serializations.
    cs: Fmu,
    cs_states: [FmuState; 2],
    cs_bytes: [Vec<u8>; 2],
}

impl Drop for Env {
    fn drop(&mut self) {
        for s in &mut self.cs_states {
            // SAFETY: live states of the live CS instance, freed once, before it.
            unsafe { fmi2FreeFMUstate(self.cs.c, s) };
        }
    }
}

/// Serialized FMU state of an ME instance of `n` links in the state `rec` of [`RECORDS`].
fn record(n: usize, rec: usize) -> Vec<u8> {
    let mut fmu = Fmu::model_exchange("fuzz-me-record", n);
    let ok = |s: Status, what: &str| assert!(s <= WARNING, "record {rec}: {what} gave {s}");
    if rec == 2 {
        let vr = fmu.vr("impactor");
        // SAFETY: one value reference, one value.
        ok(unsafe { fmi2SetBoolean(fmu.c, &vr, 1, &1) }, "impactor");
    }
    fmu.initialize();
    let mut info = event_info();
    let nx = sstruct::integrate::exchange::continuous_state_count(n);
    // SAFETY: live instance, arrays of nx values, valid out-pointers.
    unsafe {
        if rec >= 1 {
            ok(
                fmi2NewDiscreteStates(fmu.c, &mut info),
                "new discrete states",
            );
            ok(fmi2EnterContinuousTimeMode(fmu.c), "enter CT");
        }
        if rec == 2 {
            let mut x = vec![0.0; nx];
            ok(
                fmi2GetContinuousStates(fmu.c, x.as_mut_ptr(), nx),
                "get states",
            );
            for (k, v) in x.iter_mut().enumerate() {
                *v += 0.02 * (k as f64 * 0.7).sin();
            }
            ok(fmi2SetTime(fmu.c, 0.05), "set time");
            ok(fmi2SetContinuousStates(fmu.c, x.as_ptr(), nx), "set states");
            ok(fmi2EnterEventMode(fmu.c), "enter event mode");
            ok(
                fmi2NewDiscreteStates(fmu.c, &mut info),
                "new discrete states",
            );
            ok(fmi2EnterContinuousTimeMode(fmu.c), "enter CT");
        }
        let mut s: FmuState = null_mut();
        ok(fmi2GetFMUstate(fmu.c, &mut s), "get state");
        let b = serialized(fmu.c, s);
        ok(fmi2FreeFMUstate(fmu.c, &mut s), "free state");
        let _ = fmu.take_log();
        b
    }
}

fn event_info() -> EventInfo {
    EventInfo {
        new_discrete_states_needed: 7,
        terminate_simulation: 7,
        nominals_of_continuous_states_changed: 7,
        values_of_continuous_states_changed: 7,
        next_event_time_defined: 7,
        next_event_time: f64::NAN,
    }
}

impl Env {
    fn new() -> Env {
        let res = Resources::new("fuzz-me");
        let records = res.ns.map(|n| [0, 1, 2].map(|rec| record(n, rec)));
        let mut cs = Fmu::new("fuzz-me-cs", res.ns[0]);
        let take = |fmu: &mut Fmu| {
            let mut s: FmuState = null_mut();
            // SAFETY: live instance, valid out-pointer.
            assert_eq!(unsafe { fmi2GetFMUstate(fmu.c, &mut s) }, OK);
            (s, serialized(fmu.c, s))
        };
        let (s_i, b_i) = take(&mut cs);
        cs.initialize();
        assert_eq!(cs.do_step(0.0, 1e-3), OK);
        let (s_sc, b_sc) = take(&mut cs);
        Env {
            res,
            records,
            cs,
            cs_states: [s_sc, s_i],
            cs_bytes: [b_sc, b_i],
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The world of one sequence

struct Inst {
    c: Component,
    meta: Meta,
    /// Log sink; `None` when instantiated without a logger.
    sink: Option<Box<Sink>>,
    states: [Saved; STATE_SLOTS],
}

struct Blob {
    bytes: Vec<u8>,
    n: usize,
    meta: Meta,
}

struct MeWorld<'e> {
    env: &'e Env,
    slots: [Option<Inst>; 2],
    blobs: Vec<Blob>,
    stats: &'e RefCell<Stats<F, St>>,
}

struct MeFuzzer(Env);

impl Fuzzer for MeFuzzer {
    type F = F;
    type S = St;
    type Op = Op;
    type W<'a> = MeWorld<'a>;
    const NAME: &'static str = "robust_fuzz_me";
    const FUNCS: &'static [F] = &ALL_F;
    const STATES: &'static [St] = &STATES;
    fn stateless(f: F) -> bool {
        matches!(f, F::GetTypesPlatform | F::GetVersion | F::Instantiate)
    }
    fn kind(op: &Op) -> &'static str {
        op.kind()
    }
    fn op() -> impl Strategy<Value = Op> {
        op()
    }
    fn world<'a>(&'a self, stats: &'a RefCell<Stats<F, St>>) -> MeWorld<'a> {
        MeWorld {
            env: &self.0,
            slots: [None, None],
            blobs: Vec::new(),
            stats,
        }
    }
}

impl Sequence for MeWorld<'_> {
    type Op = Op;
    fn run(&mut self, op: &Op) -> R {
        self.run_op(op)
    }
    fn cleanup(&mut self) -> R {
        for slot in 0..2 {
            if self.slots[slot].is_some() {
                self.free(slot)?;
            }
        }
        Ok(())
    }
}

/// The bit of input `vr` in [`Meta::bad_inputs`].
fn input_bit(t: &Table, vr: u32) -> u8 {
    match t.by_vr(vr).map(|v| v.family.name) {
        Ok("T_r") => 1,
        Ok("M_r") => 2,
        _ => 0,
    }
}

impl<'e> MeWorld<'e> {
    /// The component and model state of `slot` (NULL and `None` when empty or the NULL slot);
    /// clears its log and records the coverage of `f`.
    fn begin(&mut self, f: F, slot: Slot) -> (Component, Option<St>) {
        let (c, st) = match self.inst(slot) {
            Some(i) => {
                if let Some(s) = i.sink.as_mut() {
                    s.clear();
                }
                (i.c, Some(i.meta.st))
            }
            None => (null_mut(), None),
        };
        self.stats.borrow_mut().record(f, st);
        (c, st)
    }

    /// Checks `status` of `f` on `slot` (model state `st`) against `expect`; an error moves the
    /// instance to the Error state.
    fn end(&mut self, f: F, slot: Slot, st: Option<St>, status: Status, expect: Expect) -> R {
        self.stats.borrow_mut().status(status);
        let log = self.log(slot);
        let allows = st.is_some_and(|s| allowed(f, s));
        check_status(f, st, allows, status, expect, &log)?;
        if let (Some(st), Some(i)) = (st, self.inst(slot)) {
            if status == ERROR {
                error_logged(f, st, &i.sink)?;
                i.meta.st = St::Error;
            }
        }
        Ok(())
    }

    fn log(&self, slot: Slot) -> String {
        self.slots
            .get(slot)
            .and_then(Option::as_ref)
            .and_then(|i| i.sink.as_ref())
            .map_or_else(String::new, |s| s.text())
    }

    fn inst(&mut self, slot: Slot) -> Option<&mut Inst> {
        self.slots.get_mut(slot).and_then(Option::as_mut)
    }

    fn meta(&mut self, slot: Slot) -> Option<Meta> {
        self.inst(slot).map(|i| i.meta)
    }

    fn n_of(&self, slot: Slot) -> usize {
        self.env.res.ns[slot.min(1)]
    }

    fn table(&self, slot: Slot) -> &'e Table {
        &self.env.res.tables[slot.min(1)]
    }

    fn nx(&self, slot: Slot) -> usize {
        sstruct::integrate::exchange::continuous_state_count(self.n_of(slot))
    }

    fn ni(&self, slot: Slot) -> usize {
        sstruct::integrate::exchange::event_indicator_count(self.n_of(slot))
    }

    fn run_op(&mut self, op: &Op) -> R {
        match *op {
            Op::Platform => self.platform(),
            Op::Instantiate {
                slot,
                variant,
                flags,
            } => self.instantiate(slot, variant, flags),
            Op::Free { slot } => self.free(slot),
            Op::Debug { slot, on, cats } => {
                let (c, st) = self.begin(F::SetDebugLogging, slot);
                let (s, expect) = set_debug_logging(c, on, cats);
                self.end(F::SetDebugLogging, slot, st, s, expect)
            }
            Op::Setup {
                slot,
                args: (tol, start, stop_def, stop),
            } => {
                let (c, st) = self.begin(F::SetupExperiment, slot);
                let (s, expect, _) = setup_experiment(c, tol, start, stop_def, stop);
                self.end(F::SetupExperiment, slot, st, s, expect)
            }
            Op::Transition { slot, f } => self.transition(slot, TRANSITIONS[f as usize % 6]),
            Op::Init { slot, rec, full } => self.init(slot, rec, full),
            Op::Get {
                slot,
                ty,
                sel,
                pick,
            } => {
                let f = [F::GetReal, F::GetInteger, F::GetBoolean, F::GetString][getter(ty)];
                let (c, st) = self.begin(f, slot);
                let read = Read::call(c, self.table(slot), ty, sel, pick);
                self.end(f, slot, st, read.status, read.expect)?;
                read.check(self.table(slot), self.n_of(slot), st == Some(St::Error))
            }
            Op::Set { slot, args } => self.set(slot, args),
            Op::GetState { slot, into, null } => self.get_state(slot, into, null),
            Op::SetState { slot, from } => {
                let saved = self.inst(slot).map_or(NO_STATE, |i| i.states[from]);
                let expect = if saved.ptr.is_null() {
                    Expect::Error
                } else {
                    Expect::Success
                };
                self.set_state(slot, saved.ptr, expect, Some(saved.meta))
            }
            Op::FreeState { slot, which, null } => self.free_state(slot, which, null),
            Op::SerSize { slot, which, null } => self.ser_size(slot, which, null).map(|_| ()),
            Op::Serialize { slot, which, buf } => self.serialize(slot, which, buf),
            Op::DeSer {
                slot,
                blob,
                mutation,
                pos,
                into,
            } => self.deserialize(slot, blob, mutation, pos, into),
            Op::CsState { slot, which } => self.cs_state(slot, which),
            Op::DirDer { slot, null } => self.dir_der(slot, null),
            Op::CsOnly { slot, f, null } => self.cs_only(slot, CS_ONLY[f as usize % 9], null),
            Op::NewDiscrete { slot, null } => self.new_discrete(slot, null),
            Op::Completed { slot, nulls, noset } => self.completed(slot, nulls, noset),
            Op::SetTime { slot, t } => {
                let (c, st) = self.begin(F::SetTime, slot);
                let times = [0.0, 0.01, 0.25, -1.0, 1e300, -0.0];
                let hostile = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
                let t = if t < VALID_BELOW {
                    times[t as usize % times.len()]
                } else {
                    hostile[t as usize % hostile.len()]
                };
                let expect = if t.is_finite() {
                    Expect::Success
                } else {
                    Expect::Error
                };
                // SAFETY: c is NULL or live.
                let s = unsafe { fmi2SetTime(c, t) };
                self.end(F::SetTime, slot, st, s, expect)
            }
            Op::SetStates { slot, variant, pos } => self.set_states(slot, variant, pos),
            Op::Vector {
                slot,
                which,
                variant,
            } => self.vector(slot, which, variant).map(|_| ()),
        }
    }

    fn platform(&mut self) -> R {
        for f in [F::GetTypesPlatform, F::GetVersion] {
            self.begin(f, NULL_SLOT);
            platform_string(f == F::GetVersion)?;
        }
        Ok(())
    }

    fn instantiate(&mut self, slot: Slot, variant: u8, flags: u8) -> R {
        if slot == NULL_SLOT {
            return Ok(());
        }
        if self.slots[slot].is_some() {
            self.free(slot)?;
        }
        self.begin(F::Instantiate, NULL_SLOT);
        let mut sink = Sink::new();
        let (c, has_logger) =
            self.env
                .res
                .instantiate(slot, MODEL_EXCHANGE, variant, flags, &mut sink)?;
        if !c.is_null() {
            self.slots[slot] = Some(Inst {
                c,
                meta: Meta {
                    st: St::Instantiated,
                    bad_inputs: 0,
                },
                sink: has_logger.then_some(sink),
                states: [NO_STATE; STATE_SLOTS],
            });
        }
        Ok(())
    }

    /// Frees the instance in `slot` (its FMU states first), or calls fmi2FreeInstance(NULL).
    fn free(&mut self, slot: Slot) -> R {
        for which in 0..STATE_SLOTS {
            let live = self
                .inst(slot)
                .is_some_and(|i| !i.states[which].ptr.is_null());
            if live {
                self.free_state(slot, which, false)?;
            }
        }
        let (c, _) = self.begin(F::FreeInstance, slot);
        // SAFETY: c is NULL or a live instance, freed once; the sink is dropped after it.
        unsafe { fmi2FreeInstance(c) };
        if slot != NULL_SLOT {
            self.slots[slot] = None;
        }
        Ok(())
    }

    fn transition(&mut self, slot: Slot, f: F) -> R {
        let (c, st) = self.begin(f, slot);
        // SAFETY: c is NULL or live.
        let s = unsafe {
            match f {
                F::EnterInitializationMode => fmi2EnterInitializationMode(c),
                F::ExitInitializationMode => fmi2ExitInitializationMode(c),
                F::Terminate => fmi2Terminate(c),
                F::Reset => fmi2Reset(c),
                F::EnterEventMode => fmi2EnterEventMode(c),
                _ => fmi2EnterContinuousTimeMode(c),
            }
        };
        // initialisation may refuse the parameters as set; the rest must succeed
        let expect = match f {
            F::EnterInitializationMode | F::ExitInitializationMode => Expect::Any,
            _ => Expect::Success,
        };
        self.end(f, slot, st, s, expect)?;
        if s <= WARNING {
            if let Some(i) = self.inst(slot) {
                i.meta.st = match f {
                    F::EnterInitializationMode => St::InitializationMode,
                    F::ExitInitializationMode | F::EnterEventMode => St::EventMode,
                    F::Terminate => St::Terminated,
                    F::Reset => {
                        i.meta.bad_inputs = 0;
                        St::Instantiated
                    }
                    _ => St::ContinuousTimeMode,
                };
            }
        }
        Ok(())
    }

    fn init(&mut self, slot: Slot, rec: u8, full: bool) -> R {
        if slot == NULL_SLOT {
            return Ok(());
        }
        if self.slots[slot].is_none() {
            self.instantiate(slot, 0, 0)?;
            if self.slots[slot].is_none() {
                return Ok(());
            }
        }
        if full {
            if self.meta(slot).map(|m| m.st) != Some(St::Instantiated) {
                self.transition(slot, F::Reset)?;
            }
            let (c, st) = self.begin(F::SetupExperiment, slot);
            let (s, expect, _) = setup_experiment(c, 0, 0, false, 0);
            self.end(F::SetupExperiment, slot, st, s, expect)?;
            self.transition(slot, F::EnterInitializationMode)?;
            return self.transition(slot, F::ExitInitializationMode);
        }
        // the quick way, as the CS fuzzer restores a running beam
        let rec = rec as usize % RECORDS.len();
        let bytes = &self.env.records[slot][rec];
        let (c, st) = self.begin(F::DeSerializeFMUstate, slot);
        let mut s: FmuState = null_mut();
        // SAFETY: `bytes.len()` bytes; valid out-pointer.
        let r = unsafe {
            fmi2DeSerializeFMUstate(c, bytes.as_ptr().cast::<c_char>(), bytes.len(), &mut s)
        };
        self.end(F::DeSerializeFMUstate, slot, st, r, Expect::Success)?;
        let meta = Meta {
            st: RECORDS[rec],
            bad_inputs: 0,
        };
        self.set_state(slot, s, Expect::Success, Some(meta))?;
        let (c, st) = self.begin(F::FreeFMUstate, slot);
        // SAFETY: freed once.
        let r = unsafe { fmi2FreeFMUstate(c, &mut s) };
        self.end(F::FreeFMUstate, slot, st, r, Expect::Success)
    }

    fn set(&mut self, slot: Slot, args: (u8, u8, u8, u16)) -> R {
        let f = [F::SetReal, F::SetInteger, F::SetBoolean, F::SetString][getter(args.0)];
        let (c, st) = self.begin(f, slot);
        let table = self.table(slot);
        let params = st.map(|s| matches!(s, St::Instantiated | St::InitializationMode));
        let w = Write::call(c, table, args, params);
        self.end(f, slot, st, w.status, w.expect)?;
        // an accepted input reads back as written, and a non-finite one is remembered
        if let Some((vr, x)) = w.input {
            if let Some(i) = self.inst(slot) {
                let bit = input_bit(table, vr);
                if x.is_finite() {
                    i.meta.bad_inputs &= !bit;
                } else {
                    i.meta.bad_inputs |= bit;
                }
            }
            let mut back = 0.0;
            let (c2, st2) = self.begin(F::GetReal, slot);
            // SAFETY: one value reference, one value.
            let g = unsafe { fmi2GetReal(c2, &vr, 1, &mut back) };
            self.end(F::GetReal, slot, st2, g, Expect::Any)?;
            if g <= WARNING && back.to_bits() != x.to_bits() && !(x.is_nan() && back.is_nan()) {
                return Err(fail(format!("input vr {vr} set to {x}, reads {back}")));
            }
        }
        Ok(())
    }

    // -----------------------------------------------------------------------------------------
    // FMU states

    fn get_state(&mut self, slot: Slot, into: usize, null_arg: bool) -> R {
        let (c, st) = self.begin(F::GetFMUstate, slot);
        let mut ptr = self.inst(slot).map_or(null_mut(), |i| i.states[into].ptr);
        let before = ptr;
        let arg: *mut FmuState = if null_arg { null_mut() } else { &mut ptr };
        let expect = if null_arg {
            Expect::Error
        } else {
            Expect::Success
        };
        // SAFETY: arg is NULL or points at NULL or a state of this instance not freed since.
        let s = unsafe { fmi2GetFMUstate(c, arg) };
        self.end(F::GetFMUstate, slot, st, s, expect)?;
        let taken = s <= WARNING && !null_arg;
        if let Some(i) = self.inst(slot) {
            if taken && ptr.is_null() {
                return Err(fail("fmi2GetFMUstate succeeded with a NULL state".into()));
            }
            if taken {
                // the state as it was when taken (this call did not change it)
                let meta = Meta {
                    st: st.expect("live"),
                    ..i.meta
                };
                i.states[into] = Saved { ptr, meta };
            } else if ptr != before {
                return Err(fail(
                    "a failed fmi2GetFMUstate changed the state pointer".into(),
                ));
            }
        }
        Ok(())
    }

    /// `fmi2SetFMUstate(ptr)`; on success the instance takes `meta` (`None`: unknown, then the
    /// FMI state is read back through the calls the model allows).
    fn set_state(&mut self, slot: Slot, ptr: FmuState, expect: Expect, meta: Option<Meta>) -> R {
        let (c, st) = self.begin(F::SetFMUstate, slot);
        // SAFETY: the state is NULL or a live state (of this FMU).
        let s = unsafe { fmi2SetFMUstate(c, ptr) };
        self.end(F::SetFMUstate, slot, st, s, expect)?;
        if s <= WARNING {
            if let (Some(i), Some(m)) = (self.inst(slot), meta) {
                i.meta = m;
            }
        }
        Ok(())
    }

    fn free_state(&mut self, slot: Slot, which: usize, null_arg: bool) -> R {
        let (c, st) = self.begin(F::FreeFMUstate, slot);
        let mut ptr = self.inst(slot).map_or(null_mut(), |i| i.states[which].ptr);
        let arg: *mut FmuState = if null_arg { null_mut() } else { &mut ptr };
        // freeing "nothing" (a NULL argument or a NULL state) is ignored by the standard
        // SAFETY: arg is NULL or points at NULL or a live state of this instance.
        let s = unsafe { fmi2FreeFMUstate(c, arg) };
        self.end(F::FreeFMUstate, slot, st, s, Expect::Success)?;
        if let Some(i) = self.inst(slot) {
            if !null_arg && s <= WARNING {
                if !ptr.is_null() {
                    return Err(fail(
                        "fmi2FreeFMUstate did not set *FMUstate to NULL".into(),
                    ));
                }
                i.states[which] = NO_STATE;
            }
        }
        Ok(())
    }

    /// `fmi2SerializedFMUstateSize` of state `which`; the size (64 if refused).
    fn ser_size(
        &mut self,
        slot: Slot,
        which: usize,
        null_arg: bool,
    ) -> Result<usize, TestCaseError> {
        let (c, st) = self.begin(F::SerializedFMUstateSize, slot);
        let ptr = self.inst(slot).map_or(null_mut(), |i| i.states[which].ptr);
        let mut size = 0usize;
        let expect = if ptr.is_null() || null_arg {
            Expect::Error
        } else {
            Expect::Success
        };
        let arg: *mut usize = if null_arg { null_mut() } else { &mut size };
        // SAFETY: ptr is NULL or live, arg NULL or valid.
        let s = unsafe { fmi2SerializedFMUstateSize(c, ptr, arg) };
        self.end(F::SerializedFMUstateSize, slot, st, s, expect)?;
        if s > WARNING || null_arg {
            return Ok(64);
        }
        if !(16..100_000_000).contains(&size) {
            return Err(fail(format!("implausible serialized size {size}")));
        }
        Ok(size)
    }

    fn serialize(&mut self, slot: Slot, which: usize, buf: u8) -> R {
        let saved = self.inst(slot).map_or(NO_STATE, |i| i.states[which]);
        // the size of a live state (a NULL one is refused by both calls: straight to the second)
        let size = if saved.ptr.is_null() {
            64
        } else {
            self.ser_size(slot, which, false)?
        };
        let (c, st) = self.begin(F::SerializeFMUstate, slot);
        let expect = if saved.ptr.is_null() {
            Expect::Error
        } else {
            Expect::Success
        };
        let (len, null_buf, expect) = match buf {
            0..=149 => (size, false, expect),
            150..=219 => (size + 16, false, expect),
            220..=239 => (size.saturating_sub(1), false, Expect::Error),
            _ => (size, true, Expect::Error),
        };
        let mut bytes = vec![0u8; len];
        let p = if null_buf {
            null_mut()
        } else {
            bytes.as_mut_ptr().cast::<c_char>()
        };
        // SAFETY: p is NULL or has len bytes; the state is NULL or live.
        let s = unsafe { fmi2SerializeFMUstate(c, saved.ptr, p, len) };
        self.end(F::SerializeFMUstate, slot, st, s, expect)?;
        if s <= WARNING && !null_buf && len >= size && self.blobs.len() < 8 {
            bytes.truncate(size);
            let n = self.n_of(slot);
            self.blobs.push(Blob {
                bytes,
                n,
                meta: saved.meta,
            });
        }
        Ok(())
    }

    fn deserialize(&mut self, slot: Slot, blob: u8, mutation: u8, pos: u32, into: usize) -> R {
        let (c, st) = self.begin(F::DeSerializeFMUstate, slot);
        let n = self.n_of(slot);
        let chosen =
            (!self.blobs.is_empty()).then(|| &self.blobs[blob as usize % self.blobs.len()]);
        let (bytes, meta) = match chosen {
            Some(b) => (b.bytes.clone(), Some((b.n, b.meta))),
            None => (Vec::new(), None),
        };
        let (bytes, unchanged, null_bytes) = mutate(bytes, mutation, pos);
        let valid = unchanged && meta.is_some_and(|(bn, _)| bn == n);
        let mut ptr = self.inst(slot).map_or(null_mut(), |i| i.states[into].ptr);
        let before = ptr;
        let bp = if null_bytes {
            null()
        } else {
            bytes.as_ptr().cast::<c_char>()
        };
        let expect = if valid {
            Expect::Success
        } else {
            Expect::Error
        };
        // SAFETY: bp is NULL or has bytes.len() bytes; ptr is NULL or a live state.
        let s = unsafe { fmi2DeSerializeFMUstate(c, bp, bytes.len(), &mut ptr) };
        self.end(F::DeSerializeFMUstate, slot, st, s, expect)?;
        if let Some(i) = self.inst(slot) {
            if s <= WARNING {
                let (_, meta) = meta.expect("only a valid blob is accepted");
                if ptr.is_null() {
                    return Err(fail("fmi2DeSerializeFMUstate succeeded with NULL".into()));
                }
                i.states[into] = Saved { ptr, meta };
            } else if ptr != before {
                return Err(fail(
                    "a refused deserialization changed the state pointer".into(),
                ));
            }
        }
        Ok(())
    }

    /// A state of the Co-Simulation instance: `which` even, the live one; odd, deserialized by
    /// this instance (and freed). One taken in Step Complete must be refused by an ME instance;
    /// one taken in Instantiated carries no interface (the instance is the same before
    /// initialisation) and restores as Instantiated.
    fn cs_state(&mut self, slot: Slot, which: u8) -> R {
        let k = usize::from(which / 2 % 2);
        let meta = Meta {
            st: [St::Error, St::Instantiated][k],
            bad_inputs: 0,
        };
        // the CS instance has slot 0's N
        let (expect, meta) = match (k, slot) {
            (1, 0) => (Expect::Success, Some(meta)),
            _ => (Expect::Error, None),
        };
        if which % 2 == 0 {
            return self.set_state(slot, self.env.cs_states[k], expect, meta);
        }
        let (c, st) = self.begin(F::DeSerializeFMUstate, slot);
        let bytes = &self.env.cs_bytes[k];
        let mut s: FmuState = null_mut();
        let de_expect = if slot == 0 {
            Expect::Success
        } else {
            Expect::Error
        };
        // SAFETY: `bytes.len()` bytes; valid out-pointer.
        let r = unsafe {
            fmi2DeSerializeFMUstate(c, bytes.as_ptr().cast::<c_char>(), bytes.len(), &mut s)
        };
        self.end(F::DeSerializeFMUstate, slot, st, r, de_expect)?;
        if r > WARNING {
            return Ok(());
        }
        self.set_state(slot, s, expect, meta)?;
        let (c, st) = self.begin(F::FreeFMUstate, slot);
        // SAFETY: freed once.
        let r = unsafe { fmi2FreeFMUstate(c, &mut s) };
        self.end(F::FreeFMUstate, slot, st, r, Expect::Success)
    }

    // -----------------------------------------------------------------------------------------
    // Derivatives and the Co-Simulation functions

    fn dir_der(&mut self, slot: Slot, null_all: bool) -> R {
        let (c, st) = self.begin(F::GetDirectionalDerivative, slot);
        let (s, expect, d) = directional_derivative(c, self.table(slot), null_all);
        self.end(F::GetDirectionalDerivative, slot, st, s, expect)?;
        if s <= WARNING && !d.is_finite() {
            return Err(fail(format!("directional derivative {d}")));
        }
        Ok(())
    }

    /// A Co-Simulation-only function with plausible arguments (or NULL ones): an `fmi2Error`
    /// in every state of an ME instance.
    fn cs_only(&mut self, slot: Slot, f: F, null_arg: bool) -> R {
        let (c, st) = self.begin(f, slot);
        let vr = [self.table(slot).by_name("T_r").unwrap().vr];
        let order: [c_int; 1] = [1];
        let mut v = [0.5];
        let (mut r, mut i, mut s_v) = (f64::NAN, -7 as c_int, null::<c_char>());
        let vp = if null_arg { null_mut() } else { v.as_mut_ptr() };
        // SAFETY: arrays of length 1 or NULL; out-pointers NULL or valid.
        let s = unsafe {
            match f {
                F::SetRealInputDerivatives => {
                    fmi2SetRealInputDerivatives(c, vr.as_ptr(), 1, order.as_ptr(), vp)
                }
                F::GetRealOutputDerivatives => {
                    fmi2GetRealOutputDerivatives(c, vr.as_ptr(), 1, order.as_ptr(), vp)
                }
                F::DoStep => fmi2DoStep(c, 0.0, 1e-3, c_int::from(null_arg)),
                F::CancelStep => fmi2CancelStep(c),
                F::GetStatus => fmi2GetStatus(c, DO_STEP_STATUS, &mut i),
                F::GetRealStatus => fmi2GetRealStatus(c, LAST_SUCCESSFUL_TIME, &mut r),
                F::GetIntegerStatus => fmi2GetIntegerStatus(c, LAST_SUCCESSFUL_TIME, &mut i),
                F::GetBooleanStatus => fmi2GetBooleanStatus(c, TERMINATED, &mut i),
                _ => fmi2GetStringStatus(c, PENDING_STATUS, &mut s_v),
            }
        };
        // a Co-Simulation function on an ME instance: refused in every state, the shared
        // ones (Instantiated, Terminated, Error) included
        self.end(f, slot, st, s, Expect::Error)
    }

    // -----------------------------------------------------------------------------------------
    // Model Exchange

    fn new_discrete(&mut self, slot: Slot, null_arg: bool) -> R {
        let (c, st) = self.begin(F::NewDiscreteStates, slot);
        let mut info = event_info();
        let arg: *mut EventInfo = if null_arg { null_mut() } else { &mut info };
        // SAFETY: arg NULL or valid.
        let s = unsafe { fmi2NewDiscreteStates(c, arg) };
        let expect = if null_arg {
            Expect::Error
        } else {
            Expect::Success
        };
        self.end(F::NewDiscreteStates, slot, st, s, expect)?;
        if s > WARNING || null_arg {
            return Ok(());
        }
        let flags = [
            info.new_discrete_states_needed,
            info.terminate_simulation,
            info.nominals_of_continuous_states_changed,
            info.values_of_continuous_states_changed,
            info.next_event_time_defined,
        ];
        if info.new_discrete_states_needed != 0 || flags.iter().any(|&b| !(b == 0 || b == 1)) {
            return Err(fail(format!(
                "fmi2NewDiscreteStates: event info {info:?} (newDiscreteStatesNeeded must be \
                 fmi2False)"
            )));
        }
        // the mode is now the laws' own at the state: every guard holds
        if let Some(z) = self.vector(slot, 1, 0)? {
            if let Some(k) = z.iter().position(|&v| v < 0.0) {
                return Err(fail(format!(
                    "after fmi2NewDiscreteStates event indicator {k} = {} < 0 ({z:?})",
                    z[k]
                )));
            }
        }
        Ok(())
    }

    fn completed(&mut self, slot: Slot, nulls: u8, noset: bool) -> R {
        let (c, st) = self.begin(F::CompletedIntegratorStep, slot);
        let (mut enter, mut term) = (7 as c_int, 7 as c_int);
        let nulls = if nulls < VALID_BELOW {
            0
        } else {
            1 + nulls % 3
        };
        let ep: *mut c_int = if nulls & 1 != 0 {
            null_mut()
        } else {
            &mut enter
        };
        let tp: *mut c_int = if nulls & 2 != 0 {
            null_mut()
        } else {
            &mut term
        };
        // SAFETY: out-pointers NULL or valid.
        let s = unsafe { fmi2CompletedIntegratorStep(c, c_int::from(noset), ep, tp) };
        let expect = if nulls != 0 {
            Expect::Error
        } else {
            Expect::Success
        };
        self.end(F::CompletedIntegratorStep, slot, st, s, expect)?;
        if s <= WARNING && nulls == 0 && (enter != 0 || !(term == 0 || term == 1)) {
            return Err(fail(format!(
                "fmi2CompletedIntegratorStep: enterEventMode = {enter}, terminateSimulation = \
                 {term} (every switch has an indicator: no event may be asked for)"
            )));
        }
        Ok(())
    }

    /// `fmi2SetContinuousStates`: valid (the states as read, perturbed), or non-finite (Discard,
    /// nothing taken), or a wrong count or NULL array (Error).
    fn set_states(&mut self, slot: Slot, variant: u8, pos: u32) -> R {
        let nx = self.nx(slot);
        let before = self.read_states(slot)?;
        let (c, st) = self.begin(F::SetContinuousStates, slot);
        let mut x = before.clone().unwrap_or_else(|| vec![0.1; nx]);
        let p = pos as usize;
        let mut rng = u64::from(pos) | 1;
        let mut next = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        // (array, count, NULL, expectation)
        let (len, null_x, expect) = match variant {
            0..=39 => (nx, false, Expect::Success),
            40..=149 => {
                x.iter_mut().for_each(|v| *v += 1e-3 * next());
                (nx, false, Expect::Success)
            }
            150..VALID_BELOW => {
                x.iter_mut()
                    .for_each(|v| *v += 0.5 * next() * v.abs().max(0.1));
                (nx, false, Expect::Success)
            }
            200..=219 => {
                x[p % nx] = bad[p % 3];
                (nx, false, Expect::Discard)
            }
            220..=225 => {
                x.iter_mut().for_each(|v| *v = 1e300 * next());
                (nx, false, Expect::Success)
            }
            226..=235 => (nx - 1, false, Expect::Error),
            236..=243 => {
                x.push(0.0);
                (nx + 1, false, Expect::Error)
            }
            244..=247 => (0, false, Expect::Error),
            _ => (nx, true, Expect::Error),
        };
        let xp = if null_x { null() } else { x.as_ptr() };
        // SAFETY: xp is NULL or holds len values.
        let s = unsafe { fmi2SetContinuousStates(c, xp, len) };
        self.end(F::SetContinuousStates, slot, st, s, expect)?;
        // taken bit for bit, or (refused) unchanged
        let after = self.read_states(slot)?;
        let want = if s <= WARNING {
            Some(&x)
        } else {
            before.as_ref()
        };
        if let (Some(want), Some(after)) = (want, &after) {
            if bits(want) != bits(after) {
                return Err(fail(format!(
                    "fmi2SetContinuousStates returned {s}: the states read {after:?}, not \
                     {want:?}"
                )));
            }
        }
        Ok(())
    }

    /// The continuous states, where the model says they can be read.
    fn read_states(&mut self, slot: Slot) -> Result<Option<Vec<f64>>, TestCaseError> {
        match self.meta(slot).map(|m| m.st) {
            Some(St::EventMode | St::ContinuousTimeMode | St::Terminated) => {
                self.vector(slot, 2, 0)
            }
            _ => Ok(None),
        }
    }

    /// `fmi2GetDerivatives` (0), `fmi2GetEventIndicators` (1), `fmi2GetContinuousStates` (2) or
    /// `fmi2GetNominalsOfContinuousStates` (3), with the right count or (`variant` ≥
    /// [`VALID_BELOW`]) a wrong one or NULL; the values when read.
    fn vector(
        &mut self,
        slot: Slot,
        which: u8,
        variant: u8,
    ) -> Result<Option<Vec<f64>>, TestCaseError> {
        let f = [
            F::GetDerivatives,
            F::GetEventIndicators,
            F::GetContinuousStates,
            F::GetNominalsOfContinuousStates,
        ][which as usize % 4];
        let (c, st) = self.begin(f, slot);
        let want = if f == F::GetEventIndicators {
            self.ni(slot)
        } else {
            self.nx(slot)
        };
        let (len, null_v) = match variant {
            0..VALID_BELOW => (want, false),
            200..=219 => (want - 1, false),
            220..=239 => (want + 1, false),
            240..=247 => (0, false),
            _ => (want, true),
        };
        const SENTINEL: f64 = -12345.0;
        let mut v = vec![SENTINEL; len];
        let vp = if null_v { null_mut() } else { v.as_mut_ptr() };
        // SAFETY: vp is NULL or holds len values; c is NULL or live.
        let s = unsafe {
            match f {
                F::GetDerivatives => fmi2GetDerivatives(c, vp, len),
                F::GetEventIndicators => fmi2GetEventIndicators(c, vp, len),
                F::GetContinuousStates => fmi2GetContinuousStates(c, vp, len),
                _ => fmi2GetNominalsOfContinuousStates(c, vp, len),
            }
        };
        let meta = self.meta(slot);
        let bad_inputs = meta.is_some_and(|m| m.bad_inputs != 0);
        let valid = len == want && !null_v;
        let evaluates = matches!(f, F::GetDerivatives | F::GetEventIndicators);
        let expect = match (valid, st) {
            (false, _) => Expect::Error,
            // a NaN input: no derivative, no indicator
            (true, _) if evaluates && bad_inputs => Expect::Discard,
            // the Error state may have come before initialisation; a state far out may give
            // non-finite derivatives
            (true, Some(St::Error)) => Expect::Any,
            (true, _) if evaluates => Expect::Any,
            (true, _) => Expect::Success,
        };
        self.end(f, slot, st, s, expect)?;
        if !valid {
            return Ok(None);
        }
        if s == DISCARD && bad_inputs && v.iter().any(|&x| x != SENTINEL) {
            return Err(fail(format!(
                "{f:?} discarded for a non-finite input but wrote {v:?}"
            )));
        }
        if s > WARNING {
            return Ok(None);
        }
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            return Err(fail(format!("{f:?}: value {k} = {} ({v:?})", v[k])));
        }
        if f == F::GetNominalsOfContinuousStates && v.iter().any(|&x| x <= 0.0) {
            return Err(fail(format!("{f:?}: a nominal ≤ 0 ({v:?})")));
        }
        Ok(Some(v))
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn random_model_exchange_call_sequences_keep_every_invariant() {
    run(&MeFuzzer(Env::new()));
}
