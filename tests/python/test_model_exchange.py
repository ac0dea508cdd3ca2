"""FMI 2.0 Model Exchange through FMPy: CVode (SUNDIALS, as FMPy ships it) integrates the real
zipped FMU with its own error control, and FMPy's event loop finds the cable's switches with
CVode's root finder on the FMU's event indicators. The reference is the FMU's own Co-Simulation
with ``locate_events`` (RK4 at 1e-5 s, switches located to a few ulps: 2.3e-11 m from the
converged solution on the rig, docs/model.md), run through FMPy as well.

Tolerances: CVode at ``relative_tolerance = 1e-11`` keeps its local error below 1e-11 of each
state's nominal (FMPy passes ``rtol * nominal`` as the absolute tolerance); the global error it
accumulates over a second of a stiff, damped beam stays well below 1e-7 m, the issue's bound. A
switch is a root of an indicator that crosses zero with a slope of order 1 m/s (the cable taut
at 2.2 m/s), so CVode's root finder, converging to a few ulps of time, puts it within 1e-6 s of
the located core's as long as the trajectories agree to 1e-7 m.
"""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

OUT = ["y_tip", "e_d", "v_tip", "v_m"]
RIG = {"impactor": True}  # the paper's rig: the built-in impactor on


def me_run(path, stop, start_values, rtol=1e-11, output_interval=1e-3):
    return simulate_fmu(
        str(path),
        fmi_type="ModelExchange",
        solver="CVode",
        relative_tolerance=rtol,
        stop_time=stop,
        output_interval=output_interval,
        start_values=start_values,
        output=OUT,
        record_events=True,
    )


def cs_run(path, stop, start_values, output_interval=1e-3):
    return simulate_fmu(
        str(path),
        fmi_type="CoSimulation",
        stop_time=stop,
        output_interval=output_interval,
        start_values={**start_values, "locate_events": True},
        output=OUT,
    )


def at(res, times, name="y_tip"):
    """``name`` of an ME result at ``times``: the row nearest each time (FMPy records the
    output grid, plus each event's instant twice; an event a few ulps from a grid point stands
    for it), which must be within 1e-9 s of it."""
    t, first = np.unique(res["time"], return_index=True)
    j = np.clip(np.searchsorted(t, times), 1, len(t) - 1)
    j = np.where(np.abs(t[j - 1] - times) < np.abs(t[j] - times), j - 1, j)
    assert np.max(np.abs(t[j] - times)) <= 1e-9
    return res[name][first[j]]


def event_times(res):
    """Times FMPy recorded twice: the events it handled."""
    t = res["time"]
    return t[1:][np.diff(t) == 0]


def cable_switches(res, k_d, c_d):
    """The located core's cable switches from a fine CS result: roots of the elongation e and,
    while taut, of the damper force k_d e + c_d de/dt, by linear interpolation (error of order
    dt² e''/e' ≈ 1e-10 s at dt = 1e-5 s)."""
    t, e = res["time"], res["e_d"]
    pull = k_d * e + c_d * (res["v_tip"] - res["v_m"])
    roots = []
    for g, taut_only in ((e, False), (pull, True)):
        s = np.sign(g)
        for i in np.nonzero(s[:-1] * s[1:] < 0)[0]:
            if taut_only and min(e[i], e[i + 1]) <= 0:
                continue
            roots.append(t[i] - g[i] * (t[i + 1] - t[i]) / (g[i + 1] - g[i]))
    return np.sort(np.array(roots))


def test_the_fmu_offers_model_exchange_beside_co_simulation(fmu_path):
    md = read_model_description(str(fmu_path), validate=True)
    assert md.modelExchange.modelIdentifier == "sstruct"
    assert md.coSimulation.modelIdentifier == "sstruct"
    assert md.numberOfEventIndicators == 6 + 4
    states = [d.variable.derivative.name for d in md.derivatives]
    nodes = [f"p[{k}]" for k in range(7)] + [f"v[{k}]" for k in range(7)]
    assert states == nodes + ["y_m", "v_m", "E_diss", "W_ext", "y_H", "v_H_now",
                              "y_R", "v_R_now", "W_drive", "v_cmd", "t_since_detect", "t_clock"]
    assert md.modelExchange.providesDirectionalDerivative


