//! The object behind `SstructModel *` and the panic boundary every exported function goes
//! through.
//!
//! Every `extern "C"` body runs inside one of [`status`], [`status_mut`], [`read`] or
//! [`shield`]: a NULL handle is refused before anything else, the body runs under
//! `catch_unwind`, and its `Result` becomes the C return code with the message stored on the
//! handle. (hyper's `ffi_fn!` wraps whole functions in a macro; here the boundary is a function
//! around the body, so that cbindgen, which reads unexpanded source, still sees every exported
//! signature.)
//!
//! `catch_unwind` needs `AssertUnwindSafe` because the handle holds `RefCell`s (the
//! [`Instance`]'s cache and the message buffers). The assertion is made good by poisoning: a
//! caught panic marks the handle, and every later call except `sstruct_last_error`,
//! `sstruct_reset` and `sstruct_free` is refused with `SSTRUCT_ERR_PANIC`, so a half-updated
//! model is never read or stepped. `sstruct_reset` rebuilds the model from scratch.

use super::status::{Fail, SstructStatus};
use crate::instance::Instance;
use std::any::Any;
use std::cell::RefCell;
use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_int};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// An opaque sstruct model: one beam of `N` links behind the FMU's variable table, created by
/// `sstruct_new` or `sstruct_clone` and destroyed by `sstruct_free`. Not thread-safe: a handle
/// must not be used by two threads at once, even for reading (it caches derived values); distinct
/// handles share nothing and may be used concurrently.
pub struct SstructModel {
    /// The beam.
    pub(super) inst: Instance,
    /// Message of the last failed call, NUL-terminated; empty if none failed since creation or
    /// `sstruct_reset`. Successful calls leave it alone, so a pointer to it handed out by
    /// `sstruct_last_error` survives them.
    error: RefCell<CString>,
    /// Set when a call panicked: the panic's message.
    poisoned: RefCell<Option<String>>,
    /// Storage of the strings returned by `sstruct_variable_name`.
    pub(super) name_buf: RefCell<CString>,
    /// Storage of the strings returned by `sstruct_variable_description`.
    pub(super) description_buf: RefCell<CString>,
}

impl SstructModel {
    /// A handle around `inst`, without error.
    pub(super) fn new(inst: Instance) -> SstructModel {
        SstructModel {
            inst,
            error: RefCell::default(),
            poisoned: RefCell::new(None),
            name_buf: RefCell::default(),
            description_buf: RefCell::default(),
        }
    }

    /// The last failed call's message (empty if none); valid until the next failing call.
    pub(super) fn last_error(&self) -> *const c_char {
        self.error.borrow().as_ptr()
    }

    /// Whether an earlier call panicked.
    #[cfg(test)]
    pub(super) fn is_poisoned(&self) -> bool {
        self.poisoned.borrow().is_some()
    }

    /// Clears the poison mark (after `sstruct_reset` rebuilt the model).
    pub(super) fn cure(&self) {
        *self.poisoned.borrow_mut() = None;
    }

    /// The refusal of a poisoned handle, if it is.
    fn refusal(&self) -> Option<Fail> {
        self.poisoned.borrow().as_ref().map(|why| {
            Fail::new(
                SstructStatus::SSTRUCT_ERR_PANIC,
                format!(
                    "an earlier call panicked ({why}); the model may be inconsistent: \
                     call sstruct_reset or sstruct_free"
                ),
            )
        })
    }

    /// Records the outcome of `function` (a failure's message) and returns its code.
    fn finish(&self, function: &str, outcome: Result<(), Fail>) -> c_int {
        match outcome {
            Ok(()) => SstructStatus::SSTRUCT_OK.code(),
            Err(fail) => {
                self.set_error(&format!("{function}: {}", fail.message));
                fail.status.code()
            }
        }
    }

    /// Marks the handle poisoned by a panic in `function` and returns `SSTRUCT_ERR_PANIC`.
    fn poison(&self, function: &str, payload: Box<dyn Any + Send>) -> c_int {
        let what = panic_message(payload.as_ref());
        self.set_error(&format!(
            "{function}: internal error (panic: {what}); the handle is refused until \
             sstruct_reset"
        ));
        *self.poisoned.borrow_mut() = Some(format!("in {function}: {what}"));
        SstructStatus::SSTRUCT_ERR_PANIC.code()
    }

    /// Forgets the last failure (`sstruct_reset`).
    pub(super) fn clear_error(&self) {
        if !self.error.borrow().is_empty() {
            *self.error.borrow_mut() = CString::default();
        }
    }

    fn set_error(&self, message: &str) {
        *self.error.borrow_mut() = c_string(message);
    }
}

/// `text` as a C string, any interior NUL replaced by `?` (never fails).
pub(super) fn c_string(text: &str) -> CString {
    CString::new(text.replace('\0', "?")).unwrap_or_default()
}

/// The message of a panic payload.
fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "non-string panic payload".to_string()
    }
}

/// Runs `body` on the handle `m` for read-only calls: NULL → `SSTRUCT_ERR_NULL`, poisoned →
/// `SSTRUCT_ERR_PANIC`, otherwise `body`'s outcome as a code, the message stored on the handle.
///
/// # Safety
/// `m` is NULL or a live handle not used by another thread during the call.
pub(super) unsafe fn status(
    function: &str,
    m: *const SstructModel,
    body: impl FnOnce(&SstructModel) -> Result<(), Fail>,
) -> c_int {
    shield(SstructStatus::SSTRUCT_ERR_PANIC.code(), || {
        // SAFETY: the caller guarantees `m` is NULL or live and unshared.
        let Some(model) = (unsafe { m.as_ref() }) else {
            return SstructStatus::SSTRUCT_ERR_NULL.code();
        };
        if let Some(fail) = model.refusal() {
            return model.finish(function, Err(fail));
        }
        match catch_unwind(AssertUnwindSafe(|| body(model))) {
            Ok(outcome) => model.finish(function, outcome),
            Err(payload) => model.poison(function, payload),
        }
    })
}

