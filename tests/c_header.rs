//! The committed C header `include/sstruct.h` is exactly what cbindgen generates from
//! `src/capi/` now, and it exports the native API only (never the FMI functions, whose
//! prototypes belong to the official FMI headers).

use std::path::Path;

mod c_support;
use c_support::declarations;

const GENERATED: &str = include_str!(concat!(env!("OUT_DIR"), "/sstruct.h"));

fn committed() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("include/sstruct.h");
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

#[test]
fn cbindgen_succeeded() {
    assert!(
        !GENERATED.contains("#error"),
        "build.rs could not run cbindgen:\n{GENERATED}"
    );
}

#[test]
fn committed_header_is_up_to_date() {
    let committed = committed();
    if committed != GENERATED {
        let first = committed
            .lines()
            .zip(GENERATED.lines())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| committed.lines().count().min(GENERATED.lines().count()));
        panic!(
            "include/sstruct.h is out of date with src/capi/ (first difference at line {}):\n\
             committed: {:?}\ngenerated: {:?}\n\
             Regenerate it with `SSTRUCT_BLESS=1 cargo build` and commit the result.",
            first + 1,
            committed.lines().nth(first),
            GENERATED.lines().nth(first)
        );
    }
}

#[test]
fn header_declares_the_native_api_and_nothing_else() {
    let h = committed();
    for f in [
        "SstructModel *sstruct_new(size_t n_links);",
        "int sstruct_set(SstructModel *m, const char *name, double value);",
        "int sstruct_get(const SstructModel *m, const char *name, double *value);",
        "int sstruct_initialize(SstructModel *m);",
        "int sstruct_step(SstructModel *m, double dt);",
        "double sstruct_time(const SstructModel *m);",
        "const char *sstruct_last_error(const SstructModel *m);",
        "void sstruct_free(SstructModel *m);",
        "typedef struct SstructModel SstructModel;",
        "SSTRUCT_ERR_NULL = -1,",
        "#define SSTRUCT_H",
        "extern \"C\" {",
    ] {
        assert!(h.contains(f), "header lacks `{f}`");
    }
    assert!(
        !h.contains("fmi2"),
        "the FMI functions must not be declared in sstruct.h"
    );
    let declared = declarations(&h);
    assert!(declared.len() >= 20, "too few declarations: {declared:?}");
    for d in &declared {
        assert!(
            d.starts_with("sstruct_"),
            "sstruct.h declares a non-sstruct function {d}"
        );
    }
}
