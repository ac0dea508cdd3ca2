"""The exact chain (issue 17, ``kinematics = exact``) against an independent rigid-body library.

Pinocchio (``pin``, PyPI; test-only) builds the same planar chain: a prismatic joint along y at
the clamp (its body massless: the slider), then N revolute joints about z, link k a body of mass
m with its barycentre at l/2 and inertia J about it. The joint law (Eq. 1), the end stops, the
dampers and the clamp springs enter as generalized forces in Pinocchio's relative joint
coordinates, the tip load T_r as an external force on the last link at its tip, M_r as a torque
on it. ``pin.aba`` (its articulated-body algorithm) then gives the accelerations, which must
equal the FMU's ``der(v)`` read through Model Exchange (``fmi2SetContinuousStates``,
``fmi2GetDerivatives``) at random large-angle states: what we ship, not the Rust core.

Tolerance 1e-10 of the largest acceleration: both sides are O(N) recursions in double precision
(rounding ~ N * 1e-16 relative, amplified by the condition of the articulated inertias, which
the clamp's 1e6 N/m spring against 0.1 kg links puts at ~1e4), and the atan of Eq. 1 is the
FMU's own (libm-exact to 1 ulp) against numpy's.
"""

from __future__ import annotations

import ctypes
import math

import numpy as np
import pytest

import pinocchio as pin  # test-only, pinned in requirements.txt (scripts/setup.sh installs it)
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model


class ExactMe:
    """The FMU's Model Exchange interface in kinematics = exact, states set by hand."""

    def __init__(self, path, start: dict[str, float]):
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmu = FMU2Model(
            guid=self.md.guid,
            unzipDirectory=extract(str(path)),
            modelIdentifier=self.md.modelExchange.modelIdentifier,
            instanceName="oracle",
        )
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.setInteger([self.vr["kinematics"]], [2])
        for name, value in start.items():
            self.fmu.setReal([self.vr[name]], [value])
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        while self.fmu.newDiscreteStates()[0]:
            pass
        self.fmu.enterContinuousTimeMode()
        self.nx = self.md.numberOfContinuousStates

    def real(self, name: str) -> float:
        return self.fmu.getReal([self.vr[name]])[0]

    def derivatives(self, x: np.ndarray, t_r: float, m_r: float) -> np.ndarray:
        """ẋ at state x under T_r, M_r, the mode the laws give there (an event update)."""
        self.fmu.setReal([self.vr["T_r"], self.vr["M_r"]], [t_r, m_r])
        xs = (ctypes.c_double * self.nx)(*x)
        self.fmu.setContinuousStates(xs, self.nx)
        # an event update gives the mode the laws give at the new state (the stops)
        self.fmu.enterEventMode()
        while self.fmu.newDiscreteStates()[0]:
            pass
        self.fmu.enterContinuousTimeMode()
        dx = (ctypes.c_double * self.nx)()
        self.fmu.getDerivatives(dx, self.nx)
        return np.array(dx[:])

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def pinocchio_chain(n: int, l: float, m: float, j: float, g: float):
    """The planar chain in Pinocchio: PY slider, then N RZ joints, l apart along each link."""
    model = pin.Model()
    slider = model.addJoint(0, pin.JointModelPY(), pin.SE3.Identity(), "slider")
    model.appendBodyToJoint(slider, pin.Inertia.Zero(), pin.SE3.Identity())
    parent = slider
    for k in range(1, n + 1):
        at = pin.SE3(np.eye(3), np.array([0.0 if k == 1 else l, 0.0, 0.0]))
        joint = model.addJoint(parent, pin.JointModelRZ(), at, f"joint{k}")
        # mass m, barycentre at l/2 along the link, J about it (x and y inertias play no part
        # in planar motion about z)
        inertia = pin.Inertia(m, np.array([0.5 * l, 0.0, 0.0]), np.diag([j, j, j]))
        model.appendBodyToJoint(joint, inertia, pin.SE3.Identity())
        parent = joint
    model.gravity.linear = np.array([0.0, -g, 0.0])
    return model


def joint_torque(m0, f, k, alpha):
    return 2.0 * m0 / math.pi * math.atan(f * alpha) + k * alpha


