#!/usr/bin/python3
"""A small shear-thickening flow curve from Python: rate-controlled runs with critical-load
friction (F_CL = F0, the unit of force; mu = 1; k_n = 1e5 in 6 pi eta0 a gammadot,
docs/thickening.md) at a few rates, the steady viscosity of each against its shear stress, drawn
with matplotlib.

  PYTHONPATH=build/test/python examples/python/flow_curve.py            # N = 150, 4 rates, ~40 s on one core
  PYTHONPATH=build/test/python examples/python/flow_curve.py --n 60 --strain 0.1 --rates 0.03 3

Each run writes lubdyn-shear's files into OUT/rate_<rate>/; the figure is OUT/flow_curve.png.
eta_r is in eta0 gammadot, sigma_xy in F0/a^2, the rate in F0/(6 pi eta0 a^2). The error bars
are the blocking standard errors of the steady window (the second half of the strain).
"""
import argparse
import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import lubdyn  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=150, help="particles (default 150)")
    parser.add_argument("--phi", type=float, default=0.54, help="volume fraction (default 0.54)")
    parser.add_argument("--strain", type=float, default=2.0, help="strain of each run (default 2)")
    parser.add_argument("--rates", type=float, nargs="+", default=[0.003, 0.03, 0.3, 3.0],
                        help="shear rates, F0/(6 pi eta0 a^2) (default 0.003 0.03 0.3 3)")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("flow-curve-out"), help="output folder")
    args = parser.parse_args()

    points = []
    for rate in args.rates:
        def progress(run):  # after every output row
            r = run.rheology()
            print(f"\r  rate {rate:g}: strain {run.strain:.2f}  eta_r {r['eta_r']:8.2f}  "
                  f"frictional {r['frictional_fraction']:.2f}", end="", file=sys.stderr)

        run = lubdyn.ShearRun(n=args.n, phi=args.phi, mu=1.0, critical_load=1.0, rate=rate, scale_stiffness=True,
                              strain=args.strain, every=min(0.02, args.strain / 4), quiet=True,
                              out=args.out / f"rate_{rate:g}")
        run.run(callback=progress)
        print(file=sys.stderr)
        means = run.averages()
        points.append((rate, means["shear_stress"], means["eta_r"], means["frictional_fraction"]))

    print("rate        sigma_xy (F0/a^2)       eta_r                 frictional fraction")
    for rate, sigma, eta, frictional in points:
        print(f"{rate:<11g} {sigma['mean']:9.4g} ± {sigma['error']:<9.2g} {eta['mean']:9.4g} ± {eta['error']:<9.2g} "
              f"{frictional['mean']:.3f}")

    def bar(m):  # too short a window for a blocking error gives none (nan): no bar
        return m["error"] if math.isfinite(m["error"]) else 0.0

    fig, ax = plt.subplots(figsize=(4.5, 3.5))
    ax.errorbar([s["mean"] for _, s, _, _ in points], [e["mean"] for _, _, e, _ in points],
                xerr=[bar(s) for _, s, _, _ in points], yerr=[bar(e) for _, _, e, _ in points],
                marker="o", capsize=3)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\sigma_{xy}$ ($F_0/a^2$)")
    ax.set_ylabel(r"$\eta_r$")
    ax.set_title(f"N = {args.n}, $\\phi$ = {args.phi:g}, $\\mu$ = 1, $F_{{CL}}$ = $F_0$", fontsize=9)
    fig.tight_layout()
    args.out.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out / "flow_curve.png", dpi=150)
    print(f"figure: {args.out / 'flow_curve.png'}")


if __name__ == "__main__":
    main()
