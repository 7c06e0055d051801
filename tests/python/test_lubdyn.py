"""The Python module against lubdyn-shear's own files and against the physics it reports.

Run by ctest (test `python`) with PYTHONPATH at the build tree's python/ and LUBDYN_SHEAR the
lubdyn-shear of the same build."""

import csv
import json
import math
import os
import pathlib
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import lubdyn

SHEAR = os.environ.get("LUBDYN_SHEAR", "lubdyn-shear")
# The direct solver: the reused factor refactorizes by the clock (when its iterations have cost
# more than a factorization), so that only the direct one's runs are equal bit for bit.
SMALL = dict(n=150, phi=0.56, mu=1.0, strain=0.02, every=0.01, solver="direct", quiet=True)


def shear_cli(out, **options):
    subprocess.run([SHEAR] + lubdyn._arguments(dict(options, out=out)), check=True, stdout=subprocess.DEVNULL)
    return (out / "rheology.csv").read_bytes()


def test_a_run_from_python_writes_lubdyn_shears_rows_bit_for_bit(tmp_path):
    run = lubdyn.ShearRun(out=tmp_path / "py", **SMALL)
    seen = []
    run.run(callback=lambda r: seen.append((r.strain, r.rheology()["eta_r"], r.positions.copy())))
    assert run.finished and run.done
    cli = shear_cli(tmp_path / "cli", **SMALL)
    assert (tmp_path / "py" / "rheology.csv").read_bytes() == cli
    # The rows in memory are the file's numbers, and the callback saw each row's state.
    rows = list(csv.reader(cli.decode().splitlines()))
    assert rows[0] == lubdyn.columns() == run.columns()
    written = np.array([[float(v) if v != "null" else math.nan for v in r] for r in rows[1:]])
    np.testing.assert_array_equal(run.rows, written)
    assert [s for s, _, _ in seen] == list(written[1:, 0])
    assert [e for _, e, _ in seen] == list(written[1:, rows[0].index("eta_r")])


def test_stepping_and_reading_the_state_between_rows_change_no_row(tmp_path):
    run = lubdyn.ShearRun(out=tmp_path / "py", **SMALL)
    while not run.done:
        run.step()
        run.contacts(), run.particle_stresses(), run.rheology(), run.velocities  # the state's, not the step's
    run.finish()
    assert (tmp_path / "py" / "rheology.csv").read_bytes() == shear_cli(tmp_path / "cli", **SMALL)


def test_the_state_as_arrays_sums_to_the_reported_stress(tmp_path):
    run = lubdyn.ShearRun(out=tmp_path, **dict(SMALL, strain=0.05))
    run.run(until=0.03)
    assert not run.done and 0.03 <= run.strain < 0.03 + 1e-3
    n = run.n
    lx, ly, lz = run.box_lengths
    x, a = run.positions, run.radii
    assert x.shape == (n, 3) and a.shape == (n,) and not x.flags.writeable
    assert np.all((x >= 0) & (x < [lx, ly, lz])) and set(np.round(a, 12)) == {1.0, 1.4}
    assert run.positions is x  # one copy per state
    r = run.rheology()
    # σ = 2η₀E∞ + Σ (hydro + contact) / V (MODEL.md section 7): η_r = 1 + Σ S_xy / V.
    s = run.particle_stresses()
    volume = lx * ly * lz
    assert 1 + s["hydro"][:, 0, 1].sum() / volume == pytest.approx(r["eta_r_hydro"], rel=1e-10)
    assert s["contact"][:, 0, 1].sum() / volume == pytest.approx(r["eta_r_contact"], rel=1e-10, abs=1e-12)
    c = run.contacts()
    assert len(c["i"]) == r["contacts"] > 0
    assert np.all(c["gap"] <= 0) and np.all(c["i"] < c["j"])
    assert np.mean(c["sliding"]) == pytest.approx(r["sliding_fraction"])
    # The normal force repels along the line of centres; the tangential one is normal to it.
    # (pairs across the sheared y boundary left out: their x image moves with the offset)
    rij = x[c["j"]] - x[c["i"]]
    inside = np.abs(rij[:, 1]) < ly / 2
    rij = rij[inside] - np.round(rij[inside] / [lx, ly, lz]) * [lx, 0, lz]
    fn, ft = c["normal_force"][inside], c["tangential_force"][inside]
    unit = rij / np.linalg.norm(rij, axis=1)[:, None]
    assert len(unit) > 0
    assert np.all(np.einsum("ij,ij->i", fn, unit) < 0)
    assert np.allclose(np.einsum("ij,ij->i", ft, unit), 0, atol=1e-9 * np.abs(fn).max())
    assert run.velocities.shape == run.angular_velocities.shape == (n, 3)
    x_before = x.copy()
    run.step()
    assert run.positions is not x and np.array_equal(x, x_before)  # the old array stays as it was
    assert run.options["integrator"] == "implicit" and run.options["dmax"] == 4e-3


