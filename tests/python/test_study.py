"""The collision study (issue 11 items 4 and 6) against the real collision FMU through FMPy.

Kept small on purpose (a couple of body regions, coarse grids): the bisection's tolerance is argued
from the question asked in each test, not from the study's 1 % default.
"""

from __future__ import annotations

import math
import subprocess
import sys

import pytest

from conftest import ROOT, joint_angle

sys.path.insert(0, str(ROOT))
from sstruct_study import designs as D  # noqa: E402
from sstruct_study.cases import THETA_VALID, Case  # noqa: E402
from sstruct_study.fmu import FmuBlob, run_case, run_static  # noqa: E402
from sstruct_study.iso import REGIONS, UnknownRegion, region, regions  # noqa: E402
from sstruct_study.runner import SerialRunner  # noqa: E402
from sstruct_study.search import Settings, make_case, permissible_speeds  # noqa: E402


@pytest.fixture(scope="module")
def blob(fmu_path):
    return FmuBlob.read(fmu_path)


@pytest.fixture(scope="module")
def rigid(blob):
    return D.rigid(blob)


@pytest.fixture(scope="module")
def s_design(blob):
    return D.s_structure(blob)


# --- the ISO data --------------------------------------------------------------------------


def test_regions_table_follows_the_research_notes():
    assert len(REGIONS) == 12
    assert not region("skull").transient_permitted and not region("face").transient_permitted
    for r in REGIONS.values():
        if r.transient_permitted:
            assert r.F_T == 2 * r.F_qs  # Table A.2's transient factor
    # the notes' "m_R -> infinity" column, computed there by hand from the same rows (3 decimals)
    for name, v in (("neck", 1.225), ("chest", 0.280), ("hand", 1.320), ("lower_leg", 0.123), ("thigh", 0.227)):
        assert round(region(name).v_rigid(), 3) == v


def test_validity_bound_is_the_fmus(blob):
    """The study flags against the FMU's own documented bound (constant output theta_valid)."""
    from sstruct_study.fmu import start_values

    assert start_values(blob, ["theta_valid"])["theta_valid"] == THETA_VALID


def test_unknown_region_lists_the_valid_names():
    with pytest.raises(UnknownRegion) as e:
        regions("hand,nose")
    assert "'nose'" in str(e.value)
    for name in REGIONS:
        assert name in str(e.value)


@pytest.mark.parametrize(
    "field, value",
    [("m_H", 0.0), ("m_H", -1.0), ("K_H", 0.0), ("K_H", -5e4), ("v_H", 0.0), ("v_H", -0.5), ("v_H", math.nan)],
)
def test_non_positive_inputs_refused_by_name(rigid, field, value):
    kw = dict(design=rigid, region="hand", m_H=0.6, K_H=75e3, v_H=1.0)
    kw[field] = value
    with pytest.raises(ValueError, match=field):
        Case(**kw)


def test_cli_refuses_bad_input_by_name(fmu_path, tmp_path):
    def cli(*args):
        return subprocess.run([sys.executable, "-m", "sstruct_study", *args], cwd=ROOT, capture_output=True, text=True)

    r = cli("study", "--fmu", str(fmu_path), "--regions", "hand,nose", "--out", str(tmp_path))
    assert r.returncode == 2 and "unknown body region 'nose'" in r.stderr and "lower_leg" in r.stderr
    r = cli("study", "--fmu", str(fmu_path), "--v-range", "0,4", "--out", str(tmp_path))
    assert r.returncode == 2 and "--v-range speeds must be > 0" in r.stderr
    for spec, what in (("pad:0:75:280", "m_H"), ("pad:-1:75:280", "m_H"), ("pad:0.6:0:280", "K"), ("pad:0.6:75:-280", "F_")):
        r = cli("study", "--fmu", str(fmu_path), "--regions", "hand", "--custom-region", spec, "--out", str(tmp_path))
        assert r.returncode == 2 and f"body region 'pad': {what}" in r.stderr, r.stderr
    r = cli("study", "--fmu", str(fmu_path), "--k-stop", "-3", "--out", str(tmp_path))
    assert r.returncode == 2 and "--k-stop" in r.stderr
    assert not any(tmp_path.iterdir())  # refused before anything ran


# --- single cases ----------------------------------------------------------------------------


