//! FMU states (`fmi2GetFMUstate`, `fmi3GetFMUState` …), the same for both FMI versions: an
//! in-memory [`Snapshot`] of everything an instance's future depends on, and its serialization
//! in a versioned, explicit, pointer-free byte format that restores in another process.
//!
//! **Format, version 2** (all integers and reals little-endian; reals IEEE 754 binary64):
//!
//! | field | type |
//! |---|---|
//! | magic `SSTRUCT\0` | 8 bytes |
//! | format version (2) | u32 |
//! | total length of the record, checksum included | u64 |
//! | `N` | u64 |
//! | GUID | u32 length + UTF-8 bytes |
//! | time (s) | f64 |
//! | FMI state code ([`MachineState::code`]) | u8 |
//! | state vector: count (0 before initialisation, else `2(N+1)+15`, [`crate::model::chain::Layout`], plus `N` with the robot on: its reference `F_hold`, `alpha_i(0)`, [`Simulation::saved_state`]) + values | u64 + f64 × count |
//! | parameters: count + values, every non-constant parameter in value-reference order (Booleans 0/1) | u64 + f64 × count |
//! | inputs: count + values, in value-reference order (may be non-finite, as set) | u64 + f64 × count |
//! | start time of the beam (s) | f64 |
//! | experiment: start (s); stop defined (0/1) + stop (s); tolerance defined (0/1) + tolerance | f64, u8 + f64, u8 + f64 |
//! | last successful time (s) | f64 |
//! | FNV-1a-64 checksum of every byte before it | u64 |
//!
//! The parameter and input lists come from the variable table, so a new parameter is saved
//! without touching this module (and changes the GUID, which the record carries).
//!
//! Version history: 1, the first release (state vector `2(N+1)+4`); 2, issue 11 (the body
//! region's `y_H`, `v_H` and the running maxima `F_c_max`, `theta_max`, `alpha_max` in the state
//! vector; the inputs `y_base`, `theta_base`); 3, issue 18 (the robot's six states and its
//! reference). An older record is refused by its version.

pub use super::machine::MachineState;
use super::session::Experiment;
use crate::instance::Instance;
use crate::integrate::Simulation;
use crate::model::params::Params;
use crate::variables::{Causality, Table, Variability, Variable};

/// First bytes of every serialized state.
pub const MAGIC: [u8; 8] = *b"SSTRUCT\0";
/// Current format version.
pub const VERSION: u32 = 3;
/// Everything an instance's future depends on: the beam (parameters, inputs, simulation
/// state, time) and the FMI state, experiment and last successful time. Not the logger, the
/// instance name or the debug-logging settings, which belong to the instance.
#[derive(Clone, Debug)]
// repr(C): the tag is the first 8 bytes, so checking it reads inside any tagged allocation
#[repr(C)]
pub struct Snapshot<S: MachineState> {
    /// [`MachineState::SNAPSHOT_MAGIC`] while alive.
    pub(crate) magic: u64,
    /// Structure size `N`.
    pub(crate) n: usize,
    /// The beam.
    pub(crate) inst: Instance,
    /// FMI state.
    pub(crate) state: S,
    /// Start, stop, tolerance.
    pub(crate) experiment: Experiment,
    /// Time (s) of the last successful step.
    pub(crate) last_successful_time: f64,
}

/// 64-bit FNV-1a hash of `bytes`.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The non-constant parameters, in value-reference order: what the record saves.
fn saved_parameters(t: &Table) -> impl Iterator<Item = Variable> + '_ {
    t.iter().filter(|v| {
        v.family.causality == Causality::Parameter && v.family.variability != Variability::Constant
    })
}

/// The inputs, in value-reference order.
fn saved_inputs(t: &Table) -> impl Iterator<Item = Variable> + '_ {
    t.iter().filter(|v| v.family.causality == Causality::Input)
}

struct Writer(Vec<u8>);

impl Writer {
    fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn reals(&mut self, v: &[f64]) {
        self.u64(v.len() as u64);
        for &x in v {
            self.f64(x);
        }
    }
    fn opt(&mut self, v: Option<f64>) {
        self.u8(u8::from(v.is_some()));
        self.f64(v.unwrap_or(0.0));
    }
}

