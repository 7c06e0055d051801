#!/usr/bin/python3
"""ctest: trajectories read by python3-gsd (an independent reader) are the simulation's.

    check_trajectory.py PROBE SHEAR MOVIE WORK

PROBE (trajectory_probe) runs a dense frictional suspension through a wrap of the Lees-Edwards
tilt in 3D and 2D, writing trajectory.gsd with io::GsdTrajectory and the simulation's own
values as JSON. Read back with gsd.hoomd, every frame has the simulation's strain, step,
positions (HOOMD's centred, tilted cell), radii, velocities and angular velocities to float
precision; its bonds are the contacts, each touching; the box's tilt gives every contact the
separation the simulation computes through its Lees-Edwards images; and a pair's separation
does not jump between the frames on either side of the tilt's wrap. Then lubdyn-shear --dump
on a monolayer: frames on the dump grid, a resumed --append run continues the trajectory
without repeating frames, and scripts/movie draws a PNG of a frame (and an mp4 where ffmpeg is).
"""
import json
import math
import os
import shutil
import subprocess
import sys

import gsd.hoomd
import numpy as np


def fail(msg):
    sys.exit(f"check_trajectory: {msg}")


def min_image(d, box, dims):
    """HOOMD's nearest image of separations d (rows) in a triclinic box (Lx, Ly, Lz, xy, xz, yz)."""
    lx, ly, lz, xy, xz, yz = box
    d = np.array(d, dtype=float)
    if dims == 3:
        n = np.round(d[:, 2] / lz)
        d[:, 0] -= n * xz * lz
        d[:, 1] -= n * yz * lz
        d[:, 2] -= n * lz
    n = np.round(d[:, 1] / ly)
    d[:, 0] -= n * xy * ly
    d[:, 1] -= n * ly
    d[:, 0] -= np.round(d[:, 0] / lx) * lx
    return d


def check_probe(probe, dim, work):
    path, truth = os.path.join(work, f"probe{dim}.gsd"), os.path.join(work, f"probe{dim}.json")
    subprocess.run([probe, str(dim), path, truth], check=True)
    with open(truth) as f:
        frames = json.load(f)
    traj = gsd.hoomd.open(path, "rb")
    if len(traj) != len(frames) or len(frames) < 5:
        fail(f"{dim}D: {len(traj)} frames in the file, {len(frames)} written")
    tilts, previous = [], None
    for k, (frame, sim) in enumerate(zip(traj, frames)):
        p = np.array(sim["particles"])
        L = np.array(sim["lengths"])
        box = frame.configuration.box
        if frame.log["lubdyn/strain"][0] != sim["strain"] or frame.configuration.step != sim["steps"]:
            fail(f"{dim}D frame {k}: strain/step {frame.log['lubdyn/strain'][0]}/{frame.configuration.step}, "
                 f"simulation {sim['strain']}/{sim['steps']}")
        if frame.configuration.dimensions != dim or frame.particles.N != len(p):
            fail(f"{dim}D frame {k}: dimensions {frame.configuration.dimensions}, N {frame.particles.N}")
        offset = (sim["offset"] % L[0] + 0.5 * L[0]) % L[0] - 0.5 * L[0]
        if abs(box[3] - offset / L[1]) > 1e-6:
            fail(f"{dim}D frame {k}: tilt {box[3]}, offset/L_y {offset / L[1]}")
        tilts.append(box[3])
        # Positions: the same points, centred on the box, wrapped into its tilted cell.
        x = frame.particles.position.astype(float)
        centred = p[:, :3] - 0.5 * L
        if dim == 2:
            centred[:, 2] = 0.0
        if np.abs(min_image(x - centred, box, dim)).max() > 1e-5 * L.max():
            fail(f"{dim}D frame {k}: positions differ from the simulation's beyond float precision")
        inside = np.abs(x[:, 0] - box[3] * x[:, 1]) <= 0.5 * box[0] * (1 + 1e-6)
        if not inside.all() or (np.abs(x[:, 1]) > 0.5 * box[1] * (1 + 1e-6)).any():
            fail(f"{dim}D frame {k}: positions outside the tilted cell")
        if dim == 2 and np.abs(x[:, 2]).max() != 0.0:
            fail("2D: z is not 0")
        for name, got, want in (("diameter", frame.particles.diameter, 2 * p[:, 3]),
                                ("velocity", frame.particles.velocity, p[:, 4:7]),
                                ("angular velocity", frame.log["particles/angular_velocity"], p[:, 7:10])):
            if np.abs(got - want).max() > 1e-6 * max(1.0, np.abs(want).max()):
                fail(f"{dim}D frame {k}: {name} differs from the simulation's beyond float precision")
        # Bonds are the contacts, each touching; the box's tilt gives their Lees-Edwards separations.
        contacts = np.array(sim["contacts"]).reshape(-1, 5)
        if frame.bonds.N != len(contacts) or (frame.bonds.N and (frame.bonds.group != contacts[:, :2]).any()):
            fail(f"{dim}D frame {k}: {frame.bonds.N} bonds, {len(contacts)} contacts")
        if frame.bonds.N:
            g = frame.bonds.group
            sep = min_image(x[g[:, 1]] - x[g[:, 0]], box, dim)
            if np.abs(sep - contacts[:, 2:5]).max() > 1e-4:
                fail(f"{dim}D frame {k}: the tilted box's separations differ from the simulation's Lees-Edwards images")
            reach = 0.5 * (frame.particles.diameter[g[:, 0]] + frame.particles.diameter[g[:, 1]])
            if (np.linalg.norm(sep, axis=1) > reach * (1 + 1e-6)).any():
                fail(f"{dim}D frame {k}: a bond joins particles that do not touch")
        # Every pair's separation changes by its motion between frames, across the wrap too: a
        # wrong image would move it by a box length or the offset (several a).
        if previous is not None:
            pairs = frame.pairs.group
            before = min_image(previous[1][pairs[:, 1]] - previous[1][pairs[:, 0]], previous[0], dim)
            after = min_image(x[pairs[:, 1]] - x[pairs[:, 0]], box, dim)
            jump = np.linalg.norm(after - before, axis=1).max()
            if jump > 1.0:
                fail(f"{dim}D frames {k - 1}-{k}: a pair's separation jumps by {jump}")
        previous = (box, x)
    if not (max(tilts) > 0.45 and min(tilts) < -0.45):
        fail(f"{dim}D: the frames do not cross the tilt's wrap (tilts {tilts})")
    print(f"check_trajectory: {dim}D: {len(frames)} frames equal the simulation's, across the tilt's wrap "
          f"({max(tilts):.3f} -> {min(tilts):.3f})")


