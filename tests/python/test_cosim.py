"""A system-level co-simulation through FMU2Slave: the paper's drop mass simulated OUTSIDE the FMU
(in this Python master, demo/sstruct_fmpy.py's DropMass: same m_d, k_d, c_d, drop height and
pull-only cable law as the built-in impactor) feeding T_r from y_tip, v_tip, against the FMU's
built-in impactor (exact coupling inside RK4).

The predicted coupling error. The master samples y_tip, v_tip at t_k, computes the cable force
F_k and holds it over [t_k, t_k + H] for both the beam (T_r) and the mass (explicit, Jacobi,
zero-order hold). Both receive the same impulse F_k H, so momentum is exchanged exactly, but the
held force lags the true one by F'(t)(t - t_k), on average F' H/2: the coupling acts as a delay
of H/2, and a delayed force produces, to first order, a response shifted by that delay. So:

- while the cable is taut the force error grows by about (H/2) max|dF_d/dt| per taut phase; the
  largest error comes early in the second taut phase (t ~ 0.31 s), after the delays of the first
  phase and the re-tautening have added up, so the prediction is err_F_d <= 2 (H/2) max|dF_d/dt|
  = H max|dF_d/dt| (max|dF_d/dt| ~ 870 N/s, k_d times the ~2.2 m/s impact speed: 0.087 N at
  H = 1e-4 s, 0.7 % of the 12.6 N peak); likewise err_y_tip <= H max|v_tip|;
- the switching times (taut/slack) shift by the same delay, amplified where the cable goes taut
  slowly (relative speed ~0.5 m/s at the second impact against 2.2 m/s at the first): within 5 H;
- the error is first order in H: halving H halves it (observed order 1 within 0.85..1.15; the
  O(H^2) remainder is ~H |F''/F'| ~ 1e-4 s * 40 1/s, under 1 % of the leading term).

In the few samples where one cable is taut and the other not yet, the forces differ by the jump
c_d de/dt (1.1 N at the first impact, 0.27 N at the second) whatever H; compare_cosim leaves them
out of err_F_d and measures them as the event shift instead.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from sstruct_fmpy import compare_cosim, cosimulate_drop, run_builtin

STOP = 1.0
NAMES = ["y_tip", "v_tip", "F_d"]


def coupling_error(fmu, h: float) -> dict:
    ref = run_builtin(fmu, h, STOP, NAMES, {"impactor": True})
    co = cosimulate_drop(fmu, h, STOP)
    assert np.array_equal(ref["time"], co["time"])
    return {**compare_cosim(ref, co, h), "ref": ref, "co": co}


@pytest.fixture(scope="module")
def runs(fmu):
    """Coupling errors at H = 2e-4 and 1e-4 s, each run once for the module."""
    return {h: coupling_error(fmu, h) for h in (2e-4, 1e-4)}


def test_drop_mass_in_the_master_matches_the_builtin_impactor_within_the_coupling_error(runs):
    h = 1e-4
    r = runs[h]
    assert 500 < r["max_dF_dt"] < 2000, r["max_dF_dt"]  # the paper's impact: k_d * 2.2 m/s ~ 880 N/s
    predicted = h * r["max_dF_dt"]
    assert r["err_F_d"] <= predicted, (r["err_F_d"], predicted)
    # a prediction of the right size, not a loose bound: at least a quarter of it is seen
    assert r["err_F_d"] >= 0.25 * predicted
    assert r["err_y_tip"] <= h * r["max_v_tip"], (r["err_y_tip"], h * r["max_v_tip"])
    assert r["err_peak_F_d"] <= predicted
    # the same sequence of cable events (taut 0.225 s, slack, taut, slack ~0.62 s, taut ~0.86 s)
    assert r["events"] == 5 and r["event_shift"] <= 5 * h + 1e-12, r["event_shift"]
    t = r["co"]["time"]
    assert abs(t[np.argmax(r["co"]["F_d"] > 0)] - 0.225) <= h + 1e-12


def test_coupling_error_is_first_order_in_the_communication_step(runs):
    e2, e1 = runs[2e-4]["err_F_d"], runs[1e-4]["err_F_d"]
    order = math.log(e2 / e1) / math.log(2.0)
    assert 0.85 < order < 1.15, (e2, e1, order)
