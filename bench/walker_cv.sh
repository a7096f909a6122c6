#!/usr/bin/env bash
# Choose the learning preparation from the TRAINING trials alone: 3-fold cross-validation over the
# trials of data/walker_train.csv (trial k goes to fold k mod 3), learn on two folds, predict the third
# with feedback every 2 s, and report the mean position error pooled over the three held-out folds
# (rows weighted). The test file is never read. The authors' published parameters are scored on the same
# folds as a reference.
# Usage: bench/walker_cv.sh [OBJECT] [DECIMATE...]   (default: objects/walker.yaml, 1 2 3 4 5 6 8)
set -euo pipefail
cd "$(dirname "$0")/.."
object=${1:-objects/walker.yaml}
shift || true
ks=${*:-1 2 3 4 5 6 8}
py=${PYTHON:-.venv-peers/bin/python}
tmp=$(mktemp -d)
"$py" - "$tmp" <<'PY'
import sys, pandas as pd
tmp = sys.argv[1]
d = pd.read_csv('data/walker_train.csv', dtype=str)
trial = d.trial.astype(int)
ids = sorted(trial.unique())
for f in range(3):
    held = [t for i, t in enumerate(ids) if i % 3 == f]
    d[~trial.isin(held)].to_csv(f'{tmp}/fit{f}.csv', index=False)
    d[trial.isin(held)].to_csv(f'{tmp}/val{f}.csv', index=False)
PY
score() { # pooled feedback / open-loop mean position error over the folds' report.json files
  "$py" - "$@" <<'PY'
import sys, json
fb = ol = n = 0
for p in sys.argv[1:]:
    o = json.load(open(p))['overall']
    r = o['feedback']['rows']
    fb += o['feedback']['position']['mean'] * r
    ol += o['open_loop']['position']['mean'] * r
    n += r
print(f"feedback {fb / n:.4f} m, open loop {ol / n:.4f} m ({n} rows)")
PY
}
for f in 0 1 2; do
  ./target/release/pamkit predict --object "$object" --params objects/walker.authors.params.yaml --kinematics lumped \
    --data "$tmp/val$f.csv" --feedback-every 2 --out "$tmp/auth$f" > /dev/null
done
echo "authors' published parameters (lumped): $(score "$tmp"/auth{0,1,2}/report.json)"
for k in $ks; do
  for f in 0 1 2; do
    ./target/release/pamkit learn --object "$object" --data "$tmp/fit$f.csv" --decimate "$k" --out "$tmp/post$k.$f" > /dev/null 2>&1
    ./target/release/pamkit predict --object "$object" --posterior "$tmp/post$k.$f/posterior.yaml" \
      --data "$tmp/val$f.csv" --feedback-every 2 --out "$tmp/pred$k.$f" > /dev/null 2>&1
  done
  echo "learned, decimate $k: $(score "$tmp"/pred$k.{0,1,2}/report.json)"
done
rm -rf "$tmp"
