#!/usr/bin/env bash
# Learning on a 280,000-row simulated walker log (39 trials at 1.2 kHz, seed 1, as in the model-compiler
# issue), pamkit beside PyMC on the same file and machine. TRUTH picks the truth file: default
# objects/walker.truth_process.yaml (process noise on the velocity updates, exact poses: the learner's and
# PyMC's generative model, as in tests/coverage_sim.rs); objects/walker.truth.yaml (the model-compiler
# benchmark's) puts 0.1 mm noise on the poses, so its 1.2 kHz finite-difference velocities have noise of
# about 0.17 m/s, which neither model describes (both pile the mass at its lower bound).
# Usage: bench/learn_280k.sh [RUNS] [PYTHON]
# PyMC's settings come from PYMC_CHAINS / PYMC_TUNE / PYMC_DRAWS (default 2 / 30 / 30: at 280,000 rows
# PyMC needs about 18 minutes for those on the 2-core machine; the full 4 x (1000 + 5000) would take days);
# PYMC=0 skips it. MASS_MATRIX=dense|diag (default diag) picks pamkit's mass matrix. pamkit runs RUNS times
# (default 5) per seed with 4 x (1000 + 5000) and once with PyMC's settings.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-5}
py=${2:-.venv-peers/bin/python}
cargo build --release -q
tmp=$(mktemp -d)
csv=$tmp/walker_sim280k.csv
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "commit: $(git rev-parse --short HEAD); $(date -u)"
truth=${TRUTH:-objects/walker.truth_process.yaml}
echo "truth: $truth"
./target/release/pamkit simulate-trials --object objects/walker.yaml --truth "$truth" --trials 39 --seed 1 --out "$csv"
# the simulated log has no logging jitter: every row (--decimate 1), no force filter (1.2 kHz).
# Each run is timed as a whole command (reading the CSV, writing every output) by /usr/bin/time:
# "command: wall W s, cpu U+S s" (cpu = user + sys of all threads, less sensitive to a shared machine).
# SEEDS (default 0) lists the seeds; BASE=path/to/pamkit also runs that binary, interleaved run by run.
for seed in ${SEEDS:-0}; do
  for run in $(seq "$runs"); do
    for bin in ${BASE:-} ./target/release/pamkit; do
      /usr/bin/time -f "%e %U %S" -o "$tmp/time" "$bin" learn --object objects/walker.yaml --data "$csv" \
        --decimate 1 --lowpass-hz 0 --mass-matrix "${MASS_MATRIX:-diag}" --seed "$seed" --out "$tmp/p" > /dev/null
      read -r w u s < "$tmp/time"
      echo "$bin seed $seed run $run: command: wall $w s, cpu $(awk "BEGIN { printf \"%.2f\", $u + $s }") s; $(tr -d '\n ' < "$tmp/p/report.json")"
    done
  done
done
grep -A2 -E "^- name:" "$tmp/p/posterior.yaml" | grep -E "name|mean:" | paste - - | tr -s ' '
c=${PYMC_CHAINS:-2}; t=${PYMC_TUNE:-30}; d=${PYMC_DRAWS:-30}
./target/release/pamkit learn --object objects/walker.yaml --data "$csv" --decimate 1 --lowpass-hz 0 \
  --chains "$c" --tune "$t" --draws "$d" --out "$tmp/short" > /dev/null 2>&1
echo "pamkit with PyMC's settings ($c x ($t + $d)): $(tr -d '\n ' < "$tmp/short/report.json")"
if [ "${PYMC:-1}" != 0 ]; then
  echo "--- PyMC ($c chains x ($t + $d), 2 cores, under nice)"
  nice "$py" bench/peers/pymc_walker.py "$csv" --chains "$c" --tune "$t" --draws "$d" --cores 2 2>/dev/null | tail -1
fi
rm -rf "$tmp"
