"""Reference numbers for tests/diagnostics_arviz.rs: fixed draws and ArviZ's R-hat / ESS of them.

Run by hand (not by CI) with ArviZ installed:
    python3 tests/data/diagnostics/make_reference.py
Writes draws.csv (chain, draw, one column per variable) and reference.csv (variable, rhat, ess_bulk,
ess_tail) beside this script.
"""
import os
import numpy as np
import arviz as az

here = os.path.dirname(os.path.abspath(__file__))
rng = np.random.default_rng(20261212)
chains, draws = 4, 301  # odd length: split drops the middle draw
def ar1(rho, shift=None):
    x = np.zeros((chains, draws))
    e = rng.standard_normal((chains, draws))
    for c in range(chains):
        for i in range(1, draws):
            x[c, i] = rho * x[c, i - 1] + e[c, i]
    if shift is not None:
        x += np.asarray(shift)[:, None]
    return x
variables = {
    "iid": rng.standard_normal((chains, draws)),
    "ar09": ar1(0.9),
    "shifted": ar1(0.5, [0.0, 0.0, 0.0, 1.5]),
    "heavy": rng.standard_t(2.0, (chains, draws)),
    "ties": np.round(rng.standard_normal((chains, draws)) * 2.0),
    "antithetic": ar1(-0.6),
}
with open(os.path.join(here, "draws.csv"), "w") as f:
    f.write("chain,draw," + ",".join(variables) + "\n")
    for c in range(chains):
        for i in range(draws):
            f.write(f"{c},{i}," + ",".join(repr(float(v[c, i])) for v in variables.values()) + "\n")
with open(os.path.join(here, "reference.csv"), "w") as f:
    f.write(f"# arviz {az.__version__}\nvariable,rhat,ess_bulk,ess_tail\n")
    for name, v in variables.items():
        r = float(az.rhat(v, method="rank"))
        b = float(az.ess(v, method="bulk"))
        t = float(az.ess(v, method="tail"))
        f.write(f"{name},{r!r},{b!r},{t!r}\n")
print(open(os.path.join(here, "reference.csv")).read())
