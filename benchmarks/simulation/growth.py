#!/usr/bin/python3
"""How the cost of a step grows with N: runs bench_simulation's BM_Growth cases (the default
scene, squeeze + tangential lubrication, Euler, d_max 5e-4, phi 0.56, from a generated
configuration after 20 warm-up steps) with the reused factor (--solver reuse, N up to 16 000)
or conjugate gradients with block Jacobi and no factor (--solver cg, N up to 64 000), or with
PETSc's BoomerAMG (--solver amg, one thread, builds with PETSc), each in a
process of its own so that its peak memory is its own, then fits ms/step = c N^p by least
squares in log-log and prints p.

    benchmarks/simulation/growth.py build/test/benchmarks/bench_simulation [--solver reuse|cg] \
        [--n 1000,2000,4000,8000,16000] [--mu 0,1] [--threads 1,2] [--csv growth.csv]

Two threads run only for N >= 4000 (the target of the cost-per-step work). Each case measures
80 steps after the warm-up. Prints one row per case (ms/step, steps/s, strain/h, how many times
the reused factor was refactorized in those steps, or conjugate gradients fell back to one,
iterations per step, factor size, peak memory) and, per friction
coefficient, the exponent between the smallest and largest N and the two-thread speed-up.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time


CASES = {"reuse": (1000, 2000, 4000, 8000, 16000), "cg": (1000, 2000, 4000, 8000, 16000, 32000, 64000),
         "amg": (1000, 4000, 16000, 64000)}


def run_case(bench, contact, solver, n, threads):
    name = f"^BM_Growth<{contact}, {solver.capitalize()}>/{n}/56/{threads}/"
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), OPENBLAS_NUM_THREADS=str(threads))
    start = time.monotonic()
    proc = subprocess.Popen([bench, f"--benchmark_filter={name}", "--benchmark_format=json"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, text=True)
    out, err = proc.communicate()
    if proc.returncode != 0:
        sys.exit(f"growth.py: {name} failed ({proc.returncode}):\n{err}")
    runs = json.loads(out)["benchmarks"]
    if not runs:
        sys.exit(f"growth.py: no benchmark matches {name}")
    r = runs[0]
    return {"mu": 1 if contact == "Coulomb" else 0, "n": n, "threads": threads,
            "ms_per_step": r["real_time"], "steps_per_s": r["steps/s"], "strain_per_h": r["strain/h"],
            "refactorizations": r["refactorizations"], "iterations_per_step": r["iterations/step"],
            "factor_MB": r["factor_MB"], "peak_MB": r["peak_MB"],
            "wall_s": time.monotonic() - start}


def fit_exponent(rows):
    """Least-squares slope of log(ms/step) against log N."""
    xs = [math.log(r["n"]) for r in rows]
    ys = [math.log(r["ms_per_step"]) for r in rows]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bench", help="path to bench_simulation")
    ap.add_argument("--solver", default="reuse", choices=sorted(CASES), help="the solver policy (default reuse)")
    ap.add_argument("--n", default="1000,2000,4000,8000,16000",
                    help="particle numbers (1000, 2000, 4000, 8000, 16000; cg also 32000, 64000)")
    ap.add_argument("--mu", default="0,1", help="friction coefficients (0: frictionless, 1: Coulomb)")
    ap.add_argument("--threads", default="1,2", help="thread counts; two threads only for N >= 4000")
    ap.add_argument("--csv", help="also write the rows to this CSV file")
    a = ap.parse_args()
    ns = [int(v) for v in a.n.split(",")]
    mus = [int(float(v)) for v in a.mu.split(",")]
    threads = [int(v) for v in a.threads.split(",")]
    for n in ns:
        if n not in CASES[a.solver]:
            sys.exit(f"growth.py: --n {n} is not a BM_Growth case of --solver {a.solver} {CASES[a.solver]}")
    for mu in mus:
        if mu not in (0, 1):
            sys.exit(f"growth.py: --mu {mu} is not 0 or 1")
    rows = []
    print(f"{'mu':>3} {'N':>6} {'threads':>7} {'ms/step':>10} {'steps/s':>9} {'strain/h':>9} {'refactor':>8} "
          f"{'iter/step':>9} {'factor MB':>10} {'peak MB':>8}")
    for mu in mus:
        for n in ns:
            for t in threads:
                if t > 1 and n < 4000:
                    continue
                r = run_case(a.bench, "Coulomb" if mu else "Frictionless", a.solver, n, t)
                rows.append(r)
                print(f"{mu:>3} {n:>6} {t:>7} {r['ms_per_step']:>10.1f} {r['steps_per_s']:>9.2f} {r['strain_per_h']:>9.3f} "
                      f"{r['refactorizations']:>8.0f} {r['iterations_per_step']:>9.1f} {r['factor_MB']:>10.1f} "
                      f"{r['peak_MB']:>8.0f}", flush=True)
    for mu in mus:
        one = [r for r in rows if r["mu"] == mu and r["threads"] == 1]
        if len(one) >= 2:
            p = fit_exponent(one)
            print(f"mu = {mu}: ms/step ~ N^{p:.2f} from N = {one[0]['n']} to {one[-1]['n']} (one thread, least squares in log-log)")
        for r in rows:
            if r["mu"] == mu and r["threads"] > 1:
                base = next((b for b in one if b["n"] == r["n"]), None)
                if base:
                    print(f"mu = {mu}, N = {r['n']}: {r['threads']} threads {base['ms_per_step'] / r['ms_per_step']:.2f}x one thread")
    if a.csv:
        with open(a.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)


if __name__ == "__main__":
    main()
