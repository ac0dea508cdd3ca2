//! Shared harness of the `fmi_*` tests: a real C-variadic logger (C source compiled with the
//! system compiler at test time and loaded with `dlopen`, because stable Rust cannot define a
//! variadic function), a temporary FMU `resources/` folder, and an instance driven through the
//! exported `fmi2*` functions with real C strings.

#![allow(dead_code)] // each test file uses a different part of the harness

use sstruct::description;
use sstruct::fmi2::functions::*;
use sstruct::fmi2::types::*;
use sstruct::variables::Table;
use std::ffi::{c_void, CStr, CString};
use std::os::raw::{c_char, c_int, c_ulong};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock};

/// The logger, as FMPy's native proxy does it: `vsnprintf(message, args)` into 2 KiB, then the
/// formatted text goes to a sink found through `componentEnvironment`; a wrong environment is
/// counted, not dereferenced blindly (it must carry the magic).
const LOGGER_C: &str = r#"
#include <stdarg.h>
#include <stdio.h>
typedef void (*sink_fn)(void *ctx, const char *name, int status, const char *category, const char *message);
typedef struct { unsigned long magic; sink_fn sink; void *ctx; } env_t;
static int wrong_env = 0;
int sstruct_test_wrong_env(void) { return wrong_env; }
void sstruct_test_logger(void *env, const char *name, int status, const char *category,
                         const char *message, ...) {
    char buf[2048];
    va_list args;
    va_start(args, message);
    vsnprintf(buf, sizeof buf, message, args);
    va_end(args);
    env_t *e = (env_t *)env;
    if (e == 0 || e->magic != 0x5353545255435445UL) { wrong_env++; return; }
    e->sink(e->ctx, name, status, category, buf);
}
"#;

const ENV_MAGIC: c_ulong = 0x5353_5452_5543_5445;

type Sink = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

#[repr(C)]
struct Env {
    magic: c_ulong,
    sink: Sink,
    ctx: *mut c_void,
}

/// One logged message, as the C logger formatted it.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// `instanceName` passed by the FMU.
    pub name: String,
    /// Status.
    pub status: fmi2Status,
    /// Category.
    pub category: String,
    /// The text after `vsnprintf`.
    pub message: String,
}

/// Where the sink writes.
#[derive(Default)]
pub struct Logbook(Mutex<Vec<Entry>>);

impl Logbook {
    /// Every message so far.
    pub fn entries(&self) -> Vec<Entry> {
        self.0.lock().unwrap().clone()
    }
    /// Forgets every message.
    pub fn clear(&self) {
        self.0.lock().unwrap().clear();
    }
    /// The last message, which must exist.
    pub fn last(&self) -> Entry {
        self.entries()
            .last()
            .cloned()
            .expect("a message was logged")
    }
}

unsafe extern "C" fn sink(
    ctx: *mut c_void,
    name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let s = |p: *const c_char| CStr::from_ptr(p).to_string_lossy().into_owned();
    let book = &*(ctx as *const Logbook);
    book.0.lock().unwrap().push(Entry {
        name: s(name),
        status,
        category: s(category),
        message: s(message),
    });
}

struct CLogger {
    logger: fmi2CallbackLogger,
    wrong_env: unsafe extern "C" fn() -> c_int,
}

fn c_logger() -> &'static CLogger {
    static LIB: OnceLock<CLogger> = OnceLock::new();
    LIB.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("sstruct-fmi-logger-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let src = dir.join("logger.c");
        let lib = dir.join("liblogger.so");
        std::fs::write(&src, LOGGER_C).unwrap();
        let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
        let st = std::process::Command::new(&cc)
            .args(["-shared", "-fPIC", "-O1", "-o"])
            .arg(&lib)
            .arg(&src)
            .status()
            .unwrap_or_else(|e| panic!("cannot run the C compiler {cc}: {e}"));
        assert!(st.success(), "compiling the test logger failed");
        let path = CString::new(lib.to_str().unwrap()).unwrap();
        unsafe {
            let h = libc::dlopen(path.as_ptr(), libc::RTLD_NOW);
            assert!(!h.is_null(), "dlopen of the test logger failed");
            let f = libc::dlsym(h, c"sstruct_test_logger".as_ptr());
            let w = libc::dlsym(h, c"sstruct_test_wrong_env".as_ptr());
            assert!(!f.is_null() && !w.is_null());
            let _ = std::fs::remove_dir_all(&dir);
            CLogger {
                logger: Some(std::mem::transmute::<
                    *mut c_void,
                    unsafe extern "C" fn(
                        fmi2ComponentEnvironment,
                        fmi2String,
                        fmi2Status,
                        fmi2String,
                        fmi2String,
                        ...
                    ),
                >(f)),
                wrong_env: std::mem::transmute::<*mut c_void, unsafe extern "C" fn() -> c_int>(w),
            }
        }
    })
}

