//! The native C API (`include/sstruct.h`): an opaque handle over [`crate::instance::Instance`],
//! so C and C++ programs step the same physics, through the same variable table, as the FMU.
//!
//! - Variables are read and written by their FMU names (`"M0[2]"`, `"T_r"`, `"y_tip"`) or value
//!   references; there is no second list of variables here, only [`crate::variables`].
//! - Every `int` function returns [`SstructStatus::SSTRUCT_OK`] (0) or a negative
//!   [`SstructStatus`]; `sstruct_last_error` gives the message.
//! - No panic crosses the boundary and no NULL is dereferenced: every body runs inside the
//!   boundary of `src/capi/handle.rs` (NULL guard, `catch_unwind`, poisoning after a panic).
//! - The header is generated from these doc comments by `build.rs` (cbindgen); it is committed
//!   as `include/sstruct.h` and `tests/c_header.rs` fails when it is out of date.
//!
//! Overall conventions (units, signs, ownership, threads) are stated once in the header's
//! preamble, `cbindgen.toml`.

mod handle;
mod status;

pub use handle::SstructModel;
use status::published;
pub use status::{Fail, SstructStatus};

use crate::instance::Instance;
use crate::model::chain::Chain;
use crate::model::params::MAX_LINKS;
use crate::model::statics;
use crate::variables::{Causality, Family, Unit, Var, Variable, FAMILIES};
use handle::{
    c_doubles, c_name, c_string, non_null, read, shield, status, status_mut, write_doubles,
    NULL_HANDLE_MESSAGE,
};
use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_int};
use std::ptr;
use std::sync::OnceLock;
use SstructStatus::*;

/// Largest `n_links` that `sstruct_new` accepts (the model's own limit).
pub const SSTRUCT_MAX_LINKS: usize = 1_000_000;

const _: () = assert!(SSTRUCT_MAX_LINKS == MAX_LINKS);

/// Creates a model of `n_links` links (`n_links - 1` preloaded joints) with the defaults of
/// `docs/model.md` (Table 1 of the paper for 6 links), not yet initialised. Returns NULL if
/// `n_links < 2` or `n_links > SSTRUCT_MAX_LINKS` (refused before anything is allocated). Free
/// it with `sstruct_free`.
#[no_mangle]
pub extern "C" fn sstruct_new(n_links: usize) -> *mut SstructModel {
    shield(ptr::null_mut(), || match Instance::new(n_links) {
        Ok(inst) => Box::into_raw(Box::new(SstructModel::new(inst))),
        Err(_) => ptr::null_mut(),
    })
}

/// Sets a parameter or an input by its FMU name, e.g. `"M0[2]"` (N m), `"T_r"` (N, positive
/// pushes the tip down), `"impactor"` (0 or 1), `"kinematics"` (1 `small_angle`, 2 `exact`).
/// Parameters only before `sstruct_initialize`;
/// the inputs `T_r`, `M_r`, `y_base` and `theta_base` at any time (held over each step).
/// Non-finite values and values outside a parameter's range are refused
/// (`SSTRUCT_ERR_INVALID_VALUE`); outputs, calculated
/// parameters, `N` and `time` are not settable (`SSTRUCT_ERR_NOT_SETTABLE`).
///
/// # Safety
/// `m` is NULL or a live handle; `name` is NULL or a NUL-terminated string.
#[no_mangle]
pub unsafe extern "C" fn sstruct_set(
    m: *mut SstructModel,
    name: *const c_char,
    value: f64,
) -> c_int {
    // SAFETY (all functions below): the pointers are NULL or valid by the caller's contract,
    // and each is checked for NULL before use.
    unsafe {
        status_mut("sstruct_set", m, |model| {
            let name = c_name(name, "name")?;
            let v = model
                .inst
                .table()
                .by_name(name)
                .map_err(|e| Fail::access(e.into(), false))?;
            set_checked(&mut model.inst, &v, value)
        })
    }
}

