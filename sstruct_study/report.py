"""The study's outputs: CSV tables, PNG plots and the printed table.

Every flagged result (max |theta| beyond the small-angle bound) and every failed case is marked in
every table and plot: a ``valid``/``flag`` column and a ``status``/``reason`` column in the CSVs,
hollow red markers and hatched bars in the plots, a ``!`` in the printed table.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

from .cases import THETA_VALID, CaseResult
from .search import SpeedResult


def write_csv(path: Path, rows: list[dict]) -> None:
    """Rows (dicts with the same keys) to CSV; floats written with repr (they round-trip)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if not rows:
        path.write_text("")
        return
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()})


def read_csv(path: Path) -> list[dict]:
    """A CSV written by :func:`write_csv` back as dicts of strings."""
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def fmt_speed(sr: SpeedResult) -> str:
    """v_perm as the printed table shows it."""
    if sr.status == "not permitted":
        return "not permitted"
    if sr.status == "below range":
        return f"< {sr.v_hi:.3g}"
    if sr.status == "above range":
        return f"> {sr.v_perm:.3g}"
    return f"{sr.v_perm:.3f}"


def speed_table(speeds: list[SpeedResult], designs: list[str]) -> str:
    """A plain-text table: one row per region, a permissible speed column per design."""
    regions = []
    for sr in speeds:
        if sr.region not in regions:
            regions.append(sr.region)
    cell = {(sr.design, sr.region.name): sr for sr in speeds}
    head = f"{'region':<28} {'F_T [N]':>8} {'ISO rigid':>9} " + " ".join(f"{d[:22]:>22}" for d in designs)
    lines = [head, "-" * len(head)]
    for r in regions:
        iso = f"{r.v_rigid():.3f}" if r.transient_permitted else "-"
        ft = f"{r.F_T:.0f}" if r.F_T else "-"
        cols = []
        for d in designs:
            sr = cell.get((d, r.name))
            if sr is None:
                cols.append(f"{'':>22}")
                continue
            txt = fmt_speed(sr)
            if sr.status == "ok" or sr.status == "above range":
                txt += f" θ{sr.at.theta_max:.2f}" if sr.at else ""
            if sr.at is not None and not sr.valid:
                txt += " !"
            if sr.limited_by.startswith("failed"):
                txt += " F"
            cols.append(f"{txt:>22}")
        lines.append(f"{r.label[:28]:<28} {ft:>8} {iso:>9} " + " ".join(cols))
    lines.append(
        f"v_perm in m/s (largest speed a simulation kept below F_T; bracket width rtol), θ = max|theta| [rad] there; "
        f"'!' = max|theta| beyond its kinematics' bound ({THETA_VALID} rad small-angle, pi/2 exact): not trustworthy; 'F' = bounded by a failed case "
        f"(diverged / beyond the angle range); ISO rigid = F_T/sqrt(m_H K)."
    )
    return "\n".join(lines)


