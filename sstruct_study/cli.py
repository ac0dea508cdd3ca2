"""Command line: ``python -m sstruct_study {study,optimize,regions} ...`` (see ``--help``)."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from . import designs as D
from .fmu import FmuBlob, links
from .iso import REGIONS, UnknownRegion, custom_region, regions
from .search import Settings

DEFAULT_FMU = "fmu/sstruct.fmu"


def _stop(text: str):
    return None if text.lower() in ("none", "off", "no") else float(text)


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--fmu", default=DEFAULT_FMU, help=f"the packaged FMU (default {DEFAULT_FMU}; build it with scripts/demo.sh or cargo run --release --bin sstruct-fmu)")
    p.add_argument("--out", default="out/study", help="output folder for CSV and PNG (default out/study)")
    p.add_argument("--regions", default="all", help=f"comma-separated body regions or 'all' (valid: {', '.join(REGIONS)})")
    p.add_argument("--custom-region", action="append", default=[], metavar="NAME:m_H:K:F_T",
                   help="also study a region of your own: effective mass kg, stiffness N/mm, transient limit N (repeatable)")
    p.add_argument("--v-range", default="0.5,16", help="speed sweep of each region, from LO to HI times its ISO rigid speed F_T/sqrt(m_H K) (default 0.5,16)")
    p.add_argument("--n-speeds", type=int, default=12, help="speeds in the sweep, geometric (default 12)")
    p.add_argument("--rtol", type=float, default=0.01, help="bisection stops when the bracket is narrower than rtol relative (default 0.01)")
    p.add_argument("--horizon", type=float, default=4.0, help="longest simulated time of one case, s (default 4)")
    p.add_argument("--d-H", type=float, default=0.0, help="initial gap between body and tip, m (default 0: contact at t = 0)")
    p.add_argument("--alpha-stop", type=_stop, default=D.ALPHA_STOP, help=f"end stop of every joint of the S-structure, rad, or 'none' (default {D.ALPHA_STOP})")
    p.add_argument("--k-stop", type=float, default=D.K_STOP, help=f"end-stop stiffness, N m/rad (default {D.K_STOP:g})")
    p.add_argument("--serial", action="store_true", help="run in this process instead of a Dask LocalCluster")
    p.add_argument("--workers", type=int, default=None, help="worker processes of the LocalCluster (default: one per core)")
    p.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler (tcp://host:8786) instead of a LocalCluster")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")


def _robot_flags(p: argparse.ArgumentParser, what: str) -> None:
    """The robot in the loop's flags (issue 18; sstruct_study/robot.py, defaults and sources in
    docs/collision.md), the same for ``study`` and ``optimize``."""
    from .robot import Robot

    rb = Robot()
    p.add_argument("--robot", action="store_true", help=what)
    p.add_argument("--contact", default="both", choices=("transient", "clamped", "both"), help="with --robot: free (transient) or clamped (quasi-static) contact, or both (default both)")
    p.add_argument("--contact-area", default="", metavar="[REGION:]CM2,...", help="with --robot: contact area A (cm²) for p = F/A, one number for every region or REGION:CM2 pairs (default: 1 cm² hand and arms, neck; 4 cm² elsewhere)")
    for flag, name, unit in (("--m-R", "m_R", "kg"), ("--omega-R", "omega_R", "rad/s"), ("--F-R-max", "F_R_max", "N"),
                             ("--F-detect", "F_detect", "N"), ("--alpha-detect", "alpha_detect", "rad"),
                             ("--t-react", "t_react", "s"), ("--a-brake", "a_brake", "m/s²")):
        p.add_argument(flag, type=float, default=getattr(rb, name), dest=name, help=f"with --robot: {name} ({unit}, default {getattr(rb, name):g})")


def _robot_of(a):
    """The :class:`~sstruct_study.robot.Robot` of the parsed flags (refused by name when bad)."""
    from . import robot as R

    return R.Robot(a.m_R, a.omega_R, a.F_R_max, a.t_react, a.a_brake, a.F_detect, a.alpha_detect)


def _contacts(a) -> list[str]:
    return ["transient", "clamped"] if a.contact == "both" else [a.contact]


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m sstruct_study", description="Collision studies of the sstruct FMU against ISO/TS 15066 body regions (docs/collision.md).")
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("study", help="permissible speed per body region, S-structure vs rigid link")
    _common(s)
    s.add_argument("--designs", default="s,rigid", help="comma-separated: s (S-structure, Table 1 preloads, the stops), rigid, s-nostops (default s,rigid)")
    s.add_argument("--preloads", default=None, help="also study an S-structure with these preloads M0[1..N-1], N m, comma-separated")
    s.add_argument("--kinematics", default="small_angle", choices=["small_angle", "exact", "both"],
                   help="the FMU's kinematics: small_angle (the paper's, default), exact (issue 17: no 0.4 rad bound, only fold-back at pi/2), or both side by side")
    s.add_argument("--traces", type=int, default=2, help="regions per design with a force-time trace (default 2)")
    _robot_flags(s, "the robot in the loop: a robot of mass m_R carries the link, detects the contact, reacts and brakes; designs rigid + force detection, S + yield detection, S + force detection")
    s.add_argument("--react-curve", default="hand", help="with --robot: region of the permissible speed vs t_react plot, or 'none' (default hand)")
    o = sub.add_parser("optimize", help="preloads maximizing the smallest permissible speed over regions")
    _common(o)
    _robot_flags(o, "optimize for the robot in the loop: the S-structure with its yield switch on a robot that detects, reacts and brakes, over every region and contact type (--contact)")
    o.add_argument("--load", type=float, default=1.0, help="working tip load for the stiffness constraint, N (default 1)")
    o.add_argument("--delta-max", type=float, default=0.5e-3, help="largest static tip deflection under the working load, m (default 0.5e-3)")
    o.add_argument("--m0-min", type=float, default=None, help="lower bound of every M0_i, N m (default 0.1 x the smallest Table 1 value)")
    o.add_argument("--m0-max", type=float, default=None, help="upper bound of every M0_i, N m (default 10 x the largest Table 1 value)")
    o.add_argument("--opt-n-speeds", type=int, default=6, help="speeds of each sweep inside the optimizer (default 6; the verification uses --n-speeds)")
    o.add_argument("--opt-rtol", type=float, default=0.03, help="bisection tolerance inside the optimizer (default 0.03; the verification uses --rtol)")
    o.add_argument("--popsize", type=int, default=4, help="differential evolution population per dimension (default 4)")
    o.add_argument("--maxiter", type=int, default=8, help="differential evolution generations (default 8)")
    o.add_argument("--seed", type=int, default=1)
    sub.add_parser("regions", help="print the ISO/TS 15066 body-region table the study uses")
    return p


def settings_of(a) -> Settings:
    try:
        lo, hi = (float(x) for x in a.v_range.split(","))
    except ValueError:
        raise ValueError(f"--v-range must be LO,HI (got {a.v_range!r})") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise ValueError(f"--v-range speeds must be > 0 with LO < HI (got {a.v_range})")
    if a.n_speeds < 2:
        raise ValueError(f"--n-speeds must be >= 2 (got {a.n_speeds})")
    for name in ("rtol", "horizon"):
        v = getattr(a, name)
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"--{name.replace('_', '-')} must be > 0 (got {v})")
    if a.d_H < 0:
        raise ValueError(f"--d-H must be >= 0 (got {a.d_H})")
    if a.k_stop <= 0:
        raise ValueError(f"--k-stop must be > 0 (got {a.k_stop})")
    if a.alpha_stop is not None and a.alpha_stop <= 0:
        raise ValueError(f"--alpha-stop must be > 0 or 'none' (got {a.alpha_stop})")
    return Settings(horizon=a.horizon, f_lo=lo, f_hi=hi, n_speeds=a.n_speeds, rtol=a.rtol, d_H=a.d_H)


def _runner(a):
    from .runner import make_runner

    return make_runner("serial" if a.serial else "local", a.scheduler, a.workers, progress=not a.no_progress)


def cmd_regions() -> int:
    print(f"{'name':<10} {'region':<28} {'m_H kg':>7} {'K N/mm':>7} {'F_qs N':>7} {'F_T N':>7} {'v_rigid m/s':>11}")
    for r in REGIONS.values():
        ft = f"{r.F_T:.0f}" if r.F_T else "none"
        vr = f"{r.v_rigid():.3f}" if r.F_T else "not permitted"
        print(f"{r.name:<10} {r.label:<28} {r.m_H:>7g} {r.K / 1000:>7g} {r.F_qs:>7g} {ft:>7} {vr:>11}")
    print("Sources: shared/collision/ISO-TS-15066.md (Tables A.2/A.3 via open transcriptions; F_T = 2 F_qs; the TS itself was not read).")
    return 0


def _areas(text: str) -> dict:
    """``--contact-area``: one number for every region, or REGION:CM2 pairs."""
    from .robot import AREA, P_QS

    out = {}
    for item in [x.strip() for x in text.split(",") if x.strip()]:
        name, _, val = item.rpartition(":")
        v = float(val)
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"--contact-area must be > 0 cm² (got {item!r})")
        for r in ([name] if name else list(P_QS) + list(AREA)):
            out[r] = v
    return out


def cmd_robot_study(a) -> int:
    import time
    from dataclasses import replace

    from . import robot as R

    rb = _robot_of(a)
    regs = [r for r in regions(a.regions) + [custom_region(c) for c in a.custom_region] if r.transient_permitted]
    contacts = _contacts(a)
    areas = _areas(a.contact_area)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    speeds = R.study(a.fmu, regs, contacts, rb, areas, rtol=max(a.rtol, 0.01))
    print(R.table(speeds))
    m_link = links(FmuBlob.read(a.fmu)) * 0.098
    print("\nrigid column vs ISO/TS 15066 with m_R + m_link (free robot mass, no detection, transient):")
    free = replace(rb, omega_R=0.0)
    for r in regs:
        area = areas.get(r.name, R.AREA.get(r.name, R.AREA_DEFAULT))
        ts = R.ts_speed(r, rb, m_link, area)
        sim = R.permissible(a.fmu, R.FREE_RIGID, r, False, free, area, rtol=0.002)
        speeds.append(sim)
        print(f"  {r.name:<10} simulated {sim.v_perm:.3f} m/s, TS formula {ts:.3f} m/s ({100 * (sim.v_perm / ts - 1):+.2f} %)")
    curve = None
    if a.react_curve.lower() != "none":
        rc = [r for r in regs if r.name == a.react_curve]
        if rc:
            area = areas.get(rc[0].name, R.AREA.get(rc[0].name, R.AREA_DEFAULT))
            curve = R.react_curve(a.fmu, rc[0], "clamped" in contacts, rb, area)
            print(f"\npermissible speed vs t_react ({rc[0].name}, {'clamped' if 'clamped' in contacts else 'transient'}):")
            for name, pts in curve.items():
                print(f"  {name:<14} " + "  ".join(f"{1e3 * t:.0f} ms: {v:.3f}" for t, v in pts))
    from .report import write_csv

    write_csv(out / "robot_speeds.csv", [s.row() for s in speeds])
    (out / "robot_speeds.txt").write_text(R.table(speeds) + "\n")
    R.plot(out / "robot_force_time.png", speeds, rb, curve, f"{a.react_curve}: permissible speed vs t_react")
    print(f"\n{len(speeds)} permissible speeds in {time.perf_counter() - t0:.1f} s; robot: " +
          ", ".join(f"{k} = {getattr(rb, k):g}" for k in ("m_R", "omega_R", "F_R_max", "F_detect", "alpha_detect", "t_react", "a_brake")))
    print(f"wrote {out}/robot_speeds.csv, robot_speeds.txt, robot_force_time.png")
    return 0


def cmd_study(a) -> int:
    from .study import run_study

    if a.robot:
        return cmd_robot_study(a)

    s = settings_of(a)
    regs = regions(a.regions) + [custom_region(c) for c in a.custom_region]
    blob = FmuBlob.read(a.fmu)
    ds = []
    for name in [x.strip() for x in a.designs.split(",") if x.strip()]:
        if name == "s":
            ds.append(D.s_structure(blob, None, a.alpha_stop, a.k_stop))
        elif name == "rigid":
            ds.append(D.rigid(blob))
        elif name == "s-nostops":
            ds.append(D.s_structure(blob, None, None, a.k_stop, name="S-structure, no stops"))
        else:
            raise ValueError(f"unknown design {name!r}; valid: s, rigid, s-nostops")
    if a.preloads:
        m0 = [float(x) for x in a.preloads.split(",")]
        ds.append(D.s_structure(blob, m0, a.alpha_stop, a.k_stop, name="S-structure, preloads " + "/".join(f"{x:.3g}" for x in m0)))
    kins = ["small_angle", "exact"] if a.kinematics == "both" else [a.kinematics]
    base = ds
    ds = [D.with_kinematics(d, k) for d in base for k in kins]
    with _runner(a) as runner:
        res = run_study(runner, blob, ds, regs, s, Path(a.out), n_traces=a.traces)
    print(res.table())
    if len(kins) == 2:
        from .report import kinematics_comparison

        print()
        print(kinematics_comparison(res.speeds, [d.name for d in base]))
    n_fail = sum(1 for r in res.sweep + res.bisection if not r.ok)
    print(f"\n{len(res.sweep) + len(res.bisection)} cases ({n_fail} failed, rows kept) in {res.seconds:.1f} s on {runner.name}; "
          f"N = {links(blob)}; designs: " + "; ".join(f"{d.name} (h_int {d.h_int:.3g} s)" for d in ds))
    print(f"wrote {a.out}/cases.csv, speeds.csv, speeds.txt, force_vs_speed.png, permissible_speed.png" + (", force_time.png" if res.traces else ""))
    return 0


def cmd_optimize(a) -> int:
    from .optimize import optimize_preloads
    from .report import plot_preloads
    from .study import run_study

    s = settings_of(a)
    regs = [r for r in regions(a.regions) + [custom_region(c) for c in a.custom_region] if r.transient_permitted]
    blob = FmuBlob.read(a.fmu)
    t1 = D.table1_preloads(blob)
    from .optimize import M0_MAX_FACTOR

    bounds = (a.m0_min if a.m0_min is not None else 0.1 * min(t1), a.m0_max if a.m0_max is not None else M0_MAX_FACTOR * max(t1))
    if not (0 <= bounds[0] < bounds[1]):
        raise ValueError(f"preload bounds must satisfy 0 <= m0-min < m0-max (got {bounds})")
    if a.load <= 0 or a.delta_max <= 0:
        raise ValueError(f"--load and --delta-max must be > 0 (got {a.load}, {a.delta_max})")
    out = Path(a.out)
    robot = None
    if a.robot:
        from .optimize import RobotObjective

        if a.alpha_stop != D.ALPHA_STOP or a.k_stop != D.K_STOP:
            raise ValueError(f"--robot optimizes the robot study's S-structure, whose end stops are the study's ({D.ALPHA_STOP} rad, {D.K_STOP:g} N m/rad): "
                             "--alpha-stop/--k-stop cannot change them")
        robot = RobotObjective(_robot_of(a), tuple(_contacts(a)), _areas(a.contact_area))
    with _runner(a) as runner:
        if a.opt_n_speeds < 2 or not (a.opt_rtol > 0):
            raise ValueError(f"--opt-n-speeds must be >= 2 and --opt-rtol > 0 (got {a.opt_n_speeds}, {a.opt_rtol})")
        s_opt = Settings(horizon=s.horizon, f_lo=s.f_lo, f_hi=s.f_hi, n_speeds=a.opt_n_speeds, rtol=a.opt_rtol, d_H=s.d_H)
        opt = optimize_preloads(runner, blob, regs, s_opt, a.load, a.delta_max, bounds, a.alpha_stop, a.k_stop, a.popsize, a.maxiter, a.seed, robot)
        if robot is not None:
            return _report_robot_optimum(a, runner, blob, regs, opt, robot, out)
        _write_trail(out, opt)
        # verification by simulation: the optimum and Table 1 through a full study at the finer
        # --n-speeds / --rtol (an independent bisection, not the optimizer's own numbers), and the
        # static deflection again from the FMU
        best = D.s_structure(blob, opt.M0, a.alpha_stop, a.k_stop, name="optimized")
        base = D.s_structure(blob, None, a.alpha_stop, a.k_stop, name="Table 1")
        res = run_study(runner, blob, [base, best, D.rigid(blob)], regs, s, out, n_traces=1)
        from .fmu import run_static

        st = runner.map(run_static, blob, D.static_cases(best, a.load), "static check")
        defl_check = st[0].y_tip - st[1].y_tip
        plot_preloads(out / "preloads.png", opt, a.load, a.delta_max)
    print(f"optimizer: {opt.nfev} designs evaluated ({opt.message})")
    _print_preloads(opt)
    vmin = {d: min((sr.v_perm if sr.status in ("ok", "above range") else 0.0) for sr in res.speeds if sr.design == d) for d in ("Table 1", "optimized", "rigid")}
    print(f"static tip deflection under {a.load:g} N: Table 1 {opt.table1_deflection * 1e3:.4g} mm, optimized {opt.deflection * 1e3:.4g} mm "
          f"(re-checked {defl_check * 1e3:.4g} mm; limit {a.delta_max * 1e3:g} mm)")
    print(f"smallest permissible speed over {', '.join(r.name for r in regs)} (verified by simulation): Table 1 {vmin['Table 1']:.3f} m/s, "
          f"optimized {vmin['optimized']:.3f} m/s (gain x{vmin['optimized'] / vmin['Table 1']:.2f}; optimizer's own estimate {opt.v_min:.3f}), rigid {vmin['rigid']:.3f} m/s")
    print(res.table())
    return 0


def _write_trail(out: Path, opt) -> None:
    """``optimizer.csv``: every design the optimizer tried, its deflection, feasibility and speeds."""
    from .report import write_csv

    write_csv(out / "optimizer.csv", [
        {"M0": " ".join(repr(x) for x in e.M0), "deflection": e.deflection, "feasible": e.feasible, "v_min": e.v_min,
         **{f"v_{k}": v for k, v in e.per_region.items()}} for e in opt.evaluations
    ])


def _print_preloads(opt) -> None:
    """The optimized preloads beside Table 1's, joint by joint."""
    print(f"{'joint':>5} {'Table 1 M0 [N m]':>17} {'optimized M0 [N m]':>19} {'ratio':>7}")
    for i, (x, y) in enumerate(zip(opt.table1, opt.M0), 1):
        print(f"{i:>5} {x:>17.4g} {y:>19.4g} {y / x:>7.3g}")


