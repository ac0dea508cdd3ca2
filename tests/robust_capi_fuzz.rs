//! Call-sequence fuzzing of the native C API, `include/sstruct.h` (issue 6: "the FMI and C
//! boundaries"), in-process through the C ABI, next to a model of what each call must return
//! (the header's contract). Invariants after every call:
//! - no panic escapes (it would abort) and none is caught (`SSTRUCT_ERR_PANIC` never appears);
//! - every `int` return is `SSTRUCT_OK` or one of the documented negative codes, and the one
//!   the contract names where it is unambiguous (NULL pointer, unknown name, not settable,
//!   invalid value, not initialised, already initialised, wrong length);
//! - after a failing call `sstruct_last_error` is a non-empty message naming the function;
//! - every value read is finite; `sstruct_time` is the model's time, unchanged by a failed
//!   step; `sstruct_set_array` is all or nothing; a clone reads like its original.
//!
//! Handles are freed once and never used afterwards ("freed" means replaced by NULL or a new
//! handle). `ROBUST_CAPI_CASES` sequences (default 5 000; 300 in a debug build); the count is printed on stderr.

#[path = "robust/fmi2.rs"]
#[allow(unused_imports)]
mod fmi2;

use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRunner};
use sstruct::model::params::rule_of;
use sstruct::variables::{Causality, Table, VarType, Variability};
use std::ffi::{c_char, c_int, CStr, CString};
use std::io::Write;
use std::ptr::{null, null_mut};
use std::time::Instant;

#[repr(C)]
struct Model {
    _private: [u8; 0],
}

const OK: c_int = 0;
const E_NULL: c_int = -1;
const E_UNKNOWN: c_int = -2;
const E_NOT_SETTABLE: c_int = -3;
const E_INVALID: c_int = -4;
const E_NOT_INIT: c_int = -5;
const E_ALREADY: c_int = -6;
const E_MODEL: c_int = -7;
const E_STEP: c_int = -8;
const E_LENGTH: c_int = -9;
const E_PANIC: c_int = -10;

extern "C" {
    fn sstruct_new(n_links: usize) -> *mut Model;
    fn sstruct_set(m: *mut Model, name: *const c_char, value: f64) -> c_int;
    fn sstruct_get(m: *const Model, name: *const c_char, value: *mut f64) -> c_int;
    fn sstruct_initialize(m: *mut Model) -> c_int;
    fn sstruct_step(m: *mut Model, dt: f64) -> c_int;
    fn sstruct_step_to(m: *mut Model, t_end: f64) -> c_int;
    fn sstruct_time(m: *const Model) -> f64;
    fn sstruct_last_error(m: *const Model) -> *const c_char;
    fn sstruct_free(m: *mut Model);
    fn sstruct_vr(m: *const Model, name: *const c_char, vr: *mut u32) -> c_int;
    fn sstruct_get_vr(m: *const Model, vr: u32, value: *mut f64) -> c_int;
    fn sstruct_set_vr(m: *mut Model, vr: u32, value: f64) -> c_int;
    fn sstruct_array_len(m: *const Model, base: *const c_char, len: *mut usize) -> c_int;
    fn sstruct_get_array(m: *const Model, base: *const c_char, out: *mut f64, len: usize) -> c_int;
    fn sstruct_set_array(
        m: *mut Model,
        base: *const c_char,
        values: *const f64,
        len: usize,
    ) -> c_int;
    fn sstruct_n_links(m: *const Model) -> usize;
    fn sstruct_n_variables(m: *const Model) -> usize;
    fn sstruct_variable_name(m: *const Model, vr: u32) -> *const c_char;
    fn sstruct_variable_description(m: *const Model, vr: u32) -> *const c_char;
    fn sstruct_variable_unit(m: *const Model, vr: u32) -> *const c_char;
    fn sstruct_variable_causality(m: *const Model, vr: u32) -> *const c_char;
    fn sstruct_static_curve(m: *const Model, t_r: *const f64, n: usize, out: *mut f64) -> c_int;
    fn sstruct_clone(m: *const Model) -> *mut Model;
    fn sstruct_reset(m: *mut Model) -> c_int;
    fn sstruct_is_initialized(m: *const Model) -> c_int;
    fn sstruct_version() -> *const c_char;
}