/// Reads any variable by its FMU name, e.g. `"y_tip"` (m), `"alpha[1]"` (rad), `"F_d"` (N),
/// into `*value` (Booleans as 0/1, an Enumeration as its item's value — `kinematics`: 1
/// `small_angle`, 2 `exact` —, `N` as a number). Before `sstruct_initialize`, outputs give
/// the provisional initial value: that of the initial state the parameters and inputs as set
/// would give (computed on demand). `*value` is left unchanged on failure.
///
/// # Safety
/// `m` is NULL or a live handle; `name` is NULL or a NUL-terminated string; `value` is NULL or
/// points to a writable double.
#[no_mangle]
pub unsafe extern "C" fn sstruct_get(
    m: *const SstructModel,
    name: *const c_char,
    value: *mut f64,
) -> c_int {
    unsafe {
        status("sstruct_get", m, |model| {
            let name = c_name(name, "name")?;
            let out = non_null(value, "value")?;
            let v = model
                .inst
                .get_by_name(name)
                .map_err(|e| Fail::access(e, true))?;
            out.write(published(name, v)?);
            Ok(())
        })
    }
}

/// Validates every parameter and computes the initial state: the static equilibrium under
/// gravity and the inputs as set (`init_static = 1`, default) or the `*_start` angles at rest.
/// After it, parameters are fixed and the model can be stepped. `SSTRUCT_ERR_INVALID_MODEL`
/// names the parameter at fault; `SSTRUCT_ERR_ALREADY_INITIALIZED` on a second call.
///
/// # Safety
/// `m` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn sstruct_initialize(m: *mut SstructModel) -> c_int {
    unsafe {
        status_mut("sstruct_initialize", m, |model| {
            if model.inst.is_initialized() {
                return Err(Fail::new(
                    SSTRUCT_ERR_ALREADY_INITIALIZED,
                    "the model is already initialised (sstruct_reset starts over)",
                ));
            }
            Ok(model.inst.initialize()?)
        })
    }
}

/// Advances the model by `dt` (s) with the inputs as set held, in `ceil(dt/h_int)` equal RK4
/// substeps of at most `h_int`. `dt` must be finite and > 0, and take at most 2^28 substeps times
/// `N + 1` nodes, about a minute of work (`SSTRUCT_ERR_INVALID_VALUE`, the message naming the
/// longest `dt` allowed); the
/// model must be initialised (`SSTRUCT_ERR_NOT_INITIALIZED`). On divergence
/// (`SSTRUCT_ERR_STEP_FAILED`) the state and time are those before the call, and so after any
/// failure the getters return the values of that last good state (inputs are always finite:
/// `sstruct_set` refuses a non-finite one). Repeated calls accumulate `time + dt` in floating
/// point; `sstruct_step_to` avoids that.
///
/// # Safety
/// `m` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn sstruct_step(m: *mut SstructModel, dt: f64) -> c_int {
    unsafe {
        status_mut("sstruct_step", m, |model| {
            require_initialized(&model.inst)?;
            if !(dt.is_finite() && dt > 0.0) {
                return Err(Fail::new(
                    SSTRUCT_ERR_INVALID_VALUE,
                    format!("dt = {dt} s: a step must be finite and > 0"),
                ));
            }
            let t = model.inst.time();
            model.inst.advance(t, t + dt)?;
            Ok(())
        })
    }
}

/// Advances the model to the time `t_end` (s), which must be finite and later than
/// `sstruct_time(m)`; otherwise as `sstruct_step`. Stepping to `t_end = k * dt` keeps the time
/// free of accumulated round-off.
///
/// # Safety
/// `m` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn sstruct_step_to(m: *mut SstructModel, t_end: f64) -> c_int {
    unsafe {
        status_mut("sstruct_step_to", m, |model| {
            require_initialized(&model.inst)?;
            let t = model.inst.time();
            if !(t_end.is_finite() && t_end > t) {
                return Err(Fail::new(
                    SSTRUCT_ERR_INVALID_VALUE,
                    format!("t_end = {t_end} s must be finite and after the current time {t} s"),
                ));
            }
            model.inst.advance(t, t_end)?;
            Ok(())
        })
    }
}

/// Current time (s): 0 before `sstruct_initialize`, then the end of the last step. NaN for a
/// NULL (or poisoned) handle.
///
/// # Safety
/// `m` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn sstruct_time(m: *const SstructModel) -> f64 {
    unsafe { read("sstruct_time", m, f64::NAN, |model| Ok(model.inst.time())) }
}

