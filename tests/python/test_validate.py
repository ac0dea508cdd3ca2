"""FMPy's validator on the real zipped FMU, packaged by ``sstruct-fmu`` with the release library.

``fmpy.validation.validate_fmu`` checks the zip paths, validates ``modelDescription.xml`` against
the official FMI 2.0 XSD that FMPy ships (``fmpy/schema/fmi2``), and applies its semantic rules:
unique structured names, start values, the legal (causality, variability, initial) table, units,
the Outputs set and the InitialUnknowns set. A negative control shows the validator is not
vacuous on our XML.
"""

from __future__ import annotations

import zipfile

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu


@pytest.mark.parametrize("links", [2, 6, 50])
def test_validate_fmu_finds_no_problem(build_fmu, links):
    path = build_fmu(links)
    assert validate_fmu(str(path)) == []


@pytest.mark.parametrize("links", [2, 6, 50])
def test_the_fmu_declares_what_the_table_says(build_fmu, links):
    md = read_model_description(str(build_fmu(links)), validate=True)
    assert md.fmiVersion == "2.0"
    assert md.coSimulation.modelIdentifier == "sstruct"
    # both interfaces from the same binary
    assert md.modelExchange.modelIdentifier == "sstruct"
    names = [v.name for v in md.modelVariables]
    # 11 families per link/joint: 3 per link, 8 per joint
    per_link = sum(1 for n in names if n.startswith("theta[")), sum(1 for n in names if n.startswith("alpha["))
    assert per_link == (links, links - 1)
    n_var = next(v for v in md.modelVariables if v.name == "N")
    assert int(n_var.start) == links
    with zipfile.ZipFile(build_fmu(links)) as z:
        cfg = z.read("resources/sstruct.cfg").decode()
        # N first, then the stamp recorded at packaging: the GUID FMPy read from the XML
        assert cfg.startswith(f"links = {links}\n")
        assert f"\nguid = {md.guid}\n" in cfg
        assert "binaries/linux64/sstruct.so" in z.namelist()
    # direct feedthrough: a_tip of every input, the base reactions of their own anchor input,
    # the energies holding the ground springs of both base inputs; every other output none
    outputs = {u.variable.name: u for u in md.outputs}
    base = ["theta_base", "y_base"]
    feed = {
        "a_tip": ["M_r", "T_r", "theta_base", "y_base"],
        "F_base": ["y_base"],
        "M_base": ["theta_base"],
        "E_pot": base,
        "E_ground": base,
        "E_balance": base,
    }
    # each output's dependencies: its feedthrough inputs, and (for Model Exchange) the
    # continuous states it is computed from, nothing else
    inputs = {"T_r", "M_r", "y_base", "theta_base"}
    states = {d.variable.derivative.name for d in md.derivatives}
    for name, u in outputs.items():
        deps = {d.name for d in u.dependencies}
        assert sorted(deps & inputs) == feed.get(name, []), name
        assert deps - inputs <= states, name
    # the tip's height: p[N] in the small-angle chain, y_l + l sum sin theta_k (every p) in the
    # exact one (issue 17); one description serves both kinematics, so the union
    assert {d.name for d in outputs["y_tip"].dependencies} == {f"p[{k}]" for k in range(links + 1)}
    assert {d.name for d in outputs["y_l"].dependencies} == {"p[0]"}
    # angles carry rad with the deg display unit through their declared type
    theta = next(v for v in md.modelVariables if v.name == "theta[1]")
    assert theta.declaredType.unit == "rad" and theta.declaredType.displayUnit == "deg"


def _move_types_after_log_categories(xml: str) -> str:
    start, end = xml.index("  <TypeDefinitions>"), xml.index("  <LogCategories>")
    types = xml[start:end]
    xml = xml[:start] + xml[end:]
    at = xml.index("  <DefaultExperiment")
    return xml[:at] + types + xml[at:]


def _drop_start_of_l(xml: str) -> str:
    old = '<Real declaredType="Length" unit="m" start="0.1"/>'
    assert old in xml
    return xml.replace(old, '<Real declaredType="Length" unit="m"/>', 1)


@pytest.mark.parametrize(
    "mutate, expected",
    [(_move_types_after_log_categories, "TypeDefinitions"), (_drop_start_of_l, '"l"')],
)
def test_the_validator_catches_a_broken_description(build_fmu, tmp_path, mutate, expected):
    """Negative controls: the same FMU with the XSD's element order broken, or with a required
    start value removed, must be reported, so the empty list above means something."""
    src = build_fmu(6)
    broken = tmp_path / "broken.fmu"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(broken, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = mutate(data.decode()).encode()
            zout.writestr(item, data)
    problems = validate_fmu(str(broken))
    assert problems, "validate_fmu accepted a broken description"
    assert any(expected in p for p in problems), problems