def kinematics_comparison(speeds: list[SpeedResult], designs: list[str]) -> str:
    """The permissible speeds of each design in both kinematics side by side, per region, and
    where the small-angle study was wrong: its speed relative to the exact one, and whether its
    result was trusted (within 0.4 rad) or flagged."""
    cell = {(sr.design, sr.region.name): sr for sr in speeds}
    regions = []
    for sr in speeds:
        if sr.region not in regions:
            regions.append(sr.region)
    head = f"{'design':<24} {'region':<24} {'small_angle':>16} {'exact':>16} {'small/exact':>11}  verdict"
    lines = [head, "-" * len(head)]
    for d in designs:
        for r in regions:
            a, b = cell.get((d, r.name)), cell.get((d + " [exact]", r.name))
            if a is None or b is None or a.status == "not permitted":
                continue
            ratio = a.v_perm / b.v_perm if a.status == b.status == "ok" else math.nan
            if not a.valid and b.valid:
                verdict = "small-angle flagged invalid; exact valid"
            elif not b.valid:
                verdict = "invalid in both" if not a.valid else "exact invalid"
            elif math.isfinite(ratio) and abs(ratio - 1.0) > 0.02:
                verdict = f"small-angle {'over' if ratio > 1 else 'under'}states by {abs(ratio - 1) * 100:.1f} %"
            else:
                verdict = "agree (within 2 %)"
            fa = fmt_speed(a) + ("" if a.valid else " !")
            fb = fmt_speed(b) + ("" if b.valid else " !")
            rt = f"{ratio:.3f}" if math.isfinite(ratio) else "-"
            lines.append(f"{d[:24]:<24} {r.label[:24]:<24} {fa:>16} {fb:>16} {rt:>11}  {verdict}")
    lines.append("v_perm in m/s; '!' = beyond its kinematics' bound (0.4 rad small-angle, pi/2 exact).")
    return "\n".join(lines)


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_force_vs_speed(path: Path, results: list[CaseResult], speeds: list[SpeedResult]) -> None:
    """Peak contact force vs approach speed, one panel per region, one line per design, the
    region's F_T as a horizontal line; invalid (theta beyond the bound) points hollow red, failed
    cases as red crosses on the top edge."""
    plt = _plt()
    regions = []
    for sr in speeds:
        if sr.region.transient_permitted and sr.region not in regions:
            regions.append(sr.region)
    designs = list(dict.fromkeys(r.case.design.name for r in results))
    n = len(regions)
    if n == 0:
        return
    cols = min(4, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.4 * rows), squeeze=False)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, reg in zip(axes.flat, regions):
        top = 2.5 * reg.F_T
        for ci, d in enumerate(designs):
            pts = sorted((r for r in results if r.case.region == reg.name and r.case.design.name == d), key=lambda r: r.case.v_H)
            if not pts:
                continue
            c = colors[ci % len(colors)]
            ok = [p for p in pts if p.ok]
            ax.plot([p.case.v_H for p in ok], [p.F_c_max for p in ok], "-o", ms=3, color=c, label=d)
            bad = [p for p in ok if not p.valid]
            if bad:
                ax.plot([p.case.v_H for p in bad], [p.F_c_max for p in bad], "o", ms=7, mfc="none", mec="red")
            fail = [p for p in pts if not p.ok]
            if fail:
                ax.plot([p.case.v_H for p in fail], [top * 0.98] * len(fail), "x", color="red", ms=7)
        ax.axhline(reg.F_T, color="k", ls="--", lw=1)
        ax.text(0.02, reg.F_T, f"F_T = {reg.F_T:.0f} N", va="bottom", fontsize=7, transform=ax.get_yaxis_transform())
        ax.axvline(reg.v_rigid(), color="grey", ls=":", lw=1)
        ax.set_xlim(left=0)
        ax.set_ylim(0, top)
        ax.set_title(f"{reg.label} (m_H {reg.m_H:g} kg, K {reg.K / 1000:g} N/mm)", fontsize=8)
        ax.set_xlabel("approach speed v_H [m/s]", fontsize=8)
        ax.set_ylabel("peak F_c [N]", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7)
    fig.suptitle(
        f"Peak contact force vs approach speed (dashed: F_T; dotted: ISO rigid speed F_T/sqrt(m_H K)).\n"
        f"Hollow red: max|theta| > {THETA_VALID} rad, beyond the small-angle model, not trustworthy; "
        "red x: failed case (diverged / beyond the angle range / no separation), drawn at the top",
        fontsize=8,
    )
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_speeds(path: Path, speeds: list[SpeedResult], designs: list[str]) -> None:
    """Permissible speed per region, one bar per design, the ISO rigid estimate as a tick;
    hatched red-edged bars: result beyond the small-angle bound; regions where transient contact is
    not permitted labelled so."""
    plt = _plt()
    regions = []
    for sr in speeds:
        if sr.region not in regions:
            regions.append(sr.region)
    cell = {(sr.design, sr.region.name): sr for sr in speeds}
    fig, ax = plt.subplots(figsize=(max(6, 1.1 * len(regions) + 2), 4.2))
    w = 0.8 / max(1, len(designs))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    ymax = 0.0
    for j, d in enumerate(designs):
        labelled = False
        for i, r in enumerate(regions):
            sr = cell.get((d, r.name))
            if sr is None:
                continue
            x = i - 0.4 + w * (j + 0.5)
            if sr.status == "not permitted":
                if j == 0:
                    ax.text(i, 0.02, "transient contact\nnot permitted", ha="center", va="bottom", fontsize=6, rotation=90)
                continue
            v = sr.v_perm if sr.status in ("ok", "above range") else 0.0
            ymax = max(ymax, v)
            inval = sr.at is not None and not sr.valid
            ax.bar(x, v, w * 0.95, color=colors[j % len(colors)], label=None if labelled else d,
                   hatch="//" if inval else None, edgecolor="red" if inval else None)
            labelled = True
            mark = (">" if sr.status == "above range" else "<" if sr.status == "below range" else "") + ("!" if inval else "") + ("F" if sr.limited_by.startswith("failed") else "")
            if mark:
                ax.text(x, v, mark, ha="center", va="bottom", color="red", fontsize=8)
    for i, r in enumerate(regions):
        if r.transient_permitted:
            ax.plot([i - 0.42, i + 0.42], [r.v_rigid()] * 2, "k:", lw=1)
    ax.plot([], [], "k:", label="ISO rigid, F_T/sqrt(m_H K)")
    ax.legend(fontsize=7)
    ax.set_xticks(range(len(regions)))
    ax.set_xticklabels([r.label for r in regions], rotation=30, ha="right", fontsize=7)
    ax.set_ylabel("max permissible speed [m/s]")
    ax.set_title(
        f"Maximum permissible speed per body region (peak F_c = F_T)\nhatched, '!': max|theta| > {THETA_VALID} rad "
        "(not trustworthy); '>': above the speed range; 'F': bounded by a failed case",
        fontsize=8,
    )
    ax.set_ylim(0, ymax * 1.15 + 1e-9)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_traces(path: Path, traces: list[CaseResult], regions: dict) -> None:
    """Contact force over time for a few cases (each with its region's F_T line; ``regions`` by
    name)."""
    plt = _plt()

    fig, ax = plt.subplots(figsize=(7, 4))
    for res in traces:
        tr = res.trace
        if not tr:
            continue
        c = res.case
        flag = "" if res.valid else f" [INVALID: max|theta| {res.theta_max:.2f} rad]"
        flag += "" if res.ok else f" [FAILED: {res.reason[:40]}]"
        (line,) = ax.plot([t * 1e3 for t in tr["time"]], tr["F_c"], label=f"{c.design.name}, {c.region}, {c.v_H:.3g} m/s{flag}")
        ft = regions[c.region].F_T
        if ft:
            ax.axhline(ft, color=line.get_color(), ls="--", lw=0.8)
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("contact force F_c [N]")
    ax.set_title("Contact force over time (dashed: the region's F_T)", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_preloads(path: Path, opt, load: float, delta_max: float) -> None:
    """The optimized preload profile against Table 1 (left) and the optimizer's trail: smallest
    permissible speed of every feasible design it tried, by evaluation (right)."""
    plt = _plt()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
    n = len(opt.M0)
    x = list(range(1, n + 1))
    a1.bar([i - 0.2 for i in x], opt.table1, 0.4, label="Table 1")
    a1.bar([i + 0.2 for i in x], opt.M0, 0.4, label="optimized")
    a1.set_xticks(x)
    a1.set_xlabel("joint i (1 at the clamp)")
    a1.set_ylabel("preload M0_i [N m]")
    a1.set_title(f"Preloads (static deflection <= {delta_max * 1e3:g} mm under {load:g} N)", fontsize=9)
    a1.legend(fontsize=8)
    ev = [(k, e.v_min) for k, e in enumerate(opt.evaluations) if e.feasible]
    a2.plot([k for k, _ in ev], [v for _, v in ev], ".", ms=4, label="feasible designs")
    inf = [k for k, e in enumerate(opt.evaluations) if not e.feasible]
    if inf:
        a2.plot(inf, [0.0] * len(inf), "x", color="red", ms=4, label="infeasible (too soft)")
    a2.axhline(opt.table1_v_min, color="k", ls="--", lw=1, label="Table 1")
    a2.set_xlabel("evaluation")
    a2.set_ylabel("smallest permissible speed [m/s]")
    a2.set_title("Differential evolution (each point: one design, bisection per region)", fontsize=9)
    a2.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
