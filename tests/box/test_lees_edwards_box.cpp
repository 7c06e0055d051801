#include <lubdyn/box/lees_edwards_box.hpp>

#include "../support/random_particles.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace lubdyn;
using Catch::Matchers::Contains;

TEST_CASE("box: wrapping across the sheared boundary (hand-worked)", "[box]") {
    LeesEdwardsBox<3> box(Vec3(10, 10, 10), 0.25);  // offset 2.5
    CHECK(box.offset() == Approx(2.5));
    // Leaving through the top re-enters at the bottom, shifted back by the offset.
    CHECK((box.wrap(Vec3(3, 11, 4)) - Vec3(0.5, 1, 4)).norm() < 1e-12);
    // Leaving through the bottom re-enters at the top, shifted forward by the offset.
    CHECK((box.wrap(Vec3(1, -1, 4)) - Vec3(3.5, 9, 4)).norm() < 1e-12);
    CHECK((box.wrap(Vec3(9.9, 10.2, -0.5)) - Vec3(7.4, 0.2, 9.5)).norm() < 1e-12);
    CHECK((box.wrap(Vec3(12, 5, 23)) - Vec3(2, 5, 3)).norm() < 1e-12);
}

TEST_CASE("box: minimum image across the sheared boundary (hand-worked)", "[box]") {
    LeesEdwardsBox<3> box(Vec3(10, 10, 10), 0.25);
    // j near the bottom seen from i near the top: its image above sits at (3 + 2.5, 10.5).
    const Vec3 r = box.separation(Vec3(1, 9.5, 5), Vec3(3, 0.5, 5));
    CHECK((r - Vec3(4.5, 1.0, 0.0)).norm() < 1e-12);
    // And the reverse is exactly opposite.
    CHECK((box.separation(Vec3(3, 0.5, 5), Vec3(1, 9.5, 5)) + r).norm() < 1e-12);
    // Within the box nothing changes.
    CHECK((box.separation(Vec3(1, 4, 5), Vec3(2, 5, 6)) - Vec3(1, 1, 1)).norm() < 1e-12);
}

TEST_CASE("box: minimum image equals the nearest of all images at many strains", "[box]") {
    for (std::uint64_t seed : {11u, 12u}) {
        for (double strain : {0.0, 0.5, 1.0, 0.37, 2.71828, 123.456, -0.8}) {
            LeesEdwardsBox<3> box(Vec3(9.0, 11.0, 8.0), strain);
            auto p = test::random_particles(box, 60, seed);
            for (std::size_t i = 0; i < p.size(); ++i) {
                for (std::size_t j = 0; j < p.size(); ++j) {
                    const Vec3 expected = test::brute_force_image(box, p.position[i], p.position[j]);
                    const Vec3 got = box.separation(p.position[i], p.position[j]);
                    if (expected.norm() < 3.9) REQUIRE((got - expected).norm() < 1e-9);
                }
            }
        }
    }
}

TEST_CASE("box: offset stays exact at large strains", "[box]") {
    LeesEdwardsBox<3> box(Vec3(7.3, 11.1, 5.0));
    const double step = 1e-3;
    double gamma = 0.0;
    for (int k = 1; k <= 1'000'000; ++k) {
        box.advance_strain(step);
        gamma = k * step;
    }
    const double expected = std::fmod(gamma * 11.1, 7.3);
    CHECK(box.strain() == Approx(1000.0).epsilon(1e-10));  // a million rounded additions
    CHECK(std::abs(box.offset() - expected) < 1e-8);
    CHECK(box.offset() >= 0.0);
    CHECK(box.offset() < 7.3);
    box.set_strain(-0.2);  // negative strains map into [0, Lx) too
    CHECK(box.offset() == Approx(7.3 - 0.2 * 11.1));
}

TEST_CASE("box: velocity difference across the boundary has the sign of the shear", "[box]") {
    LeesEdwardsBox<3> box(Vec3(10, 10, 10), 0.3);
    const Vec3 top(2, 9.5, 1), bottom(2, 0.5, 1);
    const Vec3 r = box.separation(top, bottom);  // the image of `bottom` lies above `top`
    REQUIRE(r.y() == Approx(1.0));
    const Vec3 du = box.affine_velocity_difference(r);
    CHECK(du.x() == Approx(1.0));  // the image above moves faster in +x
    // Consistent with u∞ at the image: u∞(bottom) + γ̇ L_y − u∞(top).
    const double via_image = box.affine_velocity(bottom).x() + 10.0 - box.affine_velocity(top).x();
    CHECK(du.x() == Approx(via_image));
    CHECK(box.affine_velocity(Vec3(0, 5, 0)).norm() == 0.0);
}

