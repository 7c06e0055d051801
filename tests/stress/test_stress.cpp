#include <lubdyn/init/random_bidisperse.hpp>
#include <lubdyn/simulation/simulation.hpp>
#include <lubdyn/stress/observables.hpp>
#include <lubdyn/stress/pair_views.hpp>
#include <lubdyn/stress/stress.hpp>

#include "../support/random_geometry.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

using namespace lubdyn;

namespace {

template <class Law, class Model = SqueezeTangential, class Scheme = Euler>
auto sheared(std::uint64_t seed, Law law, int steps = 150, Scheme scheme = {}) {
    auto c = init::random_bidisperse<3>({.n = 70, .phi = 0.57, .seed = seed});
    Simulation sim(c, Lubrication<Model>{}, law, scheme, MaxDisplacement{.d_max = 1e-3});
    for (int k = 0; k < steps; ++k) sim.step();
    return sim;
}

// The model's stress of a state (MODEL.md sections 2 and 7) by an evaluation of its own: R_FU
// and R_FE:E∞ from a fresh assembly of the state's pairs, the law's spring forces in the
// contact states, dense solves R_FU V_H = R_FE:E∞ and R_FU V = R_FE:E∞ + F_C.
template <class Sim>
StressComponents model_stress_of(const Sim& sim) {
    VelocitySolver<3, SqueezeTangential, CholmodSolver> vs(sim.lubrication());
    PairList<3> list({.max_gap = sim.lubrication().range(), .skin = 0.3});
    list.build(sim.box(), sim.positions(), sim.radii());
    vs.update(sim.box(), sim.positions(), sim.radii(), list.pairs());
    const auto& law = sim.contact_law();
    auto spring = [&](const Pair& p, const PairGeometry& g) {
        const auto* s = sim.contact_history().find(p);
        return law.force(g, s ? *s : typename Sim::ContactState{});
    };
    Eigen::VectorXd f = Eigen::VectorXd::Zero(vs.strain_force().size());
    for (const Pair& p : list.pairs()) {
        const PairGeometry g = pair_geometry(sim.box(), sim.positions(), sim.radii(), p);
        if (!g.in_contact()) continue;
        const ContactForce c = spring(p, g);
        f.segment<3>(6 * p.i) += c.total();
        f.segment<3>(6 * p.i + 3) += (g.ai * g.n).cross(c.tangential);
        f.segment<3>(6 * p.j) -= c.total();
        f.segment<3>(6 * p.j + 3) += (g.aj * g.n).cross(c.tangential);
    }
    const auto llt = vs.resistance().dense().llt();
    const Eigen::VectorXd vh = llt.solve(vs.strain_force()), v = llt.solve(vs.strain_force() + f);
    return compute_stress(sim.lubrication(), sim.box(), sim.positions(), sim.radii(), list.pairs(), vh,
                          Eigen::VectorXd(v - vh), spring);
}

}  // namespace

TEMPLATE_TEST_CASE("stress: every scheme reports the state's stress, the model's at the state, whatever its step",
                   "[stress]", Euler, PredictorCorrector, LinearlyImplicitEuler) {
    // An overlapping start (contacts at strain 0) and a sheared state: the stress a simulation
    // reports, each component, equals the model's of that state (for linearly implicit springs
    // too, whose velocities belong to the step after it: d_max 4e-3 and 5e-5 alike).
    const Coulomb law{.kn = 1e5, .kt = 5e4, .mu = 1.0};
    auto config = init::random_bidisperse<3>({.n = 100, .phi = 0.57, .seed = 9});
    for (double& a : config.particles.radius) a *= 1.004;  // pairs within 0.8 % of touching overlap
    for (double dmax : {4e-3, 5e-5}) {
        Simulation sim(config, Lubrication<SqueezeTangential>{}, law, TestType{}, MaxDisplacement{.d_max = dmax});
        REQUIRE(sim.contact_count() > 5);
        for (int stage = 0; stage < 2; ++stage) {
            INFO("d_max " << dmax << (stage ? ", sheared" : ", at the start"));
            const StressComponents s = stress_of(sim), m = model_stress_of(sim);
            for (auto part : {&StressComponents::total, &StressComponents::contact, &StressComponents::hydro,
                              &StressComponents::reduced}) {
                CHECK(((s.*part)() - (m.*part)()).norm() < 1e-9 * m.total().norm());
            }
            const Rheology r = rheology(s.total()), rm = rheology(m.total());
            CHECK(r.pressure == Approx(rm.pressure).epsilon(1e-8));
            CHECK(r.N1 == Approx(rm.N1).epsilon(1e-8).margin(1e-8 * rm.eta_r));
            for (int k = 0; k < 60; ++k) sim.step();
        }
    }
}

