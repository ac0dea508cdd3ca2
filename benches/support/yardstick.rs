//! The C yardstick `benches/c/yardstick.c` behind a safe wrapper: built with `gcc -O2 -lm`,
//! loaded with `dlopen`. Shared by `benches/rk4.rs` and `tests/model_yardstick.rs`.

use sstruct::{Loads, Params};
use std::ffi::{c_char, c_int, c_long, c_void, CString};
use std::path::PathBuf;
use std::process::Command;

type YsNew =
    unsafe extern "C" fn(c_int, *const f64, *const f64, *const f64, *const f64) -> *mut c_void;
type YsFree = unsafe extern "C" fn(*mut c_void);
type YsSteps = unsafe extern "C" fn(*mut c_void, *mut f64, c_long, f64, f64, f64) -> c_long;

/// The C yardstick, compiled and loaded.
pub struct Yardstick {
    new: YsNew,
    free: YsFree,
    steps: YsSteps,
}

impl Yardstick {
    /// Compiles `benches/c/yardstick.c` with `gcc -O2 -lm` into a shared library and loads it;
    /// `None` if there is no `gcc`.
    pub fn build() -> Option<Yardstick> {
        let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("benches/c/yardstick.c");
        let lib = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("libyardstick.so");
        let status = Command::new("gcc")
            .args(["-O2", "-shared", "-fPIC", "-o"])
            .arg(&lib)
            .arg(&src)
            .arg("-lm")
            .status()
            .ok()?;
        assert!(status.success(), "gcc failed on {}", src.display());
        let path = CString::new(lib.to_str().unwrap()).unwrap();
        // SAFETY: a freshly built shared library of our own; the symbols have the C signatures
        // declared above (see yardstick.c) and the handle is never closed.
        unsafe {
            let handle = libc::dlopen(path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL);
            assert!(!handle.is_null(), "dlopen {}", lib.display());
            let sym = |name: &str| {
                let c = CString::new(name).unwrap();
                let p = libc::dlsym(handle, c.as_ptr() as *const c_char);
                assert!(!p.is_null(), "missing symbol {name}");
                p
            };
            Some(Yardstick {
                new: std::mem::transmute::<*mut c_void, YsNew>(sym("ys_new")),
                free: std::mem::transmute::<*mut c_void, YsFree>(sym("ys_free")),
                steps: std::mem::transmute::<*mut c_void, YsSteps>(sym("ys_steps")),
            })
        }
    }

    /// A C chain for `p` (freed on drop).
    pub fn chain(&self, p: &Params) -> CChain<'_> {
        let s = [
            p.l,
            p.m,
            p.j,
            p.c0,
            p.g,
            p.k_gnd_l,
            p.k_gnd_r,
            f64::from(u8::from(p.impactor)),
            p.m_d,
            p.k_d,
            p.c_d,
            p.l_d,
        ];
        // SAFETY: the arrays outlive the call; ys_new copies what it keeps.
        let raw = unsafe {
            (self.new)(
                p.n as c_int,
                s.as_ptr(),
                p.m0.as_ptr(),
                p.k.as_ptr(),
                p.f.as_ptr(),
            )
        };
        assert!(!raw.is_null());
        CChain { ys: self, raw }
    }
}

/// One C chain (`ys_chain`), freed on drop.
pub struct CChain<'a> {
    ys: &'a Yardstick,
    raw: *mut c_void,
}

impl CChain<'_> {
    /// `steps` RK4 steps in place; returns the steps done.
    pub fn steps(&self, x: &mut [f64], steps: usize, h: f64, loads: Loads) -> usize {
        // SAFETY: x has the chain's state dimension (checked by the caller's layout).
        unsafe {
            (self.ys.steps)(
                self.raw,
                x.as_mut_ptr(),
                steps as c_long,
                h,
                loads.t_r,
                loads.m_r,
            ) as usize
        }
    }
}

impl Drop for CChain<'_> {
    fn drop(&mut self) {
        // SAFETY: raw came from ys_new and is freed once.
        unsafe { (self.ys.free)(self.raw) }
    }
}
