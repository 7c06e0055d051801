#include <lubdyn/neighbors/pair_list.hpp>

#include "../support/random_particles.hpp"

#include <catch2/catch.hpp>

#include <random>
#include <set>

using namespace lubdyn;

namespace {

// Every pair within cut-off + `extra`, over all pairs: by trying every image, or (the
// cheaper check, once minimum_image is verified) through the box's nearest image.
template <int D>
std::set<Pair> brute_force_pairs(const LeesEdwardsBox<D>& box, const Particles& p, const PairList<D>& list,
                                 double extra, bool all_images = true) {
    std::set<Pair> pairs;
    for (std::uint32_t i = 0; i < p.size(); ++i) {
        for (std::uint32_t j = i + 1; j < p.size(); ++j) {
            const double r = all_images ? test::brute_force_image(box, p.position[i], p.position[j]).norm()
                                        : box.separation(p.position[i], p.position[j]).norm();
            if (r < list.cutoff(p.radius[i], p.radius[j]) + extra) pairs.insert({i, j});
        }
    }
    return pairs;
}

template <int D>
void check_against_brute_force(const Vec3& lengths, std::size_t n, double strain, std::uint64_t seed) {
    LeesEdwardsBox<D> box(lengths, strain);
    const auto p = test::random_particles(box, n, seed);
    PairList<D> list({.max_gap = 0.5, .skin = 0.4});
    list.build(box, p.position, p.radius);
    const std::vector<Pair> got(list.pairs().begin(), list.pairs().end());
    const auto expected = brute_force_pairs(box, p, list, 0.4);
    INFO("D = " << D << ", L = " << lengths.transpose() << ", strain = " << strain << ", seed = " << seed);
    REQUIRE(std::is_sorted(got.begin(), got.end()));
    REQUIRE(std::adjacent_find(got.begin(), got.end()) == got.end());  // no duplicates
    REQUIRE(std::set<Pair>(got.begin(), got.end()) == expected);
    for (const Pair& pr : got) REQUIRE(pr.i < pr.j);
}

}  // namespace

TEST_CASE("pair list: equals brute force in 3D at many strains and box sizes", "[neighbors]") {
    for (double strain : {0.0, 0.5, 1.0, 0.123, 0.77, 3.3, 1000.01}) {
        check_against_brute_force<3>(Vec3(20, 20, 20), 700, strain, 1);
        check_against_brute_force<3>(Vec3(8, 9.5, 8.5), 60, strain, 2);   // two cells per side
        check_against_brute_force<3>(Vec3(13, 8.1, 17), 150, strain, 3);  // uneven
    }
}

TEST_CASE("pair list: equals brute force in 2D at many strains and box sizes", "[neighbors]") {
    for (double strain : {0.0, 0.5, 1.0, 0.123, 0.77, 3.3, 1000.01}) {
        check_against_brute_force<2>(Vec3(40, 40, 0), 500, strain, 4);
        check_against_brute_force<2>(Vec3(8, 8, 0), 20, strain, 5);
        check_against_brute_force<2>(Vec3(31, 9, 0), 120, strain, 6);
    }
}

TEST_CASE("pair list: box too small for a unique nearest image is rejected", "[neighbors]") {
    LeesEdwardsBox<3> box(Vec3(7, 20, 20));
    const auto p = test::random_particles(box, 10, 1);
    PairList<3> list;
    CHECK_THROWS_WITH(list.build(box, p.position, p.radius), Catch::Matchers::Contains("box Lx"));
    CHECK_THROWS_AS(PairList<3>({.max_gap = 0.5, .skin = 0.0}), InvalidParameter);
}

TEST_CASE("pair list: rebuilds when it must and not otherwise", "[neighbors]") {
    LeesEdwardsBox<3> box(Vec3(18, 18, 18));
    auto p = test::random_particles(box, 400, 9);
    PairList<3> list({.max_gap = 0.5, .skin = 0.4});
    list.build(box, p.position, p.radius);
    REQUIRE(list.builds() == 1);
    CHECK_FALSE(list.needs_rebuild(box, p.position));

    SECTION("pure affine shear of a small strain needs no rebuild") {
        const double dgamma = 0.05;  // 0.05 × 3.5 = 0.175 < skin
        for (auto& r : p.position) r = box.wrap(r + Vec3(dgamma * (r.y() - 9.0), 0, 0));
        box.advance_strain(dgamma);
        CHECK_FALSE(list.needs_rebuild(box, p.position));
        box.advance_strain(0.1);  // 0.15 × 3.5 > skin
        CHECK(list.needs_rebuild(box, p.position));
    }
    SECTION("one particle moving by more than skin/2 forces a rebuild") {
        p.position[17] = box.wrap(p.position[17] + Vec3(0, 0, 0.21));
        CHECK(list.needs_rebuild(box, p.position));
        CHECK(list.update(box, p.position, p.radius));
        CHECK(list.builds() == 2);
        CHECK_FALSE(list.update(box, p.position, p.radius));
    }
    SECTION("a particle crossing the sheared boundary is not mistaken for a jump") {
        box.set_strain(0.4);
        list.build(box, p.position, p.radius);
        p.position[3] = Vec3(5.0, 17.99, 4.0);
        list.build(box, p.position, p.radius);
        p.position[3] = box.wrap(Vec3(5.0, 18.01, 4.0));  // re-enters at the bottom, shifted
        CHECK_FALSE(list.needs_rebuild(box, p.position));
    }
}

TEST_CASE("pair list: never misses a pair while it declines to rebuild", "[neighbors]") {
    for (std::uint64_t seed : {21u, 22u}) {
        LeesEdwardsBox<3> box(Vec3(16, 16, 16));
        auto p = test::random_particles(box, 300, seed);
        PairList<3> list({.max_gap = 0.5, .skin = 0.3});
        list.build(box, p.position, p.radius);
        std::mt19937_64 rng(5);
        std::normal_distribution<double> kick(0.0, 0.01);
        for (int step = 0; step < 300; ++step) {
            const double dgamma = 0.004;
            for (auto& r : p.position) {
                r = box.wrap(r + Vec3(dgamma * (r.y() - 8.0) + kick(rng), kick(rng), kick(rng)));
            }
            box.advance_strain(dgamma);
            list.update(box, p.position, p.radius);
            const auto in_range = brute_force_pairs(box, p, list, 0.0, false);
            const std::set<Pair> listed(list.pairs().begin(), list.pairs().end());
            REQUIRE(std::includes(listed.begin(), listed.end(), in_range.begin(), in_range.end()));
        }
        CHECK(list.builds() > 2);      // it did rebuild along the way
        CHECK(list.builds() < 150);    // but not every step
    }
}
