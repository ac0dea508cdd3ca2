#!/usr/bin/env python3
"""Reproduces the paper through the sstruct FMU, the way a user would: FMPy on the zipped FMU.

Scenarios (each a CSV + PNG in the output folder, titled with what the paper reports):

- ``fig10_impact``: the paper's test rig (built-in impactor): barycenter heights y[2..6] over
  0-1 s with the impact at t = 0.225 s; cable force and tip height; the energy budget.
- ``fig11_static``: static stiffness: tip deflection vs tip load from the FMU's static
  initialisation (one instantiation per load, read at t = 0), both signs, each joint's yield
  load (calculated parameters ``T_yield_down[i]``, ``T_yield_up[i]``) marked, |theta| <= 0.2 rad
  shaded.
- ``fig8_small_angle``: y of the last barycenter with linear and exact trigonometry, and
  eps_n,rel over time (the paper reports a maximum of about 1.5 %).
- ``section21_energy``: energy stored at equal peak torque (and equal deflection) with and
  without preload, E2 > E1, for each joint's law (Eq. 1 corrected, the FMU's parameters).
- ``cosim``: the drop mass simulated in this Python master, coupled through T_r, y_tip, v_tip,
  against the built-in impactor, for several communication steps.

Then prints a summary table (also written as ``summary.csv``).

Usage: ``python demo/paper.py --fmu fmu/sstruct.fmu --out out`` (``scripts/demo.sh`` does it).
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time as wallclock
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import simulate_fmu  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from sstruct_fmpy import Beam, Fmu, compare_cosim, cosimulate_drop, run_builtin  # noqa: E402

#: The paper's figures (Section 3.2-3.3) and our reading of them.
PAPER_IMPACT_TIME = 0.225  # s, Fig. 10 caption
PAPER_MAX_EPS_REL = 0.015  # Fig. 8 text: "the maximum relative error is around 1.5 %"
THETA_VALID = 0.2  # rad, Section 3.2: "during normal operation alpha < 0.2 rad"
COSIM_STEPS = (1e-3, 5e-4, 2e-4, 1e-4)  # s, communication steps of the co-simulation


# ------------------------------------------------------------------------------------------
# small utilities
# ------------------------------------------------------------------------------------------


class Progress:
    """A one-line progress bar on stderr (for FMPy's ``step_finished`` and our loops)."""

    def __init__(self, label: str, total: float):
        self.label, self.total, self.last = label, total, -1
        self.t0 = wallclock.perf_counter()
        self.tty = sys.stderr.isatty()

    def __call__(self, done: float, *_args) -> bool:
        pct = int(100 * done / self.total) if self.total else 100
        every = 5 if self.tty else 25  # a log file gets a few lines, a terminal a moving bar
        if pct != self.last and pct % every == 0:
            self.last = pct
            bar = "#" * (pct // 5) + "." * (20 - pct // 5)
            start, end = ("\r", "") if self.tty else ("", "\n")
            sys.stderr.write(f"{start}    {self.label:<38} [{bar}] {pct:3d}%{end}")
            sys.stderr.flush()
        return True  # FMPy: go on

    def done(self) -> None:
        self(self.total)
        sys.stderr.write(f"{'' if self.tty else '    '}  {wallclock.perf_counter() - self.t0:.1f} s\n")


def write_csv(path: Path, columns: dict) -> None:
    """Columns (equal-length sequences) to CSV with a header, floats round-trip exact."""
    names = list(columns)
    data = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.17g")


def crossings(t: np.ndarray, on: np.ndarray) -> list[tuple[float, bool]]:
    """Times (first sample after the change) at which the boolean series ``on`` switches."""
    idx = np.nonzero(on[1:] != on[:-1])[0] + 1
    return [(float(t[i]), bool(on[i])) for i in idx]


def joint_torque(alpha, m0, f, k):
    """Eq. 1 corrected (MODEL.md): M(alpha) = (2 M0/pi) atan(f alpha) + k alpha (N m)."""
    return 2 * m0 / math.pi * np.arctan(f * alpha) + k * alpha


def joint_potential(alpha, m0, f, k):
    """Its potential V(alpha) = (2 M0/pi)(alpha atan(f alpha) - ln(1 + f^2 alpha^2)/(2 f)) + k alpha^2/2 (J)."""
    return 2 * m0 / math.pi * (alpha * np.arctan(f * alpha) - np.log1p((f * alpha) ** 2) / (2 * f)) + 0.5 * k * alpha**2


# ------------------------------------------------------------------------------------------
# scenarios
# ------------------------------------------------------------------------------------------


def fig10_impact(fmu: Fmu, out: Path, interval: float) -> dict:
    """The paper's test rig through ``simulate_fmu``: the FMU's built-in impactor on."""
    n = fmu.links
    names = (
        [f"y[{k}]" for k in range(1, n + 1)]
        + [f"y_exact[{k}]" for k in range(1, n + 1)]
        + [f"theta[{k}]" for k in range(1, n + 1)]
        + [f"alpha[{i}]" for i in range(1, n)]
        + [f"M[{i}]" for i in range(1, n)]
        + ["y_l", "y_tip", "v_tip", "F_d", "e_d", "y_m", "v_m", "eps_rel"]
        + ["E_kin", "E_pot", "E_joint", "E_ground", "E_grav", "E_imp", "E_diss", "W_ext", "E_balance"]
    )
    bar = Progress("Fig. 10 impact (simulate_fmu)", 1.0)
    res = simulate_fmu(
        str(fmu.path),
        start_values={"impactor": True},
        output=names,
        output_interval=interval,
        step_finished=bar,
    )
    bar.done()
    t = res["time"]
    cols = {"time": t, **{nm: res[nm] for nm in names}}
    # The energy budget's four terms (changes since t = 0), from the FMU's outputs: the cable's
    # elastic energy k_d max(e_d,0)^2/2 is split out of E_imp (cable + drop-mass gravity).
    k_d = float(fmu.variables["k_d"].start)
    g_cable = 0.5 * k_d * np.maximum(res["e_d"], 0.0) ** 2
    kinetic = res["E_kin"]
    elastic = res["E_joint"] + res["E_ground"] + g_cable
    gravity = res["E_grav"] + (res["E_imp"] - g_cable)
    dissipated = res["E_diss"]
    budget = {
        "dE_kin": kinetic - kinetic[0],
        "dE_elastic": elastic - elastic[0],
        "dE_gravity": gravity - gravity[0],
        "E_dissipated": dissipated - dissipated[0],
    }
    budget["sum"] = sum(budget.values()) - (res["W_ext"] - res["W_ext"][0])
    cols.update(budget)
    write_csv(out / "fig10_impact.csv", cols)

    fd = res["F_d"]
    i_peak = int(np.argmax(fd))
    events = crossings(t, fd > 0)
    taut = [te for te, on in events if on]
    slack = [te for te, on in events if not on]
    alpha_max = max(np.max(np.abs(res[f"alpha[{i}]"])) for i in range(1, n))
    i_min = int(np.argmin(res["y_tip"]))
    summary = {
        "impact_time": taut[0] if taut else math.nan,
        "peak_F_d": float(fd[i_peak]),
        "peak_F_d_time": float(t[i_peak]),
        "min_y_tip": float(res["y_tip"][i_min]),
        "min_y_tip_time": float(t[i_min]),
        "taut_times": taut,
        "slack_times": slack,
        "max_abs_alpha": float(alpha_max),
        "energy_drift": float(np.max(np.abs(budget["sum"]))),
        "energy_in": float(-budget["dE_gravity"].min()),
    }

    fig, ax = plt.subplots(3, 1, figsize=(10, 11), sharex=True)
    for k in range(2, n + 1):
        ax[0].plot(t, 1e3 * res[f"y[{k}]"], label=f"$Q_{k}$")
    ax[0].axvline(summary["impact_time"], color="k", ls=":", lw=1)
    ax[0].annotate(
        f"impact t = {summary['impact_time']:.4f} s (paper: {PAPER_IMPACT_TIME} s)",
        (summary["impact_time"], ax[0].get_ylim()[1]), xytext=(5, -14), textcoords="offset points", fontsize=9,
    )
    ax[0].set_ylabel("barycenter height y [mm]")
    ax[0].legend(ncol=5, fontsize=9)
    ax[0].set_title(
        f"Fig. 10 — y of the barycenters $Q_2$…$Q_{n}$ after the impact at t = {PAPER_IMPACT_TIME} s"
        f"\n(paper: numerical, RK4 Δt = 1e-5 s; here the FMU through FMPy, h_int = "
        f"{float(fmu.variables['h_int'].start):g} s)"
    )
    ax[1].plot(t, fd, color="C3", label="cable force $F_d$")
    ax[1].set_ylabel("$F_d$ [N]", color="C3")
    twin = ax[1].twinx()
    twin.plot(t, 1e3 * res["y_tip"], color="C0", label="tip height $y_{tip}$")
    twin.set_ylabel("$y_{tip}$ [mm]", color="C0")
    for te in slack:
        ax[1].axvline(te, color="0.6", ls="--", lw=0.8)
    ax[1].set_title(
        f"cable force (peak {summary['peak_F_d']:.2f} N at {summary['peak_F_d_time']:.4f} s) and tip height "
        f"(min {1e3 * summary['min_y_tip']:.1f} mm); dashed: cable goes slack"
    )
    for key, lab in (("dE_kin", "kinetic"), ("dE_elastic", "elastic (joints, ground, cable)"),
                     ("dE_gravity", "gravity (links, drop mass)"), ("E_dissipated", "dissipated"),
                     ("sum", "sum")):
        ax[2].plot(t, budget[key], label=lab, lw=2.2 if key == "sum" else 1.2, color="k" if key == "sum" else None)
    ax[2].set_ylabel("energy change since t = 0 [J]")
    ax[2].set_xlabel("time t [s]")
    ax[2].legend(fontsize=9, ncol=3, loc="lower left")
    ax[2].set_title(f"energy budget: the sum stays at 0 within {summary['energy_drift']:.1e} J "
                    f"(of {summary['energy_in']:.3f} J released by the drop)")
    fig.tight_layout()
    fig.savefig(out / "fig10_impact.png", dpi=110)
    plt.close(fig)
    return {"res": res, **summary}


def fig8_small_angle(fmu: Fmu, impact: dict, out: Path) -> dict:
    """Linear vs exact trigonometry for the last barycenter, from the Fig. 10 run."""
    res, n = impact["res"], fmu.links
    t = res["time"]
    y_lin, y_ex, eps = res[f"y[{n}]"], res[f"y_exact[{n}]"], res["eps_rel"]
    write_csv(out / "fig8_small_angle.csv", {"time": t, "y_l": res["y_l"], f"y[{n}]": y_lin,
                                             f"y_exact[{n}]": y_ex, "eps_rel": eps})
    i_max = int(np.argmax(np.abs(eps)))
    max_theta = max(np.max(np.abs(res[f"theta[{k}]"])) for k in range(1, n + 1))
    fig, ax = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    ax[0].plot(t, 1e3 * y_ex, label="exact trigonometry $y^{exact}_n$", lw=2)
    ax[0].plot(t, 1e3 * y_lin, "--", label="small angles $y_n$ (the model)")
    ax[0].set_ylabel(f"y of $Q_{n}$ [mm]")
    ax[0].legend()
    ax[0].set_title(
        f"Fig. 8 — small-angle error of $Q_n$: the paper reports a maximum ε_n,rel ≈ {100 * PAPER_MAX_EPS_REL:.1f} %;"
        f"\nhere max |ε_n,rel| = {100 * abs(eps[i_max]):.2f} % at t = {t[i_max]:.4f} s (max |θ| = {max_theta:.3f} rad)"
    )
    ax[1].plot(t, 100 * eps, color="C3")
    ax[1].axhline(100 * PAPER_MAX_EPS_REL, color="0.5", ls=":", lw=1)
    ax[1].axhline(-100 * PAPER_MAX_EPS_REL, color="0.5", ls=":", lw=1)
    ax[1].set_ylabel("ε_n,rel [%]")
    ax[1].set_xlabel("time t [s]")
    fig.tight_layout()
    fig.savefig(out / "fig8_small_angle.png", dpi=110)
    plt.close(fig)
    return {"max_eps_rel": float(abs(eps[i_max])), "max_eps_rel_time": float(t[i_max]), "max_abs_theta": float(max_theta)}


def fig11_static(fmu: Fmu, out: Path, loads: np.ndarray) -> dict:
    """The static curve: for each tip load, a new instance starting at the static equilibrium
    under that T_r (init_static = true, T_r's start value), read at t = 0 without stepping."""
    n = fmu.links
    theta_names = [f"theta[{k}]" for k in range(1, n + 1)]
    y_tip, theta_max = np.empty(len(loads)), np.empty(len(loads))
    bar = Progress("Fig. 11 static (1 instance per load)", len(loads))
    for j, t_r in enumerate(loads):
        with Beam(fmu, name=f"static{j}", logging_on=False) as beam:
            beam.slave.setupExperiment(startTime=0.0)
            beam.set(T_r=float(t_r), init_static=True)
            beam.slave.enterInitializationMode()
            beam.slave.exitInitializationMode()
            y_tip[j] = beam.get("y_tip")
            theta_max[j] = np.max(np.abs(beam.get_all(theta_names)))
            if j == 0:
                yields_down = beam.get_all([f"T_yield_down[{i}]" for i in range(1, n)])
                yields_up = beam.get_all([f"T_yield_up[{i}]" for i in range(1, n)])
        bar(j + 1)
    bar.done()
    with Beam(fmu, name="unloaded", logging_on=False) as beam:
        beam.initialize()
        y0 = beam.get("y_tip")
    deflection = y_tip - y0
    write_csv(out / "fig11_static.csv", {"T_r": loads, "y_tip": y_tip, "deflection": deflection,
                                          "max_abs_theta": theta_max})
    write_csv(out / "fig11_yield_loads.csv", {"joint": np.arange(1, n), "T_yield_down": yields_down,
                                               "T_yield_up": yields_up})
    valid = theta_max <= THETA_VALID
    lo, hi = loads[valid].min(), loads[valid].max()

    fig, ax = plt.subplots(figsize=(10, 6.5))
    ax.axvspan(lo, hi, color="C2", alpha=0.12, label=f"|θ| ≤ {THETA_VALID} rad (small-angle validity)")
    ax.plot(loads, 1e3 * deflection, color="k", lw=2, label="static solution (FMU, t = 0)")
    for i in range(1, n):
        c = f"C{i - 1}"
        for tl, first in ((yields_down[i - 1], True), (yields_up[i - 1], False)):
            ax.axvline(tl, color=c, ls="--", lw=0.9, label=f"joint {i} yields (T = {yields_down[i - 1]:.2f} / {yields_up[i - 1]:.2f} N)" if first else None)
    ax.set_xlabel("tip load $T_r$ [N] (positive pushes the tip down)")
    ax.set_ylabel("tip deflection Δy at $P_{N}$ [mm]")
    ax.set_title("Fig. 11 — static stiffness of the beam: displacement Δy at the tip vs tip load"
                 "\n(rigid until the joints' preloads are reached, then compliant; dashed: each joint's yield load)")
    ax.legend(fontsize=8, loc="upper right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "fig11_static.png", dpi=110)
    plt.close(fig)
    return {"yield_down": yields_down.tolist(), "yield_up": yields_up.tolist(), "valid_loads": (float(lo), float(hi))}


def section21_energy(fmu: Fmu, out: Path, alpha_max: float = THETA_VALID) -> dict:
    """Section 2.1: at equal peak torque and deflection, the preloaded joint stores E2 > E1.

    Without preload the joint would be a linear spring reaching the same peak torque
    M_max = M(alpha_max) at the same deflection alpha_max: E1 = M_max alpha_max / 2 (the paper's
    E1 = dx F_max / 2). With preload it stores E2 = V(alpha_max), the integral of Eq. 1 (the
    paper's approximation: E2 ~ dx (F_p + F_max) / 2). Evaluated for every joint, with the
    FMU's parameters M0[i], f[i], k[i] read from an initialised instance.
    """
    n = fmu.links
    with Beam(fmu, name="params", logging_on=False) as beam:
        beam.initialize()
        m0 = beam.get_all([f"M0[{i}]" for i in range(1, n)])
        f = beam.get_all([f"f[{i}]" for i in range(1, n)])
        k = beam.get_all([f"k[{i}]" for i in range(1, n)])
    alpha = np.linspace(0.0, alpha_max, 2001)
    curves = {"alpha": alpha}
    rows = []
    for i in range(n - 1):
        m_max = float(joint_torque(alpha_max, m0[i], f[i], k[i]))
        e1 = 0.5 * m_max * alpha_max
        e2 = float(joint_potential(alpha_max, m0[i], f[i], k[i]))
        rows.append({"joint": i + 1, "M0": m0[i], "k": k[i], "f": f[i], "alpha_max": alpha_max, "M_max": m_max,
                     "E1": e1, "E2": e2, "E2_paper": 0.5 * alpha_max * (m0[i] + m_max), "E2_over_E1": e2 / e1})
        curves[f"M_pre[{i + 1}]"] = joint_torque(alpha, m0[i], f[i], k[i])
        curves[f"M_lin[{i + 1}]"] = m_max / alpha_max * alpha
    write_csv(out / "section21_energy.csv", {key: [r[key] for r in rows] for key in rows[0]})
    write_csv(out / "section21_curves.csv", curves)

    fig, ax = plt.subplots(1, 2, figsize=(13, 5.5), gridspec_kw={"width_ratios": [3, 2]})
    for r in rows:
        i, c = r["joint"], f"C{r['joint'] - 1}"
        ax[0].plot(alpha, curves[f"M_pre[{i}]"], color=c, lw=1.8, label=f"joint {i}: preloaded, M0 = {r['M0']:.2f} N m")
        ax[0].plot(alpha, curves[f"M_lin[{i}]"], color=c, lw=1, ls="--")
    ax[0].set_xlabel("joint angle α [rad]")
    ax[0].set_ylabel("torque M [N m]")
    ax[0].set_title("each joint's law (Eq. 1) and the linear spring\nwith the same peak torque at α_max (dashed)")
    ax[0].legend(fontsize=8)
    x = np.arange(len(rows))
    ax[1].bar(x - 0.2, [r["E1"] for r in rows], 0.4, label="E1: no preload (linear)")
    ax[1].bar(x + 0.2, [r["E2"] for r in rows], 0.4, label="E2: preloaded")
    for xi, r in zip(x, rows):
        ax[1].text(xi + 0.2, r["E2"], f"×{r['E2_over_E1']:.2f}", ha="center", va="bottom", fontsize=8)
    ax[1].set_xticks(x, [f"joint {r['joint']}" for r in rows])
    ax[1].set_ylabel("stored energy [J]")
    ax[1].legend(fontsize=8)
    ax[1].set_title(f"at α_max = {alpha_max} rad")
    fig.suptitle("Section 2.1 — at equal peak force (and deflection) preload stores more energy: E2 > E1")
    fig.tight_layout()
    fig.savefig(out / "section21_energy.png", dpi=110)
    plt.close(fig)
    return {"rows": rows}


def cosim(fmu: Fmu, out: Path, steps, stop_time: float) -> dict:
    """Drop mass in the Python master (impactor off in the FMU) vs the built-in impactor, at
    each communication step; the error is measured at the communication points."""
    names = ["y_tip", "v_tip", "F_d"]
    errors, traces = [], {}
    bar = Progress("co-simulation (4 steps x 2 runs)", 2 * len(steps))
    for j, h in enumerate(steps):
        ref = run_builtin(fmu, h, stop_time, names, {"impactor": True})
        bar(2 * j + 1)
        co = cosimulate_drop(fmu, h, stop_time)
        bar(2 * j + 2)
        errors.append(compare_cosim(ref, co, h))
        every = int(round(1e-3 / h))  # traces on the common 1 ms grid
        traces.setdefault("time", ref["time"][::every])
        traces.setdefault("F_d_builtin", ref["F_d"][::every])
        traces.setdefault("y_tip_builtin", ref["y_tip"][::every])
        traces[f"F_d_cosim_{h:g}"] = co["F_d"][::every]
        traces[f"y_tip_cosim_{h:g}"] = co["y_tip"][::every]
    bar.done()
    for a, b in zip(errors, errors[1:]):
        b["order_F_d"] = math.log(a["err_F_d"] / b["err_F_d"]) / math.log(a["h"] / b["h"])
    errors[0]["order_F_d"] = math.nan
    for e in errors:
        e["predicted_F_d"] = e["h"] * e["max_dF_dt"]  # tests/python/test_cosim.py argues it
    write_csv(out / "cosim_errors.csv", {key: [e[key] for e in errors] for key in errors[0]})
    write_csv(out / "cosim_traces.csv", traces)

    fig, ax = plt.subplots(1, 2, figsize=(13, 5.5))
    t = traces["time"]
    win = (t > 0.2) & (t < 0.36)
    ax[0].plot(t[win], traces["F_d_builtin"][win], color="k", lw=2.2, label="built-in impactor (in the FMU)")
    for h in steps:
        ax[0].plot(t[win], traces[f"F_d_cosim_{h:g}"][win], lw=1, label=f"drop mass in the master, H = {h:g} s")
    ax[0].set_xlabel("time t [s]")
    ax[0].set_ylabel("cable force $F_d$ [N]")
    ax[0].legend(fontsize=8)
    ax[0].set_title("the first impact and the cable going taut again")
    hs = np.array([e["h"] for e in errors])
    ax[1].loglog(hs, [e["err_F_d"] for e in errors], "o-", label="max |ΔF_d| [N]")
    ax[1].loglog(hs, [e["err_y_tip"] * 1e3 for e in errors], "s-", label="max |Δy_tip| [mm]")
    ax[1].loglog(hs, [e["predicted_F_d"] for e in errors], "k:", label="predicted H · max|dF_d/dt| [N]")
    ax[1].loglog(hs, [e["event_shift"] * 1e3 for e in errors], "^-", label="cable event shift [ms]")
    ax[1].set_xlabel("communication step H [s]")
    ax[1].legend(fontsize=8)
    ax[1].grid(alpha=0.3, which="both")
    ax[1].set_title("coupling error vs H: first order (slope 1)\n(force error while both cables are in the same phase)")
    fig.suptitle("System-level co-simulation: the drop mass outside the FMU (coupled through T_r, y_tip, v_tip)\n"
                 "vs the built-in impactor — explicit zero-order-hold coupling, error ∝ H")
    fig.tight_layout()
    fig.savefig(out / "cosim.png", dpi=110)
    plt.close(fig)
    return {"errors": errors}


# ------------------------------------------------------------------------------------------
# summary
# ------------------------------------------------------------------------------------------


def fmt_times(ts) -> str:
    return ", ".join(f"{x:.4f}" for x in ts) if ts else "-"


def summary_rows(impact, small, static, energy, co) -> list[tuple[str, str, str]]:
    rows = [
        ("Fig. 10", "impact (cable taut) [s]", f"{impact['impact_time']:.4f}"),
        ("Fig. 10", "peak F_d [N] at t [s]", f"{impact['peak_F_d']:.4f} at {impact['peak_F_d_time']:.4f}"),
        ("Fig. 10", "min y_tip [m] at t [s]", f"{impact['min_y_tip']:.5f} at {impact['min_y_tip_time']:.4f}"),
        ("Fig. 10", "cable taut at [s]", fmt_times(impact["taut_times"])),
        ("Fig. 10", "cable slack at [s]", fmt_times(impact["slack_times"])),
        ("Fig. 10", "max |alpha| [rad]", f"{impact['max_abs_alpha']:.4f}"),
        ("Fig. 10", "energy balance drift [J]", f"{impact['energy_drift']:.2e}"),
        ("Fig. 8", "max |eps_rel| [%] at t [s]", f"{100 * small['max_eps_rel']:.3f} at {small['max_eps_rel_time']:.4f}"),
        ("Fig. 8", "max |theta| [rad]", f"{small['max_abs_theta']:.4f}"),
    ]
    for i, (d, u) in enumerate(zip(static["yield_down"], static["yield_up"]), start=1):
        rows.append(("Fig. 11", f"joint {i} yield load down / up [N]", f"{d:.3f} / {u:.3f}"))
    lo, hi = static["valid_loads"]
    rows.append(("Fig. 11", "|theta| <= 0.2 rad for T_r in [N]", f"[{lo:.2f}, {hi:.2f}]"))
    for r in energy["rows"]:
        rows.append(("Sec. 2.1", f"joint {r['joint']} E1 / E2 [J], E2/E1", f"{r['E1']:.4f} / {r['E2']:.4f}, {r['E2_over_E1']:.3f}"))
    for e in co["errors"]:
        order = "" if math.isnan(e["order_F_d"]) else f", order {e['order_F_d']:.2f}"
        rows.append(("co-sim", f"H = {e['h']:g} s: max |dF_d| [N], |dy_tip| [m]",
                     f"{e['err_F_d']:.4f}{order} (predicted <= {e['predicted_F_d']:.4f}), {e['err_y_tip']:.2e}"))
    return rows


SUMMARY_BEGIN = "<!-- BEGIN SUMMARY (written by demo/paper.py --update-docs; do not edit) -->"
SUMMARY_END = "<!-- END SUMMARY -->"


def summary_markdown(rows) -> str:
    """The summary table as the Markdown block docs/model.md shows."""
    lines = [SUMMARY_BEGIN, "", "| scenario | quantity | value |", "|---|---|---|"]
    lines += [f"| {a} | {b.replace('|', chr(92) + '|')} | {c} |" for a, b, c in rows]
    return "\n".join(lines + ["", SUMMARY_END])


def update_docs(out: Path, rows, root: Path) -> None:
    """Copies the PNGs to docs/figures/ and writes the summary block of docs/model.md."""
    import shutil

    figures = root / "docs" / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    for png in sorted(out.glob("*.png")):
        shutil.copyfile(png, figures / png.name)
    doc = root / "docs" / "model.md"
    text = doc.read_text()
    head, rest = text.split(SUMMARY_BEGIN.split(" (")[0], 1)
    _, tail = rest.split(SUMMARY_END, 1)
    doc.write_text(head + summary_markdown(rows) + tail)
    print(f"updated {doc} and {figures}/")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fmu", default="fmu/sstruct.fmu", help="the zipped FMU (default fmu/sstruct.fmu)")
    ap.add_argument("--out", default="out", help="output folder for CSV + PNG (default out/)")
    ap.add_argument("--interval", type=float, default=1e-4, help="output interval of the impact run, s")
    ap.add_argument("--update-docs", action="store_true", help="copy the PNGs and the summary into docs/")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = wallclock.perf_counter()
    fmu = Fmu(args.fmu)
    try:
        print(f"sstruct demo: {args.fmu} (N = {fmu.links}, GUID {fmu.model_description.guid}) -> {out}/")
        print("[1/5] Fig. 10 — the paper's impact rig")
        impact = fig10_impact(fmu, out, args.interval)
        print("[2/5] Fig. 8 — small-angle error")
        small = fig8_small_angle(fmu, impact, out)
        print("[3/5] Fig. 11 — static stiffness")
        static = fig11_static(fmu, out, np.round(np.arange(-10.0, 6.0 + 1e-9, 0.05), 10))
        print("[4/5] Section 2.1 — energy with and without preload")
        energy = section21_energy(fmu, out)
        print("[5/5] co-simulation — drop mass in the master")
        co = cosim(fmu, out, COSIM_STEPS, 1.0)
    finally:
        fmu.close()
    rows = summary_rows(impact, small, static, energy, co)
    with open(out / "summary.csv", "w", newline="") as fcsv:
        w = csv.writer(fcsv)
        w.writerow(["scenario", "quantity", "value"])
        w.writerows(rows)
    wa, wb = max(len(r[0]) for r in rows), max(len(r[1]) for r in rows)
    print("\nSummary (the FMU through FMPy)")
    print(f"{'scenario':<{wa}}  {'quantity':<{wb}}  value")
    print(f"{'-' * wa}  {'-' * wb}  {'-' * 24}")
    for a, b, c in rows:
        print(f"{a:<{wa}}  {b:<{wb}}  {c}")
    if args.update_docs:
        update_docs(out, rows, Path(__file__).resolve().parents[1])
    print(f"\nwrote {len(list(out.glob('*.png')))} PNG and {len(list(out.glob('*.csv')))} CSV files to {out}/ "
          f"in {wallclock.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
