// Linearly implicit contact springs (MODEL.md section 6): the pair stiffness K_C, relaxation
// of a spring against its dashpot compared with the exact exponential, and the solve.
#include <lubdyn/contact/contact_stiffness.hpp>
#include <lubdyn/init/random_bidisperse.hpp>
#include <lubdyn/simulation/simulation.hpp>

#include "../support/random_geometry.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <cmath>

using namespace lubdyn;

namespace {

PairGeometry touching(const Vec3& n, double ai, double aj, double overlap) {
    const double d = ai + aj - overlap;
    const double gap = -overlap;
    return {d * n, n, d, gap, 2.0 * gap / (ai + aj), ai, aj};
}

// Two equal spheres (a = 1) overlapping along the vorticity axis z in a large box: the shear
// neither presses nor slides them (n·E∞·n = 0, E∞·n = 0, u∞_j − u∞_i = 0, and Ω∞ ∥ n).
Configuration<3> stacked_pair(double overlap) {
    Configuration<3> c{LeesEdwardsBox<3>(Vec3(30, 30, 30)), {}};
    c.particles.position = {Vec3(15, 15, 14), Vec3(15, 15, 16 - overlap)};
    c.particles.radius = {1.0, 1.0};
    return c;
}

double overlap_of(const auto& sim) { return sim.max_overlap(); }

// The overlap of the stacked pair after time T with a fixed step.
template <class Scheme>
double overlap_after(double kn, double overlap, double dt, double T) {
    Simulation sim(stacked_pair(overlap), Lubrication<SqueezeTangential>{}, Frictionless{.kn = kn}, Scheme{},
                   FixedStep{.dt = dt});
    sim.run_to_strain(T);
    return overlap_of(sim);
}

// Normal relaxation of the stacked pair, by hand from MODEL.md: the spring k_n ā δ against the
// drag (1 each) and the squeeze dashpot X^A₁₁ c₁ = (1/4)(1/δ_reg) at contact, on the relative
// motion 2v: dδ/dt = −λ δ with λ = 2 k_n ā / (1 + 2 X^A₁₁ c₁).
double normal_rate(double kn, double delta_reg) { return 2.0 * kn / (1.0 + 2.0 * 0.25 / delta_reg); }

}  // namespace

TEST_CASE("implicit contacts: K_C is symmetric positive semi-definite, frame invariant, blind to rigid translation",
          "[implicit]") {
    std::mt19937_64 rng(11);
    for (int trial = 0; trial < 20; ++trial) {
        const Vec3 n = test::random_unit(rng);
        const double ai = 1.0, aj = trial % 2 ? 1.4 : 1.0;
        const PairGeometry g = touching(n, ai, aj, 1e-3);
        // Frictionless, sticking, and sliding along a tangent direction.
        const int kind = trial % 3;
        const Vec3 slide = (kind == 2 ? Vec3(test::random_unit(rng).cross(n).normalized()) : Vec3(Vec3::Zero()));
        const ContactStiffness k{.normal = 1e5, .tangential = kind ? 5e4 : 0.0, .sliding_direction = slide};
        const PairMatrix K = contact_stiffness_matrix(g, k);
        CHECK((K - K.transpose()).norm() < 1e-12 * K.norm());
        const Eigen::SelfAdjointEigenSolver<PairMatrix> eig(K);
        CHECK(eig.eigenvalues().minCoeff() > -1e-9 * K.norm());
        // Rank: the normal spring, and the two tangential directions while sticking, one while
        // sliding (free along the sliding direction).
        const int rank = static_cast<int>((eig.eigenvalues().array() > 1e-9 * K.norm()).count());
        CHECK(rank == (kind == 0 ? 1 : kind == 1 ? 3 : 2));
        // A common translation of both spheres stretches nothing.
        const Vec3 t = test::random_vector(rng);
        PairVector u;
        u << t, Vec3::Zero(), t, Vec3::Zero();
        CHECK((K * u).norm() < 1e-10 * K.norm() * t.norm());
        // Frame invariance: turning the pair turns each block.
        const Mat3 Q = test::random_rotation(rng);
        const PairMatrix Kq =
            contact_stiffness_matrix(touching(Q * n, ai, aj, 1e-3), {k.normal, k.tangential, Q * k.sliding_direction});
        PairMatrix Q12 = PairMatrix::Zero();
        for (int b = 0; b < 4; ++b) Q12.block<3, 3>(3 * b, 3 * b) = Q;
        CHECK((Kq - Q12 * K * Q12.transpose()).norm() < 1e-10 * K.norm());
    }
}

