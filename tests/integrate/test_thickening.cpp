// Rate-dependent forces and stress control (MODEL.md section 9): the exponential repulsion and
// its virial against the formula, critical-load friction, the linearity of the stress in the
// rate, stress control recovering the imposed stress, and exact restarts with both.
#include <lubdyn/init/random_bidisperse.hpp>
#include <lubdyn/simulation/simulation.hpp>
#include <lubdyn/solver/cholmod_solver.hpp>
#include <lubdyn/solver/reused_factorization.hpp>
#include <lubdyn/stress/observables.hpp>
#include <lubdyn/stress/pair_views.hpp>

#include <catch2/catch.hpp>

#include "../support/restart.hpp"

#include <cmath>
#include <numbers>

using namespace lubdyn;

namespace {

PairGeometry pair_at(const Vec3& n, double ai, double aj, double gap) {
    const double d = ai + aj + gap;
    return {d * n, n, d, gap, 2.0 * gap / (ai + aj), ai, aj};
}

// Two spheres in a large box, apart along the gradient direction y by gap h.
Configuration<3> two_spheres(double ai, double aj, double h) {
    Configuration<3> c{LeesEdwardsBox<3>(Vec3(40, 40, 40)), {}};
    c.particles.position = {Vec3(20, 20, 20), Vec3(20, 20 + ai + aj + h, 20)};
    c.particles.radius = {ai, aj};
    return c;
}

// σ_xy in F₀/a² of a simulation's state.
template <class Sim>
double shear_stress_of(const Sim& sim) {
    return ShearFlow::stress_of(rheology(stress_of(sim).total()).eta_r, sim.rate());
}

const Lubrication<SqueezeTangential> lub{.delta = 1e-3, .max_gap = 0.5};

}  // namespace

TEST_CASE("repulsion: the force is F_R0 a_i a_j/(a_i + a_j) exp(-h/lambda) on the surface gap h, its contact value at "
          "contact, none beyond the cut-off in reduced gap", "[thickening]") {
    const ExponentialRepulsion rep{.amplitude = 2.0, .debye_length = 0.05, .cutoff = 8.0};
    const Vec3 n = Vec3(1, 2, -2).normalized();
    const double ai = 1.0, aj = 1.4, contact = 2.0 * ai * aj / (ai + aj);
    for (double xi : {0.01, 0.05, 0.2, 0.39}) {
        const double h = 0.5 * xi * (ai + aj);  // the surface gap, 1.2 ξ for this pair
        CHECK(rep.magnitude(pair_at(n, ai, aj, h)) == Approx(contact * std::exp(-h / 0.05)).epsilon(1e-14));
    }
    CHECK(rep.magnitude(pair_at(n, ai, aj, -1e-3)) == Approx(contact).epsilon(1e-15));
    CHECK(rep.magnitude(pair_at(n, ai, aj, 0.5 * 0.41 * (ai + aj))) == 0.0);
    CHECK(rep.range() == Approx(0.4));
    CHECK(ExponentialRepulsion{.amplitude = 0.0}.range() == 0.0);
    CHECK_THROWS_WITH((ExponentialRepulsion{.amplitude = 1.0, .debye_length = -0.1}.validate()),
                      Catch::Contains("debye_length") && Catch::Contains("-0.1"));
}

