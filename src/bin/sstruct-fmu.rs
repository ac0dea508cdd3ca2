//! `sstruct-fmu`: packages the FMI 2.0 FMU (Co-Simulation and Model Exchange) of the preloaded beam.
//!
//! ```text
//! cargo run --release --bin sstruct-fmu -- [--links N] [--out PATH] [--platforms LIST] [--lib [PLATFORM=]PATH]
//! cargo run --bin sstruct-fmu -- --xml [--links N] [--out PATH]
//! cargo run --release --bin sstruct-fmu -- --stats [--links N]
//! cargo run --release --bin sstruct-fmu -- --fmi 3 [--xml] [--out PATH] [--platforms LIST] [--lib [PLATFORM=]PATH]
//! ```
//!
//! Paths: the default output `fmu/sstruct.fmu` is anchored at the crate root (the
//! `CARGO_MANIFEST_DIR` this binary was compiled in), so it lands in the same place whatever the
//! current directory; a path given with `--out` or `--lib` is taken as given (relative to the
//! current directory, as for any command). Each platform's library is built by this command
//! from the crate at `CARGO_MANIFEST_DIR` with the stripped profile `fmu`
//! ([`sstruct::package::platform::Toolchain::build`]; cargo skips it when it is up to date),
//! unless `--lib` gives it.

use sstruct::description::{self, MAX_FMU_LINKS, MIN_FMU_LINKS};
use sstruct::package::platform::{Platform, Toolchain};
use sstruct::package::{self, BinaryInfo};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Links of the default FMU (the paper's prototype).
const DEFAULT_LINKS: u64 = 6;

const USAGE: &str = "\
usage: sstruct-fmu [--links N] [--out PATH] [--platforms LIST] [--lib [PLATFORM=]PATH]...
       sstruct-fmu --xml [--links N] [--out PATH]
       sstruct-fmu --stats [--links N]
       sstruct-fmu --fmi 3 [--xml] [--out PATH] [--platforms LIST] [--lib [PLATFORM=]PATH]...

Writes the FMI 2.0 FMU (Co-Simulation and Model Exchange) of the preloaded
N-link S-structure, or with --fmi 3 the FMI 3.0 one, whose N the importer
sets in Configuration Mode.
  --links N   number of links, 2 <= N <= 10000 (default 6)
  --out PATH  output file (default: fmu/sstruct.fmu in the crate root;
              with --xml: standard output)
  --platforms LIST
              comma-separated platforms to ship (default linux64,win64); each
              binary is built with cargo's stripped profile `fmu` (linux64:
              cargo zigbuild against glibc 2.17; win64: MinGW-w64), and a
              missing toolchain is an error naming it
              (scripts/setup-toolchains.sh installs them)
  --lib [PLATFORM=]PATH
              ship this library for PLATFORM (default linux64) instead of
              building it; PLATFORM must be among --platforms; repeatable
  --xml       write only modelDescription.xml (regenerate the committed copy with
              `cargo run --bin sstruct-fmu -- --xml --out modelDescription/modelDescription.xml`)
  --stats     print the description's size and the time guid(N) takes (computed
              once here and recorded in resources/sstruct.cfg), best of 5 runs
  --fmi 2|3   the FMI version (default 2). With 3: one FMU for every N (no --links),
              default output fmu/sstruct-fmi3.fmu, default platforms
              x86_64-linux,x86_64-windows,aarch64-linux (aarch64: Debian's
              gcc-aarch64-linux-gnu)
  -h, --help  this text";

struct Args {
    fmi: u8,
    platforms_given: bool,
    links: u64,
    out: Option<PathBuf>,
    platforms: Vec<Platform>,
    libs: Vec<(Platform, PathBuf)>,
    xml: bool,
    stats: bool,
}

