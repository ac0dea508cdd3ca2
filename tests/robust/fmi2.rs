//! Shared by the `tests/robust_*.rs` tests (issue 6): the FMI 2.0 C ABI (Co-Simulation and Model
//! Exchange) declared from the standard header `fmi2FunctionTypes.h` (so the tests call exactly what a C importer
//! calls, resolved by symbol name from the library), a real printf-style C logger, an unpacked
//! FMU directory, and helpers to compile and run the C test programs.
//!
//! Included with `#[path = "robust/fmi2.rs"] mod fmi2;`; not every test uses every item.

#![allow(
    dead_code,
    non_snake_case,
    non_upper_case_globals,
    clippy::missing_safety_doc
)]

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

// The test links the crate so that its `#[no_mangle]` fmi2 symbols resolve the block below.
extern crate sstruct;

/// `fmi2Component`.
pub type Component = *mut c_void;
/// `fmi2FMUstate`.
pub type FmuState = *mut c_void;
/// `fmi2Status`.
pub type Status = c_int;
/// `fmi2OK` … `fmi2Pending`.
pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;
pub const FATAL: Status = 4;
pub const PENDING: Status = 5;
/// `fmi2ModelExchange`, `fmi2CoSimulation`.
pub const MODEL_EXCHANGE: c_int = 0;
pub const CO_SIMULATION: c_int = 1;
/// `fmi2StatusKind`.
pub const DO_STEP_STATUS: c_int = 0;
pub const PENDING_STATUS: c_int = 1;
pub const LAST_SUCCESSFUL_TIME: c_int = 2;
pub const TERMINATED: c_int = 3;

/// The variadic `fmi2CallbackLogger`.
pub type Logger = unsafe extern "C" fn(
    env: *mut c_void,
    instance: *const c_char,
    status: Status,
    category: *const c_char,
    message: *const c_char,
    ...
);

/// `fmi2CallbackFunctions`.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct Callbacks {
    pub logger: Option<Logger>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    pub component_environment: *mut c_void,
}

/// `fmi2EventInfo`, what `fmi2NewDiscreteStates` reports (every flag an `fmi2Boolean`).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct EventInfo {
    pub new_discrete_states_needed: c_int,
    pub terminate_simulation: c_int,
    pub nominals_of_continuous_states_changed: c_int,
    pub values_of_continuous_states_changed: c_int,
    pub next_event_time_defined: c_int,
    pub next_event_time: f64,
}

