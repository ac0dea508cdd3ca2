"""The FMI 3.0 FMU (``sstruct-fmi3.fmu``) through FMPy: validation, N as a structural parameter
set in Configuration Mode, agreement with the FMI 2.0 FMU packaged for the same N, the errors
of a bad N or a wrongly sized array, FMU-state serialization, dependencies, and the interfaces
not offered.

Agreement tolerance: both FMUs run the same compiled core (one cdylib exports both function
sets) on the same parameters, and both masters compute the communication points the same way
(``k * h``), so the results are expected bit-identical; the 1e-12 relative bound only leaves
room for the masters' arithmetic, as the issue states.
"""

from __future__ import annotations

import ctypes
import re
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import fmi3Boolean, fmi3Float64
from fmpy.validation import validate_fmu
from sstruct_fmpy import Beam, Fmu
from sstruct_fmpy3 import STATUS, Beam3, Fmu3, status_of

RTOL = 1e-12
MAX_N = 1_000_000


@pytest.fixture(scope="module")
def fmu3(fmu3_path, tmp_path_factory):
    return Fmu3(fmu3_path, unzipdir=tmp_path_factory.mktemp("fmu3-extracted"))


def close(a, b) -> bool:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return bool(np.all(np.abs(a - b) <= RTOL * np.maximum(np.abs(b), 1e-300)))


