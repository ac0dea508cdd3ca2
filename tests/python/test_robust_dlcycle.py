"""Load/unload cycles through FMPy (issue 6, item 3).

FMPy's ``FMU2Slave`` dlopens the FMU's binary when it is created and dlcloses it in
``freeInstance()``. 1,000 cycles of load -> instantiate -> initialise -> step -> free (unload) in
this one Python process, on the real zipped FMU: every cycle must give the same result bit for
bit (no state survives an unload), the binary must really be unmapped after each unload
(``/proc/self/maps``; no ``-z nodelete``, no thread-local destructor pinning it), and the
resident set after the last cycle must be within 10 MiB of the one after the first.
"""

from __future__ import annotations

import os
import resource
import struct
import sys
from pathlib import Path

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

CYCLES = 1000
STEPS = 20
RSS_LIMIT = 10 * 1024 * 1024  # bytes, issue 6


def rss_bytes() -> int:
    """Current resident set size of this process (bytes), from /proc/self/statm."""
    with open("/proc/self/statm") as f:
        resident_pages = int(f.read().split()[1])
    return resident_pages * resource.getpagesize()


def mapped(path: Path) -> bool:
    """Whether `path` is mapped into this process."""
    real = str(path.resolve())
    with open("/proc/self/maps") as f:
        return any(real in line for line in f)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self")
def test_thousand_load_unload_cycles_through_fmpy(fmu_path, tmp_path):
    unzipdir = Path(extract(str(fmu_path), str(tmp_path / "unzipped")))
    md = read_model_description(str(unzipdir))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    so = unzipdir / "binaries" / "linux64" / "sstruct.so"
    assert so.is_file()

    def cycle(k: int) -> float:
        fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=str(unzipdir),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=f"cycle{k}",
        )
        assert mapped(so), "FMPy did not load the binary"
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmu.setReal([vr["T_r"]], [1.0])
        t = 0.0
        for i in range(STEPS):
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=1e-3)
            t = (i + 1) * 1e-3
        (y,) = fmu.getReal([vr["y_tip"]])
        fmu.terminate()
        fmu.freeInstance()  # fmi2FreeInstance, then dlclose
        assert not mapped(so), f"cycle {k}: the binary is still mapped after freeInstance()"
        return y

    cwd = os.getcwd()  # FMPy changes into the binary's folder while loading
    try:
        y_first = cycle(0)
        rss_first = rss_bytes()
        for k in range(1, CYCLES):
            y = cycle(k)
            assert struct.pack("<d", y) == struct.pack("<d", y_first), (
                f"cycle {k}: y_tip = {y!r}, cycle 0 gave {y_first!r}"
            )
        rss_last = rss_bytes()
    finally:
        os.chdir(cwd)
    drift = rss_last - rss_first
    # recorded in the test output (pytest -rA / the junit report keep stdout of a test)
    print(
        f"robust_dlcycle (FMPy): {CYCLES} cycles, y_tip = {y_first!r}, RSS after first "
        f"{rss_first // 1024} KiB, after last {rss_last // 1024} KiB, drift {drift // 1024} KiB"
    )
    assert drift <= RSS_LIMIT, f"RSS grew by {drift / 2**20:.1f} MiB over {CYCLES} cycles"
