"""The study on Dask (issue 11 item 5) and the preload optimizer through it (item 6): a real
LocalCluster of 2 worker processes, results identical to a serial run bit for bit, a worker killed
for real in the middle of a study."""

from __future__ import annotations

import math
import os
import signal
import sys
import time

import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT))
from sstruct_study import designs as D  # noqa: E402
from sstruct_study.fmu import FmuBlob, run_case  # noqa: E402
from sstruct_study.iso import region  # noqa: E402
from sstruct_study.optimize import optimize_preloads  # noqa: E402
from sstruct_study.runner import DaskRunner, SerialRunner  # noqa: E402
from sstruct_study.search import Settings, make_case, permissible_speeds  # noqa: E402
from sstruct_study.study import run_study  # noqa: E402

#: coarse but real: two regions of very different mass, two designs
SETTINGS = Settings(n_speeds=5, f_hi=8.0, rtol=0.05)


def same(a, b) -> bool:
    """Equal, NaN equal to NaN (bit-for-bit comparison of rows)."""
    if isinstance(a, float) and isinstance(b, float):
        return (math.isnan(a) and math.isnan(b)) or a == b
    return a == b


def rows_identical(ra: list[dict], rb: list[dict]) -> None:
    assert len(ra) == len(rb)
    for x, y in zip(ra, rb):
        assert x.keys() == y.keys()
        bad = {k: (x[k], y[k]) for k in x if not same(x[k], y[k])}
        assert not bad, bad


@pytest.fixture(scope="module")
def blob(fmu_path):
    return FmuBlob.read(fmu_path)


@pytest.fixture(scope="module")
def cluster():
    with DaskRunner(n_workers=2, progress=False) as r:
        yield r


def test_dask_study_is_bit_identical_to_serial(blob, cluster, tmp_path):
    ds = [D.s_structure(blob), D.rigid(blob)]
    regs = [region("hand"), region("neck"), region("face")]
    serial = run_study(SerialRunner(progress=False), blob, ds, regs, SETTINGS, tmp_path / "serial", n_traces=1)
    dask = run_study(cluster, blob, ds, regs, SETTINGS, tmp_path / "dask", n_traces=1)
    rows_identical(serial.case_rows(), dask.case_rows())
    rows_identical([s.row() for s in serial.speeds], [s.row() for s in dask.speeds])
    assert (tmp_path / "serial" / "speeds.csv").read_bytes() == (tmp_path / "dask" / "speeds.csv").read_bytes()
    assert (tmp_path / "serial" / "cases.csv").read_bytes() == (tmp_path / "dask" / "cases.csv").read_bytes()
    for f in ("force_vs_speed.png", "permissible_speed.png", "force_time.png"):
        assert (tmp_path / "dask" / f).stat().st_size > 10_000
    text = (tmp_path / "dask" / "speeds.txt").read_text()
    assert "not permitted" in text  # the face


def test_a_killed_worker_still_gives_every_case_exactly_once(blob, cluster):
    """Kill one of the 2 worker processes (SIGKILL, for real) after the third result: the case it
    was running is rescheduled, and the table has every case exactly once, equal to a serial run."""
    d = D.s_structure(blob)
    cases = [make_case(d, region(r), v, SETTINGS, f"kill-{i}") for i, (r, v) in enumerate((r, v) for r in ("chest", "pelvis") for v in (0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9))]
    pids = cluster.worker_pids()
    assert len(pids) == 2
    victim = sorted(pids.values())[0]
    killed = []

    def kill_one(done: int) -> None:
        if done == 3 and not killed:
            os.kill(victim, signal.SIGKILL)
            killed.append(time.perf_counter())

    out = cluster.map(run_case, blob, cases, "kill test", on_result=kill_one)
    assert killed, "the worker was never killed"
    with pytest.raises(ProcessLookupError):
        os.kill(victim, 0)  # really gone
    assert [r.case for r in out] == cases  # every case once, in order
    serial = [run_case(blob, c) for c in cases]
    rows_identical([r.row() for r in serial], [r.row() for r in out])
    assert all(r.ok for r in out), [r.reason for r in out if not r.ok]
    # the cluster has recovered (the nanny restarted the worker) for the next test
    deadline = time.time() + 60
    while len(cluster.worker_pids()) < 2 and time.time() < deadline:
        time.sleep(0.5)
    assert len(cluster.worker_pids()) == 2


def test_an_existing_cluster_by_its_scheduler_address(blob, cluster):
    """``--scheduler ADDRESS``: a second client on the running cluster (the package uploaded to
    its workers, the FMU scattered as bytes) gives the serial results."""
    d = D.rigid(blob)
    cases = [make_case(d, region("hand"), v, SETTINGS, "remote") for v in (0.5, 1.0, 1.5)]
    with DaskRunner(scheduler=cluster.client.scheduler.address, progress=False) as remote:
        out = remote.map(run_case, blob, cases)
    rows_identical([run_case(blob, c).row() for c in cases], [r.row() for r in out])


def test_optimizer_through_dask_finds_feasible_better_preloads(build_fmu, cluster, tmp_path):
    """Preload design on a 3-link FMU (2 preloads), one region, a handful of designs: the optimum
    meets the deflection limit, is at least as fast as Table 1's (which the search starts from),
    and its permissible speed is reproduced by an independent simulation (serial, same numbers)."""
    blob3 = FmuBlob.read(build_fmu(3))
    s = Settings(n_speeds=4, f_hi=8.0, rtol=0.05)
    regs = [region("hand")]
    opt = optimize_preloads(cluster, blob3, regs, s, load=1.0, delta_max=0.5e-3, popsize=3, maxiter=2, seed=3)
    assert opt.nfev >= 6
    assert opt.deflection <= 0.5e-3
    assert opt.v_min >= opt.table1_v_min  # Table 1 is the first design evaluated
    best = D.s_structure(blob3, opt.M0, name="check")
    speeds, _, _ = permissible_speeds(SerialRunner(progress=False), blob3, [best], regs, s)
    assert speeds[0].v_perm == opt.v_min


def test_optimizer_with_the_robot_in_the_loop_scores_both_contacts(blob, cluster, fmu_path):
    """``optimize --robot`` (issue 18): every design is scored by the robot study over the region
    *and* both contact types, each bisection a task on the cluster; Table 1's score is the serial
    robot study's own number for the S-structure with its yield switch (same rtol), and the optimum
    is feasible and at least as fast (a coarse rtol keeps this to ~15 bisections)."""
    from sstruct_study import robot as R
    from sstruct_study.optimize import RobotObjective

    rob = RobotObjective(R.Robot(), ("transient", "clamped"))
    s = Settings(rtol=0.1)
    hand = region("hand")
    opt = optimize_preloads(cluster, blob, [hand], s, load=1.0, delta_max=0.5e-3, popsize=1, maxiter=0, seed=2, robot=rob)
    feasible = [e for e in opt.evaluations if e.feasible]
    assert len(feasible) >= 2
    assert all(set(e.per_region) == {"hand/transient", "hand/clamped"} for e in feasible)
    t1 = opt.evaluations[0]
    for contact in rob.contacts:
        serial = R.permissible(fmu_path, R.DESIGNS[1], hand, contact == "clamped", rob.robot, rob.area(hand), rtol=0.1)
        assert t1.per_region[f"hand/{contact}"] == serial.v_perm, contact
    assert t1.v_min == min(t1.per_region.values()) > 0
    assert opt.deflection <= 0.5e-3 and opt.v_min >= opt.table1_v_min
