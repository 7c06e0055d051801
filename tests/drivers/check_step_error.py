#!/usr/bin/python3
"""ctest: lubdyn-step-error on a tiny scene, where the step error is known to fall with the step.

    check_step_error.py SHEAR TOOL WORK

Two starting states (short frictionless runs of N = 20 at phi = 0.12 with lubrication in range
throughout, xi_max = 1, so the window is smooth), Euler at fixed steps 2e-3 and 1e-3 against
Euler at 1.25e-4 (direct solver) over a window of 0.02 strain: every observable has a row with finite values,
the rms deviation halves (first order: ratio 1.6-2.4) when the step halves, a run asked for
again is reused rather than run twice, and a bad window is refused by name.
"""
import csv
import glob
import math
import os
import shutil
import subprocess
import sys


def fail(msg):
    sys.exit(f"check_step_error: {msg}")


def main():
    shear, tool, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    for seed in (1, 2):
        subprocess.run([shear, "--n", "20", "--phi", "0.12", "--mu", "0", "--max-gap", "1", "--seed", str(seed),
                        "--strain", "0.05", "--quiet", "--out", os.path.join(work, f"start{seed}")],
                       check=True, stdout=subprocess.DEVNULL)
    cmd = [tool, "--shear", shear, "--starts", os.path.join(work, "start*", "checkpoint.lubdyn"),
           "--reference", "euler --dt 1.25e-4", "--scheme", "euler --dt 2e-3", "--scheme", "euler --dt 1e-3",
           "--shear-args", "--mu 0 --max-gap 1 --solver direct", "--window", "0.02", "--every", "0.002", "--out", os.path.join(work, "out")]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"{' '.join(cmd)} exited with {r.returncode}: {r.stderr}")
    print(r.stdout)
    with open(os.path.join(work, "out", "step_error.csv")) as f:
        rows = list(csv.DictReader(f))
    rms = {(row["scheme"], row["observable"]): float(row["rms"]) for row in rows}
    if len(rows) != 2 * 7:
        fail(f"expected 14 rows (2 schemes x 7 observables), found {len(rows)}")
    for row in rows:
        for col in ("bias", "bias_error", "rms", "steps_per_strain"):
            if not math.isfinite(float(row[col])):
                fail(f"non-finite {col} in {row}")
    for q in ("eta_r", "pressure"):
        ratio = rms[("euler --dt 2e-3", q)] / rms[("euler --dt 1e-3", q)]
        print(f"check_step_error: {q}: rms ratio per halving {ratio:.3f}")
        if not 1.6 < ratio < 2.4:
            fail(f"{q}: the rms deviation should halve with the step (first order), ratio {ratio}")
    # Runs already there are reused: the second call rewrites no run's files.
    summaries = sorted(glob.glob(os.path.join(work, "out", "*", "start*", "summary.json")))
    before = [os.stat(p).st_mtime_ns for p in summaries]
    again = subprocess.run(cmd, capture_output=True, text=True)
    if again.returncode != 0:
        fail(f"second call failed: {again.stderr}")
    if len(summaries) != 6 or [os.stat(p).st_mtime_ns for p in summaries] != before:
        fail(f"the second call ran again what was there ({len(summaries)} runs)")
    bad = subprocess.run(cmd[:-4] + ["--window", "0", "--out", os.path.join(work, "bad")], capture_output=True, text=True)
    if bad.returncode == 0 or "--window" not in bad.stderr:
        fail(f"a zero window was not refused by name: {bad.returncode} {bad.stderr}")
    print("check_step_error: ok")


if __name__ == "__main__":
    main()
