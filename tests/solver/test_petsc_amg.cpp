// PETSc's AMG behind the solver policy (built when lubdyn::petsc is).
#include <lubdyn/init/random_bidisperse.hpp>
#include <lubdyn/simulation/simulation.hpp>
#include <lubdyn/solver/cholmod_solver.hpp>
#include <lubdyn/solver/petsc_amg.hpp>
#include <lubdyn/solver/selected_solver.hpp>

#include "../support/velocity_solves.hpp"

#include <catch2/catch.hpp>

using namespace lubdyn;
using test::relative;
using test::velocities;
using Catch::Matchers::Contains;
using Method = PetscAmg::Method;

TEMPLATE_TEST_CASE("PETSc AMG: dense random configurations solve to the tolerance of a direct solve", "[solver][petsc]",
                   SqueezeOnly, SqueezeTangential) {
    const auto c3 = init::random_bidisperse<3>({.n = 150, .phi = 0.58, .seed = 7});
    const Eigen::VectorXd f3 = Eigen::VectorXd::Random(6 * 150);
    const auto c2 = init::random_bidisperse<2>({.n = 200, .phi = 0.78, .seed = 8});
    const Eigen::VectorXd f2 = Eigen::VectorXd::Random(3 * 200);
    for (const auto method : {Method::boomeramg, Method::gamg}) {
        const PetscAmg amg({.tolerance = 1e-10, .method = method});
        INFO("method " << static_cast<int>(method));
        CHECK(relative(velocities<3, TestType>(c3, f3, amg), velocities<3, TestType>(c3, f3, CholmodSolver{})) < 1e-7);
        CHECK(relative(velocities<2, TestType>(c2, f2, amg), velocities<2, TestType>(c2, f2, CholmodSolver{})) < 1e-7);
    }
}

TEST_CASE("PETSc AMG: implicit springs follow the direct trajectory, with the hierarchy reused", "[solver][petsc]") {
    const auto c = init::random_bidisperse<3>({.n = 120, .phi = 0.57, .seed = 23});
    const Coulomb law{.mu = 1.0};
    Simulation direct(c, Lubrication<SqueezeTangential>{}, law, LinearlyImplicitEuler{}, FixedStep{.dt = 1e-3});
    Simulation amg(c, Lubrication<SqueezeTangential>{}, law, LinearlyImplicitEuler{}, FixedStep{.dt = 1e-3},
                   PetscAmg({.tolerance = 1e-12, .rebuild_ratio = 1e3}));  // rebuilt only when a solve fails
    for (int k = 0; k < 30; ++k) {
        direct.step();
        amg.step();
        REQUIRE(relative(amg.velocity(), direct.velocity()) < 1e-8);
    }
    const auto& s = amg.velocity_solver().augmented_linear_solver();
    CHECK(s.iterations() > 0);
    CHECK(s.setups() >= 1);
    CHECK(s.setups() < 30);  // the hierarchy served several steps
}

TEST_CASE("PETSc AMG: a missed solve names it, or falls back to a factorization", "[solver][petsc]") {
    const auto c = init::random_bidisperse<3>({.n = 100, .phi = 0.55, .seed = 24});
    const Eigen::VectorXd f = Eigen::VectorXd::Random(600);
    const PetscAmg capped({.tolerance = 1e-12, .max_iterations = 1});
    auto capped_solve = [&] { return velocities<3, SqueezeTangential>(c, f, capped); };
    CHECK_THROWS_AS(capped_solve(), NotConverged);
    CHECK_THROWS_WITH(capped_solve(), Contains("did not converge") && Contains("max_iterations 1"));
    using Fallback = WithFallback<PetscAmg, CholmodSolver>;
    CHECK(relative(velocities<3, SqueezeTangential>(c, f, Fallback(capped, CholmodSolver{})),
                   velocities<3, SqueezeTangential>(c, f, CholmodSolver{})) < 1e-12);
    CHECK_THROWS_WITH(PetscAmg({.tolerance = 0.5}), Contains("tolerance"));
}

TEST_CASE("PETSc AMG: the selected solver's amg kind", "[solver][petsc]") {
    const auto c = init::random_bidisperse<3>({.n = 100, .phi = 0.55, .seed = 25});
    const Eigen::VectorXd f = Eigen::VectorXd::Random(600);
    const SelectedSolver amg({.kind = SelectedSolver::Kind::amg, .tolerance = 1e-10});
    CHECK(relative(velocities<3, SqueezeTangential>(c, f, amg), velocities<3, SqueezeTangential>(c, f, CholmodSolver{})) < 1e-7);
}
