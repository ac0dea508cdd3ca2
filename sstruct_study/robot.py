"""The robot in the loop (issue 18): permissible speeds of a real cobot that carries the link,
detects the contact, reacts and brakes — for a free (transient) and a clamped (quasi-static)
contact, with force and pressure limits.

The FMU's robot (docs/collision.md, "The robot in the loop"): a mass ``m_R`` at the clamp under a
velocity servo (``omega_R``, ``F_R_max``), collision detection by its external-force estimate
(``F_detect``) or by a yield switch on the S-structure's joints (``alpha_detect``), ``t_react``
later a controlled stop at ``a_brake``, then the brakes hold it. The body region sits ``d_H``
ahead of the tip, at rest; ``clamped`` backs it by a wall.

Criteria (ISO/TS 15066 as the project's notes transcribe it, ``shared/collision/ISO-TS-15066.md``):
the transient limit is ``F_lim_T = 2 min(F_qs, p_qs A)`` (S2's rule: the factor 2 on ``min(F, p·A)``),
the quasi-static one ``F_lim_qs = min(F_qs, p_qs A)``. A transient case passes when its peak
``F_c <= F_lim_T``; a clamped case when its peak ``F_c <= F_lim_T`` **and** the residual clamping
force ``F_c_end <= F_lim_qs``, read once the link has settled (the spread of ``F_c`` over the last
``SETTLE`` s below 1 % of it, or 0.5 N).

Every default below is in :data:`DEFAULTS` with its source or marked as an assumption
(docs/collision.md lists them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .designs import ALPHA_STOP, CLAMP, K_RIGID, K_STOP
from .iso import BodyRegion

#: Quasi-static pressure limits p_qs (N/cm²) per region, the lowest of its specific areas (S2,
#: consistent with S1 and U2 of the notes, Table A.2).
P_QS = {"neck": 140, "back": 160, "chest": 120, "abdomen": 140, "pelvis": 210, "upper_arm": 190,
        "lower_arm": 180, "hand": 190, "thigh": 220, "lower_leg": 210}

#: Default contact areas A (cm²) per region: the area the TS's own worked PFL example uses for the
#: hand (1 cm², S1) for the small regions; 4 cm² (a 2 cm × 2 cm tool face, assumption) for the
#: trunk and legs. Set per region with ``--contact-area``.
AREA = {"hand": 1.0, "lower_arm": 1.0, "upper_arm": 1.0, "neck": 1.0}
AREA_DEFAULT = 4.0


@dataclass(frozen=True)
class Robot:
    """The robot's parameters (SI). Defaults and their sources: docs/collision.md."""

    m_R: float = 20.0
    omega_R: float = 100.0
    F_R_max: float = 500.0
    t_react: float = 0.02
    a_brake: float = 5.0
    F_detect: float = 20.0
    alpha_detect: float = 3e-3

    def __post_init__(self):
        for name in ("m_R", "F_R_max", "a_brake"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite number > 0 (got {v!r})")
        for name in ("omega_R", "t_react", "F_detect", "alpha_detect"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be a finite number >= 0 (got {v!r})")


#: Sources of the defaults (docs/collision.md repeats them).
DEFAULTS = {
    "m_R": "20 kg: the issue's set-up (a 20 kg robot); ISO/TS 15066's estimate M/2 + m_L for an arm of the 5-10 kg payload class — assumption, the arm masses were not verified in a manual",
    "omega_R": "100 rad/s: a ~16 Hz velocity loop at the flange — assumption",
    "F_R_max": "500 N: the drive's force limit at the flange — assumption",
    "t_react": "20 ms: the issue's set-up — assumption; public UR data give far longer worst cases (UR5/CB3 manual: TCP force limit detection time 250 ms)",
    "a_brake": "5 m/s²: the issue's set-up — assumption; UR5/CB3 stop-category-0 stopping times 164-530 ms at full joint speed (UR5/CB3 manual, appendix A) are of this order",
    "F_detect": "20 N: libfranka's default collision force thresholds (setCollisionBehavior in its examples: 20-25 N); UR's force limit has a 25 N trueness (UR5/CB3 and e-Series manuals)",
    "alpha_detect": "3 mrad: a yield switch on the joints — assumption (a few encoder counts)",
}

#: Window (s) over which a clamped case's force must be steady to count as settled.
SETTLE = 0.02
#: The RK4 substep (s) of every robot case: below the stability limit of the rigid link on the
#: study's clamp (2e-6 s is the round step below it, tests/model_robot.rs) and of the S-structure.
H_INT = 2e-6
#: Gap between tip and body at the start (m).
D_H = 1e-3


def limits(region: BodyRegion, area_cm2: float) -> tuple[float, float]:
    """``(F_lim_T, F_lim_qs)`` (N) for ``region`` with contact area ``area_cm2``."""
    f_qs = region.F_qs
    p = P_QS.get(region.name)
    if p is not None:
        f_qs = min(f_qs, p * area_cm2)
    return 2.0 * f_qs, f_qs


@dataclass(frozen=True)
class RobotDesign:
    """A link design with its detection sensor: ``sensor`` is ``force`` or ``yield``; ``M0`` the
    S-structure's preloads M0[1..N-1] (N m), ``None`` for the FMU's (Table 1)."""

    name: str
    link: str  # "rigid" or "s"
    sensor: str  # "force", "yield" or "none"
    M0: tuple | None = None

    def params(self, robot: Robot) -> dict:
        p = dict(CLAMP)
        if self.link == "rigid":
            p.update({f"k[{i}]": K_RIGID for i in range(1, 6)})
        else:
            p.update({f"alpha_stop[{i}]": ALPHA_STOP for i in range(1, 6)})
            p["k_stop"] = K_STOP
            if self.M0 is not None:
                if len(self.M0) != 5:
                    raise ValueError(f"the robot study's S-structure has 5 joints (N = 6); got {len(self.M0)} preloads")
                p.update({f"M0[{i}]": float(m) for i, m in enumerate(self.M0, 1)})
        p["F_detect"] = robot.F_detect if self.sensor == "force" else 0.0
        p["alpha_detect"] = robot.alpha_detect if self.sensor == "yield" else 0.0
        return p


#: The rigid link on a free robot mass without detection: ISO/TS 15066's own model (its column
#: must equal the TS formula with m_R + m_link).
FREE_RIGID = RobotDesign("rigid, free mass", "rigid", "none")

DESIGNS = [
    RobotDesign("rigid + force", "rigid", "force"),
    RobotDesign("S + yield", "s", "yield"),
    RobotDesign("S + force", "s", "force"),
]



@dataclass
class RobotCase:
    """What one run gave: the peak and the held force (N), detection time (s, NaN if none),
    the robot's travel from detection to standstill (m), max |theta| (rad), whether the clamped
    force settled, and the trace."""

    v: float
    F_peak: float
    F_end: float
    t_detect: float
    stop_distance: float
    theta_max: float
    stopped: bool
    settled: bool
    trace: dict = field(default_factory=dict)
    #: why the FMU refused a step ("" when it did not)
    failed: str = ""

    @property
    def valid(self) -> bool:
        return self.theta_max <= 0.4


#: Longest run (s): a case that has not stopped and settled by then is not permissible.
HORIZON = 5.0
#: Communication step (s) of a run: every output is sampled here, the peak is F_c_max over every
#: RK4 substep.
H_COMM = 1e-3


def run(fmu, design: RobotDesign, region: BodyRegion, v: float, clamped: bool, robot: Robot) -> RobotCase:
    """One run of the real FMU (FMI 2.0 Co-Simulation, located events), stepped until the robot
    has stopped and ``F_c`` has been steady for :data:`SETTLE` (clamped) or the contact is over
    (transient: the body separated, or the robot stopped and the force steady), or
    :data:`HORIZON`. ``fmu``: a path or an :class:`~sstruct_study.fmu.FmuBlob`."""
    from .fmu import FmuBlob, loaded, release

    blob = fmu if isinstance(fmu, FmuBlob) else _blob(str(fmu))
    fm = loaded(blob)
    slave, callbacks, messages = fm.slave()
    messages.clear()
    start = {
        "contact": True, "clamped": clamped, "m_H": region.m_H, "K_H": region.K, "v_H": 0.0,
        "d_H": D_H, "robot": True, "m_R": robot.m_R, "v_R": v, "omega_R": robot.omega_R,
        "F_R_max": robot.F_R_max, "t_react": robot.t_react, "a_brake": robot.a_brake,
        "h_int": H_INT, "locate_events": True, **design.params(robot),
    }
    names = ["F_c", "d_R", "t_detect"]
    vrs = [fm.vr(n) for n in names]
    bools = [fm.vr("stopped"), fm.vr("detected")]
    trace = {"time": [0.0], "F_c": [0.0], "d_R": [0.0]}
    from fmpy.fmi1 import FMICallException

    failed = ""
    slave.instantiate(callbacks=callbacks, loggingOn=False)
    try:
        slave.setupExperiment(startTime=0.0)
        fm.set_values(slave, tuple(start.items()))
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        t, k, window = 0.0, 0, round(SETTLE / H_COMM)
        stopped = detected = False
        t_det = math.nan
        while t < HORIZON:
            k += 1
            t_next = k * H_COMM
            try:
                slave.doStep(t, t_next - t)
            except FMICallException:
                # the FMU refused the step (diverged, left the model's angle range): not
                # permissible, for the reason it logged
                failed = messages[-1][1] if messages else f"step refused at t = {t:.6g} s"
                break
            t = t_next
            f_c, d_r, t_det = slave.getReal(vrs)
            stopped, detected = (bool(b) for b in slave.getBoolean(bools))
            trace["time"].append(t)
            trace["F_c"].append(f_c)
            trace["d_R"].append(d_r)
            if stopped and len(trace["F_c"]) > window:
                tail = trace["F_c"][-window - 1:]
                if max(tail) - min(tail) <= max(0.01 * abs(f_c), 0.5):
                    break
            # transient: the body has left (no force for twice the settling window after a
            # contact; it flies off faster than the robot follows)
            # (and the robot has stopped, when it detected the contact and can stop: the
            # stopping distance is the travel to standstill)
            left = max(trace["F_c"]) > 0.0 and not any(trace["F_c"][-2 * window:])
            if not clamped and left and (stopped or not detected or robot.omega_R == 0.0):
                break
        try:
            f_max, theta_max, f_end = slave.getReal([fm.vr("F_c_max"), fm.vr("theta_max"), fm.vr("F_c_end")])
        except FMICallException:
            f_max = theta_max = f_end = math.nan
    finally:
        release(slave)
    tr = {key: np.array(val) for key, val in trace.items()}
    tail = tr["F_c"][tr["time"] >= tr["time"][-1] - SETTLE]
    settled = stopped and float(np.max(tail) - np.min(tail)) <= max(0.01 * abs(float(tr["F_c"][-1])), 0.5)
    t_det = t_det if detected else math.nan
    d_at = float(np.interp(t_det, tr["time"], tr["d_R"])) if detected else math.nan
    return RobotCase(v, f_max, f_end, t_det, float(tr["d_R"][-1]) - d_at, theta_max, stopped, settled, tr, failed)


_BLOBS: dict = {}


def _blob(path: str):
    from .fmu import FmuBlob

    if path not in _BLOBS:
        _BLOBS[path] = FmuBlob.read(path)
    return _BLOBS[path]


def passes(c: RobotCase, clamped: bool, f_t: float, f_qs: float) -> tuple[bool, str]:
    """Whether a case is permissible, and what limits it when not."""
    if c.failed:
        return False, "failed"
    if not c.valid:
        return False, "small-angle bound"
    if c.F_peak > f_t:
        return False, "peak force"
    if clamped:
        if not c.stopped:
            return False, "no stop"
        if not c.settled:
            return False, "not settled"
        if c.F_end > f_qs:
            return False, "clamping force"
    return True, ""


@dataclass
class RobotSpeed:
    """The permissible speed of one (region, contact, design) and the case at it."""

    region: str
    contact: str
    design: str
    v_perm: float
    limited_by: str
    at: RobotCase | None
    F_lim_T: float
    F_lim_qs: float

    def row(self) -> dict:
        a = self.at
        return {
            "region": self.region, "contact": self.contact, "design": self.design,
            "v_perm": self.v_perm, "limited_by": self.limited_by,
            "t_detect": a.t_detect if a else math.nan,
            "stop_distance": a.stop_distance if a else math.nan,
            "F_peak": a.F_peak if a else math.nan, "F_end": a.F_end if a else math.nan,
            "theta_max": a.theta_max if a else math.nan, "valid": a.valid if a else False,
            "F_lim_T": self.F_lim_T, "F_lim_qs": self.F_lim_qs,
        }


def permissible(fmu: str, design: RobotDesign, region: BodyRegion, clamped: bool, robot: Robot,
                area_cm2: float, v_lo: float = 0.02, v_hi: float = 4.0, rtol: float = 0.02) -> RobotSpeed:
    """The largest speed in ``[v_lo, v_hi]`` shown permissible (bisection on a log scale to
    ``rtol``; monotone in v assumed, as the transient study does)."""
    f_t, f_qs = limits(region, area_cm2)
    contact = "clamped" if clamped else "transient"
    lo = run(fmu, design, region, v_lo, clamped, robot)
    ok, why = passes(lo, clamped, f_t, f_qs)
    if not ok:
        return RobotSpeed(region.name, contact, design.name, 0.0, f"below range ({why})", None, f_t, f_qs)
    hi = run(fmu, design, region, v_hi, clamped, robot)
    ok_hi, why_hi = passes(hi, clamped, f_t, f_qs)
    if ok_hi:
        return RobotSpeed(region.name, contact, design.name, v_hi, "above range", hi, f_t, f_qs)
    a, b = v_lo, v_hi
    while b / a - 1 > rtol:
        m = math.sqrt(a * b)
        c = run(fmu, design, region, m, clamped, robot)
        ok, why = passes(c, clamped, f_t, f_qs)
        if ok:
            a, lo = m, c
        else:
            b, why_hi = m, why
    return RobotSpeed(region.name, contact, design.name, a, why_hi, lo, f_t, f_qs)


def permissible_task(blob, task: tuple) -> RobotSpeed:
    """:func:`permissible` of ``task = (design, region, clamped, robot, area_cm2, rtol)`` on
    ``blob``: one bisection, the unit of work the optimizer hands a runner (Dask or serial)."""
    design, region, clamped, robot, area, rtol = task
    return permissible(blob, design, region, clamped, robot, area, rtol=rtol)


def ts_speed(region: BodyRegion, robot: Robot, m_link: float, area_cm2: float) -> float:
    """ISO/TS 15066's permissible transient speed with the robot's mass plus the link's:
    ``F_lim_T / sqrt(mu K_H)``, ``mu = (1/m_H + 1/(m_R + m_link))⁻¹``."""
    mu = 1.0 / (1.0 / region.m_H + 1.0 / (robot.m_R + m_link))
    return limits(region, area_cm2)[0] / math.sqrt(mu * region.K)


def study(fmu: str, regions: list[BodyRegion], contacts: list[str], robot: Robot, areas: dict,
          designs=DESIGNS, rtol: float = 0.02) -> list[RobotSpeed]:
    """Every (region, contact, design)."""
    out = []
    for r in regions:
        for contact in contacts:
            for d in designs:
                out.append(permissible(fmu, d, r, contact == "clamped", robot,
                                       areas.get(r.name, AREA.get(r.name, AREA_DEFAULT)), rtol=rtol))
    return out


def table(speeds: list[RobotSpeed]) -> str:
    """The study's table, one line per (region, contact, design)."""
    w = max([14] + [len(s.design) for s in speeds])
    head = (f"{'region':<10} {'contact':<10} {'design':<{w}} {'v_perm m/s':>10} {'limited by':<18} "
            f"{'t_detect ms':>11} {'stop mm':>8} {'F_peak N':>9} {'F_end N':>8} {'max|th|':>8} valid")
    lines = [head]
    for s in speeds:
        a = s.at
        f = lambda x, k=1.0, p=1: "-" if a is None or not math.isfinite(x) else f"{k * x:.{p}f}"
        lines.append(
            f"{s.region:<10} {s.contact:<10} {s.design:<{w}} {s.v_perm:>10.3f} {s.limited_by:<18} "
            f"{f(a.t_detect if a else math.nan, 1e3):>11} {f(a.stop_distance if a else math.nan, 1e3):>8} "
            f"{f(a.F_peak if a else math.nan):>9} {f(a.F_end if a else math.nan):>8} "
            f"{f(a.theta_max if a else math.nan, 1.0, 3):>8} {a.valid if a else '-'}")
    return "\n".join(lines)


def react_curve(fmu: str, region: BodyRegion, clamped: bool, robot: Robot, area_cm2: float,
                t_reacts=(0.0, 0.02, 0.05, 0.1), designs=DESIGNS[:2], rtol: float = 0.03) -> dict:
    """Permissible speed vs ``t_react`` for one region: ``{design: [(t_react, v_perm), ...]}``."""
    return {d.name: [(t, permissible(fmu, d, region, clamped, replace(robot, t_react=t), area_cm2, rtol=rtol).v_perm)
                     for t in t_reacts] for d in designs}


def plot(path, speeds: list[RobotSpeed], robot: Robot, curve: dict | None = None, curve_label: str = "") -> None:
    """Force-time traces at the permissible speed with detection and stop marked, and the
    permissible speed vs t_react."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = 2 if curve else 1
    fig, axes = plt.subplots(1, n, figsize=(6.5 * n, 4.5))
    ax = axes[0] if n == 2 else axes
    # the first two regions' clamped cases (or transient, without clamping), every design
    shown = list(dict.fromkeys(s.region for s in speeds))[:2]
    contact = "clamped" if any(s.contact == "clamped" for s in speeds) else "transient"
    for s in speeds:
        if s.region not in shown or s.contact != contact:
            continue
        a = s.at
        if a is None or not a.trace:
            continue
        (line,) = ax.plot(1e3 * a.trace["time"], a.trace["F_c"], label=f"{s.region} {s.contact} {s.design} @ {s.v_perm:.2f} m/s")
        if math.isfinite(a.t_detect):
            ax.axvline(1e3 * a.t_detect, color=line.get_color(), ls=":", lw=0.8)
            ax.axvline(1e3 * (a.t_detect + robot.t_react), color=line.get_color(), ls="--", lw=0.8)
    ax.set_xlabel("time (ms); dotted: detection, dashed: stop begins")
    ax.set_xlim(0, 400)
    ax.set_ylabel("contact force F_c (N)")
    ax.legend(fontsize=6)
    if curve:
        ax2 = axes[1]
        for name, pts in curve.items():
            ax2.plot([1e3 * t for t, _ in pts], [v for _, v in pts], "o-", label=name)
        ax2.set_xlabel("reaction time t_react (ms)")
        ax2.set_ylabel("permissible speed (m/s)")
        ax2.set_title(curve_label, fontsize=9)
        ax2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
