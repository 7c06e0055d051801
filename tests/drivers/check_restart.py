#!/usr/bin/python3
"""ctest: nothing is lost, and a restart continues exactly.

    check_restart.py LUBDYN_SHEAR WORK [REVERSAL_TRANSIENT]

- A run stopped at strain 0.05 and resumed from its checkpoint writes the same rheology.csv
  rows, byte for byte, as the run that went on to 0.1 (direct solver; Euler, the mid-point
  predictor-corrector and linearly implicit springs, with friction). With the default solver
  (PCG on a reused factor) the rows agree only to what the solver's tolerance lets chaos grow
  into; that case checks the resumed start only.
- Continued in its own folder with --append, the run's rheology.csv is the uninterrupted run's.
- Resuming with other physics (k_n) is refused naming the parameter, and allowed with --force;
  other numerics (d_max) give a note.
- An output folder that cannot exist is refused before the run starts.
- A write error during the run (a file-size limit on the process) stops it with exit code 3
  and a message, leaving the checkpoint of the last output intact and resumable.
- SIGINT and SIGTERM after the first output stop the run with 130 and 143, a checkpoint and a
  summary that says so; the run resumes from it.
- Flow reversal (--reverse-every): the rows' signed strain and direction, and an exact restart
  at a reversal strain.
"""
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import time

SCENE = ["--n", "40", "--phi", "0.5", "--mu", "1", "--quiet"]
EVERY = ["--every", "0.025"]


def fail(msg):
    sys.exit(f"check_restart: {msg}")


def run(shear, args, **kw):
    return subprocess.run([shear] + args, capture_output=True, text=True, **kw)


def rows(folder):
    with open(os.path.join(folder, "rheology.csv")) as f:
        return f.read().splitlines()


def exact_restart(shear, work):
    for integrator in ("euler", "pc", "implicit"):
        knobs = ["--integrator", integrator, "--solver", "direct"]
        whole, first, second = (os.path.join(work, f"{integrator}_{k}") for k in ("whole", "first", "second"))
        window = ["--steady-from", "0.03"]  # the averaging window 0.03-0.1 of the whole run
        for args in (SCENE + EVERY + knobs + window + ["--strain", "0.1", "--out", whole],
                     SCENE + EVERY + knobs + window + ["--strain", "0.05", "--out", first],
                     ["--checkpoint", os.path.join(first, "checkpoint.lubdyn"), "--strain", "0.05", "--every", "0.025",
                      "--quiet", "--out", second] + knobs):
            r = run(shear, args)
            if r.returncode != 0:
                fail(f"{' '.join(args)} exited with {r.returncode}: {r.stderr}")
        a, c = rows(whole), rows(second)
        if len(a) != 6 or len(c) != 4:  # header and rows at 0, 0.025, …, 0.1 / at 0.05, 0.075, 0.1
            fail(f"{integrator}: expected 6 and 4 lines, found {len(a)} and {len(c)}")
        if a[3:] != c[1:]:
            for x, y in zip(a[3:], c[1:]):
                if x != y:
                    fail(f"{integrator}: resumed rows differ from the uninterrupted run:\n  {x[:120]}\n  {y[:120]}")
        # Continued in its own folder (--append; its window already open, so --steady-from 0),
        # the run's rheology.csv, summary means and angular distributions are the uninterrupted
        # run's: the checkpoint keeps the running averages.
        inplace = os.path.join(work, f"{integrator}_inplace")
        shutil.copytree(first, inplace)
        r = run(shear, ["--checkpoint", os.path.join(inplace, "checkpoint.lubdyn"), "--append", "--strain", "0.05",
                        "--steady-from", "0", "--every", "0.025", "--quiet", "--out", inplace] + knobs)
        if r.returncode != 0 or rows(inplace) != a:
            fail(f"{integrator}: --append did not give the uninterrupted rheology.csv ({r.returncode} {r.stderr}):\n"
                 + "\n".join(rows(inplace)))
        summaries = [json.load(open(os.path.join(d, "summary.json"))) for d in (whole, inplace)]
        if summaries[0]["means"] != summaries[1]["means"] or summaries[0]["steady_state"] != summaries[1]["steady_state"]:
            fail(f"{integrator}: the resumed run's summary.json means differ from the uninterrupted run's")
        with open(os.path.join(whole, "angular.csv")) as x, open(os.path.join(inplace, "angular.csv")) as y:
            if x.read() != y.read():
                fail(f"{integrator}: the resumed run's angular.csv differs from the uninterrupted run's")
        print(f"check_restart: {integrator}, direct: the resumed run writes the same rows, byte for byte "
              "(also continued in place with --append, with the same summary means and angular.csv)")
    # The default solver refactorizes when its PCG time exceeds a factorization's, so even two
    # uninterrupted runs part at the tolerance's level; the resumed start is the stopped run's
    # last state (to the PCG tolerance; with explicit springs, whose stress the tolerance moves
    # least: implicit springs add τ K_C U to the contact forces, which magnifies a velocity error).
    first, second = (os.path.join(work, f"reuse_{k}") for k in ("first", "second"))
    euler = ["--integrator", "euler"]
    run(shear, SCENE + EVERY + euler + ["--strain", "0.05", "--out", first], check=True)
    run(shear, ["--checkpoint", os.path.join(first, "checkpoint.lubdyn"), "--strain", "0.025", "--every", "0.025",
                "--quiet", "--out", second] + euler, check=True)
    names = rows(first)[0].split(",")
    a = dict(zip(names, map(float, rows(first)[-1].split(","))))
    c = dict(zip(names, map(float, rows(second)[1].split(","))))
    clock = ["strain", "time", "dt", "steps", "contacts", "max_overlap"]
    if [a[q] for q in clock] != [c[q] for q in clock]:
        fail(f"reuse: the resumed start differs in its clock or contacts: {a} vs {c}")
    stresses = [q + part for q in ("eta_r", "N1", "N2", "pressure") for part in ("", "_hydro")]
    worst = max(abs(a[q] - c[q]) / abs(a[q]) for q in stresses)
    if worst > 1e-6:
        fail(f"reuse: the resumed start's stresses differ by {worst:.3g} (relative)")
    print(f"check_restart: reuse: the resumed start agrees to {worst:.2g}")


def parameters(shear, work):
    start = os.path.join(work, "euler_first", "checkpoint.lubdyn")
    r = run(shear, ["--checkpoint", start, "--kn", "1e6", "--strain", "0.001", "--quiet", "--out", os.path.join(work, "kn")])
    if r.returncode == 0 or "kn 1000000" not in r.stderr or "--force" not in r.stderr:
        fail(f"other physics was not refused: {r.returncode} {r.stderr}")
    if os.path.exists(os.path.join(work, "kn")):
        fail("a refused resume created its output folder")
    r = run(shear, ["--checkpoint", start, "--kn", "1e6", "--force", "--strain", "0.001", "--quiet",
                    "--out", os.path.join(work, "kn")])
    if r.returncode != 0 or "note: resuming with kn" not in r.stderr:
        fail(f"--force did not resume: {r.returncode} {r.stderr}")
    r = run(shear, ["--checkpoint", start, "--dmax", "1e-3", "--strain", "0.001", "--quiet", "--out", os.path.join(work, "dmax")])
    if r.returncode != 0 or "note: resuming with dmax" not in r.stderr:
        fail(f"other numerics should resume with a note: {r.returncode} {r.stderr}")
    r = run(shear, SCENE + ["--append", "--strain", "0.001", "--out", os.path.join(work, "append")])
    if r.returncode == 0 or "--checkpoint" not in r.stderr:
        fail(f"--append without --checkpoint was not refused: {r.returncode} {r.stderr}")
    print("check_restart: other physics refused (and forced), other numerics noted, --append needs --checkpoint")


