// Configuration generation (random positions at a dilute fraction, compressed in stages with
// FIRE overlap relaxation after each): N = 1000 at two fractions and in 2D, and its growth with
// N from 10³ to 10⁶ at φ = 0.56 (particles per second and the process's peak memory; run one N
// per process for the peak to be its own: --benchmark_filter='BM_GenerateLarge/1000000').
#include <lubdyn/init/random_bidisperse.hpp>

#include <benchmark/benchmark.h>

#include <sys/resource.h>

namespace {

using namespace lubdyn;

void BM_Generate3D(benchmark::State& state) {
    const double phi = static_cast<double>(state.range(0)) / 100.0;
    std::uint64_t seed = 1;
    for (auto _ : state) {
        auto c = init::random_bidisperse<3>({.n = 1000, .phi = phi, .seed = seed++});
        benchmark::DoNotOptimize(c.particles.position.data());
    }
    state.SetLabel("N=1000 phi=" + std::to_string(phi).substr(0, 4));
}
BENCHMARK(BM_Generate3D)->Arg(56)->Arg(62)->Unit(benchmark::kMillisecond);

void BM_Generate2D(benchmark::State& state) {
    std::uint64_t seed = 1;
    for (auto _ : state) {
        auto c = init::random_bidisperse<2>({.n = 1000, .phi = 0.80, .seed = seed++});
        benchmark::DoNotOptimize(c.particles.position.data());
    }
    state.SetLabel("N=1000 phi_area=0.80");
}
BENCHMARK(BM_Generate2D)->Unit(benchmark::kMillisecond);

void BM_GenerateLarge(benchmark::State& state) {
    const auto n = static_cast<std::size_t>(state.range(0));
    for (auto _ : state) {
        auto c = init::random_bidisperse<3>({.n = n, .phi = 0.56, .seed = 1});
        benchmark::DoNotOptimize(c.particles.position.data());
    }
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    state.counters["particles_per_s"] =
        benchmark::Counter(static_cast<double>(n) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
    state.counters["peak_MB"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
}
BENCHMARK(BM_GenerateLarge)->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
