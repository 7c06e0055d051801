#!/usr/bin/python3
"""ctest: lubdyn-precision through its whole grid on a tiny, smooth scene.

    check_precision.py TOOL WORK

A dilute frictionless pair-rich scene (N = 20, phi = 0.12, lubrication range xi_max = 1, so that
the window is smooth): the CSV has every row of its grid with finite values, the step error
falls as d_max falls for every integrator, at first order for Euler and faster for the
predictor-corrector, and the plots exist and are not empty.
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys


def fail(msg):
    sys.exit(f"check_precision: {msg}")


def main():
    tool, work = sys.argv[1], sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    dmaxes = [2e-3, 1e-3, 5e-4]
    integrators = ["euler", "pc", "implicit"]
    cmd = [tool, "--n", "20", "--phi", "0.12", "--mu", "0", "--max-gap", "1", "--seeds", "1,2", "--strain", "0.4",
           "--steady-from", "0.1", "--window", "0.05", "--every", "0.005", "--integrators", ",".join(integrators),
           "--dmax", ",".join(map(str, dmaxes)), "--solvers", "direct,reuse", "--tolerances", "1e-6,1e-10",
           "--out", work, "--quiet"]
    subprocess.run(cmd, check=True)
    with open(os.path.join(work, "work_precision.csv")) as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for col in ("value", "error", "wall_s", "steps"):
            if not math.isfinite(float(r[col])):
                fail(f"non-finite {col} in {r}")
    # Every grid point of every kind is there.
    step = {(r["integrator"], float(r["dmax"]), r["solver"], r["tolerance"], r["observable"]): float(r["error"])
            for r in rows if r["kind"] == "step"}
    expected = [(i, d, s, t, q) for i in integrators for d in dmaxes
                for s, t in (("direct", ""), ("reuse", "1e-06"), ("reuse", "1e-10")) for q in ("eta_r", "N1", "N2", "pressure")]
    for key in expected:
        if key not in step:
            fail(f"no step row for {key}; rows: {sorted(step)[:5]} ...")
    kinds = {r["kind"] for r in rows}
    for k in ("step", "tolerance", "bias", "bias_extrapolated", "stat_window", "stat_seeds"):
        if k not in kinds:
            fail(f"no rows of kind {k}")
    if sum(r["kind"] == "bias" for r in rows) != len(integrators) * len(dmaxes) * 4:
        fail("bias rows missing")
    # The step error falls with d_max: Euler at first order (ratio 2 per halving), the
    # predictor-corrector faster than Euler.
    for i in integrators:
        for q in ("eta_r", "pressure"):
            e = [step[(i, d, "direct", "", q)] for d in dmaxes]
            print(f"{i} {q}: step errors {e}")
            if not (e[0] > e[1] > e[2] > 0):
                fail(f"{i} {q}: step error does not fall with d_max: {e}")
            if i == "euler" and not all(1.6 < e[k] / e[k + 1] < 2.5 for k in range(2)):
                fail(f"euler {q}: not first order: {e}")
            if i == "pc" and not e[0] / e[2] > 1.5 * (step[("euler", dmaxes[0], "direct", "", q)] /
                                                  step[("euler", dmaxes[2], "direct", "", q)]):
                fail(f"pc {q}: does not converge faster than euler: {e}")
    with open(os.path.join(work, "summary.json")) as f:
        s = json.load(f)
    for q in ("eta_r", "N1"):
        if not s["time_to_reach_per_sample"][q]["wall_s_needed"] > 0:
            fail(f"no time to reach for {q}")
    for ext in ("png", "svg"):
        path = os.path.join(work, f"work_precision.{ext}")
        if not os.path.isfile(path) or os.path.getsize(path) < 1000:
            fail(f"{path} missing or empty")
    # From a steady state on disk: no warm-up, the whole strain averaged; a checkpoint per seed.
    again = work + "_checkpoint"
    shutil.rmtree(again, ignore_errors=True)
    start = os.path.join(work, "runs", "warmup_seed1", "checkpoint.lubdyn")
    base = [tool, "--mu", "0", "--max-gap", "1", "--strain", "0.1", "--window", "0.02", "--every", "0.005",
            "--integrators", "euler", "--dmax", "2e-3,1e-3", "--solvers", "direct", "--out", again, "--quiet", "--no-plot"]
    bad = subprocess.run(base + ["--seeds", "1,2", "--checkpoint", start], capture_output=True, text=True)
    if bad.returncode == 0 or "one per seed" not in bad.stderr:
        fail(f"two seeds with one checkpoint were not refused: {bad.stderr}")
    subprocess.run(base + ["--checkpoint", start], check=True)
    if os.path.exists(os.path.join(again, "runs", "warmup_seed1")):
        fail("a warm-up ran although a checkpoint was given")
    with open(os.path.join(again, "summary.json")) as f:
        s2 = json.load(f)
    if s2["scene"]["checkpoint"] != [start] or s2["scene"]["steady_from"] != 0:
        fail(f"summary does not record the checkpoint start: {s2['scene']}")
    with open(os.path.join(again, "work_precision.csv")) as f:
        bias = [r for r in csv.DictReader(f) if r["kind"] == "bias"]
    if len(bias) != 2 * 4 or not all(math.isfinite(float(r["value"])) for r in bias):
        fail(f"bias rows from the checkpoint start: {bias}")
    print(f"check_precision: {len(rows)} rows, plots written; the checkpoint start works")


if __name__ == "__main__":
    main()
