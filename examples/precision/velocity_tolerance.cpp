// lubdyn-velocity-tolerance: the error of the velocities and of the stress that the PCG
// tolerance of --solver reuse leaves, along a trajectory from a steady state, against a fresh
// direct solve of the same system at every step. Explicit Euler with Coulomb friction (the
// default scheme of lubdyn-shear).
//
//     lubdyn-velocity-tolerance CHECKPOINT [--mu 1] [--kn 1e5] [--steps 300] [--tolerances 1e-4,...]
//
// Prints, per tolerance: the mean and largest relative error of V = U − U∞, of η_r and of N₁
// (errors relative to |η_r|, since N₁ crosses zero), the PCG iterations per solve and the
// milliseconds per step of the run itself (the reference solves are not timed). its/step counts
// the PCG iterations of a step: its solve of V and the solve of V_H that the stress of every
// step asks for.
#include <lubdyn/io/config_file.hpp>
#include <lubdyn/simulation/simulation.hpp>
#include <lubdyn/solver/cholmod_solver.hpp>
#include <lubdyn/solver/reused_factorization.hpp>
#include <lubdyn/stress/observables.hpp>
#include <lubdyn/stress/stress.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <sstream>

using namespace lubdyn;

int main(int argc, char** argv) {
    std::string checkpoint;
    double mu = 1.0, kn = 1e5, dmax = 5e-4;
    int steps = 300;
    std::vector<double> tolerances{1e-4, 1e-6, 1e-8, 1e-10, 1e-12};
    CLI::App app{"lubdyn-velocity-tolerance: velocity and stress errors left by the PCG tolerance of --solver reuse"};
    app.add_option("checkpoint", checkpoint, "a steady state (lubdyn-shear's checkpoint.lubdyn)")->required();
    app.add_option("--mu", mu, "friction coefficient")->capture_default_str();
    app.add_option("--kn", kn, "normal stiffness, units k0")->capture_default_str();
    app.add_option("--dmax", dmax, "largest displacement per step, units a")->capture_default_str();
    app.add_option("--steps", steps, "steps per tolerance")->capture_default_str()->check(CLI::PositiveNumber);
    app.add_option("--tolerances", tolerances, "PCG relative residuals")->delimiter(',')->capture_default_str();
    CLI11_PARSE(app, argc, argv);
    try {
        const io::CheckpointRecord start = io::read_checkpoint(checkpoint);
        const Lubrication<SqueezeTangential> lub{};
        const Coulomb law{.kn = kn, .kt = kn / 2, .mu = mu};
        std::printf("%-10s %12s %12s %12s %12s %12s %12s %10s %9s\n", "tolerance", "V mean", "V max", "eta_r mean",
                    "eta_r max", "N1 mean", "N1 max", "its/step", "ms/step");
        for (const double tol : tolerances) {
            auto config = io::from_record<3>(start.config, checkpoint);
            if (start.clock) config.box.restore_offset(start.clock->offset);
            Simulation sim(std::move(config), lub, law, Euler{}, MaxDisplacement{.d_max = dmax},
                           ReusedFactorization<CholmodSolver>({.tolerance = tol}, CholmodSolver{}));
            ContactHistory<Coulomb::State> states;
            for (const auto& c : start.contacts) states.push_back({c.i, c.j}, {c.xi});
            sim.restore_contact_states(states);
            double v_sum = 0, v_max = 0, e_sum = 0, e_max = 0, n_sum = 0, n_max = 0, seconds = 0;
            const std::size_t its0 = sim.velocity_solver().linear_solver().iterations();
            const std::size_t solves0 = sim.velocity_solver().linear_solver().pcg_solves();
            for (int k = 0; k < steps; ++k) {
                const auto t0 = std::chrono::steady_clock::now();
                sim.step();
                seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                // The same system solved afresh: V_H = R_FU⁻¹ R_FE:E∞, V_C = R_FU⁻¹ F_C.
                VelocitySolver<3, SqueezeTangential, CholmodSolver> direct(lub);
                direct.update(sim.box(), sim.positions(), sim.radii(), sim.pairs());
                const Eigen::VectorXd vh = direct.velocities();
                Eigen::MatrixXd vc = sim.contact_force();
                direct.solve(vc);
                const Eigen::VectorXd v = vh + vc.col(0);
                const double ev = (sim.velocity() - v).norm() / v.norm();
                const Rheology got = rheology(stress_of(sim).total());
                const Rheology ref = rheology(compute_stress(lub, sim.box(), sim.positions(), sim.radii(), sim.pairs(), vh,
                                                             Eigen::VectorXd(vc.col(0)), contact_forces_of(sim)).total());
                const double ee = std::abs(got.eta_r - ref.eta_r) / std::abs(ref.eta_r);
                const double en = std::abs(got.N1 - ref.N1) / std::abs(ref.eta_r);
                v_sum += ev, e_sum += ee, n_sum += en;
                v_max = std::max(v_max, ev), e_max = std::max(e_max, ee), n_max = std::max(n_max, en);
            }
            const auto& solver = sim.velocity_solver().linear_solver();
            const double its = static_cast<double>(solver.iterations() - its0) /
                               std::max<double>(1.0, static_cast<double>(solver.pcg_solves() - solves0));
            std::printf("%-10.0e %12.3g %12.3g %12.3g %12.3g %12.3g %12.3g %10.1f %9.2f\n", tol, v_sum / steps, v_max,
                        e_sum / steps, e_max, n_sum / steps, n_max, its, 1e3 * seconds / steps);
            std::fflush(stdout);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "lubdyn-velocity-tolerance: %s\n", e.what());
        return 1;
    }
}