TEST_CASE("repulsion: two spheres feel it at the state's rate, and its virial is the stress's repulsion part", "[thickening]") {
    // Beyond lubrication range (ξ = 0.6 > 0.5) but inside the repulsion's (10 λ = 1): the pair
    // list covers both ranges, and only the repulsion and the drag act.
    const double h = 0.6, lambda = 0.1, rate = 2.5;
    const ExponentialRepulsion rep{.amplitude = 1.0, .debye_length = lambda};
    Simulation sim(two_spheres(1.0, 1.0, h), lub, Frictionless{}, Euler{}, MaxDisplacement{}, CholmodSolver{},
                   SimulationOptions{.flow = ShearFlow::imposed_rate(rate)}, rep);
    REQUIRE(sim.pairs().size() == 1);
    const double f = 0.5 * std::exp(-h / lambda);  // F_R0 a a/(2a), units F₀
    // In units 6πη₀a²γ̇ the force reads F/γ̇; against the drag (1 each) V_y = ∓F/γ̇.
    CHECK(sim.velocity()[1] == Approx(-f / rate).epsilon(1e-12));
    CHECK(sim.velocity()[7] == Approx(f / rate).epsilon(1e-12));
    // σ = (6π/V) Σ sym(r, F_i) with r = (0, 2 + h, 0) and F_i = −(F/γ̇) e_y (units η₀γ̇).
    const StressComponents s = stress_of(sim);
    const double volume = 40.0 * 40.0 * 40.0;
    CHECK(s.repulsion(1, 1) == Approx(-6.0 * std::numbers::pi / volume * (2.0 + h) * f / rate).epsilon(1e-12));
    CHECK(std::abs(s.repulsion(0, 1)) < 1e-18);
    CHECK(s.contact()(1, 1) == Approx(s.repulsion(1, 1)).epsilon(1e-12));
    CHECK(s.reduced()(1, 1) == Approx(s.repulsion(1, 1)).epsilon(1e-12));
    // Ñ₁'s pair view sees the repulsion (normal force F/γ̇, > 0 repulsive).
    const auto pairs = pair_normal_forces_of(sim);
    REQUIRE(pairs.size() == 1);
    CHECK(pairs[0].normal_force == Approx(f / rate).epsilon(1e-12));
    // Time runs as strain over rate.
    const double dt = sim.step();
    CHECK(sim.time() == Approx(dt / rate).epsilon(1e-15));
}

TEST_CASE("critical load: frictionless at or below F_CL with the stretch reset, Coulomb with mu (F_n - F_CL) above",
          "[thickening][contact]") {
    const Coulomb law{.kn = 1e3, .kt = 5e2, .mu = 0.8, .critical_load = 1.0};
    const Vec3 n(0, 1, 0), slide(1e-3, 0, 0);
    const double abar = 1.2;
    const PairGeometry below = pair_at(n, 1.0, 1.4, -0.5e-3);  // F_n = 0.6 < F_CL
    const PairGeometry above = pair_at(n, 1.0, 1.4, -2e-3);    // F_n = 2.4 > F_CL
    CHECK(!law.frictional(below));
    CHECK(law.frictional(above));
    const Coulomb::State stretched{Vec3(2e-4, 0, 0)};
    CHECK(law.next_state(below, stretched, slide).xi == Vec3::Zero());
    CHECK(law.stiffness(below, stretched).tangential == 0.0);
    CHECK(law.stiffness(above, {}).tangential == Approx(5e2 * abar));
    // Above: the bound is μ (F_n − F_CL) = 0.8 × 1.4 on |k_t ā ξ|.
    const Coulomb::State far = law.next_state(above, {}, Vec3(1.0, 0, 0));
    CHECK(law.force(above, far).tangential.norm() == Approx(0.8 * (1e3 * abar * 2e-3 - 1.0)).epsilon(1e-12));
    CHECK(law.slides(above, far));
    // A small slide sticks.
    const Coulomb::State near = law.next_state(above, {}, Vec3(1e-5, 0, 0));
    CHECK(near.xi.x() == Approx(1e-5));
    CHECK(!law.slides(above, near));
    // F_CL = 0 is plain Coulomb friction.
    const Coulomb plain{.kn = 1e3, .kt = 5e2, .mu = 0.8};
    CHECK(plain.sliding_stretch(below) == Approx(0.8 * 1e3 * 0.5e-3 / 5e2).epsilon(1e-15));
    CHECK_THROWS_WITH((Coulomb{.critical_load = -1.0}.validate()), Catch::Contains("critical_load"));
}