TEST_CASE("implicit contacts: the Coulomb law's stiffness is the derivative of its force", "[implicit]") {
    // Finite differences of the law itself: a small slide changes the tangential force by
    // k_t ā times the slide while sticking; on the bound, not along the force, and by k_t ā
    // across it (the force turns with its magnitude held at μ F_n).
    const Coulomb law{.kn = 1e5, .kt = 5e4, .mu = 0.5};
    const PairGeometry g = touching(Vec3(0, 0, 1), 1.0, 1.4, 1e-3);
    const double abar = 1.2, eps = 1e-9;
    const Coulomb::State stick{Vec3(0.3 * law.sliding_stretch(g), 0, 0)};
    const Coulomb::State slide{Vec3(law.sliding_stretch(g), 0, 0)};
    auto force_change = [&](const Coulomb::State& s, const Vec3& d) {
        return Vec3((law.force(g, law.next_state(g, s, d)).tangential - law.force(g, s).tangential) / eps);
    };
    const ContactStiffness ks = law.stiffness(g, stick), kl = law.stiffness(g, slide);
    CHECK(ks.normal == Approx(1e5 * abar));
    CHECK(ks.tangential == Approx(5e4 * abar));
    CHECK(ks.sliding_direction.norm() == 0.0);
    CHECK((kl.sliding_direction - Vec3(1, 0, 0)).norm() < 1e-15);
    for (const Vec3& d : {Vec3(1, 0, 0), Vec3(0, 1, 0)}) {
        CHECK((force_change(stick, eps * d) - ks.tangential * d).norm() < 1e-5 * ks.tangential);
        const Mat3 resisted = Mat3::Identity() - kl.sliding_direction * kl.sliding_direction.transpose();
        CHECK((force_change(slide, eps * d) - kl.tangential * resisted * d).norm() < 1e-5 * kl.tangential);
    }
    // μ = 0: no tangential spring at all.
    const Coulomb smooth{.kn = 1e5, .kt = 5e4, .mu = 0.0};
    CHECK(smooth.stiffness(g, {}).tangential == 0.0);
    CHECK(!smooth.has_tangential_spring());
}

TEST_CASE("implicit contacts: a rigid rotation of a touching pair stretches no spring", "[implicit]") {
    std::mt19937_64 rng(12);
    for (double aj : {1.0, 1.4}) {
        const Vec3 n = test::random_unit(rng), omega = test::random_vector(rng);
        // Exactly touching (h = 0): both lever arms end at the same contact point.
        const PairGeometry g = touching(n, 1.0, aj, 0.0);
        const PairMatrix K = contact_stiffness_matrix(g, {.normal = 1e5, .tangential = 5e4});
        PairVector u;  // rotation about the centre of i
        u << Vec3::Zero(), omega, omega.cross(g.r), omega;
        CHECK((K * u).norm() < 1e-10 * K.norm() * omega.norm());
        // With an overlap δ_n the lever arms a_i n and −a_j n miss each other by δ_n, and the
        // tangential spring sees a sliding speed δ_n |Ω × n| (as the explicit law does).
        const double overlap = 1e-3;
        const PairGeometry o = touching(n, 1.0, aj, overlap);
        PairVector w;
        w << Vec3::Zero(), omega, omega.cross(o.r), omega;
        const double expected = 5e4 * overlap * omega.cross(n).norm();  // ContactStiffness holds k_t ā
        const PairVector f = contact_stiffness_matrix(o, {.normal = 1e5, .tangential = 5e4}) * w;
        CHECK(f.head<3>().norm() == Approx(expected).epsilon(1e-9));
    }
}