def test_validate_fmu_finds_no_problem(fmu3_path):
    assert validate_fmu(str(fmu3_path)) == []
    md = read_model_description(str(fmu3_path), validate=True)
    assert md.fmiVersion == "3.0" and md.modelExchange.modelIdentifier == "sstruct"
    assert md.coSimulation.modelIdentifier == "sstruct"
    with zipfile.ZipFile(fmu3_path) as z:
        names = z.namelist()
    for entry in ("binaries/x86_64-linux/sstruct.so", "binaries/aarch64-linux/sstruct.so",
                  "binaries/x86_64-windows/sstruct.dll"):
        assert entry in names
    v = {x.name: x for x in md.modelVariables}
    n = v["N"]
    assert (n.type, n.causality, n.variability, int(n.start)) == ("UInt64", "structuralParameter", "fixed", 6)
    # FMPy does not read min/max of integer variables: from the XML itself
    with zipfile.ZipFile(fmu3_path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    n_el = root.find("./ModelVariables/UInt64[@name='N']")
    assert (int(n_el.get("min")), int(n_el.get("max"))) == (2, MAX_N)
    # per link arrays hang on N, per joint on N_joints (= N - 1)
    assert v["theta"].dimensions[0].valueReference == n.valueReference
    assert v["M0"].dimensions[0].valueReference == v["N_joints"].valueReference
    assert [float(x) for x in v["M0"].start.split()] == [2.72, 1.91, 1.32, 0.8, 0.39]
    # units and display units as in the FMI 2.0 description
    assert v["theta"].unit == "rad" and v["theta"].declaredType.displayUnit == "deg"


def test_units_and_structure_agree_with_fmi2(fmu3_path, fmu_path):
    md3 = read_model_description(str(fmu3_path))
    md2 = read_model_description(str(fmu_path))
    units3 = {u.name: [(d.name, d.factor) for d in u.displayUnits] for u in md3.unitDefinitions}
    units2 = {u.name: [(d.name, d.factor) for d in u.displayUnits] for u in md2.unitDefinitions}
    assert units3 == units2
    base = lambda name: re.sub(r"\[\d+\]", "", name)  # p[3] -> p, der(p[3]) -> der(p)
    v2 = {base(v.name): v for v in md2.modelVariables}
    for v in md3.modelVariables:
        if v.name in ("N", "N_joints", "N_nodes", "N_indicators", "z"):
            continue
        assert v.unit == v2[v.name].unit, v.name
        assert v.causality == v2[v.name].causality, v.name
    # the dependencies, family by family: the same inputs and the same continuous states (FMI 3.0
    # names a state array whole, `p`, where FMI 2.0 names its elements, `p[3]`)
    deps2: dict = {}
    for o in md2.outputs:
        deps2.setdefault(base(o.variable.name), set()).update(base(d.name) for d in (o.dependencies or []))
    deps3 = {o.variable.name: set(d.name for d in (o.dependencies or [])) for o in md3.outputs}
    assert deps3 == {k: v for k, v in deps2.items() if k != "N"}
    assert sorted({base(u.variable.name) for u in md2.initialUnknowns} - {"N"}) == sorted(
        u.variable.name for u in md3.initialUnknowns
    )


def float_outputs(fmu3: Fmu3) -> list[str]:
    return [v.name for v in fmu3.model_description.modelVariables if v.causality == "output" and v.type == "Float64"]


def fmi2_names(name: str, size: int, fmu3: Fmu3) -> list[str]:
    return [f"{name}[{i}]" for i in range(1, size + 1)] if fmu3.variables[name].dimensions else [name]


def test_paper_rig_at_n6_equals_the_fmi2_fmu(fmu3, fmu):
    names = float_outputs(fmu3)
    h, steps = 1e-3, 1000
    with Beam3(fmu3, n=6, name="rig3") as b3, Beam(fmu, name="rig2", logging_on=False) as b2:
        b3.initialize({"impactor": True})
        b2.initialize({"impactor": True})
        flat2 = [n2 for name in names for n2 in fmi2_names(name, b3.size(name), fmu3)]
        peak = 0.0
        for k in range(steps + 1):
            if k > 0:
                ev, term, early, last = b3.step_to(k * h)
                assert not (ev or term or early) and last == b3.time
                b2.step_to(k * h)
            a = np.concatenate([np.atleast_1d(b3.get(name)) for name in names])
            b = b2.get_all(flat2)
            assert close(a, b), f"t = {k * h}: max |diff| {np.max(np.abs(a - b))}"
            peak = max(peak, b3.get("F_d"))
    assert peak > 1.0  # the impact happened


@pytest.mark.parametrize("n", [2, 10, 50])
def test_static_curve_with_n_as_structural_parameter_equals_the_fmi2_fmu(fmu3, build_fmu, n, tmp_path):
    fmu2 = Fmu(build_fmu(n), unzipdir=tmp_path / "fmu2")
    loads = np.linspace(-10.0, 6.0, 9)
    theta2 = [f"theta[{k}]" for k in range(1, n + 1)]
    for j, t_r in enumerate(loads):
        with Beam3(fmu3, n=n, name=f"s3_{j}") as b3, Beam(fmu2, name=f"s2_{j}", logging_on=False) as b2:
            b3.initialize({"T_r": t_r, "init_static": True})
            b2.initialize({"T_r": t_r, "init_static": True})
            assert close(b3.get("y_tip"), b2.get("y_tip")), (n, t_r)
            theta = b3.get("theta")
            assert theta.shape == (n,)
            assert close(theta, b2.get_all(theta2)), (n, t_r)
            if j == 0:
                assert b3.slave.getUInt64([b3.vr("N"), b3.vr("N_joints")], 2) == [n, n - 1]


def test_arrays_take_the_defaults_of_the_new_n(fmu3, build_fmu, tmp_path):
    fmu2 = Fmu(build_fmu(10), unzipdir=tmp_path / "fmu2")
    with Beam3(fmu3, name="defaults") as b3:
        b3.set("M0", [3.0] * 5)  # at N = 6, then N changes: the defaults for N = 10 apply
        b3.configure(10)
        b3.initialize()
        for family in ("M0", "k", "f", "alpha_start"):
            got = b3.get(family)
            assert got.shape == (9,)
            want = [float(fmu2.variables[f"{family}[{i}]"].start) for i in range(1, 10)]
            assert list(got) == want, family


def last_error(beam: Beam3) -> str:
    errors = [m for s, _, m in beam.log if s == STATUS["Error"]]
    assert errors, beam.log
    return errors[-1]


def run_one_step(beam: Beam3) -> None:
    beam.initialize()
    beam.step(1e-3)
    assert np.all(np.isfinite(beam.get("theta")))


@pytest.mark.parametrize("bad", [0, 1, MAX_N + 1, 2**64 - 1])
def test_an_n_out_of_bounds_is_an_error_and_reset_recovers(fmu3, bad):
    with Beam3(fmu3, name="badn") as b:
        b.slave.enterConfigurationMode()
        assert status_of(lambda: b.slave.setUInt64([b.vr("N")], [bad])) == STATUS["Error"]
        msg = last_error(b)
        assert "N = " in msg and f"2 <= N <= {MAX_N}" in msg, msg
        # the instance is in the Error state until reset
        assert status_of(lambda: b.slave.exitConfigurationMode()) == STATUS["Error"]
        b.slave.reset()
        b.configure(7)
        run_one_step(b)
        assert b.get("theta").shape == (7,)


def test_n_is_settable_only_in_configuration_mode(fmu3):
    with Beam3(fmu3, name="notconf") as b:
        assert status_of(lambda: b.slave.setUInt64([b.vr("N")], [10])) == STATUS["Error"]
        assert "Configuration Mode" in last_error(b)
        b.slave.reset()
        b.initialize()
        # from Step Mode, Configuration Mode would be Reconfiguration Mode: refused, N is fixed
        assert status_of(lambda: b.slave.enterConfigurationMode()) == STATUS["Error"]
        assert "Reconfiguration Mode is not supported" in last_error(b)


def test_n_joints_follows_n(fmu3):
    with Beam3(fmu3, name="nj") as b:
        b.slave.enterConfigurationMode()
        b.slave.setUInt64([b.vr("N"), b.vr("N_joints")], [12, 11])  # consistent: accepted
        assert status_of(lambda: b.slave.setUInt64([b.vr("N_joints")], [5])) == STATUS["Error"]
        assert "N_joints = 5" in last_error(b) and "N - 1 = 11" in last_error(b)


def test_an_array_of_the_wrong_size_is_an_error_naming_it_and_reset_recovers(fmu3):
    with Beam3(fmu3, n=10, name="size") as b:
        assert status_of(lambda: b.slave.setFloat64([b.vr("M0")], [1.0] * 5)) == STATUS["Error"]
        msg = last_error(b)
        assert "M0 has 9 elements (N - 1 with N = 10)" in msg and "nValues = 5" in msg, msg
        b.slave.reset()
        b.configure(10)
        b.set("M0", [2.0] * 9)
        run_one_step(b)
        assert list(b.get("M0")) == [2.0] * 9
    with Beam3(fmu3, n=10, name="size-get") as b:
        b.initialize()
        assert status_of(lambda: b.slave.getFloat64([b.vr("theta"), b.vr("y_tip")], 10)) == STATUS["Error"]
        msg = last_error(b)
        assert "theta has 10 elements (N = 10)" in msg and "11 values are expected" in msg, msg


def test_a_diverging_or_bad_step_is_a_discard_with_the_last_good_time(fmu3):
    with Beam3(fmu3, name="discard") as b:
        b.initialize()
        b.step(1e-3)
        b.set("T_r", float("nan"))
        ev, term, early, last = fmi3Boolean(), fmi3Boolean(), fmi3Boolean(), fmi3Float64()
        do_step = b.slave._functions["fmi3DoStep"]  # the raw call: FMPy's wrapper raises on Discard
        st = do_step(b.slave.component, 1e-3, 1e-3, fmi3Boolean(True), ctypes.byref(ev), ctypes.byref(term),
                     ctypes.byref(early), ctypes.byref(last))
        assert st == STATUS["Discard"]
        assert last.value == 1e-3 and not early.value and not term.value
        # still in Step Mode at the last good time: with a finite input it steps on
        b.set("T_r", 0.0)
        b.time = last.value
        b.step(1e-3)


def test_fmu_state_serialization_round_trips_and_refuses_corruption_and_another_n(fmu3):
    with Beam3(fmu3, name="state") as b:
        b.initialize({"impactor": True})
        for _ in range(250):
            b.step(1e-3)
        state = b.slave.getFMUState()
        data = b.slave.serializeFMUState(state)
        b.slave.freeFMUState(state)
        ref = []
        for _ in range(50):
            b.step(1e-3)
            ref.append(b.get("y_tip"))
        # restore from bytes, replay bit for bit
        s2 = b.slave.deserializeFMUState(data)
        b.slave.setFMUState(s2)
        b.slave.freeFMUState(s2)
        b.time = 0.25
        again = []
        for _ in range(50):
            b.step(1e-3)
            again.append(b.get("y_tip"))
        assert again == ref
        # every single corrupted byte is refused with a reason
        for pos in (0, 9, 20, len(data) // 2, len(data) - 1):
            bad = bytearray(data)
            bad[pos] ^= 0x40
            assert status_of(lambda: b.slave.deserializeFMUState(bytes(bad))) == STATUS["Error"]
            b.slave.reset()
        assert status_of(lambda: b.slave.deserializeFMUState(data[:-9])) == STATUS["Error"]
        assert "truncated" in last_error(b) or "bytes given" in last_error(b)
    with Beam3(fmu3, n=10, name="state10") as b10, Beam3(fmu3, n=6, name="state6") as b6:
        b10.initialize()
        s = b10.slave.getFMUState()
        data10 = b10.slave.serializeFMUState(s)
        b10.slave.freeFMUState(s)
        assert status_of(lambda: b6.slave.deserializeFMUState(data10)) == STATUS["Error"]
        msg = last_error(b6)
        assert "the state is for N = 10 links, this instance is configured with N = 6" in msg, msg


def test_variable_dependencies_agree_with_the_model_structure(fmu3, build_fmu):
    """fmi3GetVariableDependencies, element by element, names exactly the knowns FMI 2.0's
    ModelStructure names for the same variable of a beam of the same N (the inputs of direct
    feedthrough and the continuous states: Model Exchange's knowns), and the XML's whole-variable
    ``<Output dependencies>`` is the union of its elements' knowns."""
    links = 8
    md = fmu3.model_description
    md2 = read_model_description(str(build_fmu(links)))
    deps2 = {u.variable.name: {d.name for d in u.dependencies} for u in md2.outputs}
    by_vr = {v.valueReference: v for v in md.modelVariables}
    n_nodes = next(v.valueReference for v in md.modelVariables if v.name == "N_nodes")

    def name2(vr: int, element: int) -> str:
        """The FMI 2.0 name of element ``element`` (1-based; 0 for a scalar) of FMI 3.0 variable
        ``vr``: per-node arrays count from 0 there, per-link and per-joint ones from 1."""
        v = by_vr[vr]
        if not v.dimensions:
            return v.name
        first = 0 if v.dimensions[0].valueReference == n_nodes else 1
        return f"{v.name}[{element - 1 + first}]"

    with Beam3(fmu3, n=links, name="deps") as b:
        fn_n = b.slave._functions["fmi3GetNumberOfVariableDependencies"]
        fn = b.slave._functions["fmi3GetVariableDependencies"]
        checked_states = 0
        for o in md.outputs:
            vr = o.variable.valueReference
            count = ctypes.c_size_t()
            assert fn_n(b.slave.component, vr, ctypes.byref(count)) == 0
            n = count.value
            got: dict[str, set[str]] = {name2(vr, e): set() for e in (
                [0] if not o.variable.dimensions else range(1, b.size(o.variable.name) + 1))}
            if n:
                e_dep, ind = (ctypes.c_size_t * n)(), (ctypes.c_uint32 * n)()
                e_ind, kinds = (ctypes.c_size_t * n)(), (ctypes.c_int * n)()
                assert fn(b.slave.component, vr, e_dep, ind, e_ind, kinds, n) == 0
                assert set(kinds) == {5}  # fmi3Dependent
                for k in range(n):
                    got[name2(vr, e_dep[k])].add(name2(ind[k], e_ind[k]))
                assert {by_vr[i].valueReference for i in ind} == {
                    d.valueReference for d in (o.dependencies or [])}, o.variable.name
            else:
                assert not o.dependencies, o.variable.name
            for element, knowns in got.items():
                assert knowns == deps2[element], element
                checked_states += sum(1 for k in knowns if k.startswith(("p[", "v[")))
        assert checked_states > 100  # the states are really there, not only the inputs
        count = ctypes.c_size_t()
        assert fn_n(b.slave.component, b.vr("M0"), ctypes.byref(count)) == STATUS["Error"]
        assert "not an output" in last_error(b)


def test_model_exchange_is_instantiated_and_scheduled_execution_refused_with_a_reason(fmu3):
    with Beam3(fmu3, name="cs") as b:
        lib = ctypes.CDLL(b.slave.dll._name)  # its own function objects: no FMPy argtypes
        msgs = []
        cb_type = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)
        cb = cb_type(lambda env, st, cat, msg: msgs.append(msg.decode()))
        me = lib.fmi3InstantiateModelExchange
        me.restype = ctypes.c_void_p
        token = fmu3.model_description.instantiationToken.encode()
        inst = me(b"me", token, None, False, False, None, cb)
        assert inst is not None
        lib.fmi3FreeInstance.argtypes = [ctypes.c_void_p]
        lib.fmi3FreeInstance(inst)
        assert me(b"me", b"{not-the-token}", None, False, False, None, cb) is None
        se = lib.fmi3InstantiateScheduledExecution
        se.restype = ctypes.c_void_p
        assert se(b"se", token, None, False, False, None, cb, None, None, None) is None
        assert len(msgs) == 2, msgs
        assert "instantiationToken" in msgs[0] and "no <ScheduledExecution>" in msgs[1], msgs