#[derive(Clone, Debug)]
enum Op {
    New {
        slot: usize,
        n: u8,
    },
    Free {
        slot: usize,
    },
    Set {
        slot: usize,
        name: u8,
        value: u8,
        by_vr: bool,
    },
    Get {
        slot: usize,
        name: u8,
        null_out: bool,
        by_vr: bool,
    },
    Initialize {
        slot: usize,
    },
    Step {
        slot: usize,
        dt: u8,
        to: bool,
    },
    Reset {
        slot: usize,
    },
    Clone {
        slot: usize,
    },
    Array {
        slot: usize,
        base: u8,
        len: u8,
        set: bool,
        bad: bool,
    },
    Curve {
        slot: usize,
        n: u8,
        nan: bool,
    },
    Describe {
        slot: usize,
        vr: u16,
    },
}

fn op() -> impl Strategy<Value = Op> {
    let slot = || prop_oneof![8 => Just(0usize), 4 => Just(1usize), 1 => Just(2usize)];
    prop_oneof![
        3 => (slot(), any::<u8>()).prop_map(|(slot, n)| Op::New { slot, n }),
        1 => slot().prop_map(|slot| Op::Free { slot }),
        8 => (slot(), any::<u8>(), any::<u8>(), any::<bool>())
            .prop_map(|(slot, name, value, by_vr)| Op::Set { slot, name, value, by_vr }),
        8 => (slot(), any::<u8>(), proptest::bool::weighted(0.1), any::<bool>())
            .prop_map(|(slot, name, null_out, by_vr)| Op::Get { slot, name, null_out, by_vr }),
        3 => slot().prop_map(|slot| Op::Initialize { slot }),
        8 => (slot(), any::<u8>(), any::<bool>()).prop_map(|(slot, dt, to)| Op::Step { slot, dt, to }),
        1 => slot().prop_map(|slot| Op::Reset { slot }),
        1 => slot().prop_map(|slot| Op::Clone { slot }),
        3 => (slot(), any::<u8>(), any::<u8>(), any::<bool>(), proptest::bool::weighted(0.2))
            .prop_map(|(slot, base, len, set, bad)| Op::Array { slot, base, len, set, bad }),
        1 => (slot(), 0u8..4, any::<bool>()).prop_map(|(slot, n, nan)| Op::Curve { slot, n, nan }),
        2 => (slot(), any::<u16>()).prop_map(|(slot, vr)| Op::Describe { slot, vr }),
    ]
}

/// The model of one handle.
struct Handle {
    m: *mut Model,
    n: usize,
    table: Table,
    init: bool,
    time: f64,
}

struct World {
    slots: [Option<Handle>; 2],
    calls: u64,
}

type R = Result<(), TestCaseError>;

fn fail(s: String) -> TestCaseError {
    TestCaseError::fail(s)
}

/// Names to set and get: valid ones of every kind, then hostile ones (None = NULL).
fn name_of(sel: u8, n: usize) -> Option<String> {
    let valid = [
        "T_r".to_string(),
        "M_r".to_string(),
        "M0[1]".to_string(),
        format!("k[{}]", n - 1),
        "h_int".to_string(),
        "impactor".to_string(),
        "init_static".to_string(),
        "c0".to_string(),
        "y_tip".to_string(),
        format!("theta[{n}]"),
        "alpha[1]".to_string(),
        "h_stable".to_string(),
        "N".to_string(),
        "time".to_string(),
        "E_balance".to_string(),
    ];
    let hostile = [
        Some("nope".to_string()),
        Some("M0[0]".to_string()),
        Some(format!("M0[{n}]")),
        Some(String::new()),
        Some("theta[1".to_string()),
        Some("y_tip%s%n".to_string()),
        None,
    ];
    if sel < 220 {
        Some(valid[sel as usize % valid.len()].clone())
    } else {
        hostile[sel as usize % hostile.len()].clone()
    }
}

const VALUES: [f64; 12] = [
    0.5,
    1.0,
    2.0,
    0.0,
    -1.0,
    1e-6,
    3e9,
    f64::NAN,
    f64::INFINITY,
    -f64::INFINITY,
    1e300,
    -0.0,
];

