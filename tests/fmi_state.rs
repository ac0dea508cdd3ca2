//! FMU states through the exported functions: get/set/free, serialization to bytes and back
//! (also into a fresh instance, as fmusim restores in a new process), and the rejection of
//! corrupt or foreign bytes.

mod fmi_support;

use fmi_support::{bits, Fmu};
use sstruct::fmi::state::fnv1a64;
use sstruct::fmi2::functions::*;
use sstruct::fmi2::types::*;
use std::ptr;

/// Steps `k` times by `h` from the FMU's time with a varying tip load; all Real values after
/// each step, as bits.
fn run(fmu: &Fmu, t0: f64, k: usize, h: f64) -> Vec<u64> {
    let mut out = Vec::new();
    let mut t = t0;
    for i in 0..k {
        assert_eq!(
            fmu.set_real("T_r", 0.3 * ((t * 40.0) + i as f64).cos()),
            fmi2OK
        );
        assert_eq!(fmu.step(t, h), fmi2OK, "{:?}", fmu.log().last());
        t += h;
        out.extend(bits(&fmu.all_reals()));
    }
    out
}

fn impactor_fmu(n: usize) -> Fmu {
    let fmu = Fmu::new(n);
    assert_eq!(fmu.set_bool("impactor", true), fmi2OK);
    assert_eq!(fmu.set_real("M0[1]", 2.5), fmi2OK);
    fmu.init(0.0, Some(1.0));
    fmu
}

fn get_state(fmu: &Fmu) -> fmi2FMUstate {
    let mut s: fmi2FMUstate = ptr::null_mut();
    unsafe { assert_eq!(fmi2GetFMUstate(fmu.c, &mut s), fmi2OK) };
    assert!(!s.is_null());
    s
}

fn serialize(fmu: &Fmu, s: fmi2FMUstate) -> Vec<u8> {
    let mut size = 0usize;
    unsafe { assert_eq!(fmi2SerializedFMUstateSize(fmu.c, s, &mut size), fmi2OK) };
    let mut bytes = vec![0u8; size];
    unsafe {
        assert_eq!(
            fmi2SerializeFMUstate(fmu.c, s, bytes.as_mut_ptr() as *mut fmi2Byte, size),
            fmi2OK
        )
    };
    bytes
}

fn deserialize(fmu: &Fmu, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
    let mut s: fmi2FMUstate = ptr::null_mut();
    let st = unsafe {
        fmi2DeSerializeFMUstate(
            fmu.c,
            bytes.as_ptr() as *const fmi2Byte,
            bytes.len(),
            &mut s,
        )
    };
    (st, s)
}

#[test]
fn get_set_round_trip_is_bit_for_bit() {
    let fmu = impactor_fmu(6);
    run(&fmu, 0.0, 200, 1e-3); // past the impact at 0.225 s? not yet: at 0.2 s
    let t1 = fmu.real("time");
    let s = get_state(&fmu);
    let first = run(&fmu, t1, 150, 1e-3); // through the impact
    unsafe { assert_eq!(fmi2SetFMUstate(fmu.c, s), fmi2OK) };
    assert_eq!(fmu.real("time"), t1);
    let again = run(&fmu, t1, 150, 1e-3);
    assert_eq!(first, again);
    // the same state restores into another instance of the FMU
    let other = Fmu::new(6);
    unsafe { assert_eq!(fmi2SetFMUstate(other.c, s), fmi2OK) };
    assert_eq!(run(&other, t1, 150, 1e-3), first);
    // GetFMUstate on an existing state overwrites it in place
    let mut s2 = s;
    unsafe { assert_eq!(fmi2GetFMUstate(fmu.c, &mut s2), fmi2OK) };
    assert_eq!(s2, s);
    unsafe {
        assert_eq!(fmi2FreeFMUstate(fmu.c, &mut s2), fmi2OK);
        assert!(s2.is_null());
        assert_eq!(fmi2FreeFMUstate(fmu.c, &mut s2), fmi2OK); // NULL: nothing to do
    }
}

