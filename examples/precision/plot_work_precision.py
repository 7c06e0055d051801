#!/usr/bin/python3
"""Draws work_precision.png and .svg from a lubdyn-precision folder: error against wall time
on log-log axes, one panel per observable, one curve per integrator/solver/tolerance over d_max
(step error, solid), and the distance of the steady means from their d_max -> 0 extrapolation
(bias, dashed, with the blocking error as a dotted floor).

    plot_work_precision.py DIR
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LABELS = {"eta_r": "η_r", "N1": "N₁", "N2": "N₂", "pressure": "Π", "N1_over_sigma": "N₁/σ", "N0_over_pi": "N₀/Π"}
PANELS = [("eta_r", "eta_r"), ("N1", "N1_over_sigma"), ("N2", "N0_over_pi"), ("pressure", "pressure")]


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_work_precision.py DIR")
    folder = sys.argv[1]
    with open(os.path.join(folder, "work_precision.csv")) as f:
        rows = list(csv.DictReader(f))
    extrapolated = {(r["integrator"], r["observable"]): float(r["value"]) for r in rows if r["kind"] == "bias_extrapolated"}
    fig, axes = plt.subplots(2, 2, figsize=(10, 8))
    for ax, (step_q, bias_q) in zip(axes.flat, PANELS):
        curves = {}
        for r in rows:
            if r["kind"] == "step" and r["observable"] == step_q:
                key = (r["integrator"], r["solver"], r["tolerance"])
                curves.setdefault(key, []).append((float(r["wall_s"]), float(r["error"])))
        for (integrator, solver, tol), pts in sorted(curves.items()):
            pts = sorted(p for p in pts if p[1] > 0)
            if pts:
                label = f"{integrator} {solver}" + (f" {float(tol):g}" if tol else "") + " step"
                ax.plot(*zip(*pts), "o-", label=label)
        bias = {}
        for r in rows:
            if r["kind"] == "bias" and r["observable"] == bias_q and (r["integrator"], bias_q) in extrapolated:
                ref = extrapolated[(r["integrator"], bias_q)]
                scale = abs(ref) or 1.0
                bias.setdefault(r["integrator"], []).append(
                    (float(r["wall_s"]), abs(float(r["value"]) - ref) / scale, float(r["error"]) / scale))
        for integrator, pts in sorted(bias.items()):
            pts = sorted(p for p in pts if p[1] > 0)
            if pts:
                wall, dev, err = zip(*pts)
                line, = ax.plot(wall, dev, "s--", label=f"{integrator} bias {LABELS[bias_q]}")
                ax.plot(wall, err, ":", color=line.get_color())
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time of the run (s)")
        ax.set_ylabel("relative error")
        ax.set_title(f"{LABELS[step_q]} (step), {LABELS[bias_q]} (bias)")
        ax.grid(True, which="both", alpha=0.3)
        if ax.lines:
            ax.legend(fontsize=7)
    fig.suptitle("lubdyn-precision: error against run time")
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(folder, f"work_precision.{ext}"), dpi=120)


if __name__ == "__main__":
    main()
