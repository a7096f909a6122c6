#!/usr/bin/env bash
# The planner's MIQP time per MPC step beside a fixed reference solve, round after round (run by hand,
# not by CI). On a shared VM whose speed changes 2-3x within minutes, the ratio of the two tells a slower
# median of the code from a slower machine. Each round: the median of 30 cold `pamkit miqp solve` runs
# of one exported MPC step (the simple scene's step 12 of seed 3), one `pamkit sim` of 20 seeds (simple
# scene, `binaries`, horizon 10, `--jobs 1`), and the reference again.
# Usage: bench/planner_vs_reference.sh [ROUNDS] [MODEL]
#   MODEL: truth (default), prior, or a posterior.yaml of `pamkit learn` (BENCHMARKS.md's "posterior 1":
#   `pamkit simulate-trials --object objects/walker.yaml --truth objects/walker.truth_process.yaml
#   --trials 39 --seed 1 --out t.csv`, then `pamkit learn --object objects/walker.yaml --data t.csv
#   --lowpass-hz 0 --out post`).
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-4}
model=${2:-truth}
cargo build --release -q
bin=target/release/pamkit
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
common=(--object objects/walker.yaml --scene scenes/simple.yaml --model "$model" --truth objects/walker.truth_process.yaml)
"$bin" miqp export "${common[@]}" --step 12 --seed 3 --out "$tmp/ref.mps" > /dev/null
ref() {
    for _ in $(seq 1 30); do "$bin" miqp solve "$tmp/ref.mps" | awk '/^time/ {print $2}'; done |
        sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}'
}
echo "utc       reference before/after (ms)  sim p50 / p99 (ms)  ipm iterations  p50 / reference"
for r in $(seq 1 "$rounds"); do
    before=$(ref)
    "$bin" sim "${common[@]}" --seeds 20 --horizon 10 --strategy binaries --jobs 1 --out "$tmp/r$r" > /dev/null
    after=$(ref)
    python3 - "$tmp/r$r/report.json" "$before" "$after" <<'PY'
import json, sys, time
report, a, b = json.load(open(sys.argv[1])), float(sys.argv[2]), float(sys.argv[3])
s = report["solve_ms"]
print(f"{time.strftime('%H:%M:%S', time.gmtime())}  {a:.3f} / {b:.3f}  {s['p50']:.3f} / {s['p99']:.2f}  "
      f"{report['ipm_iterations']}  {s['p50'] / ((a + b) / 2):.3f}")
PY
done
