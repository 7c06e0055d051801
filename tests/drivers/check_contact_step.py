#!/usr/bin/python3
"""ctest: lubdyn-contact-step-dump and lubdyn-contact-step-existence.

    check_contact_step.py SHEAR DUMP EXISTENCE WORK

On a short run (N = 40, phi = 0.55, mu = 1): the dumped mobility is symmetric positive definite,
and a common translation moves no contact point relative to another; on three spheres, a rigid
rotation and the imposed flow move the contact points as E∞·r + gap (ω × n) says. The
generalized Jacobian matches central differences away from edges. The step's equations, on one contact with a diagonal Delassus operator, give the backward-Euler
springs' closed form (pressed or open; sticking below the bound, with or without a stretch, on
it above), the same at
k_n = 1e5 and 1e9. On the dumped state, frictionless steps exist up to --dt-max at every k_n
(their step minimizes a convex potential), as do steps at mu = 1, k_n = 1e9, with the bound of the
start's normal forces (also convex), and a rigid step at mu = 0.3 meets the conditions of a
consistent end independently checked. Bad input is refused by name.
"""
import importlib.machinery
import importlib.util
import os
import shutil
import subprocess
import sys

import numpy as np


def fail(msg):
    sys.exit(f"check_contact_step: {msg}")


def load_module(path):
    loader = importlib.machinery.SourceFileLoader("contact_step_existence", path)
    spec = importlib.util.spec_from_loader(loader.name, loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


def one_contact(m, kn, mu, overlap, stretch, W, g=(2e-3, 5e-3, 5e-3), dt=1e-3):
    """Newton's step on one contact against the closed form; returns the forces."""
    G = np.diag(g)
    step = m.ContactStep(G, np.array(W, float), np.array([1.2]), np.array([overlap]), np.array([stretch], float),
                         kn, mu, dt)
    x, _, ok = m.newton(step, np.zeros(3))
    if not ok:
        fail(f"one contact, k_n {kn}, mu {mu}: Newton did not converge")
    cn, ct = 1.0 / (kn * 1.2 * dt), 2.0 / (kn * 1.2 * dt)
    lam_n = max(0.0, (overlap / dt - W[0]) / (g[0] + cn))
    trial = (np.array(stretch) / dt + np.array(W[1:])) / (g[1] + ct)
    lam_t = trial if np.linalg.norm(trial) <= mu * lam_n else mu * lam_n * trial / np.linalg.norm(trial)
    want = np.concatenate([[lam_n], lam_t])
    if not np.allclose(x, want, rtol=1e-8, atol=1e-9 * max(1.0, np.abs(want).max())):
        fail(f"one contact, k_n {kn}, mu {mu}, W {W}: {x} against the closed form {want}")
    return x


def kinematics(m):
    """J and the flow's contact velocities against rigid motions, on three spheres in free space."""
    x = np.array([[0.0, 0.0, 0.0], [2.3, 0.4, -0.2], [2.9, 2.7, 0.5]])
    a = np.array([1.0, 1.4, 1.0])
    pairs = np.array([[i, j, *(x[j] - x[i]), a[i], a[j], 0, 0, 0] for i, j in ((0, 1), (1, 2), (0, 2))])
    zero = np.zeros((18, 18))
    flow = m.contact_frames(zero, np.zeros(18), pairs)[1].reshape(-1, 3)
    omega = np.array([0.3, -0.7, 0.4])
    rotation = np.concatenate([np.concatenate([np.cross(omega, xi), omega]) for xi in x])
    rotated = m.contact_frames(zero, rotation, pairs)[1].reshape(-1, 3) - flow
    E = np.array([[0.0, 0.5, 0.0], [0.5, 0.0, 0.0], [0.0, 0.0, 0.0]])  # E∞ and Ω∞ of u∞ = y e_x
    omega_flow = np.array([0.0, 0.0, -0.5])
    for c, (i, j) in enumerate(((0, 1), (1, 2), (0, 2))):
        r = x[j] - x[i]
        n = r / np.linalg.norm(r)
        gap = np.linalg.norm(r) - a[i] - a[j]
        # A rigid rotation moves j's contact point relative to i's by gap ω × n; the flow by
        # E∞·r + gap Ω∞ × n. Compare in the frame's invariants: the normal part and the length.
        for got, want, what in ((rotated[c], gap * np.cross(omega, n), "a rigid rotation"),
                                (flow[c], E @ r + gap * np.cross(omega_flow, n), "the imposed flow")):
            if abs(got[0] - want @ n) > 1e-12 or abs(np.linalg.norm(got) - np.linalg.norm(want)) > 1e-12:
                fail(f"pair {i}-{j}: {what} moves the contact point by {got} (frame), expected {want} (lab)")


def jacobian_by_differences(m):
    """The generalized Jacobian against central differences, on a random problem away from edges."""
    rng = np.random.default_rng(3)
    nc = 5
    B = rng.normal(size=(3 * nc, 3 * nc))
    G = 1e-3 * (B @ B.T / (3 * nc) + np.eye(3 * nc))
    W = rng.normal(scale=0.3, size=3 * nc)
    step = m.ContactStep(G, W, np.full(nc, 1.2), rng.uniform(-1e-3, 3e-3, nc), rng.normal(scale=1e-3, size=(nc, 2)),
                         1e6, 1.0, 1e-3)
    checked = 0
    for _ in range(40):
        x = rng.normal(scale=200.0, size=3 * nc)
        x[0::3] = np.abs(x[0::3])
        _, _, _, _, _, nm, tm = step.pieces(x)
        if np.abs(nm).min() < 1.0 or np.abs(tm).min() < 1.0:
            continue  # too near an edge for differences
        _, J = step.residual(x, True)
        h = 1e-5
        D = np.column_stack([(step.residual(x + h * e)[0] - step.residual(x - h * e)[0]) / (2 * h) for e in np.eye(3 * nc)])
        if np.abs(D - J).max() > 1e-6 * max(1.0, np.abs(J).max()):
            fail(f"the Jacobian differs from central differences by {np.abs(D - J).max():.2e}")
        checked += 1
    if checked < 10:
        fail(f"only {checked} random points away from edges")


def main():
    shear, dump, existence, work = sys.argv[1:5]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    run = os.path.join(work, "run")
    subprocess.run([shear, "--n", "40", "--phi", "0.55", "--mu", "1", "--seed", "1", "--strain", "0.3", "--quiet",
                    "--out", run], check=True, stdout=subprocess.DEVNULL)
    prefix = os.path.join(work, "state")
    subprocess.run([dump, os.path.join(run, "checkpoint.lubdyn"), prefix], check=True, stdout=subprocess.DEVNULL)
    m = load_module(existence)

    mobility, vh, pairs = m.load(prefix)
    if mobility.shape != (240, 240) or len(pairs) == 0:
        fail(f"dump: mobility {mobility.shape}, {len(pairs)} pairs")
    if np.abs(mobility - mobility.T).max() > 1e-10 * np.abs(mobility).max():
        fail("dump: the mobility is not symmetric")
    np.linalg.cholesky(0.5 * (mobility + mobility.T))  # raises unless positive definite
    G, W, abar, overlap, stretch = m.contact_frames(mobility, vh, pairs)
    if (overlap > 0).sum() == 0:
        fail("dump: no pair in contact")
    translation = np.tile([0.3, -0.2, 0.7, 0.0, 0.0, 0.0], 40)
    J_translation = m.contact_frames(np.zeros_like(mobility), translation, pairs)[1]
    flow_only = m.contact_frames(np.zeros_like(mobility), np.zeros_like(vh), pairs)[1]
    if np.abs(J_translation - flow_only).max() > 1e-12:
        fail("a common translation moves contact points relative to each other")

    kinematics(m)
    jacobian_by_differences(m)
    for kn in (1e5, 1e9):
        one_contact(m, kn, 1.0, 1e-4 * 1e5 / kn, [0.0, 0.0], [-0.2, 0.0, 0.0])        # pressed, no slide
        one_contact(m, kn, 1.0, 1e-4 * 1e5 / kn, [2e-5 * 1e5 / kn, -1e-5 * 1e5 / kn], [-0.2, 0.01, 0.0])  # stretched, sticks
        one_contact(m, kn, 1.0, -1e-3, [0.0, 0.0], [0.5, 0.1, 0.0])                 # opening: no force
        one_contact(m, kn, 1.0, 1e-4 * 1e5 / kn, [0.0, 0.0], [-0.2, 0.05, 0.0])     # sticks
        one_contact(m, kn, 0.1, 1e-4 * 1e5 / kn, [0.0, 0.0], [-0.2, 3.0, -1.0])     # slides on the bound

    step = m.ContactStep(G, W, abar, np.where(overlap > 0, 0.0, overlap), 0.0 * stretch, np.inf, 0.3, 1e-3)
    x, _, ok = m.newton(step, np.zeros(3 * len(abar)))
    if not ok:
        fail("rigid contacts at mu = 0.3: Newton did not converge")
    X, w = x.reshape(-1, 3), step.W.reshape(-1, 3) + (step.GS @ x).reshape(-1, 3)
    scale = np.abs(X).max()
    end_gap = np.where(overlap > 0, 0.0, -overlap) + 1e-3 * w[:, 0]
    if X[:, 0].min() < -1e-9 * scale or end_gap.min() < -1e-9:
        fail(f"rigid: a normal force {X[:, 0].min()} or an end gap {end_gap.min()} below zero")
    if np.abs(X[:, 0] * end_gap).max() > 1e-8 * scale:
        fail("rigid: a pressed contact does not close")
    t = np.linalg.norm(X[:, 1:], axis=1)
    if (t - 0.3 * X[:, 0]).max() > 1e-9 * scale:
        fail("rigid: a tangential force outside the cone")
    sticks = t < 0.3 * X[:, 0] * (1 - 1e-6)
    if np.abs(w[sticks, 1:]).max() > 1e-8 * np.abs(w).max():
        fail("rigid: a sticking contact slides")
    slides = (~sticks) & (X[:, 0] > 1e-9 * scale)
    if slides.any() and (np.einsum("ij,ij->i", w[slides, 1:], X[slides, 1:]) < 0).any():
        fail("rigid: a sliding contact's force is not along its sliding")

    r = subprocess.run([existence, prefix, "--k-state", "1e5", "--mu", "0", "--kn", "1e7,inf"], capture_output=True, text=True)
    print(r.stdout)
    if r.returncode != 0 or r.stdout.count("reached --dt-max") != 2:
        fail(f"frictionless steps should exist up to --dt-max at k_n 1e7 and rigid: {r.stdout} {r.stderr}")
    # With the start's bound (Tresca within the step) the step is convex: it exists at mu = 1 too.
    r = subprocess.run([existence, prefix, "--k-state", "1e5", "--mu", "1", "--kn", "1e9", "--bound", "start"],
                       capture_output=True, text=True)
    print(r.stdout)
    if r.returncode != 0 or "reached --dt-max" not in r.stdout:
        fail(f"a step with the start's bound should exist up to --dt-max at k_n 1e9: {r.stdout} {r.stderr}")
    r = subprocess.run([existence, prefix, "--k-state", "-1"], capture_output=True, text=True)
    if r.returncode == 0 or "--k-state" not in r.stderr:
        fail(f"--k-state -1 was not refused by name: {r.stderr}")
    print("check_contact_step: all checks passed")


if __name__ == "__main__":
    main()
