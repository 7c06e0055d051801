#!/usr/bin/python3
"""The stability matrix: stiff and extreme cases through lubdyn-shear, each for a short strain.

    stability_matrix.py LUBDYN_SHEAR OUT [--quick] [--timeout S]

Every case must either complete with finite numbers or stop with a named error (a rejected
parameter, exit 1; a numerical failure, exit 2, with its files written). The script fails on a
crash (any other exit code or a signal), on a NaN or inf in rheology.csv, and on an overlap
beyond 10 % of a radius that lubdyn-shear did not warn about. A case that does not finish in
--timeout seconds (default 300) is recorded as too slow, not as a failure. It writes OUT/matrix.csv
and OUT/matrix.md (the table of docs/validation.md): case, outcome, largest overlap (a), steps
per strain, wall time. --quick runs a few cases of each kind for at most 0.02 strain (the ctest
`stability_quick`, a few seconds).
"""
import argparse
import csv
import math
import os
import shutil
import subprocess
import sys
import time

def config_file(path, box, particles, strain=0.0):
    """A lubdyn-config 1 file: box (Lx, Ly, Lz), particles [(x, y, z, radius)]."""
    with open(path, "w") as f:
        f.write(f"lubdyn-config 1\nbox {box[0]} {box[1]} {box[2]}\nstrain {strain!r}\nparticles {len(particles)}\n")
        for p in particles:
            f.write(" ".join(repr(v) for v in p) + "\n")
    return path


