// Whole steps of the shear simulation: N = 500 and 1000, φ = 0.50 and 0.56, μ = 0 and 1,
// k_n = 10⁵, d_max = 5×10⁻⁴, squeeze + tangential lubrication, 1 and 2 solver threads; Euler,
// and Euler with linearly implicit springs (whose steps are longer: compare strain/h).
// Each run starts from a generated configuration and takes 20 warm-up steps. Counters:
// steps/s, strain/h, and the share of the time in each phase of a step. `Direct` refactorizes
// every step; `Reuse` solves by PCG with an earlier factor (ReusedFactorization).
#include <lubdyn/init/random_bidisperse.hpp>
#include <lubdyn/simulation/simulation.hpp>
#include <lubdyn/solver/cholmod_solver.hpp>
#include <lubdyn/solver/reused_factorization.hpp>

#include <benchmark/benchmark.h>

namespace {

using namespace lubdyn;

struct Direct {
    static CholmodSolver make(int threads) { return CholmodSolver({.threads = threads}); }
};
struct Reuse {
    static ReusedFactorization<CholmodSolver> make(int threads) {
        return ReusedFactorization<CholmodSolver>({}, CholmodSolver({.threads = threads}));
    }
};

template <class Contact, class Solver, class Scheme = Euler>
void BM_Step(benchmark::State& state) {
    const auto n = static_cast<std::size_t>(state.range(0));
    const double phi = static_cast<double>(state.range(1)) / 100.0;
    const int threads = static_cast<int>(state.range(2));
    Contact contact{};
    if constexpr (std::is_same_v<Contact, Coulomb>) contact.mu = 1.0;
    Simulation sim(init::random_bidisperse<3>({.n = n, .phi = phi, .seed = 1}), Lubrication<SqueezeTangential>{}, contact,
                   Scheme{}, MaxDisplacement{.d_max = 5e-4}, Solver::make(threads));
    for (int k = 0; k < 20; ++k) sim.step();
    const PhaseTimes before = sim.times();
    const double strain0 = sim.strain();
    const auto steps0 = sim.steps();
    const auto wall0 = std::chrono::steady_clock::now();
    for (auto _ : state) sim.step();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    const PhaseTimes t = sim.times();
    const double total = wall;
    state.counters["steps/s"] = static_cast<double>(sim.steps() - steps0) / wall;
    state.counters["strain/h"] = (sim.strain() - strain0) / wall * 3600.0;
    state.counters["neighbors%"] = 100.0 * (t.neighbors - before.neighbors) / total;
    state.counters["contacts%"] = 100.0 * (t.contacts - before.contacts) / total;
    state.counters["assembly%"] = 100.0 * (t.assembly - before.assembly) / total;
    state.counters["analysis%"] = 100.0 * (t.analysis - before.analysis) / total;
    state.counters["factor%"] = 100.0 * (t.factorization - before.factorization) / total;
    state.counters["solve%"] = 100.0 * (t.solve - before.solve) / total;
    state.SetLabel(std::string(std::is_same_v<Contact, Coulomb> ? "mu=1" : "mu=0") + " threads=" + std::to_string(threads) +
                   (std::is_same_v<Solver, Reuse> ? " reuse" : " direct") +
                   (Scheme::implicit_contacts ? " implicit" : " euler"));
}
BENCHMARK_TEMPLATE(BM_Step, Frictionless, Direct)->ArgsProduct({{500, 1000}, {50, 56}, {1}})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_TEMPLATE(BM_Step, Coulomb, Direct)->ArgsProduct({{500, 1000}, {50, 56}, {1, 2}})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_TEMPLATE(BM_Step, Frictionless, Reuse)->ArgsProduct({{500, 1000}, {50, 56}, {1}})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_TEMPLATE(BM_Step, Coulomb, Reuse)->ArgsProduct({{500, 1000}, {50, 56}, {1, 2}})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_TEMPLATE(BM_Step, Frictionless, Reuse, LinearlyImplicitEuler)->ArgsProduct({{500, 1000}, {56}, {1}})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_TEMPLATE(BM_Step, Coulomb, Reuse, LinearlyImplicitEuler)->ArgsProduct({{500, 1000}, {50, 56}, {1, 2}})->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace
