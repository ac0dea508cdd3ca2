#!/usr/bin/env bash
# Model Exchange against Co-Simulation on the paper's rig, without an interpreter in between
# (issue 16 item 6): builds examples/c/me_cvode.c (SUNDIALS CVode from libsundials-dev, installed
# by scripts/setup-toolchains.sh), unpacks fmu/sstruct.fmu (packaged by scripts/demo.sh or
# `cargo run --release --bin sstruct-fmu`) and runs its benchmark: the located CS run against
# CVode on the ME interface, interleaved, min wall time of R runs (default 7), with each run's
# largest y_tip error against the located CS run at h_int = 1e-6 s. Not a test: it prints numbers.
# Usage: scripts/bench_me_cvode.sh [R]
set -euo pipefail
cd "$(dirname "$0")/.."
FMU=fmu/sstruct.fmu
[[ -f $FMU ]] || { echo "no $FMU: run scripts/demo.sh or cargo run --release --bin sstruct-fmu" >&2; exit 1; }
OUT=out/bench/me_cvode
rm -rf "$OUT" && mkdir -p "$OUT/fmu"
.venv/bin/python -m zipfile -e "$FMU" "$OUT/fmu"
gcc -std=c11 -pedantic -Wall -Wextra -Werror -O2 -Iexamples/c/fmi2 examples/c/me_cvode.c \
    -o "$OUT/me_cvode" -lsundials_cvode -lsundials_nvecserial -lsundials_sunmatrixdense -ldl -lm
"$OUT/me_cvode" "$OUT/fmu" --bench "${1:-7}"
