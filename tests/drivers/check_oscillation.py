#!/usr/bin/python3
"""ctest: oscillatory shear (lubdyn-shear --oscillate) against Stokes flow's reversibility, exact
restarts mid-cycle, and its errors.

    check_oscillation.py LUBDYN_SHEAR WORK [LISSAJOUS]

- Reversibility: without contacts (phi = 0.1, frictionless, no particle touching) the flow
  retraces its states, so a cycle's state at signed strain g is a forward steady run's at g for
  g >= 0, and for g < 0 the mirror image (x -> -x) of a forward run of the mirrored start at |g|.
  G'' is then (1/pi) of the integral of eta_r cos^2(theta) over those two runs' rows (computed
  here, by the mid-point rule in theta), and G' = 0: each half cycle's states come back in
  reverse order. Both are checked against oscillation.csv.
- A run stopped mid-cycle and at a turning point, continued with --append, writes the
  uninterrupted run's rheology.csv and oscillation.csv byte for byte (direct solver).
- summary.json's oscillation means are the means of oscillation.csv's cycles in the window.
- Bad input is refused naming the parameter: an amplitude off the output grid, --oscillate with
  a force scale or with --reverse-every, --cycles without --oscillate or with --strain, a start
  whose flow direction is not the oscillation's at its strain.
"""
import bisect
import csv
import json
import math
import os
import random
import shutil
import subprocess
import sys

DENSE = ["--n", "40", "--phi", "0.5", "--mu", "1", "--quiet", "--integrator", "implicit", "--solver", "direct"]


def fail(msg):
    sys.exit(f"check_oscillation: {msg}")


def run(shear, args, ok=True):
    r = subprocess.run([shear] + args, capture_output=True, text=True)
    if ok and r.returncode != 0:
        fail(f"{' '.join(args)} exited with {r.returncode}: {r.stderr}")
    return r


def table(path):
    with open(path) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def text(path):
    with open(path) as f:
        return f.read()


def write_config(path, length, positions):
    with open(path, "w") as f:
        f.write(f"lubdyn-config 1\nbox {length!r} {length!r} {length!r}\nstrain 0\nparticles {len(positions)}\n")
        for x, y, z in positions:
            f.write(f"{x!r} {y!r} {z!r} 1\n")


def reversibility(shear, work):
    # 100 unit spheres at phi = 0.1, at least 0.2 a apart at the surfaces, and their mirror image.
    rng = random.Random(7)
    n, phi = 100, 0.1
    length = (n * 4.0 / 3.0 * math.pi / phi) ** (1.0 / 3.0)
    positions = []
    while len(positions) < n:
        p = [rng.uniform(0.0, length) for _ in range(3)]
        if all(sum(min(abs(a - b), length - abs(a - b)) ** 2 for a, b in zip(p, q)) > 2.2 ** 2 for q in positions):
            positions.append(p)
    start, mirror = os.path.join(work, "start.conf"), os.path.join(work, "mirror.conf")
    write_config(start, length, positions)
    write_config(mirror, length, [(length - x if x > 0 else 0.0, y, z) for x, y, z in positions])
    g0, every = 0.02, 0.002
    knobs = ["--mu", "0", "--solver", "direct", "--quiet"]
    out = {k: os.path.join(work, k) for k in ("cycle", "forward", "mirrored")}
    run(shear, ["--config", start, "--oscillate", str(g0), "--cycles", "1", "--every", str(every), "--out", out["cycle"]]
        + knobs)
    # The steady runs' rows as fine as the cycle's samples (every / 10): eta_r jumps where a pair
    # leaves the lubrication range, and each side puts the jump where its samples see it.
    fine = ["--every", repr(every / 10)]
    run(shear, ["--config", start, "--strain", str(g0), "--out", out["forward"]] + knobs + fine)
    run(shear, ["--config", mirror, "--strain", str(g0), "--out", out["mirrored"]] + knobs + fine)
    legs = {}
    for k in ("forward", "mirrored"):
        rows = table(os.path.join(out[k], "rheology.csv"))
        if any(r["contacts"] > 0 for r in rows):
            fail(f"reversibility: the {k} run has contacts; the check needs none")
        legs[k] = ([r["strain"] for r in rows], [r["eta_r"] for r in rows])

    def eta(leg, g):  # linear between rows
        s, e = legs[leg]
        k = min(max(bisect.bisect_right(s, g) - 1, 0), len(s) - 2)
        u = (g - s[k]) / (s[k + 1] - s[k])
        return (1 - u) * e[k] + u * e[k + 1]

    m = 20000
    loss = storage = 0.0
    for q in range(m):
        theta = 2 * math.pi * (q + 0.5) / m
        g = g0 * math.sin(theta)
        e = eta("forward", g) if g >= 0 else eta("mirrored", -g)
        loss += e * math.cos(theta) ** 2 * (2 / m)  # (1/pi) x dtheta = 2/m
        storage += e * math.sin(theta) * math.cos(theta) * (2 / m)
    cycle = table(os.path.join(out["cycle"], "oscillation.csv"))[0]
    if abs(cycle["G_loss"] - loss) > 1e-5 * loss:
        fail(f"reversibility: G'' = {cycle['G_loss']!r} against {loss!r} from the steady runs through the same states")
    if abs(cycle["G_storage"]) > 1e-4 * loss or abs(storage) > 1e-9:
        fail(f"reversibility: G' = {cycle['G_storage']!r} (steady runs: {storage!r}) where Stokes flow retraces its states")
    print(f"check_oscillation: reversibility: G'' = {cycle['G_loss']:.8f} eta0 omega, {loss:.8f} from the steady runs "
          f"through the same states; G' = {cycle['G_storage']:.2e}")


