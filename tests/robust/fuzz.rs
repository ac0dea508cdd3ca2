//! Shared by the FMI 2.0 call-sequence fuzzers, `tests/robust_fuzz.rs` (the Co-Simulation
//! machine) and `tests/robust_fuzz_me.rs` (the Model Exchange machine): the status check every
//! call goes through, the run of the sequences (fixed seed, `ROBUST_FUZZ_CASES`, the watchdog,
//! the figures and the coverage assertion), the hostile environment (resources folders,
//! instantiation variants), and the argument tables of the calls both interfaces share
//! (`fmi2SetDebugLogging`, `fmi2SetupExperiment`, `fmi2Get*`, `fmi2Set*`, corrupted FMU-state
//! bytes).
//!
//! Included with `#[path = "robust/fuzz.rs"] mod fuzz;` next to `fmi2` and `seeded`.

#![allow(dead_code)]

use crate::fmi2::*;
use crate::seeded;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError};
use sstruct::model::params::{rule_of, Rule};
use sstruct::variables::{Causality, Table, VarType, Variability, Variable};
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::ffi::{c_char, c_int, CString};
use std::fmt::Debug;
use std::io::Write as _;
use std::ptr::{null, null_mut};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

// ---------------------------------------------------------------------------------------------
// Statuses

/// What a call's status must be.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Expect {
    /// Any valid status.
    Any,
    /// `fmi2Error`.
    Error,
    /// `fmi2OK` or `fmi2Warning`.
    Success,
    /// Not `fmi2OK`/`fmi2Warning` (an error or, for a step, a discard).
    Refused,
    /// `fmi2Discard`.
    Discard,
}

pub type R = Result<(), TestCaseError>;

pub fn fail(msg: String) -> TestCaseError {
    TestCaseError::fail(msg)
}

/// Checks the status of `f` called in model state `st` (`None`: no instance), which the model
/// `allows` there or not: never `fmi2Fatal` or out of range; `fmi2Error` where not allowed or
/// without an instance; else as `expect` says.
pub fn check_status<F: Debug, S: Debug>(
    f: F,
    st: Option<S>,
    allows: bool,
    status: Status,
    expect: Expect,
    log: &str,
) -> R {
    if !(OK..=ERROR).contains(&status) {
        return Err(fail(format!(
            "{f:?} in {st:?} returned {status} (fmi2Fatal means a caught panic); log:\n{log}"
        )));
    }
    let expect = if st.is_none() || !allows {
        Expect::Error
    } else {
        expect
    };
    let ok = match expect {
        Expect::Any => true,
        Expect::Error => status == ERROR,
        Expect::Success => status <= WARNING,
        Expect::Refused => status > WARNING,
        Expect::Discard => status == DISCARD,
    };
    if !ok {
        return Err(fail(format!(
            "{f:?} in {st:?}: expected {expect:?}, got status {status}; log:\n{log}"
        )));
    }
    Ok(())
}

/// `fmi2Error` of a live instance must come with a logged reason (when it has a logger).
pub fn error_logged<F: Debug, S: Debug>(f: F, st: S, sink: &Option<Box<Sink>>) -> R {
    match sink {
        Some(s) if s.count == 0 => Err(fail(format!(
            "{f:?} in {st:?} returned fmi2Error without logging a reason"
        ))),
        _ => Ok(()),
    }
}

// ---------------------------------------------------------------------------------------------
// Strategies

/// Instance slot: 0 (N = 6), 1 (N = 2), or 2 = the NULL component.
pub type Slot = usize;
pub const NULL_SLOT: Slot = 2;
/// FMU-state slots per instance.
pub const STATE_SLOTS: usize = 3;

/// Most selectors read a byte: values under 200 choose a valid argument, the rest one of the
/// hostile variants, so that sequences get far into the state machine and still meet every
/// kind of bad argument.
pub const VALID_BELOW: u8 = 200;

/// An FMI type for get/set: 0 Real (most), 1 Integer, 2 Boolean, 3 String.
pub fn real_mostly() -> impl Strategy<Value = u8> {
    prop_oneof![6 => Just(0u8), 1 => Just(1u8), 1 => Just(2u8), 1 => Just(3u8)]
}

pub fn slot() -> impl Strategy<Value = Slot> {
    prop_oneof![12 => Just(0usize), 6 => Just(1usize), 1 => Just(NULL_SLOT)]
}

