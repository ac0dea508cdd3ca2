"""Driving the sstruct FMU from Python with FMPy's public API.

A small layer over ``fmpy.fmi2.FMU2Slave`` used by the demonstration (``demo/paper.py``) and
the tests (``tests/python``):

- :class:`Beam` — one FMU instance, variables read and written *by name*, every log message the
  FMU sends captured in ``Beam.log``;
- :class:`DropMass` and :func:`cosimulate_drop` — the paper's impactor (a drop mass on a
  pull-only cable, MODEL.md "Optional built-in impactor") simulated OUTSIDE the FMU by the
  Python master, coupled to the beam through ``T_r`` (input) and ``y_tip``, ``v_tip`` (outputs).

Sign conventions are the FMU's (see its modelDescription): y up, angles counter-clockwise,
``T_r > 0`` pushes the tip DOWN.
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2LastSuccessfulTime,
)

#: FMI 2.0 status codes (fmi2Status) by name, and names by code.
STATUS = {"OK": 0, "Warning": 1, "Discard": 2, "Error": 3, "Fatal": 4, "Pending": 5}
STATUS_NAME = {v: k for k, v in STATUS.items()}


@dataclass
class LogMessage:
    """One message the FMU sent through the logger callback."""

    status: int
    category: str
    message: str

    def __str__(self) -> str:
        return f"[{STATUS_NAME.get(self.status, self.status)}|{self.category}] {self.message}"


class InstantiateError(Exception):
    """``fmi2Instantiate`` returned NULL; ``log`` holds what the FMU said why."""

    def __init__(self, log: list[LogMessage]):
        super().__init__("fmi2Instantiate returned NULL: " + "; ".join(map(str, log)))
        self.log = log


class Fmu:
    """An extracted FMU: its folder and model description (extract once, instantiate often)."""

    def __init__(self, fmu_path: str | Path, unzipdir: str | Path | None = None):
        self.path = Path(fmu_path)
        self.model_description = read_model_description(str(self.path))
        self._owns_dir = unzipdir is None
        self.unzipdir = Path(extract(str(self.path), unzipdir=None if unzipdir is None else str(unzipdir)))
        self.variables = {v.name: v for v in self.model_description.modelVariables}

    @property
    def links(self) -> int:
        """The structure size N the FMU was packaged for."""
        return int(self.variables["N"].start)

    def close(self) -> None:
        """Removes the extracted folder (if this object made it)."""
        if self._owns_dir:
            shutil.rmtree(self.unzipdir, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class Beam:
    """One instance of the sstruct FMU, through ``FMU2Slave``, variables by name.

    Every message from the FMU's logger lands in :attr:`log`. The FMU sends each message fully
    formatted, as the printf format itself with every ``%`` doubled and no variadic arguments
    (``src/fmi/log.rs``), so formatting it reduces to un-doubling, done here. FMPy's native
    ``addLoggerProxy`` is deliberately not used: it keeps one global logger pointer for the whole
    process, so with several live instances every message would reach the newest ``Beam`` and,
    once that one is collected, a freed callback.
    """

    def __init__(
        self,
        fmu: Fmu,
        name: str = "beam",
        guid: str | None = None,
        logging_on: bool = True,
    ):
        self.fmu = fmu
        self.log: list[LogMessage] = []
        md = fmu.model_description
        self._callbacks = fmi2CallbackFunctions()
        self._logger = fmi2CallbackLoggerTYPE(self._on_log)  # kept alive with the instance
        self._callbacks.logger = self._logger
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self.slave = FMU2Slave(
            guid=md.guid if guid is None else guid,
            unzipDirectory=str(fmu.unzipdir),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        try:
            self.slave.instantiate(callbacks=self._callbacks, loggingOn=logging_on)
        except Exception:
            self.slave.freeLibrary()
            raise InstantiateError(list(self.log)) from None
        self.time = 0.0
        self._freed = False

    def _on_log(self, _env, _instance, status, category, message):
        self.log.append(
            LogMessage(
                status,
                (category or b"").decode("utf-8", "replace"),
                (message or b"").decode("utf-8", "replace").replace("%%", "%"),
            )
        )

    # ---- variables by name ----
    def vr(self, name: str) -> int:
        """Value reference of variable ``name``."""
        return self.fmu.variables[name].valueReference

    def set(self, **values) -> None:
        """Sets variables by keyword (use :meth:`set_values` for names such as ``M0[1]``)."""
        self.set_values(values)

    def set_values(self, values: dict) -> None:
        """Sets variables by name; Booleans, Integers and Reals each through their own call."""
        for name, value in values.items():
            v = self.fmu.variables[name]
            if v.type == "Boolean":
                self.slave.setBoolean([v.valueReference], [bool(value)])
            elif v.type == "Integer":
                self.slave.setInteger([v.valueReference], [int(value)])
            else:
                self.slave.setReal([v.valueReference], [float(value)])

    def get(self, *names: str) -> np.ndarray:
        """Real values of ``names`` (a float for one name, an array for several)."""
        out = np.array(self.slave.getReal([self.vr(n) for n in names]))
        return out[0] if len(names) == 1 else out

    def get_all(self, names: list[str]) -> np.ndarray:
        """Real values of ``names`` as an array."""
        return np.array(self.slave.getReal([self.vr(n) for n in names]))

    # ---- life cycle ----
    def initialize(self, parameters: dict | None = None, start_time: float = 0.0, stop_time=None):
        """setupExperiment, parameters (in Instantiated), enter and exit initialization mode."""
        self.slave.setupExperiment(startTime=start_time, stopTime=stop_time)
        if parameters:
            self.set_values(parameters)
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()
        self.time = start_time

    def step(self, h: float) -> None:
        """One ``fmi2DoStep(time, h)``; raises ``FMICallException`` on Discard or worse."""
        self.slave.doStep(self.time, h)
        self.time += h

    def step_to(self, t: float) -> None:
        """One ``fmi2DoStep`` from the current time to ``t``."""
        self.slave.doStep(self.time, t - self.time)
        self.time = t

    def last_successful_time(self) -> float:
        """``fmi2GetRealStatus(fmi2LastSuccessfulTime)`` (after a Discard)."""
        return self.slave.getRealStatus(fmi2LastSuccessfulTime)

    def free(self) -> None:
        """``fmi2FreeInstance`` (FMPy also unloads the library); safe to call twice."""
        if not self._freed:
            self._freed = True
            self.slave.freeInstance()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.free()


def status_of(call) -> int:
    """Runs ``call()`` and returns the fmi2Status it produced (FMPy raises above Warning)."""
    try:
        call()
    except FMICallException as e:
        return e.status
    return STATUS["OK"]


# ---------------------------------------------------------------------------------------------
# The impactor outside the FMU: the Python master's drop mass (MODEL.md, Eq. 14 corrected)
# ---------------------------------------------------------------------------------------------


@dataclass
class DropMass:
    """Drop mass ``m_d`` (kg) on a pull-only cable (``k_d`` N/m, ``c_d`` N s/m, rest length
    ``L_d`` m) hanging below the tip, released from rest with the cable slack by
    ``drop_height`` (m): the same law as the FMU's built-in impactor."""

    m_d: float
    k_d: float
    c_d: float
    L_d: float
    drop_height: float
    g: float
    y_m: float = 0.0
    v_m: float = 0.0
    e_diss: float = field(default=0.0)

    def release(self, y_tip: float) -> None:
        """Places the mass at rest so that the cable elongation is ``-drop_height``."""
        self.y_m = y_tip - self.L_d + self.drop_height
        self.v_m = 0.0

    def force(self, y_tip: float, v_tip: float) -> float:
        """Cable force (N, >= 0, pulling the tip down = positive ``T_r``)."""
        e = y_tip - self.y_m - self.L_d
        if e <= 0.0:
            return 0.0
        return max(0.0, self.k_d * e + self.c_d * (v_tip - self.v_m))

    def advance(self, f_d: float, h: float) -> None:
        """Exact motion over ``h`` s under the held cable force ``f_d``: constant acceleration."""
        a = f_d / self.m_d - self.g
        self.y_m += self.v_m * h + 0.5 * a * h * h
        self.v_m += a * h


