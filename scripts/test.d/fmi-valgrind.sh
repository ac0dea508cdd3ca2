#!/usr/bin/env bash
# valgrind memcheck over the FMI boundary: every tests/fmi_*.rs binary (release build, as the
# main test stage) runs under memcheck; any invalid read/write, use of uninitialised memory or
# definite leak fails it. Prints "fmi-valgrind: N passed, M failed" (one per test binary).
set -uo pipefail
cd "$(dirname "$0")/../.."
if ! command -v valgrind >/dev/null; then
    echo "fmi-valgrind: valgrind is not installed"
    echo "fmi-valgrind: 0 passed, 1 failed"
    exit 1
fi
mapfile -t exes < <(cargo test --release --no-run --message-format=json 2>/dev/null |
    python3 -c '
import json, sys
for line in sys.stdin:
    try:
        m = json.loads(line)
    except ValueError:
        continue
    if m.get("reason") == "compiler-artifact" and m.get("executable") and m["target"]["name"].startswith("fmi_"):
        print(m["executable"])
')
passed=0
failed=0
if [[ ${#exes[@]} == 0 ]]; then
    echo "fmi-valgrind: no fmi_* test binaries found"
    failed=1
fi
for exe in "${exes[@]}"; do
    name=$(basename "$exe")
    # the test threads' own std::thread handles are reported as "possibly lost": harness, not FMU
    if valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite \
        "$exe" --test-threads=1 -q >"out/test/valgrind-$name.log" 2>&1; then
        echo "ok   $name"
        passed=$((passed + 1))
    else
        echo "FAIL $name (out/test/valgrind-$name.log):"
        grep -E '==[0-9]+==' "out/test/valgrind-$name.log" | head -20
        failed=$((failed + 1))
    fi
done
echo "fmi-valgrind: $passed passed, $failed failed"
[[ $failed == 0 ]]
