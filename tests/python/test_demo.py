"""The demonstration (demo/paper.py) run for real on the zipped FMU: the numbers its plots and its
printed summary show, checked against its CSVs and against physics computed here."""

from __future__ import annotations

import csv
import math
import re
import subprocess
import sys

import numpy as np
import pytest
from conftest import read_csv, real_starts, static_tip_height

PAPER_IMPACT_TIME = 0.225


@pytest.fixture(scope="module")
def demo(fmu_path, tmp_path_factory, repo_root):
    out = tmp_path_factory.mktemp("demo-out")
    res = subprocess.run(
        [sys.executable, str(repo_root / "demo" / "paper.py"), "--fmu", str(fmu_path), "--out", str(out)],
        capture_output=True, text=True, timeout=900, stdin=subprocess.DEVNULL,
    )
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    return out, res.stdout


def printed(stdout: str, quantity: str) -> str:
    """The value column of the summary row whose quantity starts with ``quantity``."""
    for line in stdout.splitlines():
        m = re.match(r"^\S+(?: \S+)?\s{2,}(.+?)\s{2,}(.+)$", line)
        if m and m.group(1).startswith(quantity):
            return m.group(2).strip()
    raise AssertionError(f"no summary row '{quantity}' in:\n{stdout}")


def test_every_scenario_wrote_its_csv_and_png(demo):
    out, _ = demo
    for name in ("fig10_impact", "fig8_small_angle", "fig11_static", "section21_energy", "cosim"):
        png = out / f"{name}.png"
        assert png.is_file() and png.stat().st_size > 20_000, f"{png} missing or empty"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    for name in ("fig10_impact", "fig8_small_angle", "fig11_static", "fig11_yield_loads", "section21_energy",
                 "section21_curves", "cosim_errors", "cosim_traces", "summary"):
        assert (out / f"{name}.csv").is_file(), name


def test_fig10_impact_at_0225_s_and_the_printed_peaks_are_the_csvs(demo):
    out, stdout = demo
    d = read_csv(out / "fig10_impact.csv")
    t, fd = d["time"], d["F_d"]
    first_taut = t[np.argmax(fd > 0)]
    # free fall of drop_height = g 0.225^2/2 from rest: taut at 0.225 s; the CSV samples every
    # 1e-4 s, so the first sample with a taut cable is 0.225 s or the next one
    assert PAPER_IMPACT_TIME - 1e-9 <= first_taut <= PAPER_IMPACT_TIME + 1e-4 + 1e-9, first_taut
    assert float(printed(stdout, "impact (cable taut)")) == pytest.approx(first_taut, abs=5e-5)
    peak, at = printed(stdout, "peak F_d").split(" at ")
    assert float(peak) == pytest.approx(fd.max(), abs=5e-5)
    assert float(at) == pytest.approx(t[np.argmax(fd)], abs=5e-5)
    y_min, _ = printed(stdout, "min y_tip").split(" at ")
    assert float(y_min) == pytest.approx(d["y_tip"].min(), abs=5e-6)
    assert float(printed(stdout, "max |alpha|")) == pytest.approx(
        max(np.abs(d[f"alpha[{i}]"]).max() for i in range(1, 6)), abs=5e-5)
    # the links move in the order the paper's figure shows: the tip barycenter the most
    swing = [np.ptp(d[f"y[{k}]"]) for k in range(2, 7)]
    assert swing == sorted(swing)
    # MODEL.md evidence (c): the cable goes slack over about 0.62-0.86 s
    slack = [float(x) for x in printed(stdout, "cable slack at").split(", ")]
    taut = [float(x) for x in printed(stdout, "cable taut at").split(", ")]
    assert any(0.60 <= s <= 0.65 for s in slack) and any(0.83 <= s <= 0.88 for s in taut), (slack, taut)


def test_fig10_energy_budget_sums_to_zero(demo, fmu):
    out, stdout = demo
    d = read_csv(out / "fig10_impact.csv")
    total = d["dE_kin"] + d["dE_elastic"] + d["dE_gravity"] + d["E_dissipated"]
    assert np.array_equal(total, d["sum"]) or np.max(np.abs(total - d["sum"])) < 1e-12
    # the FMU's own balance says the same thing
    assert np.max(np.abs(d["sum"] - (d["E_balance"] - d["E_balance"][0]))) < 1e-9
    # RK4 at h = 1e-5 s with damping: drift ~1e-9 J against the ~0.5 J the drop releases
    released = -d["dE_gravity"].min()
    m_d, g, drop = (float(fmu.variables[v].start) for v in ("m_d", "g", "drop_height"))
    assert released > m_d * g * drop  # the mass falls at least the slack before the cable pulls
    assert np.max(np.abs(d["sum"])) < 1e-6 * released
    assert float(printed(stdout, "energy balance drift")) == pytest.approx(np.max(np.abs(d["sum"])), rel=0.01)