def check_driver(shear, movie, work):
    out = os.path.join(work, "mono")
    scene = ["--dim", "2", "--n", "60", "--phi", "0.75", "--mu", "0.5", "--every", "0.01", "--dump", "0.02",
             "--solver", "direct", "--quiet", "--out", out]
    r = subprocess.run([shear] + scene + ["--strain", "0.04"], capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"lubdyn-shear --dump failed: {r.stderr}")
    shutil.copy(os.path.join(out, "checkpoint.lubdyn"), os.path.join(work, "mono.lubdyn"))
    r = subprocess.run([shear, "--checkpoint", os.path.join(work, "mono.lubdyn"), "--append"] + scene + ["--strain", "0.04"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"lubdyn-shear --append --dump failed: {r.stderr}")
    strains = [f.log["lubdyn/strain"][0] for f in gsd.hoomd.open(os.path.join(out, "trajectory.gsd"), "rb")]
    if not np.allclose(strains, [0.0, 0.02, 0.04, 0.06, 0.08], atol=1e-12):
        fail(f"frames at strains {strains}, expected 0, 0.02, ..., 0.08 (a resumed run continues the file)")
    bad = subprocess.run([shear, "--dump", "0.015", "--every", "0.01", "--out", os.path.join(work, "bad")],
                         capture_output=True, text=True)
    if bad.returncode == 0 or "dump" not in bad.stderr:
        fail(f"--dump 0.015 with --every 0.01 was not refused by name: {bad.stderr}")
    png = os.path.join(work, "frame.png")
    r = subprocess.run([movie, out, png], capture_output=True, text=True)
    if r.returncode != 0 or not os.path.getsize(png) > 1000:
        fail(f"scripts/movie did not draw {png}: {r.stderr}")
    if shutil.which("ffmpeg"):
        mp4 = os.path.join(work, "movie.mp4")
        r = subprocess.run([movie, out, mp4], capture_output=True, text=True)
        if r.returncode != 0 or not os.path.getsize(mp4) > 1000:
            fail(f"scripts/movie did not make {mp4}: {r.stderr}")
    print(f"check_trajectory: lubdyn-shear --dump: frames at {strains}, continued by --append; the movie script drew "
          f"a frame{' and an mp4' if shutil.which('ffmpeg') else ''}")


def main():
    probe, shear, movie, work = sys.argv[1:5]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    check_probe(probe, 3, work)
    check_probe(probe, 2, work)
    check_driver(shear, movie, work)


if __name__ == "__main__":
    main()
