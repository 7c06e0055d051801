#include <lubdyn/init/random_bidisperse.hpp>
#include <lubdyn/simulation/simulation.hpp>
#include <lubdyn/solver/selected_solver.hpp>

#include "../support/velocity_solves.hpp"

#include <catch2/catch.hpp>

using namespace lubdyn;
using test::relative;
using test::velocities;
using Catch::Matchers::Contains;
using Preconditioner = ConjugateGradient::Preconditioner;

namespace {

// Every particle displaced by about `by` in a fixed pattern (the pair list stays valid).
template <int D>
Configuration<D> moved(Configuration<D> c, double by) {
    for (std::size_t k = 0; k < c.particles.size(); ++k) {
        Vec3 d(std::sin(k), std::cos(k), D == 3 ? 0.4 : 0.0);
        c.particles.position[k] = c.box.wrap(c.particles.position[k] + by * d);
    }
    return c;
}

}  // namespace

TEMPLATE_TEST_CASE("conjugate gradients: dense random configurations solve to the tolerance of a direct solve", "[solver]",
                   SqueezeOnly, SqueezeTangential) {
    // The error of x is at most cond(A) times the relative residual; at 1e-10 it stays ~1e-8.
    const auto c3 = init::random_bidisperse<3>({.n = 150, .phi = 0.58, .seed = 7});
    const Eigen::VectorXd f3 = Eigen::VectorXd::Random(6 * 150);
    const Eigen::VectorXd direct3 = velocities<3, TestType>(c3, f3, CholmodSolver{});
    const auto c2 = init::random_bidisperse<2>({.n = 200, .phi = 0.78, .seed = 8});
    const Eigen::VectorXd f2 = Eigen::VectorXd::Random(3 * 200);
    const Eigen::VectorXd direct2 = velocities<2, TestType>(c2, f2, CholmodSolver{});
    for (const auto preconditioner : {Preconditioner::block_jacobi, Preconditioner::incomplete_cholesky}) {
        for (const int threads : {1, 2, 3}) {  // 3: ranges of rows that share the blocks unevenly
            // Vector operations on every thread too, however short the vectors.
            const ConjugateGradient cg(
                {.tolerance = 1e-10, .preconditioner = preconditioner, .threads = threads, .min_entries_per_thread = 1});
            INFO("preconditioner " << static_cast<int>(preconditioner) << ", threads " << threads);
            CHECK(relative(velocities<3, TestType>(c3, f3, cg), direct3) < 1e-7);
            CHECK(relative(velocities<2, TestType>(c2, f2, cg), direct2) < 1e-7);
        }
    }
}

TEST_CASE("conjugate gradients: the residual meets the tolerance on R_FU and on several right-hand sides", "[solver]") {
    const auto c = init::random_bidisperse<3>({.n = 200, .phi = 0.56, .seed = 21});
    PairList<3> list;
    list.build(c.box, c.particles.position, c.particles.radius);
    VelocitySolver<3, SqueezeTangential, ConjugateGradient> vs(Lubrication<SqueezeTangential>{},
                                                               ConjugateGradient({.tolerance = 1e-6}));
    vs.update(c.box, c.particles.position, c.particles.radius, list.pairs());
    Eigen::MatrixXd b(1200, 2);
    b.col(0) = vs.strain_force();
    b.col(1) = Eigen::VectorXd::Random(1200);
    Eigen::MatrixXd x = b;
    vs.solve(x);
    for (Eigen::Index k = 0; k < 2; ++k) {
        const double residual = (vs.resistance().multiply(x.col(k)) - b.col(k)).norm() / b.col(k).norm();
        CHECK(residual <= 1e-6);
        CHECK(residual > 1e-14);  // an iterative answer, not a factor's
    }
}