def restarts(shear, work):
    knobs = DENSE + ["--oscillate", "0.05", "--every", "0.025"]
    whole = os.path.join(work, "whole")
    run(shear, knobs + ["--cycles", "2", "--steady-from", "0.2", "--out", whole])
    for stop in ("0.275", "0.15"):  # mid-way through a leg; at the turning point -g0
        part = os.path.join(work, f"part_{stop}")
        run(shear, knobs + ["--strain", stop, "--steady-from", "0.2", "--out", part])
        rest = str(round(0.4 - float(stop), 9))
        run(shear, ["--checkpoint", os.path.join(part, "checkpoint.lubdyn"), "--append", "--strain", rest, "--out", part]
            + knobs)
        for name in ("rheology.csv", "oscillation.csv"):
            if text(os.path.join(part, name)) != text(os.path.join(whole, name)):
                fail(f"restart at strain {stop}: {name} differs from the uninterrupted run's")
    cycles = table(os.path.join(whole, "oscillation.csv"))
    if [c["cycle"] for c in cycles] != [0, 1] or [round(c["strain"], 9) for c in cycles] != [0.2, 0.4]:
        fail(f"oscillation.csv's cycles: {[(c['cycle'], c['strain']) for c in cycles]}")
    rows = table(os.path.join(whole, "rheology.csv"))
    signed = [round(r["signed_strain"], 9) for r in rows[:9]]
    if signed != [0, 0.025, 0.05, 0.025, 0, -0.025, -0.05, -0.025, 0]:
        fail(f"the signed strain over a cycle: {signed}")
    if any(abs(r["scaled_rate"] - math.cos(r["phase"])) > 1e-15 or abs(r["signed_strain"] - 0.05 * math.sin(r["phase"])) > 1e-12
           for r in rows):
        fail("the rows' phase, scaled rate and signed strain are not gamma0 sin(phase) and cos(phase)")
    summary = json.load(open(os.path.join(whole, "summary.json")))["oscillation"]
    if summary["cycles"] != 1 or abs(summary["means"]["G_loss"]["mean"] - cycles[1]["G_loss"]) > 1e-12 * cycles[1]["G_loss"]:
        fail(f"summary.json's oscillation: {summary}")
    print("check_oscillation: restarts mid-leg and at a turning point continue rheology.csv and oscillation.csv byte for byte")
    return whole


