"""Instance life cycle: reset, several instances in one process, many load/free cycles."""

from __future__ import annotations

import gc

import numpy as np
from sstruct_fmpy import Beam, Fmu

NAMES = ["y_tip", "v_tip", "F_d", "alpha[1]", "alpha[3]", "alpha[5]", "E_kin", "E_balance"]
H = 1e-3


def record(beam: Beam, steps: int) -> np.ndarray:
    rows = [beam.get_all(NAMES)]
    for k in range(1, steps + 1):
        beam.step_to(k * H)
        rows.append(beam.get_all(NAMES))
    return np.array(rows)


RIG = {"impactor": True}
STEPS = 350  # through the first impact (taut at 0.225 s, peak force at 0.247 s)


def test_reset_then_rerun_equals_a_fresh_instance(fmu):
    with Beam(fmu, name="fresh") as fresh:
        fresh.initialize(RIG)
        expected = record(fresh, STEPS)
    with Beam(fmu, name="reused") as beam:
        # a first, different life: other parameters, an input, a few steps, terminate
        beam.initialize({"impactor": True, "m_d": 0.5, "c0": 0.1})
        beam.set(T_r=1.5)
        record(beam, 50)
        beam.slave.terminate()
        beam.slave.reset()
        beam.time = 0.0
        beam.initialize(RIG)  # reset restores every start value: m_d, c0 and T_r back to default
        again = record(beam, STEPS)
    assert np.array_equal(expected, again), np.max(np.abs(expected - again))
    assert np.ptp(expected[:, 0]) > 1e-2  # a real impact


def test_two_instances_with_different_parameters_do_not_interfere(fmu):
    light, heavy = {"impactor": True}, {"impactor": True, "m_d": 0.33, "M0[1]": 3.5}
    solo = {}
    for name, par in (("light", light), ("heavy", heavy)):
        with Beam(fmu, name=name) as b:
            b.initialize(par)
            solo[name] = record(b, STEPS)
    a, b = Beam(fmu, name="light"), Beam(fmu, name="heavy")
    try:
        a.initialize(light)
        b.initialize(heavy)
        rows = {"light": [a.get_all(NAMES)], "heavy": [b.get_all(NAMES)]}
        for k in range(1, STEPS + 1):  # interleaved, step for step
            a.step_to(k * H)
            b.step_to(k * H)
            rows["light"].append(a.get_all(NAMES))
            rows["heavy"].append(b.get_all(NAMES))
    finally:
        a.free()
        b.free()
    for name in solo:
        assert np.array_equal(solo[name], np.array(rows[name])), name
    # and the two really differ (a heavier mass pulls harder)
    assert solo["heavy"][:, 2].max() > 1.05 * solo["light"][:, 2].max()  # 13.6 N vs 12.6 N


def rss_kib() -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS")


def test_200_load_instantiate_free_cycles_do_not_crash_or_leak(build_fmu, tmp_path):
    # N = 50. Measured here: 50 instances kept alive cost 1.7 MiB (~35 KiB each, FMPy's ctypes
    # wrapper included; the FMU side alone, parameters + state + RK4 stages + operators for 51
    # nodes, is ~10 KiB), while this free-everything loop grows RSS by ~64 KiB between cycles 50
    # and 200 (allocator settling). A 1 MiB bound is 16x that noise and is crossed by any leak of
    # >= 7 KiB per cycle, i.e. by leaking the FMU's instance. The library is mapped once whether
    # dlclose unmaps it or not (-z nodelete), so reloading it is not growth.
    fmu = Fmu(build_fmu(50), unzipdir=tmp_path / "n50")
    samples = {}
    for cycle in range(1, 201):
        beam = Beam(fmu, name=f"cycle{cycle}", logging_on=False)  # FMU2Slave dlopens the binary
        beam.initialize({"impactor": True})
        for k in range(1, 4):
            beam.step_to(k * H)
        assert np.isfinite(beam.get("y_tip"))
        beam.slave.terminate()
        beam.free()  # fmi2FreeInstance, then FMPy dlcloses the library
        if cycle in (50, 200):
            gc.collect()
            samples[cycle] = rss_kib()
    growth = samples[200] - samples[50]
    assert growth < 1024, f"RSS grew by {growth} KiB over 150 cycles"