impl World {
    /// The live handle in `slot`, if any.
    fn live(&self, slot: usize) -> Option<&Handle> {
        self.slots.get(slot).and_then(Option::as_ref)
    }

    fn handle(&self, slot: usize) -> *mut Model {
        self.live(slot).map_or(null_mut(), |h| h.m)
    }

    /// Checks a return code: valid, not a panic, `want` if given, a message on failure.
    fn code(&mut self, what: &str, slot: usize, rc: c_int, want: Option<c_int>) -> R {
        self.calls += 1;
        if !(E_PANIC..=OK).contains(&rc) {
            return Err(fail(format!("{what}: undocumented return code {rc}")));
        }
        let m = self.handle(slot);
        // SAFETY: m is NULL or live; the message is a NUL-terminated string owned by it.
        let msg = unsafe {
            let p = sstruct_last_error(m);
            if p.is_null() {
                return Err(fail(format!("{what}: sstruct_last_error returned NULL")));
            }
            CStr::from_ptr(p).to_string_lossy().into_owned()
        };
        if rc == E_PANIC {
            return Err(fail(format!("{what}: a panic was caught: {msg}")));
        }
        if let Some(w) = want {
            if rc != w {
                return Err(fail(format!("{what}: returned {rc}, expected {w} ({msg})")));
            }
        }
        if rc != OK && (msg.is_empty() || (!m.is_null() && !msg.contains("sstruct_"))) {
            return Err(fail(format!("{what}: failed ({rc}) with message '{msg}'")));
        }
        Ok(())
    }

    fn run(&mut self, op: &Op) -> R {
        match *op {
            Op::New { slot, n } => self.new_handle(slot, n),
            Op::Free { slot } => {
                self.free(slot);
                Ok(())
            }
            Op::Set {
                slot,
                name,
                value,
                by_vr,
            } => self.set(slot, name, value, by_vr),
            Op::Get {
                slot,
                name,
                null_out,
                by_vr,
            } => self.get(slot, name, null_out, by_vr),
            Op::Initialize { slot } => self.initialize(slot),
            Op::Step { slot, dt, to } => self.step(slot, dt, to),
            Op::Reset { slot } => {
                let m = self.handle(slot);
                // SAFETY: NULL or live.
                let rc = unsafe { sstruct_reset(m) };
                let want = if m.is_null() { E_NULL } else { OK };
                self.code("sstruct_reset", slot, rc, Some(want))?;
                if let Some(h) = self.slots.get_mut(slot).and_then(Option::as_mut) {
                    h.init = false;
                    h.time = 0.0;
                }
                Ok(())
            }
            Op::Clone { slot } => self.clone_into_other(slot),
            Op::Array {
                slot,
                base,
                len,
                set,
                bad,
            } => self.array(slot, base, len, set, bad),
            Op::Curve { slot, n, nan } => self.curve(slot, n, nan),
            Op::Describe { slot, vr } => self.describe(slot, vr),
        }
    }

    fn free(&mut self, slot: usize) {
        let m = self.handle(slot);
        // SAFETY: NULL or live, freed once.
        unsafe { sstruct_free(m) };
        if slot < 2 {
            self.slots[slot] = None;
        }
    }

    fn new_handle(&mut self, slot: usize, n: u8) -> R {
        if slot == 2 {
            return Ok(());
        }
        self.free(slot);
        let n = match n {
            0..=169 => 6,
            170..=229 => 2 + usize::from(n % 5),
            230..=239 => 0,
            240..=244 => 1,
            245..=249 => 1_000_001,
            _ => usize::MAX,
        };
        // SAFETY: any n is allowed.
        let m = unsafe { sstruct_new(n) };
        self.calls += 1;
        let valid = (2..=1_000_000).contains(&n);
        if m.is_null() == valid {
            return Err(fail(format!("sstruct_new({n}) returned {m:?}")));
        }
        if !m.is_null() {
            self.slots[slot] = Some(Handle {
                m,
                n,
                table: Table::new(n),
                init: false,
                time: 0.0,
            });
        }
        Ok(())
    }

