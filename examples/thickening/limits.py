#!/usr/bin/python3
"""The limits of critical-load friction against the rate-independent runs, over seeds
(docs/thickening.md, "Results"):

  examples/thickening/limits.py PHI LIMITS_DIR SWEEP_ROOT

LIMITS_DIR holds the runs of examples/thickening/limits.sh (mu0-phiPHI-sSEED, mu1-phiPHI-sSEED);
SWEEP_ROOT the tasks of flow_curve.toml (the stress-controlled runs at 0.01 and 100 F_CL/a^2).
For eta_r, N1, Pi and N1/sigma: the mean over seeds of each run's steady-state mean, its
standard error (the larger of the spread over seeds and the combined blocking errors), and the
distance of each pair in combined standard errors; for the stress-controlled runs also eta_r
from their clocks, the imposed stress over the time-averaged rate (scripts/flow-curves' estimate,
which rows taken at a held rate do not bias).
"""
import glob
import importlib.machinery
import importlib.util
import json
import math
import os
import sys


def flow_curves():
    """scripts/flow-curves as a module, for its time_viscosity and standard_errors."""
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "flow-curves")
    loader = importlib.machinery.SourceFileLoader("flow_curves", path)
    module = importlib.util.module_from_spec(importlib.util.spec_from_loader("flow_curves", loader))
    loader.exec_module(module)
    return module

QUANTITIES = ("eta_r", "N1", "pressure", "N1_over_sigma")


def ensemble(pattern):
    runs = [json.load(open(f)) for f in sorted(glob.glob(os.path.join(pattern, "summary.json")))]
    runs = [r for r in runs if r["status"] == "completed"]
    out = {}
    for q in QUANTITIES:
        v = [r["means"][q]["mean"] for r in runs]
        b = [r["means"][q]["error"] or 0.0 for r in runs]
        n = len(v)
        mean = sum(v) / n if n else math.nan
        spread = math.sqrt(sum((x - mean) ** 2 for x in v) / (n - 1) / n) if n > 1 else math.nan
        blocking = math.sqrt(sum(x * x for x in b)) / n if n else math.nan
        out[q] = (mean, max(spread, blocking))
    return out, len(runs)


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    phi, limits, root = sys.argv[1:]
    clock = flow_curves()
    pairs = ((f"mu0-phi{phi}-s*", f"phi{phi}_mu1_kn100000_stress0.01_seed*", "sigma = 1e-2 against mu = 0"),
             (f"mu1-phi{phi}-s*", f"phi{phi}_mu1_kn100000_stress100_seed*", "sigma = 1e2 against mu = 1"))
    for rate_independent, stress, what in pairs:
        a, na = ensemble(os.path.join(limits, rate_independent))
        b, nb = ensemble(os.path.join(root, stress))
        print(f"{what} (phi {phi}; {na} and {nb} seeds)")
        for q in QUANTITIES:
            (ma, ea), (mb, eb) = a[q], b[q]
            print(f"  {q:>14}: {ma:10.4g} ± {ea:<8.2g} {mb:10.4g} ± {eb:<8.2g} {clock.standard_errors(mb - ma, ea, eb):+.2f}")
        sigma = stress.split("_stress")[1].split("_")[0]
        mb, eb, n = (float(x) for x in clock.time_viscosity(root, {"phi": phi, "stress": sigma, "window_from": "1"}))
        ma, ea = a["eta_r"]
        print(f"  {'eta_r (clock)':>14}: {ma:10.4g} ± {ea:<8.2g} {mb:10.4g} ± {eb:<8.2g} {clock.standard_errors(mb - ma, ea, eb):+.2f}"
              f"  ({n:.0f} seeds)")


if __name__ == "__main__":
    main()