def cosimulate_drop(fmu: Fmu, h_comm: float, stop_time: float, name: str = "cosim"):
    """The paper's impact, with the drop mass in the Python master (FMU impactor off).

    Explicit (Jacobi) coupling with zero-order hold: at each communication point ``t_k`` the
    master reads ``y_tip``, ``v_tip``, computes the cable force, sets ``T_r`` to it and holds it
    over ``[t_k, t_k + h_comm]`` for both the FMU and the drop mass. Returns a dict of arrays
    ``time, y_tip, v_tip, F_d, y_m`` at the communication points.
    """
    beam = Beam(fmu, name=name, logging_on=False)
    try:
        beam.initialize()
        par = {n: float(fmu.variables[n].start) for n in ("m_d", "k_d", "c_d", "L_d", "drop_height", "g")}
        mass = DropMass(**par)
        y_tip, v_tip = beam.get("y_tip", "v_tip")
        mass.release(y_tip)
        steps = int(round(stop_time / h_comm))
        out = {k: np.empty(steps + 1) for k in ("time", "y_tip", "v_tip", "F_d", "y_m")}
        for k in range(steps + 1):
            f_d = mass.force(y_tip, v_tip)
            for key, val in (("time", beam.time), ("y_tip", y_tip), ("v_tip", v_tip), ("F_d", f_d), ("y_m", mass.y_m)):
                out[key][k] = val
            if k == steps:
                break
            beam.set(T_r=f_d)
            t_next = (k + 1) * h_comm
            beam.step_to(t_next)
            mass.advance(f_d, h_comm)
            y_tip, v_tip = beam.get("y_tip", "v_tip")
        return out
    finally:
        beam.free()


