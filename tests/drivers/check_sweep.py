#!/usr/bin/python3
"""ctest: lubdyn-sweep runs a tiny sweep (4 tasks, N = 40) and gathers it.

    check_sweep.py LUBDYN_SWEEP WORK MPIEXEC|"" PAPER_FIGURES

- --list prints the 4 tasks; the serial run completes them, a second run skips them (also with
  the options listed in another order), a task folder of other options is left alone;
  --collect writes ensemble.csv with one row per phi averaged over the 2 seeds.
- A sweep interrupted (SIGINT) inside a task exits with 130 leaving that task "interrupted";
  run again, it resumes the task from its checkpoint: its rheology.csv has the uninterrupted
  run's rows up to the stop and as many rows in all, and --collect gives the same ensemble.csv
  (counts and windows equal, means within 1e-6: the stop's checkpoint lies between outputs,
  where the resumed run's fresh neighbour list sums in another order).
- --task K runs that task alone; a task that fails is reported with lubdyn-shear's reason and
  the others still run; bad sweep files are refused naming the key, the task or the line; the
  sweep files of examples/paper list (the full setting: 480 tasks).
- With MPIEXEC: `mpirun -n 3 --oversubscribe` (rank 0 hands out, two ranks run) gives the same
  ensemble.csv as the serial run.
- scripts/paper-figures draws, from the collected root, the figures its data allow (PNG and
  SVG) and says which it leaves out (no 2D runs, one k_n).
"""
import os
import shutil
import signal
import subprocess
import sys
import time

TINY = """root = "unused"
[base]
n = 40
mu = 1
strain = 0.3
every = 0.02
steady-from = 0.1
solver = "direct"
seed = {from = 1, to = 2}
[[sweep]]
phi = %s
"""


def csv_rows(path):
    import csv
    with open(path) as f:
        return list(csv.DictReader(f))


def fail(msg):
    sys.exit(f"check_sweep: {msg}")


def sweep(exe, args, prefix=(), **kw):
    return subprocess.run(list(prefix) + [exe] + args, capture_output=True, text=True, **kw)


def read(path):
    with open(path) as f:
        return f.read()


def write(path, text):
    with open(path, "w") as f:
        f.write(text)