def unwritable(shear, work):
    blocker = os.path.join(work, "a_file")
    with open(blocker, "w") as f:
        f.write("not a folder\n")
    r = run(shear, SCENE + ["--strain", "0.01", "--out", os.path.join(blocker, "out")])
    if r.returncode == 0 or "cannot write there" not in r.stderr:
        fail(f"an impossible --out was not refused: {r.returncode} {r.stderr}")
    print("check_restart: an impossible output folder is refused before the run")


def stopped_and_resumable(shear, out, expected, what):
    """The summary of a stopped run says how it stopped, and its checkpoint resumes."""
    with open(os.path.join(out, "summary.json")) as f:
        status = json.load(f)["status"]
    if not status.startswith(expected):
        fail(f"{what}: summary status {status}")
    r = run(shear, ["--checkpoint", os.path.join(out, "checkpoint.lubdyn"), "--strain", "0.01", "--quiet",
                    "--out", out + "_resumed"])
    if r.returncode != 0:
        fail(f"{what}: the checkpoint left behind does not resume: {r.stderr}")
    return status


def write_error(shear, work):
    out = os.path.join(work, "full")

    def limit():  # files of at most 12 kB: rheology.csv fills up after a few rows
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (12000, 12000))

    r = run(shear, SCENE + ["--strain", "1", "--every", "0.01", "--out", out], preexec_fn=limit)
    if r.returncode != 3 or "write failed" not in r.stderr or "checkpoint" not in r.stderr:
        fail(f"a write error should stop the run with code 3 and a message: {r.returncode} {r.stderr}")
    status = stopped_and_resumable(shear, out, "failed", "a write error")
    print(f"check_restart: a write error stops the run ({status[:60]}...), the checkpoint resumes")


