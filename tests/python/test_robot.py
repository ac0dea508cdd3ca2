"""Issue 18 through FMPy on the real zipped FMUs: the robot at the clamp (mass, servo, collision
detection, reaction, controlled stop, brakes) and the clamped body region, in FMI 2.0 and 3.0
Co-Simulation and in FMI 2.0 Model Exchange (CVode, the detection and the stop's start and end
found by FMPy's event loop on the FMU's event indicators).

The clamped case (the hand against a wall, the study's rigid link, a stiff servo, force
detection) has a closed form: the robot presses on at v_R until F_c = F_detect, for t_react
more, then stops over v_R²/(2 a_brake); the wall holds, so the peak and the held force are
``F_detect + K_H v_R t_react + K_H v_R²/(2 a_brake)`` (tests/model_robot.rs argues the 2 %).
"""

from __future__ import annotations

import math

import numpy as np
from fmpy import simulate_fmu

HAND = (0.6, 75e3)
OUT = ["F_c", "F_c_max", "F_c_end", "detected", "stopped", "t_detect", "d_R", "v_R_now", "E_balance"]
V_R, F_DETECT, T_REACT, A_BRAKE, D_H = 0.05, 20.0, 0.02, 5.0, 1e-3
#: the study's rigid link and clamp (sstruct_study/designs.py), the robot on, the hand clamped
CLAMPED = {
    "contact": True, "clamped": True, "m_H": HAND[0], "K_H": HAND[1], "v_H": 0.0, "d_H": D_H,
    "k_gnd_l": 1e9, "k_gnd_r": 1e7, **{f"k[{i}]": 1e7 for i in range(1, 6)}, "g": 0.0,
    "robot": True, "omega_R": 1e4, "F_R_max": 1e9, "v_R": V_R, "F_detect": F_DETECT,
    "t_react": T_REACT, "a_brake": A_BRAKE, "h_int": 2e-6, "locate_events": True,
}
FORMULA = F_DETECT + HAND[1] * V_R * T_REACT + HAND[1] * V_R**2 / (2 * A_BRAKE)
STOP = D_H / V_R + F_DETECT / (HAND[1] * V_R) + T_REACT + V_R / A_BRAKE + 0.01


def check_clamped(res):
    last = res[-1]
    assert last["detected"] and last["stopped"]
    assert abs(last["F_c_max"] / FORMULA - 1) <= 0.02, (last["F_c_max"], FORMULA)
    assert abs(last["F_c_end"] / FORMULA - 1) <= 0.02, (last["F_c_end"], FORMULA)
    # F_c_end is 0 until the brakes hold, then the contact force
    held = res["stopped"].astype(bool)
    assert np.all(res["F_c_end"][~held] == 0.0) and np.allclose(res["F_c_end"][held], res["F_c"][held])
    # the travel: the gap plus the hand's compression, F/K_H (the rigid link's own give is 1/240
    # of the hand's, sstruct_study/designs.py)
    assert abs(last["d_R"] / (D_H + last["F_c_end"] / HAND[1]) - 1) <= 0.01
    # the energy balance with the drive's work and the brakes (1e-6 J, as test_collision.py)
    assert np.max(np.abs(res["E_balance"] - res["E_balance"][0])) < 1e-6


def test_clamped_stop_in_co_simulation_fmi2_and_fmi3(fmu_path, fmu3_path):
    runs = []
    # FMI 3.0 sets the per-joint family k as one array
    fmi3 = {k: v for k, v in CLAMPED.items() if not k.startswith("k[")} | {"k": [1e7] * 5}
    for path, start in ((fmu_path, CLAMPED), (fmu3_path, fmi3)):
        res = simulate_fmu(str(path), fmi_type="CoSimulation", stop_time=STOP, output_interval=1e-3,
                           start_values=start, output=OUT)
        check_clamped(res)
        runs.append(res)
    # the same core behind both versions: the same bits
    for name in OUT:
        assert np.array_equal(runs[0][name], runs[1][name]), name


def test_model_exchange_finds_detection_and_the_stop_as_events(fmu_path):
    # a transient hit of a free hand at rest with the S-structure and a yield switch on its
    # joints: ME (CVode) against the located Co-Simulation. CVode's error control at rtol 1e-10
    # keeps the trajectories within ~1e-8 of each other; the detection time, a root of an
    # indicator crossing zero at a rate of order 1 rad/s, then agrees to 1e-6 s
    start = {
        "contact": True, "m_H": HAND[0], "K_H": HAND[1], "v_H": 0.0, "d_H": D_H,
        **{f"alpha_stop[{i}]": 0.05 for i in range(1, 6)}, "k_stop": 1e4,
        "robot": True, "v_R": 0.3, "alpha_detect": 3e-3, "t_react": 0.01, "a_brake": 20.0,
    }
    stop = 0.05
    cs = simulate_fmu(str(fmu_path), fmi_type="CoSimulation", stop_time=stop, output_interval=1e-3,
                      start_values={**start, "locate_events": True}, output=OUT)
    me = simulate_fmu(str(fmu_path), fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10,
                      stop_time=stop, output_interval=1e-3, start_values=start, output=OUT, record_events=True)
    for res in (cs, me):
        assert res[-1]["detected"] and res[-1]["stopped"]
    t_cs, t_me = cs[-1]["t_detect"], me[-1]["t_detect"]
    assert 0.0 < t_cs < 0.02 and abs(t_me - t_cs) <= 1e-6, (t_cs, t_me)
    # the stop's start (t_detect + t_react) and end (v_R/a_brake later) are events FMPy handled
    t = me["time"]
    events = t[1:][np.diff(t) == 0]
    for t_event in (t_me, t_me + 0.01, t_me + 0.01 + 0.3 / 20.0):
        assert np.min(np.abs(events - t_event)) <= 1e-4, (t_event, events)
    assert abs(me[-1]["d_R"] / cs[-1]["d_R"] - 1) <= 1e-6
    # F_c on the output grid (ME samples its running maximum only at CVode's steps): the
    # trajectories agree to ~1e-8 m, K_H x 1e-8 m = 1e-3 N
    rows = [int(np.argmin(np.abs(me["time"] - t))) for t in cs["time"]]
    assert np.max(np.abs(me["time"][rows] - cs["time"])) <= 1e-9
    diff = np.max(np.abs(me["F_c"][rows] - cs["F_c"]))
    print(f"ME vs CS: F_c {diff:.2e} N, t_detect {t_me - t_cs:.2e} s")
    assert diff <= 1e-2, diff
    assert math.isfinite(me[-1]["E_balance"])
