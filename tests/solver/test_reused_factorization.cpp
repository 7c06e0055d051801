#include <lubdyn/init/random_bidisperse.hpp>
#include <lubdyn/simulation/simulation.hpp>
#include <lubdyn/solver/cholmod_solver.hpp>
#include <lubdyn/solver/conjugate_gradient.hpp>
#include <lubdyn/solver/reused_factorization.hpp>

#include <catch2/catch.hpp>

#include <array>
#include <span>
#include <tuple>

using namespace lubdyn;

TEST_CASE("reused factorization: PCG solutions match fresh direct solves along a trajectory", "[solver]") {
    const auto c = init::random_bidisperse<3>({.n = 120, .phi = 0.56, .seed = 13});
    Simulation direct(c, Lubrication<SqueezeTangential>{}, Coulomb{}, Euler{}, FixedStep{.dt = 2e-4});
    Simulation reused(c, Lubrication<SqueezeTangential>{}, Coulomb{}, Euler{}, FixedStep{.dt = 2e-4},
                      ReusedFactorization<CholmodSolver>({.tolerance = 1e-12}));
    for (int k = 0; k < 60; ++k) {
        direct.step();
        reused.step();
        const Eigen::VectorXd a = direct.velocity(), b = reused.velocity();
        REQUIRE((a - b).norm() < 1e-8 * a.norm());
    }
    const auto& s = reused.velocity_solver().linear_solver();
    CHECK(s.pcg_solves() > 0);
    CHECK(s.factorizations() < 61);  // factors were reused
    CHECK(s.iterations() > 0);
}

using CgWithFallback = WithFallback<ConjugateGradient, CholmodSolver>;

TEMPLATE_TEST_CASE("iterative solvers: at the default tolerance V stays within it of a direct solve along a trajectory",
                   "[solver]", ReusedFactorization<CholmodSolver>, CgWithFallback) {
    // Each step's V against a fresh direct solve of the same state (not a second trajectory,
    // which a chaotic flow would carry away): the error follows the tolerance (docs/precision.md
    // measures 0.4–0.9 × it on average at N = 500, 18 × at worst for the reused factor), and
    // the split too.
    const double tolerance = ReusedFactorization<CholmodSolver>::Options{}.tolerance;
    REQUIRE(ConjugateGradient::Options{}.tolerance == tolerance);  // the defaults tested are one
    const auto c = init::random_bidisperse<3>({.n = 150, .phi = 0.57, .seed = 15});
    Simulation sim(c, Lubrication<SqueezeTangential>{}, Coulomb{}, Euler{}, MaxDisplacement{.d_max = 5e-4}, TestType{});
    double worst = 0.0;
    for (int k = 0; k < 150; ++k) {
        sim.step();
        VelocitySolver<3, SqueezeTangential, CholmodSolver> direct;
        direct.update(sim.box(), sim.positions(), sim.radii(), sim.pairs());
        const Eigen::VectorXd v = direct.velocities(sim.contact_force());
        worst = std::max(worst, (sim.velocity() - v).norm() / v.norm());
        if (k % 50 == 49) {
            const Eigen::VectorXd vh = direct.velocities();
            CHECK((sim.velocity_hydro() - vh).norm() < 100.0 * tolerance * vh.norm());
        }
    }
    INFO("largest relative error of V " << worst << " at tolerance " << tolerance);
    CHECK(worst < 100.0 * tolerance);
    CHECK(worst > 0.0);  // the solves were iterative
    const auto& s = sim.velocity_solver().linear_solver();
    if constexpr (requires { s.fallbacks(); }) {
        CHECK(s.fallbacks() == 0);
        CHECK(s.iterative().iterations() > 0);
    } else {
        CHECK(s.pcg_solves() > 0);  // how many depends on timings
    }
}