def test_the_averages_are_the_summarys_means(tmp_path):
    run = lubdyn.ShearRun(out=tmp_path, **dict(SMALL, strain=0.06, every=0.005))
    run.run()
    means = json.loads((tmp_path / "summary.json").read_text())["means"]
    averages = run.averages()
    assert list(averages) == lubdyn.columns()[4:] == list(means)  # after strain, time, dt, steps
    for name, m in means.items():
        assert averages[name]["batches"] == m["batches"] > 0
        for key in ("mean", "error"):
            got = averages[name][key]
            assert math.isnan(got) if m[key] is None else got == m[key]
    assert averages["eta_r"]["mean"] > 1 and 0 < averages["sliding_fraction"]["mean"] < 1


def test_files_in_the_existing_formats(tmp_path):
    gsd_hoomd = pytest.importorskip("gsd.hoomd")
    with lubdyn.ShearRun(out=tmp_path / "run", **SMALL) as run:
        run.run(until=0.01)
        run.write_config(tmp_path / "state.conf")
        run.write_checkpoint(tmp_path / "state.lubdyn")
        trajectory = lubdyn.Trajectory(tmp_path / "t.gsd")
        trajectory.write(run)
        positions = run.positions
    assert (tmp_path / "run" / "summary.json").exists()
    c = lubdyn.read_config(tmp_path / "state.conf")
    np.testing.assert_array_equal(c["positions"], positions)
    lubdyn.Trajectory(tmp_path / "t.gsd", append=True).write(run)
    with gsd_hoomd.open(str(tmp_path / "t.gsd")) as t:
        assert len(t) == 2 and t[0].particles.N == SMALL["n"]
    # The checkpoint resumes as lubdyn-shear's does.
    again = lubdyn.ShearRun(checkpoint=tmp_path / "state.lubdyn", out=tmp_path / "resumed", strain=0.01, quiet=True,
                            solver="direct")
    assert again.strain == pytest.approx(0.01) and again.n == SMALL["n"]


def test_bad_options_raise_python_errors_naming_them(tmp_path):
    with pytest.raises(ValueError, match=r"phi.*0\.9"):
        lubdyn.ShearRun(phi=0.9, out=tmp_path)
    with pytest.raises(ValueError, match="integrator"):
        lubdyn.ShearRun(integrator="rk4", out=tmp_path)
    with pytest.raises(TypeError, match="'no_such'.*critical_load"):
        lubdyn.ShearRun(no_such=1, out=tmp_path)
    assert "--critical-load" in lubdyn.ShearRun.__doc__
    with pytest.raises(ValueError, match="rate"):
        lubdyn.ShearRun(rate=2.0, out=tmp_path)
    with pytest.raises(TypeError, match="takes a value"):
        lubdyn.ShearRun(mu=True, out=tmp_path)
    with pytest.raises(TypeError, match="is a flag"):
        lubdyn.ShearRun(quiet=1, out=tmp_path)
    assert lubdyn._arguments(dict(quiet=np.bool_(True), phi=np.float64(0.56), reverse_at=[1, 2.5])) == [
        "--quiet", "--phi", "0.56", "--reverse-at", "1", "2.5"]
    with pytest.raises(RuntimeError, match="nope.conf"):
        lubdyn.ShearRun(config=tmp_path / "nope.conf", out=tmp_path)
    run = lubdyn.ShearRun(out=tmp_path, **SMALL)
    run.run()
    with pytest.raises(RuntimeError, match="finished"):
        run.step()