TEST_CASE("implicit contacts: R_FU + h K_C is symmetric positive definite on dense configurations", "[implicit]") {
    auto c = init::random_bidisperse<3>({.n = 60, .phi = 0.6, .seed = 21});
    Simulation sim(c, Lubrication<SqueezeTangential>{}, Coulomb{.kn = 1e5, .kt = 5e4, .mu = 1.0},
                   LinearlyImplicitEuler{}, MaxDisplacement{.d_max = 2e-3});
    for (int k = 0; k < 60; ++k) sim.step();
    REQUIRE(sim.contact_count() > 10);
    const Eigen::MatrixXd A = sim.velocity_solver().augmented_resistance().dense();
    const Eigen::MatrixXd R = sim.velocity_solver().resistance().dense();
    CHECK((A - A.transpose()).norm() == 0.0);
    CHECK(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A).eigenvalues().minCoeff() > 0.0);
    // What the springs add, h K_C, is positive semi-definite and not small next to R_FU.
    const Eigen::VectorXd added = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A - R).eigenvalues();
    CHECK(added.minCoeff() > -1e-9 * added.maxCoeff());
    CHECK(added.maxCoeff() > 1.0);
}

TEST_CASE("implicit contacts: the scheme's velocities solve the implicit system, the state's the model, split into "
          "V_H and V_C exactly", "[implicit]") {
    auto c = init::random_bidisperse<3>({.n = 60, .phi = 0.58, .seed = 22});
    Simulation sim(c, Lubrication<SqueezeTangential>{}, Coulomb{.kn = 1e5, .kt = 5e4, .mu = 1.0},
                   LinearlyImplicitEuler{}, MaxDisplacement{.d_max = 2e-3});
    for (int k = 0; k < 80; ++k) sim.step();
    REQUIRE(sim.contact_count() > 10);
    const auto& vs = sim.velocity_solver();
    auto relative = [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return (a - b).norm() / b.norm(); };
    // The scheme moves with the spring force at the end of its step, F_C(x) − h K_C U, pair by
    // pair (built here by hand from the states), which (R_FU + h K_C) V balances.
    const ShearSolution& sol = sim.solution();
    Eigen::VectorXd f = Eigen::VectorXd::Zero(sol.v.size()), f_state = f;
    const double h = sim.solved_dt();
    auto generalized = [](const PairGeometry& g, const ContactForce& fc) {
        PairVector ft;
        ft << fc.total(), (g.ai * g.n).cross(fc.tangential), -fc.total(), (g.aj * g.n).cross(fc.tangential);
        return ft;
    };
    auto add = [](Eigen::VectorXd& to, const Pair& p, const PairVector& ft) {
        to.segment<6>(6 * p.i) += ft.head<6>();
        to.segment<6>(6 * p.j) += ft.tail<6>();
    };
    sim.for_each_contact([&](const Pair& p, const PairGeometry& g, const Coulomb::State& s) {
        const ContactForce f0 = sim.contact_law().force(g, s);
        const PairVector u = imposed_pair_velocity<3>(g, sim.box().direction()) + pair_velocity_relative_to_flow<3>(sol.v, p.i, p.j);
        const PairVector implicit = generalized(g, f0) - h * contact_stiffness_matrix(g, sim.contact_law().stiffness(g, s)) * u;
        add(f, p, implicit);
        add(f_state, p, generalized(g, f0));
        // The scheme's pair forces are the same forces, torques from the lever arms.
        const ContactForce* fp = sol.springs.find(p);
        REQUIRE(fp != nullptr);
        CHECK((generalized(g, *fp) - implicit).norm() < 1e-10 * implicit.norm());
    });
    CHECK(relative(sol.f_contact, f) < 1e-12);
    // (R_FU + h K_C) V = R_FE:E∞ + F_C(x) − h K_C U∞, i.e. R_FU V = R_FE:E∞ + F_C(x) − h K_C U.
    CHECK(relative(vs.resistance().multiply(sol.v), vs.strain_force() + f) < 1e-9);
    // What the simulation reports is the state's: the springs' forces in the state, the model's
    // velocities R_FU V = R_FE:E∞ + F_C(x), split into V_H from R_FU alone and V_C from F_C.
    CHECK(relative(sim.contact_force(), f_state) < 1e-12);
    CHECK(relative(vs.resistance().multiply(sim.velocity()), vs.strain_force() + f_state) < 1e-9);
    CHECK(relative(vs.resistance().multiply(sim.velocity_hydro()), vs.strain_force()) < 1e-9);
    CHECK(relative(vs.resistance().multiply(sim.velocity_contact()), sim.contact_force()) < 1e-9);
    CHECK((sim.velocity_hydro() + sim.velocity_contact() - sim.velocity()).norm() < 1e-14 * sim.velocity().norm());
    sim.for_each_contact([&](const Pair& p, const PairGeometry& g, const Coulomb::State& s) {
        CHECK((sim.spring_force(p, g).total() - sim.contact_law().force(g, s).total()).norm() == 0.0);
    });
    // and differs from the scheme's, which belongs to the step after the state.
    CHECK(relative(sol.v, sim.velocity()) > 1e-6);
}