TEMPLATE_TEST_CASE("iterative solvers: a relaxed column is solved only to its looser tolerance, the others to theirs",
                   "[solver]", ReusedFactorization<CholmodSolver>, CgWithFallback) {
    // Two solvers through the same two configurations; the second solve of one relaxes its
    // second column 10³-fold (stress control's forces column, ShearSystem::solve).
    const auto c = init::random_bidisperse<3>({.n = 80, .phi = 0.5, .seed = 14});
    PairList<3> list;
    list.build(c.box, c.particles.position, c.particles.radius);
    auto moved = c;
    for (std::size_t k = 0; k < moved.particles.size(); ++k) {
        moved.particles.position[k] = moved.box.wrap(moved.particles.position[k] + 0.002 * Vec3(std::cos(k), std::sin(k), 0.5));
    }
    REQUIRE_FALSE(list.needs_rebuild(moved.box, moved.particles.position));
    const double tolerance = 1e-6, relaxed = 1e3;
    auto iterations = [](const auto& s) {
        if constexpr (requires { s.fallbacks(); }) return s.iterative().iterations();
        else return s.iterations();
    };
    auto solve_moved = [&](std::span<const double> relaxation) {
        VelocitySolver<3, SqueezeTangential, TestType> vs;
        vs.update(c.box, c.particles.position, c.particles.radius, list.pairs());
        Eigen::MatrixXd b(vs.strain_force().size(), 2);
        b.col(0) = vs.strain_force();
        b.col(1) = vs.strain_force();
        vs.solve(b);
        vs.update(moved.box, moved.particles.position, moved.particles.radius, list.pairs());
        const std::size_t before = iterations(vs.linear_solver());
        b.col(0) = vs.strain_force();
        b.col(1) = vs.strain_force();
        Eigen::MatrixXd x = b;
        vs.solve(x, relaxation);
        Eigen::VectorXd residual[2];
        for (int k = 0; k < 2; ++k) {
            Eigen::VectorXd ax(b.rows());
            multiply(vs.resistance().csc(), x.col(k), ax);
            residual[k] = b.col(k) - ax;
        }
        return std::tuple{residual[0].norm() / b.col(0).norm(), residual[1].norm() / b.col(1).norm(),
                          iterations(vs.linear_solver()) - before};
    };
    const std::array<double, 2> loose{1.0, relaxed};
    const auto [r0, r1, relaxed_iterations] = solve_moved(loose);
    const auto [s0, s1, full_iterations] = solve_moved({});
    CHECK(r0 <= tolerance);
    CHECK(s0 <= tolerance);
    CHECK(s1 <= tolerance);
    CHECK(r1 <= relaxed * tolerance);
    INFO("relative residuals " << r0 << " " << r1 << " " << s0 << " " << s1 << ", iterations " << relaxed_iterations << " " << full_iterations);
    CHECK(r1 > tolerance);  // it stopped early
    CHECK(relaxed_iterations < full_iterations);
}

TEST_CASE("reused factorization: refactorizes when PCG would need too many iterations", "[solver]") {
    const auto c = init::random_bidisperse<3>({.n = 80, .phi = 0.5, .seed = 14});
    PairList<3> list;
    list.build(c.box, c.particles.position, c.particles.radius);
    VelocitySolver<3, SqueezeTangential, ReusedFactorization<CholmodSolver>> vs(
        Lubrication<SqueezeTangential>{}, ReusedFactorization<CholmodSolver>({.max_iterations = 1}));
    vs.update(c.box, c.particles.position, c.particles.radius, list.pairs());
    const Eigen::VectorXd first = vs.velocities();
    auto moved = c;
    for (std::size_t k = 0; k < moved.particles.size(); ++k) {
        moved.particles.position[k] = moved.box.wrap(moved.particles.position[k] + 0.02 * Vec3(std::cos(k), std::sin(k), 0.5));
    }
    REQUIRE_FALSE(list.needs_rebuild(moved.box, moved.particles.position));
    vs.update(moved.box, moved.particles.position, moved.particles.radius, list.pairs());
    const Eigen::VectorXd second = vs.velocities();
    VelocitySolver<3, SqueezeTangential, CholmodSolver> fresh;
    fresh.update(moved.box, moved.particles.position, moved.particles.radius, list.pairs());
    CHECK((second - fresh.velocities()).norm() < 1e-12 * second.norm());
    CHECK(vs.linear_solver().factorizations() == 2);  // one iteration was not enough
    CHECK((first - second).norm() > 0.0);
}