/// Serializes `s` of an FMU with GUID `guid`.
pub fn serialize<S: MachineState>(s: &Snapshot<S>, guid: &str) -> Result<Vec<u8>, String> {
    let inst = &s.inst;
    let value = |v: &Variable| inst.get_var(v).map_err(|e| e.to_string());
    let params = saved_parameters(inst.table())
        .map(|v| value(&v))
        .collect::<Result<Vec<f64>, String>>()?;
    let inputs = saved_inputs(inst.table())
        .map(|v| value(&v))
        .collect::<Result<Vec<f64>, String>>()?;
    let mut w = Writer(Vec::new());
    w.0.extend_from_slice(&MAGIC);
    w.u32(VERSION);
    w.u64(0); // total length, patched below
    w.u64(s.n as u64);
    w.u32(guid.len() as u32);
    w.0.extend_from_slice(guid.as_bytes());
    w.f64(inst.time());
    w.u8(s.state.code());
    w.reals(
        &inst
            .simulation()
            .map_or_else(Vec::new, Simulation::saved_state),
    );
    w.reals(&params);
    w.reals(&inputs);
    w.f64(inst.t_start());
    w.f64(s.experiment.start);
    w.opt(s.experiment.stop);
    w.opt(s.experiment.tolerance);
    w.f64(s.last_successful_time);
    let total = (w.0.len() + 8) as u64;
    w.0[12..20].copy_from_slice(&total.to_le_bytes());
    let sum = fnv1a64(&w.0);
    w.u64(sum);
    Ok(w.0)
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or_else(|| {
            format!(
                "truncated: {what} needs {n} bytes at offset {}, only {} remain",
                self.at,
                self.bytes.len() - self.at
            )
        })?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn array<const K: usize>(&mut self, what: &str) -> Result<[u8; K], String> {
        let s = self.take(K, what)?;
        let mut a = [0u8; K];
        a.copy_from_slice(s);
        Ok(a)
    }
    fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.array::<1>(what)?[0])
    }
    fn u32(&mut self, what: &str) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }
    fn u64(&mut self, what: &str) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.array(what)?))
    }
    fn f64(&mut self, what: &str) -> Result<f64, String> {
        let v = f64::from_le_bytes(self.array(what)?);
        if v.is_finite() {
            Ok(v)
        } else {
            Err(format!("{what} = {v} is not finite"))
        }
    }
    /// A count that must equal one of `allowed`, then that many finite reals.
    fn reals(&mut self, what: &str, allowed: &[usize]) -> Result<Vec<f64>, String> {
        let v = self.reals_any(what, allowed)?;
        match v.iter().position(|x| !x.is_finite()) {
            Some(k) => Err(format!("{what}[{k}] = {} is not finite", v[k])),
            None => Ok(v),
        }
    }
    /// A count that must equal one of `allowed`, then that many reals, finite or not.
    fn reals_any(&mut self, what: &str, allowed: &[usize]) -> Result<Vec<f64>, String> {
        let count = self.u64(what)?;
        if !allowed.iter().any(|&a| a as u64 == count) {
            return Err(format!(
                "{what}: {count} values, expected {}",
                allowed
                    .iter()
                    .map(|a| a.to_string())
                    .collect::<Vec<_>>()
                    .join(" or ")
            ));
        }
        (0..count)
            .map(|_| Ok(f64::from_le_bytes(self.array(what)?)))
            .collect()
    }
    fn opt(&mut self, what: &str) -> Result<Option<f64>, String> {
        let defined = self.u8(what)?;
        let v = f64::from_le_bytes(self.array(what)?);
        match defined {
            0 => Ok(None),
            1 if v.is_finite() => Ok(Some(v)),
            1 => Err(format!("{what} = {v} is not finite")),
            d => Err(format!("{what}: flag {d} is neither 0 nor 1")),
        }
    }
}

