//! Generates the C header of the native API, `$OUT_DIR/sstruct.h`, with cbindgen from
//! `src/capi/` and `cbindgen.toml`. `tests/c_header.rs` fails if the committed
//! `include/sstruct.h` differs; `SSTRUCT_BLESS=1 cargo build` refreshes it.
//!
//! Only `src/capi/` is parsed (not the whole crate): cheap, no `cargo metadata` call, and the
//! `fmi2*` functions of `src/fmi/` cannot leak into this header. A cbindgen failure never fails
//! the build (the Rust library is still good); it writes a header holding an `#error` with the
//! reason instead, which the header test and every C program then report.

use std::env;
use std::fs;
use std::path::{Path, PathBuf};

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=cbindgen.toml");
    println!("cargo:rerun-if-changed=src/capi");
    println!("cargo:rerun-if-env-changed=SSTRUCT_BLESS");

    let crate_dir = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let out_dir = PathBuf::from(env::var_os("OUT_DIR").expect("set by cargo"));
    let header = generate(&crate_dir).unwrap_or_else(|e| {
        println!("cargo:warning=cbindgen could not generate sstruct.h: {e}");
        let e = e.replace(['"', '\\', '\n'], " ");
        format!("#error \"cbindgen could not generate sstruct.h: {e}\"\n")
    });
    let out = out_dir.join("sstruct.h");
    if let Err(e) = fs::write(&out, &header) {
        println!("cargo:warning=cannot write {}: {e}", out.display());
    }
    if env::var_os("SSTRUCT_BLESS").is_some_and(|v| v == "1") {
        let committed = crate_dir.join("include").join("sstruct.h");
        match fs::create_dir_all(crate_dir.join("include"))
            .and_then(|()| fs::write(&committed, &header))
        {
            Ok(()) => println!("cargo:warning=SSTRUCT_BLESS: wrote {}", committed.display()),
            Err(e) => println!("cargo:warning=cannot write {}: {e}", committed.display()),
        }
    }
}

/// The header text, or why cbindgen failed.
fn generate(crate_dir: &Path) -> Result<String, String> {
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml"))?;
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(crate_dir.join("src").join("capi").join("mod.rs"))
        .generate()
        .map_err(|e| e.to_string())?;
    let mut text = Vec::new();
    bindings.write(&mut text);
    String::from_utf8(text).map_err(|e| e.to_string())
}
