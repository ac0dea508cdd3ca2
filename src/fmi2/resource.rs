//! The FMU's `resources/` folder: decoding `fmuResourceLocation` and reading the structure size
//! `N` and the packager's [`Stamp`] from [`RESOURCE_FILE`] (`links = N`, `guid = {…}`, …).

use crate::description::{Stamp, MAX_FMU_LINKS, RESOURCE_FILE};
use std::io::Read;
use std::path::{Path, PathBuf};

/// Largest accepted size (bytes) of the resource file: it holds one short line.
pub const MAX_CONFIG_BYTES: u64 = 4096;

/// The local folder named by `fmuResourceLocation`, or `None` for a NULL or empty location (no
/// resources). Accepts `file:///p`, `file:/p`, `file:////p`, `file://localhost/p` with
/// percent-encoding, and a plain absolute path `/p`; refuses other schemes and remote hosts. On
/// Windows `p` starts with a drive, `file:///C:/dir` (RFC 8089 E.2) naming `C:/dir`, and a plain
/// absolute path `C:\dir` is accepted too.
pub fn resource_dir(location: Option<&str>) -> Result<Option<PathBuf>, String> {
    let loc = match location {
        None => return Ok(None),
        Some(s) if s.trim().is_empty() => return Ok(None),
        Some(s) => s.trim(),
    };
    let bad = |why: &str| format!("fmuResourceLocation '{loc}': {why}");
    if loc.starts_with('/') || (cfg!(windows) && is_drive_path(loc)) {
        return Ok(Some(PathBuf::from(loc)));
    }
    let scheme_end = loc.find(':').ok_or_else(|| bad("not a file URI"))?;
    if !loc[..scheme_end].eq_ignore_ascii_case("file") {
        return Err(bad("only file: URIs are supported"));
    }
    let mut rest = &loc[scheme_end + 1..];
    if let Some(end) = rest.find(['?', '#']) {
        rest = &rest[..end];
    }
    let path = if let Some(after) = rest.strip_prefix("//") {
        // an authority: empty (file:///p, file:////p) or localhost
        let host_end = after.find('/').unwrap_or(after.len());
        let host = &after[..host_end];
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return Err(bad(&format!("remote host '{host}' is not supported")));
        }
        &after[host_end..]
    } else {
        rest
    };
    if !path.starts_with('/') {
        return Err(bad("the path is not absolute"));
    }
    // file:////p names /p: collapse a run of leading slashes
    let path = format!("/{}", path.trim_start_matches('/'));
    let bytes = percent_decode(&path).map_err(|e| bad(&e))?;
    if bytes.contains(&0) {
        return Err(bad("the path contains a NUL byte"));
    }
    Ok(Some(path_from_bytes(bytes).map_err(|e| bad(&e))?))
}

/// Decodes `%XX` escapes.
fn percent_decode(s: &str) -> Result<Vec<u8>, String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = b
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("invalid percent escape at byte {i}"))?;
            out.push(hex);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    Ok(out)
}

#[cfg(unix)]
fn path_from_bytes(bytes: Vec<u8>) -> Result<PathBuf, String> {
    use std::os::unix::ffi::OsStringExt;
    Ok(PathBuf::from(std::ffi::OsString::from_vec(bytes)))
}

#[cfg(not(unix))]
fn path_from_bytes(bytes: Vec<u8>) -> Result<PathBuf, String> {
    let path = String::from_utf8(bytes).map_err(|_| "the decoded path is not UTF-8".to_string())?;
    Ok(PathBuf::from(without_slash_before_drive(&path)))
}

/// Whether `p` starts with a Windows drive and a separator, `C:\` or `C:/`.
fn is_drive_path(p: &str) -> bool {
    let b = p.as_bytes();
    b.len() >= 3 && b[0].is_ascii_alphabetic() && b[1] == b':' && matches!(b[2], b'/' | b'\\')
}