/// A flag that is set in one call of twelve: the hostile variant of an argument.
pub fn rare() -> impl Strategy<Value = bool> {
    proptest::bool::weighted(0.08)
}

// ---------------------------------------------------------------------------------------------
// Figures and the run

/// Figures of a run over functions `F` and model states `S`.
pub struct Stats<F, S> {
    pub calls: u64,
    pub coverage: BTreeMap<(F, Option<S>), u64>,
    pub statuses: [u64; 6],
    /// Time spent per operation kind.
    pub time: BTreeMap<&'static str, Duration>,
}

impl<F: Ord, S: Ord> Stats<F, S> {
    fn new() -> Self {
        Stats {
            calls: 0,
            coverage: BTreeMap::new(),
            statuses: [0; 6],
            time: BTreeMap::new(),
        }
    }

    /// One call of `f` in state `st`.
    pub fn record(&mut self, f: F, st: Option<S>) {
        self.calls += 1;
        *self.coverage.entry((f, st)).or_default() += 1;
    }

    /// One status returned.
    pub fn status(&mut self, s: Status) {
        self.statuses[s.clamp(0, 5) as usize] += 1;
    }
}

/// What one fuzzer gives [`run`]: its operations, and a world that runs them.
pub trait Fuzzer {
    type F: Copy + Ord + Debug + 'static;
    type S: Copy + Ord + Debug + 'static;
    type Op: Clone + Debug + Send + 'static;
    type W<'a>: Sequence<Op = Self::Op>
    where
        Self: 'a;
    /// The fuzzer's name, to head its lines on stderr.
    const NAME: &'static str;
    /// Every function and every model state, for the coverage.
    const FUNCS: &'static [Self::F];
    const STATES: &'static [Self::S];
    /// Functions that take no instance (or create one): covered in no state.
    fn stateless(f: Self::F) -> bool;
    /// The name of `op`'s kind, for the time spent per kind.
    fn kind(op: &Self::Op) -> &'static str;
    fn op() -> impl Strategy<Value = Self::Op>;
    /// A fresh world of one sequence, reporting into `stats`.
    fn world<'a>(&'a self, stats: &'a RefCell<Stats<Self::F, Self::S>>) -> Self::W<'a>;
}

/// The instances of one sequence.
pub trait Sequence {
    type Op;
    fn run(&mut self, op: &Self::Op) -> R;
    /// Frees every FMU state and instance, through the API (checked like any other call).
    fn cleanup(&mut self) -> R;
}

static DONE: AtomicU64 = AtomicU64::new(0);
type Current = Option<Box<dyn Debug + Send>>;
static CURRENT: Mutex<Current> = Mutex::new(None);

fn watchdog(name: &'static str, limit: Duration) {
    std::thread::spawn(move || {
        let start = Instant::now();
        let mut last = (0, Instant::now());
        loop {
            std::thread::sleep(Duration::from_secs(5));
            let done = DONE.load(Ordering::Relaxed);
            if done != last.0 {
                last = (done, Instant::now());
            }
            if done == u64::MAX {
                return;
            }
            // one sequence of at most 48 short calls taking 60 s is a hang
            if last.1.elapsed() > Duration::from_secs(60) || start.elapsed() > limit {
                let seq = CURRENT
                    .lock()
                    .map(|g| format!("{:#?}", *g))
                    .unwrap_or_default();
                let _ = writeln!(
                    std::io::stderr(),
                    "{name}: a call hangs (or the run exceeds {limit:?}) after {done} \
                     sequences; the running sequence:\n{seq}"
                );
                std::process::abort();
            }
        }
    });
}

