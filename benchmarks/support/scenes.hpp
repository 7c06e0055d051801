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

/// A 3D start of N particles at φ, generated with seed 1 (its cost grows linearly with N:
/// BM_GenerateLarge, docs/benchmarks.md).
inline Configuration<3> large_start(std::size_t n, double phi) {
    return init::random_bidisperse<3>({.n = n, .phi = phi, .seed = 1});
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