def errors(shear, work):
    out = ["--out", os.path.join(work, "refused")]
    cases = [
        (["--oscillate", "0.03", "--every", "0.02"], "oscillate", "multiple of --every"),
        (["--oscillate", "0.02", "--critical-load", "1", "--rate", "1"], "oscillate", "rate-independent"),
        (["--oscillate", "0.02", "--reverse-every", "0.04"], "oscillate", "--reverse-every"),
        (["--cycles", "2"], "cycles", "without --oscillate"),
        (["--oscillate", "0.02", "--cycles", "2", "--strain", "1"], "--cycles", "excludes"),
    ]
    for args, name, why in cases:
        r = run(shear, DENSE + args + out, ok=False)
        if r.returncode == 0 or name not in r.stderr or why not in r.stderr:
            fail(f"{' '.join(args)} was not refused naming {name}: {r.returncode} {r.stderr}")
    # A checkpoint at accumulated strain 0.1 going forward: on the way back for g0 = 0.05 (refused),
    # a cycle's start for g0 = 0.025.
    steady = os.path.join(work, "steady")
    run(shear, DENSE + ["--strain", "0.1", "--every", "0.025", "--out", steady])
    resume = ["--checkpoint", os.path.join(steady, "checkpoint.lubdyn"), "--strain", "0.1", "--every", "0.025"] + DENSE
    r = run(shear, resume + ["--oscillate", "0.05"] + out, ok=False)
    if r.returncode == 0 or "oscillate" not in r.stderr or "direction" not in r.stderr:
        fail(f"a start going the other way than the oscillation was not refused: {r.returncode} {r.stderr}")
    run(shear, resume + ["--oscillate", "0.025", "--out", os.path.join(work, "from_steady")])
    if len(table(os.path.join(work, "from_steady", "oscillation.csv"))) != 1:
        fail("a run continued into oscillation at a cycle's start did not write its cycle")
    # An oscillation from a checkpoint whose strain is a cycle's start up to rounding (5 x 0.021),
    # then N whole cycles with --cycles N from a checkpoint mid-cycle.
    small = ["--n", "30", "--phi", "0.4", "--mu", "0", "--solver", "direct", "--quiet", "--every", "0.021"]
    run(shear, small + ["--oscillate", "0.21", "--strain", "0.105", "--out", os.path.join(work, "c3")])
    for name, start, cycles in (("c4", "c3", "1"), ("c5", "c4", "2")):
        run(shear, small + ["--checkpoint", os.path.join(work, start, "checkpoint.lubdyn"), "--oscillate", "0.21",
                            "--cycles", cycles, "--out", os.path.join(work, name)])
    if [len(table(os.path.join(work, k, "oscillation.csv"))) for k in ("c4", "c5")] != [1, 2]:
        fail("--cycles N from a checkpoint mid-cycle did not write N whole cycles")
    # An amplitude on the grid to 1e-9 of --every is the grid's: the flow turns there.
    r = run(shear, small + ["--oscillate", "0.210000000005", "--cycles", "1", "--out", os.path.join(work, "near")])
    if [t["direction"] for t in table(os.path.join(work, "near", "rheology.csv"))][10:12] != [1, -1]:
        fail("an amplitude within 1e-9 of the grid did not turn the flow at the grid's strain")
    # --append with another amplitude does not join the checkpoint's cycle to its own.
    r = run(shear, small + ["--checkpoint", os.path.join(work, "c4", "checkpoint.lubdyn"), "--append", "--oscillate", "0.105",
                            "--strain", "0.42", "--out", os.path.join(work, "c4")])
    if "not continued" not in r.stderr:
        fail(f"--append with another amplitude: {r.stderr}")
    print("check_oscillation: bad input refused, naming the parameter; cycles from checkpoints, amplitudes near the grid")


def main():
    shear, work = sys.argv[1], sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    reversibility(shear, work)
    whole = restarts(shear, work)
    errors(shear, work)
    if len(sys.argv) > 3:  # scripts/lissajous draws the run's last cycle
        png = os.path.join(work, "lissajous.png")
        r = subprocess.run([sys.argv[3], png, whole], capture_output=True, text=True)
        if r.returncode != 0 or "cycle 1: G' =" not in r.stdout or not os.path.getsize(png):
            fail(f"lissajous: {r.returncode} {r.stdout} {r.stderr}")


if __name__ == "__main__":
    main()
