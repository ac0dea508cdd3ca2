//! The shape of every exported function, for both FMI versions: the instance's tag checked,
//! the body inside `catch_unwind` (a panic becomes Fatal with a logged message), the call
//! checked against the state machine, pointer arguments checked for NULL, then a safe method
//! runs and its `Result` becomes a status with the reason logged (`guarded`); and the helpers
//! every body uses (slices, out-pointers, strings, FMU-state pointers).

use super::log::{Category, Logger, Sink};
use super::machine::{Function, MachineState};
use super::session::{CallResult, Outcome, Session};
use super::state::{self, Snapshot};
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

/// An FMI instance as the importer holds it (`fmi2Component`, `fmi3Instance`): a tag, the
/// [`Session`] of machine `S`, and the FMU's identity its FMU states carry, the GUID (FMI 2.0)
/// or the instantiation token (FMI 3.0). Each face names it and adds its own methods
/// ([`crate::fmi2::component::Component`], [`crate::fmi3::component::Component3`]).
#[derive(Debug)]
// repr(C): the tag is the first 8 bytes, so checking it reads inside any tagged allocation
#[repr(C)]
pub struct FmuInstance<S: MachineState> {
    /// [`MachineState::INSTANCE_MAGIC`] while alive.
    pub(crate) magic: u64,
    /// Beam, FMI state, logger, experiment, last successful time.
    pub(crate) core: Session<S>,
    /// The GUID or instantiation token of this FMU.
    pub(crate) id: String,
}

/// The instance of machine `S` behind `c`, if `c` is non-NULL and tagged as one.
pub(crate) unsafe fn tagged<'a, S: MachineState>(c: *mut c_void) -> Option<&'a mut FmuInstance<S>> {
    // SAFETY: `c` came from the instantiate function (a boxed `C`, `repr(C)` with its tag
    // first) unless the importer broke the contract; only the tag is read before it is trusted,
    // which catches an FMU state (also tagged first), an instance of the other FMI version or a
    // freed instance passed by mistake.
    if c.is_null() || *(c as *const u64) != S::INSTANCE_MAGIC {
        return None;
    }
    (c as *mut FmuInstance<S>).as_mut()
}

