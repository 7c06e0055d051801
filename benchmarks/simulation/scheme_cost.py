#!/usr/bin/env python3
"""Cost of a strain unit by integration scheme, from one steady state.

    benchmarks/simulation/scheme_cost.py LUBDYN_SHEAR CHECKPOINT --mu MU [--strain S]
        [--runs euler:5e-4,implicit:5e-4,implicit:2e-3] [--kn KN] [--out DIR]

Runs `lubdyn-shear --checkpoint CHECKPOINT` for S strain units (default 0.2) with each
integrator:d_max pair, one after another on one thread, and prints steps per strain, ms per
step and wall seconds per strain for each. Start from a steady state (a long run's
checkpoint.lubdyn): the step count at the start of a run is not that of steady state.
"""
import argparse
import os
import sys
import tempfile

from shear_runs import run_from_checkpoint


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("shear", help="path to lubdyn-shear")
    ap.add_argument("checkpoint", help="steady-state checkpoint.lubdyn to start from")
    ap.add_argument("--mu", type=float, required=True, help="friction coefficient of the run that wrote it")
    ap.add_argument("--kn", type=float, default=1e5, help="normal stiffness, units k0 (default 1e5)")
    ap.add_argument("--strain", type=float, default=0.2, help="strain per run (default 0.2)")
    ap.add_argument("--runs", default="euler:5e-4,implicit:5e-4,implicit:2e-3",
                    help="comma-separated integrator:dmax pairs")
    ap.add_argument("--out", default=None, help="folder for the runs' output (default: a temporary one)")
    args = ap.parse_args()
    if args.strain <= 0:
        sys.exit(f"scheme_cost: --strain {args.strain} must be > 0")
    runs = []
    for item in args.runs.split(","):
        try:
            integrator, dmax = item.split(":")
            runs.append((integrator, float(dmax)))
        except ValueError:
            sys.exit(f"scheme_cost: --runs item '{item}' is not integrator:dmax")
    out = args.out or tempfile.mkdtemp(prefix="scheme-cost-")
    print(f"{'integrator':<10} {'d_max':>8} {'steps/strain':>13} {'ms/step':>8} {'wall s/strain':>14} {'max overlap':>12}")
    for integrator, dmax in runs:
        folder = os.path.join(out, f"{integrator}_{dmax:g}")
        # --force: the k_n study starts every stiffness from the same (softer) steady state.
        s = run_from_checkpoint(args.shear, args.checkpoint, args.strain, args.strain / 4,
                                ["--force", "--mu", str(args.mu), "--kn", str(args.kn), "--integrator", integrator,
                                 "--dmax", str(dmax)], folder)
        with open(os.path.join(folder, "rheology.csv")) as f:
            rows = [line.strip().split(",") for line in f]
        overlap = max(float(r[rows[0].index("max_overlap")]) for r in rows[1:])
        steps, wall = s["steps"], s["wall_time_s"]
        print(f"{integrator:<10} {dmax:>8.2g} {steps / args.strain:>13.0f} {1e3 * wall / steps:>8.2f} "
              f"{wall / args.strain:>14.1f} {overlap:>12.3g}", flush=True)


if __name__ == "__main__":
    main()
