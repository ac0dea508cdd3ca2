"""The link designs the study compares, all built from the same FMU's parameters.

- **S-structure**: the preloaded beam with Table 1's preloads (the FMU's start values, joint 1 at
  the clamp) and the study's end stops.
- **rigid link of the same geometry**: the same links (l, m, J, N) and clamp, but every joint a
  linear spring of stiffness ``K_RIGID`` and no end stops. Why this and not "huge preloads" alone:
  a preload keeps the joint in the atan zone, whose stiffness is ``2 M0 f/pi`` (Eq. 1), so a
  preload big enough never to yield (joint 1 carries F x 0.5 m, up to 220 N m at the largest
  permissible force) makes a stiffness of ~1e6 N m/rad tied to ``f``; setting the stiffness itself
  says what "rigid" means: the link's tip compliance ``sum_i d_i^2/k`` (0.55 m^2/k for N = 6) is
  then 5.5e-8 m/N, 1/240 of the stiffest permitted region's contact compliance (hand, 75 N/mm:
  1.3e-5 m/N), so the peak force is within 0.2 % of a perfectly rigid link's (F ~ sqrt(k_eq),
  k_eq = (1/K_H + 0.55/k)^-1); the FMU gives F_c_max / (v sqrt(m_H K_H)) = 0.996 (hand) to
  0.999 (chest). Its stiffest mode lowers ``h_stable``; the study
  reads ``h_stable`` from the FMU and takes ``h_int = 1e-5 s / n`` below it (:func:`choose_h_int`).
- **the clamp** (both designs): ground springs ``k_gnd_l = 1e9 N/m``, ``k_gnd_r = 1e7 N m/rad``
  instead of the FMU's 1e6/1e4. The defaults are a numerical clamp for the paper's 3 N loads; under
  hundreds of newtons their tip compliance (1e-6 + 0.36/1e4 = 3.7e-5 m/N) would be a third spring
  in series, softer than the hand itself (1.3e-5 m/N), and would make "rigid" compliant. The study's
  clamp is the robot's flange: rigid against both the link and the body.
"""

from __future__ import annotations

import math

from .cases import KINEMATICS, Design, StaticCase, positive
from .fmu import FmuBlob, links, loaded, release, start_values

#: Joint stiffness of the rigid link (N m/rad): see the module's docstring.
K_RIGID = 1e7
#: The study's clamp: ground springs on y_l (N/m) and theta_1 (N m/rad).
CLAMP = {"k_gnd_l": 1e9, "k_gnd_r": 1e7}
#: The study's default end stops: |alpha_i| <= ALPHA_STOP (rad) at every joint, stop stiffness
#: K_STOP (N m/rad). Why: the stops must keep the link inside the small-angle model at the forces
#: the study looks for (up to F_T = 440 N at the tip, a bending moment of 220 N m at joint 1).
#: With all N - 1 = 5 joints at their stops the tip link turns by 5 x 0.05 = 0.25 rad; the stops'
#: own give under a tip force F adds F sum_i d_i / K_STOP = 440 N x 1.5 m / 1e4 = 0.066 rad at most,
#: so max |theta| stays near 0.32 rad, inside THETA_VALID = 0.4 rad. K_STOP = 1e4 N m/rad is the
#: stiffness of an unyielded joint (2 M0 f/pi = 11,000 N m/rad for joint 1): a hard bumper, e.g. a
#: polyurethane pad of ~16 kN/mm at the preload springs' 25 mm lever (Table 1: k = 14.7 N/mm x
#: (s/2)^2). A soft rubber bumper (~1 kN/mm there, ~600 N m/rad) cannot hold these moments within
#: the model: a run with it turns the links past 0.4 rad at chest forces (flagged, see
#: docs/collision.md). The paper's own rig reaches max |alpha| = 0.14 rad, so a stop at 0.05 rad
#: takes a real share of the stroke. Both are study parameters (--alpha-stop, --k-stop).
ALPHA_STOP = 0.05
K_STOP = 1e4
#: The FMU's default RK4 substep (s): the paper's Delta t.
H_INT = 1e-5


def joint_names(n: int, family: str) -> list[str]:
    """``family[1] .. family[N-1]``."""
    return [f"{family}[{i}]" for i in range(1, n)]


def table1_preloads(blob: FmuBlob) -> list[float]:
    """The FMU's default preloads M0[1..N-1] (N m; Table 1 reversed for N = 6)."""
    n = links(blob)
    return [start_values(blob, [nm])[nm] for nm in joint_names(n, "M0")]