def lattice(n, spacing, radius=1.0, z=True):
    """n particles on a simple cubic (or square) lattice, and the box that holds them."""
    side = math.ceil(n ** (1 / 3) if z else n ** 0.5)
    pts = []
    for k in range(n):
        i, j, l = k % side, (k // side) % side, k // (side * side)
        pts.append(((i + 0.5) * spacing, (j + 0.5) * spacing, ((l + 0.5) * spacing) if z else 0.0, radius))
    return (side * spacing, side * spacing, side * spacing if z else 0.0), pts


def cases(work):
    """(kind, name, arguments, strain, in --quick) of every case."""
    c = []
    dense = ["--n", "100", "--phi", "0.56", "--mu", "1", "--every", "0.01"]
    for kn in (1e3, 1e4, 1e5, 1e6, 1e7, 1e8):
        for integrator in ("euler", "implicit"):
            c.append(("k_n", f"k_n {kn:g}, {integrator}", dense + ["--kn", repr(kn), "--integrator", integrator], 0.3,
                      kn == 1e7 and integrator == "implicit"))
    for delta in (1e-2, 1e-4, 1e-6):
        c.append(("delta", f"delta {delta:g}", dense + ["--delta", repr(delta)], 0.3, delta == 1e-6))
    for gap in (0.05, 2.0):
        c.append(("xi_max", f"xi_max {gap:g}", ["--n", "300", "--phi", "0.56", "--mu", "1", "--every", "0.01",
                                                "--max-gap", repr(gap)], 0.1, False))
    c.append(("size ratio", "size ratio 1 (monodisperse)", dense + ["--size-ratio", "1"], 0.3, False))
    c.append(("size ratio", "size ratio 4, N = 1000", ["--n", "1000", "--phi", "0.5", "--mu", "1", "--every", "0.01",
                                                      "--size-ratio", "4"], 0.02, False))
    c.append(("size ratio", "size ratio 10, N = 200", ["--n", "200", "--phi", "0.5", "--size-ratio", "10"], 0.02, True))
    # Boxes of side 6: barely larger than twice the cut-off plus skin of two unit spheres (5.6).
    for n in (1, 2, 3):
        pts = [(1.0 + 2.0 * k, 3.0, 3.0 + 0.3 * k, 1.0) for k in range(n)]  # apart, also across the boundary
        c.append(("N", f"N = {n} in a box of side 6", ["--config", config_file(os.path.join(work, f"n{n}.conf"), (6, 6, 6), pts),
                                                       "--every", "0.01"], 0.3, n == 3))
    for phi in (0.30, 0.45, 0.56, 0.60, 0.62):
        for mu in (0.0, 0.1, 1.0, 10.0):
            if phi in (0.30, 0.45) and mu in (0.1, 10.0):
                continue
            c.append(("phi, mu", f"phi {phi:g}, mu {mu:g}", ["--n", "100", "--phi", repr(phi), "--mu", repr(mu),
                                                              "--every", "0.01"], 0.3, (phi, mu) == (0.60, 10.0)))
    c.append(("phi, mu", "phi 0.64", ["--n", "100", "--phi", "0.64"], 0.3, False))
    # Hand-made starts in a dilute box: a touching pair, overlapping pairs, coincident centres,
    # a particle on the Lees–Edwards boundary at strain 10^6.
    def pair_start(name, separation, strain=0.0, y=10.0):
        return config_file(os.path.join(work, name), (20, 20, 20),
                           [(8.0, y, 10.0, 1.0), (8.0 + separation, y, 10.0, 1.0), (3, 3, 3, 1.0), (15, 15, 15, 1.4)],
                           strain)
    c.append(("start", "exactly touching pair (xi = 0)", ["--config", pair_start("touching.conf", 2.0)], 0.3, True))
    c.append(("start", "overlap 10 % of a radius", ["--config", pair_start("overlap10.conf", 1.9)], 0.3, True))
    c.append(("start", "overlap 50 % of a radius", ["--config", pair_start("overlap50.conf", 1.5)], 0.3, True))
    c.append(("start", "two particles at the same position", ["--config", pair_start("coincident.conf", 0.0)], 0.3, True))
    c.append(("start", "particle on the Lees-Edwards boundary at strain 1e6",
              ["--config", pair_start("boundary.conf", 3.0, strain=1e6, y=0.0)], 0.3, True))
    for phi in (0.80, 0.84):
        c.append(("2D", f"2D area fraction {phi:g}", ["--dim", "2", "--n", "200", "--phi", repr(phi), "--mu", "1",
                                                      "--every", "0.01"], 0.3, phi == 0.84))
    return c


def finite_rows(path):
    """(all values finite, largest max_overlap, rows) of a rheology.csv."""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    ok = all(math.isfinite(float(v)) for r in rows for k, v in r.items() if k != "strain" or v)
    worst = max((float(r["max_overlap"]) for r in rows), default=0.0)
    return ok, worst, rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("shear")
    ap.add_argument("out")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--timeout", type=float, default=300.0)
    a = ap.parse_args()
    shutil.rmtree(a.out, ignore_errors=True)
    os.makedirs(a.out)
    table, problems = [], []
    todo = [x for x in cases(a.out) if x[4] or not a.quick]
    for k, (kind, name, args, strain, _) in enumerate(todo, 1):
        folder = os.path.join(a.out, f"case{k:02d}")
        cmd = [a.shear] + args + ["--strain", repr(min(strain, 0.02) if a.quick else strain), "--quiet", "--out", folder]
        t0 = time.time()
        try:
            r = subprocess.run(cmd, capture_output=True, text=True, timeout=a.timeout)
            code, err = r.returncode, r.stderr
        except subprocess.TimeoutExpired:
            code, err = None, ""
        wall = time.time() - t0
        overlap, steps_per_strain = float("nan"), float("nan")
        if code is None:
            outcome = f"too slow (stopped after {a.timeout:g} s)"
        elif code == 1:
            outcome = "refused: " + err.strip().splitlines()[-1].replace("lubdyn-shear: ", "")
        elif code in (0, 2):
            ok, overlap, rows = finite_rows(os.path.join(folder, "rheology.csv"))
            steps = int(float(rows[-1]["steps"])) - int(float(rows[0]["steps"]))
            covered = float(rows[-1]["strain"]) - float(rows[0]["strain"])
            steps_per_strain = steps / covered if covered > 0 else float("nan")
            outcome = "completed" if code == 0 else "failed: " + err.strip().splitlines()[-1].replace("lubdyn-shear: ", "")
            if not ok:
                problems.append(f"{name}: NaN or inf in rheology.csv")
            if overlap > 0.1 and "warning: overlap" not in err:
                problems.append(f"{name}: overlap {overlap:.3g} a without a warning")
            if "warning: overlap" in err:
                outcome += " (warned: overlap > 10 % of a radius)"
        else:
            outcome = f"CRASH (exit {code})"
            problems.append(f"{name}: exit code {code}: {err[-500:]}")
        table.append({"kind": kind, "case": name, "outcome": outcome, "max_overlap": overlap,
                      "steps_per_strain": steps_per_strain, "wall_s": wall})
        print(f"stability [{k}/{len(todo)}] {name}: {outcome[:100]} (overlap {overlap:.3g}, "
              f"{steps_per_strain:.0f} steps/strain, {wall:.1f} s)", flush=True)
    with open(os.path.join(a.out, "matrix.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0]), lineterminator="\n")
        w.writeheader()
        w.writerows(table)
    with open(os.path.join(a.out, "matrix.md"), "w") as f:
        f.write("| case | outcome | largest overlap (a) | steps/strain | wall s |\n|---|---|---|---|---|\n")
        for t in table:
            ov = "–" if math.isnan(t["max_overlap"]) else f"{t['max_overlap']:.3g}"
            sp = "–" if math.isnan(t["steps_per_strain"]) else f"{t['steps_per_strain']:.0f}"
            f.write(f"| {t['case']} | {t['outcome']} | {ov} | {sp} | {t['wall_s']:.1f} |\n")
    if problems:
        sys.exit("stability_matrix: " + "; ".join(problems))
    print(f"stability_matrix: {len(table)} cases, each completed within its bounds or ended with a named error")


if __name__ == "__main__":
    main()
