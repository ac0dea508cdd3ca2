"""Preload design: the M0_1 .. M0_{N-1} that maximize the smallest permissible speed over chosen
body regions, with the link still stiff in normal work.

Problem (issue 11, item 6)::

    maximize    min_r v_perm(M0, r)                   (r over the chosen regions, bisection)
    subject to  y_tip(T_r = 0) - y_tip(T_r = T_w) <= delta_max   (static tip deflection under a
                                                                  working load T_w; the FMU's
                                                                  static initialisation)
                M0_lo <= M0_i <= M0_hi, the study's end stops fixed.

The objective is a bisection result, so it is piecewise constant at the scale of ``rtol`` and has no
useful gradient: scipy's ``differential_evolution`` (derivative-free, global, seeded so the run is
reproducible) searches it, ``vectorized`` so that a whole population is evaluated at once: its static
cases, then its speed sweeps and every bisection round, are each one batch on the runner (Dask).
Infeasible designs are not simulated and score ``deflection / delta_max`` > 0, worse than every
feasible design (whose score is ``-v_min <= 0``): feasibility first, then speed (Deb's rule).
The search starts from a population that includes Table 1's preloads.

**With the robot in the loop** (issue 18, ``optimize --robot``): the speeds are those of
:mod:`sstruct_study.robot` — the S-structure with its yield switch on a robot that detects,
reacts and brakes — over every chosen region *and contact type* (transient, clamped or both), so
that a clamped case's criterion (peak force and the settled clamping force) steers the preloads
as well: ``v_min = min over (region, contact) of v_perm``. Each (design, region, contact) is one
bisection, one task on the runner.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .cases import Design
from .designs import ALPHA_STOP, K_STOP, s_structure, static_cases
from .fmu import FmuBlob, links, run_static
from .iso import BodyRegion
from .search import Settings, permissible_speeds


#: Default upper bound of every preload, times the largest of Table 1 (2.72 N m): 27 N m, a
#: preload spring force of 1.1 kN at the prototype's 25 mm lever (Table 1's: 109 N), an order of
#: magnitude beyond the paper's hardware but not beyond a redesigned joint. Unbounded, the search
#: runs to whatever bound it is given (a trial with 30x ended at 81 N m, the bound), because the
#: energy a joint absorbs before its stop grows with M0; stiffer joints also lower h_stable.
M0_MAX_FACTOR = 10.0


@dataclass
class Evaluation:
    """One design the optimizer tried: preloads (N m), deflection (m), min permissible speed."""

    M0: tuple
    deflection: float
    feasible: bool
    v_min: float
    per_region: dict = field(default_factory=dict)


@dataclass
class OptResult:
    """The optimizer's answer and its trail."""

    M0: tuple
    v_min: float
    deflection: float
    evaluations: list
    nfev: int
    message: str
    table1: tuple
    table1_v_min: float = math.nan
    table1_deflection: float = math.nan


@dataclass(frozen=True)
class RobotObjective:
    """The robot-in-the-loop objective: the robot (:class:`sstruct_study.robot.Robot`), the
    contact types (``"transient"``, ``"clamped"``), the contact areas (cm², by region name) and
    the S-structure's detection sensor (``"yield"``, its default, or ``"force"``)."""

    robot: object
    contacts: tuple = ("transient", "clamped")
    areas: dict = field(default_factory=dict)
    sensor: str = "yield"

    def design(self, m0, name: str):
        """The S-structure with preloads ``m0`` (N m) and this objective's sensor."""
        from .robot import RobotDesign

        return RobotDesign(name, "s", self.sensor, None if m0 is None else tuple(float(x) for x in m0))

    def area(self, region: BodyRegion) -> float:
        """The contact area (cm²) of ``region``."""
        from .robot import AREA, AREA_DEFAULT

        return self.areas.get(region.name, AREA.get(region.name, AREA_DEFAULT))