TEST_CASE("conjugate gradients: pair blocks are read packed where they have lubrication's structure, whole otherwise", "[solver]") {
    const auto c = init::random_bidisperse<3>({.n = 150, .phi = 0.57, .seed = 26});
    PairList<3> list;
    list.build(c.box, c.particles.position, c.particles.radius);
    VelocitySolver<3, SqueezeTangential, EigenCholesky> vs;
    vs.update(c.box, c.particles.position, c.particles.radius, list.pairs());
    const auto dense = [](const SymmetricCsc& a) {
        Eigen::MatrixXd m = Eigen::MatrixXd::Zero(a.n, a.n);
        for (int col = 0; col < a.n; ++col) {
            for (int k = a.colptr[col]; k < a.colptr[col + 1]; ++k) m(a.rowind[k], col) = m(col, a.rowind[k]) = a.values[k];
        }
        return m;
    };
    const Eigen::MatrixXd b = Eigen::MatrixXd::Random(900, 2);
    const auto solve = [&](const SymmetricCsc& a, int threads, std::size_t whole) {
        ConjugateGradient cg({.tolerance = 1e-12, .threads = threads, .min_entries_per_thread = 1});
        cg.analyze(a);
        cg.factorize(a);
        CHECK(cg.pair_blocks().whole == whole);
        CHECK(cg.pair_blocks().packed + whole == list.pairs().size());
        Eigen::MatrixXd x = b;
        cg.solve(x);
        return x;
    };
    SymmetricCsc a = vs.resistance().csc();
    // One entry of a pair block's force–translation part changed: still symmetric and
    // positive definite, no longer of the packed structure.
    SymmetricCsc broken = a;
    const int col = 6 * static_cast<int>(list.pairs()[3].j) + 1;  // U_y of j: the first entries are a pair block's
    REQUIRE(broken.rowind[static_cast<std::size_t>(broken.colptr[col])] / 6 < static_cast<int>(list.pairs()[3].j));
    broken.values[static_cast<std::size_t>(broken.colptr[col])] += 0.01;
    const Eigen::MatrixXd expected = dense(a).llt().solve(b), expected_broken = dense(broken).llt().solve(b);
    const auto rel = [](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) { return (x - y).norm() / y.norm(); };
    for (const int threads : {1, 2, 3}) {
        INFO("threads " << threads);
        CHECK(rel(solve(a, threads, 0), expected) < 1e-9);
        CHECK(rel(solve(broken, threads, 1), expected_broken) < 1e-9);
        CHECK(rel(expected_broken, expected) > 1e-6);  // the change is seen
    }
}

TEST_CASE("conjugate gradients: a warm start from the last solution needs fewer iterations than a cold one", "[solver]") {
    const auto c = init::random_bidisperse<3>({.n = 200, .phi = 0.55, .seed = 22});
    PairList<3> list;
    list.build(c.box, c.particles.position, c.particles.radius);
    const auto next = moved(c, 2e-4);
    REQUIRE_FALSE(list.needs_rebuild(next.box, next.particles.position));
    VelocitySolver<3, SqueezeTangential, ConjugateGradient> warm, cold;
    warm.update(c.box, c.particles.position, c.particles.radius, list.pairs());
    (void)warm.velocities();
    const std::size_t first = warm.linear_solver().iterations();
    warm.update(next.box, next.particles.position, next.particles.radius, list.pairs());
    (void)warm.velocities();
    cold.update(next.box, next.particles.position, next.particles.radius, list.pairs());
    (void)cold.velocities();
    const std::size_t warmed = warm.linear_solver().iterations() - first, from_zero = cold.linear_solver().iterations();
    INFO("iterations: warm " << warmed << ", cold " << from_zero);
    CHECK(static_cast<double>(warmed) < 0.7 * static_cast<double>(from_zero));
    CHECK(warmed > 0);

    // A new pair list (a new pattern, and a new numbering of the products) keeps the start.
    const auto later = moved(next, 2e-4);
    PairList<3> relisted({.skin = 0.6});
    relisted.build(later.box, later.particles.position, later.particles.radius);
    REQUIRE(relisted.pairs().size() != list.pairs().size());
    const std::size_t before = warm.linear_solver().iterations();
    warm.update(later.box, later.particles.position, later.particles.radius, relisted.pairs());
    (void)warm.velocities();
    VelocitySolver<3, SqueezeTangential, ConjugateGradient> fresh;
    fresh.update(later.box, later.particles.position, later.particles.radius, relisted.pairs());
    (void)fresh.velocities();
    INFO("after the new pattern: warm " << warm.linear_solver().iterations() - before << ", cold "
                                        << fresh.linear_solver().iterations());
    CHECK(warm.analyses() == 2);
    CHECK(static_cast<double>(warm.linear_solver().iterations() - before) < 0.7 * static_cast<double>(fresh.linear_solver().iterations()));
}

TEST_CASE("conjugate gradients: implicit springs (R_FU + h K_C) follow the direct solver's trajectory", "[solver]") {
    const auto c = init::random_bidisperse<3>({.n = 120, .phi = 0.57, .seed = 23});
    const Coulomb law{.mu = 1.0};
    Simulation direct(c, Lubrication<SqueezeTangential>{}, law, LinearlyImplicitEuler{}, FixedStep{.dt = 1e-3});
    Simulation iterative(c, Lubrication<SqueezeTangential>{}, law, LinearlyImplicitEuler{}, FixedStep{.dt = 1e-3},
                         ConjugateGradient({.tolerance = 1e-12}));
    for (int k = 0; k < 40; ++k) {
        direct.step();
        iterative.step();
        REQUIRE(relative(iterative.velocity(), direct.velocity()) < 1e-8);
    }
    CHECK(direct.contact_count() > 0);
    CHECK(iterative.velocity_solver().augmented_linear_solver().iterations() > 0);
    // Sticking springs keep the structure of lubrication, sliding ones not.
    CHECK(iterative.velocity_solver().augmented_linear_solver().pair_blocks().packed > 0);
}