/// Runs `ROBUST_FUZZ_CASES` sequences of `fz` (default 100 000 in release, the build the test
/// command uses; 3 000 in a debug build) from the fixed seed; prints the count, the number of
/// calls, the time taken and the coverage on stderr; panics with the shrunk failing sequence,
/// or if a (function, state) pair was never reached (and, with an instance argument, NULL).
pub fn run<Z: Fuzzer>(fz: &Z) {
    let name = Z::NAME;
    let cases: u32 = std::env::var("ROBUST_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        // 100 000 in the release build the test command runs; a debug build (iteration) is some
        // 30 times slower, so it runs a smoke-sized sample unless asked for more
        .unwrap_or(if cfg!(debug_assertions) {
            3_000
        } else {
            100_000
        });
    let stats = RefCell::new(Stats::new());
    watchdog(name, Duration::from_secs(900));
    let mut runner = seeded::runner(Config {
        cases,
        failure_persistence: None,
        max_shrink_iters: 2000,
        ..Config::default()
    });
    let start = Instant::now();
    let result = runner.run(&proptest::collection::vec(Z::op(), 1..36), |seq| {
        if let Ok(mut g) = CURRENT.lock() {
            *g = Some(Box::new(seq.clone()));
        }
        let mut world = fz.world(&stats);
        let mut r = Ok(());
        for (k, op) in seq.iter().enumerate() {
            let t = Instant::now();
            r = world
                .run(op)
                .map_err(|e| fail(format!("op {k} {op:?}: {e}")));
            *stats.borrow_mut().time.entry(Z::kind(op)).or_default() += t.elapsed();
            if r.is_err() {
                break;
            }
        }
        let cleaned = world.cleanup();
        DONE.fetch_add(1, Ordering::Relaxed);
        r.and(cleaned)
    });
    let elapsed = start.elapsed();
    DONE.store(u64::MAX, Ordering::Relaxed);
    let stats = stats.into_inner();
    let mut err = std::io::stderr();
    let _ = writeln!(
        err,
        "{name}: {cases} sequences (seed {}), {} fmi2 calls in {:.1} s (statuses \
         OK/Warning/Discard/Error: {:?})",
        seeded::seed(),
        stats.calls,
        elapsed.as_secs_f64(),
        &stats.statuses[..4]
    );
    let mut by_time: Vec<_> = stats.time.iter().collect();
    by_time.sort_by(|a, b| b.1.cmp(a.1));
    let _ = writeln!(
        err,
        "{name}: time by operation: {:?}",
        &by_time[..by_time.len().min(6)]
    );
    if let Err(e) = result {
        panic!("{e}");
    }
    let mut missing = Vec::new();
    for &f in Z::FUNCS {
        if Z::stateless(f) {
            if !stats.coverage.contains_key(&(f, None)) {
                missing.push(format!("{f:?}"));
            }
            continue;
        }
        for st in Z::STATES.iter().copied().map(Some).chain([None]) {
            if !stats.coverage.contains_key(&(f, st)) {
                missing.push(format!("{f:?} in {st:?}"));
            }
        }
    }
    let _ = writeln!(
        err,
        "{name}: {} (function, state) pairs exercised, {} missing",
        stats.coverage.len(),
        missing.len()
    );
    if !missing.is_empty() {
        let _ = writeln!(err, "{name}: not exercised: {missing:?}");
    }
    assert!(
        missing.is_empty() || cases < 50_000,
        "never exercised: {missing:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// The hostile environment

/// What does not change between sequences: one resources folder per N, and hostile ones.
pub struct Resources {
    pub ns: [usize; 2],
    pub uris: [CString; 2],
    pub guids: [CString; 2],
    pub tables: [Table; 2],
    /// `resources/sstruct.cfg` claiming 10⁹ links.
    pub absurd_uri: CString,
    pub absurd_guid: CString,
    /// `resources/sstruct.cfg` with garbage in it.
    pub garbage_uri: CString,
    /// A folder that does not exist.
    pub missing_uri: CString,
    pub logger: Logger,
}

impl Resources {
    /// The folders, under scratch names starting with `prefix`.
    pub fn new(prefix: &str) -> Resources {
        let ns = [6, 2];
        let dirs = ns.map(|n| unpacked_fmu(prefix, n));
        let bad = |name: &str, cfg: &[u8]| {
            let d = scratch(&format!("{prefix}-{name}")).join("resources");
            std::fs::create_dir_all(&d).unwrap();
            std::fs::write(d.join(sstruct::description::RESOURCE_FILE), cfg).unwrap();
            CString::new(file_uri(&d)).unwrap()
        };
        Resources {
            ns,
            uris: [resource_uri(&dirs[0]), resource_uri(&dirs[1])],
            guids: [guid(ns[0]), guid(ns[1])],
            tables: ns.map(Table::new),
            absurd_uri: bad("absurd", b"links = 1000000000\n"),
            absurd_guid: CString::new("{sstruct-1000000000-links}").unwrap(),
            garbage_uri: bad("garbage", b"\xff\x00links = = -3 %s%n\n"),
            missing_uri: CString::new(file_uri(
                &scratch(&format!("{prefix}-missing")).join("nowhere"),
            ))
            .unwrap(),
            logger: c_logger(),
        }
    }

    /// `fmi2Instantiate` for slot `k` (0 or 1) of interface `ty`, valid or (`variant` ≥
    /// [`VALID_BELOW`]) one of 14 hostile variants, logging into `sink`. Returns the instance
    /// (NULL if refused) and whether it has a logger; an instance of the other interface (a
    /// valid variant) is freed at once and NULL returned.
    pub fn instantiate(
        &self,
        k: usize,
        ty: c_int,
        variant: u8,
        flags: u8,
        sink: &mut Sink,
    ) -> Result<(Component, bool), TestCaseError> {
        let good_cb = Callbacks {
            logger: Some(self.logger),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: sink as *mut Sink as *mut std::ffi::c_void,
        };
        let no_logger = Callbacks {
            logger: None,
            ..good_cb
        };
        let other_ty = if ty == CO_SIMULATION {
            MODEL_EXCHANGE
        } else {
            CO_SIMULATION
        };
        let name_ok = c"fuzz %s%n%d";
        let (mut name, mut ty, mut guid, mut uri, mut cb): (
            *const c_char,
            c_int,
            *const c_char,
            *const c_char,
            *const Callbacks,
        ) = (
            name_ok.as_ptr(),
            ty,
            self.guids[k].as_ptr(),
            self.uris[k].as_ptr(),
            &good_cb,
        );
        // None: either outcome is acceptable; Some(b): success must be b.
        let mut must: Option<bool> = Some(true);
        let mut has_logger = true;
        let variant = if variant < VALID_BELOW {
            0
        } else {
            18 + (variant - VALID_BELOW) % 14
        };
        match variant {
            0..=17 => {}
            18 => (name, must) = (null(), Some(false)),
            19 => (name, must) = (c"".as_ptr(), None),
            // the other interface is valid; each fuzzer models one machine, so it is freed
            20 => (ty, must) = (other_ty, Some(true)),
            21 => (ty, must) = (7, Some(false)),
            22 => (guid, must) = (self.guids[1 - k].as_ptr(), Some(false)),
            23 => (guid, must) = (null(), Some(false)),
            24 => (uri, must) = (null(), None),
            25 => (uri, must) = (self.missing_uri.as_ptr(), Some(false)),
            26 => (uri, must) = (c"http://example.com/resources".as_ptr(), Some(false)),
            27 => (cb, must, has_logger) = (null(), None, false),
            28 => (cb, must, has_logger) = (&no_logger, None, false),
            29 => {
                (uri, guid, must) = (
                    self.absurd_uri.as_ptr(),
                    self.absurd_guid.as_ptr(),
                    Some(false),
                )
            }
            30 => (uri, must) = (self.garbage_uri.as_ptr(), Some(false)),
            _ => (uri, must) = (c"".as_ptr(), None),
        }
        let visible = c_int::from(flags & 1 != 0);
        let logging_on = c_int::from(flags & 2 != 0);
        // SAFETY: every pointer is NULL or valid for the call; the callbacks struct is copied.
        let c = unsafe { fmi2Instantiate(name, ty, guid, uri, cb, visible, logging_on) };
        let refuse = |msg: String| {
            if !c.is_null() {
                // SAFETY: just created.
                unsafe { fmi2FreeInstance(c) };
            }
            Err(fail(msg))
        };
        if let Some(want) = must {
            if c.is_null() == want {
                let what = if want { "failed" } else { "succeeded" };
                return refuse(format!(
                    "fmi2Instantiate variant {variant} {what}; log:\n{}",
                    sink.text()
                ));
            }
        }
        if !c.is_null() && has_logger && sink.count > 0 && sink.worst > WARNING {
            return refuse(format!(
                "fmi2Instantiate succeeded but logged an error:\n{}",
                sink.text()
            ));
        }
        if c.is_null() && has_logger && sink.count == 0 {
            return Err(fail(format!(
                "fmi2Instantiate variant {variant} returned NULL without logging why"
            )));
        }
        if !c.is_null() && ty == other_ty {
            // SAFETY: just created.
            unsafe { fmi2FreeInstance(c) };
            return Ok((null_mut(), has_logger));
        }
        sink.clear();
        Ok((c, has_logger))
    }
}

// ---------------------------------------------------------------------------------------------
// The common calls' arguments

/// `fmi2SetDebugLogging` with valid or hostile categories; the status and what it must be.
pub fn set_debug_logging(c: Component, on: bool, cats: u8) -> (Status, Expect) {
    let valid = [c"logStatusError".as_ptr(), c"logCalls".as_ptr()];
    let bogus = [c"no such category %s%n%x".as_ptr()];
    let with_null = [c"logAll".as_ptr(), null()];
    let cats = if cats < VALID_BELOW {
        cats % 2
    } else {
        2 + (cats - VALID_BELOW) % 4
    };
    let (n, p, expect): (usize, *const *const c_char, Expect) = match cats {
        0 => (0, null(), Expect::Success),
        1 => (2, valid.as_ptr(), Expect::Success),
        2 => (1, bogus.as_ptr(), Expect::Any),
        3 => (2, null(), Expect::Error),
        4 => (2, with_null.as_ptr(), Expect::Any),
        _ => (0, valid.as_ptr(), Expect::Success),
    };
    // SAFETY: `p` is NULL or points at `n` valid entries (NULL or C strings).
    let s = unsafe { fmi2SetDebugLogging(c, c_int::from(on), n, p) };
    (s, expect)
}

/// `fmi2SetupExperiment` with valid or hostile times and tolerance; the status, what it must
/// be, and the start time.
pub fn setup_experiment(
    c: Component,
    tol: u8,
    start: u8,
    stop_def: bool,
    stop: u8,
) -> (Status, Expect, f64) {
    let times = [0.0, 0.0, 1.5, -3.0, f64::NAN, f64::INFINITY, 1e300, -0.0];
    let t0 = if start < VALID_BELOW {
        [0.0, 0.0, 0.0, 1.5, -3.0, -0.0][start as usize % 6]
    } else {
        times[start as usize % times.len()]
    };
    let t1 = match stop {
        0..VALID_BELOW => t0 + 2.0,
        200..=209 => t0 - 1.0,
        210..=219 => f64::NAN,
        _ => times[stop as usize % times.len()],
    };
    let (tol_def, tol_v) = match tol {
        0..=99 => (0, 0.0),
        100..VALID_BELOW => (1, 1e-6),
        200..=227 => (1, f64::NAN),
        _ => (1, -1.0),
    };
    let stop_ok = !stop_def || (t1.is_finite() && t1 >= t0);
    let tol_ok = tol_def == 0 || tol_v.is_finite();
    let expect = if t0.is_finite() && stop_ok && tol_ok {
        Expect::Success
    } else {
        Expect::Error
    };
    // SAFETY: c is NULL or live.
    let s = unsafe { fmi2SetupExperiment(c, tol_def, tol_v, t0, c_int::from(stop_def), t1) };
    (s, expect, t0)
}

/// Value references of type `ty` (0 Real, 1 Integer, 2 Boolean, 3 String) in `table`.
pub fn vrs_of(table: &Table, ty: u8) -> Vec<u32> {
    let want = match ty {
        0 => Some(VarType::Real),
        1 => Some(VarType::Integer),
        2 => Some(VarType::Boolean),
        _ => None,
    };
    table
        .iter()
        .filter(|v| Some(v.family.ty) == want)
        .map(|v| v.vr)
        .collect()
}

/// The getter of type `ty`.
pub fn getter(ty: u8) -> usize {
    ty.min(3) as usize
}

/// One `fmi2Get*` call of type `ty` (0 Real … 3 String) on `table`'s variables, valid or
/// hostile (`sel`), and what it read.
pub struct Read {
    pub status: Status,
    pub expect: Expect,
    vrs: Vec<u32>,
    nulls: bool,
    ty: u8,
    reals: Vec<f64>,
    ints: Vec<c_int>,
    strs: Vec<*const c_char>,
}

impl Read {
    pub fn call(c: Component, table: &Table, ty: u8, sel: u8, pick: u16) -> Read {
        let count = table.len() as u32;
        let own = vrs_of(table, ty);
        let other = vrs_of(table, if ty == 0 { 1 } else { 0 });
        let one = |v: &[u32]| v.get(pick as usize % v.len().max(1)).copied();
        // (value references, NULL vr array, NULL value array, expectation)
        let sel = if sel < VALID_BELOW {
            sel % 2
        } else {
            2 + (sel - VALID_BELOW) % 8
        };
        let (vrs, null_vr, null_val, expect): (Vec<u32>, bool, bool, Expect) = match sel {
            0 => match one(&own) {
                Some(v) => (vec![v], false, false, Expect::Any),
                None => (vec![0], false, false, Expect::Error),
            },
            // every variable of the type but the calculated parameters (h_stable costs a
            // stability analysis of milliseconds after each restore; read singly above)
            1 if !own.is_empty() => (
                own.iter()
                    .copied()
                    .filter(|&vr| {
                        table
                            .by_vr(vr)
                            .is_ok_and(|v| v.family.causality != Causality::CalculatedParameter)
                    })
                    .collect(),
                false,
                false,
                Expect::Any,
            ),
            1 | 2 => (
                vec![count + u32::from(pick % 10)],
                false,
                false,
                Expect::Error,
            ),
            3 => (vec![u32::MAX], false, false, Expect::Error),
            4 => (vec![], false, false, Expect::Any),
            5 => (vec![], true, true, Expect::Any),
            6 => (vec![one(&own).unwrap_or(0)], true, false, Expect::Error),
            7 => (vec![one(&own).unwrap_or(0)], false, true, Expect::Error),
            8 => (vec![one(&other).unwrap_or(0)], false, false, Expect::Error),
            _ => (
                vec![one(&own).unwrap_or(0), count + 3],
                false,
                false,
                Expect::Error,
            ),
        };
        let nvr = if sel == 5 { 0 } else { vrs.len() };
        let vr_p = if null_vr { null() } else { vrs.as_ptr() };
        let mut reals = vec![f64::NAN; vrs.len()];
        let mut ints: Vec<c_int> = vec![-7; vrs.len()];
        let mut strs: Vec<*const c_char> = vec![null(); vrs.len()];
        fn or_null<T>(v: &mut [T], null: bool) -> *mut T {
            if null {
                null_mut()
            } else {
                v.as_mut_ptr()
            }
        }
        // SAFETY: each array is NULL or holds nvr entries.
        let status = unsafe {
            match ty {
                0 => fmi2GetReal(c, vr_p, nvr, or_null(&mut reals, null_val)),
                1 => fmi2GetInteger(c, vr_p, nvr, or_null(&mut ints, null_val)),
                2 => fmi2GetBoolean(c, vr_p, nvr, or_null(&mut ints, null_val)),
                _ => fmi2GetString(c, vr_p, nvr, or_null(&mut strs, null_val)),
            }
        };
        Read {
            status,
            expect,
            vrs,
            nulls: null_vr || null_val,
            ty,
            reals,
            ints,
            strs,
        }
    }

    /// What a successful read must give: a finite Real (but an input, as set, outside the
    /// Error state, where every getter reads the last good state), `N` for the Integer, 0 or 1
    /// for a Boolean, no NULL String.
    pub fn check(&self, table: &Table, n: usize, in_error: bool) -> R {
        if self.status > WARNING || self.vrs.is_empty() || self.nulls {
            return Ok(());
        }
        for (k, &vr) in self.vrs.iter().enumerate() {
            let v = table.by_vr(vr).expect("valid vr");
            let name = v.name();
            let (r, i) = (self.reals[k], self.ints[k]);
            match self.ty {
                0 if (v.family.causality != Causality::Input || in_error) && !r.is_finite() => {
                    return Err(fail(format!(
                        "fmi2GetReal: {name} = {r} (in Error: {in_error})"
                    )))
                }
                1 if i != n as c_int => return Err(fail(format!("fmi2GetInteger: {name} = {i}"))),
                2 if !(i == 0 || i == 1) => {
                    return Err(fail(format!("fmi2GetBoolean: {name} = {i}")))
                }
                3 if self.strs[k].is_null() => {
                    return Err(fail(format!("fmi2GetString: {name} is NULL")))
                }
                _ => {}
            }
        }
        Ok(())
    }
}

/// How a variable of table `t` may be written (the model's view, from the table and `RULES`),
/// parameters only while `params` (before initialisation): `None` = must be refused whatever
/// the value.
pub fn set_rule(t: &Table, vr: u32, params: bool) -> Option<SetRule> {
    let v = t.by_vr(vr).ok()?;
    let fam = v.family;
    match fam.causality {
        Causality::Input => Some(SetRule::Input),
        Causality::Parameter if fam.variability != Variability::Constant && params => {
            Some(match fam.ty {
                VarType::Boolean => SetRule::Boolean,
                _ => SetRule::Real(rule_of(fam.name)),
            })
        }
        _ => None,
    }
}

#[derive(Clone, Copy, Debug)]
pub enum SetRule {
    Input,
    Boolean,
    Real(Rule),
}

/// One `fmi2Set*` call of type `ty` on one of `table`'s variables, valid or hostile.
pub struct Write {
    pub status: Status,
    pub expect: Expect,
    /// The variable and value, when one valid Real was written to an input.
    pub input: Option<(u32, f64)>,
}

impl Write {
    /// `params`: whether the parameters may be set in the model's state; `state`: whether there
    /// is an instance.
    pub fn call(
        c: Component,
        table: &Table,
        (ty, target, value, pick): (u8, u8, u8, u16),
        params: Option<bool>,
    ) -> Write {
        let count = table.len() as u32;
        let pick_of = |pred: &dyn Fn(&Variable) -> bool| {
            let v: Vec<u32> = table.iter().filter(|v| pred(v)).map(|v| v.vr).collect();
            v[pick as usize % v.len()]
        };
        let fam_is = |name: &'static str| move |v: &Variable| v.family.name == name;
        // valid targets most of the time (inputs, then parameters); hostile ones with NULLs
        let (target, nulls) = match target {
            0..170 => (target % 2, 3),
            170..210 => (2, 3),
            _ => {
                let h = target - 210;
                (3 + h % 7, (h / 7) % 4)
            }
        };
        let vr = match target {
            0 => pick_of(&fam_is("T_r")),
            1 => pick_of(&fam_is("M_r")),
            2 => match ty {
                2 => pick_of(&|v| v.family.ty == VarType::Boolean),
                _ => pick_of(&|v| {
                    v.family.causality == Causality::Parameter
                        && v.family.variability != Variability::Constant
                        && v.family.ty == VarType::Real
                }),
            },
            3 => pick_of(&|v| v.family.causality == Causality::Output),
            4 => pick_of(&|v| v.family.causality == Causality::CalculatedParameter),
            5 => pick_of(&|v| v.family.causality == Causality::Independent),
            6 => pick_of(&fam_is("N")),
            _ => count + u32::from(pick % 7),
        };
        let reals = [
            0.5,
            1.0,
            f64::NAN,
            f64::INFINITY,
            -1.0,
            0.0,
            1e300,
            1e9,
            1e-300,
            -0.0,
            2e-6,
            -f64::INFINITY,
        ];
        let x = if value < VALID_BELOW {
            [0.5, 1.0, -0.3, 0.0, 2.0, 1e-5, 1e8, -1e8][value as usize % 8]
        } else {
            reals[value as usize % reals.len()]
        };
        let int_v: c_int = [0, 1, 2, -1, 6, c_int::MAX][value as usize % 6];
        let (null_vr, null_val, nvr) = match nulls {
            0 => (true, false, 1),
            1 => (false, true, 1),
            2 => (false, false, 0),
            _ => (false, false, 1),
        };
        // the model's verdict for the one variable
        let vt = table.by_vr(vr).ok().map(|v| v.family.ty);
        let ty_ok = match ty {
            0 => vt == Some(VarType::Real),
            1 => vt == Some(VarType::Integer),
            2 => vt == Some(VarType::Boolean),
            _ => false,
        };
        let rule = params.and_then(|p| set_rule(table, vr, p));
        let expect = if nvr == 0 {
            Expect::Any
        } else if null_vr || null_val || !ty_ok {
            Expect::Error
        } else {
            match rule {
                None => Expect::Error,
                Some(SetRule::Input) if x.is_finite() => Expect::Success,
                Some(SetRule::Input) => Expect::Any,
                // any non-zero int is fmi2True, as in C (see robust_params)
                Some(SetRule::Boolean) => Expect::Success,
                Some(SetRule::Real(rule)) => match rule.check(String::new(), x) {
                    Ok(()) => Expect::Success,
                    Err(_) => Expect::Error,
                },
            }
        };
        let vrs = [vr];
        let vr_p = if null_vr { null() } else { vrs.as_ptr() };
        let cstr = c"text";
        let strs = [if value % 2 == 0 {
            cstr.as_ptr()
        } else {
            null()
        }];
        // SAFETY: each array is NULL or holds one entry.
        let status = unsafe {
            match ty {
                0 => fmi2SetReal(c, vr_p, nvr, if null_val { null() } else { &x }),
                1 => fmi2SetInteger(c, vr_p, nvr, if null_val { null() } else { &int_v }),
                2 => fmi2SetBoolean(c, vr_p, nvr, if null_val { null() } else { &int_v }),
                _ => fmi2SetString(c, vr_p, nvr, if null_val { null() } else { strs.as_ptr() }),
            }
        };
        let one_real = status <= WARNING && ty == 0 && nvr == 1 && !null_vr && !null_val;
        let input = (one_real && matches!(rule, Some(SetRule::Input))).then_some((vr, x));
        Write {
            status,
            expect,
            input,
        }
    }
}

/// `bytes` of a serialized FMU state, unchanged or (`mutation` ≥ 180) truncated, with a bit
/// flipped, a byte appended, replaced by NULL, or by random bytes (at `pos`); and whether
/// they are still the valid serialization and whether NULL is to be passed.
pub fn mutate(mut bytes: Vec<u8>, mutation: u8, pos: u32) -> (Vec<u8>, bool, bool) {
    let p = pos as usize;
    let mutation = if mutation < 180 {
        0
    } else {
        3 + (mutation - 180) % 5
    };
    let (mut valid, mut null_bytes) = (true, false);
    match mutation {
        0 => {}
        3 if !bytes.is_empty() => {
            let cut = p % bytes.len();
            bytes.truncate(cut);
            valid = false;
        }
        4 if !bytes.is_empty() => {
            let bit = p % (bytes.len() * 8);
            bytes[bit / 8] ^= 1 << (bit % 8);
            valid = false;
        }
        5 => {
            bytes.push((p & 0xff) as u8);
            valid = false;
        }
        6 => {
            null_bytes = true;
            valid = false;
        }
        _ => {
            // random bytes (a cheap xorshift stream from `pos`)
            let mut x = u64::from(pos) | 1;
            bytes = (0..(p % 300))
                .map(|_| {
                    x ^= x << 13;
                    x ^= x >> 7;
                    x ^= x << 17;
                    x as u8
                })
                .collect();
            valid = false;
        }
    }
    (bytes, valid, null_bytes)
}

/// The serialization of FMU state `s` of instance `c` (both live), asserted to succeed.
pub fn serialized(c: Component, s: FmuState) -> Vec<u8> {
    let mut size = 0;
    // SAFETY: live instance and state, valid out-pointer, a buffer of `size` bytes.
    unsafe {
        assert_eq!(fmi2SerializedFMUstateSize(c, s, &mut size), OK);
        let mut b = vec![0u8; size];
        assert_eq!(
            fmi2SerializeFMUstate(c, s, b.as_mut_ptr().cast::<c_char>(), size),
            OK
        );
        b
    }
}

/// `fmi2GetTypesPlatform` (`for_version` false) or `fmi2GetVersion`: "default" and "2.0".
pub fn platform_string(for_version: bool) -> R {
    let want = if for_version { "2.0" } else { "default" };
    // SAFETY: no arguments; the result is a static C string.
    let p = unsafe {
        if for_version {
            fmi2GetVersion()
        } else {
            fmi2GetTypesPlatform()
        }
    };
    // SAFETY: checked non-NULL, NUL-terminated per the standard.
    if p.is_null() || unsafe { std::ffi::CStr::from_ptr(p) }.to_str() != Ok(want) {
        return Err(fail(format!(
            "{} did not return \"{want}\"",
            if for_version {
                "fmi2GetVersion"
            } else {
                "fmi2GetTypesPlatform"
            }
        )));
    }
    Ok(())
}

/// `fmi2GetDirectionalDerivative` of `y_tip` by `T_r` (or with every array NULL); the status,
/// what it must be, and the value read.
pub fn directional_derivative(c: Component, t: &Table, null_all: bool) -> (Status, Expect, f64) {
    let unknown = [t.by_name("y_tip").unwrap().vr];
    let known = [t.by_name("T_r").unwrap().vr];
    let dv = [1.0];
    let mut out = [f64::NAN];
    // SAFETY: arrays NULL or of length 1.
    let s = unsafe {
        if null_all {
            fmi2GetDirectionalDerivative(c, null(), 1, null(), 1, null(), null_mut())
        } else {
            fmi2GetDirectionalDerivative(
                c,
                unknown.as_ptr(),
                1,
                known.as_ptr(),
                1,
                dv.as_ptr(),
                out.as_mut_ptr(),
            )
        }
    };
    let expect = if null_all { Expect::Error } else { Expect::Any };
    (s, expect, if null_all { 0.0 } else { out[0] })
}