TEMPLATE_TEST_CASE("stress control: the stress is affine in the rate, and the rate solved for carries the imposed stress "
                   "after every step", "[thickening]", Euler, LinearlyImplicitEuler) {
    const auto config = init::random_bidisperse<3>({.n = 40, .phi = 0.5, .seed = 51});
    const Coulomb law{.kn = 2e3, .kt = 1e3, .mu = 1.0, .critical_load = 0.5};
    const ExponentialRepulsion rep{.amplitude = 1.0, .debye_length = 0.05};
    auto at_rate = [&](double rate) {
        return Simulation(config, lub, law, Euler{}, MaxDisplacement{.d_max = 1e-3}, CholmodSolver{},
                          SimulationOptions{.flow = ShearFlow::imposed_rate(rate)}, rep);
    };
    // Linearity: 6π σ_xy = γ̇ s_H + s_C, so σ(3) follows from σ(1) and σ(2) (explicit springs:
    // the velocities do not depend on a step).
    const double s1 = shear_stress_of(at_rate(1.0)), s2 = shear_stress_of(at_rate(2.0)), s3 = shear_stress_of(at_rate(3.0));
    CHECK(s3 == Approx(2.0 * s2 - s1).epsilon(1e-11));
    REQUIRE(s2 - s1 > 0.0);
    // The rate that carries σ(2) is 2.
    const double sigma = s2;
    Simulation sim(config, lub, law, TestType{}, MaxDisplacement{.d_max = 1e-3}, CholmodSolver{},
                   SimulationOptions{.flow = ShearFlow::imposed_stress(sigma)}, rep);
    if constexpr (!TestType::implicit_springs) CHECK(sim.rate() == Approx(2.0).epsilon(1e-10));
    double time = 0.0;
    for (int k = 0; k < 30; ++k) {
        // The state's rate carries the imposed stress in the state; the step moves at the rate
        // its scheme solved for (the same with explicit springs).
        const double rate = sim.solution().rate;
        if constexpr (!TestType::implicit_springs) CHECK(sim.rate() == rate);
        CHECK(shear_stress_of(sim) == Approx(sigma).epsilon(1e-10));
        time += sim.step() / rate;
    }
    CHECK(shear_stress_of(sim) == Approx(sigma).epsilon(1e-10));
    CHECK(sim.time() == Approx(time).epsilon(1e-14));
    CHECK(sim.contact_count() > 0);
    CHECK(sim.frictional_count() <= sim.contact_count());
}

TEMPLATE_TEST_CASE("stress control with the reused factor: V and the rate stay within the tolerance of a direct solve "
                   "of each state, the forces' column relaxed", "[thickening]", Euler, LinearlyImplicitEuler) {
    // ShearSystem::solve solves b_flow + u₀ b_forces to the tolerance and b_forces only to what
    // the change of 1/γ̇ needs; each step's V against a fresh direct solve of the same state.
    const Coulomb law{.kn = 2e3, .kt = 1e3, .mu = 1.0, .critical_load = 0.5};
    const ExponentialRepulsion rep{.amplitude = 1.0, .debye_length = 0.05};
    const SimulationOptions options{.flow = ShearFlow::imposed_stress(0.5)};
    const double tolerance = ReusedFactorization<CholmodSolver>::Options{}.tolerance;
    Simulation sim(init::random_bidisperse<3>({.n = 150, .phi = 0.55, .seed = 53}), lub, law, TestType{},
                   MaxDisplacement{.d_max = 5e-4}, ReusedFactorization<CholmodSolver>{}, options, rep);
    double worst_v = 0.0, worst_rate = 0.0;
    for (int k = 0; k < 120; ++k) {
        sim.step();
        ShearSystem<3, SqueezeTangential, Coulomb, CholmodSolver, ExponentialRepulsion> direct(lub, law, {}, options, rep);
        auto state = direct.prepare(sim.configuration());
        state.contacts = direct.restored_contacts(state, sim.contact_history());
        const ShearSolution d = direct.solve(state, TestType::implicit_springs ? sim.solved_dt() : 0.0, 1.0);
        worst_v = std::max(worst_v, (sim.solution().v - d.v).norm() / d.v.norm());
        worst_rate = std::max(worst_rate, std::abs(sim.solution().rate / d.rate - 1.0));
    }
    INFO("largest relative error of V " << worst_v << " and of the rate " << worst_rate << " at tolerance " << tolerance);
    CHECK(worst_v < 100.0 * tolerance);
    CHECK(worst_rate < 100.0 * tolerance);
    CHECK(worst_v > 0.0);  // the solves were iterative
    CHECK(sim.velocity_solver().linear_solver().pcg_solves() + sim.velocity_solver().augmented_linear_solver().pcg_solves() > 0);
    CHECK(sim.contact_count() > 0);
}