/// The shape of every entry point that takes an instance (see the module doc), for either FMI
/// version: tag check, `catch_unwind`, state check, the safe body, its `Result` mapped to a
/// status (the same numbers in FMI 2.0 and 3.0) with the reason logged.
pub(crate) unsafe fn guarded<S: MachineState>(
    c: *mut c_void,
    f: Function<S>,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut FmuInstance<S>) -> CallResult,
) -> Status {
    let Some(comp) = tagged::<S>(c) else {
        return ERROR;
    };
    let name = f.name;
    let result = catch_unwind(AssertUnwindSafe(|| {
        comp.core.log.call(|| format!("{name}({})", args()));
        comp.core.check(f)?;
        body(comp)
    }));
    let session = &mut comp.core;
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
                S::FREE,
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
pub(crate) unsafe fn free_instance<S: MachineState>(c: *mut c_void) {
    let Some(comp) = tagged::<S>(c) else { return };
    let _ = catch_unwind(AssertUnwindSafe(|| {
        comp.core.log.call(|| format!("{}()", S::FREE));
        comp.magic = 0;
        // SAFETY: a tagged `c` is the box made by the instantiate function; not used after.
        drop(Box::from_raw(c as *mut FmuInstance<S>));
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

/// Why the output-derivative getters fail: `maxOutputDerivativeOrder = 0` in both versions.
pub(crate) const NO_OUTPUT_DERIVATIVES: &str =
    "output derivatives are not provided (maxOutputDerivativeOrder = 0)";

/// The `logCalls` text of a `DoStep`'s common arguments.
pub(crate) fn step_args(t: f64, h: f64, no_set_prior: impl std::fmt::Display) -> String {
    format!(
        "currentCommunicationPoint = {t}, communicationStepSize = {h}, \
         noSetFMUStatePriorToCurrentPoint = {no_set_prior}"
    )
}

// ---------------------------------------------------------------------------------------------
// The FMU-state functions, the same in both versions but for their names and states (`f`)

/// `fmi2GetFMUstate`, `fmi3GetFMUState`: a copy of the instance's state in `*target` (a new one
/// if NULL, else the given one overwritten).
pub(crate) unsafe fn get_fmu_state<S: MachineState>(
    c: *mut c_void,
    f: Function<S>,
    target: *mut *mut c_void,
) -> Status {
    guarded::<S>(c, f, String::new, |comp| {
        store(target, comp.core.snapshot())
    })
}

/// `fmi2SetFMUstate`, `fmi3SetFMUState`: restores a state taken from this FMU (at the same
/// `N`), FMI state included.
pub(crate) unsafe fn set_fmu_state<S: MachineState>(
    c: *mut c_void,
    f: Function<S>,
    s: *mut c_void,
) -> Status {
    guarded::<S>(c, f, String::new, |comp| {
        let snap = snapshot::<S>(s)?;
        comp.core.restore(snap)?;
        Ok(Outcome::Ok)
    })
}

/// `fmi2FreeFMUstate`, `fmi3FreeFMUState`: frees `*target` and sets it to NULL (NULL is
/// ignored).
pub(crate) unsafe fn free_fmu_state<S: MachineState>(
    c: *mut c_void,
    f: Function<S>,
    target: *mut *mut c_void,
) -> Status {
    guarded::<S>(c, f, String::new, |_| free_snapshot::<S>(target))
}

/// `fmi2SerializedFMUstateSize`, `fmi3SerializedFMUStateSize`: the size (bytes) of the
/// serialized state `s`, into `*size`.
pub(crate) unsafe fn serialized_fmu_state_size<S: MachineState>(
    c: *mut c_void,
    f: Function<S>,
    s: *mut c_void,
    size: *mut usize,
) -> Status {
    guarded::<S>(c, f, String::new, |comp| {
        let bytes = state::serialize(snapshot::<S>(s)?, &comp.id)?;
        *out(size, "size")? = bytes.len();
        Ok(Outcome::Ok)
    })
}

/// `fmi2SerializeFMUstate`, `fmi3SerializeFMUState`: writes the state `s` into the `size`
/// bytes at `buffer` (at least what `size_fn` gives; the rest is zeroed).
pub(crate) unsafe fn serialize_fmu_state<S: MachineState>(
    c: *mut c_void,
    f: Function<S>,
    s: *mut c_void,
    buffer: *mut u8,
    size: usize,
    size_fn: &str,
) -> Status {
    guarded::<S>(
        c,
        f,
        || format!("size = {size}"),
        |comp| {
            let bytes = state::serialize(snapshot::<S>(s)?, &comp.id)?;
            write_serialized(&bytes, buffer, size, size_fn)
        },
    )
}

/// `fmi2DeSerializeFMUstate`, `fmi3DeserializeFMUState`: rebuilds a state from the `size`
/// bytes at `bytes` (written by the serialize function, possibly in another process) into
/// `*target`; corrupt or foreign bytes, or a state of another `N`, are refused with the reason.
pub(crate) unsafe fn deserialize_fmu_state<S: MachineState>(
    c: *mut c_void,
    f: Function<S>,
    bytes: *const u8,
    size: usize,
    target: *mut *mut c_void,
) -> Status {
    guarded::<S>(
        c,
        f,
        || format!("size = {size}"),
        |comp| {
            let bytes = slice(bytes, size, "serializedState")?;
            let snap = state::deserialize::<S>(bytes, &comp.core.defaults, &comp.id)
                .map_err(|e| format!("cannot deserialize the FMU state: {e}"))?;
            store(target, snap)
        },
    )
}