/// How many log calls came with a `componentEnvironment` that was not the one given.
pub fn wrong_env_calls() -> c_int {
    unsafe { (c_logger().wrong_env)() }
}

/// A temporary FMU folder with `resources/sstruct.cfg`, removed on drop.
pub struct Resources {
    /// The FMU folder.
    pub root: PathBuf,
}

impl Resources {
    /// A folder whose `resources/sstruct.cfg` holds `text`; the folder name has a space and a
    /// non-ASCII letter, so the URI needs percent-encoding.
    pub fn with_config(text: &str) -> Resources {
        static COUNT: AtomicUsize = AtomicUsize::new(0);
        let k = COUNT.fetch_add(1, Ordering::Relaxed);
        let root = std::env::temp_dir().join(format!("sstruct fmi-é-{}-{k}", std::process::id()));
        std::fs::create_dir_all(root.join("resources")).unwrap();
        std::fs::write(
            root.join("resources").join(description::RESOURCE_FILE),
            text,
        )
        .unwrap();
        Resources { root }
    }
    /// A folder for `n` links.
    pub fn links(n: usize) -> Resources {
        Resources::with_config(&format!("links = {n}\n"))
    }
    /// A folder as the packager writes it for `stamp`.
    pub fn stamped(stamp: &sstruct::description::Stamp) -> Resources {
        Resources::with_config(&sstruct::package::resource_cfg(stamp))
    }
    /// `file:///…/resources`, percent-encoded as `pathlib.Path.as_uri()` writes it.
    pub fn uri(&self) -> String {
        let path = self.root.join("resources");
        let mut s = String::from("file://");
        for b in path.to_str().unwrap().bytes() {
            if b.is_ascii_alphanumeric() || b"/-_.~".contains(&b) {
                s.push(b as char);
            } else {
                s.push_str(&format!("%{b:02X}"));
            }
        }
        s
    }
}

impl Drop for Resources {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.root);
    }
}

/// The callbacks and logbook of one importer; must outlive its instances.
pub struct Importer {
    env: Box<Env>,
    /// Messages received.
    pub book: Box<Logbook>,
    /// The struct passed to `fmi2Instantiate`.
    pub callbacks: fmi2CallbackFunctions,
}

impl Importer {
    /// An importer with the C logger (or a NULL logger).
    pub fn new(with_logger: bool) -> Importer {
        let book = Box::new(Logbook::default());
        let mut env = Box::new(Env {
            magic: ENV_MAGIC,
            sink,
            ctx: &*book as *const Logbook as *mut c_void,
        });
        let callbacks = fmi2CallbackFunctions {
            logger: if with_logger { c_logger().logger } else { None },
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: &mut *env as *mut Env as *mut c_void,
        };
        Importer {
            env,
            book,
            callbacks,
        }
    }

    /// `fmi2Instantiate` for Co-Simulation with these callbacks (the struct is a temporary
    /// copy, dropped after the call, as FMIRS does).
    pub fn instantiate(
        &self,
        name: &str,
        guid: &str,
        uri: Option<&str>,
        logging_on: bool,
    ) -> fmi2Component {
        self.instantiate_as(fmi2CoSimulation, name, guid, uri, logging_on)
    }

    /// `fmi2Instantiate` for the interface `fmu_type` (see [`Importer::instantiate`]).
    pub fn instantiate_as(
        &self,
        fmu_type: fmi2Type,
        name: &str,
        guid: &str,
        uri: Option<&str>,
        logging_on: bool,
    ) -> fmi2Component {
        let name = CString::new(name).unwrap();
        let guid = CString::new(guid).unwrap();
        let uri = uri.map(|u| CString::new(u).unwrap());
        let callbacks = Box::new(self.callbacks);
        let c = unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                fmu_type,
                guid.as_ptr(),
                uri.as_ref().map_or(std::ptr::null(), |u| u.as_ptr()),
                &*callbacks,
                fmi2False,
                c_int::from(logging_on),
            )
        };
        drop(callbacks);
        c
    }
}

/// A live instance of an FMU for `n` links, freed on drop.
pub struct Fmu {
    /// The instance.
    pub c: fmi2Component,
    /// Its table, for value references by name.
    pub table: Table,
    /// Structure size.
    pub n: usize,
    /// The importer (logger, environment).
    pub imp: Importer,
    _res: Resources,
}

