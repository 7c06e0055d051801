"""One lubdyn-shear run from a checkpoint, as the cost scripts of this folder measure it: one
thread (OpenMP and OpenBLAS), its own output folder, and the child's own peak memory."""
import json
import os
import subprocess
import sys


def run_from_checkpoint(shear, checkpoint, strain, every, options, folder):
    """Runs `shear --checkpoint CHECKPOINT --strain STRAIN --every EVERY OPTIONS --out FOLDER`
    and returns its summary.json with `peak_MB` (the run's peak resident memory) added.
    Exits with the run's messages if it fails."""
    cmd = [shear, "--checkpoint", checkpoint, "--strain", repr(strain), "--every", repr(every), "--quiet",
           "--out", folder] + list(options)
    with open(folder + ".err", "w+") as log:
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=log,
                                env=dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1"))
        _, status, usage = os.wait4(proc.pid, 0)  # the child's own peak memory
        log.seek(0)
        err = log.read()
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"{os.path.basename(sys.argv[0])}: {' '.join(cmd)} failed:\n{err}")
    with open(os.path.join(folder, "summary.json")) as f:
        summary = json.load(f)
    summary["peak_MB"] = usage.ru_maxrss / 1024
    return summary