def test_rigid_link_approaches_the_energy_bound(blob, rigid):
    """max F_c <= v sqrt(m_H K_H) always; for the rigid link on the stiff clamp the link's tip
    compliance (0.55 m^2/K_RIGID + clamp = 6e-8 m/N) is 1/230 of the hand's (1.3e-5 m/N) and the
    tip link's mass (~0.1 kg) is small against the hand's (0.6 kg): the peak is within a few
    percent of the bound, and it must be below it (energy)."""
    hand = region("hand")
    for v in (0.3, 1.0):
        res = run_case(blob, make_case(rigid, hand, v, Settings(horizon=0.1), "t"))
        assert res.ok, res.reason
        bound = v * math.sqrt(hand.m_H * hand.K)
        assert res.F_c_max <= bound * (1 + 1e-9)
        # 0.2 % from the link's compliance, less from its mass (0.1 kg tip link, struck first):
        # 2 % leaves room for both and still fails a link that is not rigid (the S-structure: 0.26)
        assert res.F_c_max >= 0.98 * bound, (res.F_c_max, bound)
        assert res.theta_max < 1e-2  # rigid: the link barely turns


def test_stopping_at_separation_misses_no_peak(blob, rigid, s_design):
    """The study stops a case once the body has separated and moves away; running the same case
    to the horizon must give the same maxima (to the last bit: they are maxima over substeps
    that both runs share up to the stop, and nothing later exceeds them)."""
    for d, name, v in ((rigid, "hand", 1.0), (s_design, "hand", 1.0), (s_design, "chest", 0.3)):
        c = make_case(d, region(name), v, Settings(horizon=1.0), "t")
        early = run_case(blob, c)
        full = run_case(blob, Case(**{**c.__dict__, "stop_at_separation": False}))
        assert early.ok and full.ok, (early.reason, full.reason)
        assert early.t_end < full.t_end
        assert (early.F_c_max, early.theta_max, early.alpha_max) == (full.F_c_max, full.theta_max, full.alpha_max), (d.name, name)


def test_substep_resolves_the_peak(blob, rigid):
    """Halving h_int changes the rigid link's peak force by far less than the 1 % bisection
    tolerance of the study (RK4: the error falls 16-fold per halving)."""
    c = make_case(rigid, region("hand"), 1.0, Settings(horizon=0.1), "t")
    half = D.Design(rigid.name, rigid.params, rigid.h_int / 2)
    a = run_case(blob, c)
    b = run_case(blob, Case(**{**c.__dict__, "design": half}))
    assert abs(a.F_c_max - b.F_c_max) <= 1e-3 * b.F_c_max


def test_a_diverging_case_is_a_failed_row_and_the_study_goes_on(blob):
    """Without end stops the soft S-structure is pushed past the model's range by a heavy body:
    the FMU refuses the step (Discard, angles beyond pi/2) and the case is a failed row with the
    FMU's reason; the sweep's other cases still run."""
    nostops = D.s_structure(blob, None, None, D.K_STOP, name="no stops")
    thigh = region("thigh")
    res = [run_case(blob, make_case(nostops, thigh, v, Settings(horizon=2.0), "t")) for v in (0.05, 3.0)]
    assert not res[1].ok and res[1].reason
    assert not res[1].valid
    assert res[0].ok or res[0].reason  # the slow one ran (ok or its own reason)


# --- bisection ----------------------------------------------------------------------------


def test_rigid_bisection_finds_the_iso_speed(blob, rigid):
    """For the rigid link the permissible speed is F_T/sqrt(m_H K) up to the link's small
    compliance and mass (peak within a few % of the bound, above): the bisection at rtol 2 %
    must bracket a speed at or a little above the ISO value, with F(v_perm) < F_T <= F(v_hi)."""
    regs = [region("hand"), region("skull")]
    s = Settings(horizon=0.2, f_lo=0.5, f_hi=4.0, n_speeds=5, rtol=0.02)
    speeds, sweep, bis = permissible_speeds(SerialRunner(progress=False), blob, [rigid], regs, s)
    hand, skull = speeds
    assert skull.status == "not permitted"
    assert hand.status == "ok", hand
    assert hand.at.F_c_max < region("hand").F_T <= hand.hi.F_c_max
    assert hand.v_hi - hand.v_perm <= 0.02 * hand.v_perm
    v_iso = region("hand").v_rigid()
    assert v_iso * (1 - 0.02) <= hand.v_perm <= v_iso * 1.1
    assert len(sweep) == 5 and len(bis) == hand.n_cases - 5


# --- statics: the optimizer's constraint ---------------------------------------------------


