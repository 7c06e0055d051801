#!/bin/bash
# The reference code's stress-controlled check run with the repulsion, rerun with lubdyn-shear
# and compared row by row (docs/thickening.md, "Against the reference code"):
#   examples/thickening/reference_check.sh CHECK_DIR [LUBDYN_SHEAR]
# CHECK_DIR is the reference code's check/ folder (confs/D3N200VF0.45Bidi1.4_0.5Cubic_1.dat and
# reference/data_D3N200VF0.45Bidi1.4_0.5Cubic_1_repulsive_stress_stress5r.dat are read). The run:
# N = 200, phi = 0.45, repulsion F_R0 = 1 with lambda = 0.05, delta = 0.01, xi_max = 0.5,
# predictor-corrector at d_max 5e-3, strain 0.004 (its parameter file repulsive_stress.txt).
# Its configuration has the gradient along z: it is read with y and z swapped. Its stress and
# viscosity leave out the solvent (its viscosity column is lubdyn's eta_r - 1 and its imposed
# stress the particles' share), so lubdyn runs at the reference's rate and the rate the
# reference's rule gives, 6 pi sigma/(eta_r - 1), is compared with its rate column.
set -eu
check=${1:?usage: reference_check.sh CHECK_DIR [LUBDYN_SHEAR]}
S=${2:-build/release/examples/shear/lubdyn-shear}
conf=$check/confs/D3N200VF0.45Bidi1.4_0.5Cubic_1.dat
ref=$check/reference/data_D3N200VF0.45Bidi1.4_0.5Cubic_1_repulsive_stress_stress5r.dat
out=${OUT:-reference-check}
mkdir -p "$out"
python3 - "$conf" "$out/start.conf" <<'EOF'
import sys
lines = [l.split() for l in open(sys.argv[1]) if l.strip()]
head = lines[1][1:]  # '# np1 np2 vf lx ly lz vf1 vf2 disp' and its values
lx, ly, lz, disp = float(head[3]), float(head[4]), float(head[5]), float(head[8])
rows = [l for l in lines[2:] if not l[0].startswith("#")]
with open(sys.argv[2], "w") as f:
    f.write(f"lubdyn-config 1\nbox {lx!r} {lz!r} {ly!r}\nstrain {disp / lz!r}\nparticles {len(rows)}\n")
    for x, y, z, r in (l[:4] for l in rows):
        f.write(f"{x} {z} {y} {r}\n")
EOF
# The reference's rate at strain 0 (its first row), its imposed particle stress (column 14).
read -r rate sigma < <(awk '!/^#/ {print $3, $14; exit}' "$ref")
OMP_NUM_THREADS=1 "$S" --config "$out/start.conf" --repulsion 1 --debye 0.05 --rate "$rate" --mu 1 \
    --kn 530.516 --kt 265.258 --delta 0.01 --max-gap 0.5 --integrator pc --dmax 5e-3 \
    --strain 0.004 --every 0.001 --sample 0 --quiet --out "$out/run" > /dev/null
python3 - "$ref" "$out/run/rheology.csv" "$sigma" <<'EOF'
import csv, math, sys
ref = {}
for line in open(sys.argv[1]):
    if line.startswith("#"):
        continue
    c = line.split()
    ref[round(float(c[1]), 6)] = (float(c[2]), float(c[4]), float(c[14]), float(c[15]))
sigma = float(sys.argv[3])
print("strain  rate(ref, lubdyn)      eta_r-1(ref, lubdyn, rel.diff)   N1(ref, lubdyn)      N2(ref, lubdyn)")
for r in csv.DictReader(open(sys.argv[2])):
    g = round(float(r["strain"]), 6)
    if g == 0 or g not in ref:  # the reference's first row holds only the rate
        continue
    rate, eta, n1, n2 = ref[g]
    e = float(r["eta_r"]) - 1
    print(f"{g:.3f}  {rate:.5f} {6 * math.pi * sigma / e:.5f}   {eta:.5f} {e:.5f} {e / eta - 1:+.2e}"
          f"   {n1:+.5f} {float(r['N1']):+.5f}   {n2:+.5f} {float(r['N2']):+.5f}")
EOF
