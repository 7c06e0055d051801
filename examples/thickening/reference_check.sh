#!/bin/bash
# The reference code's two check runs with the repulsion, rerun with lubdyn-shear and compared
# row by row (docs/thickening.md, "Against the reference code"):
#   examples/thickening/reference_check.sh CHECK_DIR [LUBDYN_SHEAR]
# CHECK_DIR is the reference code's check/ folder. Both runs: N = 200, phi = 0.45, repulsion
# F_R0 = 1 with lambda = 0.05, xi_max = 0.5, mu = 1, predictor-corrector at d_max 5e-3, strain
# 0.004, a row every 0.001.
# - stress-controlled (parameter file repulsive_stress.txt): from confs/D3N200VF0.45Bidi1.4_0.5Cubic_1.dat,
#   delta = 0.01, k_n = 530.516 and k_t = 265.258 F0/a; compared with
#   reference/data_D3N200VF0.45Bidi1.4_0.5Cubic_1_repulsive_stress_stress5r.dat.
# - rate-controlled at rate 0.2 (repulsive.txt): from the first frame of
#   reference/par_D3N200VF0.45Bidi1.4_0.5Cubic_1_repulsive_rate0.2r*.dat (its particle positions,
#   6 digits; the run's own start is a binary file), delta = 0.01 (the output's: the stored
#   repulsive.txt says 1e-3, whose lubrication part of eta_r - 1 is 6.6 % above the output's),
#   k_n = 10^4 and k_t = 6000 F0/a; compared with
#   reference/data_D3N200VF0.45Bidi1.4_0.5Cubic_1_repulsive_rate0.2r.dat.
# The reference has the gradient along z: its positions are read with y and z swapped. Its stress
# and viscosity leave out the solvent (its viscosity column is lubdyn's eta_r - 1, its imposed
# stress the particles' share), so the stress-controlled run is rerun at the reference's rate at
# strain 0 and the rate the reference's rule gives, 6 pi sigma/(eta_r - 1), is compared with its
# rate column. lubdyn's eta_r - 1 comes out 0.11 % above the reference's: the reference's
# stresslet of a rotating sphere takes Y^M where Jeffrey's Y^H belongs, which differs for unequal
# spheres only (docs/thickening.md, "Against the reference code").
set -eu
check=${1:?usage: reference_check.sh CHECK_DIR [LUBDYN_SHEAR]}
S=${2:-build/release/examples/shear/lubdyn-shear}
ref=$check/reference/data_D3N200VF0.45Bidi1.4_0.5Cubic_1
out=${OUT:-reference-check}
mkdir -p "$out/stress" "$out/rate"

# lubdyn's configuration from a reference configuration: conf FILE (its .dat start) or par FILE
# (the first frame of a particle file).
convert() {
    python3 - "$@" <<'EOF'
import sys
kind, src, dst = sys.argv[1:]
lines = [l.split() for l in open(src)]
if kind == "conf":  # '# np1 np2 vf lx ly lz vf1 vf2 disp', then 'x y z a' rows
    head = lines[1][1:]
    lx, ly, lz, disp = float(head[3]), float(head[4]), float(head[5]), float(head[8])
    rows = [(l[0], l[1], l[2], l[3]) for l in lines[2:] if l and not l[0].startswith("#")]
else:  # '# Lx 13.9626' lines, then frames headed '# strain disp rate ...' of 'i a x y z ...' rows
    box = {l[1]: float(l[2]) for l in lines if len(l) == 3 and l[0] == "#" and l[1] in ("Lx", "Ly", "Lz")}
    lx, ly, lz = box["Lx"], box["Ly"], box["Lz"]
    first = next(k for k, l in enumerate(lines) if len(l) >= 4 and l[0] == "#" and l[1][0].isdigit())
    disp = float(lines[first][2])
    rows = []
    for l in lines[first + 1:]:
        if not l or l[0] == "#":
            break
        rows.append((l[2], l[3], l[4], l[1]))
with open(dst, "w") as f:
    f.write(f"lubdyn-config 1\nbox {lx!r} {lz!r} {ly!r}\nstrain {disp / lz!r}\nparticles {len(rows)}\n")
    for x, y, z, a in rows:
        f.write(f"{x} {z} {y} {a}\n")
EOF
}

