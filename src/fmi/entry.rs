//! The shape of every exported function, for both FMI versions: the instance's tag checked,
//! the body inside `catch_unwind` (a panic becomes Fatal with a logged message), the call
//! checked against the state machine, pointer arguments checked for NULL, then a safe method
//! runs and its `Result` becomes a status with the reason logged ([`guarded`]); and the helpers
//! every body uses (slices, out-pointers, strings, FMU-state pointers).

use super::log::{Category, Logger, Sink};
use super::machine::{Function, MachineState};
use super::session::{CallResult, Outcome, Session};
use super::state::Snapshot;
use super::{Status, DISCARD, ERROR, FATAL, OK, WARNING};
use std::ffi::CStr;
use std::os::raw::{c_char, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

/// The text of a panic payload.
pub(crate) fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}

/// What the shared shape of an entry point ([`guarded`]) needs of an instance: FMI 2.0's
/// [`crate::fmi2::component::Component`] or FMI 3.0's, each over a [`Session`] of its own state
/// machine.
pub(crate) trait Guarded {
    /// The instance's state machine.
    type State: MachineState;
    /// Tag stored first in every live instance (the struct is `repr(C)`).
    const MAGIC: u64;
    /// The function that frees an instance, named in the message of a fatal error.
    const FREE: &'static str;
    /// The instance's session (state, logger, beam).
    fn session(&mut self) -> &mut Session<Self::State>;
}

/// The instance of type `C` behind `c`, if `c` is non-NULL and tagged as one.
pub(crate) unsafe fn tagged<'a, C: Guarded>(c: *mut c_void) -> Option<&'a mut C> {
    // SAFETY: `c` came from the instantiate function (a boxed `C`, `repr(C)` with its tag
    // first) unless the importer broke the contract; only the tag is read before it is trusted,
    // which catches an FMU state (also tagged first), an instance of the other FMI version or a
    // freed instance passed by mistake.
    if c.is_null() || *(c as *const u64) != C::MAGIC {
        return None;
    }
    (c as *mut C).as_mut()
}

/// The shape of every entry point that takes an instance (see the module doc), for either FMI
/// version: tag check, `catch_unwind`, state check, the safe body, its `Result` mapped to a
/// status (the same numbers in FMI 2.0 and 3.0) with the reason logged.
pub(crate) unsafe fn guarded<C: Guarded>(
    c: *mut c_void,
    f: Function<C::State>,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut C) -> CallResult,
) -> Status {
    let Some(comp) = tagged::<C>(c) else {
        return ERROR;
    };
    let name = f.name;
    let result = catch_unwind(AssertUnwindSafe(|| {
        let session = comp.session();
        session.log.call(|| format!("{name}({})", args()));
        session.check(f)?;
        body(comp)
    }));
    let session = comp.session();
    match result {
        Ok(Ok(Outcome::Ok)) => OK,
        Ok(Ok(Outcome::Warning(msg))) => {
            session.log.status(WARNING, &format!("{name}: {msg}"));
            WARNING
        }
        Ok(Ok(Outcome::Discard(msg))) => {
            session.log.status(DISCARD, &format!("{name}: {msg}"));
            DISCARD
        }
        Ok(Err(msg)) => {
            session.fail(false);
            session.log.status(ERROR, &format!("{name}: {msg}"));
            ERROR
        }
        Err(payload) => {
            session.fail(true);
            let msg = format!(
                "{name}: internal error, the instance is unusable (only {}): {}",
                C::FREE,
                panic_text(payload.as_ref())
            );
            session.log.status(FATAL, &msg);
            FATAL
        }
    }
}

/// The shape of every instantiate function (`fmi2Instantiate`, `fmi3InstantiateCoSimulation`,
/// named `fname`): inside `catch_unwind`, a logger over `sink` for the instance name (read from
/// `instance_name`), then `build` (which logs the call and checks the arguments); the instance
/// boxed, or NULL with the reason logged (category `logStatusError`), a panic included.
pub(crate) unsafe fn instantiate<C>(
    fname: &str,
    sink: Option<Sink>,
    instance_name: *const c_char,
    debug: bool,
    build: impl FnOnce(Option<&str>, &Logger) -> CallResult<C>,
) -> *mut c_void {
    let r = catch_unwind(AssertUnwindSafe(|| {
        let name = opt_str(instance_name);
        let log = Logger::with_sink(sink, name.as_deref().unwrap_or("sstruct"), debug);
        match build(name.as_deref(), &log) {
            Ok(comp) => Box::into_raw(Box::new(comp)) as *mut c_void,
            Err(msg) => {
                log.log(
                    ERROR,
                    Category::Error,
                    &format!("{fname}: {msg}; no instance was created"),
                );
                ptr::null_mut()
            }
        }
    }));
    r.unwrap_or_else(|payload| {
        let msg = format!(
            "{fname}: internal error, no instance was created: {}",
            panic_text(payload.as_ref())
        );
        let _ = catch_unwind(|| Logger::with_sink(sink, "sstruct", false).status(FATAL, &msg));
        ptr::null_mut()
    })
}

/// The shape of every free function (`fmi2FreeInstance`, `fmi3FreeInstance`): a NULL or
/// foreign instance is ignored, the call logged, the tag cleared, the box dropped, a panic
/// swallowed (there is no status to report it with).
pub(crate) unsafe fn free_instance<C: Guarded>(c: *mut c_void) {
    if tagged::<C>(c).is_none() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: a tagged `c` is the box made by the instantiate function; not used after.
        let mut comp = Box::from_raw(c as *mut C);
        comp.session().log.call(|| format!("{}()", C::FREE));
        // the tag is the first 8 bytes (`repr(C)`): cleared, so that a second free of the
        // same pointer is refused where it can be
        *(&mut *comp as *mut C as *mut u64) = 0;
    }));
}

