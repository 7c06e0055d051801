#!/usr/bin/python3
"""Cost of a step from a steady state: lubdyn-shear --checkpoint with the default solver and
with --solver direct (a fresh factorization every step, the reference), one after the other on
one thread, from the same checkpoint and for the same strain, so that both take the same steps.

    benchmarks/simulation/cost_per_step.py build/test/examples/shear/lubdyn-shear STEADY.lubdyn \
        [--strain 0.02] [--runs default,direct] [--extra "--integrator implicit --dmax 2e-3"]

A run is `label` or `label:OPTIONS` (OPTIONS with `+` for spaces), e.g.
`tol1e-10:--tolerance+1e-10`; `default` adds nothing and `direct` adds `--solver direct`.
Prints steps, ms per step, steps per second, strain per hour and peak memory per run, and each
run's ms per step relative to the direct run. Outputs only at the start and the end
(`--every` = the strain), so the stress is computed there only, as in a long run.
"""
import argparse
import os
import shlex
import sys
import tempfile

from shear_runs import run_from_checkpoint


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("shear", help="path to lubdyn-shear")
    ap.add_argument("checkpoint", help="a steady state, e.g. a run's checkpoint.lubdyn")
    ap.add_argument("--strain", type=float, default=0.02, help="strain of each run (default 0.02)")
    ap.add_argument("--runs", default="default,direct", help="comma-separated runs (default: default,direct)")
    ap.add_argument("--extra", default="", help="options given to every run")
    a = ap.parse_args()
    if not os.path.isfile(a.checkpoint):
        sys.exit(f"cost_per_step.py: checkpoint {a.checkpoint} does not exist")
    if not a.strain > 0:
        sys.exit(f"cost_per_step.py: --strain {a.strain} must be > 0")
    presets = {"default": [], "direct": ["--solver", "direct"]}
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for run in a.runs.split(","):
            label, _, opts = run.partition(":")
            options = presets.get(label, []) + (opts.replace("+", " ").split() if opts else [])
            s = run_from_checkpoint(a.shear, a.checkpoint, a.strain, a.strain, shlex.split(a.extra) + options,
                                    os.path.join(tmp, label))
            steps, wall = s["steps"], s["wall_time_s"]
            rows.append({"run": label, "steps": steps, "ms": 1e3 * wall / steps, "steps_s": steps / wall,
                         "strain_h": a.strain / wall * 3600, "peak_MB": s["peak_MB"]})
            r = rows[-1]
            print(f"{label:>12} {steps:>7} steps {r['ms']:>9.2f} ms/step {r['steps_s']:>8.2f} steps/s "
                  f"{r['strain_h']:>8.3f} strain/h {r['peak_MB']:>7.0f} MB", flush=True)
    direct = next((r for r in rows if r["run"] == "direct"), None)
    if direct:
        for r in rows:
            if r is not direct:
                print(f"{r['run']}: {direct['ms'] / r['ms']:.2f}x less per step than direct "
                      f"({r['steps']} and {direct['steps']} steps)")


if __name__ == "__main__":
    main()