TEST_CASE("box: 2D monolayer ignores z", "[box]") {
    LeesEdwardsBox<2> box(Vec3(10, 10, 3), 0.25);
    CHECK(box.lengths().z() == 0.0);
    CHECK(box.volume() == Approx(100.0));
    CHECK((box.wrap(Vec3(3, 11, 0)) - Vec3(0.5, 1, 0)).norm() < 1e-12);
    CHECK((box.separation(Vec3(1, 9.5, 0), Vec3(3, 0.5, 0)) - Vec3(4.5, 1.0, 0.0)).norm() < 1e-12);
}

TEST_CASE("box: bad lengths are rejected with the parameter named", "[box]") {
    CHECK_THROWS_WITH(LeesEdwardsBox<3>(Vec3(-1, 10, 10)), Contains("box Lx") && Contains("-1"));
    CHECK_THROWS_WITH(LeesEdwardsBox<3>(Vec3(10, 0, 10)), Contains("box Ly"));
    CHECK_THROWS_WITH(LeesEdwardsBox<3>(Vec3(10, 10, std::nan(""))), Contains("box Lz"));
    CHECK_THROWS_AS(LeesEdwardsBox<2>(Vec3(10, std::numeric_limits<double>::infinity(), 0)), InvalidParameter);
    CHECK_NOTHROW(LeesEdwardsBox<2>(Vec3(10, 10, 0)));
}

TEST_CASE("box: an offset advanced step by step is restored exactly, and checked", "[box]") {
    LeesEdwardsBox<3> stepped(Vec3(7.3, 9.1, 8.0));
    for (int k = 0; k < 1000; ++k) stepped.advance_strain(1.0 / 3.0 * 1e-2);
    LeesEdwardsBox<3> restored(stepped.lengths(), stepped.strain());
    CHECK(std::abs(restored.offset() - stepped.offset()) < 1e-12);
    restored.restore_offset(stepped.offset());
    CHECK(restored.offset() == stepped.offset());
    CHECK_THROWS_AS(restored.restore_offset(-0.1), InvalidParameter);
    CHECK_THROWS_AS(restored.restore_offset(7.3), InvalidParameter);
    CHECK_THROWS_AS(restored.restore_offset(std::fmod(stepped.offset() + 1.0, 7.3)), InvalidParameter);
}

TEST_CASE("box: a reversed flow runs its signed strain and offset back, its accumulated strain on", "[box]") {
    LeesEdwardsBox<3> box(Vec3(10, 8, 10), 0.0);
    box.advance_strain(0.5);
    CHECK(box.offset() == Approx(4.0));
    box.reverse();
    CHECK(box.direction() == -1);
    box.advance_strain(0.75);
    CHECK(box.strain() == Approx(1.25));
    CHECK(box.signed_strain() == Approx(-0.25));
    CHECK(box.offset() == Approx(10.0 - 2.0));  // −0.25 × 8 modulo 10
    // The imposed flow changes sign: u∞, its difference across the boundary, E∞ and Ω∞.
    CHECK(box.affine_velocity(Vec3(1, 6, 1)).x() == Approx(-2.0));
    CHECK(box.affine_velocity_difference(Vec3(0, 8, 0)).x() == Approx(-8.0));
    CHECK(box.rate_of_strain()(0, 1) == Approx(-0.5));
    CHECK(box.angular_velocity().z() == Approx(0.5));
    // An offset is restored against the signed strain; a restart's clock and direction too.
    LeesEdwardsBox<3> again(Vec3(10, 8, 10), box.signed_strain());
    again.restore_flow(box.strain(), box.direction());
    again.restore_offset(box.offset());
    CHECK(again.offset() == box.offset());
    CHECK(again.strain() == box.strain());
    CHECK(again.direction() == -1);
    CHECK_THROWS_WITH(again.restore_flow(1.0, 0), Catch::Contains("1 or -1"));
    CHECK_THROWS_WITH(again.restore_offset(5.0), Catch::Contains("signed strain"));
}