/// [`status`] for calls that change the model.
///
/// # Safety
/// `m` is NULL or a live handle not used by another thread during the call.
pub(super) unsafe fn status_mut(
    function: &str,
    m: *mut SstructModel,
    body: impl FnOnce(&mut SstructModel) -> Result<(), Fail>,
) -> c_int {
    shield(SstructStatus::SSTRUCT_ERR_PANIC.code(), || {
        // SAFETY: the caller guarantees `m` is NULL or live and unshared.
        let Some(model) = (unsafe { m.as_mut() }) else {
            return SstructStatus::SSTRUCT_ERR_NULL.code();
        };
        if let Some(fail) = model.refusal() {
            return model.finish(function, Err(fail));
        }
        match catch_unwind(AssertUnwindSafe(|| body(&mut *model))) {
            Ok(outcome) => model.finish(function, outcome),
            Err(payload) => model.poison(function, payload),
        }
    })
}

/// Runs `body` on the handle `m` for calls that return a value rather than a code: NULL or
/// poisoned → `default`; a failure stores its message and returns `default`.
///
/// # Safety
/// `m` is NULL or a live handle not used by another thread during the call.
pub(super) unsafe fn read<R: Copy>(
    function: &str,
    m: *const SstructModel,
    default: R,
    body: impl FnOnce(&SstructModel) -> Result<R, Fail>,
) -> R {
    let mut value = default;
    // SAFETY: forwarded from the caller.
    unsafe {
        status(function, m, |model| {
            value = body(model)?;
            Ok(())
        })
    };
    value
}

/// Runs `body` under `catch_unwind`, returning `default` if it panics: the outermost guard of
/// every exported function.
pub(super) fn shield<R>(default: R, body: impl FnOnce() -> R) -> R {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or(default)
}

/// The NUL-terminated UTF-8 string at `name`, or why not.
///
/// # Safety
/// `name` is NULL or points to a NUL-terminated string that outlives the call.
pub(super) unsafe fn c_name<'a>(name: *const c_char, what: &str) -> Result<&'a str, Fail> {
    if name.is_null() {
        return Err(Fail::new(
            SstructStatus::SSTRUCT_ERR_NULL,
            format!("{what} is NULL"),
        ));
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's contract.
    let s = unsafe { CStr::from_ptr(name) };
    s.to_str().map_err(|_| {
        Fail::new(
            SstructStatus::SSTRUCT_ERR_UNKNOWN_NAME,
            format!("{what} is not valid UTF-8: {}", s.to_string_lossy()),
        )
    })
}

/// `ptr` if it is not NULL, else an `SSTRUCT_ERR_NULL` naming the argument (the `non_null!`
/// guard of hyper's C API).
pub(super) fn non_null<T>(ptr: *mut T, what: &str) -> Result<*mut T, Fail> {
    if ptr.is_null() {
        Err(Fail::new(
            SstructStatus::SSTRUCT_ERR_NULL,
            format!("{what} is NULL"),
        ))
    } else {
        Ok(ptr)
    }
}

/// The `len` doubles at `ptr` (NULL allowed when `len` is 0).
///
/// # Safety
/// `ptr` is NULL or points to `len` readable doubles that outlive the call.
pub(super) unsafe fn c_doubles<'a>(
    ptr: *const f64,
    len: usize,
    what: &str,
) -> Result<&'a [f64], Fail> {
    if len == 0 {
        return Ok(&[]);
    }
    checked_len(len, what)?;
    non_null(ptr.cast_mut(), what)?;
    // SAFETY: non-NULL, `len` elements by the caller's contract, `len` bounded above.
    Ok(unsafe { std::slice::from_raw_parts(ptr, len) })
}

/// Refuses lengths no allocation can have (`from_raw_parts` requires `len * 8 <= isize::MAX`).
pub(super) fn checked_len(len: usize, what: &str) -> Result<(), Fail> {
    if len > isize::MAX as usize / std::mem::size_of::<f64>() {
        return Err(Fail::new(
            SstructStatus::SSTRUCT_ERR_LENGTH,
            format!("{what}: length {len} exceeds any possible array"),
        ));
    }
    Ok(())
}

/// Writes `values` to the C array `out` of length `len`, which must equal `values.len()`.
/// Element by element through the raw pointer, so `out` may alias an input array.
///
/// # Safety
/// `out` is NULL or points to `len` writable doubles.
pub(super) unsafe fn write_doubles(
    out: *mut f64,
    len: usize,
    values: &[f64],
    what: &str,
) -> Result<(), Fail> {
    if len != values.len() {
        return Err(Fail::new(
            SstructStatus::SSTRUCT_ERR_LENGTH,
            format!("{what} has {} elements, not len = {len}", values.len()),
        ));
    }
    if len == 0 {
        return Ok(());
    }
    let out = non_null(out, what)?;
    for (k, &v) in values.iter().enumerate() {
        // SAFETY: k < len and `out` holds `len` doubles by the caller's contract.
        unsafe { out.add(k).write(v) };
    }
    Ok(())
}

/// A fixed message for calls made with a NULL handle (`sstruct_last_error(NULL)`).
pub(super) const NULL_HANDLE_MESSAGE: &CStr = c"sstruct: the SstructModel handle is NULL \
(sstruct_new and sstruct_clone return NULL when n_links < 2 or n_links > SSTRUCT_MAX_LINKS, \
or when memory or an internal error prevents creating the model)";
