// Whole steps of the shear simulation: N = 500 and 1000, φ = 0.50 and 0.56, μ = 0 and 1,
// k_n = 10⁵, d_max = 5×10⁻⁴, squeeze + tangential lubrication, 1 and 2 threads (solver and assembly); Euler,
// and Euler with linearly implicit springs (whose steps are longer: compare strain/h).
// Each run starts from a generated configuration and takes 20 warm-up steps. Counters:
// steps/s, strain/h, and the share of the time in each phase of a step. `Direct` refactorizes
// every step; `Reuse` solves by PCG with an earlier factor (ReusedFactorization).
//
// BM_Scene: the scenes that leave out work (squeeze-only lubrication, no lubrication,
// frictionless contacts) at N = 1000 and 4000, with the factor's size. BM_Growth: the default
// scene and solver from N = 1000 to 16 000 at μ = 0 and 1, one process per case through
// benchmarks/simulation/growth.py, which fits and prints the exponent of ms/step against N.
#include <lubdyn/init/random_bidisperse.hpp>
#include <lubdyn/simulation/simulation.hpp>
#include <lubdyn/solver/cholmod_solver.hpp>
#include <lubdyn/solver/conjugate_gradient.hpp>
#ifdef LUBDYN_HAVE_PETSC
#include <lubdyn/solver/petsc_amg.hpp>
#endif
#include <lubdyn/solver/reused_factorization.hpp>

#include "../support/scenes.hpp"

#include <benchmark/benchmark.h>

#include <sys/resource.h>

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
struct Cg {
    static WithFallback<ConjugateGradient, CholmodSolver> make(int threads) {
        return {ConjugateGradient({.threads = threads}), CholmodSolver({.threads = threads})};
    }
};
#ifdef LUBDYN_HAVE_PETSC
struct Amg {
    static WithFallback<PetscAmg, CholmodSolver> make(int threads) { return {PetscAmg{}, CholmodSolver({.threads = threads})}; }
};
#endif

template <class Solver>
const char* solver_name() {
    if constexpr (std::is_same_v<Solver, Reuse>) return " reuse";
    else if constexpr (std::is_same_v<Solver, Cg>) return " cg";
#ifdef LUBDYN_HAVE_PETSC
    else if constexpr (std::is_same_v<Solver, Amg>) return " amg";
#endif
    else return " direct";
}

// Iterations of a solver policy that iterates (0 for one that factorizes only).
template <class S>
double iterations(const S& s) {
    if constexpr (requires { s.iterations(); }) return static_cast<double>(s.iterations());
    else if constexpr (requires { s.iterative(); }) return iterations(s.iterative());
    else return 0.0;
}

// Non-zeros of the Cholesky factor behind a solver policy (0 for one without a factor).
template <class S>
double factor_nonzeros(const S& s) {
    if constexpr (requires { s.factor_nonzeros(); }) return s.factor_nonzeros();
    else if constexpr (requires { s.direct(); }) return factor_nonzeros(s.direct());
    else if constexpr (requires { s.translational(); }) return factor_nonzeros(s.translational());
    else return 0.0;
}

// Numeric factorizations a solver policy has done (a reusing one counts its refactorizations).
template <class S>
double factorizations(const S& s) {
    if constexpr (requires { s.factorizations(); }) return static_cast<double>(s.factorizations());
    else if constexpr (requires { s.fallbacks(); }) return static_cast<double>(s.fallbacks());
    else if constexpr (requires { s.translational(); }) return factorizations(s.translational());
    else return 0.0;
}

// Peak resident memory of the process so far (MB); per case when each case runs in a process
// of its own, as growth.py runs them.
double peak_rss_mb() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return static_cast<double>(u.ru_maxrss) / 1024.0;
}

