//! Call-sequence fuzzing of the exported FMI 2.0 Co-Simulation functions (issue 6, item 1).
//!
//! Random sequences of calls of all 34 `fmi2*` functions, with random and hostile arguments, are
//! run in-process against the library (through the C ABI of the standard header, exactly as an
//! importer calls it, with a real printf-style C logger), next to a reference model of the FMI
//! 2.0 CS state machine (FMI-NOTES §6, the Reference-FMUs' `MASK_fmi2*` table). Invariants
//! checked after every call:
//! - no panic escapes (it would abort the test process) and none is even caught: no call
//!   returns `fmi2Fatal`, which the FMU reserves for a panic caught at the boundary;
//! - every return is a valid `fmi2Status` of a synchronous FMU (`fmi2OK` … `fmi2Error`);
//! - a call not allowed in the model's current state returns `fmi2Error`, and every `fmi2Error`
//!   of a live instance comes with a logged reason and moves the model to the Error state, whose
//!   restrictions later calls must then respect (the Error state is sticky);
//! - arguments the standard makes invalid (NULL arrays with `nvr > 0`, unknown or wrongly typed
//!   value references, non-settable variables, out-of-range parameters, negative/NaN/inf step
//!   sizes, altered serialized states, absent FMU states) give `fmi2Error` (or `fmi2Discard`
//!   for steps) where the state allows the call;
//! - valid calls succeed where the model says they must (valid instantiation, reset,
//!   terminate, exact serialize/deserialize round trips, in-range parameters), and a restored
//!   FMU state brings back its FMI state;
//! - every value read back (outputs, calculated parameters, parameters, status values,
//!   derivatives) is finite; an input reads back what the master wrote, except in the Error
//!   state, where the getters read the last good state and an input its last finite value.
//!
//! What "freed states" means here: a state is freed with `fmi2FreeFMUstate`, after which the
//! test passes NULL, or a fresh state, in its place — never the freed pointer, whose use the
//! standard forbids (no FMU can detect it). FMU states are always freed before their instance.
//! "nvr mismatch" means `nvr = 0` with NULL or dangling arrays, and NULL arrays with `nvr > 0`;
//! an `nvr` larger than the caller's arrays is an out-of-bounds read no FMU can detect.
//!
//! The number of sequences is `ROBUST_FUZZ_CASES` (default 100 000 in release, the build the
//! test command uses; 3 000 in a debug build); the count, the number of
//! calls, the time taken and the state coverage are printed on stderr (not captured). A
//! watchdog aborts with the running sequence if one call hangs.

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

/// The FMI 2.0 CS states a synchronous FMU can be in (no StepInProgress/StepCanceled: this FMU
/// never returns fmi2Pending). Fatal is never expected.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum St {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}

const STATES: [St; 6] = [
    St::Instantiated,
    St::InitializationMode,
    St::StepComplete,
    St::StepFailed,
    St::Terminated,
    St::Error,
];

/// The 34 functions of FMI 2.0 CS.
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

