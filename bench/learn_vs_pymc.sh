#!/usr/bin/env bash
# Learning benchmark, pamkit and PyMC side by side on the same trial log and machine.
# Usage: bench/learn_vs_pymc.sh [CSV] [PYTHON]   (default: data/walker_train.csv, .venv-peers/bin/python)
set -euo pipefail
cd "$(dirname "$0")/.."
csv=${1:-data/walker_train.csv}
py=${2:-.venv-peers/bin/python}
cargo build --release -q
tmp=$(mktemp -d)
# the peer's model: wheel angle free with its prior, no low-pass filter
sed 's/^  wheel_angle: .*/  wheel_angle: {mean: 0.0, sd: 0.5, bounds: [-1.5707963, 1.5707963]}/' objects/walker.yaml > "$tmp/walker_alpha_free.yaml"
cp objects/walker.urdf "$tmp/"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
for run in 1 2 3; do
  echo "--- run $run"
  ./target/release/pamkit learn --object objects/walker.yaml --data "$csv" --out "$tmp/fixed" > /dev/null
  echo "pamkit walker.yaml (alpha fixed, 1 Hz low-pass): $(cat "$tmp/fixed/report.json" | tr -d '\n ')"
  ./target/release/pamkit learn --object "$tmp/walker_alpha_free.yaml" --data "$csv" --lowpass-hz 0 --raw-headings --out "$tmp/free" > /dev/null 2>&1
  echo "pamkit, the peer's model and preparation (alpha free, no filter, raw headings): $(cat "$tmp/free/report.json" | tr -d '\n ')"
  grep -A2 -E "^- name: (mass|mu_y|wheel_angle|noise_w)" "$tmp/free/posterior.yaml" | grep -E "name|mean" | paste - - | tr -s ' ' 
done
echo "--- PyMC (same file, 4 chains x (1000 + 5000), 2 cores)"
"$py" bench/peers/pymc_walker.py "$csv" --draws 5000 --tune 1000 --chains 4 --cores 2