#[test]
fn set_state_recovers_from_a_discard_and_from_error() {
    let fmu = impactor_fmu(6);
    run(&fmu, 0.0, 10, 1e-3);
    let s = get_state(&fmu);
    let t = fmu.real("time");
    fmu.set_real("T_r", f64::INFINITY);
    assert_eq!(fmu.step(t, 1e-3), fmi2Discard);
    unsafe { assert_eq!(fmi2SetFMUstate(fmu.c, s), fmi2OK) };
    let after_discard = run(&fmu, t, 20, 1e-3);
    unsafe { assert_eq!(fmi2SetFMUstate(fmu.c, s), fmi2OK) };
    assert_eq!(fmu.set_real("l", 1.0), fmi2Error); // Error state
    unsafe { assert_eq!(fmi2SetFMUstate(fmu.c, s), fmi2OK) };
    assert_eq!(run(&fmu, t, 20, 1e-3), after_discard);
    let mut s = s;
    unsafe { assert_eq!(fmi2FreeFMUstate(fmu.c, &mut s), fmi2OK) };
}

#[test]
fn serialized_state_restores_in_a_fresh_instance_without_initialisation() {
    let fmu = impactor_fmu(6);
    run(&fmu, 0.0, 230, 1e-3);
    let t1 = fmu.real("time");
    let mut s = get_state(&fmu);
    let bytes = serialize(&fmu, s);
    assert_eq!(&bytes[..8], b"SSTRUCT\0");
    let first = run(&fmu, t1, 100, 1e-3);

    // fmusim: instantiate, deserialize, set, step — no setup, no initialisation
    let fresh = Fmu::new(6);
    let (st, mut s2) = deserialize(&fresh, &bytes);
    assert_eq!(st, fmi2OK, "{:?}", fresh.log());
    unsafe { assert_eq!(fmi2SetFMUstate(fresh.c, s2), fmi2OK) };
    assert_eq!(run(&fresh, t1, 100, 1e-3), first);
    // the stop time came along: a step past 1.0 s is refused
    assert_eq!(fresh.step(fresh.real("time"), 2.0), fmi2Error);
    // serializing the restored state gives the same bytes
    assert_eq!(serialize(&fresh, s2), bytes);
    unsafe {
        assert_eq!(fmi2FreeFMUstate(fmu.c, &mut s), fmi2OK);
        assert_eq!(fmi2FreeFMUstate(fresh.c, &mut s2), fmi2OK);
    }
}

/// With `locate_events` the cable's regimes are not state (each step takes them from the law at
/// its start): a state serialized while the cable pulls, right after it went taut (0.2251 s),
/// restores in a fresh instance and continues bit for bit through the next switches.
#[test]
fn located_events_restore_bit_for_bit_without_a_format_change() {
    let fmu = Fmu::new(6);
    assert_eq!(fmu.set_bool("impactor", true), fmi2OK);
    assert_eq!(fmu.set_bool("locate_events", true), fmi2OK);
    fmu.init(0.0, None);
    run(&fmu, 0.0, 230, 1e-3);
    assert!(fmu.real("F_d") > 0.0, "the cable should pull at 0.23 s");
    let t1 = fmu.real("time");
    let mut s = get_state(&fmu);
    let bytes = serialize(&fmu, s);
    let first = run(&fmu, t1, 100, 1e-3); // through the clipping and the slack switches
    let fresh = Fmu::new(6);
    let (st, mut s2) = deserialize(&fresh, &bytes);
    assert_eq!(st, fmi2OK, "{:?}", fresh.log());
    unsafe { assert_eq!(fmi2SetFMUstate(fresh.c, s2), fmi2OK) };
    let (vr, mut on) = ([fresh.vr("locate_events")], [fmi2False]);
    unsafe {
        assert_eq!(
            fmi2GetBoolean(fresh.c, vr.as_ptr(), 1, on.as_mut_ptr()),
            fmi2OK
        )
    };
    assert_eq!(on[0], fmi2True);
    assert_eq!(run(&fresh, t1, 100, 1e-3), first);
    unsafe {
        assert_eq!(fmi2FreeFMUstate(fmu.c, &mut s), fmi2OK);
        assert_eq!(fmi2FreeFMUstate(fresh.c, &mut s2), fmi2OK);
    }
}

