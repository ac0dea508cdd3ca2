//! `cargo bench --bench instantiate`: the wall time of `fmi2Instantiate` + `fmi2FreeInstance`
//! for an unpacked FMU of N links (issue 12 item 4: ≤ 1 ms at N = 6, ≤ 20 ms at N = 10 000).
//!
//! The resources folder is written by the packager's own [`package::resource_cfg`], and the
//! GUID passed is the one of the model description the packager ships, so this is the call an
//! importer makes. Each size is timed over many repetitions; min and median are reported.

use sstruct::description;
use sstruct::fmi2::functions::{fmi2FreeInstance, fmi2Instantiate};
use sstruct::fmi2::types::{fmi2CallbackFunctions, fmi2CoSimulation, fmi2False};
use sstruct::package;
use std::ffi::CString;
use std::time::{Duration, Instant};

fn main() {
    let filter: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let wanted = |n: usize| filter.is_empty() || filter.iter().any(|f| *f == n.to_string());
    println!("fmi2Instantiate + fmi2FreeInstance, unpacked FMU, wall time");
    println!("{:>6} {:>5} | {:>10} {:>10}", "N", "reps", "min", "median");
    for n in [2usize, 6, 60, 600, 10_000] {
        if wanted(n) {
            bench(n);
        }
    }
}

fn bench(n: usize) {
    let dir = std::env::temp_dir().join(format!(
        "sstruct-bench-instantiate-{}-{n}",
        std::process::id()
    ));
    let res = dir.join("resources");
    std::fs::create_dir_all(&res).unwrap();
    let stamp = description::Stamp::compute(n);
    std::fs::write(
        res.join(description::RESOURCE_FILE),
        package::resource_cfg(&stamp),
    )
    .unwrap();
    let guid = CString::new(stamp.guid.clone()).unwrap();
    let uri = CString::new(format!("file://{}", res.display())).unwrap();
    let name = c"bench";
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    // ≈ 0.3 s of calls per size, at least 5
    let once = || {
        let t = Instant::now();
        // SAFETY: every pointer is a live NUL-terminated string or the callback struct above.
        let c = unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                uri.as_ptr(),
                &callbacks,
                fmi2False,
                fmi2False,
            )
        };
        assert!(!c.is_null(), "fmi2Instantiate refused N = {n}");
        // SAFETY: `c` was just made by fmi2Instantiate.
        unsafe { fmi2FreeInstance(c) };
        t.elapsed()
    };
    let first = once();
    let reps = ((0.3 / first.as_secs_f64()) as usize).clamp(5, 2001);
    let mut t: Vec<Duration> = (0..reps).map(|_| once()).collect();
    t.sort();
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!(
        "{:>6} {:>5} | {:>8.3}ms {:>8.3}ms",
        n,
        reps,
        ms(t[0]),
        ms(t[reps / 2])
    );
    let _ = std::fs::remove_dir_all(&dir);
}