TEMPLATE_TEST_CASE("stress: components sum to the stress computed from the undivided velocity", "[stress]", Euler,
                   PredictorCorrector, LinearlyImplicitEuler) {
    const auto sim = sheared(1, Coulomb{.kn = 1e4, .kt = 5e3, .mu = 0.5}, 150, TestType{});
    const StressComponents split = stress_of(sim);
    // The same state with V = V_H + V_C put in one piece: no split at all (the spring force is
    // the one the state's velocities balance).
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(sim.velocity().size());
    const StressComponents whole = compute_stress(sim.lubrication(), sim.box(), sim.positions(), sim.radii(), sim.pairs(),
                                                  sim.velocity(), zero, [&](const Pair& p, const PairGeometry& g) {
        return sim.spring_force(p, g);
    });
    const Mat3 total = split.total();
    CHECK((total - whole.total()).norm() < 1e-10 * total.norm());
    CHECK((split.hydro() + split.contact() - total).norm() < 1e-12 * total.norm());
    CHECK((split.reduced_hydro + split.reduced_contact() - split.reduced()).norm() < 1e-12 * total.norm());
    CHECK((split.reduced() - whole.reduced()).norm() < 1e-10 * total.norm());
    CHECK(split.contact_normal.norm() > 0.0);
    CHECK(split.contact_lubrication.norm() > 0.0);
    // Every part is symmetric.
    CHECK((total - total.transpose()).norm() < 1e-12 * total.norm());
}

TEST_CASE("stress: frictionless contacts are purely normal; friction adds the tangential virial", "[stress]") {
    {
        // Squeeze-only lubrication and frictionless springs: the touching pairs' force is along n.
        auto c = init::random_bidisperse<3>({.n = 70, .phi = 0.57, .seed = 2});
        Simulation sim(c, Lubrication<SqueezeOnly>{}, Frictionless{.kn = 1e4}, Euler{}, MaxDisplacement{.d_max = 1e-3});
        for (int k = 0; k < 100; ++k) sim.step();
        const StressComponents s = stress_of(sim);
        REQUIRE(sim.contact_count() > 0);
        CHECK(s.contact_tangential.norm() < 1e-12 * s.contact_normal.norm());
        // The contact pairs' part of σ̃ is the whole contact virial.
        const Mat3 virial = s.contact_normal + s.contact_tangential;
        CHECK((s.reduced_contact() - s.reduced_contact_lubrication - virial).norm() < 1e-12 * virial.norm());
    }
    const auto rough = sheared(2, Coulomb{.kn = 1e4, .kt = 5e3, .mu = 1.0}, 100);
    const StressComponents s = stress_of(rough);
    const Mat3 virial = s.contact_normal + s.contact_tangential;
    CHECK(s.contact_tangential.norm() > 1e-3 * s.contact_normal.norm());
    CHECK((virial - (s.reduced_contact() - s.reduced_contact_lubrication) - s.contact_tangential).norm() <
          1e-12 * virial.norm());
}

TEST_CASE("stress: without lubrication the particle stress is the springs' virial alone", "[stress]") {
    auto c = init::random_bidisperse<3>({.n = 70, .phi = 0.57, .seed = 3});
    Simulation sim(c, Lubrication<NoLubrication>{}, Coulomb{.kn = 1e4, .kt = 5e3, .mu = 1.0}, Euler{},
                   MaxDisplacement{.d_max = 1e-3});
    for (int k = 0; k < 50; ++k) sim.step();
    REQUIRE(sim.contact_count() > 0);
    const StressComponents s = stress_of(sim);
    // The virial Σ r F of the spring forces, by hand (6π/V converts to units of η₀γ̇).
    Mat3 virial = Mat3::Zero();
    sim.for_each_contact([&](const Pair&, const PairGeometry& g, const Coulomb::State& st) {
        const Vec3 f = sim.contact_force(g, st).total();
        virial += 0.5 * (g.r * f.transpose() + f * g.r.transpose());
    });
    virial *= 6.0 * std::numbers::pi / sim.box().volume();
    CHECK((s.contact_normal + s.contact_tangential - virial).norm() < 1e-12 * virial.norm());
    CHECK(s.hydro_lubrication.norm() == 0.0);
    CHECK(s.contact_lubrication.norm() == 0.0);
    CHECK(s.reduced_hydro.norm() == 0.0);
    CHECK((s.total() - s.solvent - virial).norm() < 1e-12 * virial.norm());
}