TEST_CASE("implicit contacts: a 2D monolayer solves the restricted implicit system", "[implicit]") {
    auto c = init::random_bidisperse<2>({.n = 60, .phi = 0.78, .seed = 24});
    const Coulomb law{.kn = 1e5, .kt = 5e4, .mu = 1.0};
    Simulation sim(c, Lubrication<SqueezeTangential>{}, law, LinearlyImplicitEuler{}, MaxDisplacement{.d_max = 2e-3});
    for (int k = 0; k < 80; ++k) {
        sim.step();
        sim.for_each_contact([&](const Pair&, const PairGeometry& g, const Coulomb::State& s) {
            const ContactForce f = law.force(g, s);
            REQUIRE(f.tangential.norm() <= law.mu * f.normal.norm() * (1 + 1e-12) + 1e-300);
        });
    }
    REQUIRE(sim.contact_count() > 10);
    const auto& vs = sim.velocity_solver();
    auto relative = [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return (a - b).norm() / b.norm(); };
    // The scheme's V balances the springs at the end of its step; the state's split its own.
    CHECK(relative(vs.resistance().multiply(sim.solution().v), vs.strain_force() + sim.solution().f_contact) < 1e-9);
    CHECK(relative(vs.resistance().multiply(sim.velocity_hydro()), vs.strain_force()) < 1e-9);
    CHECK(relative(vs.resistance().multiply(sim.velocity_contact()), sim.contact_force()) < 1e-9);
    // The implicit matrix is R_FU plus the springs' stiffness in (U_x, U_y, Ω_z) only.
    const Eigen::MatrixXd added = vs.augmented_resistance().dense() - vs.resistance().dense();
    CHECK(added.rows() == 3 * 60);
    CHECK(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(added).eigenvalues().minCoeff() > -1e-9 * added.norm());
}