/// Parses a record serialized by an FMU with GUID `guid` whose parameters default to `defaults`
/// (for its `n` links): checks the magic, the version, the length, the checksum, `N`, the GUID,
/// every count and that every real is finite, then rebuilds the beam (parameters validated,
/// operators rebuilt by [`Simulation::restore`]).
pub fn deserialize<S: MachineState>(
    bytes: &[u8],
    defaults: &Params,
    guid: &str,
) -> Result<Snapshot<S>, String> {
    let n = defaults.n;
    let mut r = Reader { bytes, at: 0 };
    if r.take(8, "magic")? != MAGIC {
        return Err("not an sstruct FMU state (wrong magic bytes)".into());
    }
    let version = r.u32("format version")?;
    if version != VERSION {
        return Err(format!(
            "format version {version} is not supported (this binary reads version {VERSION})"
        ));
    }
    let total = r.u64("record length")?;
    if total != bytes.len() as u64 {
        return Err(format!(
            "{} bytes given, the record says it has {total}: {}",
            bytes.len(),
            if total > bytes.len() as u64 {
                "truncated"
            } else {
                "trailing bytes"
            }
        ));
    }
    let body = &bytes[..bytes.len() - 8];
    let mut sum = [0u8; 8];
    sum.copy_from_slice(&bytes[bytes.len() - 8..]);
    if fnv1a64(body) != u64::from_le_bytes(sum) {
        return Err("checksum mismatch: the bytes were corrupted".into());
    }
    let mut r = Reader {
        bytes: body,
        at: r.at,
    };
    let rn = r.u64("N")?;
    if rn != n as u64 {
        return Err(format!(
            "the state is for N = {rn} links, {} N = {n}",
            S::N_CONTEXT
        ));
    }
    let glen = r.u32("GUID length")? as usize;
    let g = r.take(glen, "GUID")?;
    if g != guid.as_bytes() {
        return Err(format!(
            "the state is from the FMU with GUID '{}', this is '{guid}'",
            String::from_utf8_lossy(g)
        ));
    }
    let time = r.f64("time")?;
    let code = r.u8("FMI state")?;
    let Some(state) = S::restorable(code) else {
        return Err(format!("invalid FMI state code {code}"));
    };
    let mut inst = Instance::from_defaults(defaults.clone());
    // the state vector's length depends on whether the robot is on (its reference follows
    // the state, Simulation::saved_state): both lengths are read, the parameters decide below
    let dim = crate::model::chain::Layout { n }.dim();
    let x = r.reals("state vector", &[0, dim, dim + n])?;
    let table = inst.table().clone();
    let params: Vec<Variable> = saved_parameters(&table).collect();
    let values = r.reals("parameters", &[params.len()])?;
    for (v, &x) in params.iter().zip(&values) {
        inst.set_var(v, x)
            .map_err(|e| format!("parameter {}: {e}", v.name()))?;
    }
    let inputs: Vec<Variable> = saved_inputs(&table).collect();
    // inputs are accepted non-finite (the next step is then discarded), so they restore so too
    let values = r.reals_any("inputs", &[inputs.len()])?;
    for (v, &x) in inputs.iter().zip(&values) {
        inst.set_var(v, x)
            .map_err(|e| format!("input {}: {e}", v.name()))?;
    }
    let t_start = r.f64("start time of the beam")?;
    let experiment = Experiment {
        start: r.f64("experiment start time")?,
        stop: r.opt("experiment stop time")?,
        tolerance: r.opt("experiment tolerance")?,
    };
    let last_successful_time = r.f64("last successful time")?;
    if r.at != body.len() {
        return Err(format!(
            "{} unread bytes before the checksum",
            body.len() - r.at
        ));
    }
    let inst = if x.is_empty() {
        inst.set_t_start(t_start);
        inst
    } else {
        let params = inst.params().clone();
        let loads = inst.loads();
        let sim = Simulation::restore(params.clone(), x, time, loads)
            .map_err(|e| format!("cannot rebuild the beam: {e}"))?;
        Instance::from_parts(params, loads, t_start, Some(sim))
    };
    if state
        .initialized()
        .is_some_and(|i| i != inst.is_initialized())
    {
        return Err(format!(
            "FMI state {} does not agree with a state vector of {} values",
            state.name(),
            inst.simulation().map_or(0, |s| s.state().len())
        ));
    }
    Ok(Snapshot {
        magic: S::SNAPSHOT_MAGIC,
        n,
        inst,
        state,
        experiment,
        last_successful_time,
    })
}
