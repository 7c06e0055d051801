// Pair-operator evaluation and assembly of R_FU and R_FE:E∞, 3D at φ = 0.56 and 2D at
// φ_area = 0.78, squeeze + tangential lubrication; the assembly on 1 and 2 threads.
#include <lubdyn/hydro/assembly.hpp>

#include "../support/scenes.hpp"

#include <benchmark/benchmark.h>

namespace {

using namespace lubdyn;

template <int D>
void BM_PairOperators(benchmark::State& state) {
    const auto& s = bench::scene<D>(static_cast<std::size_t>(state.range(0)), D == 3 ? 0.56 : 0.78);
    const Lubrication<SqueezeTangential> lub{};
    const auto& p = s.config.particles;
    std::size_t evaluated = 0;
    for (auto _ : state) {
        evaluated = 0;
        for_each_lubricated_pair(lub, s.config.box, std::span<const Vec3>(p.position), std::span<const double>(p.radius),
                                 s.pairs.pairs(), [&](std::size_t, const PairGeometry&, const auto& op) {
            Mat6 b = op.block(0, 0) + op.block(0, 1) + op.block(1, 1);
            Vec6 f = op.strain_force(0, shear_rate_of_strain()) + op.strain_force(1, shear_rate_of_strain());
            benchmark::DoNotOptimize(b.data());
            benchmark::DoNotOptimize(f.data());
            ++evaluated;
        });
    }
    state.counters["lubricated pairs"] = static_cast<double>(evaluated);
    state.counters["pairs/s"] = benchmark::Counter(static_cast<double>(evaluated), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK_TEMPLATE(BM_PairOperators, 3)->Arg(500)->Arg(1000)->Arg(2000)->Arg(4000)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_PairOperators, 2)->Arg(4000)->Unit(benchmark::kMicrosecond);

// Second argument: threads (AssemblyThreads), to measure what a thread's start costs against
// the pairs it takes.
template <int D>
void BM_Assembly(benchmark::State& state) {
    const auto& s = bench::scene<D>(static_cast<std::size_t>(state.range(0)), D == 3 ? 0.56 : 0.78);
    const auto& p = s.config.particles;
    ResistanceMatrix<D> R;
    Eigen::VectorXd fe;
    AssemblyThreads<D> threads(static_cast<int>(state.range(1)));
    for (auto _ : state) {
        assemble_resistance(Lubrication<SqueezeTangential>{}, s.config.box, std::span<const Vec3>(p.position),
                            std::span<const double>(p.radius), s.pairs.pairs(), shear_rate_of_strain(), R, fe, NoPairVisit{},
                            threads);
        benchmark::DoNotOptimize(R.csc().values.data());
    }
    state.counters["nnz(R upper)"] = static_cast<double>(R.csc().values.size());
    state.counters["pairs"] = static_cast<double>(s.pairs.pairs().size());
}
BENCHMARK_TEMPLATE(BM_Assembly, 3)->ArgsProduct({{150, 500, 1000, 2000, 4000, 16000}, {1, 2}})->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Assembly, 2)->ArgsProduct({{4000}, {1, 2}})->Unit(benchmark::kMicrosecond);

}  // namespace
