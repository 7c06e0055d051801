#!/usr/bin/python3
"""ctest: flow histories. Oscillatory shear (lubdyn-shear --oscillate) against Stokes flow's
reversibility, exact restarts mid-cycle and its errors; flow protocols (--protocol) against the
same segments chained through checkpoints, exact restarts and their errors.

    check_histories.py LUBDYN_SHEAR WORK [LISSAJOUS]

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
- Composition: a protocol (rate 0.1, rate 1, stress 2; each 0.1 strain; --repulsion 1,
  frictionless, explicit Euler, direct solver) writes the rows that three runs write when each
  continues the last one's checkpoint with --append and its own --rate or --stress (--force):
  the same strains, times, steps and stresses (to 1e-9; under stress control the split's rate
  is solved from another planned rate, equal to rounding), the segment's rate or stress in
  each row. At a boundary the protocol's row is the state under the segment that ends, the
  chained run's the next one's start: there the configuration's columns are compared.
- A protocol run stopped mid-segment and continued with --append writes the uninterrupted
  run's rheology.csv byte for byte.
- summary.json's protocol block: each segment's control, value, span and means.
- Bad input is refused naming the parameter or the file's key.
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
PROTOCOL_SCENE = ["--n", "40", "--phi", "0.5", "--mu", "0", "--repulsion", "1", "--every", "0.025", "--solver", "direct",
                  "--quiet"]
PROTOCOL = "[[segment]]\nrate = 0.1\nstrain = 0.1\n[[segment]]\nrate = 1\nstrain = 0.1\n[[segment]]\nstress = 2\nstrain = 0.1\n"


def fail(msg):
    sys.exit(f"check_histories: oscillation: {msg}")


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


def write(path, text):
    with open(path, "w") as f:
        f.write(text)
    return path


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
    print(f"check_histories: oscillation: reversibility: G'' = {cycle['G_loss']:.8f} eta0 omega, {loss:.8f} from the steady runs "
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
    print("check_histories: oscillation: restarts mid-leg and at a turning point continue rheology.csv and oscillation.csv byte for byte")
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
    print("check_histories: oscillation: bad input refused, naming the parameter; cycles from checkpoints, amplitudes near the grid")


def composition(shear, work):
    protocol = write(os.path.join(work, "protocol.toml"), PROTOCOL)
    whole = os.path.join(work, "whole")
    run(shear, PROTOCOL_SCENE + ["--protocol", protocol, "--out", whole])
    chained = os.path.join(work, "chained")
    run(shear, PROTOCOL_SCENE + ["--rate", "0.1", "--strain", "0.1", "--out", chained])
    for control in (["--rate", "1"], ["--stress", "2"]):
        run(shear, PROTOCOL_SCENE + control + ["--checkpoint", os.path.join(chained, "checkpoint.lubdyn"), "--append", "--force",
                                      "--strain", "0.1", "--out", chained])
    a, b = table(os.path.join(whole, "rheology.csv")), table(os.path.join(chained, "rheology.csv"))
    if len(a) != len(b) or len(a) != 13:
        fail(f"composition: {len(a)} rows against the chained runs' {len(b)}")
    for x, y in zip(a, b):
        # A boundary's row: the protocol's is the state under the segment that ends, the chained
        # run's the start of the next; the configuration is the same.
        boundary = any(abs(x["strain"] - g) < 1e-12 for g in (0.1, 0.2))
        for k in (("strain", "time", "steps", "contacts", "max_overlap") if boundary else y):
            if abs(x[k] - y[k]) > 1e-9 * max(1.0, abs(y[k])):
                fail(f"composition: at strain {y['strain']} {k} = {x[k]!r}, the chained runs' {y[k]!r}")
    segments = [int(x["segment"]) for x in a]
    if segments != [0] * 5 + [1] * 4 + [2] * 4:
        fail(f"composition: the rows' segments {segments} (a boundary's row is the state of the segment that ends)")
    if not all(x["rate"] == 0.1 for x in a[:5]) or not all(x["rate"] == 1 for x in a[5:9]) or \
            not all(abs(x["shear_stress"] - 2) < 1e-9 for x in a[9:]):
        fail("composition: the rows' rate or stress is not their segment's")
    summary = json.load(open(os.path.join(whole, "summary.json")))["protocol"]["segments"]
    if [(s["control"], s["value"]) for s in summary] != [("rate", 0.1), ("rate", 1), ("stress", 2)] or \
            abs(summary[2]["shear_stress"]["mean"] - 2) > 1e-9 or summary[1]["eta_r"]["rows"] != 2:
        fail(f"summary.json's protocol: {summary}")
    print("check_histories: protocol: a protocol of rate, rate and stress segments writes the rows of the chained runs (1e-9)")
    return protocol, whole


def protocol_restart(shear, work, protocol, whole):
    for stop in ("0.15", "0.1"):  # mid-segment; at a boundary, whose row is the ending segment's state
        part = os.path.join(work, f"part_{stop}")
        run(shear, PROTOCOL_SCENE + ["--protocol", protocol, "--strain", stop, "--out", part])
        run(shear, PROTOCOL_SCENE + ["--protocol", protocol, "--checkpoint", os.path.join(part, "checkpoint.lubdyn"), "--append",
                            "--out", part])
        for name in ("rheology.csv",):
            with open(os.path.join(part, name)) as f, open(os.path.join(whole, name)) as g:
                if f.read() != g.read():
                    fail(f"a protocol run continued at strain {stop} does not write the uninterrupted run's rows")
        summary = json.load(open(os.path.join(part, "summary.json")))["protocol"]["segments"]
        if summary != json.load(open(os.path.join(whole, "summary.json")))["protocol"]["segments"]:
            fail(f"a protocol run continued at strain {stop}: its summary's segments differ")
    # A checkpoint past the protocol's end, without --strain, has nothing to run.
    r = run(shear, PROTOCOL_SCENE + ["--protocol", protocol, "--checkpoint", os.path.join(whole, "checkpoint.lubdyn"), "--out",
                            os.path.join(work, "past")], ok=False)
    if r.returncode == 0 or "ends after the start" not in r.stderr:
        fail(f"a protocol resumed past its end: {r.returncode} {r.stderr}")
    print("check_histories: protocol: runs continued mid-segment and at a boundary (without --strain: to the protocol's end) write "
          "the uninterrupted run's rows and summary")


def protocol_times(shear, work, whole):
    """Segments of time: under rate control a time is a strain (rate x time), so rate 0.1 for time
    1 and rate 1 for time 0.1 write the rows of the segments of strain 0.1 (to 1e-9); a stress
    held for a time ends at that time, between rows, and a run stopped in that segment resumes
    exactly (the checkpoint holds when it began); a boundary between rows has no row."""
    timed = write(os.path.join(work, "timed.toml"), PROTOCOL.replace("rate = 0.1\nstrain = 0.1", "rate = 0.1\ntime = 1")
                  .replace("rate = 1\nstrain = 0.1", "rate = 1\ntime = 0.1"))
    out = os.path.join(work, "timed")
    run(shear, PROTOCOL_SCENE + ["--protocol", timed, "--strain", "0.3", "--out", out])
    a, b = table(os.path.join(out, "rheology.csv")), table(os.path.join(whole, "rheology.csv"))
    if len(a) != len(b) or any(abs(x[k] - y[k]) > 1e-9 * max(1.0, abs(y[k])) for x, y in zip(a, b) for k in y):
        fail("protocol: segments of time at rates 0.1 and 1 do not write the rows of the segments of strain 0.1")
    creep = write(os.path.join(work, "creep.toml"), "[[segment]]\nstress = 2\ntime = 0.037\n[[segment]]\nrate = 1\nstrain = 1\n")
    whole_creep, part = os.path.join(work, "creep"), os.path.join(work, "creep_part")
    run(shear, PROTOCOL_SCENE + ["--protocol", creep, "--strain", "0.1", "--out", whole_creep])
    rows = table(os.path.join(whole_creep, "rheology.csv"))
    last = max(k for k, r in enumerate(rows) if r["segment"] == 0)
    if not (rows[last]["time"] < 0.037 < rows[last + 1]["time"]) or rows[last + 1]["segment"] != 1:
        fail(f"protocol: a stress held for time 0.037 ended between rows at times {rows[last]['time']}, {rows[last + 1]['time']}")
    summary = json.load(open(os.path.join(whole_creep, "summary.json")))["protocol"]["segments"]
    if not rows[last]["strain"] < summary[0]["to_strain"] < rows[last + 1]["strain"]:
        fail(f"protocol: the first segment's span in the summary: {summary[0]}")
    run(shear, PROTOCOL_SCENE + ["--protocol", creep, "--strain", "0.025", "--out", part])
    run(shear, PROTOCOL_SCENE + ["--protocol", creep, "--checkpoint", os.path.join(part, "checkpoint.lubdyn"), "--append",
                                 "--strain", "0.075", "--out", part])
    if text(os.path.join(part, "rheology.csv")) != text(os.path.join(whole_creep, "rheology.csv")):
        fail("protocol: a run stopped in a segment of time does not continue the uninterrupted run's rows")
    # A boundary of strain between rows (0.03 with rows every 0.025) is a step's end, without a row.
    between = write(os.path.join(work, "between.toml"), "[[segment]]\nrate = 0.1\nstrain = 0.03\n[[segment]]\nrate = 1\nstrain = 1\n")
    run(shear, PROTOCOL_SCENE + ["--protocol", between, "--strain", "0.05", "--out", os.path.join(work, "between")])
    rows = table(os.path.join(work, "between", "rheology.csv"))
    span = json.load(open(os.path.join(work, "between", "summary.json")))["protocol"]["segments"][0]["to_strain"]
    if [r["segment"] for r in rows] != [0, 0, 1] or abs(span - 0.03) > 1e-12:
        fail(f"protocol: a boundary between rows: segments {[r['segment'] for r in rows]}, the first ends at {span}")
    # A checkpoint without the protocol's record, past a segment of time, is refused.
    steady = os.path.join(work, "steady_rate")
    run(shear, PROTOCOL_SCENE + ["--rate", "1", "--strain", "0.05", "--out", steady])
    r = run(shear, PROTOCOL_SCENE + ["--protocol", creep, "--checkpoint", os.path.join(steady, "checkpoint.lubdyn"), "--force",
                                     "--strain", "0.05", "--out", os.path.join(work, "refused_time")], ok=False)
    if r.returncode == 0 or "segments of time" not in r.stderr:
        fail(f"protocol: a start past a segment of time without its record: {r.returncode} {r.stderr}")
    print("check_histories: protocol: segments of time: as strains under rate control, a stress held for a time ends there "
          "between rows, a restart inside one continues byte for byte")


def protocol_errors(shear, work, protocol):
    out = ["--out", os.path.join(work, "refused")]
    plain = ["--n", "40", "--phi", "0.5", "--quiet", "--every", "0.025"]
    bad = {
        "unknown": ("[[segment]]\nrate = 1\nstrain = 0.1\nsped = 2\n", "unknown key 'sped'"),
        "both": ("[[segment]]\nrate = 1\nstress = 1\nstrain = 0.1\n", "give rate or stress"),
        "strain_and_time": ("[[segment]]\nrate = 1\nstrain = 0.1\ntime = 1\n", "give strain"),
        "time_without_strain": ("[[segment]]\nrate = 1\ntime = 1\n", "needs --strain"),
        "no_strain": ("[[segment]]\nrate = 1\n", "give strain"),
        "negative": ("[[segment]]\nrate = -1\nstrain = 0.1\n", "rate must be a finite number > 0"),
        "empty": ("title = 1\n", "unknown key 'title'"),
    }
    for name, (text, why) in bad.items():
        r = run(shear, PROTOCOL_SCENE + ["--protocol", write(os.path.join(work, f"{name}.toml"), text)] + out, ok=False)
        if r.returncode == 0 or why not in r.stderr:
            fail(f"protocol {name}: {r.returncode} {r.stderr}")
    for args, why in ((plain + ["--protocol", protocol], "--repulsion or --critical-load"),
                      (PROTOCOL_SCENE + ["--protocol", protocol, "--rate", "1"], "excludes"),
                      (PROTOCOL_SCENE + ["--protocol", os.path.join(work, "missing.toml")], "missing.toml")):
        r = run(shear, args + out, ok=False)
        if r.returncode == 0 or why not in r.stderr:
            fail(f"{' '.join(args)}: {r.returncode} {r.stderr}")
    print("check_histories: protocol: bad protocols and options refused, naming the key or parameter")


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
    protocol, whole = composition(shear, work)
    protocol_restart(shear, work, protocol, whole)
    protocol_times(shear, work, whole)
    protocol_errors(shear, work, protocol)


if __name__ == "__main__":
    main()