    fn set(&mut self, slot: usize, name: u8, value: u8, by_vr: bool) -> R {
        let m = self.handle(slot);
        let n = self.live(slot).map_or(6, |h| h.n);
        let name = name_of(name, n);
        let x = VALUES[value as usize % VALUES.len()];
        let h = self.live(slot);
        let var = h.and_then(|h| name.as_deref().and_then(|s| h.table.by_name(s).ok()));
        let want = if m.is_null() || name.is_none() {
            E_NULL
        } else if let Some(v) = &var {
            let fam = v.family;
            let init = h.is_some_and(|h| h.init);
            match fam.causality {
                Causality::Input if x.is_finite() => OK,
                Causality::Input => E_INVALID,
                Causality::Parameter if fam.variability != Variability::Constant && !init => {
                    let ok = match fam.ty {
                        VarType::Boolean => x == 0.0 || x == 1.0,
                        _ => rule_of(fam.name).check(String::new(), x).is_ok(),
                    };
                    if ok {
                        OK
                    } else {
                        E_INVALID
                    }
                }
                _ => E_NOT_SETTABLE,
            }
        } else {
            E_UNKNOWN
        };
        // not settable and an invalid value at once: the contract names no precedence
        let either = want == E_NOT_SETTABLE && !x.is_finite();
        let rc = match (&var, by_vr) {
            // SAFETY: NULL or live.
            (Some(v), true) => unsafe { sstruct_set_vr(m, v.vr, x) },
            _ => {
                let c = name.as_ref().map(|s| CString::new(s.as_str()).unwrap());
                // SAFETY: NULL or live; the name is NULL or a C string.
                unsafe { sstruct_set(m, c.as_ref().map_or(null(), |c| c.as_ptr()), x) }
            }
        };
        if either && rc == E_INVALID {
            return self.code("sstruct_set", slot, rc, Some(E_INVALID));
        }
        self.code("sstruct_set", slot, rc, Some(want))
    }

    fn get(&mut self, slot: usize, name: u8, null_out: bool, by_vr: bool) -> R {
        let m = self.handle(slot);
        let n = self.live(slot).map_or(6, |h| h.n);
        let name = name_of(name, n);
        let c = name.as_ref().map(|s| CString::new(s.as_str()).unwrap());
        let cp = c.as_ref().map_or(null(), |c| c.as_ptr());
        let known = self
            .live(slot)
            .and_then(|h| name.as_deref().and_then(|s| h.table.by_name(s).ok()));
        let mut v = f64::NAN;
        let out: *mut f64 = if null_out { null_mut() } else { &mut v };
        // SAFETY: NULL or live handle, name and out pointer.
        let rc = unsafe {
            if by_vr {
                let mut vr = 0u32;
                let r = sstruct_vr(m, cp, &mut vr);
                let want = if m.is_null() || cp.is_null() {
                    E_NULL
                } else if known.is_none() {
                    E_UNKNOWN
                } else {
                    OK
                };
                self.code("sstruct_vr", slot, r, Some(want))?;
                if r != OK {
                    return Ok(());
                }
                if Some(vr) != known.as_ref().map(|k| k.vr) {
                    return Err(fail(format!("sstruct_vr({name:?}) = {vr}")));
                }
                sstruct_get_vr(m, vr, out)
            } else {
                sstruct_get(m, cp, out)
            }
        };
        let want = if m.is_null() || null_out || (cp.is_null() && !by_vr) {
            Some(E_NULL)
        } else if known.is_none() {
            Some(E_UNKNOWN)
        } else {
            None // OK, or E_MODEL before initialisation with parameters that make no model
        };
        self.code("sstruct_get", slot, rc, want)?;
        if rc != OK && rc != E_NULL && rc != E_UNKNOWN && rc != E_MODEL {
            return Err(fail(format!("sstruct_get({name:?}) returned {rc}")));
        }
        if rc == OK && !v.is_finite() {
            return Err(fail(format!("sstruct_get({name:?}) = {v}")));
        }
        Ok(())
    }

