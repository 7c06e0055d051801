#!/usr/bin/python3
"""ctest: flow protocols (lubdyn-shear --protocol): a run through rate and stress segments
against the same segments run one after the other from each other's checkpoints, exact
restarts mid-segment, the per-segment summary, and the errors.

    check_protocol.py LUBDYN_SHEAR WORK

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
import csv
import json
import os
import shutil
import subprocess
import sys

SCENE = ["--n", "40", "--phi", "0.5", "--mu", "0", "--repulsion", "1", "--every", "0.025", "--solver", "direct", "--quiet"]
PROTOCOL = "[[segment]]\nrate = 0.1\nstrain = 0.1\n[[segment]]\nrate = 1\nstrain = 0.1\n[[segment]]\nstress = 2\nstrain = 0.1\n"


def fail(msg):
    sys.exit(f"check_protocol: {msg}")


def run(shear, args, ok=True):
    r = subprocess.run([shear] + args, capture_output=True, text=True)
    if ok and r.returncode != 0:
        fail(f"{' '.join(args)} exited with {r.returncode}: {r.stderr}")
    return r


def table(folder):
    with open(os.path.join(folder, "rheology.csv")) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def write(path, text):
    with open(path, "w") as f:
        f.write(text)
    return path


def composition(shear, work):
    protocol = write(os.path.join(work, "protocol.toml"), PROTOCOL)
    whole = os.path.join(work, "whole")
    run(shear, SCENE + ["--protocol", protocol, "--out", whole])
    chained = os.path.join(work, "chained")
    run(shear, SCENE + ["--rate", "0.1", "--strain", "0.1", "--out", chained])
    for control in (["--rate", "1"], ["--stress", "2"]):
        run(shear, SCENE + control + ["--checkpoint", os.path.join(chained, "checkpoint.lubdyn"), "--append", "--force",
                                      "--strain", "0.1", "--out", chained])
    a, b = table(whole), table(chained)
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
    print("check_protocol: a protocol of rate, rate and stress segments writes the rows of the chained runs (1e-9)")
    return protocol, whole


def restart(shear, work, protocol, whole):
    for stop in ("0.15", "0.1"):  # mid-segment; at a boundary, whose row is the ending segment's state
        part = os.path.join(work, f"part_{stop}")
        run(shear, SCENE + ["--protocol", protocol, "--strain", stop, "--out", part])
        run(shear, SCENE + ["--protocol", protocol, "--checkpoint", os.path.join(part, "checkpoint.lubdyn"), "--append",
                            "--out", part])
        for name in ("rheology.csv",):
            with open(os.path.join(part, name)) as f, open(os.path.join(whole, name)) as g:
                if f.read() != g.read():
                    fail(f"a protocol run continued at strain {stop} does not write the uninterrupted run's rows")
        summary = json.load(open(os.path.join(part, "summary.json")))["protocol"]["segments"]
        if summary != json.load(open(os.path.join(whole, "summary.json")))["protocol"]["segments"]:
            fail(f"a protocol run continued at strain {stop}: its summary's segments differ")
    # A checkpoint past the protocol's end, without --strain, has nothing to run.
    r = run(shear, SCENE + ["--protocol", protocol, "--checkpoint", os.path.join(whole, "checkpoint.lubdyn"), "--out",
                            os.path.join(work, "past")], ok=False)
    if r.returncode == 0 or "ends after the start" not in r.stderr:
        fail(f"a protocol resumed past its end: {r.returncode} {r.stderr}")
    print("check_protocol: runs continued mid-segment and at a boundary (without --strain: to the protocol's end) write "
          "the uninterrupted run's rows and summary")


def errors(shear, work, protocol):
    out = ["--out", os.path.join(work, "refused")]
    plain = ["--n", "40", "--phi", "0.5", "--quiet", "--every", "0.025"]
    bad = {
        "off_grid": ("[[segment]]\nrate = 1\nstrain = 0.03\n", "protocol segment 1 strain"),
        "unknown": ("[[segment]]\nrate = 1\nstrain = 0.1\nsped = 2\n", "unknown key 'sped'"),
        "both": ("[[segment]]\nrate = 1\nstress = 1\nstrain = 0.1\n", "give rate or stress"),
        "no_strain": ("[[segment]]\nrate = 1\n", "no strain"),
        "negative": ("[[segment]]\nrate = -1\nstrain = 0.1\n", "rate must be a finite number > 0"),
        "empty": ("title = 1\n", "unknown key 'title'"),
    }
    for name, (text, why) in bad.items():
        r = run(shear, SCENE + ["--protocol", write(os.path.join(work, f"{name}.toml"), text)] + out, ok=False)
        if r.returncode == 0 or why not in r.stderr:
            fail(f"protocol {name}: {r.returncode} {r.stderr}")
    for args, why in ((plain + ["--protocol", protocol], "--repulsion or --critical-load"),
                      (SCENE + ["--protocol", protocol, "--rate", "1"], "excludes"),
                      (SCENE + ["--protocol", os.path.join(work, "missing.toml")], "missing.toml")):
        r = run(shear, args + out, ok=False)
        if r.returncode == 0 or why not in r.stderr:
            fail(f"{' '.join(args)}: {r.returncode} {r.stderr}")
    print("check_protocol: bad protocols and options refused, naming the key or parameter")


def main():
    shear, work = sys.argv[1], sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    protocol, whole = composition(shear, work)
    restart(shear, work, protocol, whole)
    errors(shear, work, protocol)


if __name__ == "__main__":
    main()
