#!/usr/bin/env bash
# Learning benchmark, pamkit and PyMC side by side on the same trial log and machine, in one run.
# Usage: bench/learn_vs_pymc.sh [CSV] [PYTHON]   (default: data/walker_train.csv, .venv-peers/bin/python)
set -euo pipefail
cd "$(dirname "$0")/.."
csv=${1:-data/walker_train.csv}
py=${2:-.venv-peers/bin/python}
cargo build --release -q
tmp=$(mktemp -d)
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "commit: $(git rev-parse --short HEAD)"
for run in 1 2 3; do
  echo "--- run $run"
  ./target/release/pamkit learn --object objects/walker.yaml --data "$csv" --out "$tmp/shipped" > /dev/null
  echo "pamkit, objects/walker.yaml (wheel angle fixed, wraps repaired, 1 Hz low-pass, its learning.decimate 2): $(tr -d '\n ' < "$tmp/shipped/report.json")"
  ./target/release/pamkit learn --object objects/walker.yaml --data "$csv" --decimate 1 --out "$tmp/every" > /dev/null
  echo "pamkit, objects/walker.yaml with --decimate 1 (every row, as PyMC): $(tr -d '\n ' < "$tmp/every/report.json")"
  ./target/release/pamkit learn --object bench/peers/walker_peer.yaml --data "$csv" --lowpass-hz 0 --raw-headings --init prior --out "$tmp/peer" > /dev/null 2>&1
  echo "pamkit, the peer's model (bench/peers/walker_peer.yaml, raw headings, no filter, PyMC-style init): $(tr -d '\n ' < "$tmp/peer/report.json")"
done
grep -E "^  (mean|sd):" -B1 "$tmp/peer/posterior.yaml" | grep -E "name|mean:" | paste - - | tr -s ' ' > "$tmp/peer_means.txt" || true
echo "pamkit peer-model posterior means:"; grep -A1 -E "^- name:" "$tmp/peer/posterior.yaml" | grep -E "name|mean" | paste - - | tr -s ' '
echo "--- PyMC (same file, 4 chains x (1000 + 5000), 2 cores)"
"$py" bench/peers/pymc_walker.py "$csv" --draws 5000 --tune 1000 --chains 4 --cores 2 2>/dev/null | tail -1