TEMPLATE_TEST_CASE("stress: squeeze-only frictionless scenes solve translations only, with the full solve's stress",
                   "[stress]", Euler, LinearlyImplicitEuler) {
    // Rotations stay with the flow (Ω = Ω∞) and V_H, V and the stress equal those of the full
    // 6N system solved here densely: R_FU V_H = R_FE:E∞ and R_FU V = R_FE:E∞ + F_C, with F_C the
    // springs' force in the state, which the state's velocities balance (with either scheme).
    auto c = init::random_bidisperse<3>({.n = 70, .phi = 0.57, .seed = 5});
    Simulation sim(c, Lubrication<SqueezeOnly>{}, Frictionless{.kn = 1e4}, TestType{}, MaxDisplacement{.d_max = 1e-3});
    for (int k = 0; k < 60; ++k) sim.step();
    REQUIRE(sim.contact_count() > 0);
    const auto& vs = sim.velocity_solver();
    const Eigen::VectorXd vh = vs.resistance().dense().llt().solve(vs.strain_force());
    const Eigen::VectorXd v = vs.resistance().dense().llt().solve(vs.strain_force() + sim.contact_force());
    auto relative = [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return (a - b).norm() / b.norm(); };
    CHECK(relative(sim.velocity_hydro(), vh) < 1e-10);
    CHECK(relative(sim.velocity(), v) < 1e-10);
    for (std::size_t i = 0; i < 70; ++i) CHECK(angular_part<3>(sim.velocity(), i).norm() < 1e-12);
    const StressComponents s = stress_of(sim);
    const StressComponents full = compute_stress(sim.lubrication(), sim.box(), sim.positions(), sim.radii(), sim.pairs(), vh,
                                                 Eigen::VectorXd(v - vh), contact_forces_of(sim));
    CHECK((s.total() - full.total()).norm() < 1e-10 * full.total().norm());
    CHECK((s.reduced() - full.reduced()).norm() < 1e-10 * full.reduced().norm());
}

TEST_CASE("stress: the contact virial across the sheared boundary uses the image vector", "[stress]") {
    // i near the top, j near the bottom: j's image above i is shifted by the offset.
    Configuration<3> c{LeesEdwardsBox<3>(Vec3(20, 20, 20), 0.3), {}};  // offset 6
    const Vec3 ri(5.0, 19.5, 10.0);
    const Vec3 image = ri + Vec3(1.2, 1.59, 0.3).normalized() * 1.998;  // overlap 2e-3
    const Vec3 rj = c.box.wrap(image);
    REQUIRE(rj.y() < 5.0);  // wrapped to the bottom
    c.particles.position = {ri, rj};
    c.particles.radius = {1.0, 1.0};
    const Frictionless law{.kn = 1e3};
    Simulation sim(c, Lubrication<SqueezeOnly>{}, law, Euler{}, MaxDisplacement{});
    const StressComponents s = stress_of(sim);
    // By hand: r = image − r_i, n = r/|r|; the spring on i is −k_n ā δ n; the dashpot is the
    // squeeze force at the contact value for the solved velocities.
    const Vec3 r = image - ri;
    const Vec3 n = r.normalized();
    const Lubrication<SqueezeOnly> lub{};
    const PairLubrication<SqueezeOnly> op(n, PairScalars<SqueezeOnly>(1.0, 1.0, lub.gap_functions(-1e-3)));
    const Vec3 f = -law.kn * 2e-3 * n + op.force(0, pair_motion<3>(sim.velocity(), Pair{0, 1}), shear_rate_of_strain()).head<3>();
    const Mat3 expected = 6.0 * std::numbers::pi / c.box.volume() * (f.dot(n) * r * n.transpose());
    CHECK((s.contact_normal - expected).norm() < 1e-9 * expected.norm());
}