TEST_CASE("stress control: in a monolayer too, the rate solved for is the one whose stress was imposed", "[thickening]") {
    // The split takes the non-contacting pairs' stresslets through R_FE : E∞ (reciprocity); in 2D
    // R_FE : E∞ and V keep only (U_x, U_y, Ω_z).
    const Coulomb law{.kn = 2e3, .kt = 1e3, .mu = 1.0, .critical_load = 0.5};
    const ExponentialRepulsion rep{.amplitude = 1.0, .debye_length = 0.05};
    auto make = [&](const Configuration<2>& c, const ShearFlow& flow) {
        return Simulation(c, lub, law, Euler{}, MaxDisplacement{.d_max = 1e-3}, CholmodSolver{},
                          SimulationOptions{.flow = flow}, rep);
    };
    auto sheared = make(init::random_bidisperse<2>({.n = 40, .phi = 0.75, .seed = 52}), ShearFlow::imposed_rate(2.0));
    for (int k = 0; k < 200 && sheared.contact_count() < 8; ++k) sheared.step();
    const Configuration<2> config = sheared.configuration();  // touching pairs, their springs unstretched
    const auto at_rate = make(config, ShearFlow::imposed_rate(2.0));
    REQUIRE(at_rate.contact_count() > 0);
    const auto sim = make(config, ShearFlow::imposed_stress(shear_stress_of(at_rate)));
    CHECK(sim.rate() == Approx(2.0).epsilon(1e-10));
}

TEST_CASE("stress control: bad flow parameters are refused by name, and a stress the forces alone exceed holds the "
          "rate", "[thickening]") {
    CHECK_THROWS_WITH(ShearFlow::imposed_stress(-1.0), Catch::Contains("stress") && Catch::Contains("-1"));
    CHECK_THROWS_WITH(ShearFlow::imposed_rate(0.0), Catch::Contains("rate"));
    // 6πσ = γ̇ s_H + s_C: with s_C above 6πσ no positive rate carries σ, and the rate is held
    // at a thousandth of 6πσ/s_H.
    const ShearFlow flow = ShearFlow::imposed_stress(1.0);
    CHECK(flow.rate(2.0, 6.0 * std::numbers::pi - 4.0) == Approx(2.0));
    CHECK_FALSE(flow.held(2.0, 2.0));
    const double held = flow.rate(2.0, 7.0 * std::numbers::pi);
    CHECK(held == Approx(ShearFlow::held_fraction * 3.0 * std::numbers::pi).epsilon(1e-15));
    CHECK(flow.held(held, 2.0));
    CHECK_FALSE(ShearFlow::imposed_rate(1e-9).held(1e-9, 2.0));
    CHECK_THROWS_WITH(flow.rate(0.0, 1.0), Catch::Contains("s_H"));

    // A state whose repulsion alone carries twice the imposed stress: the rate is held, the
    // stress is the split's at that rate (above the imposed one), and the steps go on.
    const auto config = init::random_bidisperse<3>({.n = 40, .phi = 0.5, .seed = 52});
    const Coulomb law{.kn = 2e3, .kt = 1e3, .mu = 1.0, .critical_load = 0.5};
    const ExponentialRepulsion rep{.amplitude = 1.0, .debye_length = 0.05};
    auto at = [&](ShearFlow f) {
        return Simulation(config, lub, law, Euler{}, MaxDisplacement{.d_max = 1e-3}, CholmodSolver{},
                          SimulationOptions{.flow = f}, rep);
    };
    const double s1 = shear_stress_of(at(ShearFlow::imposed_rate(1.0))), s2 = shear_stress_of(at(ShearFlow::imposed_rate(2.0)));
    const double s_hydro = 6.0 * std::numbers::pi * (s2 - s1), s_forces = 6.0 * std::numbers::pi * s1 - s_hydro;
    REQUIRE(s_forces > 0.0);
    const double sigma = 0.5 * s_forces / (6.0 * std::numbers::pi);
    auto sim = at(ShearFlow::imposed_stress(sigma));
    CHECK(sim.rate_held());
    CHECK(sim.rate() == Approx(ShearFlow::held_fraction * 6.0 * std::numbers::pi * sigma / s_hydro).epsilon(1e-9));
    CHECK(shear_stress_of(sim) == Approx((sim.rate() * s_hydro + s_forces) / (6.0 * std::numbers::pi)).epsilon(1e-9));
    CHECK(shear_stress_of(sim) > 1.9 * sigma);
    const double strain = sim.strain();
    for (int k = 0; k < 5; ++k) sim.step();
    CHECK(sim.strain() > strain);
}