def stop_params(n: int, alpha_stop: float | None, k_stop: float) -> tuple:
    """FMU parameters for end stops at ``|alpha_i| = alpha_stop`` (rad, every joint) of stiffness
    ``k_stop`` (N m/rad), or none (``alpha_stop`` None)."""
    if alpha_stop is None:
        return tuple((nm, NO_STOP) for nm in joint_names(n, "alpha_stop"))
    positive("alpha_stop (rad)", alpha_stop)
    positive("k_stop (N m/rad)", k_stop)
    return tuple((nm, alpha_stop) for nm in joint_names(n, "alpha_stop")) + (("k_stop", k_stop),)


#: How the FMU spells "no end stop" for alpha_stop[i] (docs/model.md): set from the FMU's start.
NO_STOP = 0.0


def kinematics_params(kinematics: str) -> tuple:
    """The FMU parameter for ``kinematics`` (``small_angle``, the FMU's default, sets nothing, so
    a small-angle design is exactly what it was before issue 17; ``exact`` sets the Enumeration)."""
    if kinematics not in KINEMATICS:
        raise ValueError(f"unknown kinematics {kinematics!r}; valid: {', '.join(KINEMATICS)}")
    return () if kinematics == "small_angle" else (("kinematics", KINEMATICS[kinematics]),)


def with_kinematics(design: Design, kinematics: str) -> Design:
    """``design`` in ``kinematics``; an exact design's name gains " [exact]"."""
    extra = kinematics_params(kinematics)
    if not extra:
        return design
    return Design(design.name + " [exact]", design.params + extra, design.h_int)


def s_structure(blob: FmuBlob, preloads=None, alpha_stop: float | None = ALPHA_STOP, k_stop: float = K_STOP, name: str = "S-structure") -> Design:
    """The preloaded S-structure: ``preloads`` M0[1..N-1] (N m; default Table 1) with end stops."""
    n = links(blob)
    m0 = table1_preloads(blob) if preloads is None else [float(x) for x in preloads]
    if len(m0) != n - 1:
        raise ValueError(f"{n - 1} preloads expected for N = {n} (got {len(m0)})")
    for i, v in enumerate(m0, 1):
        if not (math.isfinite(v) and v >= 0):
            raise ValueError(f"M0[{i}] must be a finite number >= 0 (got {v!r})")
    params = tuple(CLAMP.items()) + tuple(zip(joint_names(n, "M0"), m0)) + stop_params(n, alpha_stop, k_stop)
    return choose_h_int(blob, Design(name, params))


def rigid(blob: FmuBlob, name: str = "rigid") -> Design:
    """The rigid link of the same geometry: joints of stiffness K_RIGID, no stops, same clamp."""
    n = links(blob)
    params = tuple(CLAMP.items()) + tuple((nm, K_RIGID) for nm in joint_names(n, "k")) + stop_params(n, None, K_STOP)
    return choose_h_int(blob, Design(name, params))


def probe_h_stable(blob: FmuBlob, design: Design) -> float:
    """``h_stable`` (s), the FMU's RK4 stability limit for ``design``, read after initialising it
    with a substep far below any limit."""
    from fmpy.fmi1 import FMICallException

    fm = loaded(blob)
    slave, callbacks, messages = fm.slave()
    messages.clear()
    slave.instantiate(callbacks=callbacks, loggingOn=False)
    try:
        slave.setupExperiment(startTime=0.0)
        fm.set_values(slave, design.params)
        fm.set_values(slave, (("h_int", 1e-8),))
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        return slave.getReal([fm.vr("h_stable")])[0]
    except FMICallException:
        raise ValueError(f"the FMU refused design {design.name!r}: " + "; ".join(m for _, m in messages)) from None
    finally:
        release(slave)


#: h_int is at most h_stable / STABILITY_MARGIN: at the limit itself RK4 keeps the stiffest mode
#: bounded but damps it by ~50 % a step; at a quarter of it (omega h = 0.7) the damping is 1e-4
#: per step, so the stiff link's quasi-static response is integrated, not filtered.
STABILITY_MARGIN = 4.0


def choose_h_int(blob: FmuBlob, design: Design) -> Design:
    """``design`` with ``h_int = H_INT / n``, the largest such substep at most
    h_stable / STABILITY_MARGIN (a divisor of 1e-5 s, so communication steps that are whole
    multiples of 1e-5 s split into equal substeps of exactly h_int)."""
    hs = probe_h_stable(blob, design)
    n = max(1, math.ceil(H_INT * STABILITY_MARGIN / hs - 1e-12))
    return Design(design.name, design.params, H_INT / n)


def static_cases(design: Design, load: float) -> list[StaticCase]:
    """The two equilibria whose difference is the static tip deflection under a working tip load
    ``load`` (N): gravity alone, and gravity plus ``load``."""
    return [StaticCase(design, 0.0, "static-0"), StaticCase(design, load, "static-load")]
