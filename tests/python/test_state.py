"""FMU state: get/set in one process, serialize/deserialize across processes — bit for bit."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import numpy as np
from sstruct_fmpy import Beam

#: Outputs compared bit for bit: positions, angles, cable, energies (every kind of state).
NAMES = ["y_tip", "v_tip", "F_d", "y_m", "v_m", "alpha[1]", "alpha[5]", "theta[6]", "E_kin", "E_diss", "W_ext", "E_balance"]
H = 1e-3
T_SAVE = 0.3  # mid-impact: the cable is taut, every joint past its preload
T_END = 0.5


def run_on(beam: Beam, t_end: float) -> np.ndarray:
    rows = []
    while beam.time < t_end - 1e-12:
        beam.step_to(round(beam.time / H + 1) * H)
        rows.append(beam.get_all(NAMES))
    return np.array(rows)


def test_get_set_fmu_state_reruns_bit_for_bit(fmu):
    with Beam(fmu) as beam:
        beam.initialize({"impactor": True})
        run_on(beam, T_SAVE)
        at_save = beam.get_all(NAMES)
        state = beam.slave.getFMUstate()
        first = run_on(beam, T_END)
        beam.slave.setFMUstate(state)
        beam.time = T_SAVE
        assert np.array_equal(beam.get_all(NAMES), at_save)  # outputs are those of the state
        second = run_on(beam, T_END)
        beam.slave.freeFMUstate(state)
    assert first.shape == second.shape == (200, len(NAMES))
    assert np.array_equal(first, second), np.max(np.abs(first - second))
    assert np.ptp(first[:, 0]) > 1e-3  # it did move: a real impact, not a resting beam


CHILD = textwrap.dedent(
    """
    import sys, numpy as np
    sys.path.insert(0, sys.argv[1])
    from sstruct_fmpy import Beam, Fmu
    from test_state import NAMES, run_on
    fmu = Fmu(sys.argv[2])
    blob = open(sys.argv[3], "rb").read()
    beam = Beam(fmu, name="restored")
    if sys.argv[5] == "initialized":   # the usual master: initialise, then restore
        beam.initialize()
    # else like fmusim: restore right after fmi2Instantiate, no initialisation calls
    state = beam.slave.deSerializeFMUstate(blob)
    beam.slave.setFMUstate(state)
    beam.slave.freeFMUstate(state)
    beam.time = float(sys.argv[6])
    np.save(sys.argv[4], run_on(beam, float(sys.argv[7])))
    beam.free()
    fmu.close()
    """
)


def test_serialized_state_continues_identically_in_a_new_process(fmu, fmu_path, tmp_path, repo_root):
    with Beam(fmu) as beam:
        beam.initialize({"impactor": True})  # the child never sets it: parameters travel in the state
        run_on(beam, T_SAVE)
        state = beam.slave.getFMUstate()
        blob = beam.slave.serializeFMUstate(state)
        beam.slave.freeFMUstate(state)
        here = run_on(beam, T_END)
    (tmp_path / "state.bin").write_bytes(blob)
    (tmp_path / "child.py").write_text(CHILD)
    for mode in ("initialized", "fresh"):
        out = tmp_path / f"there-{mode}.npy"
        res = subprocess.run(
            [sys.executable, str(tmp_path / "child.py"), str(repo_root / "demo"), str(fmu_path),
             str(tmp_path / "state.bin"), str(out), mode, repr(T_SAVE), repr(T_END)],
            capture_output=True, text=True, timeout=120,
            env={**os.environ, "PYTHONPATH": str(repo_root / "tests" / "python")},
        )
        assert res.returncode == 0, f"{mode}: {res.stderr[-3000:]}"
        there = np.load(out)
        assert there.shape == here.shape
        assert np.array_equal(here, there), f"{mode}: max diff {np.max(np.abs(here - there))}"


def test_corrupt_serialized_state_is_refused_with_a_message(fmu):
    from sstruct_fmpy import STATUS, status_of

    with Beam(fmu) as beam:
        beam.initialize()
        state = beam.slave.getFMUstate()
        blob = bytes(beam.slave.serializeFMUstate(state))
        beam.slave.freeFMUstate(state)
    truncated = blob[: len(blob) // 2]
    zeros = b"\x00" * len(blob)
    flipped = blob[:8] + bytes(b ^ 0xFF for b in blob[8:])  # header kept, body garbage
    longer = blob + b"\x01"
    for bad in (truncated, zeros, flipped, longer):
        with Beam(fmu) as beam:  # a fresh instance each: a refusal may put it in Error
            beam.initialize()
            assert status_of(lambda: beam.slave.deSerializeFMUstate(bad)) >= STATUS["Error"]
            assert any(m.status >= STATUS["Error"] for m in beam.log), "refused without a logged reason"
