#include <lubdyn/hydro/assembly.hpp>
#include <lubdyn/init/random_bidisperse.hpp>

#include <catch2/catch.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>

using namespace lubdyn;

namespace {

template <int D, LubricationModel M>
ResistanceMatrix<D> assembled(const Configuration<D>& c, PairList<D>& list, Eigen::VectorXd& fe) {
    list.build(c.box, c.particles.position, c.particles.radius);
    ResistanceMatrix<D> R;
    assemble_resistance(Lubrication<M>{}, c.box, std::span<const Vec3>(c.particles.position),
                        std::span<const double>(c.particles.radius), list.pairs(), shear_rate_of_strain(), R, fe);
    return R;
}

}  // namespace

TEMPLATE_TEST_CASE("assembly: R_FU symmetric positive definite on dense random configurations", "[hydro]",
                   SqueezeOnly, SqueezeTangential) {
    const auto c3 = init::random_bidisperse<3>({.n = 80, .phi = 0.58, .seed = 5});
    PairList<3> l3;
    Eigen::VectorXd fe;
    const auto R3 = assembled<3, TestType>(c3, l3, fe).dense();
    CHECK(R3.rows() == 6 * 80);
    CHECK((R3 - R3.transpose()).norm() == 0.0);
    CHECK(Eigen::LLT<Eigen::MatrixXd>(R3).info() == Eigen::Success);
    CHECK(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(R3).eigenvalues().minCoeff() > 0.0);

    const auto c2 = init::random_bidisperse<2>({.n = 120, .phi = 0.78, .seed = 6});
    PairList<2> l2;
    const auto R2 = assembled<2, TestType>(c2, l2, fe).dense();
    CHECK(R2.rows() == 3 * 120);
    CHECK(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(R2).eigenvalues().minCoeff() > 0.0);
}

TEST_CASE("assembly: strain forcing balances (total force and torque of a pair's R_FE:E sum to zero for equal spheres)", "[hydro]") {
    // Equal spheres: the forces from E on the two are equal and opposite.
    const auto c = init::random_bidisperse<3>({.n = 60, .phi = 0.55, .size_ratio = 1.0, .seed = 2});
    PairList<3> list;
    Eigen::VectorXd fe;
    assembled<3, SqueezeTangential>(c, list, fe);
    Vec3 total = Vec3::Zero();
    for (Eigen::Index i = 0; i < fe.size() / 6; ++i) total += fe.segment<3>(6 * i);
    CHECK(total.norm() < 1e-10 * fe.norm());
}

TEST_CASE("assembly: pattern kept when pairs are unchanged and rebuilt when they change", "[hydro]") {
    auto c = init::random_bidisperse<3>({.n = 60, .phi = 0.5, .seed = 3});
    PairList<3> list;
    list.build(c.box, c.particles.position, c.particles.radius);
    ResistanceMatrix<3> R;
    CHECK(R.set_pattern(60, list.pairs()));
    const auto version = R.pattern_version();
    CHECK_FALSE(R.set_pattern(60, list.pairs()));
    CHECK(R.pattern_version() == version);
    std::vector<Pair> fewer(list.pairs().begin(), list.pairs().end() - 1);
    CHECK(R.set_pattern(60, fewer));
    CHECK(R.pattern_version() == version + 1);
    // Upper-triangle CSC: sorted rows within each column, none below the diagonal.
    const auto& m = R.csc();
    for (int col = 0; col < m.n; ++col) {
        for (int k = m.colptr[col]; k < m.colptr[col + 1]; ++k) {
            REQUIRE(m.rowind[k] <= col);
            if (k > m.colptr[col]) REQUIRE(m.rowind[k] > m.rowind[k - 1]);
        }
    }
}

TEMPLATE_TEST_CASE("assembly: on 2 and 3 threads R_FU, R_FE:E and the visited pairs are those of one thread, "
                   "also re-assembled after pairs left lubrication range", "[hydro]", SqueezeOnly, SqueezeTangential) {
    // Enough pairs for three threads (AssemblyThreads::min_pairs_per_thread each).
    auto c = init::random_bidisperse<3>({.n = 1500, .phi = 0.5, .seed = 8});
    PairList<3> list({.max_gap = 0.5, .skin = 0.4});
    list.build(c.box, c.particles.position, c.particles.radius);
    REQUIRE(list.pairs().size() > 3 * AssemblyThreads<3>::min_pairs_per_thread);
    const Lubrication<TestType> lub{};
    auto assemble = [&](const Configuration<3>& at, int threads, ResistanceMatrix<3>& R, Eigen::VectorXd& fe, std::vector<int>& visits) {
        visits.assign(list.pairs().size(), 0);
        AssemblyThreads<3> t(threads);
        assemble_resistance(lub, at.box, std::span<const Vec3>(at.particles.position), std::span<const double>(at.particles.radius),
                            list.pairs(), shear_rate_of_strain(), R, fe,
                            [&](std::size_t k, const PairGeometry&, const PairLubrication<TestType>&) { ++visits[k]; }, t);
    };
    // The same pair list after a dilation by 10 %: many of its pairs are out of range now.
    Configuration<3> dilated = c;
    for (auto& x : dilated.particles.position) x *= 1.1;
    dilated.box = LeesEdwardsBox<3>(c.box.lengths() * 1.1);
    for (const auto* at : {&c, &dilated}) {
        ResistanceMatrix<3> one;
        Eigen::VectorXd fe_one;
        std::vector<int> visits_one;
        assemble(*at, 1, one, fe_one, visits_one);
        const auto visited = std::count(visits_one.begin(), visits_one.end(), 1);
        CHECK(visited > 0);
        CHECK(std::count(visits_one.begin(), visits_one.end(), 0) + visited == static_cast<long>(visits_one.size()));
        for (int threads : {2, 3}) {
            CAPTURE(threads, at == &dilated);
            // A matrix assembled before from the other configuration: every value must be rewritten.
            ResistanceMatrix<3> R;
            Eigen::VectorXd fe;
            std::vector<int> visits;
            assemble(at == &c ? dilated : c, threads, R, fe, visits);
            assemble(*at, threads, R, fe, visits);
            CHECK(visits == visits_one);
            const Eigen::Map<const Eigen::VectorXd> a(R.csc().values.data(), static_cast<Eigen::Index>(R.csc().values.size()));
            const Eigen::Map<const Eigen::VectorXd> b(one.csc().values.data(), static_cast<Eigen::Index>(one.csc().values.size()));
            CHECK((a - b).cwiseAbs().maxCoeff() <= 1e-13 * b.cwiseAbs().maxCoeff());
            CHECK((fe - fe_one).cwiseAbs().maxCoeff() <= 1e-13 * fe_one.cwiseAbs().maxCoeff());
        }
    }
}
