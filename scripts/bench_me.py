#!/usr/bin/env python3
"""Model Exchange against Co-Simulation on the paper's rig (issue 16 item 6): wall time and
accuracy of FMPy's CVode driving the FMU's Model Exchange interface, beside FMPy driving its
Co-Simulation with located switches, both on the same zipped FMU, 1 s of the rig with output
every 1 ms. Not a test: it prints numbers.

Accuracy is the largest |y_tip - y_ref| over the output grid, y_ref the located CS core at
h_int = 1e-6 s (its error there is about 2e-15 m: fourth order from 2.3e-11 m at 1e-5 s).
Each configuration runs ``--repeats`` times, interleaved, and the minimum wall time is kept.
Usage: ``.venv/bin/python scripts/bench_me.py [--fmu fmu/sstruct.fmu] [--repeats 5]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from fmpy import simulate_fmu

RIG = {"impactor": True}


def cs(path, h_int):
    return simulate_fmu(
        path,
        fmi_type="CoSimulation",
        stop_time=1.0,
        output_interval=1e-3,
        start_values={**RIG, "locate_events": True, "h_int": h_int},
        output=["y_tip"],
    )


def me(path, rtol):
    return simulate_fmu(
        path,
        fmi_type="ModelExchange",
        solver="CVode",
        relative_tolerance=rtol,
        stop_time=1.0,
        output_interval=1e-3,
        start_values=RIG,
        output=["y_tip"],
        record_events=True,
    )


def at(res, times):
    """y_tip of an ME result at ``times`` (the nearest row; FMPy adds each event twice)."""
    t, first = np.unique(res["time"], return_index=True)
    j = np.clip(np.searchsorted(t, times), 1, len(t) - 1)
    j = np.where(np.abs(t[j - 1] - times) < np.abs(t[j] - times), j - 1, j)
    return res["y_tip"][first[j]]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fmu", default="fmu/sstruct.fmu")
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    ref_run = cs(a.fmu, 1e-6)
    ref, grid = ref_run["y_tip"], ref_run["time"]
    configs = [("CS located, h_int = 4e-5 s", lambda: cs(a.fmu, 4e-5)),
               ("CS located, h_int = 1e-5 s", lambda: cs(a.fmu, 1e-5))]
    configs += [(f"ME CVode, rtol = {r:.0e}", lambda r=r: me(a.fmu, r)) for r in (1e-6, 1e-8, 1e-10, 1e-11, 1e-12)]
    best = {name: float("inf") for name, _ in configs}
    err = {}
    for _ in range(a.repeats):
        for name, run in configs:
            t0 = time.perf_counter()
            res = run()
            best[name] = min(best[name], time.perf_counter() - t0)
            y = at(res, grid) if name.startswith("ME") else res["y_tip"]
            err[name] = float(np.max(np.abs(y - ref)))
    print(f"paper rig, 1 s, output every 1 ms; min wall time of {a.repeats} interleaved runs")
    for name, _ in configs:
        print(f"  {name:28s} {best[name] * 1e3:8.1f} ms   max |y_tip error| {err[name]:.2e} m")


if __name__ == "__main__":
    main()