    fn initialize(&mut self, slot: usize) -> R {
        let m = self.handle(slot);
        let init = self.live(slot).map(|h| h.init);
        // SAFETY: NULL or live.
        let rc = unsafe { sstruct_initialize(m) };
        let want = match init {
            None => Some(E_NULL),
            Some(true) => Some(E_ALREADY),
            Some(false) => None,
        };
        self.code("sstruct_initialize", slot, rc, want)?;
        if init == Some(false) && !(rc == OK || rc == E_MODEL) {
            return Err(fail(format!("sstruct_initialize returned {rc}")));
        }
        if rc == OK {
            let h = self.slots[slot].as_mut().unwrap();
            h.init = true;
            h.time = 0.0;
        }
        // SAFETY: NULL or live.
        let is = unsafe { sstruct_is_initialized(m) };
        let want = if m.is_null() {
            E_NULL
        } else {
            c_int::from(self.slots[slot].as_ref().unwrap().init)
        };
        if is != want {
            return Err(fail(format!(
                "sstruct_is_initialized = {is}, expected {want}"
            )));
        }
        Ok(())
    }

    fn step(&mut self, slot: usize, dt: u8, to: bool) -> R {
        let m = self.handle(slot);
        let (init, time) = self.live(slot).map_or((false, 0.0), |h| (h.init, h.time));
        let d = match dt {
            0..=199 => [1e-3, 1e-3, 2e-4, 5e-3][dt as usize % 4],
            200..=209 => 0.0,
            210..=219 => -1e-3,
            220..=229 => f64::NAN,
            230..=239 => f64::INFINITY,
            240..=247 => 1e7, // 1e12 substeps: refused at once, not computed
            _ => 1e300,
        };
        let bad = !(d.is_finite() && d > 0.0 && d <= 1e6);
        // SAFETY: NULL or live.
        let rc = unsafe {
            if to {
                sstruct_step_to(m, time + d)
            } else {
                sstruct_step(m, d)
            }
        };
        let want = if m.is_null() {
            Some(E_NULL)
        } else if !init {
            Some(E_NOT_INIT)
        } else if bad || (to && time + d <= time) {
            Some(E_INVALID)
        } else {
            None
        };
        self.code("sstruct_step", slot, rc, want)?;
        if want.is_none() && !(rc == OK || rc == E_STEP) {
            return Err(fail(format!("sstruct_step({d}) returned {rc}")));
        }
        if let Some(h) = self.slots.get_mut(slot).and_then(Option::as_mut) {
            if rc == OK {
                h.time = time + d;
            }
            // SAFETY: live.
            let t = unsafe { sstruct_time(h.m) };
            if t.to_bits() != h.time.to_bits() {
                return Err(fail(format!(
                    "sstruct_time = {t}, expected {} after return code {rc}",
                    h.time
                )));
            }
        } else {
            // SAFETY: NULL.
            let t = unsafe { sstruct_time(null()) };
            if !t.is_nan() {
                return Err(fail(format!("sstruct_time(NULL) = {t}")));
            }
        }
        Ok(())
    }

    fn clone_into_other(&mut self, slot: usize) -> R {
        let m = self.handle(slot);
        // SAFETY: NULL or live.
        let c = unsafe { sstruct_clone(m) };
        self.calls += 1;
        if m.is_null() {
            if !c.is_null() {
                return Err(fail("sstruct_clone(NULL) is not NULL".into()));
            }
            return Ok(());
        }
        if c.is_null() {
            return Err(fail("sstruct_clone failed".into()));
        }
        let other = 1 - slot;
        self.free(other);
        let h = self.slots[slot].as_ref().unwrap();
        let copy = Handle {
            m: c,
            n: h.n,
            table: Table::new(h.n),
            init: h.init,
            time: h.time,
        };
        // the clone reads like the original
        for name in [c"y_tip", c"T_r", c"M0[1]"] {
            let (mut a, mut b) = (f64::NAN, f64::NAN);
            // SAFETY: live handles, valid name and out pointers.
            let (ra, rb) = unsafe {
                (
                    sstruct_get(h.m, name.as_ptr(), &mut a),
                    sstruct_get(c, name.as_ptr(), &mut b),
                )
            };
            if ra != rb || (ra == OK && a.to_bits() != b.to_bits()) {
                return Err(fail(format!(
                    "clone reads {name:?} = {b} ({rb}), original {a} ({ra})"
                )));
            }
        }
        self.slots[other] = Some(copy);
        Ok(())
    }

