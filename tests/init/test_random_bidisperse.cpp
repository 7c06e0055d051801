#include <lubdyn/init/random_bidisperse.hpp>

#include <catch2/catch.hpp>

#include <array>
#include <cmath>

using namespace lubdyn;
using Catch::Matchers::Contains;

namespace {

template <int D>
double largest_overlap(const Configuration<D>& c) {
    double worst = 0.0;
    const auto& p = c.particles;
    for (std::size_t i = 0; i < p.size(); ++i) {
        for (std::size_t j = i + 1; j < p.size(); ++j) {
            const double r = c.box.separation(p.position[i], p.position[j]).norm();
            worst = std::max(worst, p.radius[i] + p.radius[j] - r);
        }
    }
    return worst;
}

}  // namespace

TEST_CASE("generator: 3D at phi = 0.62 reaches the target without overlaps", "[init]") {
    const auto c = init::random_bidisperse<3>({.n = 400, .phi = 0.62, .seed = 3});
    CHECK(c.packing_fraction() == Approx(0.62).epsilon(1e-12));
    CHECK(largest_overlap(c) <= 1e-3);
    // Equal total volume: N_large / N_small = 1 / 1.4³.
    const auto n_large = std::count(c.particles.radius.begin(), c.particles.radius.end(), 1.4);
    const auto n_small = std::count(c.particles.radius.begin(), c.particles.radius.end(), 1.0);
    CHECK(n_large + n_small == 400);
    CHECK(n_small == std::llround(400 / (1 + 1 / (1.4 * 1.4 * 1.4))));
    for (const Vec3& r : c.particles.position) {
        for (int k = 0; k < 3; ++k) {
            CHECK(r[k] >= 0.0);
            CHECK(r[k] < c.box.lengths()[k]);
        }
    }
}

TEST_CASE("generator: 2D monolayer at area fraction 0.80", "[init]") {
    const auto c = init::random_bidisperse<2>({.n = 400, .phi = 0.80, .seed = 4});
    CHECK(c.packing_fraction() == Approx(0.80).epsilon(1e-12));
    CHECK(largest_overlap(c) <= 1e-3);
    for (const Vec3& r : c.particles.position) CHECK(r.z() == 0.0);
    const auto n_small = std::count(c.particles.radius.begin(), c.particles.radius.end(), 1.0);
    CHECK(n_small == std::llround(400 / (1 + 1 / (1.4 * 1.4))));  // equal total area
}

TEST_CASE("generator: compressed in stages, it leaves no overlap above max_overlap, in a sheared box too, and fills "
          "the box evenly", "[init]") {
    for (double strain : {0.0, 0.37}) {
        const init::BidisperseParams p{.n = 3000, .phi = 0.56, .seed = 5, .max_overlap = 5e-5, .strain = strain};
        const auto c = init::random_bidisperse<3>(p);
        CHECK(c.packing_fraction() == Approx(0.56).epsilon(1e-12));
        CHECK(c.box.strain() == strain);
        CHECK(largest_overlap(c) <= p.max_overlap);  // through the sheared images too
        // Each octant of the box holds an eighth of the particles, within five standard deviations.
        std::array<int, 8> count{};
        for (const Vec3& r : c.particles.position) {
            int k = 0;
            for (int d = 0; d < 3; ++d) k = 2 * k + (r[d] >= 0.5 * c.box.lengths()[d]);
            ++count[k];
        }
        for (int k : count) CHECK(std::abs(k - 375.0) < 5.0 * std::sqrt(375.0));
    }
}

TEST_CASE("generator: reproducible by seed and different across seeds", "[init]") {
    const init::BidisperseParams p{.n = 200, .phi = 0.5, .size_ratio = 1.4, .volume_ratio = 2.0, .seed = 8};
    const auto a = init::random_bidisperse<3>(p);
    const auto b = init::random_bidisperse<3>(p);
    auto q = p;
    q.seed = 9;
    const auto c = init::random_bidisperse<3>(q);
    CHECK(a.particles.position == b.particles.position);
    CHECK(a.particles.position != c.particles.position);
    const auto n_large = std::count(a.particles.radius.begin(), a.particles.radius.end(), 1.4);
    // Volume ratio 2: N_large / N_small = 2 / 1.4³.
    CHECK(n_large == 200 - std::llround(200 / (1 + 2 / (1.4 * 1.4 * 1.4))));
}

TEST_CASE("generator: bad parameters are rejected with their names", "[init]") {
    CHECK_THROWS_WITH(init::random_bidisperse<3>({.phi = -0.1}), Contains("'phi'") && Contains("-0.1"));
    CHECK_THROWS_WITH(init::random_bidisperse<3>({.phi = 0.63}), Contains("'phi'") && Contains("0.62"));
    CHECK_THROWS_WITH(init::random_bidisperse<2>({.phi = 0.81}), Contains("'phi'") && Contains("0.8"));
    CHECK_THROWS_WITH(init::random_bidisperse<3>({.size_ratio = 0.5}), Contains("'size_ratio'"));
    CHECK_THROWS_WITH(init::random_bidisperse<3>({.volume_ratio = -1}), Contains("'volume_ratio'"));
    // A mixture that rounds to one kind only: 200 particles at size ratio 10 and equal volumes
    // would have 0.2 large ones.
    CHECK_THROWS_WITH(init::random_bidisperse<3>({.n = 200, .phi = 0.5, .size_ratio = 10.0}),
                      Contains("'n' = 200") && Contains("a particle of each size"));
    CHECK_NOTHROW(init::random_bidisperse<3>({.n = 200, .phi = 0.5, .size_ratio = 10.0, .volume_ratio = 0.0}));
    CHECK_THROWS_WITH(init::random_bidisperse<3>({.n = 5, .phi = 0.5}), Contains("'n'"));
}
