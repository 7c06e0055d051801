#include <lubdyn/contact/contact_law.hpp>
#include <lubdyn/io/config_file.hpp>
#include <lubdyn/init/random_bidisperse.hpp>
#include <lubdyn/simulation/simulation.hpp>

#include <catch2/catch.hpp>

using namespace lubdyn;

namespace {

// Two spheres overlapping by `overlap` along a tilted direction in a large box.
Configuration<3> pressed_pair(double ai, double aj, double overlap, const Vec3& n) {
    Configuration<3> c{LeesEdwardsBox<3>(Vec3(30, 30, 30)), {}};
    const Vec3 centre(15, 15, 15);
    c.particles.position = {centre, centre + (ai + aj - overlap) * n};
    c.particles.radius = {ai, aj};
    return c;
}

}  // namespace

TEST_CASE("contacts: two pressed spheres feel k_n a-bar overlap along n, equal and opposite", "[contact]") {
    const Vec3 n = Vec3(1, -2, 0.5).normalized();
    for (double aj : {1.0, 1.4}) {
        const double ai = 1.0, overlap = 2e-3, kn = 3e4;
        Simulation sim(pressed_pair(ai, aj, overlap, n), Lubrication<SqueezeTangential>{}, Frictionless{.kn = kn},
                       Euler{}, MaxDisplacement{});
        const Eigen::VectorXd& f = sim.contact_force();
        const double expected = kn * 0.5 * (ai + aj) * overlap;
        INFO("a_j = " << aj);
        CHECK((f.segment<3>(0) + expected * n).norm() < 1e-9 * expected);  // pushes i away from j
        CHECK((f.segment<3>(6) - expected * n).norm() < 1e-9 * expected);
        CHECK(f.segment<3>(3).norm() == 0.0);  // no torque from a normal force
        CHECK(sim.contact_count() == 1);
        CHECK(sim.max_overlap() == Approx(overlap));
    }
}

TEST_CASE("contacts: Coulomb stretch slides onto the bound and stays in the tangent plane", "[contact]") {
    const Coulomb law{.kn = 1e4, .kt = 5e3, .mu = 0.5};
    PairGeometry g{Vec3(1.999, 0, 0), Vec3(1, 0, 0), 1.999, -1e-3, -1e-3, 1.0, 1.0};
    const Coulomb::State s0{};
    // A small slide stays elastic.
    const auto s1 = law.next_state(g, s0, Vec3(0, 1e-5, 0));
    CHECK(s1.xi.y() == Approx(1e-5));
    // A large slide is rescaled onto |F_t| = μ F_n.
    const auto s2 = law.next_state(g, s0, Vec3(0.3, 1.0, 0.0));
    const ContactForce f = law.force(g, s2);
    CHECK(f.tangential.norm() == Approx(0.5 * f.normal.norm()).epsilon(1e-12));
    CHECK(std::abs(s2.xi.dot(g.n)) < 1e-15);
    // As the pair rotates, the stretch is carried into the new tangent plane with its length.
    PairGeometry turned = g;
    turned.n = Vec3(1, 1, 0).normalized();
    const auto s3 = law.next_state(turned, s1, Vec3::Zero());
    CHECK(std::abs(s3.xi.dot(turned.n)) < 1e-15);
    CHECK(s3.xi.norm() == Approx(s1.xi.norm()));
}

TEST_CASE("contacts: laws reject bad parameters by name", "[contact]") {
    CHECK_THROWS_WITH((Coulomb{.mu = -0.1}.validate()), Catch::Matchers::Contains("'mu'"));
    CHECK_THROWS_WITH((Coulomb{.kt = 0.0}.validate()), Catch::Matchers::Contains("'kt'"));
    CHECK_THROWS_WITH((Frictionless{.kn = -1.0}.validate()), Catch::Matchers::Contains("'kn'"));
}

TEST_CASE("contacts: frictionless law has no state and no tangential force", "[contact]") {
    static_assert(!Frictionless::tracks_history);
    static_assert(std::is_empty_v<Frictionless::State>);
    auto c = init::random_bidisperse<3>({.n = 60, .phi = 0.56, .seed = 4});
    Simulation sim(c, Lubrication<SqueezeTangential>{}, Frictionless{}, Euler{}, MaxDisplacement{});
    for (int k = 0; k < 50; ++k) {
        sim.step();
        CHECK(sim.contact_history().size() == 0);
        sim.for_each_contact([&](const Pair&, const PairGeometry& g, const Frictionless::State& s) {
            CHECK(sim.contact_force(g, s).tangential.norm() == 0.0);
        });
    }
}