def interrupted(exe, args, path, lines=4):
    """Runs lubdyn-sweep with `args` and sends it SIGINT once `path` has `lines` lines; its exit
    code, stdout and stderr."""
    p = subprocess.Popen([exe] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 300  # generous: the sanitizer build is much slower
    while time.time() < deadline and not (os.path.exists(path) and len(read(path).splitlines()) >= lines):
        time.sleep(0.02)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    return p.returncode, out, err


def close(expected, found, what):
    """The same rows and counts, and the means of the main observables within 1e-6 (relative)."""
    rows = lambda text: [line.split(",") for line in text.splitlines()]
    a, b = rows(expected), rows(found)
    if a[0] != b[0] or len(a) != len(b):
        fail(f"{what}: ensemble.csv has other columns or rows")
    header = a[0]
    for x, y in zip(a[1:], b[1:]):
        for name, u, v in zip(header, x, y):
            if name in ("phi", "mu", "kn", "seeds", "samples", "window_from", "window_to") and u != v:
                fail(f"{what}: {name} {v}, expected {u}")
            if name in ("eta_r_mean", "N1_mean", "N2_mean", "pressure_mean", "contacts_mean", "eta_r_contact_mean",
                        "N1_reduced_mean") and abs(float(u) - float(v)) > 1e-6 * abs(float(u)):
                fail(f"{what}: {name} {v}, expected {u}")


def main():
    exe, work = sys.argv[1], sys.argv[2]
    mpiexec = sys.argv[3] or None
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    tiny = os.path.join(work, "tiny.toml")
    write(tiny, TINY % "[0.45, 0.5]")
    root = lambda name: ["--root", os.path.join(work, name)]

    r = sweep(exe, [tiny, "--list"] + root("a"))
    if r.returncode != 0 or r.stdout.count("pending") != 4 or "phi0.5_mu1_kn100000_seed2" not in r.stdout:
        fail(f"--list: {r.returncode} {r.stdout} {r.stderr}")
    r = sweep(exe, [tiny] + root("a"))
    if r.returncode != 0 or r.stdout.count(": completed") != 4:
        fail(f"serial run: {r.returncode} {r.stdout} {r.stderr}")
    r = sweep(exe, [tiny] + root("a"))
    if r.returncode != 0 or r.stdout.count("skipped") != 4:
        fail(f"a second run should skip every task: {r.stdout}")
    # The same tasks listed in another order are the same tasks; other options are not.
    reordered = os.path.join(work, "reordered.toml")
    write(reordered, TINY.replace("n = 40\nmu = 1\n", "mu = 1\nn = 40\n") % "[0.45, 0.5]")
    r = sweep(exe, [reordered] + root("a"))
    if r.returncode != 0 or r.stdout.count("skipped") != 4:
        fail(f"options in another order should be the same tasks: {r.stdout}")
    changed = os.path.join(work, "changed.toml")
    write(changed, TINY.replace("strain = 0.3", "strain = 0.4") % "[0.45, 0.5]")
    r = sweep(exe, [changed, "--task", "0"] + root("a"))
    if r.returncode != 1 or "holds a run of other options" not in r.stdout:
        fail(f"a folder of other options should be left alone: {r.returncode} {r.stdout}")
    r = sweep(exe, [tiny, "--collect"] + root("a"))
    ensemble = os.path.join(work, "a", "ensemble.csv")
    if r.returncode != 0 or not os.path.exists(ensemble):
        fail(f"--collect: {r.returncode} {r.stdout} {r.stderr}")
    lines = read(ensemble).splitlines()
    header = lines[0].split(",")
    for q in ("phi", "mu", "kn", "seeds", "samples", "window_from", "eta_r_mean", "eta_r_sem", "N1_mean", "N0_over_pi_mean",
              "theta_s_sem", "eta_r_hydro_mean", "eta_r_contact_mean", "N1_reduced_mean", "max_overlap_mean"):
        if q not in header:
            fail(f"ensemble.csv has no column {q}: {header}")
    cells = [dict(zip(header, line.split(","))) for line in lines[1:]]
    if [c["phi"] for c in cells] != ["0.45", "0.5"] or any(c["seeds"] != "2" for c in cells):
        fail(f"ensemble.csv rows: {lines}")
    if any(not float(c["eta_r_mean"]) > 1.0 or not float(c["eta_r_sem"]) > 0.0 for c in cells):
        fail(f"ensemble.csv values: {lines}")
    if int(cells[0]["samples"]) != 2 * 11 or float(cells[0]["window_from"]) != 0.1:  # rows at 0.1, 0.12, ..., 0.3
        fail(f"the steady window: {cells[0]['samples']} rows from {cells[0]['window_from']}")
    print("check_sweep: --list, a serial run, a second run that skips, --collect")

    # Interrupted inside the first task, then resumed.
    b = os.path.join(work, "b")
    csv = os.path.join(b, "phi0.45_mu1_kn100000_seed1", "rheology.csv")
    code, out, err = interrupted(exe, [tiny] + root("b"), csv)
    if code != 130 or "interrupted at strain" not in out:
        fail(f"SIGINT: exit {code}, expected 130 and an interrupted task: {out} {err}")
    r = sweep(exe, [tiny, "--list"] + root("b"))
    if "interrupted at strain" not in r.stdout or "pending" not in r.stdout:
        fail(f"--list after the interruption: {r.stdout}")
    r = sweep(exe, [tiny] + root("b"))
    if r.returncode != 0 or "resumed at strain" not in r.stdout:
        fail(f"resuming the sweep: {r.returncode} {r.stdout} {r.stderr}")
    sweep(exe, [tiny, "--collect"] + root("b"), check=True)
    # The rows before the stop are the uninterrupted run's; after it the trajectory departs at
    # rounding level (the resumed run sums over a fresh neighbour list), so the means agree closely.
    whole, resumed = read(os.path.join(work, "a", "phi0.45_mu1_kn100000_seed1", "rheology.csv")).splitlines(), read(csv).splitlines()
    stopped_at = next((k for k, (x, y) in enumerate(zip(whole, resumed)) if x != y), len(whole))
    if len(resumed) != len(whole) or stopped_at < 4:
        fail(f"the resumed task has {len(resumed)} lines (uninterrupted {len(whole)}), equal up to {stopped_at}")
    close(read(ensemble), read(os.path.join(b, "ensemble.csv")), "the resumed sweep")
    print(f"check_sweep: interrupted (130) and resumed from the checkpoint: rows equal up to the stop (line {stopped_at}), "
          "ensemble.csv within 1e-6")

    # The same with a force scale at rate 0.1, where the clock's time is ten times the strain:
    # the task is interrupted and resumed at its strain, and runs to its end.
    rated = os.path.join(work, "rated.toml")
    write(rated, TINY.replace("seed = {from = 1, to = 2}", "seed = 1\ncritical-load = 1\nrate = 0.1\nscale-stiffness = true")
          % "0.45")
    csv = os.path.join(work, "r", "phi0.45_mu1_kn100000_seed1", "rheology.csv")
    code, out, err = interrupted(exe, [rated] + root("r"), csv)
    at = float(out.split("interrupted at strain ")[1].split()[0]) if "interrupted at strain " in out else float("nan")
    if code != 130 or not 0.0 < at < 0.3:
        fail(f"SIGINT with a force scale: exit {code}, expected 130 at a strain below 0.3: {out} {err}")
    r = sweep(exe, [rated] + root("r"))
    last = float(read(csv).splitlines()[-1].split(",")[0])
    if r.returncode != 0 or "resumed at strain" not in r.stdout or abs(last - 0.3) > 1e-9:
        fail(f"resuming a task with a force scale: {r.returncode} {r.stdout} {r.stderr}; its last row at strain {last}")
    print(f"check_sweep: a task at rate 0.1 interrupted at strain {at:.3f} and resumed there to its end")

    # An oscillation's task (--cycles in the file) interrupted mid-way resumes with the strain left
    # (not --cycles, which would clash with it), and oscillation.csv has every cycle once.
    oscillating = os.path.join(work, "oscillating.toml")
    write(oscillating, TINY.replace("strain = 0.3\n", "").replace("every = 0.02", "every = 0.01\noscillate = 0.01\ncycles = 150")
          .replace("seed = {from = 1, to = 2}", "seed = 1") % "0.45")
    cycles = os.path.join(work, "o", "phi0.45_mu1_kn100000_seed1", "oscillation.csv")
    code, out, err = interrupted(exe, [oscillating] + root("o"), cycles)
    r = sweep(exe, [oscillating] + root("o"))
    numbers = [int(float(line.split(",")[1])) for line in read(cycles).splitlines()[1:]]
    if code != 130 or r.returncode != 0 or "resumed at strain" not in r.stdout or numbers != list(range(150)):
        fail(f"an oscillation's task interrupted ({code} {out}) and resumed ({r.returncode} {r.stdout} "
             f"{r.stderr}): cycles {numbers}")
    print("check_sweep: an oscillation's task interrupted and resumed writes each of its 150 cycles once")

    # One task alone, as a job array runs it.
    r = sweep(exe, [tiny, "--task", "2"] + root("c"))
    listed = sweep(exe, [tiny, "--list"] + root("c")).stdout
    if r.returncode != 0 or listed.count("completed") != 1 or "phi0.45_mu1_kn100000_seed2" not in r.stdout:
        fail(f"--task 2: {r.returncode} {r.stdout} {listed}")
    r = sweep(exe, [tiny, "--task", "4"] + root("c"))
    if r.returncode != 2 or "tasks 0 to 3" not in r.stderr:
        fail(f"--task 4 should be refused: {r.returncode} {r.stderr}")

    # A task that fails does not stop the others.
    mixed = os.path.join(work, "mixed.toml")
    write(mixed, TINY % "[0.9, 0.5]")
    r = sweep(exe, [mixed] + root("d"))
    if r.returncode != 1 or "FAILED" not in r.stdout or "phi" not in r.stdout or r.stdout.count(": completed") != 2:
        fail(f"a failing task: {r.returncode} {r.stdout} {r.stderr}")
    r = sweep(exe, [mixed, "--collect"] + root("d"))
    if "left out phi0.9_mu1_kn100000_seed1" not in r.stderr or len(read(os.path.join(work, "d", "ensemble.csv")).splitlines()) != 2:
        fail(f"--collect with failed tasks: {r.returncode} {r.stderr}")
    print("check_sweep: --task K alone, a failing task reported while the others run")

    # The sweep files of examples/paper stay valid: the full setting is 480 tasks.
    paper = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples", "paper")
    for name, tasks in (("paper.toml", 480), ("reduced.toml", None), ("monolayer.toml", 2)):
        r = sweep(exe, [os.path.join(paper, name), "--list"] + root("listed"))
        if r.returncode != 0 or (tasks and f"{tasks} tasks" not in r.stdout):
            fail(f"examples/paper/{name}: {r.returncode} {r.stdout[-300:]} {r.stderr}")

    # Bad sweep files.
    for text, expect in (("[base]\nbogus = 1\n", "bogus"), ("[base]\nout = \"x\"\n", "set by lubdyn-sweep"),
                         ("[base]\nphi = [0.5,\n", "bad.toml:2"), ("[[sweep]]\nphi = {from = 0.5, to = 0.4, step = 0.1}\n", "to >= from"),
                         ("color = 1\n", "unknown key 'color'")):
        bad = os.path.join(work, "bad.toml")
        write(bad, text)
        r = sweep(exe, [bad, "--list"])
        if r.returncode != 2 or expect not in r.stderr:
            fail(f"the sweep file {text!r} should be refused naming {expect!r}: {r.returncode} {r.stderr}")
    print("check_sweep: bad sweep files refused, naming the key or line")

    if mpiexec:
        # Open MPI keeps its own allocations to the end, in plug-ins it unloads, so a leak check
        # would report them without naming them; the check stays on for the paths above.
        env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
                   ASAN_OPTIONS=os.environ.get("ASAN_OPTIONS", "") + ":detect_leaks=0")
        r = sweep(exe, [tiny] + root("mpi"), prefix=[mpiexec, "-n", "3", "--oversubscribe"], env=env)
        if r.returncode != 0 or r.stdout.count(": completed") != 4:
            fail(f"mpirun -n 3: {r.returncode} {r.stdout} {r.stderr}")
        sweep(exe, [tiny, "--collect"] + root("mpi"), check=True)
        if read(os.path.join(work, "mpi", "ensemble.csv")) != read(ensemble):  # each task is the serial one's
            fail("the MPI sweep's ensemble.csv differs from the serial one's")
        print("check_sweep: mpirun -n 3 --oversubscribe: the same ensemble.csv as the serial run")
    else:
        print("check_sweep: no MPI in this build; the MPI path is not tested")

    figures = os.path.join(work, "figures")
    r = subprocess.run([sys.argv[4], os.path.join(work, "a"), figures], capture_output=True, text=True)
    drawn = {"1_viscosity", "2_n1", "3_parts", "4_reduced_n1", "6_angular", "7_anisotropy"}
    missing = [f"{n}.{e}" for n in drawn for e in ("png", "svg") if not os.path.getsize(os.path.join(figures, f"{n}.{e}")) > 0] \
        if r.returncode == 0 else ["all"]
    if missing or "5_monolayer left out" not in r.stdout or "8_kn left out" not in r.stdout:
        fail(f"paper-figures: {r.returncode} missing {missing}: {r.stdout} {r.stderr}")
    print("check_sweep: paper-figures drew 6 figures from the tiny sweep and named the 2 it could not")

    # scripts/flow-curves on a tiny thickening sweep: its stress-controlled eta_r is the imposed
    # stress over the time-averaged rate of the task's clock, and it compares the two controls.
    thick = os.path.join(work, "thick.toml")
    write(thick, TINY.replace("seed = {from = 1, to = 2}", "seed = 1\ncritical-load = 1\nscale-stiffness = true")
          .replace("[[sweep]]\nphi = %s\n", "[[sweep]]\nphi = 0.45\nstress = 0.1\n[[sweep]]\nphi = 0.45\nrate = [0.1, 1.0]\n"))
    sweep(exe, [thick] + root("t"), check=True)
    sweep(exe, [thick, "--collect"] + root("t"), check=True)
    curves = os.path.join(work, "curves")
    r = subprocess.run([os.path.join(os.path.dirname(sys.argv[4]), "flow-curves"), os.path.join(work, "t"), curves],
                       capture_output=True, text=True)
    rows = [x for x in csv_rows(os.path.join(work, "t", "phi0.45_mu1_kn100000_stress0.1_seed1", "rheology.csv"))
            if float(x["strain"]) >= 0.1 - 1e-9]
    eta = 6 * 3.141592653589793 * 0.1 * (float(rows[-1]["time"]) - float(rows[0]["time"])) / 0.2
    line = next((x for x in r.stdout.splitlines() if " stress " in x and "0.45" in x), "")
    drawn = all(os.path.getsize(os.path.join(curves, f"{n}.{e}")) > 0 for n in ("flow_curve", "n1_frictional")
                for e in ("png", "svg")) if r.returncode == 0 else False
    if not drawn or f"{eta:.4g}" not in line or "stress control against rate control" not in r.stdout:
        fail(f"flow-curves: exit {r.returncode}, expected eta_r {eta:.4g} in the stress row: {r.stdout} {r.stderr}")
    print(f"check_sweep: flow-curves drew its figures, eta_r {eta:.4g} from the clock, and compared the controls")
    s_shape(os.path.dirname(sys.argv[4]), work)