/// Message of the last call on this handle that failed, naming the function and the cause,
/// e.g. `"sstruct_set: variable y_tip is an output"`; `""` if no call has failed since
/// `sstruct_new` or `sstruct_reset`. Successful calls leave it unchanged (check return codes to
/// know whether a call failed). The string is owned by the handle and stays valid until the
/// next failing call on it, `sstruct_reset` or `sstruct_free`. For a NULL handle, a fixed
/// message about NULL handles. Never NULL.
///
/// # Safety
/// `m` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn sstruct_last_error(m: *const SstructModel) -> *const c_char {
    shield(NULL_HANDLE_MESSAGE.as_ptr(), || {
        // SAFETY: NULL or live by the caller's contract.
        match unsafe { m.as_ref() } {
            Some(model) => model.last_error(),
            None => NULL_HANDLE_MESSAGE.as_ptr(),
        }
    })
}

/// Destroys a model and everything it owns; NULL is a no-op. The handle, and every string it
/// returned, must not be used afterwards.
///
/// # Safety
/// `m` is NULL or a live handle from `sstruct_new`/`sstruct_clone`, not freed before.
#[no_mangle]
pub unsafe extern "C" fn sstruct_free(m: *mut SstructModel) {
    if !m.is_null() {
        // SAFETY: `m` came from Box::into_raw in sstruct_new/sstruct_clone.
        shield((), || drop(unsafe { Box::from_raw(m) }));
    }
}

/// Looks up the value reference of the variable `name` (the FMU's `valueReference`), for
/// `sstruct_get_vr`/`sstruct_set_vr` in hot loops. Value references depend only on `N`.
///
/// # Safety
/// `m` is NULL or a live handle; `name` is NULL or a NUL-terminated string; `vr` is NULL or
/// points to a writable `uint32_t`.
#[no_mangle]
pub unsafe extern "C" fn sstruct_vr(
    m: *const SstructModel,
    name: *const c_char,
    vr: *mut u32,
) -> c_int {
    unsafe {
        status("sstruct_vr", m, |model| {
            let name = c_name(name, "name")?;
            let out = non_null(vr, "vr")?;
            let v = model
                .inst
                .table()
                .by_name(name)
                .map_err(|e| Fail::access(e.into(), true))?;
            out.write(v.vr);
            Ok(())
        })
    }
}

/// `sstruct_get` by value reference.
///
/// # Safety
/// `m` is NULL or a live handle; `value` is NULL or points to a writable double.
#[no_mangle]
pub unsafe extern "C" fn sstruct_get_vr(m: *const SstructModel, vr: u32, value: *mut f64) -> c_int {
    unsafe {
        status("sstruct_get_vr", m, |model| {
            let out = non_null(value, "value")?;
            let v = model.inst.get(vr).map_err(|e| Fail::access(e, true))?;
            let name = model.inst.table().by_vr(vr).map(|v| v.name());
            out.write(published(name.as_deref().unwrap_or("?"), v)?);
            Ok(())
        })
    }
}

/// `sstruct_set` by value reference.
///
/// # Safety
/// `m` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn sstruct_set_vr(m: *mut SstructModel, vr: u32, value: f64) -> c_int {
    unsafe {
        status_mut("sstruct_set_vr", m, |model| {
            let v = model
                .inst
                .table()
                .by_vr(vr)
                .map_err(|e| Fail::access(e.into(), false))?;
            set_checked(&mut model.inst, &v, value)
        })
    }
}

/// Number of elements of the variable family `base` (a name without index): `N` for per-link
/// families such as `"theta"`, `N - 1` for per-joint ones such as `"alpha"` or `"M0"`, 1 for a
/// scalar such as `"y_tip"`.
///
/// # Safety
/// `m` is NULL or a live handle; `base` is NULL or a NUL-terminated string; `len` is NULL or
/// points to a writable `size_t`.
#[no_mangle]
pub unsafe extern "C" fn sstruct_array_len(
    m: *const SstructModel,
    base: *const c_char,
    len: *mut usize,
) -> c_int {
    unsafe {
        status("sstruct_array_len", m, |model| {
            let base = c_name(base, "base")?;
            let out = non_null(len, "len")?;
            let family = family(base)?;
            out.write(family.shape.count(model.inst.table().links()));
            Ok(())
        })
    }
}