TEST_CASE("conjugate gradients: a solve that misses its cap names it, or falls back to a factorization", "[solver]") {
    const auto c = init::random_bidisperse<3>({.n = 100, .phi = 0.55, .seed = 24});
    const Eigen::VectorXd f = Eigen::VectorXd::Random(600);
    const ConjugateGradient capped({.max_iterations = 2});
    auto capped_solve = [&] { return velocities<3, SqueezeTangential>(c, f, capped); };
    CHECK_THROWS_WITH(capped_solve(), Contains("did not converge") && Contains("max_iterations 2"));
    CHECK_THROWS_AS(capped_solve(), NotConverged);

    PairList<3> list;
    list.build(c.box, c.particles.position, c.particles.radius);
    using Fallback = WithFallback<ConjugateGradient, CholmodSolver>;
    VelocitySolver<3, SqueezeTangential, Fallback> vs(Lubrication<SqueezeTangential>{}, Fallback(capped, CholmodSolver{}));
    vs.update(c.box, c.particles.position, c.particles.radius, list.pairs());
    CHECK(relative(vs.velocities(f), velocities<3, SqueezeTangential>(c, f, CholmodSolver{})) < 1e-12);
    CHECK(vs.linear_solver().fallbacks() == 1);
}

TEST_CASE("conjugate gradients: bad input is refused by name", "[solver]") {
    CHECK_THROWS_WITH(ConjugateGradient({.tolerance = 0.1}), Contains("tolerance"));
    CHECK_THROWS_WITH(ConjugateGradient({.max_iterations = 0}), Contains("max_iterations"));
    CHECK_THROWS_WITH(ConjugateGradient({.threads = 0}), Contains("threads"));
    // A diagonal block that is not positive definite: 2 × 2 blocks, the second indefinite.
    SymmetricCsc a{.n = 4, .block = 2, .colptr = {0, 1, 3, 4, 6}, .rowind = {0, 0, 1, 2, 2, 3},
                   .values = {2.0, 0.5, 2.0, 1.0, 3.0, 1.0}};
    ConjugateGradient cg;
    cg.analyze(a);
    try {
        cg.factorize(a);
        FAIL("an indefinite block was accepted");
    } catch (const NotPositiveDefinite& e) {
        CHECK(e.column == 2);
    }
    a.block = 3;
    CHECK_THROWS_WITH(cg.analyze(a), Contains("block"));
}

TEST_CASE("selected solver: automatic takes the factor below the crossover and conjugate gradients above", "[solver]") {
    const auto c = init::random_bidisperse<3>({.n = 100, .phi = 0.55, .seed = 25});
    const Eigen::VectorXd f = Eigen::VectorXd::Random(600);
    const Eigen::VectorXd direct = velocities<3, SqueezeTangential>(c, f, CholmodSolver{});
    PairList<3> list;
    list.build(c.box, c.particles.position, c.particles.radius);
    for (const int crossover : {601, 600}) {
        VelocitySolver<3, SqueezeTangential, SelectedSolver> vs(
            Lubrication<SqueezeTangential>{}, SelectedSolver({.tolerance = 1e-10, .crossover_unknowns = crossover}));
        vs.update(c.box, c.particles.position, c.particles.radius, list.pairs());
        CHECK(relative(vs.velocities(f), direct) < 1e-7);
        CHECK(vs.linear_solver().active() == (crossover > 600 ? SelectedSolver::Kind::reuse : SelectedSolver::Kind::cg));
    }
    // Squeeze-only lubrication solves the translations alone: 300 unknowns, under the crossover.
    VelocitySolver<3, SqueezeOnly, SelectedSolver> squeeze(Lubrication<SqueezeOnly>{},
                                                           SelectedSolver({.crossover_unknowns = 301}));
    squeeze.update(c.box, c.particles.position, c.particles.radius, list.pairs());
    (void)squeeze.velocities(f);
    CHECK(squeeze.linear_solver().translational().active() == SelectedSolver::Kind::reuse);
    CHECK(name_of(SelectedSolver::Kind::automatic) == "auto");
    CHECK(kind_named("cg") == SelectedSolver::Kind::cg);
    CHECK_THROWS_WITH(kind_named("lu"), Contains("solver"));
#ifndef LUBDYN_HAVE_PETSC
    CHECK_THROWS_WITH(SelectedSolver({.kind = SelectedSolver::Kind::amg}), Contains("no PETSc"));
#endif
}
