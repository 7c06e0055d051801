#include <lubdyn/init/random_bidisperse.hpp>
#include <lubdyn/solver/cholmod_solver.hpp>
#include <lubdyn/solver/reused_factorization.hpp>
#include <lubdyn/solver/velocity_solver.hpp>

#include <catch2/catch.hpp>

#include <Eigen/Cholesky>

using namespace lubdyn;
using Catch::Matchers::Contains;

namespace {

template <int D, LubricationModel M, LinearSolver S>
Eigen::VectorXd solve(const Configuration<D>& c, const Eigen::VectorXd& external = {}) {
    PairList<D> list;
    list.build(c.box, c.particles.position, c.particles.radius);
    VelocitySolver<D, M, S> vs;
    vs.update(c.box, c.particles.position, c.particles.radius, list.pairs());
    return vs.velocities(external);
}

double relative(const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return (a - b).norm() / b.norm(); }

}  // namespace

TEMPLATE_TEST_CASE("velocity solve: CHOLMOD and Eigen agree in 3D and 2D", "[solver]", SqueezeOnly, SqueezeTangential) {
    const auto c3 = init::random_bidisperse<3>({.n = 150, .phi = 0.58, .seed = 7});
    const Eigen::VectorXd ext = Eigen::VectorXd::Random(6 * 150);
    CHECK(relative(solve<3, TestType, CholmodSolver>(c3, ext), solve<3, TestType, EigenCholesky>(c3, ext)) < 1e-10);
    const auto c2 = init::random_bidisperse<2>({.n = 200, .phi = 0.78, .seed = 8});
    CHECK(relative(solve<2, TestType, CholmodSolver>(c2), solve<2, TestType, EigenCholesky>(c2)) < 1e-10);
}

TEMPLATE_TEST_CASE("velocity solve: solution satisfies R_FU V = R_FE:E + F", "[solver]", SqueezeOnly, SqueezeTangential) {
    const auto c = init::random_bidisperse<3>({.n = 100, .phi = 0.55, .seed = 9});
    PairList<3> list;
    list.build(c.box, c.particles.position, c.particles.radius);
    VelocitySolver<3, TestType> vs;
    vs.update(c.box, c.particles.position, c.particles.radius, list.pairs());
    const Eigen::VectorXd ext = Eigen::VectorXd::Random(600);
    const Eigen::VectorXd v = vs.velocities(ext);
    CHECK(relative(vs.resistance().multiply(v), vs.strain_force() + ext) < 1e-10);
}

TEMPLATE_TEST_CASE("velocity solve: 2D monolayer equals the 3D solve restricted to the plane", "[solver]",
                   SqueezeOnly, SqueezeTangential) {
    const auto c2 = init::random_bidisperse<2>({.n = 150, .phi = 0.75, .seed = 10});
    Configuration<3> c3{LeesEdwardsBox<3>(Vec3(c2.box.lengths().x(), c2.box.lengths().y(), 12.0)), c2.particles};
    for (auto& r : c3.particles.position) r.z() = 6.0;
    const Eigen::VectorXd v2 = solve<2, TestType, CholmodSolver>(c2);
    const Eigen::VectorXd v3 = solve<3, TestType, CholmodSolver>(c3);
    Eigen::VectorXd planar(v2.size());
    for (Eigen::Index i = 0; i < 150; ++i) planar.segment<3>(3 * i) << v3[6 * i], v3[6 * i + 1], v3[6 * i + 5];
    CHECK(relative(v2, planar) < 1e-10);
    // The out-of-plane motion is not driven at all.
    for (Eigen::Index i = 0; i < 150; ++i) {
        CHECK(std::abs(v3[6 * i + 2]) < 1e-12);
        CHECK(std::abs(v3[6 * i + 3]) < 1e-12);
    }
}

TEST_CASE("velocity solve: pattern reuse gives the same solution as a fresh solve", "[solver]") {
    auto c = init::random_bidisperse<3>({.n = 120, .phi = 0.56, .seed = 11});
    PairList<3> list;
    list.build(c.box, c.particles.position, c.particles.radius);
    VelocitySolver<3, SqueezeTangential> vs;
    vs.update(c.box, c.particles.position, c.particles.radius, list.pairs());
    // Move the particles a little: the values change, the pair list (and pattern) does not.
    for (std::size_t k = 0; k < c.particles.size(); ++k) {
        c.particles.position[k] = c.box.wrap(c.particles.position[k] + 0.01 * Vec3(std::sin(k), std::cos(k), 0.3));
    }
    REQUIRE_FALSE(list.needs_rebuild(c.box, c.particles.position));
    vs.update(c.box, c.particles.position, c.particles.radius, list.pairs());
    CHECK(vs.analyses() == 1);
    CHECK(vs.factorizations() == 2);
    VelocitySolver<3, SqueezeTangential> fresh;
    fresh.update(c.box, c.particles.position, c.particles.radius, list.pairs());
    CHECK(relative(vs.velocities(), fresh.velocities()) < 1e-12);
}

TEST_CASE("velocity solve: a matrix that is not positive definite names the particle and its pairs", "[solver]") {
    auto c = init::random_bidisperse<3>({.n = 60, .phi = 0.5, .seed = 12});
    PairList<3> list;
    list.build(c.box, c.particles.position, c.particles.radius);
    c.particles.radius[17] = -1.0;  // negative drag
    VelocitySolver<3, SqueezeOnly> vs;
    CHECK_THROWS_WITH(vs.update(c.box, c.particles.position, c.particles.radius, list.pairs()),
                      Contains("not positive definite at particle 17") && Contains("pairs"));
    VelocitySolver<3, SqueezeOnly, EigenCholesky> ve;
    CHECK_THROWS_WITH(ve.update(c.box, c.particles.position, c.particles.radius, list.pairs()),
                      Contains("particle 17"));
}

