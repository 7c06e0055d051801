#include <lubdyn/init/random_bidisperse.hpp>
#include <lubdyn/simulation/simulation.hpp>
#include <lubdyn/solver/reused_factorization.hpp>
#include <lubdyn/stress/stress.hpp>

#include <catch2/catch.hpp>

#include "../support/passing_pair.hpp"
#include "../support/restart.hpp"

using namespace lubdyn;
using lubdyn::test::passing_pair;

namespace {

template <class Scheme>
Vec3 final_separation(double dt) {
    Simulation sim(passing_pair(), Lubrication<SqueezeOnly>{.delta = 1e-3, .max_gap = 8.0}, Frictionless{},
                   Scheme{}, FixedStep{.dt = dt});
    sim.run_to_strain(2.0);
    return sim.box().separation(sim.positions()[0], sim.positions()[1]);
}

template <class Scheme>
double convergence_ratio() {
    const Vec3 reference = final_separation<PredictorCorrector>(1e-4);
    const double e1 = (final_separation<Scheme>(0.02) - reference).norm();
    const double e2 = (final_separation<Scheme>(0.01) - reference).norm();
    INFO("errors " << e1 << " " << e2);
    return e1 / e2;
}

}  // namespace

TEST_CASE("integrators: Euler converges at first order", "[integrate]") {
    const double ratio = convergence_ratio<Euler>();
    CHECK(ratio > 1.8);
    CHECK(ratio < 2.2);
}

TEST_CASE("integrators: predictor-corrector converges at second order", "[integrate]") {
    const double ratio = convergence_ratio<PredictorCorrector>();
    CHECK(ratio > 3.6);
    CHECK(ratio < 4.4);
}

TEST_CASE("integrators: Euler and predictor-corrector reach the same trajectory as dt -> 0", "[integrate]") {
    CHECK((final_separation<Euler>(2.5e-4) - final_separation<PredictorCorrector>(2.5e-4)).norm() < 2e-3);
}

TEST_CASE("integrators: a step moves no particle further than d_max relative to the flow", "[integrate]") {
    auto c = init::random_bidisperse<3>({.n = 70, .phi = 0.56, .seed = 2});
    const double dmax = 2e-4;
    Simulation sim(c, Lubrication<SqueezeTangential>{}, Coulomb{}, Euler{}, MaxDisplacement{.d_max = dmax});
    for (int k = 0; k < 100; ++k) {
        const std::vector<Vec3> x0(sim.positions().begin(), sim.positions().end());
        const double speed = sim.max_speed();
        const double dt = sim.step();
        CHECK(dt == Approx(dmax / std::max(speed, 1.0)));
        CHECK(dt <= dmax);  // never more than d_max/γ̇
        for (std::size_t i = 0; i < x0.size(); ++i) {
            Vec3 d = sim.box().separation(x0[i], sim.positions()[i]);
            d.x() -= dt * (x0[i].y() - 0.5 * sim.box().lengths().y());  // remove the affine motion
            REQUIRE(d.norm() <= dmax * (1 + 1e-9));
        }
    }
}

TEST_CASE("integrators: runs end exactly at the requested strain and the offset follows", "[integrate]") {
    auto c = init::random_bidisperse<2>({.n = 60, .phi = 0.7, .seed = 3});
    Simulation sim(c, Lubrication<SqueezeTangential>{}, Coulomb{}, PredictorCorrector{}, MaxDisplacement{.d_max = 2e-3});
    std::size_t calls = 0;
    sim.run_to_strain(0.0123, [&](const auto& s) { ++calls; CHECK(s.strain() <= 0.0123 + 1e-15); });
    CHECK(sim.strain() == Approx(0.0123).epsilon(1e-14));
    CHECK(sim.time() == Approx(0.0123).epsilon(1e-12));
    CHECK(calls == sim.steps());
    CHECK(sim.box().offset() == Approx(std::fmod(0.0123 * sim.box().lengths().y(), sim.box().lengths().x())));
}

TEST_CASE("integrators: stiff contacts (k_n = 1e7, d_max scaled) stay finite and bounded", "[integrate]") {
    auto c = init::random_bidisperse<3>({.n = 70, .phi = 0.56, .seed = 8});
    const double kn = 1e7, dmax = 5e-4 * 1e5 / kn;
    Simulation sim(c, Lubrication<SqueezeTangential>{}, Coulomb{.kn = kn, .kt = kn / 2, .mu = 1.0}, Euler{},
                   MaxDisplacement{.d_max = dmax});
    for (int k = 0; k < 400; ++k) {
        sim.step();
        REQUIRE(sim.velocity().allFinite());
        REQUIRE(sim.max_overlap() < 1e-3);
    }
    CHECK(sim.contact_count() > 0);
}

