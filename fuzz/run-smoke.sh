#!/usr/bin/env bash
# The CI fuzz smoke run: builds the targets (fuzz/build.sh), then fuzzes each for an equal
# share of VVIS_FUZZ_SMOKE_SECONDS (default 80 s of fuzzing;
# with start-up and seed loading about 100 s for the 11 targets) from the seeds, so the fuzzing
# itself stays under two minutes. Fails on any crash, sanitizer report, leak, timeout or
# oversized allocation.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="${VVIS_FUZZ_BUILD_DIR:-build-fuzz}"
fuzz/build.sh >/dev/null
read -r -a TARGETS <<<"$(tr ';' ' ' <"$BUILD/targets.txt")"
TOTAL="${VVIS_FUZZ_SMOKE_SECONDS:-80}"
EACH=$((TOTAL / ${#TARGETS[@]}))
[ "$EACH" -lt 1 ] && EACH=1
# A fresh corpus each time, apart from the long runs' one: the smoke run checks the code as
# it is, from the seeds.
export VVIS_FUZZ_WORK="$BUILD/smoke"
rm -rf "$VVIS_FUZZ_WORK"
exec fuzz/run.sh "$EACH" 100000000 "${TARGETS[@]}"