TEST_CASE("implicit contacts: a spring pressed against its dashpot relaxes at the exact rate", "[implicit]") {
    const double kn = 1e5, overlap = 1e-3, delta = Lubrication<SqueezeTangential>{}.delta;
    const double lambda = normal_rate(kn, delta), tau = 1.0 / lambda;
    SECTION("explicit Euler is unstable beyond dt = 2 tau, the implicit scheme is not") {
        // One step of explicit Euler multiplies the overlap by 1 − λΔt: beyond Δt = 2τ the
        // pair overshoots and separates by more than it overlapped.
        Simulation ex(stacked_pair(overlap), Lubrication<SqueezeTangential>{}, Frictionless{.kn = kn}, Euler{},
                      FixedStep{.dt = 2.2 * tau});
        ex.step();
        const double gap = ex.box().separation(ex.positions()[0], ex.positions()[1]).norm() - 2.0;
        CHECK(gap == Approx(overlap * (2.2 - 1.0)).epsilon(1e-3));
        // Linearly implicit at Δt = 100τ: δ ← δ / (1 + λΔt), monotone and never negative.
        Simulation im(stacked_pair(overlap), Lubrication<SqueezeTangential>{}, Frictionless{.kn = kn},
                      LinearlyImplicitEuler{}, FixedStep{.dt = 100.0 * tau});
        double last = overlap;
        for (int k = 0; k < 3; ++k) {
            im.step();
            const double now = overlap_of(im);
            CHECK(now == Approx(last / 101.0).epsilon(1e-3));
            CHECK(now < last);
            last = now;
        }
    }
    SECTION("it converges at first order to the exponential") {
        const double T = 2.0 * tau, exact = overlap * std::exp(-lambda * T);
        const double e1 = std::abs(overlap_after<LinearlyImplicitEuler>(kn, overlap, T / 40, T) - exact);
        const double e2 = std::abs(overlap_after<LinearlyImplicitEuler>(kn, overlap, T / 80, T) - exact);
        const double e3 = std::abs(overlap_after<LinearlyImplicitEuler>(kn, overlap, T / 160, T) - exact);
        INFO("errors " << e1 << " " << e2 << " " << e3);
        CHECK(e1 / e2 == Approx(2.0).epsilon(0.05));
        CHECK(e2 / e3 == Approx(2.0).epsilon(0.05));
        CHECK(e3 < 0.015 * exact);
    }
}

TEST_CASE("no lubrication: a spring relaxes against the drag alone, at the exact rate", "[implicit]") {
    // Without lubrication the stacked pair has no dashpot: dδ/dt = −λ δ with λ = 2 k_n ā / 1
    // (drag 1 on each sphere). Explicit Euler multiplies δ by 1 − λΔt per step, the linearly
    // implicit scheme divides it by 1 + λΔt; both exactly, the geometry being linear along z.
    const double kn = 1e3, overlap = 1e-3, lambda = 2.0 * kn, dt = 0.3 / lambda;
    Simulation ex(stacked_pair(overlap), Lubrication<NoLubrication>{}, Frictionless{.kn = kn}, Euler{}, FixedStep{.dt = dt});
    Simulation im(stacked_pair(overlap), Lubrication<NoLubrication>{}, Frictionless{.kn = kn}, LinearlyImplicitEuler{},
                  FixedStep{.dt = dt});
    double explicit_overlap = overlap, implicit_overlap = overlap;
    for (int k = 0; k < 5; ++k) {
        ex.step();
        im.step();
        explicit_overlap *= 1.0 - lambda * dt;
        implicit_overlap /= 1.0 + lambda * dt;
        CHECK(overlap_of(ex) == Approx(explicit_overlap).epsilon(1e-9));
        CHECK(overlap_of(im) == Approx(implicit_overlap).epsilon(1e-9));
    }
    CHECK(ex.velocity_hydro().norm() == 0.0);
    CHECK(ex.velocity_solver().factorizations() == 0);
}