const ALL_F: [F; 34] = [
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

impl F {
    /// Functions that take no instance (or create one).
    fn stateless(self) -> bool {
        matches!(self, F::GetTypesPlatform | F::GetVersion | F::Instantiate)
    }
}

/// Whether `f` may be called in state `s` (FMI-NOTES §6).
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
        | F::DeSerializeFMUstate => &[
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            Terminated,
            Error,
        ],
        F::SetupExperiment | F::EnterInitializationMode => &[Instantiated],
        F::ExitInitializationMode => &[InitializationMode],
        F::GetReal | F::GetInteger | F::GetBoolean | F::GetString | F::GetDirectionalDerivative => {
            &[
                InitializationMode,
                StepComplete,
                StepFailed,
                Terminated,
                Error,
            ]
        }
        F::SetReal | F::SetInteger | F::SetBoolean | F::SetString | F::SetRealInputDerivatives => {
            &[Instantiated, InitializationMode, StepComplete]
        }
        F::GetRealOutputDerivatives => &[StepComplete, StepFailed, Terminated, Error],
        F::DoStep => &[StepComplete],
        F::CancelStep => &[],
        F::GetStatus
        | F::GetRealStatus
        | F::GetIntegerStatus
        | F::GetBooleanStatus
        | F::GetStringStatus => {
            // Reference-FMUs leave Error out; the FMI 2.0 errata (fmi-standard PR #1974) allow
            // every fmi2Get* after an error, and this FMU answers them there
            &[StepComplete, StepFailed, Terminated, Error]
        }
        F::Terminate => &[StepComplete, StepFailed],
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
        tol: u8,
        start: u8,
        stop_def: bool,
        stop: u8,
    },
    Enter {
        slot: Slot,
    },
    Exit {
        slot: Slot,
    },
    Terminate {
        slot: Slot,
    },
    Reset {
        slot: Slot,
    },
    /// To Step Complete the ordinary way from wherever the slot is: instantiate if empty,
    /// reset unless Instantiated, then setup, enter and exit initialisation.
    Init {
        slot: Slot,
        full: bool,
        /// Restore a beam under a 10⁸ N tip load, whose next step diverges (to Step Failed).
        blow: bool,
    },
    Get {
        slot: Slot,
        ty: u8,
        sel: u8,
        pick: u16,
    },
    Set {
        slot: Slot,
        ty: u8,
        target: u8,
        value: u8,
        pick: u16,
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
    DirDer {
        slot: Slot,
        variant: u8,
    },
    InDer {
        slot: Slot,
        variant: u8,
    },
    OutDer {
        slot: Slot,
        variant: u8,
    },
    Step {
        slot: Slot,
        t: u8,
        h: u8,
        noset: bool,
    },
    Cancel {
        slot: Slot,
    },
    Status {
        slot: Slot,
        f: u8,
        kind: u8,
        null: bool,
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
            Op::Enter { .. } => "Enter",
            Op::Exit { .. } => "Exit",
            Op::Terminate { .. } => "Terminate",
            Op::Reset { .. } => "Reset",
            Op::Init { .. } => "Init",
            Op::Get { .. } => "Get",
            Op::Set { .. } => "Set",
            Op::GetState { .. } => "GetState",
            Op::SetState { .. } => "SetState",
            Op::FreeState { .. } => "FreeState",
            Op::SerSize { .. } => "SerSize",
            Op::Serialize { .. } => "Serialize",
            Op::DeSer { .. } => "DeSer",
            Op::DirDer { .. } => "DirDer",
            Op::InDer { .. } => "InDer",
            Op::OutDer { .. } => "OutDer",
            Op::Step { .. } => "Step",
            Op::Cancel { .. } => "Cancel",
            Op::Status { .. } => "Status",
        }
    }
}

fn op() -> impl Strategy<Value = Op> {
    let st = 0..STATE_SLOTS;
    prop_oneof![
        1 => Just(Op::Platform),
        2 => (slot(), any::<u8>(), any::<u8>())
            .prop_map(|(slot, variant, flags)| Op::Instantiate { slot, variant, flags }),
        1 => slot().prop_map(|slot| Op::Free { slot }),
        1 => (slot(), any::<bool>(), any::<u8>())
            .prop_map(|(slot, on, cats)| Op::Debug { slot, on, cats }),
        3 => (slot(), any::<u8>(), any::<u8>(), any::<bool>(), any::<u8>()).prop_map(
            |(slot, tol, start, stop_def, stop)| Op::Setup { slot, tol, start, stop_def, stop }
        ),
        3 => slot().prop_map(|slot| Op::Enter { slot }),
        3 => slot().prop_map(|slot| Op::Exit { slot }),
        2 => slot().prop_map(|slot| Op::Terminate { slot }),
        5 => (slot(), proptest::bool::weighted(0.02), proptest::bool::weighted(0.3))
            .prop_map(|(slot, full, blow)| Op::Init { slot, full, blow }),
        2 => slot().prop_map(|slot| Op::Reset { slot }),
        8 => (slot(), real_mostly(), any::<u8>(), any::<u16>())
            .prop_map(|(slot, ty, sel, pick)| Op::Get { slot, ty, sel, pick }),
        8 => (slot(), real_mostly(), any::<u8>(), any::<u8>(), any::<u16>()).prop_map(
            |(slot, ty, target, value, pick)| Op::Set { slot, ty, target, value, pick }
        ),
        3 => (slot(), st.clone(), rare())
            .prop_map(|(slot, into, null)| Op::GetState { slot, into, null }),
        3 => (slot(), st.clone()).prop_map(|(slot, from)| Op::SetState { slot, from }),
        2 => (slot(), st.clone(), rare())
            .prop_map(|(slot, which, null)| Op::FreeState { slot, which, null }),
        1 => (slot(), st.clone(), rare())
            .prop_map(|(slot, which, null)| Op::SerSize { slot, which, null }),
        3 => (slot(), st.clone(), any::<u8>())
            .prop_map(|(slot, which, buf)| Op::Serialize { slot, which, buf }),
        3 => (slot(), any::<u8>(), any::<u8>(), any::<u32>(), st).prop_map(
            |(slot, blob, mutation, pos, into)| Op::DeSer { slot, blob, mutation, pos, into }
        ),
        1 => (slot(), any::<u8>()).prop_map(|(slot, variant)| Op::DirDer { slot, variant }),
        1 => (slot(), any::<u8>()).prop_map(|(slot, variant)| Op::InDer { slot, variant }),
        1 => (slot(), any::<u8>()).prop_map(|(slot, variant)| Op::OutDer { slot, variant }),
        12 => (slot(), any::<u8>(), any::<u8>(), any::<bool>())
            .prop_map(|(slot, t, h, noset)| Op::Step { slot, t, h, noset }),
        1 => slot().prop_map(|slot| Op::Cancel { slot }),
        3 => (slot(), 0u8..5, any::<u8>(), rare())
            .prop_map(|(slot, f, kind, null)| Op::Status { slot, f, kind, null }),
    ]
}

