#!/usr/bin/python3
"""The cost of a step in a flow history against a steady run at the same state (issue 39).

  benchmarks/histories/cost.py build/test/examples/shear/lubdyn-shear [--n 150] [--repeats 3]

From one checkpoint of a steady run (N particles, phi = 0.56, the driver's defaults, direct
solver so that runs are reproducible), in turns, `--repeats` times each:

- oscillation's bookkeeping: a steady run of STRAIN against `--oscillate STRAIN`, whose only
  turning point is the run's end, so that both take the same steps through the same states
  (checked: rheology.csv's first 90 columns equal), for mu = 0 and mu = 1, from a steady run of
  4 STRAIN (a whole cycle's strain, so that the oscillation starts at a cycle's start);
- a protocol's boundaries: `--critical-load 1 --rate 1` against `--protocol` of segments of
  rate 1, one per output row (a boundary and a new solve of the state at every row: the worst
  case), which again takes the same steps.

Each wall time is the run's own (summary.json: from its start to its closing files). Prints steps
per second and strain per hour of each run and the history's overhead, (its seconds per step) /
(the steady run's) - 1, the median over the pairs. Set OMP_NUM_THREADS=OPENBLAS_NUM_THREADS=1.
"""
import argparse
import json
import pathlib
import statistics
import subprocess
import tempfile


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("shear", help="lubdyn-shear")
    parser.add_argument("--n", type=int, default=150)
    parser.add_argument("--phi", type=float, default=0.56)
    parser.add_argument("--strain", type=float, default=0.4, help="each timed run's strain")
    parser.add_argument("--every", type=float, default=0.01)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    base = ["--n", str(args.n), "--phi", str(args.phi), "--every", str(args.every), "--solver", "direct", "--quiet"]

    def run(args_, out):
        subprocess.run([args.shear] + args_ + ["--out", str(out)], check=True, capture_output=True, text=True)
        s = json.loads((out / "summary.json").read_text())
        return s["steps"], s["wall_time_s"]

    def rows(out):
        return [",".join(line.split(",")[:90]) for line in (out / "rheology.csv").read_text().splitlines()]

    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        protocol = tmp / "rows.toml"
        # Segments from strain 0 over the start's strain and the timed run's.
        segments = round(args.strain / args.every)
        protocol.write_text(f"[[segment]]\nrate = 1\nstrain = {args.every!r}\n" * (2 * segments))
        cases = []
        for mu in ("0", "1"):
            physics = base + ["--mu", mu]
            start = tmp / f"start_mu{mu}"
            # A cycle of --oscillate STRAIN is 4 STRAIN: the start's clock is a cycle's start.
            run(physics + ["--strain", str(4 * args.strain)], start)
            resume = physics + ["--checkpoint", str(start / "checkpoint.lubdyn"), "--strain", str(args.strain)]
            cases.append((f"oscillation's bookkeeping, mu = {mu}", resume, resume + ["--oscillate", str(args.strain)]))
        physics = base + ["--mu", "1", "--critical-load", "1"]
        start = tmp / "start_rate"
        run(physics + ["--rate", "1", "--strain", str(args.strain)], start)
        resume = physics + ["--checkpoint", str(start / "checkpoint.lubdyn"), "--strain", str(args.strain)]
        cases.append((f"a protocol boundary at each of {segments} rows, mu = 1", resume + ["--rate", "1"],
                      resume + ["--protocol", str(protocol), "--force"]))
        for name, steady_args, history_args in cases:
            overheads = []
            print(f"{name}:")
            for k in range(args.repeats):
                steady, other = tmp / f"steady{k}", tmp / f"history{k}"
                s_steps, s_wall = run(steady_args, steady)
                h_steps, h_wall = run(history_args, other)
                if s_steps != h_steps or rows(steady)[1:] != rows(other)[1:]:
                    raise SystemExit(f"{name}: the two runs did not take the same steps ({s_steps}, {h_steps})")
                overheads.append((h_wall / h_steps) / (s_wall / s_steps) - 1.0)
                for label, steps, wall in (("steady ", s_steps, s_wall), ("history", h_steps, h_wall)):
                    print(f"  {label}  {steps} steps in {wall:.3f} s: {steps / wall:.1f} steps/s, "
                          f"{3600 * args.strain / wall:.0f} strain/h")
            print(f"  overhead: median {100 * statistics.median(overheads):+.2f} % over {args.repeats} pairs "
                  f"({', '.join(f'{100 * o:+.2f}' for o in overheads)} %)")


if __name__ == "__main__":
    main()
