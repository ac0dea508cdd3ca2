"""Shared fixtures: the real zipped FMU, built once per session by cargo, and Rust references.

Generic on purpose (other suites, e.g. test_validate.py, use them too):

- ``build_fmu(links=6)`` packages ``sstruct.fmu`` for N links into a session temp folder with
  ``cargo run --release --bin sstruct-fmu -- --links N --out PATH`` and returns its path
  (cached per N);
- ``fmu_path``: the default N = 6 FMU; ``fmu``: it extracted once (``sstruct_fmpy.Fmu``);
- ``cargo_run(*args)``: runs ``cargo run --release --quiet <args>`` in the repository root;
- ``rust_paper_rig``: the Rust core's paper-rig trajectory at 1e-3 s (examples/paper_rig_csv.rs).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "demo"))  # the FMPy helper shared with the demonstration

from sstruct_fmpy import Fmu  # noqa: E402


def _cargo(*args: str) -> subprocess.CompletedProcess:
    cmd = ["cargo", *args]
    res = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, stdin=subprocess.DEVNULL)
    if res.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({res.returncode}):\n{res.stderr[-4000:]}")
    return res


@pytest.fixture(scope="session")
def cargo_run():
    """``cargo_run(*args)``: ``cargo run --release --quiet <args>``, raising with stderr on failure."""

    def run(*args: str) -> subprocess.CompletedProcess:
        return _cargo("run", "--release", "--quiet", *args)

    return run


@pytest.fixture(scope="session")
def build_fmu(tmp_path_factory, cargo_run):
    """``build_fmu(links=6) -> Path``: the real zipped FMU for N links, packaged once per N."""
    cache: dict[int, Path] = {}

    def build(links: int = 6) -> Path:
        if links not in cache:
            out = tmp_path_factory.mktemp(f"fmu-n{links}") / "sstruct.fmu"
            cargo_run("--bin", "sstruct-fmu", "--", "--links", str(links), "--out", str(out))
            assert out.is_file(), f"the packager wrote no {out}"
            cache[links] = out
        return cache[links]

    return build


@pytest.fixture(scope="session")
def fmu_path(build_fmu) -> Path:
    """The default FMU (N = 6, Table 1)."""
    return build_fmu(6)


@pytest.fixture(scope="session")
def fmu(fmu_path, tmp_path_factory):
    """The default FMU extracted once for the session (``sstruct_fmpy.Fmu``)."""
    f = Fmu(fmu_path, unzipdir=tmp_path_factory.mktemp("fmu-n6-extracted"))
    yield f


@pytest.fixture(scope="session")
def rust_paper_rig(cargo_run, tmp_path_factory):
    """The Rust core's paper-rig trajectory (``Simulation`` + ``Params::paper_rig()``), rows at
    t = k * 1e-3 s, 0..1 s, as a numpy structured array (columns time, y_tip, v_tip, F_d, y_m,
    alpha[i])."""
    out = tmp_path_factory.mktemp("rust-ref") / "paper_rig.csv"
    cargo_run("--example", "paper_rig_csv", "--", str(out))
    return read_csv(out)


def read_csv(path) -> np.ndarray:
    """A CSV with a header row as a numpy structured array, names kept verbatim (``alpha[1]``)."""
    return np.genfromtxt(path, delimiter=",", names=True, deletechars="", dtype=float)


@pytest.fixture(scope="session")
def repo_root() -> Path:
    """The repository root."""
    return ROOT


def pytest_configure(config):
    os.environ.setdefault("MPLBACKEND", "Agg")