def test_static_deflection_from_the_fmu_matches_model_md(blob, s_design):
    """The optimizer's stiffness constraint is the FMU's static initialisation; MODEL.md's closed
    form (joints decouple: M_i(alpha_i) = -Mb_i) is the oracle, to the Newton solver's tolerance
    (far below the 0.5 mm limit's resolution)."""
    from sstruct_study.fmu import start_values

    n = 6
    names = ["l", "m", "g"] + [f"{f}[{i}]" for f in ("f", "k") for i in range(1, n)]
    p = {**start_values(blob, names), **dict(s_design.params)}
    for t_r in (0.0, 1.0, 5.0):
        r = run_static(blob, D.static_cases(s_design, t_r)[1])
        assert r.ok, r.reason
        y_l = -(n * p["m"] * p["g"] + t_r) / p["k_gnd_l"]
        theta = -(t_r * n * p["l"] + p["m"] * p["g"] * p["l"] * n * n / 2) / p["k_gnd_r"]
        tip = y_l
        for k in range(1, n + 1):
            tip += p["l"] * theta
            if k < n:
                mb = t_r * (n - k) * p["l"] + p["m"] * p["g"] * p["l"] * (n - k) ** 2 / 2
                # below the stops (checked), the joint law of Eq. 1 with the FMU's defaults
                a = joint_angle(-mb, p[f"M0[{k}]"], p[f"f[{k}]"], p[f"k[{k}]"])
                assert abs(a) < D.ALPHA_STOP or t_r > 3
                theta += a
        if t_r < 3:  # below yield the stops are not reached and the closed form holds
            assert r.y_tip == pytest.approx(tip, abs=1e-9)


def test_results_beyond_the_small_angle_bound_are_flagged_everywhere(blob, tmp_path):
    """With soft rubber bumpers (k_stop = 1000 N m/rad) the chest pushes the links past the 0.4 rad
    bound below its transient limit: every such case is valid = False in cases.csv, the
    permissible speed found there carries the flag in speeds.csv and a '!' in the printed table."""
    from sstruct_study.report import read_csv
    from sstruct_study.study import run_study

    soft = D.s_structure(blob, None, 0.05, 1000.0, name="soft bumpers")
    s = Settings(f_lo=1.0, f_hi=4.0, n_speeds=3, rtol=0.1)
    res = run_study(SerialRunner(progress=False), blob, [soft], [region("chest")], s, tmp_path, n_traces=0)
    cases = read_csv(tmp_path / "cases.csv")
    over = [c for c in cases if c["status"] == "ok" and float(c["theta_max"]) > THETA_VALID]
    assert over, "expected cases beyond the bound"
    assert all(c["valid"] == "False" for c in over)
    assert all(c["valid"] == "True" for c in cases if c["status"] == "ok" and float(c["theta_max"]) <= THETA_VALID)
    (sp,) = read_csv(tmp_path / "speeds.csv")
    assert float(sp["theta_max"]) > THETA_VALID and sp["valid"] == "False" and sp["flag"].startswith("INVALID")
    assert " !" in (tmp_path / "speeds.txt").read_text()
    assert not res.speeds[0].valid
    for f in ("force_vs_speed.png", "permissible_speed.png"):
        assert (tmp_path / f).stat().st_size > 10_000


def test_exact_kinematics_trust_a_case_past_the_small_angle_bound(blob):
    """--kinematics exact (issue 17): the S-structure without stops hit by the hand at 2 m/s
    bends past 0.4 rad (≈ 0.52 rad); the small-angle case is flagged invalid, the same case in the exact kinematics is
    valid (its bound is the fold-back at pi/2, the FMU's theta_limit there), and its peak force
    is its own (the exact chain's, not the small-angle one's)."""
    from sstruct_study.cases import THETA_FOLD, theta_limit

    nostops = D.s_structure(blob, None, None, D.K_STOP, name="no stops")
    exact = D.with_kinematics(nostops, "exact")
    assert exact.param("kinematics") == 2 and theta_limit(exact) == THETA_FOLD
    assert D.with_kinematics(nostops, "small_angle") == nostops
    hand = region("hand")
    small_res, exact_res = (run_case(blob, make_case(d, hand, 2.0, Settings(horizon=1.0), "t")) for d in (nostops, exact))
    assert small_res.ok and exact_res.ok, (small_res.reason, exact_res.reason)
    assert small_res.theta_max > THETA_VALID and not small_res.valid
    assert THETA_VALID < exact_res.theta_max < THETA_FOLD and exact_res.valid
    assert exact_res.F_c_max != small_res.F_c_max