def run_builtin(fmu: Fmu, h_comm: float, stop_time: float, names, parameters=None, name="builtin"):
    """Steps the FMU at ``h_comm`` and records ``names`` at every communication point."""
    beam = Beam(fmu, name=name, logging_on=False)
    try:
        beam.initialize(parameters)
        steps = int(round(stop_time / h_comm))
        rows = np.empty((steps + 1, len(names) + 1))
        rows[0] = [0.0, *beam.get_all(names)]
        for k in range(1, steps + 1):
            beam.step_to(k * h_comm)
            rows[k] = [beam.time, *beam.get_all(names)]
        return {"time": rows[:, 0], **{n: rows[:, i + 1] for i, n in enumerate(names)}}
    finally:
        beam.free()


def cable_events(time, f_d) -> list[tuple[float, bool]]:
    """(time, taut) at each sample where the cable switches between slack (F_d = 0) and taut."""
    on = np.asarray(f_d) > 0
    idx = np.nonzero(on[1:] != on[:-1])[0] + 1
    return [(float(time[i]), bool(on[i])) for i in idx]


def compare_cosim(ref: dict, co: dict, h: float) -> dict:
    """Coupling error of a co-simulation ``co`` against the built-in impactor ``ref`` (same
    communication points).

    The cable force jumps by ``c_d de/dt`` when the cable goes taut, so in the few samples where
    one run is taut and the other not the force differs by that jump whatever ``H``; those
    samples are left out of ``err_F_d`` (the force error while both cables are in the same
    phase) and measured instead by ``event_shift``, the largest difference in switching times.
    """
    same = (ref["F_d"] > 0) == (co["F_d"] > 0)
    d = np.diff(ref["F_d"])
    taut_both = (ref["F_d"][1:] > 0) & (ref["F_d"][:-1] > 0)
    ev_ref, ev_co = cable_events(ref["time"], ref["F_d"]), cable_events(co["time"], co["F_d"])
    shift = (
        max(abs(a[0] - b[0]) for a, b in zip(ev_ref, ev_co))
        if len(ev_ref) == len(ev_co) and all(a[1] == b[1] for a, b in zip(ev_ref, ev_co))
        else math.inf
    )
    return {
        "h": h,
        "err_F_d": float(np.max(np.abs(co["F_d"] - ref["F_d"])[same])),
        "err_y_tip": float(np.max(np.abs(co["y_tip"] - ref["y_tip"]))),
        "err_peak_F_d": float(abs(co["F_d"].max() - ref["F_d"].max())),
        "event_shift": float(shift),
        "events": len(ev_ref),
        "max_dF_dt": float(np.max(np.abs(d[taut_both])) / h),  # while taut, no jump
        "max_v_tip": float(np.max(np.abs(ref["v_tip"]))),
    }


def finite(x) -> bool:
    """Whether every value is finite."""
    return bool(np.all(np.isfinite(np.asarray(x, dtype=float))))


__all__ = [
    "Beam",
    "DropMass",
    "Fmu",
    "InstantiateError",
    "LogMessage",
    "STATUS",
    "cosimulate_drop",
    "cable_events",
    "compare_cosim",
    "finite",
    "run_builtin",
    "status_of",
]