def test_fig8_printed_max_eps_rel_is_the_csvs_and_the_csv_is_consistent(demo):
    out, stdout = demo
    d = read_csv(out / "fig8_small_angle.csv")
    # eps_rel recomputed from the heights: eps_n = y_exact[N] - y[N], relative to y_exact[N] - y_l
    recomputed = (d["y_exact[6]"] - d["y[6]"]) / (d["y_exact[6]"] - d["y_l"])
    moving = np.abs(d["y_exact[6]"] - d["y_l"]) > 1e-6
    assert np.max(np.abs(recomputed[moving] - d["eps_rel"][moving])) < 1e-9
    max_eps = np.max(np.abs(d["eps_rel"]))
    value, at = printed(stdout, "max |eps_rel|").split(" at ")
    assert float(value) == round(100 * max_eps, 3)
    assert float(at) == pytest.approx(d["time"][np.argmax(np.abs(d["eps_rel"]))], abs=5e-5)
    # the paper reports about 1.5 %; MODEL.md's numbering gives 1.7 %
    assert 0.012 < max_eps < 0.02


def test_fig11_yield_loads_and_static_curve(demo, fmu):
    out, stdout = demo
    n = fmu.links
    p = {name: float(fmu.variables[name].start) for name in ("l", "m", "g")}
    m0 = [float(fmu.variables[f"M0[{i}]"].start) for i in range(1, n)]
    k = [float(fmu.variables[f"k[{i}]"].start) for i in range(1, n)]
    y = read_csv(out / "fig11_yield_loads.csv")
    for i in range(1, n):
        d_i = (n - i) * p["l"]
        rest = p["m"] * p["g"] * p["l"] * (n - i) ** 2 / 2  # gravity's bending moment at joint i
        assert y["T_yield_down"][i - 1] == pytest.approx((m0[i - 1] - rest) / d_i, rel=1e-9)
        assert y["T_yield_up"][i - 1] == pytest.approx((-m0[i - 1] - rest) / d_i, rel=1e-9)
        down, up = (float(v) for v in printed(stdout, f"joint {i} yield load").split(" / "))
        assert down == pytest.approx(y["T_yield_down"][i - 1], abs=5e-4)
        assert up == pytest.approx(y["T_yield_up"][i - 1], abs=5e-4)
    # the designed beam: every joint yields downwards at about the same load (~3 N, MODEL.md)
    assert np.ptp(y["T_yield_down"]) < 0.6 and 2.0 < y["T_yield_down"].min()

    s = read_csv(out / "fig11_static.csv")
    t_r, defl = s["T_r"], s["deflection"]
    assert t_r.min() < y["T_yield_up"].min() and t_r.max() > y["T_yield_down"].max()  # both signs, past every yield
    # every point of the plotted curve is MODEL.md's closed-form static solution (computed here
    # by bisection on Eq. 1): the Newton solver converges to round-off, ~1e-15 m on y_tip; the
    # bound 1e-9 m leaves room for the 1e4 N m/rad slope of the atan zone near each yield
    starts = real_starts(fmu)
    y0 = static_tip_height(starts, n)
    expected = np.array([static_tip_height(starts, n, t) - y0 for t in t_r])
    assert np.max(np.abs(defl - expected)) < 1e-9
    # rigid well below the yield loads: at half of every yield load a joint carries at most
    # r = 0.72 of its preload (gravity's share included), where Eq. 1's secant compliance
    # alpha/M = tan(r pi/2)/(f r M0) is at most 1.3 % of the linear 1/k (joint 5, the weakest), so
    # the tip's load-deflection slope there is under 1.5 % of the compliant one below
    slope_expected = sum(((n - i) * p["l"]) ** 2 / k[i - 1] for i in range(1, n))
    rigid = (t_r > 0.5 * y["T_yield_up"].max()) & (t_r < 0.5 * y["T_yield_down"].min())
    assert rigid.sum() > 50
    assert abs(np.polyfit(t_r[rigid], defl[rigid], 1)[0]) < 0.015 * slope_expected
    # past every downward yield load the joints are linear springs k_i: slope sum d_i^2 / k_i
    # (the atan's remaining slope 2 M0/(pi f alpha^2) adds < 1 % there)
    soft = t_r > y["T_yield_down"].max() + 0.5
    slope = np.polyfit(t_r[soft], -defl[soft], 1)[0]  # T_r > 0 pushes down: deflection < 0
    assert slope == pytest.approx(slope_expected, rel=0.02)
    # the shaded validity band contains the unloaded beam and ends where some |theta| = 0.2 rad
    valid = s["max_abs_theta"] <= 0.2
    assert valid[np.argmin(np.abs(t_r))] and not valid.all()