// Steps `sim` for the benchmark's iterations and sets the counters: steps/s, strain/h, the share
// of the wall time in each phase, refactorizations, the factor's size, iterations per step and
// the peak memory.
template <class Sim>
void measure_steps(benchmark::State& state, Sim& sim) {
    // Both linear solvers count: R_FU's, and R_FU + h K_C's for linearly implicit springs.
    const auto& vs = sim.velocity_solver();
    auto solver_sum = [&](auto of) { return of(vs.linear_solver()) + of(vs.augmented_linear_solver()); };
    auto factorizations_of = [](const auto& s) { return factorizations(s); };
    auto iterations_of = [](const auto& s) { return iterations(s); };
    const PhaseTimes before = sim.times();
    const double factorizations0 = solver_sum(factorizations_of), iterations0 = solver_sum(iterations_of);
    const double strain0 = sim.strain();
    const auto steps0 = sim.steps();
    const auto wall0 = std::chrono::steady_clock::now();
    for (auto _ : state) sim.step();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    const PhaseTimes t = sim.times();
    const double steps = static_cast<double>(sim.steps() - steps0);
    state.counters["steps/s"] = steps / wall;
    state.counters["strain/h"] = (sim.strain() - strain0) / wall * 3600.0;
    state.counters["neighbors%"] = 100.0 * (t.neighbors - before.neighbors) / wall;
    state.counters["contacts%"] = 100.0 * (t.contacts - before.contacts) / wall;
    state.counters["assembly%"] = 100.0 * (t.assembly - before.assembly) / wall;
    state.counters["analysis%"] = 100.0 * (t.analysis - before.analysis) / wall;
    state.counters["factor%"] = 100.0 * (t.factorization - before.factorization) / wall;
    state.counters["solve%"] = 100.0 * (t.solve - before.solve) / wall;
    state.counters["refactorizations"] = solver_sum(factorizations_of) - factorizations0;
    state.counters["factor_MB"] = factor_nonzeros(vs.linear_solver()) * 8e-6;
    state.counters["iterations/step"] = (solver_sum(iterations_of) - iterations0) / steps;
    state.counters["peak_MB"] = peak_rss_mb();
}

template <class Contact, class Solver, class Scheme = Euler, class Model = SqueezeTangential>
void BM_Step(benchmark::State& state) {
    const auto n = static_cast<std::size_t>(state.range(0));
    const double phi = static_cast<double>(state.range(1)) / 100.0;
    const int threads = static_cast<int>(state.range(2));
    Contact contact{};
    if constexpr (std::is_same_v<Contact, Coulomb>) contact.mu = 1.0;
    Simulation sim(bench::large_start(n, phi), Lubrication<Model>{}, contact, Scheme{},
                   MaxDisplacement{.d_max = 5e-4}, Solver::make(threads), SimulationOptions{.threads = threads});
    for (int k = 0; k < 20; ++k) sim.step();
    measure_steps(state, sim);
    const char* model = std::is_same_v<Model, SqueezeTangential> ? "" : std::is_same_v<Model, SqueezeOnly> ? " squeeze" : " none";
    state.SetLabel(std::string(std::is_same_v<Contact, Coulomb> ? "mu=1" : "mu=0") + " threads=" + std::to_string(threads) +
                   solver_name<Solver>() +
                   (Scheme::implicit_springs ? " implicit" : " euler") + model);
}

// The scenes that leave out work, beside the full one, from the same configurations.
template <class Contact, class Model, class Solver>
void BM_Scene(benchmark::State& state) {
    BM_Step<Contact, Solver, Euler, Model>(state);
}

// How the default scene's step grows with N (growth.py fits the exponent).
template <class Contact, class Solver>
void BM_Growth(benchmark::State& state) {
    BM_Step<Contact, Solver>(state);
}
BENCHMARK_TEMPLATE(BM_Step, Frictionless, Direct)->ArgsProduct({{500, 1000}, {50, 56}, {1}})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_TEMPLATE(BM_Step, Coulomb, Direct)->ArgsProduct({{500, 1000}, {50, 56}, {1, 2}})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_TEMPLATE(BM_Step, Frictionless, Reuse)->ArgsProduct({{500, 1000}, {50, 56}, {1}})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_TEMPLATE(BM_Step, Coulomb, Reuse)->ArgsProduct({{500, 1000}, {50, 56}, {1, 2}})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_TEMPLATE(BM_Step, Frictionless, Reuse, LinearlyImplicitEuler)->ArgsProduct({{500, 1000}, {56}, {1}})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_TEMPLATE(BM_Step, Coulomb, Reuse, LinearlyImplicitEuler)->ArgsProduct({{500, 1000}, {50, 56}, {1, 2}})->Unit(benchmark::kMillisecond)->MinTime(2.0);


