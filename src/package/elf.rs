//! Just enough of ELF64 (little-endian) to list the functions a shared library exports: the
//! defined global or weak `FUNC` symbols of its dynamic symbol table (`.dynsym`, the table the
//! dynamic loader and so `dlsym` read; `nm -D --defined-only` shows the same). Every read is
//! bounds-checked: a truncated or foreign file is an error, never a panic.

use std::fmt;

/// Why a file is not an x86-64 ELF shared library we can read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ElfError(pub String);

impl fmt::Display for ElfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ElfError {}

/// ELF `e_type` of a shared object.
const ET_DYN: u16 = 3;
/// ELF `e_machine` of x86-64 (the FMI `linux64` platform).
const EM_X86_64: u16 = 62;
/// Section type of the dynamic symbol table.
const SHT_DYNSYM: u32 = 11;
/// Symbol type of a function.
const STT_FUNC: u8 = 2;
/// Symbol bindings visible to the loader.
const STB_GLOBAL: u8 = 1;
const STB_WEAK: u8 = 2;
/// Visibilities visible outside the object (default, protected).
const STV_DEFAULT: u8 = 0;
const STV_PROTECTED: u8 = 3;

fn err(s: impl Into<String>) -> ElfError {
    ElfError(s.into())
}

fn slice(b: &[u8], off: u64, len: u64) -> Result<&[u8], ElfError> {
    let start = usize::try_from(off).map_err(|_| err("offset out of range"))?;
    let len = usize::try_from(len).map_err(|_| err("length out of range"))?;
    let end = start
        .checked_add(len)
        .ok_or_else(|| err("offset overflow"))?;
    b.get(start..end)
        .ok_or_else(|| err(format!("truncated file (needs bytes {start}..{end})")))
}

fn u16_at(b: &[u8], off: u64) -> Result<u16, ElfError> {
    let s = slice(b, off, 2)?;
    Ok(u16::from_le_bytes([s[0], s[1]]))
}

fn u32_at(b: &[u8], off: u64) -> Result<u32, ElfError> {
    let s = slice(b, off, 4)?;
    Ok(u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
}

fn u64_at(b: &[u8], off: u64) -> Result<u64, ElfError> {
    let s = slice(b, off, 8)?;
    let mut a = [0u8; 8];
    a.copy_from_slice(s);
    Ok(u64::from_le_bytes(a))
}

/// The names of the functions an x86-64 ELF shared library exports (defined, global or weak,
/// default or protected visibility, in `.dynsym`), in table order.
pub fn exported_functions(b: &[u8]) -> Result<Vec<String>, ElfError> {
    if slice(b, 0, 4)? != b"\x7fELF" {
        return Err(err("not an ELF file (no \\x7fELF magic)"));
    }
    let ident = slice(b, 4, 2)?;
    if ident[0] != 2 || ident[1] != 1 {
        return Err(err(
            "not a 64-bit little-endian ELF file (linux64 needs x86-64)",
        ));
    }
    let e_type = u16_at(b, 16)?;
    let e_machine = u16_at(b, 18)?;
    if e_type != ET_DYN {
        return Err(err(format!(
            "not a shared library (ELF type {e_type}, expected {ET_DYN} = ET_DYN)"
        )));
    }
    if e_machine != EM_X86_64 {
        return Err(err(format!(
            "built for ELF machine {e_machine}, not x86-64 ({EM_X86_64}), so not linux64"
        )));
    }
    let shoff = u64_at(b, 0x28)?;
    let shentsize = u64::from(u16_at(b, 0x3A)?);
    let shnum = u64::from(u16_at(b, 0x3C)?);
    if shentsize < 64 {
        return Err(err(format!("section header size {shentsize} < 64")));
    }
    let section = |i: u64| -> Result<(u32, u64, u64, u32, u64), ElfError> {
        let h = shoff
            .checked_add(i.checked_mul(shentsize).ok_or_else(|| err("overflow"))?)
            .ok_or_else(|| err("overflow"))?;
        Ok((
            u32_at(b, h + 4)?,  // sh_type
            u64_at(b, h + 24)?, // sh_offset
            u64_at(b, h + 32)?, // sh_size
            u32_at(b, h + 40)?, // sh_link
            u64_at(b, h + 56)?, // sh_entsize
        ))
    };
    let mut dynsym = None;
    for i in 0..shnum {
        let s = section(i)?;
        if s.0 == SHT_DYNSYM {
            dynsym = Some(s);
            break;
        }
    }
    let (_, sym_off, sym_size, strtab_index, sym_entsize) =
        dynsym.ok_or_else(|| err("no dynamic symbol table (.dynsym): exports nothing"))?;
    if sym_entsize < 24 {
        return Err(err(format!("symbol entry size {sym_entsize} < 24")));
    }
    let (_, str_off, str_size, _, _) = section(u64::from(strtab_index))?;
    let strtab = slice(b, str_off, str_size)?;
    let mut names = Vec::new();
    for k in 0..sym_size / sym_entsize {
        let s = sym_off + k * sym_entsize;
        let name_off = u32_at(b, s)? as usize;
        let info = slice(b, s + 4, 1)?[0];
        let other = slice(b, s + 5, 1)?[0];
        let shndx = u16_at(b, s + 6)?;
        let (bind, kind, vis) = (info >> 4, info & 0xf, other & 0x3);
        let exported = shndx != 0
            && kind == STT_FUNC
            && (bind == STB_GLOBAL || bind == STB_WEAK)
            && (vis == STV_DEFAULT || vis == STV_PROTECTED);
        if !exported {
            continue;
        }
        let rest = strtab
            .get(name_off..)
            .ok_or_else(|| err("symbol name outside the string table"))?;
        let end = rest
            .iter()
            .position(|&c| c == 0)
            .ok_or_else(|| err("unterminated symbol name"))?;
        names.push(String::from_utf8_lossy(&rest[..end]).into_owned());
    }
    Ok(names)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn foreign_and_truncated_files_are_errors_not_panics() {
        assert!(exported_functions(b"").is_err());
        assert!(exported_functions(b"#!/bin/sh\n").is_err());
        let mut b = b"\x7fELF\x02\x01\x01".to_vec();
        b.resize(20, 0);
        assert!(exported_functions(&b).is_err());
        // every prefix of a real library fails cleanly
        let exe = std::fs::read(std::env::current_exe().unwrap()).unwrap();
        for len in [0, 3, 17, 63, 64, 200, 4096] {
            let _ = exported_functions(&exe[..len.min(exe.len())]);
        }
    }
}
