// Large systems, one pass each (N = 10⁴ and 10⁵, φ = 0.56, 3D): the generator, the pair list,
// the assembly of R_FU with the block-Jacobi preconditioner, and one cold conjugate-gradient
// solve of the strain-driven velocities, with each phase's seconds and the process's peak
// memory (run one N per process for the peak to be its own:
// --benchmark_filter='BM_LargeSystem/100000'); the start is generated (bench::large_start).
#include <lubdyn/init/random_bidisperse.hpp>
#include <lubdyn/solver/cholmod_solver.hpp>
#include <lubdyn/solver/conjugate_gradient.hpp>
#include <lubdyn/solver/velocity_solver.hpp>

#include "../support/scenes.hpp"

#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <chrono>

namespace {

using namespace lubdyn;

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void BM_LargeSystem(benchmark::State& state) {
    const auto n = static_cast<std::size_t>(state.range(0));
    const int threads = static_cast<int>(state.range(1));
    using Solver = WithFallback<ConjugateGradient, CholmodSolver>;
    for (auto _ : state) {
        auto t0 = std::chrono::steady_clock::now();
        const auto c = bench::large_start(n, 0.56);
        state.counters["generate_s"] = seconds_since(t0);
        t0 = std::chrono::steady_clock::now();
        PairList<3> list;
        list.build(c.box, c.particles.position, c.particles.radius);
        state.counters["pairs_s"] = seconds_since(t0);
        VelocitySolver<3, SqueezeTangential, Solver> vs(Lubrication<SqueezeTangential>{},
                                                        Solver(ConjugateGradient({.threads = threads}), CholmodSolver{}));
        t0 = std::chrono::steady_clock::now();
        vs.assemble(c.box, c.particles.position, c.particles.radius, list.pairs());
        state.counters["assembly_s"] = seconds_since(t0);
        t0 = std::chrono::steady_clock::now();
        vs.factorize(c.box, c.particles.position, c.particles.radius, list.pairs());
        state.counters["preconditioner_s"] = seconds_since(t0);
        t0 = std::chrono::steady_clock::now();
        benchmark::DoNotOptimize(vs.velocities().data());
        state.counters["solve_s"] = seconds_since(t0);
        state.counters["iterations"] = static_cast<double>(vs.linear_solver().iterative().iterations());
        state.counters["fallbacks"] = static_cast<double>(vs.linear_solver().fallbacks());
        state.counters["pairs"] = static_cast<double>(list.pairs().size());
        state.counters["R_MB"] = static_cast<double>(vs.resistance().csc().values.size()) * 12e-6;
    }
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    state.counters["peak_MB"] = static_cast<double>(u.ru_maxrss) / 1024.0;
}
BENCHMARK(BM_LargeSystem)->ArgsProduct({{10000, 100000}, {1, 2}})->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