def test_section21_e2_exceeds_e1_for_every_joint(demo):
    out, stdout = demo
    e = read_csv(out / "section21_energy.csv")
    c = read_csv(out / "section21_curves.csv")
    for row in np.atleast_1d(e):
        i = int(row["joint"])
        assert row["E2"] > row["E1"] > 0, i
        # E1, E2 are the areas under the two curves the plot shows (trapezoid on 2001 points:
        # error ~ (alpha_max/2000)^2 * M'' ~ 1e-8 relative outside the atan corner)
        assert np.trapezoid(c[f"M_pre[{i}]"], c["alpha"]) == pytest.approx(row["E2"], rel=1e-4)
        assert np.trapezoid(c[f"M_lin[{i}]"], c["alpha"]) == pytest.approx(row["E1"], rel=1e-9)
        # equal peak torque at the same deflection
        assert c[f"M_pre[{i}]"][-1] == pytest.approx(c[f"M_lin[{i}]"][-1], rel=1e-12)
        e1, e2 = printed(stdout, f"joint {i} E1 / E2").split(",")[0].split(" / ")
        assert float(e1) == pytest.approx(row["E1"], abs=5e-5) and float(e2) == pytest.approx(row["E2"], abs=5e-5)


def test_cosim_error_shrinks_first_order_with_the_step(demo):
    out, stdout = demo
    e = read_csv(out / "cosim_errors.csv")
    h, err = e["h"], e["err_F_d"]
    assert list(h) == sorted(h, reverse=True)
    assert all(a > b for a, b in zip(err, err[1:])), err  # every refinement helps
    # explicit zero-order-hold coupling is first order: the observed order between the two
    # finest steps is 1 within the pre-asymptotic spread
    order = math.log(err[-2] / err[-1]) / math.log(h[-2] / h[-1])
    assert 0.8 < order < 1.3, order
    for row in np.atleast_1d(e):
        # within the coupling error predicted in test_cosim.py: H max|dF_d/dt|
        assert row["err_F_d"] <= row["predicted_F_d"] == pytest.approx(row["h"] * row["max_dF_dt"])
        shown = re.match(r"([0-9.]+)", printed(stdout, f"H = {row['h']:g} s")).group(1)
        assert float(shown) == pytest.approx(row["err_F_d"], abs=5e-5)


def test_docs_show_this_runs_summary(demo, repo_root):
    """docs/model.md's summary table is the one a fresh run prints (refresh it with
    `.venv/bin/python demo/paper.py --update-docs`)."""
    out, _ = demo
    sys.path.insert(0, str(repo_root / "demo"))
    import paper

    with open(out / "summary.csv", newline="") as f:
        rows = [tuple(r) for r in csv.reader(f)][1:]
    text = (repo_root / "docs" / "model.md").read_text()
    # the energy drift (~5e-10 J) is round-off: any reordering of the Rust arithmetic moves it,
    # so its row is compared by order of magnitude only
    drift = next(i for i, r in enumerate(rows) if "drift" in r[1])
    shown = re.search(r"\| energy balance drift \[J\] \| ([0-9.e+-]+) \|", text)
    assert shown and abs(math.log10(float(shown.group(1)) / float(rows[drift][2]))) < 1
    rows[drift] = (rows[drift][0], rows[drift][1], shown.group(1))
    assert paper.summary_markdown(rows) in text, "docs/model.md's summary is stale: run demo/paper.py --update-docs"
    for png in out.glob("*.png"):
        assert (repo_root / "docs" / "figures" / png.name).is_file(), png.name
