"""A second, independent validator on both real zipped FMUs: fmu-manipulation-toolbox's
``fmutool -check`` (issue 16, "both FMUs validate (FMPy, fmu-manipulation-toolbox)").

``fmutool -check`` validates ``modelDescription.xml`` against the FMI 2.0 or 3.0 XSD it bundles
(its own copy, not FMPy's) and then runs its semantic rules (legal causality/variability/initial
combinations, the ``derivative`` and ``<Outputs>``/``<Derivatives>`` indices, the Model Exchange
sizes); it exits with a non-zero status when it finds an error. The negative controls break one
attribute each, so that an exit status of 0 on the real FMUs means something.
"""

from __future__ import annotations

import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

FMUTOOL = Path(sys.executable).parent / "fmutool"


def _check(path: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(FMUTOOL), "-input", str(path), "-check", "-summary"],
        capture_output=True,
        text=True,
        stdin=subprocess.DEVNULL,
        timeout=120,
    )


def _fmu_with(src: Path, dst: Path, mutate) -> Path:
    """A copy of ``src`` whose modelDescription.xml is ``mutate(xml)``."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = mutate(data.decode()).encode()
            zout.writestr(item, data)
    return dst


@pytest.fixture(scope="module", params=["fmi2", "fmi3"])
def real_fmu(request, fmu_path, fmu3_path) -> Path:
    return fmu_path if request.param == "fmi2" else fmu3_path


def test_fmutool_finds_no_error(real_fmu):
    res = _check(real_fmu)
    log = res.stdout + res.stderr
    assert res.returncode == 0, log
    assert "ERROR" not in log, log
    assert re.search(r"compliant with FMI-[23]\.0", log), log
    assert re.search(r"No semantic error against the FMI-[23] standard", log), log


def test_fmutool_sees_both_interfaces(real_fmu, fmu_path):
    """Its summary reads the Model Exchange sizes from the XML: as many continuous states (array
    elements in FMI 3.0, where ``p`` and ``v`` are arrays of N + 1) as FMI 2.0's ``<Derivatives>``
    lists for the same default beam, and the Co-Simulation interface beside it."""
    from fmpy import read_model_description

    states = len(read_model_description(str(fmu_path)).derivatives)
    res = _check(real_fmu)
    log = res.stdout + res.stderr
    assert f"continuous states : {states}" in log, log
    assert "Co-Simulation capabilities" in log, log


def _bad_causality(xml: str) -> str:
    # FMI 2.0 and 3.0 alike: the first output's causality misspelt (an XSD enumeration)
    assert 'causality="output"' in xml
    return xml.replace('causality="output"', 'causality="outptu"', 1)


def _dangling_derivative(xml: str) -> str:
    # FMI 2.0: a derivative index that names no variable; FMI 3.0: a value reference that does not exist
    m = re.search(r'derivative="(\d+)"', xml)
    assert m, "no derivative attribute in the description"
    return xml[: m.start(1)] + "987654" + xml[m.end(1) :]


@pytest.mark.parametrize("mutate", [_bad_causality, _dangling_derivative])
def test_fmutool_catches_a_broken_description(real_fmu, tmp_path, mutate):
    broken = _fmu_with(real_fmu, tmp_path / "broken.fmu", mutate)
    res = _check(broken)
    log = res.stdout + res.stderr
    assert res.returncode != 0, f"fmutool accepted a broken description:\n{log}"
    assert "ERROR" in log, log