def test_ctrl_c_stops_after_the_current_step_with_the_state_intact(tmp_path):
    run = lubdyn.ShearRun(out=tmp_path, **dict(SMALL, strain=5.0, every=0.001))
    called = []
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        run.run(callback=lambda r: called.append(r.strain))
    timer.join()
    assert 0 < run.strain < 5.0 and not run.finished
    # The callback ran after each row up to the interrupt (which may fall inside a callback).
    assert called and set(called) <= set(run.rows[:, 0]) and run.rows[-1, 0] - called[-1] <= 1.5e-3
    steps = run.steps
    run.step()  # the run goes on
    assert run.steps == steps + 1
    rows_before = len(run.rows)
    called.clear()
    run.run(until=run.strain + 0.01, callback=lambda r: called.append(r.strain))
    assert called == list(run.rows[rows_before:, 0])  # a callback for every row written
    run.finish()
    assert "stopped at strain" in (tmp_path / "summary.json").read_text()


def test_the_gil_is_released_while_stepping(tmp_path):
    run = lubdyn.ShearRun(out=tmp_path, **dict(SMALL, n=300, strain=0.2))
    worker = threading.Thread(target=run.run)
    worker.start()
    refused = 0
    deadline = time.monotonic() + 60
    # Another thread runs while a step does, and its reads are refused then, not racing it.
    while worker.is_alive() and refused == 0 and time.monotonic() < deadline:
        try:
            run.positions
        except RuntimeError as e:
            assert "another thread" in str(e)
            refused += 1
    worker.join()
    assert refused > 0 and run.finished


def test_the_flow_curve_example_runs_and_draws(tmp_path):
    pytest.importorskip("matplotlib")
    script = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python" / "flow_curve.py"
    done = subprocess.run([sys.executable, script, "--n", "40", "--strain", "0.04", "--rates", "0.03", "3", "--out",
                           tmp_path], check=True, capture_output=True, text=True)
    table = [line.split() for line in done.stdout.splitlines() if line[:1].isdigit()]
    assert [float(t[0]) for t in table] == [0.03, 3.0]
    assert float(table[1][4]) > float(table[0][4])  # eta_r: thicker at the higher rate
    assert (tmp_path / "flow_curve.png").stat().st_size > 0


def test_a_reversal_from_python(tmp_path):
    run = lubdyn.ShearRun(out=tmp_path, **dict(SMALL, every=0.005, reverse_at=[0.01]))
    run.run()
    columns = run.columns()
    assert columns[-2:] == ["signed_strain", "direction"] and run.rows.shape[1] == len(columns)
    signed, direction = run.rows[:, -2], run.rows[:, -1]
    np.testing.assert_allclose(signed, [0, 0.005, 0.01, 0.005, 0], atol=1e-12)
    assert list(direction) == [1, 1, 1, -1, -1]
    assert (tmp_path / "rheology.csv").read_text().splitlines()[0].split(",") == columns


def test_oscillation_from_python(tmp_path):
    options = dict(SMALL, every=0.005, oscillate=0.005, cycles=2)
    del options["strain"]  # cycles sets it
    run = lubdyn.ShearRun(out=tmp_path, **options)
    assert run.options["strain"] == 0.04
    run.run()
    columns = run.columns()
    assert columns[-4:] == ["signed_strain", "direction", "phase", "scaled_rate"]
    phase = run.rows[:, columns.index("phase")]
    np.testing.assert_allclose(run.rows[:, columns.index("signed_strain")], 0.005 * np.sin(phase), atol=1e-12)
    cycles = np.genfromtxt(tmp_path / "oscillation.csv", delimiter=",", names=True)
    assert list(cycles["cycle"]) == [0, 1] and np.all(cycles["G_loss"] > 0)
    with pytest.raises(ValueError, match="cycles"):
        lubdyn.ShearRun(out=tmp_path / "refused", **dict(SMALL, cycles=2))


def test_a_protocol_from_python(tmp_path):
    protocol = tmp_path / "steps.toml"
    protocol.write_text("[[segment]]\nrate = 0.5\nstrain = 0.01\n[[segment]]\nstress = 1\nstrain = 0.01\n")
    run = lubdyn.ShearRun(out=tmp_path / "run", **dict(SMALL, mu=0.0, repulsion=1.0, every=0.005, protocol=protocol,
                                                       strain=None))
    assert run.options["strain"] == 0.02
    run.run()
    columns = run.columns()
    assert columns[-1] == "segment" and list(run.rows[:, -1]) == [0, 0, 0, 1, 1]
    np.testing.assert_allclose(run.rows[3:, columns.index("shear_stress")], 1.0, rtol=1e-9)