def s_shape(scripts, work):
    """flow-curves names where the stress-controlled rate falls as sigma rises: a made-up root
    whose clocks run at rates 0.02, 0.01, 0.03 (noisy) for sigma 0.1, 0.2, 0.3, and one whose
    rates rise."""
    for name, rates, expect in (("s", (0.02, 0.01, 0.03), "sigma 0.1 -> 0.2: rate 0.02"),
                                ("m", (0.01, 0.02, 0.03), "rises with sigma at every step")):
        root = os.path.join(work, "made-up-" + name)
        rows = []
        for sigma, rate in zip((0.1, 0.2, 0.3), rates):
            task = os.path.join(root, f"phi0.5_mu1_stress{sigma}_seed1")
            os.makedirs(task, exist_ok=True)
            write(os.path.join(task, "task.status"), "completed\n")
            clock, t = ["strain,time"], 0.0
            for k in range(21):  # every 0.1 strain, the rate 1 % off in alternate rows
                clock.append(f"{0.1 * k:.6g},{t:.17g}")
                t += 0.1 / (rate * (1.01 if k % 2 else 0.99))
            write(os.path.join(task, "rheology.csv"), "\n".join(clock) + "\n")
            rows.append(f"0.5,{sigma},,1,{sigma},0,{rate},0,0,0,0,0,1,0")
        write(os.path.join(root, "ensemble.csv"),
              "phi,stress,rate,window_from,shear_stress_mean,shear_stress_sem,rate_mean,rate_sem,eta_r_mean,eta_r_sem,"
              "N1_over_sigma_mean,N1_over_sigma_sem,frictional_fraction_mean,frictional_fraction_sem\n" + "\n".join(rows) + "\n")
        r = subprocess.run([os.path.join(scripts, "flow-curves"), root, os.path.join(root, "figures")],
                           capture_output=True, text=True)
        if r.returncode != 0 or expect not in r.stdout:
            fail(f"flow-curves on the made-up {name} root: exit {r.returncode}, expected '{expect}': {r.stdout} {r.stderr}")
    print("check_sweep: flow-curves names the stresses where the stress-controlled rate falls, and a monotonic curve")


if __name__ == "__main__":
    main()