TEST_CASE("stress: dilute pair in shear gives the squeeze stresslet of the model", "[stress]") {
    // Two equal free spheres along the extension axis n = (1, 1, 0)/√2 at reduced gap ξ.
    // Force balance along n gives the relative speed v = c₁ n·E·n/(c₁ + 2) of each sphere, and
    // S₁ + S₂ = c₁ (n·E·n − v) n n from the X^G and X^M terms (MODEL.md section 3).
    const double xi = 0.01, delta = 1e-3;
    const Vec3 n = Vec3(1, 1, 0).normalized();
    Configuration<3> c{LeesEdwardsBox<3>(Vec3(30, 30, 30)), {}};
    const Vec3 centre(15, 15, 15);
    c.particles.position = {centre - (1 + 0.5 * xi) * n, centre + (1 + 0.5 * xi) * n};
    c.particles.radius = {1.0, 1.0};
    Simulation sim(c, Lubrication<SqueezeOnly>{.delta = delta}, Frictionless{}, Euler{}, MaxDisplacement{});
    const double c1 = 1.0 / (xi + delta), nEn = 0.5;
    const double v = c1 * nEn / (c1 + 2.0);
    // Relative to the flow, each sphere is held back towards the other.
    CHECK(sim.velocity().segment<3>(0).dot(n) == Approx(v).epsilon(1e-10));
    CHECK(sim.velocity().segment<3>(6).dot(n) == Approx(-v).epsilon(1e-10));
    const Mat3 expected = 6.0 * std::numbers::pi / c.box.volume() * c1 * (nEn - v) * n * n.transpose();
    const StressComponents s = stress_of(sim);
    CHECK((s.hydro_lubrication - expected).norm() < 1e-10 * expected.norm());
    CHECK((s.solvent - 2.0 * shear_rate_of_strain()).norm() == 0.0);
    CHECK(rheology(s.total()).eta_r == Approx(1.0 + expected(0, 1)));
}

TEST_CASE("observables: N0 = N2 + N1/2 and the definitions", "[stress]") {
    std::mt19937_64 rng(3);
    for (int k = 0; k < 10; ++k) {
        Mat3 s = test::random_traceless_symmetric(rng) + test::random_vector(rng).x() * Mat3::Identity();
        const Rheology r = rheology(s);
        CHECK(r.N0 == Approx(r.N2 + 0.5 * r.N1));
        CHECK(r.N1 == Approx(s(0, 0) - s(1, 1)));
        CHECK(r.N2 == Approx(s(1, 1) - s(2, 2)));
        CHECK(r.pressure == Approx(-s.trace() / 3.0));
        CHECK(r.N1_over_sigma == Approx(r.N1 / s(0, 1)));
    }
}

TEST_CASE("observables: a ratio over a denominator that is zero to rounding is 0, not 10^15", "[stress]") {
    // The tangential contact virial is traceless (F_t ⊥ r): its Π is rounding noise.
    const auto sim = sheared(2, Coulomb{.kn = 1e4, .kt = 5e3, .mu = 0.5});
    const Mat3 t = stress_of(sim).contact_tangential;
    const double scale = t.cwiseAbs().maxCoeff();
    REQUIRE(scale > 0.0);
    CHECK(std::abs(t.trace()) < 1e-13 * scale);
    const Rheology r = rheology(t);
    CHECK(r.sigma_over_pi == 0.0);
    CHECK(r.N0_over_pi == 0.0);
    CHECK(r.N1_over_sigma == Approx(r.N1 / r.eta_r));
    // A small pressure that is not rounding still divides.
    Mat3 s = t;
    s.diagonal().array() -= 1e-9 * scale;
    CHECK(rheology(s).sigma_over_pi == Approx(rheology(s).eta_r / (1e-9 * scale + t.trace() / -3.0)));
    CHECK(rheology(Mat3::Zero()).sigma_over_pi == 0.0);
}

