#!/usr/bin/env bash
# The main job: builds the FMU and reproduces the paper through it, the way a user would —
# FMPy on the zipped fmu/sstruct.fmu — writing a CSV and a PNG per scenario into out/ and
# printing a summary table.
#   scripts/setup.sh                              Python venv with pinned FMPy, numpy, matplotlib
#   scripts/setup-toolchains.sh                   MinGW-w64, zig, ... for the FMU's platforms
#   cargo build --release                         the library (the FMU's binary)
#   cargo run --release --bin sstruct-fmu         packages fmu/sstruct.fmu (N = 6)
#   ... sstruct-fmu --fmi 3                       packages fmu/sstruct-fmi3.fmu (FMI 3.0, N chosen
#                                                 by the importer; x86_64/aarch64 Linux, Windows)
#   demo/paper.py --fmu fmu/sstruct.fmu --out out Figs. 8, 10, 11, Section 2.1, co-simulation
#   python -m sstruct_study study ...            a short collision study (docs/collision.md): a few
#                                                body regions, coarse speeds, S-structure vs rigid
#                                                link on a Dask LocalCluster; CSV + PNG in out/study
#   python -m sstruct_study study --robot ...    the robot in the loop (issue 18): hand and chest,
#                                                transient and clamped, three designs
# Extra arguments go to demo/paper.py (e.g. --out DIR, --quick).
set -euo pipefail
cd "$(dirname "$0")/.."
export MPLBACKEND=Agg
step() { printf '\n==> %s\n' "$1"; }

step "Python environment (.venv)"
./scripts/setup.sh
step "toolchains (scripts/setup-toolchains.sh)"
./scripts/setup-toolchains.sh
step "cargo build --release"
cargo build --release
step "packaging fmu/sstruct.fmu"
cargo run --release --bin sstruct-fmu
[[ -f fmu/sstruct.fmu ]] || { echo "the packager wrote no fmu/sstruct.fmu" >&2; exit 1; }
step "packaging fmu/sstruct-fmi3.fmu (FMI 3.0)"
cargo run --release --bin sstruct-fmu -- --fmi 3
[[ -f fmu/sstruct-fmi3.fmu ]] || { echo "the packager wrote no fmu/sstruct-fmi3.fmu" >&2; exit 1; }
step "the paper through FMPy (demo/paper.py)"
.venv/bin/python demo/paper.py --fmu fmu/sstruct.fmu --out out "$@"
step "the Fig. 10 rig in both kinematics (demo/exact.py; out/fig10_exact.png)"
.venv/bin/python demo/exact.py --fmu fmu/sstruct.fmu --out out
step "a short collision study (python -m sstruct_study; out/study)"
.venv/bin/python -m sstruct_study study --fmu fmu/sstruct.fmu --out out/study \
    --regions hand,upper_arm,chest,face --v-range 0.5,8 --n-speeds 6 --rtol 0.05
step "a short robot study: the robot in the loop (python -m sstruct_study study --robot; out/study)"
.venv/bin/python -m sstruct_study study --robot --fmu fmu/sstruct.fmu --out out/study \
    --regions hand,chest --contact both --rtol 0.05 --react-curve none