impl Fmu {
    /// A fresh instance for `n` links (named `beam`), call logging off.
    pub fn new(n: usize) -> Fmu {
        Fmu::with_logging(n, false)
    }

    /// A fresh instance with debug logging `on`.
    pub fn with_logging(n: usize, on: bool) -> Fmu {
        Fmu::with_resources(n, Resources::links(n), &description::guid(n), on)
    }

    /// A fresh instance for `n` links from the resources `res`, given the GUID `guid`.
    pub fn with_resources(n: usize, res: Resources, guid: &str, on: bool) -> Fmu {
        Fmu::of_type(fmi2CoSimulation, n, res, guid, on)
    }

    /// A fresh Model Exchange instance for `n` links (named `beam`), call logging off.
    pub fn model_exchange(n: usize) -> Fmu {
        Fmu::of_type(
            fmi2ModelExchange,
            n,
            Resources::links(n),
            &description::guid(n),
            false,
        )
    }

    /// A fresh instance of interface `fmu_type` from the resources `res`.
    pub fn of_type(fmu_type: fmi2Type, n: usize, res: Resources, guid: &str, on: bool) -> Fmu {
        let imp = Importer::new(true);
        let c = imp.instantiate_as(fmu_type, "beam", guid, Some(&res.uri()), on);
        assert!(
            !c.is_null(),
            "fmi2Instantiate failed: {:?}",
            imp.book.entries()
        );
        Fmu {
            c,
            table: Table::new(n),
            n,
            imp,
            _res: res,
        }
    }

    /// Messages received by this instance's importer.
    pub fn log(&self) -> Vec<Entry> {
        self.imp.book.entries()
    }

    /// The last message.
    pub fn last(&self) -> Entry {
        self.imp.book.last()
    }

    /// Value reference of `name`.
    pub fn vr(&self, name: &str) -> fmi2ValueReference {
        self.table.by_name(name).unwrap().vr
    }

    /// `fmi2SetReal` of one variable.
    pub fn set_real(&self, name: &str, v: f64) -> fmi2Status {
        let vr = [self.vr(name)];
        unsafe { fmi2SetReal(self.c, vr.as_ptr(), 1, [v].as_ptr()) }
    }

    /// `fmi2SetBoolean` of one variable.
    pub fn set_bool(&self, name: &str, v: bool) -> fmi2Status {
        let vr = [self.vr(name)];
        unsafe { fmi2SetBoolean(self.c, vr.as_ptr(), 1, [c_int::from(v)].as_ptr()) }
    }

    /// `fmi2GetReal` of one variable, which must succeed.
    pub fn real(&self, name: &str) -> f64 {
        let (st, v) = self.get_real(name);
        assert_eq!(st, fmi2OK, "fmi2GetReal({name}): {:?}", self.log().last());
        v
    }

    /// `fmi2GetReal` of one variable.
    pub fn get_real(&self, name: &str) -> (fmi2Status, f64) {
        let vr = [self.vr(name)];
        let mut v = [f64::NAN];
        let st = unsafe { fmi2GetReal(self.c, vr.as_ptr(), 1, v.as_mut_ptr()) };
        (st, v[0])
    }

    /// `fmi2GetReal` of every Real variable, in value-reference order.
    pub fn all_reals(&self) -> Vec<f64> {
        let vrs: Vec<u32> = self
            .table
            .iter()
            .filter(|v| v.family.ty == sstruct::variables::VarType::Real)
            .map(|v| v.vr)
            .collect();
        let mut out = vec![f64::NAN; vrs.len()];
        let st = unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        assert_eq!(st, fmi2OK, "{:?}", self.log().last());
        out
    }

    /// `fmi2SetupExperiment(start, stop)`, enter and exit initialisation, each asserted OK.
    pub fn init(&self, start: f64, stop: Option<f64>) {
        unsafe {
            let st = fmi2SetupExperiment(
                self.c,
                fmi2False,
                0.0,
                start,
                c_int::from(stop.is_some()),
                stop.unwrap_or(0.0),
            );
            assert_eq!(st, fmi2OK);
            assert_eq!(fmi2EnterInitializationMode(self.c), fmi2OK);
            let st = fmi2ExitInitializationMode(self.c);
            assert_eq!(st, fmi2OK, "{:?}", self.log());
        }
    }

    /// `fmi2DoStep(t, h)`.
    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, fmi2True) }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

/// Bit patterns of a vector of reals, for bit-for-bit comparisons.
pub fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}
