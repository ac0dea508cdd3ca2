//! Generates, with cbindgen, two C headers into `$OUT_DIR`:
//!
//! - `sstruct.h`, the native API, from `src/capi/` and `cbindgen.toml`. `tests/c_header.rs`
//!   fails if the committed `include/sstruct.h` differs; `SSTRUCT_BLESS=1 cargo build`
//!   refreshes it.
//! - `sstruct_fmi3_rust.h`, the same for the `fmi3*` functions of `src/fmi3/`, for
//!   `examples/c/fmi3_signatures.c` (its enumerations `fmi3Status`, `fmi3DependencyKind`,
//!   `fmi3IntervalQualifier` keep their official names, like FMI 2.0's).
//! - `sstruct_fmi2_rust.h`, the `fmi2*` functions of `src/fmi2/` as Rust declares them, for the
//!   FMI conformance check `examples/c/fmi_signatures.c` only (never installed: importers use
//!   the official FMI headers). Its types carry a `rust_` prefix so that they can sit beside the
//!   official ones and be compared with them; the three FMI enumerations, which Rust declares
//!   as `c_int` (a C caller may pass any int), keep their official names, so that the
//!   prototypes can be compared with the official ones; their values and size are compared by
//!   the C file.
//!
//! Only `src/capi/` is parsed (not the whole crate): cheap, no `cargo metadata` call, and the
//! `fmi2*` functions of `src/fmi2/` cannot leak into this header. A cbindgen failure never fails
//! the build (the Rust library is still good); it writes a header holding an `#error` with the
//! reason instead, which the header test and every C program then report.

use std::env;
use std::fs;
use std::path::{Path, PathBuf};

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=cbindgen.toml");
    println!("cargo:rerun-if-changed=src/capi");
    println!("cargo:rerun-if-changed=src/fmi");
    println!("cargo:rerun-if-changed=src/fmi2");
    println!("cargo:rerun-if-changed=src/fmi3");
    println!("cargo:rerun-if-env-changed=SSTRUCT_BLESS");

    let crate_dir = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let out_dir = PathBuf::from(env::var_os("OUT_DIR").expect("set by cargo"));
    let header = generate(&crate_dir).unwrap_or_else(|e| {
        println!("cargo:warning=cbindgen could not generate sstruct.h: {e}");
        let e = e.replace(['"', '\\', '\n'], " ");
        format!("#error \"cbindgen could not generate sstruct.h: {e}\"\n")
    });
    write(&out_dir.join("sstruct.h"), &header);
    let fmi = generate_fmi(&crate_dir).unwrap_or_else(|e| {
        println!("cargo:warning=cbindgen could not read the fmi2* functions: {e}");
        let e = e.replace(['"', '\\', '\n'], " ");
        format!("#error \"cbindgen could not read the fmi2* functions of src/fmi2/: {e}\"\n")
    });
    write(&out_dir.join("sstruct_fmi2_rust.h"), &fmi);
    let fmi3 = generate_fmi3(&crate_dir).unwrap_or_else(|e| {
        println!("cargo:warning=cbindgen could not read the fmi3* functions: {e}");
        let e = e.replace(['"', '\\', '\n'], " ");
        format!("#error \"cbindgen could not read the fmi3* functions of src/fmi3/: {e}\"\n")
    });
    write(&out_dir.join("sstruct_fmi3_rust.h"), &fmi3);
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

fn write(path: &Path, text: &str) {
    if let Err(e) = fs::write(path, text) {
        println!("cargo:warning=cannot write {}: {e}", path.display());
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

/// The Rust declarations of the `fmi2*` functions and their types (see the module doc).
fn generate_fmi(crate_dir: &Path) -> Result<String, String> {
    use cbindgen::{Config, ItemType, Language, Style};
    let src = crate_dir.join("src").join("fmi2").join("mod.rs");
    let config = |items: Vec<ItemType>| {
        let mut c = Config {
            language: Language::C,
            no_includes: true,
            usize_is_size_t: true,
            style: Style::Type,
            documentation: false,
            ..Config::default()
        };
        c.export.item_types = items;
        c.export.prefix = Some("rust_".to_string());
        c.export.renaming_overrides_prefixing = true;
        for official in ["fmi2Status", "fmi2Type", "fmi2StatusKind"] {
            c.export.rename.insert(official.into(), official.into());
            c.export.exclude.push(official.into());
        }
        c
    };
    // first the types (prefixed), then the functions
    let types = config(vec![
        ItemType::Typedefs,
        ItemType::Structs,
        ItemType::Constants,
    ]);
    let mut functions = config(vec![ItemType::Functions]);
    // the functions take the official structs (the prefixed ones are compared with them member
    // by member)
    for official in ["fmi2CallbackFunctions", "fmi2EventInfo"] {
        functions
            .export
            .rename
            .insert(official.into(), official.into());
    }
    let mut text = Vec::new();
    text.extend_from_slice(
        b"/* Generated by build.rs (cbindgen) from src/fmi2/: the fmi2* functions as Rust declares\n \
          * them, for examples/c/fmi_signatures.c. Include after the official fmi2Functions.h. */\n\
          #ifndef SSTRUCT_FMI2_RUST_H\n#define SSTRUCT_FMI2_RUST_H\n#include <stddef.h>\n\n",
    );
    for c in [types, functions] {
        cbindgen::Builder::new()
            .with_config(c)
            .with_src(&src)
            .generate()
            .map_err(|e| e.to_string())?
            .write(&mut text);
    }
    text.extend_from_slice(b"\n#endif /* SSTRUCT_FMI2_RUST_H */\n");
    String::from_utf8(text).map_err(|e| e.to_string())
}

/// The Rust declarations of the `fmi3*` functions and their types, as [`generate_fmi`] does for
/// FMI 2.0.
fn generate_fmi3(crate_dir: &Path) -> Result<String, String> {
    use cbindgen::{Config, ItemType, Language, Style};
    let src = crate_dir.join("src").join("fmi3").join("mod.rs");
    let config = |items: Vec<ItemType>| {
        let mut c = Config {
            language: Language::C,
            no_includes: true,
            usize_is_size_t: true,
            style: Style::Type,
            documentation: false,
            ..Config::default()
        };
        c.export.item_types = items;
        c.export.prefix = Some("rust_".to_string());
        c.export.renaming_overrides_prefixing = true;
        for official in ["fmi3Status", "fmi3DependencyKind", "fmi3IntervalQualifier"] {
            c.export.rename.insert(official.into(), official.into());
            c.export.exclude.push(official.into());
        }
        c
    };
    let types = config(vec![ItemType::Typedefs, ItemType::Constants]);
    let functions = config(vec![ItemType::Functions]);
    let mut text = Vec::new();
    text.extend_from_slice(
        b"/* Generated by build.rs (cbindgen) from src/fmi3/: the fmi3* functions as Rust declares\n \
          * them, for examples/c/fmi3_signatures.c. Include after the official fmi3Functions.h. */\n\
          #ifndef SSTRUCT_FMI3_RUST_H\n#define SSTRUCT_FMI3_RUST_H\n#include <stdbool.h>\n\
          #include <stddef.h>\n#include <stdint.h>\n\n",
    );
    for c in [types, functions] {
        cbindgen::Builder::new()
            .with_config(c)
            .with_src(&src)
            .generate()
            .map_err(|e| e.to_string())?
            .write(&mut text);
    }
    text.extend_from_slice(b"\n#endif /* SSTRUCT_FMI3_RUST_H */\n");
    String::from_utf8(text).map_err(|e| e.to_string())
}
