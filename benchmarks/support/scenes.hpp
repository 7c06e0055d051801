// Benchmark scenes: generated configurations with their pair lists, cached per (D, N, φ).
#pragma once

#include <lubdyn/init/random_bidisperse.hpp>

#include <map>
#include <tuple>

namespace lubdyn::bench {

template <int D>
struct Scene {
    Configuration<D> config;
    PairList<D> pairs;
};

/// A 3D start of N particles at φ, generated (seed 1) up to 10 000 particles; above, N/8 are
/// generated and repeated 2 × 2 × 2, because the generator's FIRE relaxation slows down faster
/// than N grows (9.5 s at 10⁴, minutes at 1.6×10⁴; docs/benchmarks.md).
inline Configuration<3> large_start(std::size_t n, double phi) {
    if (n <= 10000) return init::random_bidisperse<3>({.n = n, .phi = phi, .seed = 1});
    const auto c = init::random_bidisperse<3>({.n = n / 8, .phi = phi, .seed = 1});
    const Vec3 l = c.box.lengths();
    Configuration<3> t{LeesEdwardsBox<3>(2.0 * l), {}};
    for (int k = 0; k < 8; ++k) {
        const Vec3 shift((k & 1) * l.x(), (k >> 1 & 1) * l.y(), (k >> 2 & 1) * l.z());
        for (std::size_t p = 0; p < c.particles.size(); ++p) {
            t.particles.position.push_back(c.particles.position[p] + shift);
            t.particles.radius.push_back(c.particles.radius[p]);
        }
    }
    return t;
}

template <int D>
const Scene<D>& scene(std::size_t n, double phi) {
    static std::map<std::tuple<std::size_t, double>, Scene<D>> cache;
    auto it = cache.find({n, phi});
    if (it == cache.end()) {
        Scene<D> s{init::random_bidisperse<D>({.n = n, .phi = phi, .seed = 1}), PairList<D>{}};
        s.pairs.build(s.config.box, s.config.particles.position, s.config.particles.radius);
        it = cache.emplace(std::tuple{n, phi}, std::move(s)).first;
    }
    return it->second;
}

}  // namespace lubdyn::bench