TEMPLATE_TEST_CASE("integrators: a simulation rebuilt from what a checkpoint stores continues bit for bit", "[integrate]",
                   Euler, PredictorCorrector, LinearlyImplicitEuler) {
    // Dense and frictional, so that contacts form, slide and break over the steps compared; the
    // run crosses the Lees–Edwards boundary, whose offset it advances step by step.
    const Coulomb law{.kn = 1e5, .kt = 5e4, .mu = 1.0};
    const Lubrication<SqueezeTangential> lub{};
    Simulation a(init::random_bidisperse<3>({.n = 40, .phi = 0.55, .seed = 31}), lub, law, TestType{},
                 MaxDisplacement{.d_max = 1e-3}, CholmodSolver{});
    a.run_to_strain(0.03);
    a.rebuild_neighbors();  // where a run writes its checkpoint
    // What a checkpoint holds: positions, radii, box lengths, strain and offset, contact states, clock.
    Configuration<3> c{LeesEdwardsBox<3>(a.box().lengths(), a.strain()), a.configuration().particles};
    CHECK(std::abs(c.box.offset() - a.box().offset()) < 1e-9);
    c.box.restore_offset(a.box().offset());
    Simulation b(c, lub, law, TestType{}, MaxDisplacement{.d_max = 1e-3}, CholmodSolver{});
    b.restore_clock(a.clock());
    b.restore_contact_states(a.contact_history());
    CHECK(b.velocity() == a.velocity());
    CHECK(b.solution().v == a.solution().v);
    test::check_steps_alike(a, b, 150);
    CHECK(a.steps() == b.steps());
    CHECK(a.contact_count() > 5);
}

TEST_CASE("integrators: with implicit springs, measuring the state after every step changes nothing of the trajectory",
          "[integrate]") {
    // The state's velocities and stress, solved afresh after each step, against a run that never
    // asks for them; with the reused factor, whose solves keep warm starts (refactorized only on
    // iterations here, not on the clock, so that both runs take the same decisions).
    using TestType = LinearlyImplicitEuler;
    const Coulomb law{.kn = 1e5, .kt = 5e4, .mu = 1.0};
    const auto c = init::random_bidisperse<3>({.n = 60, .phi = 0.56, .seed = 33});
    auto make = [&] {
        return Simulation(c, Lubrication<SqueezeTangential>{}, law, TestType{}, MaxDisplacement{.d_max = 2e-3},
                          ReusedFactorization<CholmodSolver>({.tolerance = 1e-6, .refactor_ratio = 1e9}));
    };
    auto measured = make(), plain = make();
    double sink = 0.0;
    for (int k = 0; k < 60; ++k) {
        measured.step();
        plain.step();
        sink += stress_of(measured).total()(0, 1) + measured.velocity().norm();
    }
    CHECK(std::isfinite(sink));
    CHECK(measured.configuration().particles.position == plain.configuration().particles.position);
    CHECK(measured.solution().v == plain.solution().v);
    CHECK(measured.steps() == plain.steps());
}

TEST_CASE("integrators: a restored clock is checked", "[integrate]") {
    Simulation sim(init::random_bidisperse<3>({.n = 60, .phi = 0.4, .seed = 32}), Lubrication<SqueezeOnly>{},
                   Frictionless{}, Euler{}, MaxDisplacement{});
    CHECK_THROWS_AS(sim.restore_clock({.time = -1.0, .steps = 0, .last_dt = 0.0, .solved_dt = 1e-4}), InvalidParameter);
    CHECK_THROWS_AS(sim.restore_clock({.time = 1.0, .steps = 0, .last_dt = 0.0, .solved_dt = 0.0}), InvalidParameter);
    sim.restore_clock({.time = 2.5, .steps = 7, .last_dt = 1e-4, .solved_dt = 1e-4});
    CHECK(sim.time() == 2.5);
    CHECK(sim.steps() == 7);
    sim.step();
    CHECK(sim.steps() == 8);
}

TEST_CASE("integrators: two particles at one position are refused, naming them", "[integrate]") {
    auto c = init::random_bidisperse<3>({.n = 60, .phi = 0.4, .seed = 33});
    c.particles.position[17] = c.particles.position[42];
    CHECK_THROWS_WITH(Simulation(c, Lubrication<SqueezeOnly>{}, Frictionless{}, Euler{}, MaxDisplacement{}),
                      Catch::Matchers::Contains("particles 17 and 42") && Catch::Matchers::Contains("distinct centres"));
}