def _report_robot_optimum(a, runner, blob, regs, opt, robot, out: Path) -> int:
    """``optimize --robot``: the optimum verified by an independent robot study (bisection at
    ``--rtol``) beside Table 1's preloads and the rigid link, the trail and the preload plot."""
    from . import robot as R
    from .report import plot_preloads

    _write_trail(out, opt)
    designs = [robot.design(None, "Table 1 + yield"), robot.design(opt.M0, "optimized + yield"), R.DESIGNS[0]]
    tasks = [(d, r, c == "clamped", robot.robot, robot.area(r), max(a.rtol, 0.01)) for r in regs for c in robot.contacts for d in designs]
    speeds = runner.map(R.permissible_task, blob, tasks, "verification (robot)")
    plot_preloads(out / "preloads.png", opt, a.load, a.delta_max)
    (out / "optimizer_robot.txt").write_text(R.table(speeds) + "\n")
    print(f"optimizer: {opt.nfev} designs evaluated ({opt.message}); robot in the loop, contacts {', '.join(robot.contacts)}")
    _print_preloads(opt)
    vmin = {d.name: min(sp.v_perm for sp in speeds if sp.design == d.name) for d in designs}
    print(f"static tip deflection under {a.load:g} N: Table 1 {opt.table1_deflection * 1e3:.4g} mm, optimized {opt.deflection * 1e3:.4g} mm "
          f"(limit {a.delta_max * 1e3:g} mm)")
    print(f"smallest permissible speed over {', '.join(r.name for r in regs)} x {', '.join(robot.contacts)} (verified by simulation): "
          f"Table 1 {vmin['Table 1 + yield']:.3f} m/s, optimized {vmin['optimized + yield']:.3f} m/s "
          f"(gain x{vmin['optimized + yield'] / vmin['Table 1 + yield']:.2f}; optimizer's own estimate {opt.v_min:.3f}), "
          f"rigid + force {vmin['rigid + force']:.3f} m/s")
    print(R.table(speeds))
    print(f"wrote {out}/optimizer.csv, optimizer_robot.txt, preloads.png")
    return 0


def main(argv=None) -> int:
    a = parser().parse_args(argv)
    try:
        if a.command == "regions":
            return cmd_regions()
        return cmd_study(a) if a.command == "study" else cmd_optimize(a)
    except (UnknownRegion, ValueError, FileNotFoundError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