# Prints the reference's rows (time, strain, rate, viscosity and its parts, N1, N2) beside
# lubdyn's rheology.csv: compare REFERENCE RHEOLOGY SIGMA (SIGMA: the imposed particle stress of
# a stress-controlled run, 0 for a rate-controlled one).
compare() {
    python3 - "$@" <<'EOF'
import csv, math, sys
ref = {}
for line in open(sys.argv[1]):
    if line.startswith("#"):
        continue
    c = line.split()
    ref[round(float(c[1]), 6)] = [float(c[k]) for k in (2, 4, 5, 8, 9, 14, 15)]
sigma = float(sys.argv[3])
print("strain  rate(ref, lubdyn)   eta_r-1(ref, lubdyn, rel.diff)   N1(ref, lubdyn)      N2(ref, lubdyn)"
      "      parts of eta_r-1 (ref, lubdyn): lubrication | repulsion virial | its velocities' stresslets")
rows = list(csv.DictReader(open(sys.argv[2])))
for r in rows:  # the reference counts strain from its start, lubdyn from the box's offset
    g = round(float(r["strain"]) - float(rows[0]["strain"]), 6)
    if g == 0 or g not in ref:  # the reference's first row holds only the rate
        continue
    rate, eta, lub, xf, gu, n1, n2 = ref[g]
    e = float(r["eta_r"]) - 1
    own_gu = float(r["eta_r_contact_lubrication"])
    own_rate = 6 * math.pi * sigma / e if sigma else float(r["rate"])
    print(f"{g:.3f}  {rate:.5f} {own_rate:.5f}   {eta:.5f} {e:.5f} {e / eta - 1:+.2e}"
          f"   {n1:+.5f} {float(r['N1']):+.5f}   {n2:+.5f} {float(r['N2']):+.5f}"
          f"   {lub:.5f} {float(r['eta_r_hydro']) - 1:.5f} | {xf:+.6f} {float(r['eta_r_contact']) - own_gu:+.6f}"
          f" | {gu:+.6f} {own_gu:+.6f}")
EOF
}

common=(--repulsion 1 --debye 0.05 --mu 1 --max-gap 0.5 --integrator pc --dmax 5e-3 --strain 0.004 --every 0.001
        --sample 0 --quiet)

echo "stress-controlled (repulsive_stress.txt):"
convert conf "$check/confs/D3N200VF0.45Bidi1.4_0.5Cubic_1.dat" "$out/stress/start.conf"
# The reference's rate at strain 0 (its first row) and its imposed particle stress (column 14).
# Some versions of the file leave both 0 in the first row: then the rate at strain 0 is
# extrapolated linearly from the next two rows and the stress is the next row's.
read -r rate sigma < <(awk '!/^#/ { r[n] = $3; s[n++] = $14 }
    END { if (r[0] > 0) print r[0], s[0]; else printf "%.6g %s\n", 2 * r[1] - r[2], s[1] }' "${ref}_repulsive_stress_stress5r.dat")
OMP_NUM_THREADS=1 "$S" --config "$out/stress/start.conf" "${common[@]}" --rate "$rate" --kn 530.516 --kt 265.258 \
    --delta 0.01 --out "$out/stress/run" > /dev/null
compare "${ref}_repulsive_stress_stress5r.dat" "$out/stress/run/rheology.csv" "$sigma"

echo "rate-controlled (repulsive.txt):"
par=$(ls "$check"/reference/par_D3N200VF0.45Bidi1.4_0.5Cubic_1_repulsive_rate0.2r*.dat | head -1)
convert par "$par" "$out/rate/start.conf"
OMP_NUM_THREADS=1 "$S" --config "$out/rate/start.conf" "${common[@]}" --rate 0.2 --kn 10000 --kt 6000 \
    --delta 1e-2 --out "$out/rate/run" > /dev/null
compare "${ref}_repulsive_rate0.2r.dat" "$out/rate/run/rheology.csv" 0