extern "C" {
    pub fn fmi2GetTypesPlatform() -> *const c_char;
    pub fn fmi2GetVersion() -> *const c_char;
    pub fn fmi2SetDebugLogging(
        c: Component,
        logging_on: c_int,
        n_categories: usize,
        categories: *const *const c_char,
    ) -> Status;
    pub fn fmi2Instantiate(
        instance_name: *const c_char,
        fmu_type: c_int,
        fmu_guid: *const c_char,
        fmu_resource_location: *const c_char,
        functions: *const Callbacks,
        visible: c_int,
        logging_on: c_int,
    ) -> Component;
    pub fn fmi2FreeInstance(c: Component);
    pub fn fmi2SetupExperiment(
        c: Component,
        tolerance_defined: c_int,
        tolerance: f64,
        start_time: f64,
        stop_time_defined: c_int,
        stop_time: f64,
    ) -> Status;
    pub fn fmi2EnterInitializationMode(c: Component) -> Status;
    pub fn fmi2ExitInitializationMode(c: Component) -> Status;
    pub fn fmi2Terminate(c: Component) -> Status;
    pub fn fmi2Reset(c: Component) -> Status;
    pub fn fmi2GetReal(c: Component, vr: *const u32, nvr: usize, value: *mut f64) -> Status;
    pub fn fmi2GetInteger(c: Component, vr: *const u32, nvr: usize, value: *mut c_int) -> Status;
    pub fn fmi2GetBoolean(c: Component, vr: *const u32, nvr: usize, value: *mut c_int) -> Status;
    pub fn fmi2GetString(
        c: Component,
        vr: *const u32,
        nvr: usize,
        value: *mut *const c_char,
    ) -> Status;
    pub fn fmi2SetReal(c: Component, vr: *const u32, nvr: usize, value: *const f64) -> Status;
    pub fn fmi2SetInteger(c: Component, vr: *const u32, nvr: usize, value: *const c_int) -> Status;
    pub fn fmi2SetBoolean(c: Component, vr: *const u32, nvr: usize, value: *const c_int) -> Status;
    pub fn fmi2SetString(
        c: Component,
        vr: *const u32,
        nvr: usize,
        value: *const *const c_char,
    ) -> Status;
    pub fn fmi2GetFMUstate(c: Component, state: *mut FmuState) -> Status;
    pub fn fmi2SetFMUstate(c: Component, state: FmuState) -> Status;
    pub fn fmi2FreeFMUstate(c: Component, state: *mut FmuState) -> Status;
    pub fn fmi2SerializedFMUstateSize(c: Component, state: FmuState, size: *mut usize) -> Status;
    pub fn fmi2SerializeFMUstate(
        c: Component,
        state: FmuState,
        bytes: *mut c_char,
        size: usize,
    ) -> Status;
    pub fn fmi2DeSerializeFMUstate(
        c: Component,
        bytes: *const c_char,
        size: usize,
        state: *mut FmuState,
    ) -> Status;
    pub fn fmi2GetDirectionalDerivative(
        c: Component,
        unknown: *const u32,
        n_unknown: usize,
        known: *const u32,
        n_known: usize,
        dv_known: *const f64,
        dv_unknown: *mut f64,
    ) -> Status;
    pub fn fmi2SetRealInputDerivatives(
        c: Component,
        vr: *const u32,
        nvr: usize,
        order: *const c_int,
        value: *const f64,
    ) -> Status;
    pub fn fmi2GetRealOutputDerivatives(
        c: Component,
        vr: *const u32,
        nvr: usize,
        order: *const c_int,
        value: *mut f64,
    ) -> Status;
    pub fn fmi2DoStep(c: Component, t: f64, h: f64, no_set_prior: c_int) -> Status;
    pub fn fmi2CancelStep(c: Component) -> Status;
    pub fn fmi2GetStatus(c: Component, kind: c_int, value: *mut Status) -> Status;
    pub fn fmi2GetRealStatus(c: Component, kind: c_int, value: *mut f64) -> Status;
    pub fn fmi2GetIntegerStatus(c: Component, kind: c_int, value: *mut c_int) -> Status;
    pub fn fmi2GetBooleanStatus(c: Component, kind: c_int, value: *mut c_int) -> Status;
    pub fn fmi2GetStringStatus(c: Component, kind: c_int, value: *mut *const c_char) -> Status;
    // Model Exchange
    pub fn fmi2EnterEventMode(c: Component) -> Status;
    pub fn fmi2NewDiscreteStates(c: Component, event_info: *mut EventInfo) -> Status;
    pub fn fmi2EnterContinuousTimeMode(c: Component) -> Status;
    pub fn fmi2CompletedIntegratorStep(
        c: Component,
        no_set_prior: c_int,
        enter_event_mode: *mut c_int,
        terminate_simulation: *mut c_int,
    ) -> Status;
    pub fn fmi2SetTime(c: Component, time: f64) -> Status;
    pub fn fmi2SetContinuousStates(c: Component, x: *const f64, nx: usize) -> Status;
    pub fn fmi2GetDerivatives(c: Component, derivatives: *mut f64, nx: usize) -> Status;
    pub fn fmi2GetEventIndicators(c: Component, indicators: *mut f64, ni: usize) -> Status;
    pub fn fmi2GetContinuousStates(c: Component, x: *mut f64, nx: usize) -> Status;
    pub fn fmi2GetNominalsOfContinuousStates(
        c: Component,
        x_nominal: *mut f64,
        nx: usize,
    ) -> Status;
}

// ---------------------------------------------------------------------------------------------
// Paths, the C compiler, the unpacked FMU

/// `target/<profile>/`, the directory of the library this test binary was built with.
pub fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    // target/<profile>/deps/<test>-<hash>
    exe.parent()
        .and_then(Path::parent)
        .expect("target/<profile>")
        .to_path_buf()
}