def signals(shear, work):
    for sig, code in ((signal.SIGINT, 130), (signal.SIGTERM, 143)):
        out = os.path.join(work, f"signal{code}")
        p = subprocess.Popen([shear] + SCENE + ["--strain", "100", "--every", "0.01", "--out", out],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        csv = os.path.join(out, "rheology.csv")
        deadline = time.time() + 300  # generous: the sanitizer build is ~100 times slower
        while time.time() < deadline and not (os.path.exists(csv) and len(rows(csv.rsplit("/", 1)[0])) >= 3):
            time.sleep(0.05)
        p.send_signal(sig)
        _, err = p.communicate(timeout=60)
        if p.returncode != code:
            fail(f"signal {sig.name}: exit code {p.returncode}, expected {code}: {err}")
        status = stopped_and_resumable(shear, out, "interrupted", f"signal {sig.name}")
        print(f"check_restart: {sig.name} -> exit {code}, {status}, resumed")


def reversal(shear, work, transient=None):
    """--reverse-every: the rows carry the signed strain and the direction, the signed strain turns
    back at each reversal, and a run stopped at a reversal strain and continued with --append
    writes the uninterrupted run's rows byte for byte (the row there is the state before the
    reversal; the resumed run reverses before its first step)."""
    knobs = ["--integrator", "implicit", "--solver", "direct", "--reverse-every", "0.05"] + EVERY
    whole, part = (os.path.join(work, f"reversal_{k}") for k in ("whole", "part"))
    run(shear, SCENE + knobs + ["--strain", "0.125", "--out", whole], check=True)
    run(shear, SCENE + knobs + ["--strain", "0.05", "--out", part], check=True)
    r = run(shear, ["--checkpoint", os.path.join(part, "checkpoint.lubdyn"), "--append", "--strain", "0.075", "--quiet",
                    "--out", part] + knobs)
    if r.returncode != 0 or rows(part) != rows(whole):
        fail(f"reversal: the resumed run's rows differ from the uninterrupted run's ({r.returncode} {r.stderr})")
    names = rows(whole)[0].split(",")
    table = [dict(zip(names, map(float, line.split(",")))) for line in rows(whole)[1:]]
    signed = [round(t["signed_strain"], 9) for t in table]
    if signed != [0.0, 0.025, 0.05, 0.025, 0.0, 0.025] or [t["direction"] for t in table] != [1, 1, 1, -1, -1, 1]:
        fail(f"reversal: signed strains {signed}, directions {[t['direction'] for t in table]}")
    if [round(t["strain"], 9) for t in table] != [0.0, 0.025, 0.05, 0.075, 0.1, 0.125] or not all(t["rate"] == 1 for t in table):
        fail("reversal: the accumulated strain or the rate is not the clock's")
    # Stopped mid-way through a reversed leg (direction -1, signed strain 0.05 at strain 0.1), the
    # format-4 checkpoint's clock and direction carry the run on.
    knobs = ["--integrator", "implicit", "--solver", "direct", "--reverse-every", "0.075"] + EVERY
    leg_whole, leg_part = (os.path.join(work, f"reversed_leg_{k}") for k in ("whole", "part"))
    run(shear, SCENE + knobs + ["--strain", "0.125", "--out", leg_whole], check=True)
    run(shear, SCENE + knobs + ["--strain", "0.1", "--out", leg_part], check=True)
    with open(os.path.join(leg_part, "checkpoint.lubdyn")) as f:
        text = f.read()
    if "\ndirection -1\n" not in text or "\nstrain 0.1" not in text:
        fail("reversal: the checkpoint mid-way through a reversed leg lacks its direction or accumulated strain")
    r = run(shear, ["--checkpoint", os.path.join(leg_part, "checkpoint.lubdyn"), "--append", "--strain", "0.025", "--quiet",
                    "--out", leg_part] + knobs)
    if r.returncode != 0 or rows(leg_part) != rows(leg_whole):
        fail(f"reversal: resumed mid-way through a reversed leg, the rows differ ({r.returncode} {r.stderr})")
    # A reversed state's final.conf holds a negative signed strain: a run from it goes forward from |strain|.
    backward = os.path.join(work, "backward")
    run(shear, SCENE + EVERY + ["--reverse-at", "0.025", "--strain", "0.1", "--out", backward], check=True)
    r = run(shear, SCENE + EVERY + ["--config", os.path.join(backward, "final.conf"), "--strain", "0.05",
                                    "--out", os.path.join(work, "from_backward")])
    first = rows(os.path.join(work, "from_backward"))[1].split(",")
    if r.returncode != 0 or abs(float(first[0]) - 0.05) > 1e-12:
        fail(f"reversal: a run from a reversed final.conf: {r.returncode} {r.stderr} first row at {first[0]}")
    # Stress control cannot continue a reversed flow, even forced.
    r = run(shear, ["--checkpoint", os.path.join(backward, "checkpoint.lubdyn"), "--critical-load", "1", "--stress", "1",
                    "--force", "--strain", "0.01", "--quiet", "--out", os.path.join(work, "stress_reversed")])
    if r.returncode == 0 or "direction" not in r.stderr:
        fail(f"reversal: stress control continued a reversed flow: {r.returncode} {r.stderr}")
    r = run(shear, SCENE + ["--reverse-at", "0.03", "--strain", "0.05", "--out", os.path.join(work, "off_grid")] + EVERY)
    if r.returncode == 0 or "reverse-at" not in r.stderr or "multiple of --every" not in r.stderr:
        fail(f"a reversal off the output grid was not refused: {r.returncode} {r.stderr}")
    if transient:  # scripts/reversal-transient finds the two reversals and draws them
        r = subprocess.run([transient, os.path.join(work, "reversal.png"), whole], capture_output=True, text=True)
        if r.returncode != 0 or not r.stdout.startswith("2 reversals") or not os.path.getsize(os.path.join(work, "reversal.png")):
            fail(f"reversal-transient: {r.returncode} {r.stdout} {r.stderr}")
    print("check_restart: reversal: signed strain and direction in the rows; a resumed run at a reversal continues "
          "byte for byte")


def main():
    shear, work = sys.argv[1], sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    exact_restart(shear, work)
    parameters(shear, work)
    unwritable(shear, work)
    write_error(shear, work)
    signals(shear, work)
    reversal(shear, work, sys.argv[3] if len(sys.argv) > 3 else None)


if __name__ == "__main__":
    main()