fn parse_args() -> Result<Option<Args>, String> {
    let mut args = Args {
        fmi: 2,
        platforms_given: false,
        links: DEFAULT_LINKS,
        out: None,
        platforms: Platform::FMI2_DEFAULT.to_vec(),
        libs: Vec::new(),
        xml: false,
        stats: false,
    };
    let mut it = std::env::args_os().skip(1);
    while let Some(a) = it.next() {
        let a = a
            .into_string()
            .map_err(|a| format!("argument {a:?} is not UTF-8"))?;
        let mut value = |flag: &str| {
            it.next()
                .ok_or_else(|| format!("{flag} needs a value"))
                .map(PathBuf::from)
        };
        match a.as_str() {
            "-h" | "--help" => return Ok(None),
            "--xml" => args.xml = true,
            "--stats" => args.stats = true,
            "--out" => args.out = Some(value("--out")?),
            "--fmi" => {
                let v = value("--fmi")?;
                args.fmi = match v.to_string_lossy().trim() {
                    "2" | "2.0" => 2,
                    "3" | "3.0" => 3,
                    other => return Err(format!("--fmi {other}: expected 2 or 3")),
                };
            }
            "--platforms" => {
                args.platforms_given = true;
                let v = value("--platforms")?;
                args.platforms = Platform::parse_list(&v.to_string_lossy())
                    .map_err(|e| format!("--platforms: {e}"))?;
            }
            "--lib" => {
                let v = value("--lib")?;
                let v = v.to_string_lossy();
                // PLATFORM=PATH, where PLATFORM is a known name; anything else is a path
                let (platform, path) = match v.split_once('=') {
                    Some((p, path)) if Platform::parse(p).is_ok() => {
                        (Platform::parse(p)?, PathBuf::from(path))
                    }
                    _ => (Platform::X86_64Linux, PathBuf::from(v.as_ref())),
                };
                if args.libs.iter().any(|(p, _)| *p == platform) {
                    return Err(format!("--lib: {platform} is given twice"));
                }
                args.libs.push((platform, path));
            }
            "--links" => {
                let v = value("--links")?;
                let v = v.to_string_lossy();
                // parse as u64 so that absurd sizes are refused by the range check, not by
                // an overflow or an allocation
                args.links = v.trim().parse::<u64>().map_err(|_| {
                    format!(
                        "--links {v}: expected a whole number of links, \
                         {MIN_FMU_LINKS} <= N <= {MAX_FMU_LINKS}"
                    )
                })?;
            }
            other => return Err(format!("unknown argument '{other}'")),
        }
    }
    Ok(Some(args))
}

fn default_out() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fmu/sstruct.fmu")
}

/// `linux64,win64`.
fn names(platforms: &[Platform]) -> String {
    platforms
        .iter()
        .map(|p| p.name())
        .collect::<Vec<_>>()
        .join(",")
}

/// The libraries to ship, one per platform of `args`: given by `--lib`, else built.
fn libraries(args: &Args) -> Result<Vec<(Platform, PathBuf)>, String> {
    if let Some((p, _)) = args.libs.iter().find(|(p, _)| !args.platforms.contains(p)) {
        return Err(format!(
            "--lib {p}=...: {p} is not among --platforms {}",
            names(&args.platforms)
        ));
    }
    let toolchain = Toolchain::new(Path::new(env!("CARGO_MANIFEST_DIR")));
    let mut libs = Vec::with_capacity(args.platforms.len());
    for &platform in &args.platforms {
        let lib = match args.libs.iter().find(|(p, _)| *p == platform) {
            Some((_, l)) => l.clone(),
            None => {
                eprintln!("sstruct-fmu: building the {platform} binary");
                toolchain.build(platform).map_err(|e| e.to_string())?
            }
        };
        if !lib.is_file() {
            return Err(format!(
                "{platform} library {} not found (build it with scripts/setup-toolchains.sh \
                 and sstruct-fmu without --lib, or pass --lib {platform}=PATH)",
                lib.display()
            ));
        }
        libs.push((platform, lib));
    }
    Ok(libs)
}

/// `--xml`: writes a model description to `out`, or to standard output without one.
fn write_xml(xml: &str, out: Option<&std::path::Path>) -> Result<(), String> {
    match out {
        Some(path) => {
            std::fs::write(path, xml).map_err(|e| format!("cannot write {}: {e}", path.display()))
        }
        None => {
            use std::io::Write;
            std::io::stdout()
                .write_all(xml.as_bytes())
                .map_err(|e| format!("cannot write to standard output: {e}"))
        }
    }
}