def against_the_located_core(path, stop, start, label, output_interval=1e-3):
    """CVode's run against the same FMU's located CS run, at the CS output points: returns the
    ME result, the CS result and the largest |y_tip| difference (m), printed."""
    me = me_run(path, stop, start, output_interval=output_interval)
    cs = cs_run(path, stop, start, output_interval=output_interval)
    err = np.max(np.abs(at(me, cs["time"]) - cs["y_tip"]))
    print(f"{label}, {stop} s: max |y_tip(ME, CVode) - y_tip(CS, located)| = {err:.3e} m")
    return me, cs, err


def rig_against_the_located_core(path, label):
    """The paper rig over 1 s against the located core, within 1e-7 m; returns the ME result."""
    me, _, err = against_the_located_core(path, 1.0, RIG, f"{label} rig")
    assert err <= 1e-7
    return me


def test_cvode_on_the_paper_rig_matches_the_located_core(fmu_path):
    me = rig_against_the_located_core(fmu_path, "FMI 2.0")
    # every cable switch where the located core has one, within 1e-6 s
    fine = cs_run(fmu_path, 1.0, RIG, output_interval=1e-5)
    md = read_model_description(str(fmu_path))
    p = {v.name: float(v.start) for v in md.modelVariables if v.start is not None and v.type == "Real"}
    want = cable_switches(fine, p["k_d"], p["c_d"])
    got = event_times(me)
    print(f"switches: ME {got}, located core {want}")
    assert len(want) >= 3 and len(got) == len(want)
    print(f"largest switch-time difference {np.max(np.abs(got - want)):.2e} s")
    assert np.max(np.abs(got - want)) <= 1e-6


@pytest.mark.parametrize("links", [2, 50])
def test_cvode_matches_the_located_core_at_other_sizes(build_fmu, links):
    me, _, err = against_the_located_core(build_fmu(links), 0.3, RIG, f"N = {links}")
    assert err <= 1e-7
    assert len(event_times(me)) >= 1


def test_cvode_on_a_long_beam(build_fmu):
    # N = 600 (1 206 states): no gravity (the default 60 m beam would sag past the model), the
    # straight beam at rest released under a 10 mN tip load, 2 ms
    start = {"g": 0.0, "init_static": False, "T_r": 0.01}
    _, cs, err = against_the_located_core(build_fmu(600), 2e-3, start, "N = 600", 1e-4)
    moved = np.max(np.abs(cs["y_tip"] - cs["y_tip"][0]))
    print(f"N = 600: the tip moves {moved:.3e} m")
    assert moved > 1e-7  # the comparison is not of two beams at rest
    assert err <= 1e-7


# ---- FMI 3.0: the same Model Exchange in fmu/sstruct-fmi3.fmu, N structural (FMPy's
# simulate_fmu never enters Configuration Mode, so these run at the default N = 6; another N
# is covered in process by tests/fmi3_exchange.rs) ----


def test_the_fmi3_fmu_offers_model_exchange_beside_co_simulation(fmu3_path):
    md = read_model_description(str(fmu3_path), validate=True)
    assert md.modelExchange.modelIdentifier == "sstruct"
    assert md.coSimulation.modelIdentifier == "sstruct"
    assert md.modelExchange.providesAdjointDerivatives  # FMPy reads no FMI 3.0 directional flag
    assert md.numberOfContinuousStates == 2 * 7 + 12
    assert md.numberOfEventIndicators == 6 + 4
    states = [d.variable.derivative.name for d in md.derivatives]
    assert states == ["p", "v", "y_m", "v_m", "E_diss", "W_ext", "y_H", "v_H_now",
                      "y_R", "v_R_now", "W_drive", "v_cmd", "t_since_detect", "t_clock"]
    assert [e.variable.name for e in md.eventIndicators] == ["z"]


def test_fmi3_cvode_on_the_paper_rig_matches_the_located_core(fmu3_path):
    me = rig_against_the_located_core(fmu3_path, "FMI 3.0")
    # the cable's switches are handled as events, as in FMI 2.0
    assert len(event_times(me)) >= 3