TEMPLATE_TEST_CASE("stress control: a restart from what a checkpoint holds continues bit for bit, with the repulsion "
                   "and critical-load friction", "[thickening]", Euler, LinearlyImplicitEuler) {
    const Coulomb law{.kn = 2e3, .kt = 1e3, .mu = 1.0, .critical_load = 0.5};
    const ExponentialRepulsion rep{.amplitude = 1.0, .debye_length = 0.05};
    const SimulationOptions options{.flow = ShearFlow::imposed_stress(0.5)};
    Simulation a(init::random_bidisperse<3>({.n = 40, .phi = 0.52, .seed = 52}), lub, law, TestType{},
                 MaxDisplacement{.d_max = 1e-3}, CholmodSolver{}, options, rep);
    for (int k = 0; k < 20; ++k) a.step();
    a.rebuild_neighbors();  // where a run writes its checkpoint
    Configuration<3> c{LeesEdwardsBox<3>(a.box().lengths(), a.strain()), a.configuration().particles};
    c.box.restore_offset(a.box().offset());
    Simulation b(c, lub, law, TestType{}, MaxDisplacement{.d_max = 1e-3}, CholmodSolver{}, options, rep);
    b.restore_clock(a.clock());
    b.restore_contact_states(a.contact_history());
    CHECK(b.velocity() == a.velocity());
    CHECK(b.rate() == a.rate());
    test::check_steps_alike(a, b, 40);
    CHECK(a.rate() == b.rate());
}

TEMPLATE_TEST_CASE("set_flow: a new rate or stress solves the same state again, as a simulation built with it does",
                   "[thickening]", Euler, LinearlyImplicitEuler) {
    const auto config = init::random_bidisperse<3>({.n = 40, .phi = 0.5, .seed = 57});
    const Coulomb law{.kn = 2e3, .kt = 1e3, .mu = 1.0, .critical_load = 0.5};
    const ExponentialRepulsion rep{.amplitude = 1.0, .debye_length = 0.05};
    auto make = [&](const ShearFlow& flow) {
        return Simulation(config, lub, law, TestType{}, MaxDisplacement{.d_max = 1e-3}, CholmodSolver{},
                          SimulationOptions{.flow = flow}, rep);
    };
    // The state's own velocities (model_solution): with implicit springs independent of the step.
    auto sim = make(ShearFlow::imposed_rate(0.5));
    sim.set_flow(ShearFlow::imposed_rate(2.0));
    const auto fresh = make(ShearFlow::imposed_rate(2.0));
    CHECK(sim.rate() == 2.0);
    CHECK((sim.velocity() - fresh.velocity()).norm() <= 1e-12 * fresh.velocity().norm());
    // By linearity 6π σ_xy = γ̇ s_H + s_C: the stress of rate 2 imposed brings the rate back to 2.
    const double sigma = shear_stress_of(fresh);
    sim.set_flow(ShearFlow::imposed_rate(0.5));
    sim.set_flow(ShearFlow::imposed_stress(sigma));
    CHECK(sim.flow().stress_controlled());
    CHECK(sim.rate() == Approx(2.0).epsilon(1e-10));
    CHECK(shear_stress_of(sim) == Approx(sigma).epsilon(1e-10));
    sim.step();
    CHECK(shear_stress_of(sim) == Approx(sigma).epsilon(1e-10));
    // A reversed flow stays rate-controlled.
    auto reversed = make(ShearFlow::imposed_rate(1.0));
    reversed.reverse();
    CHECK_THROWS_AS(reversed.set_flow(ShearFlow::imposed_stress(sigma)), InvalidParameter);
}