#[test]
fn a_state_taken_before_initialisation_round_trips() {
    let fmu = Fmu::new(4);
    assert_eq!(fmu.set_real("c0", 0.7), fmi2OK);
    let mut s = get_state(&fmu);
    let bytes = serialize(&fmu, s);
    let other = Fmu::new(4);
    let (st, mut s2) = deserialize(&other, &bytes);
    assert_eq!(st, fmi2OK, "{:?}", other.log());
    unsafe { assert_eq!(fmi2SetFMUstate(other.c, s2), fmi2OK) };
    other.init(0.0, None);
    fmu.init(0.0, None);
    assert_eq!(other.real("c0"), 0.7);
    assert_eq!(run(&other, 0.0, 10, 1e-3), run(&fmu, 0.0, 10, 1e-3));
    unsafe {
        fmi2FreeFMUstate(fmu.c, &mut s);
        fmi2FreeFMUstate(other.c, &mut s2);
    }
}

/// Rewrites the trailing checksum so that a deliberate edit is not caught by it.
fn reseal(b: &mut [u8]) {
    let n = b.len();
    let sum = fnv1a64(&b[..n - 8]);
    b[n - 8..].copy_from_slice(&sum.to_le_bytes());
}

fn rejected(fmu: &Fmu, bytes: &[u8]) -> String {
    unsafe { fmi2Reset(fmu.c) };
    fmu.imp.book.clear();
    let (st, s) = deserialize(fmu, bytes);
    assert_eq!(st, fmi2Error);
    assert!(s.is_null());
    let m = fmu.last().message;
    assert!(
        m.starts_with("fmi2DeSerializeFMUstate: cannot deserialize the FMU state: "),
        "{m}"
    );
    m
}

#[test]
fn corrupt_and_foreign_bytes_are_rejected_with_a_reason() {
    let fmu = impactor_fmu(6);
    run(&fmu, 0.0, 5, 1e-3);
    let mut s = get_state(&fmu);
    let good = serialize(&fmu, s);
    let target = Fmu::new(6);

    // every truncation
    for len in 0..good.len() {
        let m = rejected(&target, &good[..len]);
        assert!(m.contains("truncated") || m.contains("magic"), "{len}: {m}");
    }
    // a flipped bit in every byte
    for i in 0..good.len() {
        let mut b = good.clone();
        b[i] ^= 1 << (i % 8);
        let m = rejected(&target, &b);
        assert!(
            ["checksum", "magic", "version", "record says", "truncated"]
                .iter()
                .any(|w| m.contains(w)),
            "byte {i}: {m}"
        );
    }
    // trailing bytes
    let mut b = good.clone();
    b.push(0);
    assert!(rejected(&target, &b).contains("trailing bytes"));
    // another version (the first release's 1), even with a valid checksum
    let mut b = good.clone();
    b[8..12].copy_from_slice(&1u32.to_le_bytes());
    reseal(&mut b);
    assert!(rejected(&target, &b).contains("format version 1 is not supported"));
    // another GUID of the same length
    let mut b = good.clone();
    let guid_at = 8 + 4 + 8 + 8 + 4;
    b[guid_at + 1] = b'X';
    reseal(&mut b);
    assert!(rejected(&target, &b).contains("the state is from the FMU with GUID"));
    // a NaN time
    let mut b = good.clone();
    let glen = u32::from_le_bytes(b[guid_at - 4..guid_at].try_into().unwrap()) as usize;
    b[guid_at + glen..guid_at + glen + 8].copy_from_slice(&f64::NAN.to_le_bytes());
    reseal(&mut b);
    assert!(rejected(&target, &b).contains("time = NaN is not finite"));
    // a state from an FMU with another N
    let ten = impactor_fmu(10);
    let mut s10 = get_state(&ten);
    let b10 = serialize(&ten, s10);
    assert!(rejected(&target, &b10).contains("the state is for N = 10 links, this FMU has N = 6"));
    // and the in-memory state of the N = 10 FMU is refused by the N = 6 instance too
    unsafe {
        fmi2Reset(target.c);
        assert_eq!(fmi2SetFMUstate(target.c, s10), fmi2Error);
        assert_eq!(fmi2FreeFMUstate(ten.c, &mut s10), fmi2OK);
    }
    // garbage of a plausible size
    assert!(rejected(&target, &vec![0xAB; good.len()]).contains("wrong magic"));
    // the good bytes still work
    unsafe { fmi2Reset(target.c) };
    let (st, mut ok) = deserialize(&target, &good);
    assert_eq!(st, fmi2OK);
    unsafe {
        fmi2FreeFMUstate(target.c, &mut ok);
        fmi2FreeFMUstate(fmu.c, &mut s);
    }
}

