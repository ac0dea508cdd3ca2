"""Running cases through the packaged FMU with FMPy's ``FMU2Slave``, as a user's master would.

The FMU travels as bytes (:class:`FmuBlob`), so a worker on another machine needs no shared file
system: each process extracts it once (keyed by its SHA-256) and keeps one ``FMU2Slave`` per thread
with the library loaded; every case is a fresh ``fmi2Instantiate`` ... ``fmi2FreeInstance`` on it
(FMPy's ``freeInstance`` would also unload the library, which costs more than the case).

The logger is one ctypes callback per thread (not FMPy's process-global ``addLoggerProxy``, see
``demo/sstruct_fmpy.py``), collecting the FMU's messages of the running case, so that a refused step
is reported with the FMU's own reason.
"""

from __future__ import annotations

import hashlib
import math
import shutil
import tempfile
import threading
from dataclasses import dataclass
from pathlib import Path

from .cases import Case, CaseResult, StaticCase, StaticResult


@dataclass(frozen=True)
class FmuBlob:
    """A zipped FMU as bytes, with its SHA-256 (what identifies it in a worker's cache)."""

    data: bytes
    sha256: str
    name: str

    @classmethod
    def read(cls, path: str | Path) -> "FmuBlob":
        """The FMU at ``path``."""
        if not Path(path).is_file():
            raise FileNotFoundError(f"no FMU at {path}: build it with ./scripts/demo.sh or cargo run --release --bin sstruct-fmu")
        data = Path(path).read_bytes()
        return cls(data, hashlib.sha256(data).hexdigest(), Path(path).name)


class _Loaded:
    """One extracted FMU in this process: model description, value references, a temp folder."""

    def __init__(self, blob: FmuBlob):
        from fmpy import extract, read_model_description

        self.dir = Path(tempfile.mkdtemp(prefix=f"sstruct-study-{blob.sha256[:12]}-"))
        fmu_path = self.dir / blob.name
        fmu_path.write_bytes(blob.data)
        self.md = read_model_description(str(fmu_path))
        self.unzipdir = extract(str(fmu_path), unzipdir=str(self.dir / "x"))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.local = threading.local()

    def vr(self, name: str) -> int:
        """Value reference of ``name``; a KeyError names the variable and the FMU."""
        try:
            return self.vars[name].valueReference
        except KeyError:
            raise KeyError(f"the FMU has no variable {name!r} (is it the collision build?)") from None

    def slave(self):
        """This thread's ``FMU2Slave`` (library loaded once) and its message list."""
        loc = self.local
        if not hasattr(loc, "slave"):
            from fmpy.fmi2 import (
                FMU2Slave,
                fmi2CallbackAllocateMemoryTYPE,
                fmi2CallbackFreeMemoryTYPE,
                fmi2CallbackFunctions,
                fmi2CallbackLoggerTYPE,
            )
            from fmpy import calloc, free

            loc.messages = []

            def on_log(_env, _inst, status, category, message):
                loc.messages.append((int(status), (message or b"").decode("utf-8", "replace").replace("%%", "%")))

            loc.callbacks = fmi2CallbackFunctions()
            loc.logger = fmi2CallbackLoggerTYPE(on_log)  # kept alive with the thread's slave
            loc.callbacks.logger = loc.logger
            loc.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            loc.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            loc.slave = FMU2Slave(
                guid=self.md.guid,
                unzipDirectory=self.unzipdir,
                modelIdentifier=self.md.coSimulation.modelIdentifier,
                instanceName="study",
            )
        return loc.slave, loc.callbacks, loc.messages

    def set_values(self, slave, values) -> None:
        """Sets ``(name, value)`` pairs, each through the call of its FMI type."""
        for name, value in values:
            v = self.vars.get(name)
            if v is None:
                raise KeyError(f"the FMU has no parameter {name!r}")
            if v.type == "Boolean":
                slave.setBoolean([v.valueReference], [bool(value)])
            elif v.type in ("Integer", "Enumeration"):
                slave.setInteger([v.valueReference], [int(value)])
            else:
                slave.setReal([v.valueReference], [float(value)])

    def close(self) -> None:
        shutil.rmtree(self.dir, ignore_errors=True)


_CACHE: dict[str, _Loaded] = {}
_CACHE_LOCK = threading.Lock()


def loaded(blob: FmuBlob) -> _Loaded:
    """The extracted FMU of ``blob`` in this process (extracted on first use)."""
    with _CACHE_LOCK:
        if blob.sha256 not in _CACHE:
            _CACHE[blob.sha256] = _Loaded(blob)
        return _CACHE[blob.sha256]


def links(blob: FmuBlob) -> int:
    """The structure size N the FMU was packaged for."""
    return int(loaded(blob).vars["N"].start)


def start_values(blob: FmuBlob, names) -> dict:
    """Start values of ``names`` from the model description (floats, bools as bools)."""
    fm = loaded(blob)
    out = {}
    for n in names:
        v = fm.vars[n]
        out[n] = (v.start in (True, "true", "1")) if v.type == "Boolean" else float(v.start)
    return out


def _fmu_reason(messages, what: str) -> str:
    worst = [m for s, m in messages if s >= 2]  # Discard or worse
    return f"{what}: " + ("; ".join(worst[-2:]) if worst else "no message from the FMU")


def run_case(blob: FmuBlob, case: Case) -> CaseResult:
    """Simulates ``case`` on a fresh instance of the FMU; never raises for what the FMU refuses
    (the result is then ``ok = False`` with the FMU's reason)."""
    from fmpy.fmi1 import FMICallException

    fm = loaded(blob)
    slave, callbacks, messages = fm.slave()
    messages.clear()
    vr = fm.vr
    watch = [vr("F_c"), vr("v_H_now")]
    maxima = [vr("F_c_max"), vr("theta_max"), vr("alpha_max")]
    r_bal = vr("E_balance")
    trace_names = ["F_c", "y_H", "y_tip", "v_H_now", "theta_max", "alpha_max"]
    trace_vrs = [vr(n) for n in trace_names]
    trace = {"time": []} | {n: [] for n in trace_names} if case.trace else {}

    d = case.design
    slave.instantiate(callbacks=callbacks, loggingOn=False)
    ok, reason, t, h_stable, drift = True, "", 0.0, math.nan, math.nan
    F_c_max = theta_max = alpha_max = math.nan
    try:
        try:
            slave.setupExperiment(startTime=0.0)
            fm.set_values(slave, d.params)
            fm.set_values(
                slave,
                (("h_int", d.h_int), ("contact", True), ("m_H", case.m_H), ("K_H", case.K_H), ("v_H", case.v_H), ("d_H", case.d_H)),
            )
            slave.enterInitializationMode()
            slave.exitInitializationMode()
        except FMICallException:
            return CaseResult(case, False, _fmu_reason(messages, "initialisation refused"), math.nan, math.nan, math.nan, 0.0)
        h_stable = slave.getReal([vr("h_stable")])[0]
        e0 = slave.getReal([r_bal])[0]
        steps = int(math.ceil(case.horizon / case.h_comm - 1e-9))
        touched = False
        if case.trace:
            _record(trace, 0.0, slave.getReal(trace_vrs), trace_names)
        for k in range(1, steps + 1):
            t_next = k * case.h_comm  # time = n H, never accumulated
            try:
                slave.doStep(t, t_next - t)
            except FMICallException:
                ok, reason = False, _fmu_reason(messages, f"step refused at t = {t:.6g} s")
                break
            t = t_next
            f_c, v_now = slave.getReal(watch)
            if case.trace:
                _record(trace, t, slave.getReal(trace_vrs), trace_names)
            if f_c > 0.0:
                touched = True
            elif touched and v_now >= 0.0 and case.stop_at_separation:
                # the force has peaked and the body has separated, moving away (up: v_H_now is
                # its velocity, +y up, -v_H at the start); no gravity acts on it, so it keeps going
                break
        else:
            if case.stop_at_separation and (not touched or slave.getReal([vr("F_c")])[0] > 0.0):
                ok, reason = False, f"no separation by the horizon t = {case.horizon:g} s"
        try:
            F_c_max, theta_max, alpha_max = slave.getReal(maxima)
            drift = slave.getReal([r_bal])[0] - e0
        except FMICallException:
            pass
        if ok and not all(map(math.isfinite, (F_c_max, theta_max, alpha_max))):
            ok, reason = False, "non-finite outputs"
        return CaseResult(case, ok, reason, F_c_max, theta_max, alpha_max, t, h_stable, drift, trace)
    finally:
        release(slave)


def release(slave) -> None:
    """Terminates ``slave`` (refused in a state that does not allow it, e.g. after an error:
    ignored) and frees its instance."""
    from fmpy.fmi1 import FMICallException

    try:
        slave.terminate()
    except FMICallException:
        pass
    slave.fmi2FreeInstance(slave.component)


def _record(trace, t, values, names):
    trace["time"].append(t)
    for n, v in zip(names, values):
        trace[n].append(v)


def run_static(blob: FmuBlob, case: StaticCase) -> StaticResult:
    """The static equilibrium of ``case.design`` under tip load ``case.T_r`` from the FMU's
    initialisation (``init_static`` = true, ``T_r`` start), read at t = 0."""
    from fmpy.fmi1 import FMICallException

    fm = loaded(blob)
    slave, callbacks, messages = fm.slave()
    messages.clear()
    n = links(blob)
    slave.instantiate(callbacks=callbacks, loggingOn=False)
    try:
        slave.setupExperiment(startTime=0.0)
        fm.set_values(slave, case.design.params)
        fm.set_values(slave, (("h_int", case.design.h_int), ("init_static", True), ("contact", False), ("T_r", case.T_r)))
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        y_tip = slave.getReal([fm.vr("y_tip")])[0]
        alphas = slave.getReal([fm.vr(f"alpha[{i}]") for i in range(1, n)])
        return StaticResult(case, True, "", y_tip, max(abs(a) for a in alphas))
    except FMICallException:
        return StaticResult(case, False, _fmu_reason(messages, "static initialisation refused"), math.nan, math.nan)
    finally:
        release(slave)
