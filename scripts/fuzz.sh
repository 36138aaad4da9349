#!/usr/bin/env bash
# Runs the fuzz tests (tests/fuzz/, `cargo test --release --test fuzz`)
# longer than CI does: every target's CI case count times SCALE (default
# 50: about 10 to 30 minutes on a 2-core machine, most of it in the few
# targets that start real processes), in rounds until DURATION seconds
# have passed (default: one round). Each round draws new inputs; a failure
# is written to tests/fuzz/NAME.proptest-regressions (commit it, fix the
# bug: every later run replays it first) and stops the script.
#
#   scripts/fuzz.sh [SCALE] [DURATION_S] [-- TEST_FILTER]
#   e.g. scripts/fuzz.sh 200 3600 -- scenarios
set -euo pipefail
cd "$(dirname "$0")/.."

scale="${1:-50}"
duration="${2:-0}"
shift $(( $# < 2 ? $# : 2 ))
[ "${1:-}" = "--" ] && shift

case "$scale" in ''|*[!0-9]*) echo "fuzz.sh: SCALE must be a whole number, not '$scale'" >&2; exit 2 ;; esac
case "$duration" in ''|*[!0-9]*) echo "fuzz.sh: DURATION_S must be a whole number of seconds, not '$duration'" >&2; exit 2 ;; esac

cargo build --release --workspace --all-targets
started=$(date +%s)
round=1
while :; do
    echo "fuzz.sh: round $round, SWARM_FUZZ_SCALE=$scale" >&2
    SWARM_FUZZ_SCALE="$scale" cargo test --release --test fuzz -- "$@"
    now=$(date +%s)
    if [ $((now - started)) -ge "$duration" ]; then
        break
    fi
    round=$((round + 1))
done
echo "fuzz.sh: $round round(s) in $(( $(date +%s) - started )) s, nothing found" >&2
