// CHOLMOD analyse, factorize and solve separately for R_FU, N = 500 … 4000 at φ = 0.56 (3D)
// and 2D at φ_area = 0.78, for 1 and 2 threads (second argument); Eigen's simplicial LDLᵀ
// for comparison. Counters: non-zeros of L and the flop count CHOLMOD reports.
#include <lubdyn/hydro/assembly.hpp>
#include <lubdyn/solver/cholmod_solver.hpp>
#include <lubdyn/solver/eigen_solver.hpp>

#include "../support/scenes.hpp"

#include <benchmark/benchmark.h>

namespace {

using namespace lubdyn;

template <int D>
struct Assembled {
    ResistanceMatrix<D> R;
    Eigen::VectorXd fe;
};

template <int D>
Assembled<D> assembled(std::size_t n) {
    const auto& s = bench::scene<D>(n, D == 3 ? 0.56 : 0.78);
    const auto& p = s.config.particles;
    Assembled<D> a;
    assemble_resistance(Lubrication<SqueezeTangential>{}, s.config.box, std::span<const Vec3>(p.position),
                        std::span<const double>(p.radius), s.pairs.pairs(), shear_rate_of_strain(), a.R, a.fe);
    return a;
}

enum class Phase { analyze, factorize, solve };

template <int D, Phase phase>
void BM_Cholmod(benchmark::State& state) {
    const auto a = assembled<D>(static_cast<std::size_t>(state.range(0)));
    CholmodSolver solver({.threads = static_cast<int>(state.range(1))});
    solver.analyze(a.R.csc());
    solver.factorize(a.R.csc());
    Eigen::MatrixXd rhs = a.fe;
    for (auto _ : state) {
        if constexpr (phase == Phase::analyze) solver.analyze(a.R.csc());
        if constexpr (phase == Phase::factorize) solver.factorize(a.R.csc());
        if constexpr (phase == Phase::solve) {
            rhs = a.fe;
            solver.solve(rhs);
        }
        benchmark::ClobberMemory();
    }
    state.counters["nnz(L)"] = solver.factor_nonzeros();
    state.counters["flops"] = solver.factor_flops();
    if constexpr (phase == Phase::factorize) {
        state.counters["GFLOP/s"] = benchmark::Counter(solver.factor_flops() * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
    }
}
#define LUBDYN_CHOLMOD_SIZES ->ArgsProduct({{500, 1000, 2000, 4000}, {1, 2}})->Unit(benchmark::kMillisecond)
BENCHMARK_TEMPLATE(BM_Cholmod, 3, Phase::analyze) LUBDYN_CHOLMOD_SIZES;
BENCHMARK_TEMPLATE(BM_Cholmod, 3, Phase::factorize) LUBDYN_CHOLMOD_SIZES;
BENCHMARK_TEMPLATE(BM_Cholmod, 3, Phase::solve) LUBDYN_CHOLMOD_SIZES;
BENCHMARK_TEMPLATE(BM_Cholmod, 2, Phase::analyze)->Args({4000, 1})->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Cholmod, 2, Phase::factorize)->Args({4000, 1})->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Cholmod, 2, Phase::solve)->Args({4000, 1})->Unit(benchmark::kMillisecond);

void BM_EigenFactorize(benchmark::State& state) {
    const auto a = assembled<3>(static_cast<std::size_t>(state.range(0)));
    EigenCholesky solver;
    solver.analyze(a.R.csc());
    for (auto _ : state) solver.factorize(a.R.csc());
}
BENCHMARK(BM_EigenFactorize)->Arg(500)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace
