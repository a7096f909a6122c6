#!/usr/bin/env python3
"""Cross-check `pamkit miqp solve` against Gurobi on a folder of MPS files (run by hand, not by CI).

    pip install gurobipy            # its size-limited license allows 200 variables with quadratic terms
    cargo build --release
    target/release/pamkit miqp gen-mpc --count 30 --horizon 7  --seed 0    --out /tmp/mpc
    target/release/pamkit miqp gen-mpc --count 30 --horizon 10 --seed 1000 --out /tmp/mpc
    python3 bench/gurobi_check.py /tmp/mpc --time-limit 30

For every file it solves the model with gurobipy (MIPGap 1e-6, MIPGapAbs 1e-8, IntFeasTol and
FeasibilityTol 1e-9, one thread: the engine is single-threaded) and with `pamkit miqp solve FILE --json`, compares the status and, when
both are optimal, the objective (relative 1e-6, i.e. |a - b| <= 1e-6 max(1, |b|)), and prints
Gurobi's Runtime against pamkit's time_s: per file, then the medians and their ratio. Exit code 1
if any file disagrees.
"""

import argparse
import glob
import json
import os
import statistics
import subprocess
import sys

import gurobipy as gp
from gurobipy import GRB

STATUS = {
    GRB.OPTIMAL: "optimal",
    GRB.INFEASIBLE: "infeasible",
    GRB.INF_OR_UNBD: "infeasible",
    GRB.UNBOUNDED: "unbounded",
    GRB.TIME_LIMIT: "time_limit",
    GRB.NODE_LIMIT: "node_limit",
    GRB.NUMERIC: "numerical_failure",
}


def gurobi_solve(path, time_limit, threads):
    env = gp.Env(empty=True)
    env.setParam("OutputFlag", 0)
    env.start()
    m = gp.read(path, env=env)
    m.Params.MIPGap = 1e-6
    m.Params.MIPGapAbs = 1e-8
    # Gurobi's default IntFeasTol (1e-5) lets a binary sit at 1e-5, which a big-M row turns into
    # slack worth more than the 1e-6 objective tolerance (seen on mpc_h7_s28); pamkit's binaries are
    # exactly 0 or 1 with rows met to ~1e-9, so Gurobi runs at matching tolerances.
    m.Params.IntFeasTol = 1e-9
    m.Params.FeasibilityTol = 1e-9
    m.Params.TimeLimit = time_limit
    m.Params.Threads = threads
    m.optimize()
    status = STATUS.get(m.Status, f"gurobi_status_{m.Status}")
    obj = m.ObjVal if m.SolCount > 0 else None
    out = {"status": status, "objective": obj, "time_s": m.Runtime, "nodes": m.NodeCount,
           "vars": m.NumVars, "bins": m.NumBinVars}
    m.dispose()
    env.dispose()
    return out


def pamkit_solve(pamkit, path, time_limit):
    res = subprocess.run([pamkit, "miqp", "solve", path, "--json", "--time-limit", str(time_limit)],
                         capture_output=True, text=True, check=False)
    if res.returncode != 0:
        return {"status": "error: " + res.stderr.strip(), "objective": None, "time_s": float("nan"),
                "nodes": 0}
    lines = [ln for ln in res.stdout.splitlines() if ln.strip()]
    if len(lines) != 1:
        return {"status": "error: expected one JSON line", "objective": None,
                "time_s": float("nan"), "nodes": 0}
    return json.loads(lines[0])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder")
    ap.add_argument("--pamkit", default=os.path.join(os.path.dirname(__file__), "..", "target",
                                                     "release", "pamkit"))
    ap.add_argument("--time-limit", type=float, default=30.0)
    ap.add_argument("--threads", type=int, default=1, help="Gurobi threads (default 1)")
    ap.add_argument("--rel-tol", type=float, default=1e-6)
    args = ap.parse_args()

    files = sorted(glob.glob(os.path.join(args.folder, "*.mps")))
    if not files:
        sys.exit(f"no .mps files in {args.folder}")
    agree = 0
    t_pam, t_gur = [], []
    print(f"{'file':<22} {'vars':>4} {'bins':>4} {'gurobi':>10} {'pamkit':>10} "
          f"{'obj gurobi':>16} {'obj pamkit':>16} {'t_gur ms':>9} {'t_pam ms':>9} "
          f"{'n_gur':>6} {'n_pam':>6} ok")
    for f in files:
        g = gurobi_solve(f, args.time_limit, args.threads)
        p = pamkit_solve(args.pamkit, f, args.time_limit)
        ok = g["status"] == p["status"]
        if ok and g["status"] == "optimal":
            a, b = p["objective"], g["objective"]
            ok = a is not None and abs(a - b) <= args.rel_tol * max(1.0, abs(b))
        agree += ok
        t_gur.append(g["time_s"])
        t_pam.append(p["time_s"])

        def fmt(v):
            return f"{v:16.9g}" if v is not None else f"{'-':>16}"

        print(f"{os.path.basename(f):<22} {g['vars']:>4} {g['bins']:>4} {g['status']:>10} "
              f"{p['status']:>10} {fmt(g['objective'])} {fmt(p['objective'])} "
              f"{1e3 * g['time_s']:9.2f} {1e3 * p['time_s']:9.2f} {int(g['nodes']):>6} "
              f"{p['nodes']:>6} {'yes' if ok else 'NO'}")
    mp, mg = statistics.median(t_pam), statistics.median(t_gur)
    ratios = sorted(pt / gt for pt, gt in zip(t_pam, t_gur) if gt > 0)
    print()
    print(f"instances: {len(files)}")
    print(f"agreement (status, objective rel {args.rel_tol:g}): {agree}/{len(files)}")
    print(f"median pamkit time: {1e3 * mp:.2f} ms")
    print(f"median Gurobi Runtime: {1e3 * mg:.2f} ms")
    print(f"ratio of medians (pamkit / Gurobi): {mp / mg:.2f}")
    if ratios:
        print(f"median per-instance ratio: {statistics.median(ratios):.2f}")
    sys.exit(0 if agree == len(files) else 1)


if __name__ == "__main__":
    main()
