"""Times one pin.aba on the planar chain of benches/exact.rs (argv: N, l, m, J, g, reps):
prints the ns per call of the aba loop, and of the same loop calling a no-op of the same
arguments (the loop's own overhead), each the min over repetitions."""
import sys
import time

import numpy as np
import pinocchio as pin

n, l, m, j, g, reps = int(sys.argv[1]), *map(float, sys.argv[2:6]), int(sys.argv[6])
model = pin.Model()
parent = model.addJoint(0, pin.JointModelPY(), pin.SE3.Identity(), "slider")
model.appendBodyToJoint(parent, pin.Inertia.Zero(), pin.SE3.Identity())
for k in range(1, n + 1):
    at = pin.SE3(np.eye(3), np.array([0.0 if k == 1 else l, 0.0, 0.0]))
    parent = model.addJoint(parent, pin.JointModelRZ(), at, f"joint{k}")
    model.appendBodyToJoint(parent, pin.Inertia(m, np.array([0.5 * l, 0, 0]), np.diag([j] * 3)), pin.SE3.Identity())
model.gravity.linear = np.array([0.0, -g, 0.0])
data = model.createData()
rng = np.random.default_rng(1)
q = np.concatenate([[1e-5], rng.uniform(-0.2, 0.2, n)])
v = rng.uniform(-1, 1, n + 1)
tau = rng.uniform(-1, 1, n + 1)
batch = max(20, 200_000 // n)


def noop(model, data, q, v, tau):
    return q


def per_call(f):
    best = float("inf")
    for _ in range(reps):
        t = time.perf_counter_ns()
        for _ in range(batch):
            f(model, data, q, v, tau)
        best = min(best, (time.perf_counter_ns() - t) / batch)
    return best


aba, loop = per_call(pin.aba), per_call(noop)
print(f"{aba} {loop}")
