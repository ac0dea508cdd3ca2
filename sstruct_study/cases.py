"""What one simulation of the study is: a link design, a body region, an approach speed.

Plain frozen dataclasses, so that a case pickles to a Dask worker and back unchanged and two runs of
the same case are the same computation (the FMU is deterministic: a fresh instance per case, the
same parameters in the same order, the same communication steps).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

#: Small-angle validity bound on every |theta_k| (rad): the FMU's constant output ``theta_valid``
#: (docs/model.md, "Limits of validity"; a test checks that the two agree). Past it the linear
#: kinematics of Eq. 6 misplace a link's height by more than ~3 %, so a result beyond it is
#: flagged, never silently used.
THETA_VALID = 0.4

#: The exact kinematics' bound (rad, the FMU's ``theta_limit`` with ``kinematics = exact``): a link
#: beyond the vertical folds the structure back on itself; the FMU refuses such a state.
THETA_FOLD = math.pi / 2

#: The FMU's ``kinematics`` Enumeration: item name -> value.
KINEMATICS = {"small_angle": 1, "exact": 2}


def theta_limit(design) -> float:
    """The largest max|theta| (rad) a result of ``design`` is trusted to: THETA_VALID for the
    paper's small-angle kinematics, THETA_FOLD for the exact ones (issue 17)."""
    return THETA_FOLD if design.param("kinematics", KINEMATICS["small_angle"]) == KINEMATICS["exact"] else THETA_VALID


def positive(name: str, value: float) -> float:
    """``value`` as a float, refused by name unless finite and > 0."""
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f"{name} must be a finite number > 0 (got {value!r})")
    return v


def non_negative(name: str, value: float) -> float:
    """``value`` as a float, refused by name unless finite and >= 0."""
    v = float(value)
    if not (math.isfinite(v) and v >= 0.0):
        raise ValueError(f"{name} must be a finite number >= 0 (got {value!r})")
    return v


@dataclass(frozen=True)
class Design:
    """A link design: a name and the FMU parameters that make it (``(name, value)`` pairs, in the
    order they are set), with the RK4 substep ``h_int`` (s) chosen for it."""

    name: str
    params: tuple = ()
    h_int: float = 1e-5

    def param(self, name: str, default=None):
        """The value this design gives FMU parameter ``name`` (``default`` if it sets none)."""
        for n, v in self.params:
            if n == name:
                return v
        return default


@dataclass(frozen=True)
class Case:
    """One contact simulation: ``design`` hit at the tip by body region ``region`` (effective mass
    ``m_H`` kg, contact stiffness ``K_H`` N/m) approaching at ``v_H`` m/s from a gap ``d_H`` m.

    The FMU runs until the contact force has peaked and the body has separated, or ``horizon`` s,
    with communication steps of ``h_comm`` s (a whole number of ``h_int`` substeps; the peak itself
    is the FMU's ``F_c_max``, a maximum over every substep). ``trace`` records ``F_c`` etc. at every
    communication point. ``tag`` says which part of the study asked for the case.
    ``stop_at_separation`` False runs to the horizon (to check that stopping early misses nothing)."""

    design: Design
    region: str
    m_H: float
    K_H: float
    v_H: float
    d_H: float = 0.0
    horizon: float = 2.0
    h_comm: float = 1e-3
    trace: bool = False
    tag: str = ""
    stop_at_separation: bool = True

    def __post_init__(self):
        positive("m_H (effective mass of the body region, kg)", self.m_H)
        positive("K_H (contact stiffness, N/m)", self.K_H)
        positive("v_H (approach speed, m/s)", self.v_H)
        non_negative("d_H (initial gap, m)", self.d_H)
        positive("horizon (s)", self.horizon)
        positive("h_comm (s)", self.h_comm)

    @property
    def key(self) -> tuple:
        """What identifies the case in a table (design, region, speed, tag)."""
        return (self.design.name, self.region, self.v_H, self.tag)


@dataclass(frozen=True)
class StaticCase:
    """The static equilibrium of ``design`` under gravity and a tip load ``T_r`` (N, > 0 pushes
    down), computed by the FMU at initialisation (``init_static``), no contact."""

    design: Design
    T_r: float
    tag: str = ""


@dataclass
class CaseResult:
    """What one case gave. ``ok`` False means the case failed (``reason`` says why: the FMU
    refused the step, diverged, left the model's angle range, or never separated); the maxima are
    then those reached before the failure (NaN if unknown). ``valid`` is ``max |theta| <=
    theta_limit(design)`` (0.4 rad small-angle, pi/2 exact). ``trace`` maps output names (and ``time``) to lists when the case asked for it."""

    case: Case
    ok: bool
    reason: str
    F_c_max: float
    theta_max: float
    alpha_max: float
    t_end: float
    h_stable: float = math.nan
    E_balance_drift: float = math.nan
    trace: dict = field(default_factory=dict)

    @property
    def valid(self) -> bool:
        """Whether every |theta_k| stayed within its kinematics' bound (:func:`theta_limit`)."""
        return self.ok and self.theta_max <= theta_limit(self.case.design)

    def row(self) -> dict:
        """One flat table row (floats as they are, so a CSV round-trips them exactly)."""
        c = self.case
        return {
            "design": c.design.name,
            "region": c.region,
            "tag": c.tag,
            "v_H": c.v_H,
            "m_H": c.m_H,
            "K_H": c.K_H,
            "F_c_max": self.F_c_max,
            "theta_max": self.theta_max,
            "alpha_max": self.alpha_max,
            "valid": self.valid,
            "status": "ok" if self.ok else "failed",
            "reason": self.reason,
            "t_end": self.t_end,
            "h_int": c.design.h_int,
            "E_balance_drift": self.E_balance_drift,
        }


@dataclass
class StaticResult:
    """The static equilibrium of a :class:`StaticCase`: tip height ``y_tip`` (m) and the largest
    |alpha_i| (rad), or ``ok`` False with ``reason``."""

    case: StaticCase
    ok: bool
    reason: str
    y_tip: float
    alpha_max: float