/// The Windows path of a file URI's path: `/C:/dir` is `C:/dir` (RFC 8089 E.2); a path without
/// a drive is left as it is.
#[cfg_attr(unix, allow(dead_code))] // used on Windows; tested everywhere
fn without_slash_before_drive(path: &str) -> &str {
    match path.strip_prefix('/') {
        Some(rest)
            if is_drive_path(rest) || (rest.len() == 2 && is_drive_path(&format!("{rest}/"))) =>
        {
            rest
        }
        _ => path,
    }
}

/// What `resources/sstruct.cfg` says: the structure size and, when the packager recorded it,
/// the FMU's [`Stamp`] (GUID, build id, default substep).
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// Number of links `N`.
    pub links: usize,
    /// The stamp written at packaging; `None` for a configuration with only `links = N`.
    pub stamp: Option<Stamp>,
}

/// Reads `N` from `<dir>/sstruct.cfg`.
pub fn read_links(dir: &Path) -> Result<usize, String> {
    read_config(dir).map(|c| c.links)
}

/// Reads and parses `<dir>/sstruct.cfg` ([`parse`]).
pub fn read_config(dir: &Path) -> Result<Config, String> {
    let path = dir.join(RESOURCE_FILE);
    let shown = path.display();
    let file = std::fs::File::open(&path)
        .map_err(|e| format!("cannot open resource file {shown}: {e}"))?;
    let mut text = String::new();
    file.take(MAX_CONFIG_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(|e| format!("cannot read resource file {shown} as text: {e}"))?;
    if text.len() as u64 > MAX_CONFIG_BYTES {
        return Err(format!(
            "resource file {shown} is longer than {MAX_CONFIG_BYTES} bytes: not an sstruct configuration"
        ));
    }
    parse(&text).map_err(|e| format!("resource file {shown}: {e}"))
}

/// Parses the configuration text and returns `N` ([`parse`]).
pub fn parse_config(text: &str) -> Result<usize, String> {
    parse(text).map(|c| c.links)
}

/// Parses the configuration text: blank lines and `#` comments ignored, `key = value` lines,
/// each key at most once: `links = N` (required, `2 ≤ N ≤ MAX_FMU_LINKS`) and the stamp's
/// `guid`, `build` (both `{…}` GUIDs) and `h_int` (a positive finite substep in s), all three
/// or none.
pub fn parse(text: &str) -> Result<Config, String> {
    const KEYS: [&str; 4] = ["links", "guid", "build", "h_int"];
    let mut values: [Option<(String, String)>; 4] = Default::default();
    for (no, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let at = format!("line {}", no + 1);
        let (key, value) = line.split_once('=').ok_or_else(|| {
            format!("{at}: expected 'links = N' or another 'key = value' line, found '{line}'")
        })?;
        let (key, value) = (key.trim(), value.trim());
        let slot = KEYS.iter().position(|k| *k == key).ok_or_else(|| {
            format!(
                "{at}: unknown key '{key}' (the keys are {})",
                KEYS.join(", ")
            )
        })?;
        if values[slot].is_some() {
            return Err(format!("{at}: '{key}' is given twice"));
        }
        values[slot] = Some((at, value.to_string()));
    }
    let [links, guid, build, h_int] = values;
    let (at, value) = links.ok_or_else(|| "no 'links = N' line".to_string())?;
    let links = parse_links(&at, &value)?;
    let stamp = match (guid, build, h_int) {
        (None, None, None) => None,
        (Some((g_at, guid)), Some((b_at, build)), Some((h_at, h))) => {
            check_guid_syntax(&g_at, "guid", &guid)?;
            check_guid_syntax(&b_at, "build", &build)?;
            let h_int = h
                .parse::<f64>()
                .ok()
                .filter(|h| h.is_finite() && *h > 0.0)
                .ok_or_else(|| format!("{h_at}: h_int = '{h}' is not a positive finite number"))?;
            Some(Stamp {
                links,
                guid,
                build,
                h_int,
            })
        }
        _ => {
            return Err(
                "'guid', 'build' and 'h_int' come together (the packager writes all three)"
                    .to_string(),
            )
        }
    };
    Ok(Config { links, stamp })
}

fn parse_links(at: &str, value: &str) -> Result<usize, String> {
    if value.is_empty() || !value.bytes().all(|c| c.is_ascii_digit()) {
        return Err(format!("{at}: links = '{value}' is not a whole number"));
    }
    let n: usize = value
        .parse()
        .map_err(|_| format!("{at}: links = {value} is out of range"))?;
    if !(2..=MAX_FMU_LINKS).contains(&n) {
        return Err(format!(
            "{at}: links = {n} is outside 2..={MAX_FMU_LINKS} (a beam needs 2 links; larger FMUs are not packaged)"
        ));
    }
    Ok(n)
}

/// `{8-4-4-4-12}` lower-case hex, as [`crate::description::guid`] writes it.
fn check_guid_syntax(at: &str, key: &str, value: &str) -> Result<(), String> {
    let b = value.as_bytes();
    let ok = b.len() == 38
        && b[0] == b'{'
        && b[37] == b'}'
        && b[1..37].iter().enumerate().all(|(i, &c)| {
            if [8, 13, 18, 23].contains(&i) {
                c == b'-'
            } else {
                c.is_ascii_digit() || (b'a'..=b'f').contains(&c)
            }
        });
    if ok {
        Ok(())
    } else {
        Err(format!("{at}: {key} = '{value}' is not a GUID"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(s: &str) -> PathBuf {
        resource_dir(Some(s)).unwrap().unwrap()
    }

    #[test]
    fn file_uris_in_every_accepted_spelling() {
        let want = PathBuf::from("/tmp/a b/résources");
        for s in [
            "file:///tmp/a%20b/r%C3%A9sources",
            "file:/tmp/a%20b/r%C3%A9sources",
            "file:////tmp/a%20b/r%C3%A9sources",
            "file://localhost/tmp/a%20b/r%C3%A9sources",
            "FILE:///tmp/a%20b/r%c3%a9sources",
        ] {
            assert_eq!(dir(s), want, "{s}");
        }
        assert_eq!(dir("file:///tmp/x/"), PathBuf::from("/tmp/x/"));
        assert_eq!(dir("/tmp/plain path"), PathBuf::from("/tmp/plain path"));
        assert_eq!(resource_dir(None).unwrap(), None);
        assert_eq!(resource_dir(Some("")).unwrap(), None);
    }

    #[test]
    fn windows_drive_paths_lose_the_slash_before_the_drive() {
        assert_eq!(
            without_slash_before_drive("/C:/a b/r\u{e9}s"),
            "C:/a b/r\u{e9}s"
        );
        assert_eq!(without_slash_before_drive("/z:/tmp"), "z:/tmp");
        assert_eq!(without_slash_before_drive("/C:"), "C:");
        assert_eq!(without_slash_before_drive("/tmp/C:/x"), "/tmp/C:/x");
        assert_eq!(without_slash_before_drive("/CC:/x"), "/CC:/x");
        assert!(is_drive_path("C:\\x") && is_drive_path("d:/") && !is_drive_path("C:x"));
    }

    #[test]
    fn bad_uris_are_refused_with_a_reason() {
        for s in [
            "http://x/y",
            "file://server/share",
            "file:relative",
            "file:///a%2",
            "file:///a%zz",
            "file:///a%00b",
            "resources",
        ] {
            let e = resource_dir(Some(s)).unwrap_err();
            assert!(e.contains(s), "{e}");
        }
    }

    #[test]
    fn config_parsing() {
        assert_eq!(parse_config("links = 6\n"), Ok(6));
        assert_eq!(parse_config("# sstruct\n\n  links=50  \n"), Ok(50));
        for bad in [
            "",
            "links = 1",
            "links = 0",
            "links = -6",
            "links = +6",
            "links = 6.0",
            "links = 10001",
            "links = 99999999999999999999999",
            "links = 6\nlinks = 7",
            "links = 6\nguid = {00000000-0000-0000-0000-000000000000}",
            "n = 6",
            "garbage",
        ] {
            assert!(parse_config(bad).is_err(), "{bad:?}");
        }
    }
}