TEST_CASE("velocity solve: an isolated sphere moves with the flow", "[solver]") {
    // Far apart spheres feel only drag: V = 0 for the strain, and V = F/(6πη₀a) for a force.
    Configuration<3> c{LeesEdwardsBox<3>(Vec3(20, 20, 20)), {}};
    c.particles.position = {Vec3(2, 2, 2), Vec3(12, 12, 12)};
    c.particles.radius = {1.0, 1.4};
    Eigen::VectorXd f = Eigen::VectorXd::Zero(12);
    f[6] = 2.8;   // F_x on the large sphere
    f[11] = 1.0;  // torque T_z on it
    const auto v = solve<3, SqueezeTangential, CholmodSolver>(c, f);
    CHECK(v.head<6>().norm() < 1e-14);
    CHECK(v[6] == Approx(2.0));
    CHECK(v[11] == Approx(1.0 / (4.0 / 3.0 * 1.4 * 1.4 * 1.4)));
}

TEST_CASE("velocity solve: without lubrication R_FU is the drag, inverted with no factorization", "[solver]") {
    // Dense and touching, yet each particle only feels its own Stokes drag: V = F/(6πη₀a) and
    // Ω − Ω∞ = T/(8πη₀a³), and the imposed strain moves nothing relative to the flow.
    const auto c = init::random_bidisperse<3>({.n = 80, .phi = 0.58, .seed = 4});
    PairList<3> list({.max_gap = Lubrication<NoLubrication>{}.range()});
    list.build(c.box, c.particles.position, c.particles.radius);
    REQUIRE(!list.pairs().empty());
    VelocitySolver<3, NoLubrication> vs;
    vs.update(c.box, c.particles.position, c.particles.radius, list.pairs());
    CHECK(vs.strain_force().norm() == 0.0);
    const Eigen::VectorXd f = Eigen::VectorXd::Random(6 * 80);
    const Eigen::VectorXd v = vs.velocities(f);
    for (std::size_t i = 0; i < 80; ++i) {
        const double a = c.particles.radius[i];
        for (int k = 0; k < 6; ++k) {
            const auto row = static_cast<Eigen::Index>(6 * i) + k;
            CHECK(v[row] == Approx(f[row] / (k < 3 ? a : 4.0 / 3.0 * a * a * a)).epsilon(1e-14));
        }
    }
    CHECK(vs.factorizations() == 0);
    CHECK(vs.analyses() == 0);
    CHECK(vs.linear_solver().factor_nonzeros() == 0.0);  // CHOLMOD never saw a matrix
}

TEMPLATE_TEST_CASE("velocity solve: squeeze-only lubrication factorizes the translations only and equals the full solve",
                   "[solver]", CholmodSolver, ReusedFactorization<CholmodSolver>) {
    // Squeeze lubrication acts along n on translations; the rotations feel only the drag.
    // Forces and torques at random: the translational solve plus the rotations' drag must give
    // the answer of the full dofs × dofs system, solved here densely.
    auto check = []<int D>(const Configuration<D>& c, std::size_t n) {
        constexpr int dofs = Dim<D>::dofs;
        PairList<D> list;
        list.build(c.box, c.particles.position, c.particles.radius);
        VelocitySolver<D, SqueezeOnly, TestType> vs;
        vs.update(c.box, c.particles.position, c.particles.radius, list.pairs());
        const Eigen::VectorXd f = Eigen::VectorXd::Random(static_cast<Eigen::Index>(dofs * n));
        const Eigen::MatrixXd full = vs.resistance().dense();
        const Eigen::VectorXd rhs = vs.strain_force() + f;
        const Eigen::VectorXd expected = full.llt().solve(rhs);
        CHECK(relative(vs.velocities(f), expected) < 1e-11);
        const SymmetricCsc& part = vs.linear_solver().part();
        CHECK(part.n == static_cast<int>(D * n));
        CHECK(static_cast<double>(part.values.size()) < 0.5 * static_cast<double>(vs.resistance().csc().values.size()));
    };
    check(init::random_bidisperse<3>({.n = 120, .phi = 0.58, .seed = 12}), 120);
    check(init::random_bidisperse<2>({.n = 150, .phi = 0.78, .seed = 13}), 150);
}

TEST_CASE("velocity solve: the translational solver refuses a matrix that couples rotations", "[solver]") {
    const auto c = init::random_bidisperse<3>({.n = 60, .phi = 0.56, .seed = 14});
    PairList<3> list;
    list.build(c.box, c.particles.position, c.particles.radius);
    VelocitySolver<3, SqueezeTangential> vs;
    vs.update(c.box, c.particles.position, c.particles.radius, list.pairs());
    TranslationalSolver<3, CholmodSolver> reduced;
    CHECK_THROWS_WITH(reduced.factorize(vs.resistance().csc()), Contains("couples a rotation"));
    // A rotation without resistance is reported as the full matrix's column.
    VelocitySolver<3, SqueezeOnly> squeeze;
    squeeze.assemble(c.box, c.particles.position, c.particles.radius, list.pairs());
    SymmetricCsc a = squeeze.resistance().csc();
    const int column = 6 * 7 + 4;  // Ω_y of particle 7
    a.values[static_cast<std::size_t>(a.colptr[column + 1] - 1)] = 0.0;
    try {
        reduced.factorize(a);
        FAIL("a zero rotational resistance was accepted");
    } catch (const NotPositiveDefinite& e) {
        CHECK(e.column == static_cast<std::size_t>(column));
    }
}
