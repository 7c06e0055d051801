#!/bin/bash
# The two limits of critical-load friction (F_CL = F0, mu = 1, no repulsion) against the
# rate-independent runs, one seed per call (docs/thickening.md, "Results"):
#   PHI=0.54 KN_HIGH=7.3e5 examples/thickening/limits.sh SEED [LUBDYN_SHEAR]
# sigma = 1e-2 F_CL/a^2 against the frictionless run (k_n = 1e5 in both: sigma a and
# 6 pi eta0 a gammadot), sigma = 1e2 against the mu = 1 run at k_n = KN_HIGH in 6 pi eta0 a
# gammadot: the stress run's k_n = 1e5 sigma a expressed at its rate (1e5 sigma/gammadot, with
# gammadot its mean rate), so that both have the same stiffness relative to the stress.
# ONLY="mu0 mu1" runs only those (the stress-controlled ones are also tasks of flow_curve.toml).
# Writes one folder per run into the current directory and their times into times.txt.
S=${2:-build/release/examples/shear/lubdyn-shear}
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
seed=${1:-1}
phi=${PHI:-0.56}
common="--n 150 --phi $phi --strain 2 --steady-from 1 --every 0.02 --integrator implicit --seed $seed --quiet"
run() {
    name=$1; shift
    [[ -z "${ONLY:-}" || " $ONLY " == *" $name "* ]] || return 0
    /usr/bin/time -f "$name %e s %M KB" $S $common "$@" --out $name-phi$phi-s$seed > /dev/null 2>> times.txt
}
run mu0 --mu 0 --kn 1e5
run mu1 --mu 1 --kn "${KN_HIGH:-1e5}"
run stress0.01 --mu 1 --critical-load 1 --stress 0.01 --scale-stiffness --kn 1e5
run stress100 --mu 1 --critical-load 1 --stress 100 --scale-stiffness --kn 1e5
