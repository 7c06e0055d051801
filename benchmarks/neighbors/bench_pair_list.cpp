// Neighbour search: full pair-list build and the per-step rebuild check, N = 10³ … 10⁵ at
// φ = 0.56 (3D) with bidisperse radii at uniformly random positions (the search cost depends
// on the density, not on overlaps). Counters: pairs/s for builds, particles/s for checks.
#include <lubdyn/neighbors/pair_list.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

namespace {

using namespace lubdyn;

struct Scene {
    LeesEdwardsBox<3> box{Vec3(1, 1, 1)};
    std::vector<Vec3> position;
    std::vector<double> radius;
};

Scene random_scene(std::size_t n, double phi) {
    Scene s;
    double volume = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
        s.radius.push_back(k % 4 == 0 ? 1.4 : 1.0);  // ≈ the equal-volume mixture's 27 % large
        volume += 4.0 / 3.0 * M_PI * std::pow(s.radius.back(), 3);
    }
    const double side = std::cbrt(volume / phi);
    s.box = LeesEdwardsBox<3>(Vec3(side, side, side), 0.37);
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(0.0, side);
    for (std::size_t k = 0; k < n; ++k) s.position.emplace_back(u(rng), u(rng), u(rng));
    return s;
}

void BM_PairListBuild(benchmark::State& state) {
    const auto s = random_scene(static_cast<std::size_t>(state.range(0)), 0.56);
    PairList<3> list({.max_gap = 0.5, .skin = 0.4});
    for (auto _ : state) {
        list.build(s.box, s.position, s.radius);
        benchmark::DoNotOptimize(list.pairs().data());
    }
    state.counters["pairs"] = static_cast<double>(list.pairs().size());
    state.counters["pairs/s"] = benchmark::Counter(static_cast<double>(list.pairs().size()),
                                                   benchmark::Counter::kIsIterationInvariantRate);
    state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_PairListBuild)->RangeMultiplier(10)->Range(1000, 100000)->Arg(30000)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);

void BM_PairListRebuildCheck(benchmark::State& state) {
    auto s = random_scene(static_cast<std::size_t>(state.range(0)), 0.56);
    PairList<3> list({.max_gap = 0.5, .skin = 0.4});
    list.build(s.box, s.position, s.radius);
    s.box.advance_strain(1e-4);
    for (auto _ : state) benchmark::DoNotOptimize(list.needs_rebuild(s.box, s.position));
    state.counters["particles/s"] = benchmark::Counter(static_cast<double>(state.range(0)),
                                                       benchmark::Counter::kIsIterationInvariantRate);
    state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_PairListRebuildCheck)->RangeMultiplier(10)->Range(1000, 100000)->Unit(benchmark::kMicrosecond)->Complexity(benchmark::oN);

}  // namespace