// ---------------------------------------------------------------------------------------------
// The fixed environment: resources, value references

/// Everything a sequence needs that does not change: the resources folders (one per N, and
/// hostile ones) and the records of running beams.
struct Env {
    res: Resources,
    /// Serialized state of each slot's beam, running (Step Complete at `running_time`).
    running: [Vec<u8>; 2],
    /// The same with a 10⁸ N tip load set: its next step diverges.
    diverging: [Vec<u8>; 2],
    running_time: f64,
}

impl Env {
    fn new() -> Env {
        let res = Resources::new("fuzz");
        let ns = res.ns;
        Env {
            res,
            running: ns.map(|n| running_record(n, 0.4)),
            diverging: ns.map(|n| running_record(n, 1e8)),
            running_time: 0.01,
        }
    }
}

fn running_record(n: usize, load: f64) -> Vec<u8> {
    let mut fmu = Fmu::new("fuzz-record", n);
    fmu.initialize();
    let t_r = fmu.vr("T_r");
    assert_eq!(fmu.set_real(t_r, 0.4), OK);
    for k in 0..10 {
        assert_eq!(fmu.do_step(k as f64 * 1e-3, 1e-3), OK);
    }
    assert_eq!(fmu.set_real(t_r, load), OK);
    let mut s: FmuState = null_mut();
    // SAFETY: live instance, valid out-pointer; the state is freed once.
    unsafe {
        assert_eq!(fmi2GetFMUstate(fmu.c, &mut s), OK);
        let b = serialized(fmu.c, s);
        assert_eq!(fmi2FreeFMUstate(fmu.c, &mut s), OK);
        b
    }
}

// ---------------------------------------------------------------------------------------------
// The world of one sequence

#[derive(Clone, Copy)]
struct Saved {
    ptr: FmuState,
    st: St,
    time: f64,
}

const NO_STATE: Saved = Saved {
    ptr: null_mut(),
    st: St::Error,
    time: 0.0,
};

struct Inst {
    c: Component,
    st: St,
    /// Log sink; `None` when instantiated without a logger.
    sink: Option<Box<Sink>>,
    /// Start time given to fmi2SetupExperiment.
    start: f64,
    /// Current communication point as the model knows it.
    time: f64,
    /// The `t` of the last fmi2DoStep that returned fmi2Discard.
    last_good: Option<f64>,
    states: [Saved; STATE_SLOTS],
}

struct Blob {
    bytes: Vec<u8>,
    n: usize,
    st: St,
    time: f64,
}

struct World<'e> {
    env: &'e Env,
    slots: [Option<Inst>; 2],
    blobs: Vec<Blob>,
    stats: &'e RefCell<Stats<F, St>>,
}

impl<'e> World<'e> {
    fn new(env: &'e Env, stats: &'e RefCell<Stats<F, St>>) -> Self {
        World {
            env,
            slots: [None, None],
            blobs: Vec::new(),
            stats,
        }
    }
    /// The component and model state of `slot` (NULL and `None` when empty or the NULL slot);
    /// clears its log and records the coverage of `f`.
    fn begin(&mut self, f: F, slot: Slot) -> (Component, Option<St>) {
        let (c, st) = match self.slots.get_mut(slot).and_then(Option::as_mut) {
            Some(i) => {
                if let Some(s) = i.sink.as_mut() {
                    s.clear();
                }
                (i.c, Some(i.st))
            }
            None => (null_mut(), None),
        };
        self.stats.borrow_mut().record(f, st);
        (c, st)
    }

