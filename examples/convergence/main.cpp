// lubdyn-convergence: error against run time of Euler and the mid-point predictor-corrector
// on a smooth two-sphere problem (two unequal spheres passing each other in shear with squeeze
// lubrication in range throughout), against a reference at a 16× smaller step.
#include <lubdyn/simulation/simulation.hpp>
#include <lubdyn/solver/cholmod_solver.hpp>

#include <chrono>
#include <cstdio>

namespace {

using namespace lubdyn;

Configuration<3> passing_pair() {
    Configuration<3> c{LeesEdwardsBox<3>(Vec3(30, 30, 30)), {}};
    c.particles.position = {Vec3(16.5, 14.2, 15), Vec3(13.5, 15.8, 15.3)};
    c.particles.radius = {1.0, 1.4};
    return c;
}

template <class Scheme>
std::pair<Vec3, double> run(double dt) {
    const auto t0 = std::chrono::steady_clock::now();
    Simulation sim(passing_pair(), Lubrication<SqueezeOnly>{.delta = 1e-3, .max_gap = 8.0}, Frictionless{}, Scheme{},
                   FixedStep{.dt = dt}, CholmodSolver({.threads = 1}));
    sim.run_to_strain(2.0);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return {sim.box().separation(sim.positions()[0], sim.positions()[1]), seconds};
}

}  // namespace

int main() {
    const Vec3 reference = run<PredictorCorrector>(0.02 / 256).first;
    std::printf("# final separation r_j - r_i after strain 2; reference: predictor-corrector, dt = %.3g\n", 0.02 / 256);
    std::printf("%-20s %10s %14s %10s %12s\n", "scheme", "dt", "error (a)", "ratio", "run time s");
    for (int scheme = 0; scheme < 2; ++scheme) {
        double previous = 0.0;
        for (double dt = 0.04; dt > 0.0012; dt /= 2.0) {
            const auto [r, seconds] = scheme == 0 ? run<Euler>(dt) : run<PredictorCorrector>(dt);
            const double error = (r - reference).norm();
            std::printf("%-20s %10.5f %14.3e %10.2f %12.4f\n", scheme == 0 ? "euler" : "predictor-corrector", dt, error,
                        previous > 0 ? previous / error : 0.0, seconds);
            previous = error;
        }
    }
}
