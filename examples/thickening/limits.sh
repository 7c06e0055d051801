#!/bin/bash
# The limits of critical-load friction against the rate-independent runs, and stress control,
# at phi = 0.56, N = 150, one seed per call (docs/thickening.md, "Results"):
#   examples/thickening/limits.sh SEED [LUBDYN_SHEAR]
# Writes one folder per run into the current directory and their times into times.txt.
S=${2:-build/release/examples/shear/lubdyn-shear}
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
seed=${1:-1}
common="--n 150 --phi 0.56 --strain 2 --steady-from 1 --every 0.02 --integrator implicit --dmax 4e-3 --kn 1e5 --seed $seed --quiet"
run() { name=$1; shift; /usr/bin/time -f "$name %e s %M KB" $S $common "$@" --out $name-s$seed > /dev/null 2>> times.txt; }
run mu0 --mu 0
run mu1 --mu 1
run rate0.0025 --mu 1 --critical-load 1 --rate 0.0025 --scale-stiffness
run rate3 --mu 1 --critical-load 1 --rate 3 --scale-stiffness
for s in 0.01 0.3 3 100; do run stress$s --mu 1 --critical-load 1 --stress $s --scale-stiffness; done