class PreloadProblem:
    """The objective of :func:`optimize_preloads`, evaluated a population at a time on ``runner``."""

    def __init__(self, runner, blob: FmuBlob, regions: list[BodyRegion], s: Settings, load: float, delta_max: float, alpha_stop, k_stop,
                 robot: RobotObjective | None = None):
        self.runner, self.blob, self.regions, self.s = runner, blob, regions, s
        self.load, self.delta_max, self.alpha_stop, self.k_stop = load, delta_max, alpha_stop, k_stop
        self.robot = robot
        self.evaluations: list[Evaluation] = []
        self._n = 0

    def design(self, m0) -> Design:
        self._n += 1
        return s_structure(self.blob, [float(x) for x in m0], self.alpha_stop, self.k_stop, name=f"opt-{self._n}")

    def design_or_refusal(self, m0) -> Design | None:
        """:meth:`design`, or ``None`` when the FMU refuses it (e.g. its stability probe cannot
        initialise it); the reason is printed, and the optimizer scores the design infeasible."""
        try:
            return self.design(m0)
        except ValueError as e:
            print(f"optimizer: design M0 = {', '.join(f'{x:.4g}' for x in m0)} refused: {e}")
            return None

    def deflections(self, designs: list[Design]) -> list[float]:
        """Static tip deflection (m, > 0 down) of each design under the working load."""
        cases = [c for d in designs for c in static_cases(d, self.load)]
        res = self.runner.map(run_static, self.blob, cases, "static deflections")
        out = []
        for a, b in zip(res[0::2], res[1::2]):
            out.append(a.y_tip - b.y_tip if a.ok and b.ok else math.inf)
        return out

    def evaluate(self, population: np.ndarray) -> np.ndarray:
        """Scores (lower is better) of the columns of ``population`` (shape (N-1, S))."""
        cols = [tuple(float(v) for v in population[:, j]) for j in range(population.shape[1])]
        designs = [self.design_or_refusal(c) for c in cols]
        built = [d for d in designs if d is not None]
        defl_of = dict(zip([d.name for d in built], self.deflections(built))) if built else {}
        # a design the FMU refuses (None; its reason printed by design_or_refusal) is infeasible
        defl = [defl_of[d.name] if d is not None else math.inf for d in designs]
        feasible = [d <= self.delta_max for d in defl]
        sim = [(c, d) for c, d, ok in zip(cols, designs, feasible) if ok]
        by_design = self.robot_speeds(sim) if self.robot is not None else self.study_speeds([d for _, d in sim])
        scores = np.empty(len(cols))
        for j, (c, d, dl, ok) in enumerate(zip(cols, designs, defl, feasible)):
            if ok:
                per = by_design[d.name]
                vmin = min(per.values())
                scores[j] = -vmin
            else:
                per, vmin = {}, math.nan
                scores[j] = dl / self.delta_max if math.isfinite(dl) else 1e6
            self.evaluations.append(Evaluation(c, dl, ok, vmin, per))
        return scores

    def study_speeds(self, designs: list[Design]) -> dict[str, dict]:
        """``{design: {region: v_perm}}`` of the transient study (m/s; 0 where none passed)."""
        speeds, _, _ = permissible_speeds(self.runner, self.blob, designs, self.regions, self.s, label="optimizer bisection") if designs else ([], [], [])
        out: dict[str, dict] = {}
        for sr in speeds:
            v = sr.v_perm if sr.status in ("ok", "above range") else 0.0
            out.setdefault(sr.design, {})[sr.region.name] = v
        return out

    def robot_speeds(self, sim: list[tuple]) -> dict[str, dict]:
        """``{design: {"region/contact": v_perm}}`` with the robot in the loop (m/s; 0 where even
        the lowest speed fails), for the ``(preloads, design)`` pairs ``sim``."""
        from .robot import permissible_task

        ob = self.robot
        tasks, keys = [], []
        for m0, d in sim:
            rd = ob.design(m0, d.name)
            for r in self.regions:
                for contact in ob.contacts:
                    tasks.append((rd, r, contact == "clamped", ob.robot, ob.area(r), self.s.rtol))
                    keys.append((d.name, f"{r.name}/{contact}"))
        res = self.runner.map(permissible_task, self.blob, tasks, "optimizer bisection (robot)") if tasks else []
        out: dict[str, dict] = {}
        for (name, key), sp in zip(keys, res):
            out.setdefault(name, {})[key] = sp.v_perm
        return out


def optimize_preloads(
    runner,
    blob: FmuBlob,
    regions: list[BodyRegion],
    s: Settings,
    load: float = 1.0,
    delta_max: float = 0.5e-3,
    bounds: tuple[float, float] | None = None,
    alpha_stop: float | None = ALPHA_STOP,
    k_stop: float = K_STOP,
    popsize: int = 4,
    maxiter: int = 8,
    seed: int = 1,
    robot: RobotObjective | None = None,
) -> OptResult:
    """Runs the optimizer; see the module's docstring. ``bounds`` (N m) on every M0_i: default
    from 0.1 times the smallest to 10 times the largest Table 1 preload (:data:`M0_MAX_FACTOR`).
    ``robot``: optimize for the robot in the loop over its contact types (the robot study's
    bisection, ``s.rtol``) instead of the transient study without a robot."""
    from scipy.optimize import differential_evolution

    regions = [r for r in regions if r.transient_permitted]
    if not regions:
        raise ValueError("the optimizer needs at least one region where transient contact is permitted")
    n = links(blob)
    table1 = tuple(s_structure(blob, None, alpha_stop, k_stop).param(f"M0[{i}]") for i in range(1, n))
    lo, hi = bounds if bounds is not None else (0.1 * min(table1), M0_MAX_FACTOR * max(table1))
    prob = PreloadProblem(runner, blob, regions, s, load, delta_max, alpha_stop, k_stop, robot)
    x0 = np.clip(np.array(table1), lo, hi)
    prob.evaluate(np.array(table1).reshape(-1, 1))  # the baseline, Table 1 itself
    t1 = prob.evaluations[0]
    res = differential_evolution(
        prob.evaluate,
        bounds=[(lo, hi)] * (n - 1),
        x0=x0,
        popsize=popsize,
        maxiter=maxiter,
        seed=seed,
        polish=False,
        tol=0.0,
        vectorized=True,
        updating="deferred",
        init="latinhypercube",
    )
    best = min((e for e in prob.evaluations if e.feasible), key=lambda e: -e.v_min, default=None)
    out = OptResult(
        M0=best.M0 if best else tuple(res.x),
        v_min=best.v_min if best else math.nan,
        deflection=best.deflection if best else math.nan,
        evaluations=prob.evaluations,
        nfev=len(prob.evaluations),
        message=str(res.message),
        table1=table1,
    )
    out.table1_v_min, out.table1_deflection = t1.v_min, t1.deflection
    return out


def design_of(blob: FmuBlob, m0, alpha_stop=ALPHA_STOP, k_stop=K_STOP, name="optimized") -> Design:
    """The S-structure with preloads ``m0`` and the study's stops."""
    return s_structure(blob, m0, alpha_stop, k_stop, name=name)


__all__ = ["OptResult", "PreloadProblem", "RobotObjective", "optimize_preloads", "design_of"]
