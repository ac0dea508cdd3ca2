"""docs/model.md's variable tables are generated from the model description (never a second,
hand-kept list): they must match modelDescription/modelDescription.xml, which the packager's own
test keeps identical to what `sstruct-fmu` generates."""

from __future__ import annotations

import subprocess
import sys

from fmpy import read_model_description


def test_docs_variable_tables_match_the_model_description(repo_root):
    res = subprocess.run(
        [sys.executable, str(repo_root / "scripts" / "gen_docs.py"), "--check"],
        capture_output=True, text=True,
    )
    assert res.returncode == 0, res.stderr + "\nrun: .venv/bin/python scripts/gen_docs.py"


def test_every_variable_is_documented_with_its_unit(repo_root):
    md = read_model_description(str(repo_root / "modelDescription" / "modelDescription.xml"))
    text = (repo_root / "docs" / "model.md").read_text()
    text = text.split("<!-- BEGIN VARIABLES")[1].split("<!-- END VARIABLES -->")[0]
    rows = {line.split("|")[1].strip(): line for line in text.splitlines() if line.startswith("| `")}
    for v in md.modelVariables:
        base = v.name.split("[")[0]
        key = next((k for k in rows if k == f"`{base}`" or k.startswith(f"`{base}[")), None)
        assert key is not None, f"{v.name} missing from docs/model.md"
        if v.unit:
            assert f"| {v.unit}" in rows[key], f"{v.name}: unit {v.unit} not in its row"