/// The cdylib `libsstruct.so` built alongside this test: cargo compiles every crate type of the
/// library before its integration tests, into `deps/` (the top-level copy is only refreshed by
/// `cargo build`, so it may be stale).
pub fn cdylib() -> PathBuf {
    let p = profile_dir().join("deps").join("libsstruct.so");
    assert!(p.is_file(), "{} not built", p.display());
    p
}

/// A private scratch directory for this test process (under cargo's `CARGO_TARGET_TMPDIR`);
/// those of earlier runs (processes no longer alive) are removed.
pub fn scratch(name: &str) -> PathBuf {
    let base = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let prefix = format!("robust-{name}-");
    if let Ok(entries) = std::fs::read_dir(&base) {
        for e in entries.flatten() {
            let file = e.file_name();
            let Some(pid) = file.to_str().and_then(|f| f.strip_prefix(&prefix)) else {
                continue;
            };
            let stale = pid.parse::<u32>().is_ok_and(|p| {
                p != std::process::id() && !Path::new(&format!("/proc/{p}")).exists()
            });
            if stale {
                let _ = std::fs::remove_dir_all(e.path());
            }
        }
    }
    let d = base.join(format!("{prefix}{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

/// The C compiler: `$CC` or `cc`.
pub fn cc() -> String {
    std::env::var("CC").unwrap_or_else(|_| "cc".to_string())
}

/// Compiles C `sources` (paths relative to the crate root) into `out` with `args`; panics with
/// the compiler's output on failure.
pub fn compile_c(sources: &[&str], out: &Path, args: &[&str]) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut cmd = Command::new(cc());
    cmd.args(["-std=c99", "-O1", "-g", "-Wall", "-Wextra", "-Werror"])
        .arg(format!("-I{}", root.join("tests/robust").display()));
    for s in sources {
        cmd.arg(root.join(s));
    }
    cmd.arg("-o").arg(out).args(args);
    let o = cmd.output().expect("run the C compiler");
    assert!(
        o.status.success(),
        "{:?} failed:\n{}{}",
        cmd,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// `path` as a `file:///` URI, percent-encoding everything but unreserved characters and `/`.
pub fn file_uri(path: &Path) -> String {
    let mut s = String::from("file://");
    for b in path.to_str().expect("UTF-8 path").bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            s.push(b as char);
        } else {
            s.push_str(&format!("%{b:02X}"));
        }
    }
    s
}

/// An unpacked FMU for `n` links in a fresh directory: `resources/sstruct.cfg` (the file the
/// binary reads at instantiation, as the packager writes it: with the GUID, build id and default
/// substep) and `binaries/linux64/sstruct.so` (a hard link to, or a copy of, the cdylib).
/// Returns the directory.
pub fn unpacked_fmu(name: &str, n: usize) -> PathBuf {
    let d = scratch(&format!("fmu-{name}-{n}"));
    std::fs::create_dir_all(d.join("resources")).unwrap();
    std::fs::create_dir_all(d.join("binaries/linux64")).unwrap();
    std::fs::write(
        d.join("resources")
            .join(sstruct::description::RESOURCE_FILE),
        sstruct::package::resource_cfg(&sstruct::description::Stamp::compute(n)),
    )
    .unwrap();
    let so = d.join("binaries/linux64/sstruct.so");
    if !so.exists() && std::fs::hard_link(cdylib(), &so).is_err() {
        std::fs::copy(cdylib(), &so).unwrap();
    }
    d
}

/// The resource URI of an unpacked FMU directory.
pub fn resource_uri(fmu_dir: &Path) -> CString {
    CString::new(file_uri(&fmu_dir.join("resources"))).unwrap()
}

/// The GUID the binary expects for `n` links.
pub fn guid(n: usize) -> CString {
    CString::new(sstruct::description::guid(n)).unwrap()
}

// ---------------------------------------------------------------------------------------------
// The C logger and its sink

/// Capacity of a sink's text (bytes), as in `logger.c`.
pub const SINK_TEXT: usize = 16384;
const SINK_MAGIC: std::ffi::c_ulong = 0x5ab5_ab5a;

/// Where `logger.c` appends one instance's messages (passed as `componentEnvironment`).
#[repr(C)]
pub struct Sink {
    magic: std::ffi::c_ulong,
    /// Messages received.
    pub count: std::ffi::c_ulong,
    /// Largest status seen.
    pub worst: c_int,
    pad: c_int,
    len: usize,
    text: [u8; SINK_TEXT],
}

impl Sink {
    /// An empty sink, boxed so that its address stays fixed while the FMU holds it.
    pub fn new() -> Box<Sink> {
        Box::new(Sink {
            magic: SINK_MAGIC,
            count: 0,
            worst: 0,
            pad: 0,
            len: 0,
            text: [0; SINK_TEXT],
        })
    }
    /// Everything logged since the last [`Sink::clear`].
    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.text[..self.len.min(SINK_TEXT)]).into_owned()
    }
    /// Forgets the messages received so far.
    pub fn clear(&mut self) {
        self.count = 0;
        self.worst = 0;
        self.len = 0;
        self.text[0] = 0;
    }
}

