#!/usr/bin/env bash
# Creates .venv with this machine's python3 and installs the pinned requirements.txt into it.
# Idempotent: a second run only checks that the venv matches requirements.txt (by hash).
# Needs nothing installed but python3 (with its venv module) and network access to PyPI.
set -euo pipefail
cd "$(dirname "$0")/.."

PY=${PYTHON:-python3}
VENV=.venv
STAMP=$VENV/.requirements.sha256
want=$(sha256sum requirements.txt | cut -d' ' -f1)

if [[ ! -x $VENV/bin/python ]] || ! $VENV/bin/python -c 'import sys' 2>/dev/null; then
    echo "setup: creating $VENV with $($PY --version 2>&1)"
    rm -rf "$VENV"
    if ! $PY -m venv "$VENV" 2>/dev/null; then
        # Debian's python3 ships venv separately
        if [[ $(id -u) == 0 ]] && command -v apt-get >/dev/null; then
            echo "setup: installing python3-venv"
            apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv
            rm -rf "$VENV"
            $PY -m venv "$VENV"
        else
            echo "setup: '$PY -m venv' failed; install python3-venv" >&2
            exit 1
        fi
    fi
fi

if [[ ! -f $STAMP ]] || [[ $(cat "$STAMP") != "$want" ]]; then
    echo "setup: installing requirements.txt into $VENV"
    $VENV/bin/python -m pip install --disable-pip-version-check -q -r requirements.txt
    check='import fmpy, numpy, matplotlib, pytest, dask, distributed, scipy, fmu_manipulation_toolbox, pinocchio; print("setup: FMPy", fmpy.__version__, "numpy", numpy.__version__, "matplotlib", matplotlib.__version__, "pytest", pytest.__version__, "dask", dask.__version__, "scipy", scipy.__version__, "pinocchio", pinocchio.__version__)'
    if ! $VENV/bin/python -c "$check"; then
        # Seen once on a fresh machine: pinocchio (a cmeel wheel, found through cmeel.pth)
        # not importable right after the first install, importable after a second, no-op
        # install. Say what the interpreter saw, install again, and fail if it still fails.
        echo "setup: the import check failed; sys.path was:" >&2
        $VENV/bin/python -c 'import sys; print(*sys.path, sep="\n")' >&2
        $VENV/bin/python -m pip install --disable-pip-version-check -q -r requirements.txt
        $VENV/bin/python -c "$check"
    fi
    echo "$want" > "$STAMP"
else
    echo "setup: $VENV is up to date with requirements.txt"
fi