/// The body of `fmi2SetDebugLogging` and `fmi3SetDebugLogging`: the `n` category names at
/// `categories` (none: all), unknown ones ignored with a warning naming this FMU's.
pub(crate) unsafe fn set_debug_logging(
    log: &mut Logger,
    on: bool,
    categories: *const *const c_char,
    n: usize,
) -> CallResult {
    let names = slice(categories, n, "categories")?
        .iter()
        .map(|&p| opt_str(p).ok_or("a category is NULL"))
        .collect::<Result<Vec<String>, _>>()?;
    let unknown = log.set_debug_logging(on, &names);
    if unknown.is_empty() {
        Ok(Outcome::Ok)
    } else {
        Ok(Outcome::Warning(format!(
            "unknown log categories ignored: {}; this FMU has {}",
            unknown.join(", "),
            Category::names()
        )))
    }
}

/// `n` elements at `p`, which may be NULL only when `n = 0`.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> CallResult<&'a [T]> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(format!("{what} is NULL but its length is {n}"))
    } else {
        // SAFETY: the importer provides `n` valid elements at `p` (FMI contract).
        Ok(std::slice::from_raw_parts(p, n))
    }
}

/// `n` writable elements at `p`, which may be NULL only when `n = 0`.
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> CallResult<&'a mut [T]> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(format!("{what} is NULL but its length is {n}"))
    } else {
        // SAFETY: as for `slice`, writable.
        Ok(std::slice::from_raw_parts_mut(p, n))
    }
}

/// The writable target of an out-pointer.
pub(crate) unsafe fn out<'a, T>(p: *mut T, what: &str) -> CallResult<&'a mut T> {
    p.as_mut().ok_or_else(|| format!("{what} is NULL"))
}

/// A C string argument, or `None` for NULL (invalid UTF-8 replaced).
pub(crate) unsafe fn opt_str(p: *const c_char) -> Option<String> {
    if p.is_null() {
        None
    } else {
        // SAFETY: a non-NULL string argument is NUL-terminated (FMI contract).
        Some(CStr::from_ptr(p).to_string_lossy().into_owned())
    }
}

/// A string argument for a log message: quoted, or `NULL`.
pub(crate) fn shown(s: &Option<String>) -> String {
    s.as_ref()
        .map_or("NULL".to_string(), |s| format!("\"{s}\""))
}

/// The snapshot behind an `FMUstate`, if tagged as one of machine `S`.
pub(crate) unsafe fn snapshot<'a, S: MachineState>(
    s: *mut c_void,
) -> CallResult<&'a mut Snapshot<S>> {
    if s.is_null() {
        return Err("FMUstate is NULL".into());
    }
    // SAFETY: as for `tagged`: only the leading tag is read before the pointer is trusted.
    if *(s as *const u64) != S::SNAPSHOT_MAGIC {
        return Err("FMUstate is not an FMU state of this FMU (or was freed)".into());
    }
    (s as *mut Snapshot<S>)
        .as_mut()
        .ok_or_else(|| "FMUstate is NULL".into())
}

/// Stores `snap` in `*target`: overwrites the state there if any, else allocates one.
pub(crate) unsafe fn store<S: MachineState>(
    target: *mut *mut c_void,
    snap: Snapshot<S>,
) -> CallResult {
    let target = out(target, "FMUstate")?;
    if target.is_null() {
        *target = Box::into_raw(Box::new(snap)) as *mut c_void;
    } else {
        *snapshot::<S>(*target)? = snap;
    }
    Ok(Outcome::Ok)
}

/// Frees the snapshot at `*target` and sets it to NULL (NULL is ignored).
pub(crate) unsafe fn free_snapshot<S: MachineState>(target: *mut *mut c_void) -> CallResult {
    let Some(target) = target.as_mut() else {
        return Ok(Outcome::Ok);
    };
    if target.is_null() {
        return Ok(Outcome::Ok);
    }
    let snap = snapshot::<S>(*target)?;
    snap.magic = 0;
    // SAFETY: a tagged snapshot was made by `store` with `Box::into_raw`.
    drop(Box::from_raw(*target as *mut Snapshot<S>));
    *target = ptr::null_mut();
    Ok(Outcome::Ok)
}

/// Writes the serialized state `bytes` into the importer's buffer of `size` bytes at
/// `buffer` (`serializedState`), the rest zeroed; a buffer smaller than the state is refused, naming
/// `size_fn`, the function that tells the size needed.
pub(crate) unsafe fn write_serialized(
    bytes: &[u8],
    buffer: *mut u8,
    size: usize,
    size_fn: &str,
) -> CallResult {
    if size < bytes.len() {
        return Err(format!(
            "size = {size} bytes is too small, the state needs {} ({size_fn})",
            bytes.len()
        ));
    }
    let dst = slice_mut(buffer, size, "serializedState")?;
    dst[..bytes.len()].copy_from_slice(bytes);
    dst[bytes.len()..].fill(0);
    Ok(Outcome::Ok)
}

/// Shared message of the functions this FMU does not provide.
pub(crate) fn unsupported(what: &str) -> CallResult {
    Err(format!("not supported: {what}"))
}