struct LoggerLib(usize);

/// The logger compiled from `tests/robust/logger.c` into a shared object and dlopened (once
/// per test process; the library stays loaded until exit).
pub fn c_logger() -> Logger {
    static LIB: OnceLock<LoggerLib> = OnceLock::new();
    let sym = LIB.get_or_init(|| {
        let so = scratch("logger").join("librobust_logger.so");
        compile_c(&["tests/robust/logger.c"], &so, &["-shared", "-fPIC"]);
        let path = CString::new(so.to_str().unwrap()).unwrap();
        // SAFETY: a plain C shared object with no initialisers; the name is a valid C string.
        unsafe {
            let h = libc::dlopen(path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL);
            assert!(!h.is_null(), "dlopen {}: {}", so.display(), dl_error());
            let f = libc::dlsym(h, c"robust_logger".as_ptr());
            assert!(!f.is_null(), "dlsym robust_logger: {}", dl_error());
            LoggerLib(f as usize)
        }
    });
    // SAFETY: the symbol is `robust_logger`, defined in logger.c with exactly this signature.
    unsafe { std::mem::transmute::<usize, Logger>(sym.0) }
}

fn dl_error() -> String {
    // SAFETY: dlerror returns NULL or a NUL-terminated string.
    unsafe {
        let e = libc::dlerror();
        if e.is_null() {
            "?".into()
        } else {
            CStr::from_ptr(e).to_string_lossy().into_owned()
        }
    }
}

/// Callbacks with the C logger writing into `sink`.
pub fn callbacks(sink: &mut Sink) -> Callbacks {
    Callbacks {
        logger: Some(c_logger()),
        allocate_memory: Some(libc_calloc),
        free_memory: Some(libc_free),
        step_finished: None,
        component_environment: sink as *mut Sink as *mut c_void,
    }
}

unsafe extern "C" fn libc_calloc(n: usize, size: usize) -> *mut c_void {
    libc::calloc(n, size)
}
unsafe extern "C" fn libc_free(p: *mut c_void) {
    libc::free(p)
}

// ---------------------------------------------------------------------------------------------
// One instance, for the tests that are not about the call sequence itself

/// An instance of the in-process FMU with its own log sink; freed on drop.
pub struct Fmu {
    /// The component (never NULL).
    pub c: Component,
    /// Its log.
    pub sink: Box<Sink>,
    /// Number of links.
    pub n: usize,
    _dir: PathBuf,
}

impl Fmu {
    /// Instantiates a Co-Simulation instance for `n` links (resources written for `n`).
    pub fn new(name: &str, n: usize) -> Fmu {
        let dir = unpacked_fmu(name, n);
        Fmu::in_dir(name, n, dir)
    }

    /// Instantiates a Model Exchange instance for `n` links (resources written for `n`).
    pub fn model_exchange(name: &str, n: usize) -> Fmu {
        Fmu::of_type(name, n, unpacked_fmu(name, n), MODEL_EXCHANGE)
    }