/// `--fmi 3`: the FMI 3.0 description or FMU.
fn run_fmi3(mut args: Args) -> Result<(), String> {
    if args.xml {
        let xml = sstruct::description3::model_description();
        return write_xml(&xml, args.out.as_deref());
    }
    if !args.platforms_given {
        args.platforms = Platform::ALL.to_vec();
    }
    let libs = libraries(&args)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fmu/sstruct-fmi3.fmu"));
    let refs: Vec<(Platform, &Path)> = libs.iter().map(|(p, l)| (*p, l.as_path())).collect();
    let s = sstruct::package::fmi3::write_fmu3(&refs, &out).map_err(|e| e.to_string())?;
    println!(
        "wrote {} ({} bytes): FMI 3.0, instantiationToken {}, modelDescription.xml {} bytes",
        out.display(),
        s.fmu_bytes,
        s.token,
        s.description_bytes,
    );
    print_binaries(&s.binaries, &libs);
    Ok(())
}

/// One line per shipped binary: entry, size, source, what it needs.
fn print_binaries(binaries: &[(Platform, String, BinaryInfo)], libs: &[(Platform, PathBuf)]) {
    for ((platform, entry, info), (_, lib)) in binaries.iter().zip(libs) {
        let floor = match info {
            BinaryInfo::Elf(d) => d
                .min_glibc()
                .map_or("no glibc version".to_string(), |(a, b)| {
                    format!("glibc >= {a}.{b}")
                }),
            BinaryInfo::Pe { .. } => "Windows 10 or newer".to_string(),
        };
        println!(
            "  {entry} ({platform}, {} bytes) from {}: needs {}; {floor}",
            std::fs::metadata(lib).map_or(0, |m| m.len()),
            lib.display(),
            info.libraries().join(", ")
        );
    }
}

fn run(args: Args) -> Result<(), String> {
    if args.fmi == 3 {
        return run_fmi3(args);
    }
    let n = description::check_fmu_links(args.links).map_err(|e| e.to_string())?;
    if args.stats {
        let t = std::time::Instant::now();
        let bytes = description::model_description(n).len();
        let t_xml = t.elapsed();
        let mut best = std::time::Duration::MAX;
        for _ in 0..5 {
            let t = std::time::Instant::now();
            std::hint::black_box(description::guid(std::hint::black_box(n)));
            best = best.min(t.elapsed());
        }
        println!(
            "N = {n}: {} variables, modelDescription.xml {bytes} bytes (generated in {:.3} ms), \
             guid(N) best of 5: {:.3} ms",
            sstruct::variables::Table::new(n).len(),
            t_xml.as_secs_f64() * 1e3,
            best.as_secs_f64() * 1e3
        );
        return Ok(());
    }
    if args.xml {
        let xml = description::model_description(n);
        return write_xml(&xml, args.out.as_deref());
    }
    // FMI 2.0 names no aarch64 directory: refuse before building anything
    if let Some(p) = args.platforms.iter().find(|p| p.fmi2_dir().is_none()) {
        return Err(format!(
            "--platforms: FMI 2.0 has no binaries/ directory for {p} (only FMI 3.0 names it)"
        ));
    }
    let libs = libraries(&args)?;
    let out = args.out.unwrap_or_else(default_out);
    let refs: Vec<(Platform, &Path)> = libs.iter().map(|(p, l)| (*p, l.as_path())).collect();
    let s = package::write_fmu_platforms(n, &refs, &out).map_err(|e| e.to_string())?;
    println!(
        "wrote {} ({} bytes): N = {}, guid {}, modelDescription.xml {} bytes",
        out.display(),
        s.fmu_bytes,
        s.links,
        s.guid,
        s.description_bytes,
    );
    print_binaries(&s.binaries, &libs);
    Ok(())
}
fn main() -> ExitCode {
    match parse_args() {
        Ok(None) => {
            println!("{USAGE}");
            ExitCode::SUCCESS
        }
        Ok(Some(args)) => match run(args) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("sstruct-fmu: error: {e}");
                ExitCode::FAILURE
            }
        },
        Err(e) => {
            eprintln!("sstruct-fmu: error: {e}\n\n{USAGE}");
            ExitCode::from(2)
        }
    }
}
