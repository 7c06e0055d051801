// Flow reversal: the direction s = ±1 of the imposed flow (LeesEdwardsBox::reverse,
// Simulation::reverse), checked against Stokes-flow reversibility and against the mirror
// symmetry of the model, not against earlier output.
#include <lubdyn/init/random_bidisperse.hpp>
#include <lubdyn/simulation/simulation.hpp>
#include <lubdyn/stress/observables.hpp>
#include <lubdyn/stress/stress.hpp>

#include <catch2/catch.hpp>

#include "../support/passing_pair.hpp"

using namespace lubdyn;
using lubdyn::test::passing_pair;

namespace {

// Shears 1 strain forward and 1 back; returns how far the pair's separation is from its start.
template <class Scheme>
double return_error(double dt) {
    Simulation sim(passing_pair(), Lubrication<SqueezeOnly>{.delta = 1e-3, .max_gap = 8.0}, Frictionless{}, Scheme{},
                   FixedStep{.dt = dt});
    const Vec3 start = sim.box().separation(sim.positions()[0], sim.positions()[1]);
    sim.run_to_strain(1.0);
    const Vec3 there = sim.box().separation(sim.positions()[0], sim.positions()[1]);
    CHECK((there - start).norm() > 0.5);  // the pair moved
    sim.reverse();
    sim.run_to_strain(2.0);
    CHECK(sim.strain() == Approx(2.0));
    CHECK(sim.signed_strain() == Approx(0.0).margin(1e-12));
    CHECK(std::min(sim.box().offset(), 30.0 - sim.box().offset()) < 1e-9);  // the image is back in place
    return (sim.box().separation(sim.positions()[0], sim.positions()[1]) - start).norm();
}

// The mirror x → −x of a state: positions, the Lees–Edwards offset (the signed strain's sign),
// the tangential stretches.
Configuration<3> mirrored(const Configuration<3>& c) {
    const Vec3 L = c.box.lengths();
    Configuration<3> m{LeesEdwardsBox<3>(L, -c.box.signed_strain()), c.particles};
    for (Vec3& r : m.particles.position) r = m.box.wrap(Vec3(L.x() - r.x(), r.y(), r.z()));
    const double offset = L.x() - c.box.offset();
    m.box.restore_offset(offset >= L.x() ? 0.0 : offset);
    return m;
}

}  // namespace

TEST_CASE("reversal: Stokes flow sheared forward and back returns to its start, within the step error at the scheme's order",
          "[reversal]") {
    const double euler[2] = {return_error<Euler>(0.02), return_error<Euler>(0.01)};
    const double pc[2] = {return_error<PredictorCorrector>(0.02), return_error<PredictorCorrector>(0.01)};
    INFO("Euler " << euler[0] << " " << euler[1] << ", predictor-corrector " << pc[0] << " " << pc[1]);
    CHECK(euler[0] < 0.05);
    CHECK(euler[0] / euler[1] == Approx(2.0).epsilon(0.25));  // first order
    // At least second order; the mid-point rule's leading local error is odd in the flow's sign,
    // so the forward and backward legs cancel it (8× measured).
    CHECK(pc[0] / pc[1] > 3.5);
    CHECK(pc[1] < 1e-3 * euler[1]);
}

TEST_CASE("reversal: a reversed frictional run is the mirror image of the forward run of the mirrored state", "[reversal]") {
    using Sim = Simulation<3, SqueezeTangential, Coulomb, LinearlyImplicitEuler, MaxDisplacement>;
    const Lubrication<SqueezeTangential> lub{.delta = 1e-3, .max_gap = 0.5};
    const Coulomb law{.kn = 1e4, .kt = 5e3, .mu = 1.0};
    Sim a(init::random_bidisperse<3>({.n = 40, .phi = 0.52, .seed = 3}), lub, law, LinearlyImplicitEuler{},
          MaxDisplacement{.d_max = 4e-3});
    a.run_to_strain(0.3);  // contacts with stretched springs
    REQUIRE(a.contact_count() > 10);
    REQUIRE(a.sliding_count() < a.contact_count());
    ContactHistory<Coulomb::State> stretch;
    for (const auto& e : a.contact_history().entries()) {
        stretch.push_back(e.pair, {Vec3(-e.state.xi.x(), e.state.xi.y(), e.state.xi.z())});
    }
    Sim b(mirrored(a.configuration()), lub, law, LinearlyImplicitEuler{}, MaxDisplacement{.d_max = 4e-3});
    b.restore_contact_states(stretch);
    b.restore_clock(a.clock());
    a.reverse();
    CHECK(a.direction() == -1);
    auto flow_frame = [](const auto& sim) { return rheology(stress_of(sim).total(), 3, sim.direction()); };
    // At once: the same configuration under the reversed flow is the mirrored state's.
    INFO("strain " << a.strain());
    CHECK(flow_frame(a).eta_r == Approx(flow_frame(b).eta_r).epsilon(1e-9));
    CHECK(flow_frame(a).N1 == Approx(flow_frame(b).N1).epsilon(1e-9));
    const double a0 = a.strain(), b0 = b.strain();  // b's clock starts at its signed strain
    const std::size_t builds_a = a.neighbor_builds(), builds_b = b.neighbor_builds();
    for (int k = 0; k < 60; ++k) {
        a.step();
        b.step();
    }
    CHECK(a.strain() - a0 == Approx(b.strain() - b0).epsilon(1e-12));
    // The neighbour list's skin check follows the net affine map: as many rebuilds either way.
    CHECK(a.neighbor_builds() - builds_a == b.neighbor_builds() - builds_b);
    CHECK(b.neighbor_builds() > builds_b);
    CHECK(a.signed_strain() == Approx(-b.signed_strain()).epsilon(1e-12));
    const Configuration<3> back = mirrored(b.configuration());
    double worst = 0.0;
    for (std::size_t i = 0; i < a.positions().size(); ++i) {
        worst = std::max(worst, a.box().separation(a.positions()[i], back.particles.position[i]).norm());
    }
    CHECK(worst < 1e-9);
    CHECK(a.contact_count() == b.contact_count());
    const Rheology ra = flow_frame(a), rb = flow_frame(b);
    CHECK(ra.eta_r == Approx(rb.eta_r).epsilon(1e-7));
    CHECK(ra.N1 == Approx(rb.N1).epsilon(1e-7));
    CHECK(ra.N2 == Approx(rb.N2).epsilon(1e-7));
    CHECK(ra.theta_s == Approx(rb.theta_s).epsilon(1e-7));
    // In the lab frame σ_xy changed sign with the flow; the viscosity of the signed rate did not.
    CHECK(stress_of(a).total()(0, 1) == Approx(-stress_of(b).total()(0, 1)).epsilon(1e-7));
    CHECK(ra.eta_r > 0.0);
}

TEST_CASE("reversal: refused under stress control", "[reversal]") {
    Simulation sim(passing_pair(), Lubrication<SqueezeOnly>{.delta = 1e-3, .max_gap = 8.0}, Coulomb{.kn = 1e4, .kt = 5e3, .mu = 1.0, .critical_load = 1.0},
                   Euler{}, FixedStep{.dt = 1e-3}, DefaultLinearSolver{}, SimulationOptions{.flow = ShearFlow::imposed_stress(1.0)});
    CHECK_THROWS_WITH(sim.reverse(), Catch::Contains("rate control only"));
}
