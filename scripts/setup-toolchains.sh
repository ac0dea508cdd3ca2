#!/usr/bin/env bash
# Installs, when missing, every toolchain the FMU's platforms and their tests need (issue 9):
#   Debian packages (apt-get, as root; `apt-get update` once, only if something is missing)
#     gcc-mingw-w64-x86-64, binutils-mingw-w64-x86-64   win64 linker, x86_64-w64-mingw32-objdump
#     wine64                                             runs the win64 tests (/usr/lib/wine/wine64)
#     gcc-aarch64-linux-gnu, libc6-dev-arm64-cross,      aarch64 Linux linker and C library, for
#       libc6-arm64-cross, binutils-aarch64-linux-gnu    aarch64-linux (FMI 3.0)
#     qemu-user                                          runs aarch64 binaries (qemu-aarch64 -L
#                                                        /usr/aarch64-linux-gnu)
#     binutils                                           objdump -T / -p of the linux64 binary
#     libsundials-dev                                    SUNDIALS' CVode, the solver of the C
#                                                        Model Exchange importer
#                                                        examples/c/me_cvode.c (issue 16)
#   rustup targets x86_64-pc-windows-gnu, aarch64-unknown-linux-gnu
#   zig and cargo-zigbuild (PyPI: ziglang, cargo-zigbuild, pinned in requirements.txt) in .venv,
#     through scripts/setup.sh: they link the linux binaries against glibc 2.17
#     (target x86_64-unknown-linux-gnu.2.17), the manylinux2014 floor.
# Idempotent: a second run only checks (a second or so). The linkers are named in
# .cargo/config.toml. Exits non-zero, naming what is missing, when it cannot install (not root,
# no apt-get, no rustup).
set -euo pipefail
cd "$(dirname "$0")/.."

# checked with dpkg-query, which needs no network
PACKAGES=(
    gcc-mingw-w64-x86-64
    binutils-mingw-w64-x86-64
    wine64
    qemu-user
    gcc-aarch64-linux-gnu
    libc6-arm64-cross
    libc6-dev-arm64-cross
    binutils-aarch64-linux-gnu
    binutils
    libsundials-dev
)
RUST_TARGETS=(x86_64-pc-windows-gnu aarch64-unknown-linux-gnu)

installed() { [[ $(dpkg-query -W -f='${db:Status-Status}' "$1" 2>/dev/null) == installed ]]; }

missing=()
if command -v dpkg-query >/dev/null; then
    for p in "${PACKAGES[@]}"; do
        installed "$p" || missing+=("$p")
    done
else
    echo "setup-toolchains: no dpkg-query (not Debian): install ${PACKAGES[*]} by hand" >&2
    exit 1
fi
if ((${#missing[@]})); then
    if [[ $(id -u) != 0 ]] || ! command -v apt-get >/dev/null; then
        echo "setup-toolchains: missing Debian packages ${missing[*]}; run as root with apt-get" >&2
        exit 1
    fi
    echo "setup-toolchains: installing ${missing[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
fi
echo "setup-toolchains: Debian packages present: ${PACKAGES[*]}"

if ! command -v rustup >/dev/null; then
    echo "setup-toolchains: no rustup: cannot add the Rust targets ${RUST_TARGETS[*]}" >&2
    exit 1
fi
have=$(rustup target list --installed)
for t in "${RUST_TARGETS[@]}"; do
    if ! grep -qx "$t" <<<"$have"; then
        echo "setup-toolchains: rustup target add $t"
        rustup target add "$t"
    fi
done
echo "setup-toolchains: Rust targets present: ${RUST_TARGETS[*]}"

# zig and cargo-zigbuild come with the project's venv (requirements.txt)
./scripts/setup.sh >/dev/null
for tool in .venv/bin/cargo-zigbuild .venv/bin/python-zig; do
    [[ -x $tool ]] || {
        echo "setup-toolchains: $tool missing after scripts/setup.sh" >&2
        exit 1
    }
done
echo "setup-toolchains: $(.venv/bin/cargo-zigbuild --version), zig $(.venv/bin/python-zig version)"