/// Reads a whole variable family by base name into `out[0 .. len)`, element `k` being
/// `base[k+1]`: e.g. `"theta"` (rad, `len = N`, link 1 at the clamp) or `"alpha"` (rad,
/// `len = N - 1`, joint 1 at the clamp). `len` must equal `sstruct_array_len`
/// (`SSTRUCT_ERR_LENGTH`); nothing is written on failure.
///
/// # Safety
/// `m` is NULL or a live handle; `base` is NULL or a NUL-terminated string; `out` is NULL or
/// points to `len` writable doubles.
#[no_mangle]
pub unsafe extern "C" fn sstruct_get_array(
    m: *const SstructModel,
    base: *const c_char,
    out: *mut f64,
    len: usize,
) -> c_int {
    unsafe {
        status("sstruct_get_array", m, |model| {
            let base = c_name(base, "base")?;
            let family = family(base)?;
            let vars = members(&model.inst, family)?;
            let mut values = Vec::with_capacity(vars.len());
            for v in &vars {
                let x = model.inst.get_var(v).map_err(|e| Fail::access(e, true))?;
                values.push(published(&v.name(), x)?);
            }
            write_doubles(out, len, &values, base)
        })
    }
}

/// Sets a whole family of parameters by base name from `values[0 .. len)`, e.g. `"M0"` (N m,
/// `len = N - 1`). All or nothing: if one element is refused, none is set and the message names
/// it.
///
/// # Safety
/// `m` is NULL or a live handle; `base` is NULL or a NUL-terminated string; `values` is NULL or
/// points to `len` readable doubles.
#[no_mangle]
pub unsafe extern "C" fn sstruct_set_array(
    m: *mut SstructModel,
    base: *const c_char,
    values: *const f64,
    len: usize,
) -> c_int {
    unsafe {
        status_mut("sstruct_set_array", m, |model| {
            let base = c_name(base, "base")?;
            let family = family(base)?;
            let vars = members(&model.inst, family)?;
            if len != vars.len() {
                return Err(Fail::new(
                    SSTRUCT_ERR_LENGTH,
                    format!("{base} has {} elements, not len = {len}", vars.len()),
                ));
            }
            let values = c_doubles(values, len, "values")?;
            let mut trial = model.inst.clone();
            for (v, &x) in vars.iter().zip(values) {
                set_checked(&mut trial, v, x)?;
            }
            model.inst = trial;
            Ok(())
        })
    }
}

/// Number of links `N` of the model; 0 for a NULL (or poisoned) handle.
///
/// # Safety
/// `m` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn sstruct_n_links(m: *const SstructModel) -> usize {
    unsafe {
        read("sstruct_n_links", m, 0, |model| {
            Ok(model.inst.table().links())
        })
    }
}

/// Number of variables; their value references are `0 .. n - 1`, in the order of the FMU's
/// `ModelVariables`. 0 for a NULL (or poisoned) handle.
///
/// # Safety
/// `m` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn sstruct_n_variables(m: *const SstructModel) -> usize {
    unsafe {
        read("sstruct_n_variables", m, 0, |model| {
            Ok(model.inst.table().len())
        })
    }
}

/// FMU name of the variable with value reference `vr`, e.g. `"M0[2]"`; NULL (with a message)
/// if `vr >= sstruct_n_variables(m)` or `m` is NULL or poisoned. The string is owned by the
/// handle and stays valid until the next `sstruct_variable_name` call on it or `sstruct_free`.
///
/// # Safety
/// `m` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn sstruct_variable_name(m: *const SstructModel, vr: u32) -> *const c_char {
    unsafe {
        read("sstruct_variable_name", m, ptr::null(), |model| {
            let v = variable(model, vr)?;
            let mut buf = model.name_buf.borrow_mut();
            *buf = c_string(&v.name());
            Ok(buf.as_ptr())
        })
    }
}

/// Description of the variable `vr` as in the FMU's model description (meaning, sign
/// convention, equation); NULL as for `sstruct_variable_name`. Valid until the next
/// `sstruct_variable_description` call on the handle or `sstruct_free`.
///
/// # Safety
/// `m` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn sstruct_variable_description(
    m: *const SstructModel,
    vr: u32,
) -> *const c_char {
    unsafe {
        read("sstruct_variable_description", m, ptr::null(), |model| {
            let v = variable(model, vr)?;
            let mut buf = model.description_buf.borrow_mut();
            *buf = c_string(&v.description());
            Ok(buf.as_ptr())
        })
    }
}