    fn array(&mut self, slot: usize, base: u8, len: u8, set: bool, bad: bool) -> R {
        let m = self.handle(slot);
        let n = self.live(slot).map_or(6, |h| h.n);
        let init = self.live(slot).is_some_and(|h| h.init);
        let (name, true_len): (Option<&CStr>, Option<usize>) = match base % 7 {
            0 => (Some(c"theta"), Some(n)),
            1 => (Some(c"alpha"), Some(n - 1)),
            2 | 3 => (Some(c"M0"), Some(n - 1)),
            4 => (Some(c"y_tip"), Some(1)),
            5 => (Some(c"nope"), None),
            _ => (None, None),
        };
        let np = name.map_or(null(), CStr::as_ptr);
        let mut l = 0usize;
        // SAFETY: NULL or live; valid out pointer.
        let rc = unsafe { sstruct_array_len(m, np, &mut l) };
        let want = if m.is_null() || np.is_null() {
            E_NULL
        } else if true_len.is_none() {
            E_UNKNOWN
        } else {
            OK
        };
        self.code("sstruct_array_len", slot, rc, Some(want))?;
        if rc == OK && Some(l) != true_len {
            return Err(fail(format!("sstruct_array_len({name:?}) = {l}")));
        }
        let k = match len % 4 {
            0 | 1 => true_len.unwrap_or(1),
            2 => true_len.unwrap_or(1) + 1,
            _ => true_len.unwrap_or(1).saturating_sub(1),
        };
        let mut buf = vec![if bad { f64::NAN } else { 2.0 }; k];
        let mut before = f64::NAN;
        if set && want == OK {
            // SAFETY: live handle, valid name and out pointer.
            unsafe { sstruct_get(m, c"M0[1]".as_ptr(), &mut before) };
        }
        // SAFETY: NULL or live; `buf` has k elements.
        let rc = unsafe {
            if set {
                sstruct_set_array(m, np, buf.as_ptr(), k)
            } else {
                sstruct_get_array(m, np, buf.as_mut_ptr(), k)
            }
        };
        let is_m0 = base % 7 == 2 || base % 7 == 3;
        let expect = if want != OK {
            Some(want)
        } else if Some(k) != true_len {
            Some(E_LENGTH)
        } else if set && (!is_m0 || init) {
            Some(E_NOT_SETTABLE)
        } else if set && bad {
            Some(E_INVALID)
        } else if set {
            Some(OK)
        } else {
            None
        };
        // not settable and an invalid value at once: either code (no precedence in the contract)
        let expect = if set && bad && rc == E_INVALID && expect == Some(E_NOT_SETTABLE) {
            Some(E_INVALID)
        } else if !set && !init && want == OK && rc == E_MODEL {
            // before initialisation the values come from a provisional model, which the
            // parameters as set may not make (as for sstruct_get)
            Some(E_MODEL)
        } else {
            expect
        };
        self.code("sstruct_*_array", slot, rc, expect)?;
        if !set && rc == OK && !buf.iter().all(|v| v.is_finite()) {
            return Err(fail(format!("sstruct_get_array({name:?}) = {buf:?}")));
        }
        if set && rc != OK && want == OK {
            // all or nothing: M0[1] unchanged
            let mut after = f64::NAN;
            // SAFETY: live handle, valid name and out pointer.
            unsafe { sstruct_get(m, c"M0[1]".as_ptr(), &mut after) };
            if after.to_bits() != before.to_bits() {
                return Err(fail(format!(
                    "a refused set_array changed M0[1]: {before} -> {after}"
                )));
            }
        }
        Ok(())
    }

    fn curve(&mut self, slot: usize, n: u8, nan: bool) -> R {
        let m = self.handle(slot);
        let loads: Vec<f64> = (0..n)
            .map(|k| {
                if nan && k == 1 {
                    f64::NAN
                } else {
                    0.5 * k as f64
                }
            })
            .collect();
        let mut out = vec![f64::NAN; n as usize];
        // SAFETY: NULL or live; arrays of n elements.
        let rc = unsafe { sstruct_static_curve(m, loads.as_ptr(), loads.len(), out.as_mut_ptr()) };
        let want = if m.is_null() {
            Some(E_NULL)
        } else if nan && n > 1 {
            Some(E_INVALID)
        } else {
            None
        };
        self.code("sstruct_static_curve", slot, rc, want)?;
        if rc == OK && !out.iter().all(|v| v.is_finite()) {
            return Err(fail(format!("sstruct_static_curve = {out:?}")));
        }
        Ok(())
    }

