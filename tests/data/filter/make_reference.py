#!/usr/bin/env python3
"""Reference numbers for pamkit's Butterworth design and zero-phase filter (tests/trial_logs.rs).

Run from this folder with numpy and scipy installed:  python3 make_reference.py
(the committed CSVs were made with scipy 1.17.1, numpy 2.4.6)
Writes coefficients.csv (case, kind b|a, k, value) and signals.csv (case, i, x, y), where
y = scipy.signal.filtfilt(b, a, x[, padlen]) and (b, a) = scipy.signal.butter(order, cutoff, fs=fs).
Cases are listed in cases.csv (case, order, cutoff_hz, sample_hz, padlen; padlen -1 = scipy's default).
unwrap.csv (trial, i, phi, unwrapped) holds numpy.unwrap of object_phi for the training trials whose
heading wraps (numpy.unwrap semantics of pamkit's preparation).
Python's repr of a float is its shortest round-trip form, so the CSVs hold the exact doubles.
The Rust test needs none of this: it reads the CSVs.
"""
import csv
import os

import numpy as np
from scipy import signal

HERE = os.path.dirname(os.path.abspath(__file__))
TRAIN = os.path.join(HERE, "..", "..", "..", "data", "walker_train.csv")

rng = np.random.default_rng(20261212)
cases = []

# 1. The authors' setting on a synthetic signal: steps, a slow sine and noise.
t = np.arange(100) / 10.0
x1 = np.where(t > 2.0, -12.0, 0.0) + np.where(t > 6.5, 20.0, 0.0) + 3.0 * np.sin(0.7 * t) + rng.normal(0, 2.0, t.size)
cases.append(("authors_synthetic", 6, 1.0, 10.0, -1, x1))

# 2. Another order, cut-off and rate.
x2 = rng.normal(0, 1.0, 30).cumsum()
cases.append(("order2", 2, 0.5, 7.3, -1, x2))

# 3. Trial 0 of the real training file, at the trial's median sampling rate (what pamkit's prepare does).
with open(TRAIN, newline="") as f:
    rows = [r for r in csv.DictReader(f) if r["trial"] == "0"]
time = np.array([float(r["time"]) for r in rows])
force = np.array([float(r["force"]) for r in rows])
fs3 = 1.0 / np.median(np.diff(time))
cases.append(("walker_train_trial0", 6, 1.0, fs3, -1, force))

# 4. A signal shorter than scipy's default padding, with padlen = len - 1 (what pamkit falls back to).
x4 = rng.normal(0, 1.0, 12)
cases.append(("short_padlen_len_minus_1", 6, 1.0, 10.0, len(x4) - 1, x4))

# 5. Odd order, high cut-off.
x5 = rng.normal(0, 5.0, 64)
cases.append(("order3_high_cutoff", 3, 4.0, 10.0, -1, x5))

with open(os.path.join(HERE, "cases.csv"), "w", newline="") as fc, \
        open(os.path.join(HERE, "coefficients.csv"), "w", newline="") as fk, \
        open(os.path.join(HERE, "signals.csv"), "w", newline="") as fsig:
    wc, wk, ws = csv.writer(fc, lineterminator="\n"), csv.writer(fk, lineterminator="\n"), csv.writer(fsig, lineterminator="\n")
    wc.writerow(["case", "order", "cutoff_hz", "sample_hz", "padlen"])
    wk.writerow(["case", "kind", "k", "value"])
    ws.writerow(["case", "i", "x", "y"])
    for name, order, fc_hz, fs, padlen, x in cases:
        b, a = signal.butter(order, fc_hz, fs=fs)
        y = signal.filtfilt(b, a, x) if padlen < 0 else signal.filtfilt(b, a, x, padlen=padlen)
        wc.writerow([name, order, repr(float(fc_hz)), repr(float(fs)), padlen])
        for kind, c in (("b", b), ("a", a)):
            for k, v in enumerate(c):
                wk.writerow([name, kind, k, repr(float(v))])
        for i, (xi, yi) in enumerate(zip(x, y)):
            ws.writerow([name, i, repr(float(xi)), repr(float(yi))])
print("wrote", len(cases), "cases")

# numpy.unwrap of the object heading of every training trial that wraps.
with open(TRAIN, newline="") as f:
    all_rows = list(csv.DictReader(f))
by_trial = {}
for r in all_rows:
    by_trial.setdefault(int(r["trial"]), []).append(float(r["object_phi"]))
with open(os.path.join(HERE, "unwrap.csv"), "w", newline="") as fu:
    wu = csv.writer(fu, lineterminator="\n")
    wu.writerow(["trial", "i", "phi", "unwrapped"])
    for trial, phi in by_trial.items():
        phi = np.array(phi)
        if np.any(np.abs(np.diff(phi)) > np.pi):
            for i, (a, b) in enumerate(zip(phi, np.unwrap(phi))):
                wu.writerow([trial, i, repr(float(a)), repr(float(b))])