#[test]
fn serialize_into_a_too_small_buffer_is_refused() {
    let fmu = impactor_fmu(2);
    let mut s = get_state(&fmu);
    let good = serialize(&fmu, s);
    let mut small = vec![0u8; good.len() - 1];
    unsafe {
        let st = fmi2SerializeFMUstate(fmu.c, s, small.as_mut_ptr() as *mut fmi2Byte, small.len());
        assert_eq!(st, fmi2Error);
        fmi2FreeFMUstate(fmu.c, &mut s);
    }
    assert!(fmu.last().message.contains("too small"));
}

#[test]
fn every_experiment_that_was_accepted_serializes_and_restores() {
    for (tol_defined, tol, status) in [
        (1, 1e-6, fmi2OK),
        (1, -1.0, fmi2Warning),
        (0, f64::NAN, fmi2OK),
    ] {
        let fmu = Fmu::new(2);
        let st = unsafe { fmi2SetupExperiment(fmu.c, tol_defined, tol, 0.25, 1, 2.0) };
        assert_eq!(st, status, "{tol}");
        let mut s = get_state(&fmu);
        let bytes = serialize(&fmu, s);
        let other = Fmu::new(2);
        let (st, mut s2) = deserialize(&other, &bytes);
        assert_eq!(st, fmi2OK, "tolerance {tol}: {:?}", other.log());
        unsafe {
            assert_eq!(fmi2SetFMUstate(other.c, s2), fmi2OK);
            assert_eq!(fmi2EnterInitializationMode(other.c), fmi2OK);
            assert_eq!(fmi2ExitInitializationMode(other.c), fmi2OK);
        }
        assert_eq!(other.real("time"), 0.25); // the start time came along
        assert_eq!(other.step(0.25, 2.0), fmi2Error); // and the stop time
        unsafe {
            fmi2FreeFMUstate(fmu.c, &mut s);
            fmi2FreeFMUstate(other.c, &mut s2);
        }
    }
}

#[test]
fn a_state_with_a_non_finite_input_restores_and_discards_again() {
    let fmu = Fmu::new(3);
    fmu.init(0.0, None);
    assert_eq!(fmu.step(0.0, 1e-3), fmi2OK);
    assert_eq!(fmu.set_real("M_r", f64::NEG_INFINITY), fmi2OK);
    let mut s = get_state(&fmu);
    let bytes = serialize(&fmu, s);
    let other = Fmu::new(3);
    let (st, mut s2) = deserialize(&other, &bytes);
    assert_eq!(st, fmi2OK, "{:?}", other.log());
    unsafe { assert_eq!(fmi2SetFMUstate(other.c, s2), fmi2OK) };
    assert_eq!(other.get_real("M_r").1, f64::NEG_INFINITY);
    assert_eq!(other.step(1e-3, 1e-3), fmi2Discard);
    assert!(other
        .last()
        .message
        .contains("input M_r = -inf is not finite"));
    unsafe {
        fmi2FreeFMUstate(fmu.c, &mut s);
        fmi2FreeFMUstate(other.c, &mut s2);
    }
}