/// SI unit of the variable `vr` in FMI notation (`"m"`, `"N.m/rad"`, `"1"`), `""` for
/// unitless Integer and Boolean variables; a static string. NULL as for
/// `sstruct_variable_name`.
///
/// # Safety
/// `m` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn sstruct_variable_unit(m: *const SstructModel, vr: u32) -> *const c_char {
    unsafe {
        read("sstruct_variable_unit", m, ptr::null(), |model| {
            let v = variable(model, vr)?;
            Ok(v.family.unit.map_or(c"".as_ptr(), unit_c_name))
        })
    }
}

/// FMI causality of the variable `vr`: `"parameter"`, `"calculatedParameter"`, `"input"`,
/// `"output"` or `"independent"`; a static string. NULL as for `sstruct_variable_name`.
///
/// # Safety
/// `m` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn sstruct_variable_causality(
    m: *const SstructModel,
    vr: u32,
) -> *const c_char {
    unsafe {
        read("sstruct_variable_causality", m, ptr::null(), |model| {
            let v = variable(model, vr)?;
            Ok(match v.family.causality {
                Causality::Parameter => c"parameter",
                Causality::CalculatedParameter => c"calculatedParameter",
                Causality::Input => c"input",
                Causality::Output => c"output",
                Causality::Independent => c"independent",
                Causality::Local => c"local",
            }
            .as_ptr())
        })
    }
}

/// The static stiffness curve (Fig. 11): for each tip load `t_r[k]` (N, positive down) the tip
/// deflection `deflection[k] = y_tip(t_r[k]) - y_tip(0)` (m, +y up, so negative under a
/// downward load) at static equilibrium, gravity included, `M_r` held at its value as set, the
/// impactor's slack cable carrying nothing. Uses the parameters as set (before or after
/// `sstruct_initialize`); does not change the model. `deflection` may be the same array as
/// `t_r`; nothing is written on failure.
///
/// # Safety
/// `m` is NULL or a live handle; `t_r` and `deflection` are NULL or point to `n` doubles.
#[no_mangle]
pub unsafe extern "C" fn sstruct_static_curve(
    m: *const SstructModel,
    t_r: *const f64,
    n: usize,
    deflection: *mut f64,
) -> c_int {
    unsafe {
        status("sstruct_static_curve", m, |model| {
            let loads = c_doubles(t_r, n, "t_r")?;
            if n > 0 {
                non_null(deflection, "deflection")?;
            }
            if let Some(k) = loads.iter().position(|t| !t.is_finite()) {
                return Err(Fail::new(
                    SSTRUCT_ERR_INVALID_VALUE,
                    format!("t_r[{k}] = {} N is not finite", loads[k]),
                ));
            }
            let params = model.inst.params();
            let invalid = |e: crate::model::params::ParamError| {
                Fail::new(SSTRUCT_ERR_INVALID_MODEL, e.to_string())
            };
            params.validate().map_err(invalid)?;
            let chain = Chain::new(params).map_err(invalid)?;
            let m_r = model.inst.loads().m_r;
            // Continuation (each solve from its neighbour's solution) is fastest, but Newton
            // can fail from a neighbour far away on the other side of the yield (e.g. 5 N then
            // -2 N); then every point is solved on its own from the unloaded equilibrium.
            let curve = statics::stiffness_curve(&chain, loads, m_r)
                .or_else(|_| {
                    loads
                        .iter()
                        .map(|&t| statics::stiffness_curve(&chain, &[t], m_r).map(|c| c[0]))
                        .collect()
                })
                .map_err(|e| Fail::new(SSTRUCT_ERR_INVALID_MODEL, e.to_string()))?;
            let d: Vec<f64> = curve.iter().map(|p| p.deflection).collect();
            write_doubles(deflection, n, &d, "deflection")
        })
    }
}

/// A deep copy of the model: parameters, inputs, state and time (the message is not copied).
/// NULL if `m` is NULL or poisoned (message on `m`). Free it with `sstruct_free`.
///
/// # Safety
/// `m` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn sstruct_clone(m: *const SstructModel) -> *mut SstructModel {
    unsafe {
        read("sstruct_clone", m, ptr::null_mut(), |model| {
            Ok(Box::into_raw(Box::new(SstructModel::new(
                model.inst.clone(),
            ))))
        })
    }
}