@pytest.mark.parametrize("links", [2, 6, 50])
def test_exact_derivatives_equal_pinocchio_aba(build_fmu, links):
    n = links
    me = ExactMe(build_fmu(n), {"k_stop": 2800.0, **{f"alpha_stop[{i}]": 0.4 for i in range(1, n)}})
    try:
        names = ["l", "m", "J", "c0", "g", "k_gnd_l", "k_gnd_r", "k_stop"]
        l, m, j, c0, g, k_gnd_l, k_gnd_r, k_stop = (me.real(s) for s in names)
        m0 = [me.real(f"M0[{i}]") for i in range(1, n)]
        ff = [me.real(f"f[{i}]") for i in range(1, n)]
        kk = [me.real(f"k[{i}]") for i in range(1, n)]
        stop = [me.real(f"alpha_stop[{i}]") for i in range(1, n)]
        model = pinocchio_chain(n, l, m, j, g)
        data = model.createData()
        rng = np.random.default_rng(17 + n)
        worst = 0.0
        for _ in range(5):
            # the state: y_l, theta_1 .. theta_N (absolute), their rates; joints up to
            # ±0.5 rad (some beyond their 0.4 rad stops), links to ±1.4 rad
            y_l = rng.uniform(-1e-4, 1e-4)
            alpha = rng.uniform(-0.5, 0.5, n - 1)
            theta = np.clip(np.cumsum(np.concatenate([[rng.uniform(-1e-3, 1e-3)], alpha])), -1.4, 1.4)
            alpha = np.diff(theta)
            w = rng.uniform(-5.0, 5.0, n + 1)
            w[0] = rng.uniform(-0.05, 0.05)
            t_r, m_r = rng.uniform(-2.0, 2.0), rng.uniform(-0.2, 0.2)
            nx = me.nx
            x = np.zeros(nx)
            x[: n + 1] = np.concatenate([[y_l], theta])
            x[n + 1 : 2 * n + 2] = w
            # the drop mass and the body region stay off (their states are idle)
            dx = me.derivatives(x, t_r, m_r)
            acc_fmu = dx[n + 1 : 2 * n + 2]
            # Pinocchio's coordinates are relative: q = (y_l, theta_1, alpha_1 .. alpha_{N-1})
            q = np.concatenate([[y_l, theta[0]], alpha])
            v = np.concatenate([[w[0], w[1]], np.diff(w[1:])])
            tau = np.zeros(n + 1)
            tau[0] = -k_gnd_l * y_l
            tau[1] = -k_gnd_r * theta[0]
            for i in range(n - 1):
                a = alpha[i]
                s = joint_torque(m0[i], ff[i], kk[i], a) + c0 * v[i + 2]
                if abs(a) > stop[i]:
                    s += k_stop * (abs(a) - stop[i]) * math.copysign(1.0, a)
                tau[i + 2] -= s
            # T_r pushes the tip down (world -y) at (l, 0) of link N; M_r turns it clockwise
            c, sn = math.cos(theta[-1]), math.sin(theta[-1])
            f_local = np.array([sn * -t_r, c * -t_r, 0.0])  # Rᵀ (0, -T_r, 0)
            torque = np.cross(np.array([l, 0.0, 0.0]), f_local) + np.array([0.0, 0.0, -m_r])
            fext = [pin.Force.Zero() for _ in range(model.njoints)]
            fext[model.njoints - 1] = pin.Force(f_local, torque)
            a_rel = pin.aba(model, data, q, v, tau, fext)
            acc_pin = np.concatenate([[a_rel[0]], np.cumsum(a_rel[1:])])
            scale = np.max(np.abs(acc_pin))
            err = np.max(np.abs(acc_fmu - acc_pin)) / scale
            worst = max(worst, err)
            # the position derivatives are the rates
            assert np.array_equal(dx[: n + 1], w)
        print(f"N = {n}: largest relative difference FMU vs pin.aba {worst:.3e}")
        assert worst <= 1e-10, f"N = {n}: {worst:e}"
    finally:
        me.close()


def test_fmi3_model_exchange_gives_the_same_exact_derivatives(fmu3_path, fmu_path):
    """The FMI 3.0 FMU (kinematics through fmi3SetInt64) evaluates the same exact right-hand
    side as the FMI 2.0 one: the same bits at a large-angle state (the same core and code)."""
    from fmpy.fmi3 import FMU3Model

    n = 6
    md = read_model_description(str(fmu3_path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU3Model(
        guid=md.guid,
        unzipDirectory=extract(str(fmu3_path)),
        modelIdentifier=md.modelExchange.modelIdentifier,
        instanceName="oracle3",
    )
    fmu.instantiate()
    fmu.setInt64([vr["kinematics"]], [2])
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    while fmu.updateDiscreteStates()[0]:
        pass
    fmu.enterContinuousTimeMode()
    nx = fmu.getNumberOfContinuousStates()
    assert fmu.getInt64([vr["kinematics"]]) == [2]
    rng = np.random.default_rng(3)
    x = np.zeros(nx)
    x[1 : n + 1] = np.cumsum(rng.uniform(-0.3, 0.3, n))
    x[n + 1 : 2 * n + 2] = rng.uniform(-3.0, 3.0, n + 1)
    xs = (ctypes.c_double * nx)(*x)
    fmu.setContinuousStates(xs, nx)
    dx3 = (ctypes.c_double * nx)()
    fmu.getContinuousStateDerivatives(dx3, nx)
    fmu.terminate()
    fmu.freeInstance()
    me = ExactMe(fmu_path, {})
    try:
        dx2 = me.derivatives(x, 0.0, 0.0)
    finally:
        me.close()
    assert np.array_equal(np.array(dx3[:]), dx2)
