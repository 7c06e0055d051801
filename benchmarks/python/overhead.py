#!/usr/bin/python3
"""The Python module's overhead on a stepped run: the same run from lubdyn-shear and from Python
(`run.step()` in a Python loop, with a callback at every output row that reads the state's
rheology, positions and averages), in turns, several times each. Both take their wall time from
the run's own summary.json (from the start of the run to its closing files), so the Python
loop, its callbacks and the GIL's release and return are inside it; generation and the first
solve are not.

  PYTHONPATH=build/test/python benchmarks/python/overhead.py build/test/examples/shear/lubdyn-shear

Prints steps per second and strain per hour of each run and the overhead, (Python's seconds per
step)/(lubdyn-shear's) − 1, median over the pairs. Set OMP_NUM_THREADS=OPENBLAS_NUM_THREADS=1.
"""
import argparse
import json
import pathlib
import statistics
import subprocess
import tempfile

import lubdyn


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("shear", help="lubdyn-shear of the same build")
    parser.add_argument("--n", type=int, default=150)
    parser.add_argument("--phi", type=float, default=0.56)
    parser.add_argument("--strain", type=float, default=0.5)
    parser.add_argument("--every", type=float, default=0.02)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    options = dict(n=args.n, phi=args.phi, strain=args.strain, every=args.every, quiet=True)

    def summary(out):
        s = json.loads((out / "summary.json").read_text())
        return s["steps"], s["wall_time_s"], s["final_strain"]

    overheads = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.repeats):
            cli = pathlib.Path(tmp) / f"cli{k}"
            subprocess.run([args.shear] + lubdyn._arguments(dict(options, out=cli)), check=True,
                           stdout=subprocess.DEVNULL)
            py = pathlib.Path(tmp) / f"py{k}"
            run = lubdyn.ShearRun(out=py, **options)
            seen = []

            def callback(r):
                seen.append((r.rheology()["eta_r"], r.positions[0, 0], r.averages()["eta_r"]["mean"]))

            while not run.done:
                if run.step():
                    callback(run)
            run.finish()
            rows = {}
            for name, out in (("lubdyn-shear", cli), ("python", py)):
                steps, wall, strain = summary(out)
                rows[name] = wall / steps
                print(f"{name:13s} run {k}: {steps} steps in {wall:.2f} s: {steps / wall:.1f} steps/s, "
                      f"{strain / wall * 3600:.0f} strain/h")
            overheads.append(rows["python"] / rows["lubdyn-shear"] - 1)
            print(f"  overhead {100 * overheads[-1]:+.2f} % ({len(seen)} callbacks)")
    print(f"median overhead over {args.repeats} pairs: {100 * statistics.median(overheads):+.2f} % "
          f"(spread {100 * min(overheads):+.2f} … {100 * max(overheads):+.2f} %)")


if __name__ == "__main__":
    main()
