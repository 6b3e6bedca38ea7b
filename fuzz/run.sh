#!/usr/bin/env bash
# Runs every fuzz target (or those named) for SECONDS each (default 600) on the nightly
# toolchain, JOBS at a time (default 2), from seeds made by make_seeds.py, with the limits the
# project holds itself to: -rss_limit_mb=2048 (an allocation past the budget is a failure),
# -timeout=1 (an input slower than a second is a failure). Each target's log is in
# fuzz/logs/TARGET.log, and its last line is libFuzzer's "Done N runs in S second(s)".
# Crashes land in fuzz/artifacts/TARGET/; copy each into tests/hostile/regressions/TARGET/.
#
# Usage: fuzz/run.sh [SECONDS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")"
seconds="${1:-600}"
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
    mapfile -t targets < <(cargo +nightly fuzz list)
fi
jobs="${JOBS:-2}"
[ -d corpus ] || python3 make_seeds.py
cargo +nightly fuzz build -O
mkdir -p logs
run_one() {
    local t="$1"
    mkdir -p "corpus/$t" "artifacts/$t"
    cargo +nightly fuzz run -O "$t" "corpus/$t" -- \
        -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=1 \
        -print_final_stats=1 >"logs/$t.log" 2>&1 && echo "$t: ok" || echo "$t: FAILED (see fuzz/logs/$t.log)"
    grep -E "^Done|stat::number_of_executed_units" "logs/$t.log" | tail -2 | sed "s/^/  $t: /"
}
export -f run_one
export seconds
printf '%s\n' "${targets[@]}" | xargs -P "$jobs" -I{} bash -c 'run_one {}'