/// Back to the state of `sstruct_new` with the same `N`: defaults, zero inputs, time 0, not
/// initialised, no error message. Also makes a handle usable again after `SSTRUCT_ERR_PANIC`.
///
/// # Safety
/// `m` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn sstruct_reset(m: *mut SstructModel) -> c_int {
    // the one call a poisoned handle accepts: cure it first, then rebuild
    // SAFETY: NULL or live by the caller's contract.
    if let Some(model) = unsafe { m.as_ref() } {
        model.cure();
    }
    unsafe {
        status_mut("sstruct_reset", m, |model| {
            model.inst = Instance::new(model.inst.table().links())
                .map_err(|e| Fail::new(SSTRUCT_ERR_INVALID_MODEL, e.to_string()))?;
            model.clear_error();
            Ok(())
        })
    }
}

/// 1 if `sstruct_initialize` has succeeded on the model, 0 if not, `SSTRUCT_ERR_NULL` for a
/// NULL handle, `SSTRUCT_ERR_PANIC` for a poisoned one.
///
/// # Safety
/// `m` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn sstruct_is_initialized(m: *const SstructModel) -> c_int {
    if m.is_null() {
        return SSTRUCT_ERR_NULL.code();
    }
    unsafe {
        read(
            "sstruct_is_initialized",
            m,
            SSTRUCT_ERR_PANIC.code(),
            |model| Ok(c_int::from(model.inst.is_initialized())),
        )
    }
}

/// Version of the library (the crate's, e.g. `"0.1.0"`); a static string.
#[no_mangle]
pub extern "C" fn sstruct_version() -> *const c_char {
    VERSION.as_ptr()
}

const VERSION: &CStr =
    match CStr::from_bytes_with_nul(concat!(env!("CARGO_PKG_VERSION"), "\0").as_bytes()) {
        Ok(s) => s,
        Err(_) => c"unknown",
    };

/// Sets `v` to `value` after the check the C API adds to [`Instance::set_var`]: a parameter
/// or input must be finite (the others are refused as not settable by `set_var` itself).
fn set_checked(inst: &mut Instance, v: &Variable, value: f64) -> Result<(), Fail> {
    if v.family.var == Var::N {
        return Err(Fail::new(
            SSTRUCT_ERR_NOT_SETTABLE,
            "N, the number of links, is fixed when the model is created by sstruct_new",
        ));
    }
    let writable = matches!(v.family.causality, Causality::Parameter | Causality::Input);
    if writable && !value.is_finite() {
        return Err(Fail::new(
            SSTRUCT_ERR_INVALID_VALUE,
            format!("{} = {value}: values must be finite", v.name()),
        ));
    }
    inst.set_var(v, value).map_err(|e| Fail::access(e, false))
}

fn require_initialized(inst: &Instance) -> Result<(), Fail> {
    if inst.is_initialized() {
        Ok(())
    } else {
        Err(Fail::new(
            SSTRUCT_ERR_NOT_INITIALIZED,
            "the model is not initialised: call sstruct_initialize first",
        ))
    }
}

/// The family named `base` (no index).
fn family(base: &str) -> Result<&'static Family, Fail> {
    FAMILIES.iter().find(|f| f.name == base).ok_or_else(|| {
        let hint = if base.contains('[') {
            " (give the base name without an index, e.g. \"theta\")"
        } else {
            ""
        };
        Fail::new(
            SSTRUCT_ERR_UNKNOWN_NAME,
            format!("no variable family named '{base}'{hint}"),
        )
    })
}

/// The variables of `family`, its first element first.
fn members(inst: &Instance, family: &'static Family) -> Result<Vec<Variable>, Fail> {
    let table = inst.table();
    let first = table.vr_of(family.var, family.shape.first_index());
    (0..family.shape.count(table.links()) as u32)
        .map(|k| {
            table
                .by_vr(first + k)
                .map_err(|e| Fail::access(e.into(), true))
        })
        .collect()
}

fn variable(model: &SstructModel, vr: u32) -> Result<Variable, Fail> {
    model
        .inst
        .table()
        .by_vr(vr)
        .map_err(|e| Fail::access(e.into(), true))
}

/// The unit's FMI name ([`Unit::name`]) as a C string that lives as long as the library.
fn unit_c_name(unit: Unit) -> *const c_char {
    static NAMES: OnceLock<Vec<CString>> = OnceLock::new();
    let names = NAMES.get_or_init(|| Unit::ALL.iter().map(|u| c_string(u.name())).collect());
    Unit::ALL
        .iter()
        .position(|&u| u == unit)
        .and_then(|k| names.get(k))
        .map_or(c"".as_ptr(), |s| s.as_ptr())
}

#[cfg(test)]
mod tests;