    /// Instantiates a Co-Simulation instance with the resources of `dir`.
    pub fn in_dir(name: &str, n: usize, dir: PathBuf) -> Fmu {
        Fmu::of_type(name, n, dir, CO_SIMULATION)
    }

    /// Instantiates interface `fmu_type` with the resources of `dir`.
    pub fn of_type(name: &str, n: usize, dir: PathBuf, fmu_type: c_int) -> Fmu {
        let mut sink = Sink::new();
        let cb = callbacks(&mut sink);
        let iname = CString::new(name).unwrap();
        // SAFETY: every pointer is valid for the call; the callbacks are copied by the FMU and
        // the sink outlives the instance (dropped after fmi2FreeInstance).
        let c = unsafe {
            fmi2Instantiate(
                iname.as_ptr(),
                fmu_type,
                guid(n).as_ptr(),
                resource_uri(&dir).as_ptr(),
                &cb,
                0,
                0,
            )
        };
        assert!(!c.is_null(), "fmi2Instantiate failed: {}", sink.text());
        Fmu {
            c,
            sink,
            n,
            _dir: dir,
        }
    }

    /// The variable table for this instance's `N`.
    pub fn table(&self) -> sstruct::variables::Table {
        sstruct::variables::Table::new(self.n)
    }

    /// The value reference of `name`.
    pub fn vr(&self, name: &str) -> u32 {
        self.table()
            .by_name(name)
            .unwrap_or_else(|e| panic!("{name}: {e}"))
            .vr
    }

    /// Log text since the last call of this method (then cleared).
    pub fn take_log(&mut self) -> String {
        let t = self.sink.text();
        self.sink.clear();
        t
    }

    /// setup (t = 0, no stop time), enter and exit initialisation; panics on failure.
    pub fn initialize(&mut self) {
        // SAFETY: c is a live instance.
        unsafe {
            assert_eq!(
                fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0),
                OK,
                "{}",
                self.take_log()
            );
            assert_eq!(
                fmi2EnterInitializationMode(self.c),
                OK,
                "{}",
                self.take_log()
            );
            assert_eq!(
                fmi2ExitInitializationMode(self.c),
                OK,
                "{}",
                self.take_log()
            );
        }
    }

    /// `fmi2SetReal` of one variable.
    pub fn set_real(&mut self, vr: u32, v: f64) -> Status {
        // SAFETY: one value reference, one value.
        unsafe { fmi2SetReal(self.c, &vr, 1, &v) }
    }

    /// `fmi2GetReal` of one variable.
    pub fn get_real(&mut self, vr: u32) -> (Status, f64) {
        let mut v = f64::NAN;
        // SAFETY: one value reference, one value.
        let s = unsafe { fmi2GetReal(self.c, &vr, 1, &mut v) };
        (s, v)
    }

    /// `fmi2GetReal` of several variables.
    pub fn get_reals(&mut self, vrs: &[u32]) -> (Status, Vec<f64>) {
        let mut v = vec![f64::NAN; vrs.len()];
        // SAFETY: arrays of equal length nvr.
        let s = unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        (s, v)
    }

    /// `fmi2DoStep(t, h, fmi2False)`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        // SAFETY: c is a live instance.
        unsafe { fmi2DoStep(self.c, t, h, 0) }
    }

    /// Value references of every Real variable.
    pub fn real_vrs(&self) -> Vec<u32> {
        self.table()
            .iter()
            .filter(|v| v.family.ty == sstruct::variables::VarType::Real)
            .map(|v| v.vr)
            .collect()
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: c is live and freed exactly once.
        unsafe { fmi2FreeInstance(self.c) }
    }
}

// ---------------------------------------------------------------------------------------------
// Valgrind

/// Whether `valgrind` runs here. In CI (`CI` set) its absence is a failure, not a skip: the
/// test script installs it.
pub fn valgrind_available() -> bool {
    let ok = Command::new("valgrind")
        .arg("--version")
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !ok && std::env::var_os("CI").is_some() {
        panic!("valgrind is not installed, but CI is set: scripts/test.sh installs it");
    }
    ok
}
