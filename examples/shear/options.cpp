// lubdyn-shear's command line: every option, its default and its check (CLI11).
#include "options.hpp"

#include "protocol.hpp"

#include <CLI/CLI.hpp>

namespace shear {

namespace {

// The default d_max for an integrator and k_n (units k₀): shear.hpp's value at k_n ≤ 10⁵, shrunk
// as 1/k_n above it, as the paper does, because a contact sticks only while its tangential
// stretch stays below μ F_n/k_t ∝ 1/k_n (at k_n = 10⁷ a step of 4×10⁻³ slid most contacts,
// docs/precision.md). Under --stress the implicit springs take the explicit value too: there the
// springs are stiffer in the simulation's units (k_n σa reads k_n η_r/(6π) k₀ at the state's
// rate) and 4×10⁻³ biased η_r low by 1.4–2.9× at σ = 100 F0/a² (docs/thickening.md).
double default_dmax(bool implicit_springs, bool stress_controlled, double kn) {
    const double at_1e5 = implicit_springs && !stress_controlled ? implicit_default_dmax : explicit_default_dmax;
    return kn > 1e5 ? at_1e5 * (1e5 / kn) : at_1e5;
}

}  // namespace

std::optional<int> parse_options(int argc, const char* const* argv, Params& p, std::ostream& out, std::ostream& err) {
    CLI::App app{"lubdyn-shear: rate- or stress-controlled simple shear of a dense suspension (lubrication + contacts).\n"
                 "Units: lengths a (small radius), time 1/shear rate, stiffness k0 = 6 pi eta0 a shear-rate; with "
                 "--repulsion or --critical-load forces in F0, stiffness F0/a, time 6 pi eta0 a^2/F0."};
    app.option_defaults()->always_capture_default();
    app.add_option("--dim", p.dim, "2 (monolayer) or 3")->check(CLI::IsMember({2, 3}));
    app.add_option("--n", p.n, "number of particles (ignored with --config)");
    app.add_option("--phi", p.phi, "volume fraction (3D, <= 0.62) or area fraction (2D, <= 0.80)");
    app.add_option("--size-ratio", p.size_ratio, "large/small radius");
    app.add_option("--volume-ratio", p.volume_ratio, "total volume of large/small particles");
    app.add_option("--mu", p.mu, "friction coefficient; 0 selects the frictionless law");
    app.add_option("--kn", p.kn, "normal contact stiffness, units k0");
    app.add_option("--kt", p.kt, "tangential contact stiffness, units k0")->default_str("kn/2");
    app.add_option("--repulsion", p.repulsion,
                   "amplitude F_R0 of the exponential repulsion F_R0 (a_i a_j/(a_i + a_j)) exp(-h/lambda) on the surface gap h, units F0/a; "
                   "with --critical-load, makes F0 the unit of force and the rate a variable (docs/thickening.md)")
        ->default_str("0 (none)");
    app.add_option("--debye", p.debye, "Debye length lambda of the repulsion, units a, in (0, 1]");
    app.add_option("--critical-load", p.critical_load,
                   "critical load F_CL, units F0: a contact is frictionless below it, Coulomb with "
                   "|F_t| <= mu (F_n - F_CL) above (needs --mu > 0)")
        ->default_str("0 (plain Coulomb)");
    auto* rate = app.add_option("--rate", p.rate,
                   "rate control: the shear rate, units F0/(6 pi eta0 a^2) (needs --repulsion or --critical-load)")
        ->default_str("1 without a force scale");
    app.add_option("--stress", p.stress,
                   "stress control: the shear stress sigma_xy, units F0/a^2; the rate is solved for at every step "
                   "(needs --repulsion or --critical-load)")
        ->default_str("off")
        ->excludes(rate);
    app.add_option("--protocol", p.protocol,
                   "a TOML file of [[segment]] tables, each a rate = (F0/(6 pi eta0 a^2)) or a stress = (F0/a^2) held "
                   "for strain = (accumulated) or time = (6 pi eta0 a^2/F0), one after the other from strain 0 (needs "
                   "--repulsion or --critical-load; docs/histories.md); --strain defaults to their total strain")
        ->excludes(rate)
        ->excludes("--stress")
        ->default_str("none");
    app.add_option("--jammed-after", p.jammed_after,
                   "stress control: where the forces alone carry the imposed stress the rate is held at 1e-3 of the "
                   "state's hydrodynamic rate while the contacts relax (docs/thickening.md); this many consecutive "
                   "held steps stop the run as shear-jammed (exit code 4), with its files");
    app.add_flag("--scale-stiffness", p.scale_stiffness,
                 "--kn and --kt in units of 6 pi eta0 a gammadot under --rate and of sigma_xy a under --stress, so that "
                 "overlaps keep their size across rates or stresses (the reference code's practice)");
    app.add_option("--delta", p.delta, "lubrication regularization delta (reduced gap)");
    app.add_option("--max-gap", p.max_gap, "lubrication range xi_max (reduced gap)");
    auto* dmax = app.add_option("--dmax", p.dmax, "largest displacement per step, units a")
                     ->default_str("4e-3 with implicit springs (not under --stress), else 5e-4; times 1e5/kn above kn = 1e5");
    app.add_option("--dt", p.dt, "a fixed step instead of --dmax's rule, units of strain (1/shear rate), in (0, 1]")
        ->default_str("off");
    auto* integrator = app.add_option("--integrator", p.integrator,
                   "euler, pc (mid-point predictor-corrector) or implicit (Euler with linearly implicit contact springs)")
        ->check(CLI::IsMember({"euler", "pc", "implicit"}))
        ->default_str("implicit at mu > 0, euler at mu = 0");
    app.add_option("--lubrication", p.lubrication,
                   "squeeze, tangential, or none (Stokes drag only: no pair hydrodynamics, no contact dashpot)")
        ->check(CLI::IsMember({"squeeze", "tangential", "none"}));
    auto* strain = app.add_option("--strain", p.strain, "total strain to run (accumulated: the clock runs on where the flow turns)");
    app.add_option("--seed", p.seed, "random seed of the initial configuration");
    auto* config = app.add_option("--config", p.config, "start from this configuration file instead of generating one");
    auto* checkpoint = app.add_option("--checkpoint", p.checkpoint,
                   "resume from this checkpoint (configuration, contact states, clock and parameters), e.g. a run's "
                   "checkpoint.lubdyn")
        ->excludes(config);
    app.add_flag("--force", p.force,
                 "resume a checkpoint although a physics parameter (dim, lubrication, delta, max-gap, contact law, mu, "
                 "kn, kt) differs from the run that wrote it");
    app.add_flag("--append", p.append,
                 "continue the run in its own --out: keep the rows of rheology.csv (and pair snapshots) before the "
                 "checkpoint's strain and add to them, instead of starting the folder anew (no row for a start off the "
                 "output grid)")
        ->needs(checkpoint);
    app.add_option("--out", p.out, "output folder");
    app.add_option("--every", p.every, "output interval in strain");
    app.add_option("--reverse-at", p.reverse_at,
                   "reverse the flow (the rate's sign) at these accumulated strains, each a multiple of --every: the row "
                   "there is the state before, the next step the first one back (rate control; docs/histories.md)")
        ->default_str("none");
    app.add_option("--reverse-every", p.reverse_every,
                   "reverse the flow every this much accumulated strain, a multiple of --every (cyclic reversal); 0: never");
    app.add_option("--oscillate", p.oscillate,
                   "oscillatory shear gamma0 sin(omega t) of this strain amplitude gamma0, a multiple of --every, in the "
                   "rate-independent model (no force scale): the flow turns at accumulated strains gamma0, 3 gamma0, ...; "
                   "G', G'' per cycle in oscillation.csv, units eta0 omega (docs/histories.md); 0: steady shear")
        ->default_str("0");
    app.add_option("--cycles", p.cycles, "with --oscillate: run this many cycles (strain 4 gamma0 cycles) instead of --strain")
        ->default_str("0 (--strain)")
        ->excludes(strain);
    app.add_option("--steady-from", p.steady_from, "strain (from the start) where steady-state averages begin")
        ->default_str("strain/2");
    app.add_option("--sample", p.sample,
                   "strain between samples of the steady-state averages and angular distributions (the stress "
                   "is computed only on sampled and output steps); 0 samples every step")
        ->default_str("every/10");
    app.add_option("--threads", p.threads,
                   "threads for the assembly of R_FU, the sparse Cholesky (OpenMP and OpenBLAS) and conjugate gradients");
    app.add_option("--solver", p.solver,
                   "auto: reuse below 500 particles (3000 unknowns; 1000 particles with --lubrication squeeze), "
                   "cg from there on; "
                   "reuse: PCG preconditioned with an earlier Cholesky factor; "
                   "cg: conjugate gradients with a block-Jacobi preconditioner and no factor (a factorization "
                   "answers a solve that misses 1000 iterations); amg: conjugate gradients preconditioned with hypre's "
                   "BoomerAMG through PETSc (builds with PETSc only); direct: a fresh Cholesky factorization every solve")
        ->check(CLI::IsMember({"auto", "reuse", "cg", "amg", "direct"}));
    app.add_option("--tolerance", p.tolerance,
                   "relative residual of the iterative solves (reuse, cg, auto), in (0, 1e-3]");
    app.add_option("--skin", p.skin, "neighbour-list skin, units a");
    app.add_flag("--pair-snapshots", p.pair_snapshots, "write per-pair normal forces and N1 contributions at each output");
    app.add_option("--dump", p.dump,
                   "write a GSD trajectory (trajectory.gsd: OVITO, freud, gsd.hoomd) every DUMP strain, a multiple of "
                   "--every; 0: none")
        ->default_str("0");
    app.add_flag("--quiet", p.quiet, "no progress line");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e, out, err);
    }
    // The defaults that depend on other options (docs/parameters.md).
    if (integrator->count() == 0) p.integrator = p.mu > 0.0 ? "implicit" : "euler";
    if (p.cycles > 0 && p.oscillate > 0.0) p.strain = 4.0 * p.oscillate * p.cycles;
    if (!p.protocol.empty()) {
        try {
            p.segments = read_protocol(p.protocol);
        } catch (const std::exception& e) {
            err << e.what() << '\n';
            return 1;
        }
        if (strain->count() == 0) {  // to the protocol's end: its total from a start at strain 0
            p.strain = 0.0;
            for (const auto& g : p.segments) {
                if (g.time > 0.0) {
                    err << "--protocol " << p.protocol << ": a protocol with segments of time needs --strain (how far to run)\n";
                    return 1;
                }
                p.strain += g.strain;
            }
            p.to_protocol_end = true;
        }
    }
    if (dmax->count() == 0) p.dmax = default_dmax(p.integrator == "implicit", p.stress > 0.0, p.kn);
    return std::nullopt;
}

}  // namespace shear