    /// Checks `status` of `f` on `slot` (model state `st`) against `expect`, and applies the
    /// generic effects: an error moves the instance to the Error state.
    fn end(&mut self, f: F, slot: Slot, st: Option<St>, status: Status, expect: Expect) -> R {
        self.stats.borrow_mut().status(status);
        let log = self.log(slot);
        let allows = st.is_some_and(|s| allowed(f, s));
        check_status(f, st, allows, status, expect, &log)?;
        if let (Some(st), Some(i)) = (st, self.slots.get_mut(slot).and_then(Option::as_mut)) {
            if status == ERROR {
                error_logged(f, st, &i.sink)?;
                i.st = St::Error;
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

    fn n_of(&self, slot: Slot) -> usize {
        self.env.res.ns[slot.min(1)]
    }

    fn table(&self, slot: Slot) -> &'e Table {
        &self.env.res.tables[slot.min(1)]
    }

    fn run(&mut self, op: &Op) -> R {
        match *op {
            Op::Platform => self.platform(),
            Op::Instantiate {
                slot,
                variant,
                flags,
            } => self.instantiate(slot, variant, flags),
            Op::Free { slot } => self.free(slot),
            Op::Debug { slot, on, cats } => self.debug(slot, on, cats),
            Op::Setup {
                slot,
                tol,
                start,
                stop_def,
                stop,
            } => self.setup(slot, tol, start, stop_def, stop),
            Op::Enter { slot } => self.transition(slot, F::EnterInitializationMode),
            Op::Exit { slot } => self.transition(slot, F::ExitInitializationMode),
            Op::Terminate { slot } => self.transition(slot, F::Terminate),
            Op::Reset { slot } => self.transition(slot, F::Reset),
            Op::Init { slot, full, blow } => self.init(slot, full, blow),
            Op::Get {
                slot,
                ty,
                sel,
                pick,
            } => self.get(slot, ty, sel, pick),
            Op::Set {
                slot,
                ty,
                target,
                value,
                pick,
            } => self.set(slot, ty, target, value, pick),
            Op::GetState { slot, into, null } => self.get_state(slot, into, null),
            Op::SetState { slot, from } => self.set_state(slot, from),
            Op::FreeState { slot, which, null } => self.free_state(slot, which, null),
            Op::SerSize { slot, which, null } => self.ser_size(slot, which, null),
            Op::Serialize { slot, which, buf } => self.serialize(slot, which, buf),
            Op::DeSer {
                slot,
                blob,
                mutation,
                pos,
                into,
            } => self.deserialize(slot, blob, mutation, pos, into),
            Op::DirDer { slot, variant } => self.dir_der(slot, variant),
            Op::InDer { slot, variant } => self.in_der(slot, variant),
            Op::OutDer { slot, variant } => self.out_der(slot, variant),
            Op::Step { slot, t, h, noset } => self.step(slot, t, h, noset),
            Op::Cancel { slot } => {
                let (c, st) = self.begin(F::CancelStep, slot);
                // SAFETY: c is NULL or live.
                let s = unsafe { fmi2CancelStep(c) };
                self.end(F::CancelStep, slot, st, s, Expect::Error)
            }
            Op::Status {
                slot,
                f,
                kind,
                null,
            } => self.status(slot, f, kind, null),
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
        // a Model Exchange instance (a valid variant) is freed at once: tests/robust_fuzz_me.rs
        // fuzzes the Model Exchange machine
        let (c, has_logger) =
            self.env
                .res
                .instantiate(slot, CO_SIMULATION, variant, flags, &mut sink)?;
        if !c.is_null() {
            self.slots[slot] = Some(Inst {
                c,
                st: St::Instantiated,
                sink: has_logger.then_some(sink),
                start: 0.0,
                time: 0.0,
                last_good: None,
                states: [NO_STATE; STATE_SLOTS],
            });
        }
        Ok(())
    }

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

    fn debug(&mut self, slot: Slot, on: bool, cats: u8) -> R {
        let (c, st) = self.begin(F::SetDebugLogging, slot);
        let (s, expect) = set_debug_logging(c, on, cats);
        self.end(F::SetDebugLogging, slot, st, s, expect)
    }

    fn setup(&mut self, slot: Slot, tol: u8, start: u8, stop_def: bool, stop: u8) -> R {
        let (c, st) = self.begin(F::SetupExperiment, slot);
        let (s, expect, t0) = setup_experiment(c, tol, start, stop_def, stop);
        self.end(F::SetupExperiment, slot, st, s, expect)?;
        if s <= WARNING {
            if let Some(i) = self.inst(slot) {
                i.start = t0;
                i.time = t0;
            }
        }
        Ok(())
    }

    fn init(&mut self, slot: Slot, full: bool, blow: bool) -> R {
        if slot == NULL_SLOT {
            return Ok(());
        }
        if !full {
            return self.restore_running(slot, blow);
        }
        match self.slots[slot].as_ref().map(|i| i.st) {
            None => self.instantiate(slot, 0, 0)?,
            Some(St::Instantiated) => {}
            Some(_) => self.transition(slot, F::Reset)?,
        }
        self.setup(slot, 0, 0, false, 0)?;
        self.transition(slot, F::EnterInitializationMode)?;
        self.transition(slot, F::ExitInitializationMode)
    }

    /// To Step Complete the quick way (as fmusim restores a saved run): deserialize the record
    /// of a running beam, set it, free it. The full initialisation computes the RK4 stability
    /// limit and the static equilibrium, milliseconds each; this takes microseconds.
    fn restore_running(&mut self, slot: Slot, blow: bool) -> R {
        if self.slots[slot].is_none() {
            self.instantiate(slot, 0, 0)?;
            if self.slots[slot].is_none() {
                return Ok(());
            }
        }
        let records = if blow {
            &self.env.diverging
        } else {
            &self.env.running
        };
        let (bytes, time) = (&records[slot], self.env.running_time);
        let (c, st) = self.begin(F::DeSerializeFMUstate, slot);
        let mut s: FmuState = null_mut();
        // SAFETY: `bytes.len()` bytes; valid out-pointer.
        let r = unsafe {
            fmi2DeSerializeFMUstate(c, bytes.as_ptr().cast::<c_char>(), bytes.len(), &mut s)
        };
        self.end(F::DeSerializeFMUstate, slot, st, r, Expect::Success)?;
        let (c, st) = self.begin(F::SetFMUstate, slot);
        // SAFETY: s is a live state of this instance.
        let r = unsafe { fmi2SetFMUstate(c, s) };
        self.end(F::SetFMUstate, slot, st, r, Expect::Success)?;
        if let Some(i) = self.inst(slot) {
            i.st = St::StepComplete;
            i.time = time;
            i.last_good = None;
        }
        let (c, st) = self.begin(F::FreeFMUstate, slot);
        // SAFETY: freed once.
        let r = unsafe { fmi2FreeFMUstate(c, &mut s) };
        self.end(F::FreeFMUstate, slot, st, r, Expect::Success)
    }

    fn transition(&mut self, slot: Slot, f: F) -> R {
        let (c, st) = self.begin(f, slot);
        // SAFETY: c is NULL or live.
        let s = unsafe {
            match f {
                F::EnterInitializationMode => fmi2EnterInitializationMode(c),
                F::ExitInitializationMode => fmi2ExitInitializationMode(c),
                F::Terminate => fmi2Terminate(c),
                _ => fmi2Reset(c),
            }
        };
        let expect = match f {
            F::Terminate | F::Reset => Expect::Success,
            _ => Expect::Any,
        };
        self.end(f, slot, st, s, expect)?;
        if s <= WARNING {
            if let Some(i) = self.inst(slot) {
                match f {
                    F::EnterInitializationMode => i.st = St::InitializationMode,
                    F::ExitInitializationMode => {
                        i.st = St::StepComplete;
                        i.time = i.start;
                    }
                    F::Terminate => i.st = St::Terminated,
                    _ => {
                        i.st = St::Instantiated;
                        i.start = 0.0;
                        i.time = 0.0;
                        i.last_good = None;
                    }
                }
            }
        }
        Ok(())
    }

    /// Value references of type `ty` (0 Real, 1 Integer, 2 Boolean, 3 String) in `slot`'s table.
    fn get(&mut self, slot: Slot, ty: u8, sel: u8, pick: u16) -> R {
        let f = [F::GetReal, F::GetInteger, F::GetBoolean, F::GetString][getter(ty)];
        let (c, st) = self.begin(f, slot);
        let read = Read::call(c, self.table(slot), ty, sel, pick);
        self.end(f, slot, st, read.status, read.expect)?;
        read.check(self.table(slot), self.n_of(slot), st == Some(St::Error))
    }

    fn set(&mut self, slot: Slot, ty: u8, target: u8, value: u8, pick: u16) -> R {
        let f = [F::SetReal, F::SetInteger, F::SetBoolean, F::SetString][getter(ty)];
        let (c, st) = self.begin(f, slot);
        let params = st.map(|s| matches!(s, St::Instantiated | St::InitializationMode));
        let w = Write::call(c, self.table(slot), (ty, target, value, pick), params);
        self.end(f, slot, st, w.status, w.expect)?;
        // an accepted input reads back as written
        if let Some((vr, x)) = w.input {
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
        if let Some(i) = self.inst(slot) {
            if s <= WARNING && !null_arg {
                if ptr.is_null() {
                    return Err(fail("fmi2GetFMUstate succeeded with a NULL state".into()));
                }
                let (st_now, time) = (st.expect("live"), i.time);
                i.states[into] = Saved {
                    ptr,
                    st: st_now,
                    time,
                };
            } else if ptr != before {
                return Err(fail(
                    "a failed fmi2GetFMUstate changed the state pointer".into(),
                ));
            }
        }
        Ok(())
    }

    fn set_state(&mut self, slot: Slot, from: usize) -> R {
        let (c, st) = self.begin(F::SetFMUstate, slot);
        let saved = self.inst(slot).map_or(NO_STATE, |i| i.states[from]);
        let expect = if saved.ptr.is_null() {
            Expect::Error
        } else {
            Expect::Success
        };
        // SAFETY: the state is NULL or a live state of this instance.
        let s = unsafe { fmi2SetFMUstate(c, saved.ptr) };
        self.end(F::SetFMUstate, slot, st, s, expect)?;
        if s <= WARNING {
            if let Some(i) = self.inst(slot) {
                i.st = saved.st;
                i.time = saved.time;
                i.last_good = None;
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
                // freed: never passed again (the FMU should also have set it to NULL)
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

    fn ser_size(&mut self, slot: Slot, which: usize, null_arg: bool) -> R {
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
        if s <= WARNING && !(16..100_000_000).contains(&size) {
            return Err(fail(format!("implausible serialized size {size}")));
        }
        Ok(())
    }

    fn serialize(&mut self, slot: Slot, which: usize, buf: u8) -> R {
        let (c, st) = self.begin(F::SerializedFMUstateSize, slot);
        let saved = self.inst(slot).map_or(NO_STATE, |i| i.states[which]);
        let mut size = 0usize;
        // SAFETY: the state is NULL or live.
        let s = unsafe { fmi2SerializedFMUstateSize(c, saved.ptr, &mut size) };
        let expect = if saved.ptr.is_null() {
            Expect::Error
        } else {
            Expect::Success
        };
        self.end(F::SerializedFMUstateSize, slot, st, s, expect)?;
        if s > WARNING {
            size = 64;
        }
        let (c, st) = self.begin(F::SerializeFMUstate, slot);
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
        if s <= WARNING && !null_buf && len >= size {
            bytes.truncate(size);
            if self.blobs.len() < 8 {
                self.blobs.push(Blob {
                    bytes,
                    n: self.n_of(slot),
                    st: saved.st,
                    time: saved.time,
                });
            }
        }
        Ok(())
    }

    fn deserialize(&mut self, slot: Slot, blob: u8, mutation: u8, pos: u32, into: usize) -> R {
        let (c, st) = self.begin(F::DeSerializeFMUstate, slot);
        let n = self.n_of(slot);
        let chosen = if self.blobs.is_empty() {
            None
        } else {
            Some(&self.blobs[blob as usize % self.blobs.len()])
        };
        let (bytes, meta) = match chosen {
            Some(b) => (b.bytes.clone(), Some((b.n, b.st, b.time))),
            None => (Vec::new(), None),
        };
        let (bytes, unchanged, null_bytes) = mutate(bytes, mutation, pos);
        let valid = unchanged && meta.is_some_and(|(bn, _, _)| bn == n);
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
                let (_, bst, btime) = meta.expect("only a valid blob is accepted");
                if ptr.is_null() {
                    return Err(fail("fmi2DeSerializeFMUstate succeeded with NULL".into()));
                }
                i.states[into] = Saved {
                    ptr,
                    st: bst,
                    time: btime,
                };
            } else if ptr != before {
                return Err(fail(
                    "a refused deserialization changed the state pointer".into(),
                ));
            }
        }
        Ok(())
    }

    fn dir_der(&mut self, slot: Slot, variant: u8) -> R {
        let (c, st) = self.begin(F::GetDirectionalDerivative, slot);
        let (s, expect, d) = directional_derivative(c, self.table(slot), variant % 2 == 1);
        self.end(F::GetDirectionalDerivative, slot, st, s, expect)?;
        if s <= WARNING && !d.is_finite() {
            return Err(fail(format!("directional derivative {d}")));
        }
        Ok(())
    }

    fn in_der(&mut self, slot: Slot, variant: u8) -> R {
        let (c, st) = self.begin(F::SetRealInputDerivatives, slot);
        let vr = [self.table(slot).by_name("T_r").unwrap().vr];
        let order: [c_int; 1] = [1 + c_int::from(variant % 3)];
        let v = [[1.0, f64::NAN, 1e300][variant as usize % 3]];
        // SAFETY: arrays of length 1 (or NULL when variant says so).
        let s = unsafe {
            if variant % 4 == 3 {
                fmi2SetRealInputDerivatives(c, null(), 1, null(), null())
            } else {
                fmi2SetRealInputDerivatives(c, vr.as_ptr(), 1, order.as_ptr(), v.as_ptr())
            }
        };
        self.end(F::SetRealInputDerivatives, slot, st, s, Expect::Any)
    }

    fn out_der(&mut self, slot: Slot, variant: u8) -> R {
        let (c, st) = self.begin(F::GetRealOutputDerivatives, slot);
        let vr = [self.table(slot).by_name("y_tip").unwrap().vr];
        let order: [c_int; 1] = [1 + c_int::from(variant % 3)];
        let mut v = [f64::NAN];
        // SAFETY: arrays of length 1 (or NULL when variant says so).
        let s = unsafe {
            if variant % 4 == 3 {
                fmi2GetRealOutputDerivatives(c, null(), 1, null(), null_mut())
            } else {
                fmi2GetRealOutputDerivatives(c, vr.as_ptr(), 1, order.as_ptr(), v.as_mut_ptr())
            }
        };
        let expect = if variant % 4 == 3 {
            Expect::Error
        } else {
            Expect::Any
        };
        self.end(F::GetRealOutputDerivatives, slot, st, s, expect)?;
        if s <= WARNING && variant % 4 != 3 && !v[0].is_finite() {
            return Err(fail(format!("output derivative {}", v[0])));
        }
        Ok(())
    }

    fn step(&mut self, slot: Slot, t_sel: u8, h_sel: u8, noset: bool) -> R {
        let (c, st) = self.begin(F::DoStep, slot);
        let now = self.inst(slot).map_or(0.0, |i| i.time);
        let (t, t_exact) = match t_sel {
            0..=229 => (now, true),
            230..=239 => (now + 1e-13 * now.abs().max(1.0), true),
            240..=243 => (f64::NAN, false),
            244..=247 => (1e300, false),
            248..=251 => (-f64::INFINITY, false),
            _ => (now - 0.5, false),
        };
        // step sizes: mostly 1 ms (100 RK4 substeps at the default h_int = 1e-5 s)
        let hs = [
            1e-3,
            1e-3,
            1e-3,
            1e-3,
            1e-3,
            1e-3,
            2e-4,
            5e-3,
            0.0,
            -1e-3,
            f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
            1e300,
            1e-300,
            1e7,
            1e12,
            f64::MIN_POSITIVE,
            1e-3,
            1e-3,
        ];
        let h = if h_sel < VALID_BELOW {
            [1e-3, 1e-3, 2e-4, 5e-3][h_sel as usize % 4]
        } else {
            hs[h_sel as usize % hs.len()]
        };
        let bad_h = !(0.0..=1e6).contains(&h);
        let expect = if bad_h || !t.is_finite() || t == 1e300 {
            Expect::Refused
        } else {
            Expect::Any
        };
        // SAFETY: c is NULL or live.
        let s = unsafe { fmi2DoStep(c, t, h, c_int::from(noset)) };
        self.end(F::DoStep, slot, st, s, expect)?;
        if st == Some(St::StepComplete) {
            if let Some(i) = self.inst(slot) {
                match s {
                    OK | WARNING => i.time = t + h,
                    DISCARD => {
                        i.st = St::StepFailed;
                        i.last_good = t_exact.then_some(t);
                    }
                    _ => {}
                }
            }
        }
        Ok(())
    }

    fn status(&mut self, slot: Slot, which: u8, kind: u8, null_arg: bool) -> R {
        let f = [
            F::GetStatus,
            F::GetRealStatus,
            F::GetIntegerStatus,
            F::GetBooleanStatus,
            F::GetStringStatus,
        ][which as usize];
        let (c, st) = self.begin(f, slot);
        let kind = match kind {
            0..VALID_BELOW => match f {
                F::GetRealStatus => LAST_SUCCESSFUL_TIME,
                F::GetBooleanStatus => TERMINATED,
                _ => c_int::from(kind % 4),
            },
            200..=239 => c_int::from(kind % 4),
            240..=247 => -1,
            _ => 99,
        };
        let (mut r, mut i, mut s_v) = (f64::NAN, -7 as c_int, null::<c_char>());
        // SAFETY: value pointers NULL or valid.
        let s = unsafe {
            match f {
                F::GetStatus => fmi2GetStatus(c, kind, if null_arg { null_mut() } else { &mut i }),
                F::GetRealStatus => {
                    fmi2GetRealStatus(c, kind, if null_arg { null_mut() } else { &mut r })
                }
                F::GetIntegerStatus => {
                    fmi2GetIntegerStatus(c, kind, if null_arg { null_mut() } else { &mut i })
                }
                F::GetBooleanStatus => {
                    fmi2GetBooleanStatus(c, kind, if null_arg { null_mut() } else { &mut i })
                }
                _ => fmi2GetStringStatus(c, kind, if null_arg { null_mut() } else { &mut s_v }),
            }
        };
        let in_sf = st == Some(St::StepFailed);
        let expect = if null_arg || !(0..=3).contains(&kind) {
            Expect::Error
        } else if in_sf
            && ((f == F::GetRealStatus && kind == LAST_SUCCESSFUL_TIME)
                || (f == F::GetBooleanStatus && kind == TERMINATED))
        {
            Expect::Success
        } else {
            Expect::Any
        };
        let last_good = self.inst(slot).and_then(|x| x.last_good);
        self.end(f, slot, st, s, expect)?;
        if s <= WARNING && !null_arg {
            match f {
                F::GetRealStatus if !r.is_finite() => {
                    return Err(fail(format!("fmi2GetRealStatus({kind}) = {r}")))
                }
                F::GetRealStatus if in_sf && kind == LAST_SUCCESSFUL_TIME => {
                    if let Some(t) = last_good {
                        if (r - t).abs() > 1e-9 * t.abs().max(1.0) {
                            return Err(fail(format!(
                                "fmi2LastSuccessfulTime = {r}, the failed step started at {t}"
                            )));
                        }
                    }
                }
                F::GetBooleanStatus if !(i == 0 || i == 1) => {
                    return Err(fail(format!("fmi2GetBooleanStatus({kind}) = {i}")))
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// Frees every FMU state and instance, through the API (checked like any other call).
    fn cleanup(&mut self) -> R {
        for slot in 0..2 {
            if self.slots[slot].is_some() {
                self.free(slot)?;
            }
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// The test

struct CsFuzzer(Env);

impl Fuzzer for CsFuzzer {
    type F = F;
    type S = St;
    type Op = Op;
    type W<'a> = World<'a>;
    const NAME: &'static str = "robust_fuzz";
    const FUNCS: &'static [F] = &ALL_F;
    const STATES: &'static [St] = &STATES;
    fn stateless(f: F) -> bool {
        f.stateless()
    }
    fn kind(op: &Op) -> &'static str {
        op.kind()
    }
    fn op() -> impl Strategy<Value = Op> {
        op()
    }
    fn world<'a>(&'a self, stats: &'a RefCell<Stats<F, St>>) -> World<'a> {
        World::new(&self.0, stats)
    }
}

impl Sequence for World<'_> {
    type Op = Op;
    fn run(&mut self, op: &Op) -> R {
        World::run(self, op)
    }
    fn cleanup(&mut self) -> R {
        World::cleanup(self)
    }
}

#[test]
fn random_call_sequences_keep_every_invariant() {
    run(&CsFuzzer(Env::new()));
}