    fn describe(&mut self, slot: usize, vr: u16) -> R {
        let m = self.handle(slot);
        // SAFETY: NULL or live.
        let (nl, nv) = unsafe { (sstruct_n_links(m), sstruct_n_variables(m)) };
        let h = self.live(slot);
        let (want_nl, want_nv) = h.map_or((0, 0), |h| (h.n, h.table.len()));
        if (nl, nv) != (want_nl, want_nv) {
            return Err(fail(format!(
                "n_links/n_variables = {nl}/{nv}, expected {want_nl}/{want_nv}"
            )));
        }
        let vr = u32::from(vr % 600);
        let valid = (vr as usize) < nv;
        for (what, f) in [
            (
                "name",
                sstruct_variable_name as unsafe extern "C" fn(*const Model, u32) -> *const c_char,
            ),
            ("description", sstruct_variable_description),
            ("unit", sstruct_variable_unit),
            ("causality", sstruct_variable_causality),
        ] {
            // SAFETY: NULL or live; the result is NULL or a C string valid for now.
            let p = unsafe { f(m, vr) };
            self.calls += 1;
            if p.is_null() == valid {
                return Err(fail(format!(
                    "sstruct_variable_{what}({vr}) = {p:?} with {nv} variables"
                )));
            }
        }
        // SAFETY: a static string.
        let v = unsafe { CStr::from_ptr(sstruct_version()) };
        if v.to_bytes().is_empty() {
            return Err(fail("sstruct_version is empty".into()));
        }
        Ok(())
    }
}

#[test]
fn random_c_api_sequences_keep_the_contract() {
    let cases: u32 = std::env::var("ROBUST_CAPI_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(if cfg!(debug_assertions) { 300 } else { 5_000 });
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    });
    let start = Instant::now();
    let mut calls = 0u64;
    let calls_ref = std::cell::Cell::new(0u64);
    let result = runner.run(&proptest::collection::vec(op(), 1..40), |seq| {
        let mut w = World {
            slots: [None, None],
            calls: 0,
        };
        let mut r = Ok(());
        for (k, op) in seq.iter().enumerate() {
            r = w.run(op).map_err(|e| fail(format!("op {k} {op:?}: {e}")));
            if r.is_err() {
                break;
            }
        }
        w.free(0);
        w.free(1);
        calls_ref.set(calls_ref.get() + w.calls);
        r
    });
    calls += calls_ref.get();
    let _ = writeln!(
        std::io::stderr(),
        "robust_capi_fuzz: {cases} sequences, {calls} sstruct_* calls in {:.1} s",
        start.elapsed().as_secs_f64()
    );
    if let Err(e) = result {
        panic!("{e}");
    }
}

/// The case the fuzzer found: an absurd but finite input before initialisation made
/// `E_balance` `inf - inf`, and `sstruct_get` published the NaN with `SSTRUCT_OK`.
#[test]
fn a_non_finite_value_is_refused_not_published() {
    // SAFETY: a live handle, valid names and out pointers, freed once.
    unsafe {
        let m = sstruct_new(6);
        assert!(!m.is_null());
        assert_eq!(sstruct_set(m, c"T_r".as_ptr(), 1e300), OK);
        for name in [c"E_balance", c"E_pot", c"W_ext", c"y_tip", c"a_tip"] {
            let mut v = 12.5;
            let rc = sstruct_get(m, name.as_ptr(), &mut v);
            let msg = CStr::from_ptr(sstruct_last_error(m))
                .to_string_lossy()
                .into_owned();
            assert!(
                (rc == OK && v.is_finite()) || (rc == E_MODEL && v == 12.5),
                "{name:?}: rc {rc}, value {v}, {msg}"
            );
            if rc == E_MODEL {
                assert!(msg.contains(name.to_str().unwrap()), "{msg}");
            }
        }
        let mut vr = 0;
        assert_eq!(sstruct_vr(m, c"E_balance".as_ptr(), &mut vr), OK);
        let mut v = 12.5;
        let rc = sstruct_get_vr(m, vr, &mut v);
        assert!((rc == OK && v.is_finite()) || (rc == E_MODEL && v == 12.5));
        sstruct_free(m);
    }
}