#[test]
fn a_serialized_state_in_mid_contact_carries_the_body_the_maxima_and_the_base() {
    // issue 11 (format version 2): the body region's y_H, v_H, the running maxima and the base
    // inputs are part of the record, so a restore in a fresh instance in the middle of a
    // collision has the same future, bit for bit
    let fmu = Fmu::new(6);
    assert_eq!(fmu.set_bool("contact", true), fmi2OK);
    assert_eq!(fmu.set_real("v_H", 2.0), fmi2OK);
    assert_eq!(fmu.set_real("alpha_stop[1]", 0.01), fmi2OK);
    fmu.init(0.0, Some(1.0));
    run(&fmu, 0.0, 3, 1e-3); // the body arrives at 0.5 ms: now in contact
    assert!(fmu.real("F_c") > 0.0 && fmu.real("F_c_max") >= fmu.real("F_c"));
    assert_eq!(fmu.set_real("y_base", 1e-4), fmi2OK);
    assert_eq!(fmu.set_real("theta_base", -2e-3), fmi2OK);
    let t1 = fmu.real("time");
    let mut s = get_state(&fmu);
    let bytes = serialize(&fmu, s);
    let first = run(&fmu, t1, 20, 1e-3);
    let fresh = Fmu::new(6);
    let (st, mut s2) = deserialize(&fresh, &bytes);
    assert_eq!(st, fmi2OK, "{:?}", fresh.log());
    unsafe { assert_eq!(fmi2SetFMUstate(fresh.c, s2), fmi2OK) };
    assert_eq!(fresh.real("y_base"), 1e-4);
    assert_eq!(run(&fresh, t1, 20, 1e-3), first);
    unsafe {
        assert_eq!(fmi2FreeFMUstate(fmu.c, &mut s), fmi2OK);
        assert_eq!(fmi2FreeFMUstate(fresh.c, &mut s2), fmi2OK);
    }
}

/// Issue 18: a state serialized mid-stop (the robot has detected the hand and is braking)
/// restores in a fresh instance and continues bit for bit through the stop's end: the phase is
/// in the continuous states, the sensors' reference in the record (format version 3).
#[test]
fn a_robot_serialized_mid_stop_continues_bit_for_bit() {
    let fmu = Fmu::new(6);
    for (name, v) in [
        ("m_H", 0.6),
        ("K_H", 75e3),
        ("v_H", 0.0),
        ("v_R", 0.3),
        ("alpha_detect", 3e-3),
        ("t_react", 0.01),
        ("a_brake", 20.0),
        ("alpha_stop[1]", 0.05),
    ] {
        assert_eq!(fmu.set_real(name, v), fmi2OK, "{name}");
    }
    for flag in ["contact", "robot", "locate_events"] {
        assert_eq!(fmu.set_bool(flag, true), fmi2OK, "{flag}");
    }
    fmu.init(0.0, None);
    run(&fmu, 0.0, 20, 1e-3);
    // detected (within ~6 ms of contact), the stop begun (t_react later), not yet ended (0.3
    // m/s at 20 m/s² takes 15 ms)
    let robot = |f: &Fmu| {
        let vr = [f.vr("detected"), f.vr("stopped")];
        let mut b = [fmi2False; 2];
        unsafe { assert_eq!(fmi2GetBoolean(f.c, vr.as_ptr(), 2, b.as_mut_ptr()), fmi2OK) };
        (b[0] == fmi2True, b[1] == fmi2True)
    };
    assert_eq!(robot(&fmu), (true, false), "mid-stop at 20 ms");
    let t1 = fmu.real("time");
    let mut s = get_state(&fmu);
    let bytes = serialize(&fmu, s);
    let first = run(&fmu, t1, 30, 1e-3);
    assert_eq!(robot(&fmu), (true, true), "stopped by 50 ms");
    let fresh = Fmu::new(6);
    let (st, mut s2) = deserialize(&fresh, &bytes);
    assert_eq!(st, fmi2OK, "{:?}", fresh.log());
    unsafe { assert_eq!(fmi2SetFMUstate(fresh.c, s2), fmi2OK) };
    assert_eq!(run(&fresh, t1, 30, 1e-3), first);
    unsafe {
        assert_eq!(fmi2FreeFMUstate(fmu.c, &mut s), fmi2OK);
        assert_eq!(fmi2FreeFMUstate(fresh.c, &mut s2), fmi2OK);
    }
}
