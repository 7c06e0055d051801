#!/usr/bin/python3
"""Soak: a long run of a small system with its resident memory sampled along the way.

    soak.py LUBDYN_SHEAR OUT [--steps 1000000] [--n 64]

Runs `lubdyn-shear --n N --phi 0.5 --mu 1` (default d_max, reuse solver) until it has taken
--steps steps (it first measures the steps per strain on a short run, then asks for the strain
that gives the steps), sampling VmRSS from /proc every 2 s. Prints the first and last RSS after
the start-up, the largest, and the contacts (the size of the contact history) at the first and
last output; fails if the RSS at the end exceeds the one after the start-up by more than 10 %.
"""
import argparse
import csv
import os
import shutil
import subprocess
import sys
import time


def rss_kb(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("shear")
    ap.add_argument("out")
    ap.add_argument("--steps", type=int, default=1_000_000)
    ap.add_argument("--n", type=int, default=64)
    a = ap.parse_args()
    shutil.rmtree(a.out, ignore_errors=True)
    scene = ["--n", str(a.n), "--phi", "0.5", "--mu", "1", "--quiet"]
    probe = os.path.join(a.out, "probe")
    subprocess.run([a.shear] + scene + ["--strain", "0.5", "--out", probe], check=True, capture_output=True)
    with open(os.path.join(probe, "rheology.csv")) as f:
        rows = list(csv.DictReader(f))
    per_strain = float(rows[-1]["steps"]) / 0.5
    strain = a.steps / per_strain
    run = os.path.join(a.out, "run")
    t0 = time.time()
    p = subprocess.Popen([a.shear] + scene + ["--strain", f"{strain:.6g}", "--every", f"{strain / 200:.6g}",
                                              "--out", run], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    samples = []
    while p.poll() is None:
        r = rss_kb(p.pid)
        if r is not None:
            samples.append((time.time() - t0, r))
        time.sleep(2.0)
    p.communicate()
    if p.returncode != 0:
        sys.exit(f"soak: lubdyn-shear exited with {p.returncode}")
    with open(os.path.join(run, "rheology.csv")) as f:
        rows = list(csv.DictReader(f))
    steps = int(float(rows[-1]["steps"]))
    settled = [s for s in samples if s[0] > 10.0] or samples
    first, last, peak = settled[0][1], settled[-1][1], max(r for _, r in samples)
    wall = time.time() - t0
    print(f"soak: N = {a.n}, {steps} steps over strain {strain:.4g} in {wall:.0f} s ({steps / wall:.0f} steps/s)")
    print(f"soak: RSS after start-up {first / 1024:.1f} MB, at the end {last / 1024:.1f} MB, largest {peak / 1024:.1f} MB "
          f"({len(samples)} samples)")
    print(f"soak: contacts (contact-history entries) at the first and last output: {rows[1]['contacts']}, "
          f"{rows[-1]['contacts']}; largest {max(int(float(r['contacts'])) for r in rows)}")
    if last > 1.1 * first:
        sys.exit(f"soak: resident memory grew from {first} kB to {last} kB")


if __name__ == "__main__":
    main()
