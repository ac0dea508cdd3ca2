"""The robot study (issue 18, ``sstruct_study/robot.py``) on the real FMU: its rigid column equals
ISO/TS 15066's formula with the robot's mass plus the link's, a clamped case follows the closed
form of a stop against a wall, the S-structure's yield switch stops the robot where a force
sensor cannot see the contact, and bad robot settings are refused by name. Lean: one region per
check, a few runs each."""

from __future__ import annotations

import math
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from sstruct_study import robot as R
from sstruct_study.iso import region

ROOT = Path(__file__).resolve().parents[2]
HAND = region("hand")
M_LINK = 6 * 0.098


def test_the_rigid_column_is_the_ts_formula_with_m_r_plus_m_link(fmu_path):
    # a free robot mass (omega_R = 0), no detection, the body free and at rest: ISO's two-body
    # model with m_R + m_link; 1 % (the bound: the rigid link's own compliance costs
    # 0.2 % of the peak, its rotary inertia is left out of the formula), bisection to 0.2 %
    rb = replace(R.Robot(), omega_R=0.0)
    sim = R.permissible(fmu_path, R.FREE_RIGID, HAND, False, rb, 1.0, v_lo=1.0, v_hi=2.0, rtol=0.002)
    ts = R.ts_speed(HAND, rb, M_LINK, 1.0)
    assert abs(sim.v_perm / ts - 1) <= 0.01, (sim.v_perm, ts)
    # and nearer it than the m_R -> infinity speed of the study without the robot (1.4 % apart)
    assert abs(sim.v_perm / ts - 1) < abs(sim.v_perm / HAND.v_rigid() - 1)


def test_a_clamped_stop_follows_the_closed_form_and_the_yield_switch_stops_the_robot(fmu_path):
    v = 0.05
    stiff = replace(R.Robot(), omega_R=1e4, F_R_max=1e9)
    c = R.run(fmu_path, R.DESIGNS[0], HAND, v, True, stiff)
    formula = stiff.F_detect + HAND.K * v * stiff.t_react + HAND.K * v * v / (2 * stiff.a_brake)
    # 2 %: tests/model_robot.rs (the servo's velocity error integrated, 0.6 %)
    assert c.stopped and c.settled and abs(c.F_end / formula - 1) <= 0.02, (c.F_end, formula)
    # the S-structure: its yield switch detects the clamp at a few newtons and the robot stops
    # while the link still yields (the residual force is the yield load, ~3 N, Table 1); a force
    # threshold of 20 N sees nothing until the end stops engage, centimetres later
    rb = R.Robot()
    y = R.run(fmu_path, R.DESIGNS[1], HAND, v, True, rb)
    f = R.run(fmu_path, R.DESIGNS[2], HAND, v, True, rb)
    assert y.stopped and y.F_end < 5.0, y.F_end
    assert f.t_detect > 5 * y.t_detect and f.F_end > 5 * y.F_end, (f.t_detect, y.t_detect, f.F_end, y.F_end)


@pytest.mark.parametrize("field, value", [("m_R", 0.0), ("m_R", -1.0), ("a_brake", 0.0), ("t_react", -0.01), ("F_detect", math.nan)])
def test_bad_robot_settings_are_refused_by_name(field, value):
    with pytest.raises(ValueError, match=field):
        R.Robot(**{field: value})


def test_cli_refuses_a_bad_robot_value_by_name(fmu_path, tmp_path):
    r = subprocess.run([sys.executable, "-m", "sstruct_study", "study", "--robot", "--fmu", str(fmu_path), "--regions", "hand",
                        "--a-brake", "0", "--out", str(tmp_path)], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode != 0 and "a_brake" in r.stderr, r.stderr[-2000:]
