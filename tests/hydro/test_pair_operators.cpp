#include <lubdyn/hydro/pair_operators.hpp>

#include "../support/random_geometry.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>

using namespace lubdyn;

namespace {

template <LubricationModel M>
Eigen::Matrix<double, 12, 12> full_block(const PairLubrication<M>& op) {
    Eigen::Matrix<double, 12, 12> r;
    for (int a = 0; a < 2; ++a) for (int b = 0; b < 2; ++b) r.block<6, 6>(6 * a, 6 * b) = op.block(a, b);
    return r;
}

template <LubricationModel M>
PairLubrication<M> random_pair(std::mt19937_64& rng, double ai, double aj, double xi) {
    const Lubrication<M> lub{};
    return PairLubrication<M>(test::random_unit(rng), PairScalars<M>(ai, aj, lub.gap_functions(xi)));
}

PairMotion random_motion(std::mt19937_64& rng) {
    PairMotion m;
    for (int a = 0; a < 2; ++a) {
        m.dU[a] = test::random_vector(rng);
        m.dOmega[a] = test::random_vector(rng);
    }
    return m;
}

double contract(const Mat3& a, const Mat3& b) { return (a.array() * b.array()).sum(); }

}  // namespace

TEMPLATE_TEST_CASE("pair operators: symmetric positive semi-definite blocks", "[hydro]", SqueezeOnly, SqueezeTangential) {
    std::mt19937_64 rng(1);
    for (double aj : {1.0, 1.4}) {
        for (double xi : {-0.01, 0.0, 1e-4, 0.05, 0.3}) {
            const auto op = random_pair<TestType>(rng, 1.0, aj, xi);
            const auto r = full_block(op);
            CHECK((r - r.transpose()).norm() <= 1e-12 * r.norm());
            const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 12, 12>> eig(r);
            CHECK(eig.eigenvalues().minCoeff() >= -1e-10 * eig.eigenvalues().maxCoeff());
        }
    }
}

TEMPLATE_TEST_CASE("pair operators: common rigid translation gives no pair force or torque", "[hydro]",
                   SqueezeOnly, SqueezeTangential) {
    std::mt19937_64 rng(2);
    const auto op = random_pair<TestType>(rng, 1.0, 1.4, 0.01);
    PairMotion m;
    m.dU[0] = m.dU[1] = test::random_vector(rng);
    const Mat3 zero = Mat3::Zero();
    for (int a = 0; a < 2; ++a) CHECK(op.force(a, m, zero).norm() < 1e-12 * op.scalars().XA[0][0]);
}

TEMPLATE_TEST_CASE("pair operators: reciprocity of force from strain and stresslet from velocity", "[hydro]",
                   SqueezeOnly, SqueezeTangential) {
    std::mt19937_64 rng(3);
    for (double aj : {1.0, 1.4, 0.6}) {
        const auto op = random_pair<TestType>(rng, 1.0, aj, 0.02);
        const Mat3 E = test::random_traceless_symmetric(rng);
        const PairMotion m = random_motion(rng);
        const Mat3 zero = Mat3::Zero();
        double work = 0.0, stress_work = 0.0, stress_work_trace = 0.0;
        for (int a = 0; a < 2; ++a) {
            Vec6 dv;
            dv << m.dU[a], m.dOmega[a];
            work += op.strain_force(a, E).dot(dv);
            stress_work += contract(op.stresslet(a, m, zero, Trace::drop), E);
            stress_work_trace += contract(op.stresslet(a, m, zero, Trace::keep), E);
        }
        CHECK(work == Approx(stress_work).epsilon(1e-12));
        CHECK(work == Approx(stress_work_trace).epsilon(1e-12));  // E is traceless
    }
}

TEMPLATE_TEST_CASE("pair operators: the closed form of E : (S_1 + S_2) at rest is the contraction of the stresslets",
                   "[hydro]", SqueezeOnly, SqueezeTangential) {
    std::mt19937_64 rng(8);
    for (double aj : {1.0, 1.4, 0.6}) {
        const auto op = random_pair<TestType>(rng, 1.0, aj, 0.05);
        const Mat3 E = test::random_traceless_symmetric(rng);
        const double contraction = contract(op.stresslet(0, PairMotion{}, E, Trace::keep), E) +
                                   contract(op.stresslet(1, PairMotion{}, E, Trace::keep), E);
        CHECK(op.rest_stresslet_contraction(E) == Approx(contraction).epsilon(1e-13));
    }
}

