// Configuration generation (random insertion + FIRE overlap relaxation), N = 1000.
#include <lubdyn/init/random_bidisperse.hpp>

#include <benchmark/benchmark.h>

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

}  // namespace
