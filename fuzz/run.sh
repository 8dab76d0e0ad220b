#!/usr/bin/env bash
# Fuzzes targets one after another: run.sh SECONDS RUNS [TARGET...] (default: every target
# built). Each stops after RUNS executions or SECONDS, whichever comes first, starting from
# the seeds plus what earlier runs kept in <work>/corpus/TARGET (<work>: $VVIS_FUZZ_WORK,
# default the build folder). Crashes, leaks, timeouts and out-of-memory inputs go to
# <work>/findings/TARGET/; the script fails if any target
# found one. One line per target: executions, seconds, corpus size, findings.
set -uo pipefail
cd "$(dirname "$0")/.."
BUILD="${VVIS_FUZZ_BUILD_DIR:-build-fuzz}"
WORK="${VVIS_FUZZ_WORK:-$BUILD}"
SECONDS_EACH="$1"
RUNS="$2"
shift 2
TARGETS=("$@")
if [ ${#TARGETS[@]} -eq 0 ]; then read -r -a TARGETS <<<"$(tr ';' ' ' <"$BUILD/targets.txt")"; fi

failed=0
for t in "${TARGETS[@]}"; do
    corpus="$WORK/corpus/$t"
    findings="$WORK/findings/$t"
    mkdir -p "$corpus" "$findings"
    if [ -d "$BUILD/seeds/$t" ]; then cp -n "$BUILD/seeds/$t"/* "$corpus"/ 2>/dev/null || true; fi
    max_len=65536
    [ "$t" = dicom ] && max_len=262144
    log="$WORK/findings/$t.log"
    # detect_leaks stays on; -rss_limit_mb and -malloc_limit_mb make a header that makes
    # the reader allocate more than 1 GiB a finding.
    start=$(date +%s.%N)
    "$BUILD/fuzz_$t" "$corpus" -runs="$RUNS" -max_total_time="$SECONDS_EACH" -timeout=10 \
        -rss_limit_mb=2048 -malloc_limit_mb=1024 -max_len="$max_len" -print_final_stats=1 \
        -artifact_prefix="$findings/" >"$log" 2>&1
    rc=$?
    end=$(date +%s.%N)
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || true)
    [ -z "$execs" ] && execs=$(grep -o '^#[0-9]*' "$log" | tail -1 | tr -d '#')
    n_findings=$(find "$findings" -type f | wc -l)
    printf '%-10s %10s execs %7.1f s  corpus %5d  findings %d  (rc %d)\n' "$t" "${execs:-?}" \
        "$(awk "BEGIN{print $end - $start}")" "$(ls "$corpus" | wc -l)" "$n_findings" "$rc"
    if [ "$rc" -ne 0 ] || [ "$n_findings" -ne 0 ]; then
        failed=1
        grep -m1 -A25 -E 'ERROR: |finding:|runtime error' "$log" || tail -30 "$log"
    fi
done
exit $failed