TEMPLATE_TEST_CASE("pair operators: frame invariance under rotation", "[hydro]", SqueezeOnly, SqueezeTangential) {
    std::mt19937_64 rng(4);
    const Lubrication<TestType> lub{};
    const PairScalars<TestType> s(1.0, 1.4, lub.gap_functions(0.03));
    for (int trial = 0; trial < 5; ++trial) {
        const Vec3 n = test::random_unit(rng);
        const Mat3 Q = test::random_rotation(rng);
        const Mat3 E = test::random_traceless_symmetric(rng);
        const PairMotion m = random_motion(rng);
        PairMotion mq;
        for (int a = 0; a < 2; ++a) {
            mq.dU[a] = Q * m.dU[a];
            mq.dOmega[a] = Q * m.dOmega[a];
        }
        const PairLubrication<TestType> op(n, s), opq(Q * n, s);
        const Mat3 Eq = Q * E * Q.transpose();
        for (int a = 0; a < 2; ++a) {
            const Vec6 f = op.force(a, m, E), fq = opq.force(a, mq, Eq);
            CHECK((fq.head<3>() - Q * f.head<3>()).norm() < 1e-10 * (1 + f.norm()));
            CHECK((fq.tail<3>() - Q * f.tail<3>()).norm() < 1e-10 * (1 + f.norm()));
            const Mat3 st = op.stresslet(a, m, E, Trace::keep), stq = opq.stresslet(a, mq, Eq, Trace::keep);
            CHECK((stq - Q * st * Q.transpose()).norm() < 1e-10 * (1 + st.norm()));
        }
    }
}

TEST_CASE("pair operators: Reynolds squeeze force between unequal spheres", "[hydro]") {
    // Approach at relative speed V along n at gap h: F = 6πη₀ (a_i a_j/(a_i + a_j))² V/h, which
    // reads (a_i a_j/(a_i + a_j))² V/h in units of 6πη₀aγ̇. δ ≪ ξ so c₁ = 1/(ξ + δ) ≈ 1/ξ.
    for (double aj : {1.0, 1.4, 2.0}) {
        const double ai = 1.0, h = 1e-3, V = 0.7, delta = 1e-8;
        const double xi = 2 * h / (ai + aj);
        const Lubrication<SqueezeTangential> lub{.delta = delta};
        const Vec3 n = Vec3(1, 2, -0.5).normalized();
        const PairLubrication<SqueezeTangential> op(n, PairScalars<SqueezeTangential>(ai, aj, lub.gap_functions(xi)));
        PairMotion m;  // U_i = +V/2 n, U_j = −V/2 n, so ΔU = −U
        m.dU[0] = -0.5 * V * n;
        m.dU[1] = 0.5 * V * n;
        const double reynolds = std::pow(ai * aj / (ai + aj), 2) * V / h;
        const Vec6 fi = op.force(0, m, Mat3::Zero()), fj = op.force(1, m, Mat3::Zero());
        // The regularized gap function leaves a relative difference of δ/ξ from Reynolds.
        CHECK(fi.head<3>().dot(n) == Approx(-reynolds).epsilon(2 * delta / xi));  // pushes i back
        CHECK(fj.head<3>().dot(n) == Approx(reynolds * xi / (xi + delta)).epsilon(1e-12));
        CHECK((fi.head<3>() + fj.head<3>()).norm() < 1e-9 * reynolds);
    }
}

TEST_CASE("pair operators: squeeze-only model has normal forces only", "[hydro]") {
    std::mt19937_64 rng(5);
    const auto op = random_pair<SqueezeOnly>(rng, 1.0, 1.4, 0.01);
    const PairMotion m = random_motion(rng);
    const Vec6 f = op.force(0, m, test::random_traceless_symmetric(rng));
    const Vec3 n = op.normal();
    CHECK((f.head<3>() - f.head<3>().dot(n) * n).norm() < 1e-12 * f.norm());
    CHECK(f.tail<3>().norm() == 0.0);
}

TEST_CASE("pair operators: squeeze stresslet from strain is the trace-keeping X^M form", "[hydro]") {
    // Two equal spheres along the extension axis of simple shear: S = (3/2) X^M (n·E·n) n n.
    const Vec3 n = Vec3(1, 1, 0).normalized();
    const Lubrication<SqueezeOnly> lub{};
    const PairScalars<SqueezeOnly> s(1.0, 1.0, lub.gap_functions(0.01));
    const PairLubrication<SqueezeOnly> op(n, s);
    const Mat3 E = shear_rate_of_strain();
    const Mat3 S = op.stresslet(0, PairMotion{}, E, Trace::keep);
    const double xm = (10.0 / 9.0) * (3.0 / 20.0 + 3.0 / 20.0) / (0.01 + 1e-3);
    CHECK((S - 1.5 * xm * 0.5 * n * n.transpose()).norm() < 1e-12 * S.norm());
}
