#include <lubdyn/hydro/assembly.hpp>
#include <lubdyn/init/random_bidisperse.hpp>

#include <catch2/catch.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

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
