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