TEST_CASE("observables: stress rotation angle matches the eigenvectors of the flow-plane stress", "[stress]") {
    for (double n1 : {-3.0, -0.4, 0.0, 0.7, 5.0}) {
        Mat3 s = Mat3::Zero();
        s(0, 1) = s(1, 0) = 2.0;
        s(0, 0) = -10.0 + n1;
        s(1, 1) = -10.0;
        const Rheology r = rheology(s);
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(s.topLeftCorner<2, 2>());
        const Eigen::Vector2d major = eig.eigenvectors().col(1);  // largest eigenvalue
        double angle = std::atan2(major.y(), major.x());
        if (angle < 0) angle += std::numbers::pi;
        // E∞'s extension axis is at 45°; θ_s is the stress's departure from it.
        CHECK(r.theta_s == Approx(angle - 0.25 * std::numbers::pi).margin(1e-12));
        CHECK(r.theta_s == Approx(std::atan((-n1 / 2.0) / (2.0 + std::sqrt(4.0 + n1 * n1 / 4.0)))).margin(1e-14));
    }
}

TEST_CASE("pair views: per-pair N1 contributions add up to the reduced N1", "[stress]") {
    const auto sim = sheared(4, Coulomb{.kn = 1e4, .kt = 5e3, .mu = 0.5});
    const auto pairs = pair_normal_forces_of(sim);
    double sum = 0.0;
    for (const auto& p : pairs) sum += p.n1;
    const Mat3 reduced = stress_of(sim).reduced();
    CHECK(sum == Approx(reduced(0, 0) - reduced(1, 1)).epsilon(1e-10));
    CHECK(compression_angle(Vec3(1, -1, 0).normalized()) == Approx(0.0).margin(1e-15));
    CHECK(compression_angle(Vec3(1, 1, 0).normalized()) == Approx(0.5 * std::numbers::pi));
    CHECK(compression_angle(Vec3(-1, 1, 0).normalized()) == Approx(0.0).margin(1e-15));
}

TEST_CASE("symmetry: a half-turn about the vorticity axis maps the sheared state onto itself", "[stress]") {
    // (x, y, z) → (L_x − x, L_y − y, z) leaves simple shear and the Lees–Edwards images
    // unchanged, so velocities turn with it (U_x, U_y, Ω_x, Ω_y change sign) and the stress
    // (a tensor even under the half-turn) keeps its flow-plane components and N₁, N₂.
    auto c = init::random_bidisperse<3>({.n = 70, .phi = 0.57, .seed = 21, .strain = 0.37});
    const Coulomb law{.kn = 1e4, .kt = 5e3, .mu = 0.5};
    Simulation a(c, Lubrication<SqueezeTangential>{}, law, Euler{}, FixedStep{.dt = 2e-4});
    for (int k = 0; k < 60; ++k) a.step();
    auto turned = a.configuration();
    const Vec3 L = turned.box.lengths();
    for (auto& r : turned.particles.position) r = turned.box.wrap(Vec3(L.x() - r.x(), L.y() - r.y(), r.z()));
    Simulation b(turned, Lubrication<SqueezeTangential>{}, law, Euler{}, FixedStep{.dt = 2e-4});
    ContactHistory<Coulomb::State> states;
    for (const auto& e : a.contact_history().entries()) {
        states.push_back(e.pair, {Vec3(-e.state.xi.x(), -e.state.xi.y(), e.state.xi.z())});
    }
    b.restore_contact_states(states);
    const Eigen::VectorXd va = a.velocity(), vb = b.velocity();
    const Eigen::Matrix<double, 6, 1> flip = (Eigen::Matrix<double, 6, 1>() << -1, -1, 1, -1, -1, 1).finished();
    double worst = 0.0;
    for (std::size_t i = 0; i < c.particles.size(); ++i) {
        worst = std::max(worst, (vb.segment<6>(6 * i) - flip.cwiseProduct(va.segment<6>(6 * i))).norm());
    }
    CHECK(worst < 1e-9 * va.norm());
    const Mat3 sa = stress_of(a).total(), sb = stress_of(b).total();
    CHECK(sb.topLeftCorner<2, 2>().isApprox(sa.topLeftCorner<2, 2>(), 1e-9));
    CHECK(sb(2, 2) == Approx(sa(2, 2)).epsilon(1e-9));
    CHECK(rheology(sb).N1 == Approx(rheology(sa).N1).epsilon(1e-8));
}