TEST_CASE("implicit contacts: a sticking tangential spring relaxes at its exact rate, with rotations", "[implicit]") {
    // The stacked pair with a stretch along x: the spring k_t ā ξ pulls i along +x and j along
    // −x and turns both about +y. ξ relaxes as dξ/dt = −k_t ā (J_t R_FU⁻¹ J_tᵀ) ξ; the rate
    // comes from the assembled R_FU of the pair and the lever arms, by hand here.
    const double kn = 1e3, kt = 5e4, overlap = 1e-3;
    const Coulomb law{.kn = kn, .kt = kt, .mu = 1e6};  // never slides
    const Vec3 xi0(2e-6, 0, 0);
    auto make = [&](auto scheme, double dt) {
        Simulation sim(stacked_pair(overlap), Lubrication<SqueezeTangential>{}, law, scheme, FixedStep{.dt = dt});
        ContactHistory<Coulomb::State> st;
        st.push_back({0, 1}, {xi0});
        sim.restore_contact_states(st);
        return sim;
    };
    auto stretch = [](const auto& sim) { return sim.contact_history().entries().at(0).state.xi.x(); };
    const Eigen::MatrixXd R = make(Euler{}, 1e-3).velocity_solver().resistance().dense();
    // x-component of the sliding velocity U_j − U_i + a_i n × Ω_i + a_j n × Ω_j with n = e_z,
    // a = 1: (e_z × Ω)_x = −Ω_y.
    Eigen::MatrixXd Jt = Eigen::MatrixXd::Zero(1, 12);
    Jt(0, 0) = -1.0;   // U_i,x
    Jt(0, 6) = 1.0;    // U_j,x
    Jt(0, 4) = -1.0;   // Ω_i,y
    Jt(0, 10) = -1.0;  // Ω_j,y
    const double lambda = kt * (Jt * R.inverse() * Jt.transpose())(0, 0);
    const double tau = 1.0 / lambda;
    INFO("tangential relaxation time " << tau);
    const double delta = Lubrication<SqueezeTangential>{}.delta;
    REQUIRE(300.0 * tau * normal_rate(kn, delta) < 0.1);  // the overlap hardly changes meanwhile
    // Implicit at Δt = 100τ decays monotonically and keeps its sign.
    auto im = make(LinearlyImplicitEuler{}, 100.0 * tau);
    double last = xi0.x();
    for (int k = 0; k < 3; ++k) {
        im.step();
        CHECK(stretch(im) > 0.0);
        CHECK(stretch(im) < last);
        CHECK(stretch(im) == Approx(last / 101.0).epsilon(1e-2));
        last = stretch(im);
    }
    // Explicit Euler beyond 2τ overshoots: ξ ← (1 − λΔt) ξ.
    auto ex = make(Euler{}, 2.5 * tau);
    ex.step();
    CHECK(stretch(ex) == Approx(-1.5 * xi0.x()).epsilon(1e-2));
    // First-order convergence of the implicit scheme to ξ₀ e^{−λT}.
    const double T = 2.0 * tau, exact = xi0.x() * std::exp(-lambda * T);
    double err[3];
    for (int r = 0; r < 3; ++r) {
        auto sim = make(LinearlyImplicitEuler{}, T / (40 << r));
        sim.run_to_strain(T);
        err[r] = std::abs(stretch(sim) - exact);
    }
    INFO("errors " << err[0] << " " << err[1] << " " << err[2]);
    CHECK(err[0] / err[1] == Approx(2.0).epsilon(0.08));
    CHECK(err[1] / err[2] == Approx(2.0).epsilon(0.08));
}

TEST_CASE("implicit contacts: steps follow d_max on a frictional dense suspension", "[implicit]") {
    // Same start, same d_max: the explicit step sits at the tangential springs' stability
    // bound, the implicit one is set by d_max, so it takes fewer and longer steps.
    auto c = init::random_bidisperse<3>({.n = 60, .phi = 0.58, .seed = 23});
    const Coulomb law{.kn = 1e5, .kt = 5e4, .mu = 1.0};
    Simulation ex(c, Lubrication<SqueezeTangential>{}, law, Euler{}, MaxDisplacement{.d_max = 2e-3});
    Simulation im(c, Lubrication<SqueezeTangential>{}, law, LinearlyImplicitEuler{}, MaxDisplacement{.d_max = 2e-3});
    ex.run_to_strain(0.05);
    im.run_to_strain(0.05);
    INFO("explicit " << ex.steps() << " steps, implicit " << im.steps());
    CHECK(2 * im.steps() < ex.steps());
    CHECK(im.max_overlap() < 1e-2);
}