// Stress control against rate control (docs/thickening.md, "Cost"): N = 150 and 500 at φ = 0.56,
// critical-load friction (F_CL = F₀, μ = 1) with k_n = 10⁵ σa, k_t = k_n/2 for σ = 0.01 F₀/a²
// (`--scale-stiffness` under `--stress 0.01`), linearly implicit springs at d_max 5×10⁻⁴ (the
// `--stress` default) and 4×10⁻³ (the second argument, in 10⁻⁴ a), the reused factor, one
// thread, 200 warm-up steps from a generated start.
// Rate control runs at γ̇ = 0.0074 F₀/(6πη₀a²), the stress-controlled runs' mean rate there, with
// the same springs. The target: a stress-controlled step at most 1.3× a rate-controlled one.
template <bool ImposedStress>
void BM_FlowControl(benchmark::State& state) {
    const double sigma = 0.01;
    const Coulomb contact{.kn = 1e5 * sigma, .kt = 0.5e5 * sigma, .mu = 1.0, .critical_load = 1.0};
    const ShearFlow flow = ImposedStress ? ShearFlow::imposed_stress(sigma) : ShearFlow::imposed_rate(0.0074);
    Simulation sim(bench::large_start(static_cast<std::size_t>(state.range(0)), 0.56), Lubrication<SqueezeTangential>{}, contact,
                   LinearlyImplicitEuler{}, MaxDisplacement{.d_max = 1e-4 * static_cast<double>(state.range(1))},
                   Reuse::make(1), SimulationOptions{.flow = flow});
    for (int k = 0; k < 200; ++k) sim.step();
    measure_steps(state, sim);
    state.counters["rate"] = sim.rate();
    state.SetLabel(ImposedStress ? "stress 0.01" : "rate 0.0074");
}
BENCHMARK_TEMPLATE(BM_FlowControl, false)->ArgsProduct({{150, 500}, {5, 40}})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_TEMPLATE(BM_FlowControl, true)->ArgsProduct({{150, 500}, {5, 40}})->Unit(benchmark::kMillisecond)->MinTime(2.0);

// N = 1000 and 4000 at φ = 0.56, one thread: the full scene (friction, tangential lubrication),
// the frictionless one, squeeze-only lubrication (translations factorized alone), and no
// lubrication (diagonal drag, no factorization).
#define LUBDYN_SCENE(Contact, Model, Solver) \
    BENCHMARK_TEMPLATE(BM_Scene, Contact, Model, Solver)->ArgsProduct({{1000, 4000}, {56}, {1}})->Unit(benchmark::kMillisecond)->MinTime(2.0)
LUBDYN_SCENE(Coulomb, SqueezeTangential, Reuse);
LUBDYN_SCENE(Frictionless, SqueezeTangential, Reuse);
LUBDYN_SCENE(Frictionless, SqueezeOnly, Reuse);
LUBDYN_SCENE(Coulomb, SqueezeOnly, Reuse);
LUBDYN_SCENE(Frictionless, NoLubrication, Reuse);
LUBDYN_SCENE(Coulomb, NoLubrication, Reuse);
LUBDYN_SCENE(Frictionless, SqueezeOnly, Direct);
#undef LUBDYN_SCENE

// 1000 … 16 000 at φ = 0.56, μ = 0 and 1, one thread and (N ≥ 4000) two; a fixed count of
// steps after the warm-up, since a step at 16 000 takes seconds, and enough of them that the
// reused factor is refactorized several times within (the `refactorizations` counter).
// Conjugate gradients (no factor) go on to 64 000.
BENCHMARK_TEMPLATE(BM_Growth, Frictionless, Reuse)->ArgsProduct({{1000, 2000, 4000, 8000, 16000}, {56}, {1, 2}})
    ->Unit(benchmark::kMillisecond)->Iterations(80);
BENCHMARK_TEMPLATE(BM_Growth, Coulomb, Reuse)->ArgsProduct({{1000, 2000, 4000, 8000, 16000}, {56}, {1, 2}})
    ->Unit(benchmark::kMillisecond)->Iterations(80);
BENCHMARK_TEMPLATE(BM_Growth, Frictionless, Cg)->ArgsProduct({{1000, 2000, 4000, 8000, 16000, 32000, 64000}, {56}, {1, 2}})
    ->Unit(benchmark::kMillisecond)->Iterations(80);
BENCHMARK_TEMPLATE(BM_Growth, Coulomb, Cg)->ArgsProduct({{1000, 2000, 4000, 8000, 16000, 32000, 64000}, {56}, {1, 2}})
    ->Unit(benchmark::kMillisecond)->Iterations(80);
#ifdef LUBDYN_HAVE_PETSC
// PETSc's AMG (hypre BoomerAMG), one thread (PETSc's sequential matrices).
BENCHMARK_TEMPLATE(BM_Growth, Frictionless, Amg)->ArgsProduct({{1000, 4000, 16000, 64000}, {56}, {1}})
    ->Unit(benchmark::kMillisecond)->Iterations(80);
BENCHMARK_TEMPLATE(BM_Growth, Coulomb, Amg)->ArgsProduct({{1000, 4000, 16000, 64000}, {56}, {1}})
    ->Unit(benchmark::kMillisecond)->Iterations(80);
#endif

}  // namespace
