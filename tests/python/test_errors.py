"""Misuse from the host: each gives the documented fmi2Status and a logged message, and the
process survives (every test ends by simulating a healthy instance in the same process)."""

from __future__ import annotations

import gc
import math

import numpy as np
import pytest
from sstruct_fmpy import STATUS, Beam, InstantiateError, status_of


def healthy_step(fmu) -> None:
    """The process is alive and the FMU still works after the misuse."""
    with Beam(fmu, name="healthy") as b:
        b.initialize({"impactor": True})
        b.step_to(0.01)
        assert np.isfinite(b.get("y_tip"))


def logged(beam: Beam, *words: str, at_least: int = STATUS["Error"]) -> bool:
    """Whether some message of status >= at_least mentions every word (case-insensitive)."""
    return any(
        m.status >= at_least and all(w.lower() in m.message.lower() for w in words) for m in beam.log
    )


def test_illegal_call_order_is_an_error_with_a_reason(fmu):
    with Beam(fmu) as beam:
        # fmi2DoStep in Instantiated (before initialization): not allowed (FMI 2.0 CS state table)
        assert status_of(lambda: beam.slave.doStep(0.0, 1e-3)) == STATUS["Error"]
        assert logged(beam, "fmi2DoStep"), [str(m) for m in beam.log]
        # Error is sticky: only get, reset, set-FMU-state and free remain; a step is refused again
        n = len(beam.log)
        assert status_of(lambda: beam.slave.enterInitializationMode()) == STATUS["Error"]
        assert len(beam.log) > n
        # reset brings it back to Instantiated, like a fresh instance
        assert status_of(beam.slave.reset) == STATUS["OK"]
        beam.initialize()
        beam.step_to(1e-3)
        # exitInitializationMode in StepComplete: illegal again
        assert status_of(beam.slave.exitInitializationMode) == STATUS["Error"]
        assert logged(beam, "fmi2ExitInitializationMode")
    healthy_step(fmu)


def test_parameter_after_initialization_is_refused(fmu):
    with Beam(fmu) as beam:
        beam.initialize()
        assert status_of(lambda: beam.set(m=0.2)) == STATUS["Error"]
        assert logged(beam, "m")
    healthy_step(fmu)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_input_discards_the_step_and_never_publishes_it(fmu, bad):
    with Beam(fmu) as beam:
        beam.initialize({"impactor": True})
        beam.step_to(0.1)
        before = beam.get_all(["y_tip", "v_tip", "F_d"])
        # an input is accepted as set (it reads back as set); the step that would use it is
        # discarded: fmi2Discard, fmi2LastSuccessfulTime = the step's start (issue 3, item 5)
        assert status_of(lambda: beam.set(T_r=bad)) == STATUS["OK"]
        assert status_of(lambda: beam.slave.doStep(0.1, 1e-3)) == STATUS["Discard"]
        assert beam.last_successful_time() == 0.1
        assert logged(beam, "T_r", "not finite", at_least=STATUS["Discard"]), [str(m) for m in beam.log]
        after = beam.get_all(["y_tip", "v_tip", "F_d"])
        assert np.all(np.isfinite(after)) and np.array_equal(before, after)
    healthy_step(fmu)


def test_getters_in_the_error_state_give_the_last_good_values(fmu):
    """FMI 2.0 allows fmi2Get* in the Error state so that a host can log the values: through
    FMPy they return fmi2OK and the values of the last good state, those read before the failure
    (an input set to NaN reads as its last finite value), while every other call is refused."""
    names = [n for n, v in fmu.variables.items() if v.type == "Real"]
    with Beam(fmu) as beam:
        beam.initialize({"impactor": True})
        beam.set(T_r=0.5)
        beam.step_to(0.25)
        before = beam.get_all(names)
        beam.set(T_r=math.nan)
        assert status_of(lambda: beam.slave.doStep(0.25, 1e-3)) == STATUS["Discard"]
        assert status_of(lambda: beam.slave.doStep(0.25, 1e-3)) == STATUS["Error"]  # in StepFailed
        after = beam.get_all(names)  # fmi2OK, or FMPy would raise
        assert np.all(np.isfinite(after)) and np.array_equal(before, after)
        assert beam.get("T_r") == 0.5
        assert status_of(lambda: beam.set(T_r=0.0)) == STATUS["Error"]
        assert status_of(beam.slave.terminate) == STATUS["Error"]
    healthy_step(fmu)


def test_outputs_read_in_one_call_after_a_discard_use_the_last_finite_inputs(fmu):
    """Issue 16 item 5: after T_r = NaN is refused (fmi2Discard), FMPy reads every Real output
    in one fmi2GetReal. It must not fail (a feedthrough output such as a_tip used to give
    fmi2Error, so FMPy got none): each is finite and what the last finite input gives, i.e. the
    values read before the NaN at the same (unchanged) state; the first read warns once."""
    outputs = [n for n, v in fmu.variables.items() if v.type == "Real" and v.causality == "output"]
    with Beam(fmu) as beam:
        beam.initialize({"impactor": True})
        beam.set(T_r=0.5)
        beam.step_to(0.25)
        before = beam.get_all(outputs)
        beam.set(T_r=math.nan)
        assert status_of(lambda: beam.slave.doStep(0.25, 1e-3)) == STATUS["Discard"]
        after = beam.get_all(outputs)  # fmi2Warning at most, or FMPy would raise
        assert np.all(np.isfinite(after)) and np.array_equal(before, after)
        assert logged(beam, "T_r", "last finite inputs", at_least=STATUS["Warning"]), [
            str(m) for m in beam.log
        ]
        assert np.array_equal(beam.get_all(outputs), before)
        assert math.isnan(beam.get("T_r"))  # an input reads back as set
    healthy_step(fmu)


def test_invalid_parameter_is_refused_with_its_name(fmu):
    with Beam(fmu) as beam:
        beam.slave.setupExperiment(startTime=0.0)
        statuses = [
            status_of(lambda: beam.set(m=-1.0)),
            status_of(beam.slave.enterInitializationMode),
            status_of(beam.slave.exitInitializationMode),
        ]
        first_bad = next(s for s in statuses if s != STATUS["OK"])
        assert first_bad == STATUS["Error"], statuses
        assert any("m" in m.message and m.status >= STATUS["Error"] for m in beam.log), [str(m) for m in beam.log]
        assert status_of(lambda: beam.slave.doStep(0.0, 1e-3)) == STATUS["Error"]  # never steps
    healthy_step(fmu)


def test_wrong_guid_returns_null_with_a_logged_reason(fmu):
    with pytest.raises(InstantiateError) as err:
        Beam(fmu, guid="{00000000-0000-0000-0000-000000000000}")
    assert any("guid" in m.message.lower() and m.status >= STATUS["Error"] for m in err.value.log), err.value.log
    healthy_step(fmu)


def test_each_instance_logs_to_its_own_logger_and_outlives_the_others(fmu):
    # A per-instance logger (no process-global proxy): two live instances keep their messages
    # apart, and freeing and collecting one leaves the other's logging intact.
    a = Beam(fmu, name="a")
    b = Beam(fmu, name="b")
    assert status_of(lambda: a.set(m=-1.0)) == STATUS["Error"]
    assert logged(a, "m") and not logged(b, "m"), ([str(m) for m in a.log], [str(m) for m in b.log])
    b.free()
    del b
    gc.collect()
    n = len(a.log)
    assert status_of(lambda: a.slave.doStep(0.0, 1e-3)) == STATUS["Error"]
    assert len(a.log) > n and logged(a, "fmi2DoStep")
    # a '%' in a message arrives as one '%', not the doubled form sent to printf-style loggers
    assert all("%%" not in m.message for m in a.log)
    a.free()
    healthy_step(fmu)