TEMPLATE_TEST_CASE("contacts: Coulomb bound holds after every step and history lives and dies with the contact",
                   "[contact]", Euler, PredictorCorrector, LinearlyImplicitEuler) {
    auto c = init::random_bidisperse<3>({.n = 70, .phi = 0.57, .seed = 5});
    const Coulomb law{.kn = 1e4, .kt = 5e3, .mu = 0.3};
    Simulation sim(c, Lubrication<SqueezeTangential>{}, law, TestType{}, MaxDisplacement{.d_max = 1e-3});
    std::map<std::uint64_t, Vec3> before;
    sim.for_each_contact([&](const Pair& p, const PairGeometry&, const Coulomb::State& s) { before[p.key()] = s.xi; });
    std::size_t sliding = 0, new_contacts = 0, opened = 0, kept_through_rebuild = 0;
    for (int k = 0; k < 400; ++k) {
        const auto builds = sim.neighbor_builds();
        sim.step();
        std::map<std::uint64_t, Vec3> now;
        sim.for_each_contact([&](const Pair& p, const PairGeometry& g, const Coulomb::State& s) {
            const ContactForce f = sim.contact_force(g, s);
            REQUIRE(f.tangential.norm() <= law.mu * f.normal.norm() * (1 + 1e-12) + 1e-300);
            if (f.tangential.norm() >= law.mu * f.normal.norm() * (1 - 1e-9) && f.normal.norm() > 0) ++sliding;
            now[p.key()] = s.xi;
            if (!before.count(p.key())) {
                CHECK(s.xi.norm() == 0.0);  // a new contact starts unstretched
                ++new_contacts;
            } else if (sim.neighbor_builds() != builds && before[p.key()].norm() > 0) {
                CHECK(s.xi.norm() > 0.0);  // history survives the rebuild
                ++kept_through_rebuild;
            }
        });
        for (const auto& [key, xi] : before) {
            if (!now.count(key)) {
                ++opened;
                CHECK(sim.contact_history().find({static_cast<std::uint32_t>(key >> 32), static_cast<std::uint32_t>(key)}) == nullptr);
            }
        }
        CHECK(sim.contact_history().size() == now.size());
        before = std::move(now);
    }
    CHECK(sliding > 0);
    CHECK(new_contacts > 0);
    CHECK(opened > 0);
    CHECK(kept_through_rebuild > 0);
}

TEMPLATE_TEST_CASE("contacts: frictionless and Coulomb with mu = 0 follow the same trajectory", "[contact]", Euler,
                   PredictorCorrector, LinearlyImplicitEuler) {
    auto c = init::random_bidisperse<3>({.n = 60, .phi = 0.56, .seed = 6});
    Simulation a(c, Lubrication<SqueezeTangential>{}, Frictionless{.kn = 1e4}, TestType{}, MaxDisplacement{});
    Simulation b(c, Lubrication<SqueezeTangential>{}, Coulomb{.kn = 1e4, .kt = 5e3, .mu = 0.0}, TestType{},
                 MaxDisplacement{});
    for (int k = 0; k < 150; ++k) {
        a.step();
        b.step();
    }
    REQUIRE(a.contact_count() > 0);
    CHECK(a.strain() == Approx(b.strain()).epsilon(1e-13));
    double worst = 0.0;
    for (std::size_t i = 0; i < c.particles.size(); ++i) {
        worst = std::max(worst, a.box().separation(a.positions()[i], b.positions()[i]).norm());
    }
    CHECK(worst < 1e-12);
}

TEST_CASE("contacts: a restart from a checkpoint continues the trajectory with its contact states", "[contact]") {
    auto c = init::random_bidisperse<3>({.n = 70, .phi = 0.57, .seed = 9});
    const Coulomb law{.kn = 1e4, .kt = 5e3, .mu = 0.5};
    Simulation a(c, Lubrication<SqueezeTangential>{}, law, Euler{}, FixedStep{.dt = 2e-4});
    for (int k = 0; k < 100; ++k) a.step();
    // Through the checkpoint text, as a user's restart would go.
    io::CheckpointRecord ck{io::to_record(a.configuration()), {}};
    for (const auto& e : a.contact_history().entries()) ck.contacts.push_back({e.pair.i, e.pair.j, e.state.xi});
    std::stringstream text;
    io::write_checkpoint(text, ck);
    const auto back = io::parse_checkpoint(text, "restart");
    Simulation b(io::from_record<3>(back.config), Lubrication<SqueezeTangential>{}, law, Euler{}, FixedStep{.dt = 2e-4});
    ContactHistory<Coulomb::State> states;
    for (const auto& rc : back.contacts) states.push_back({rc.i, rc.j}, {rc.xi});
    REQUIRE(states.size() > 0);
    b.restore_contact_states(states);
    CHECK((a.velocity() - b.velocity()).norm() < 1e-10 * a.velocity().norm());
    for (int k = 0; k < 30; ++k) {
        a.step();
        b.step();
    }
    double worst = 0.0;
    for (std::size_t i = 0; i < c.particles.size(); ++i) {
        worst = std::max(worst, a.box().separation(a.positions()[i], b.positions()[i]).norm());
    }
    CHECK(worst < 1e-9);
    // Without the states the tangential springs restart from zero and the motion differs.
    Simulation fresh(io::from_record<3>(back.config), Lubrication<SqueezeTangential>{}, law, Euler{}, FixedStep{.dt = 2e-4});
    CHECK((fresh.velocity() - b.velocity()).norm() > 1e-6 * b.velocity().norm());
    ContactHistory<Coulomb::State> wrong;
    wrong.push_back({0, 69}, {Vec3(1e-5, 0, 0)});
    if (a.box().separation(a.positions()[0], a.positions()[69]).norm() > 3.0) {
        CHECK_THROWS_WITH(fresh.restore_contact_states(wrong), Catch::Matchers::Contains("pair (0, 69)"));
    }
}
