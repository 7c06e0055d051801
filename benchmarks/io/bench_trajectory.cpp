// The cost of a trajectory frame (io::GsdTrajectory) against the cost of a step, at N = 1000,
// φ = 0.56, μ = 1 (Euler, d_max 5×10⁻⁴, the default solver), after 300 steps from a generated
// configuration so that the contact network has formed. Each iteration takes a step, computes
// the stress (what lubdyn-shear does at each output row, and what a frame needs: V_H and V_C),
// and writes a frame; the counters give the step, the stress and the frame each in ms, and
// the bytes of a frame. `--dump` in lubdyn-shear writes frames at output rows, where the stress
// is computed anyway, so a frame adds frame_ms.
#include <lubdyn/init/random_bidisperse.hpp>
#include <lubdyn/io/gsd_trajectory.hpp>
#include <lubdyn/simulation/simulation.hpp>
#include <lubdyn/solver/cholmod_solver.hpp>
#include <lubdyn/solver/reused_factorization.hpp>

#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>

namespace {

using namespace lubdyn;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void BM_TrajectoryFrame(benchmark::State& state) {
    const auto n = static_cast<std::size_t>(state.range(0));
    Simulation sim(init::random_bidisperse<3>({.n = n, .phi = 0.56, .seed = 1}), Lubrication<SqueezeTangential>{},
                   Coulomb{.kn = 1e5, .kt = 5e4, .mu = 1.0}, Euler{}, MaxDisplacement{.d_max = 5e-4},
                   ReusedFactorization<CholmodSolver>({}, CholmodSolver({.threads = 1})));
    for (int k = 0; k < 300; ++k) sim.step();
    const auto path = std::filesystem::temp_directory_path() / "lubdyn_bench_trajectory.gsd";
    io::GsdTrajectory trajectory(path);
    double step = 0.0, stress = 0.0, frame = 0.0;
    for (auto _ : state) {
        auto t = Clock::now();
        sim.step();
        step += seconds_since(t);
        t = Clock::now();
        benchmark::DoNotOptimize(stress_of(sim));
        stress += seconds_since(t);
        t = Clock::now();
        trajectory.write(sim);
        frame += seconds_since(t);
    }
    const auto frames = static_cast<double>(trajectory.frames());
    state.counters["step_ms"] = 1e3 * step / frames;
    state.counters["stress_ms"] = 1e3 * stress / frames;
    state.counters["frame_ms"] = 1e3 * frame / frames;
    state.counters["frame_kB"] = static_cast<double>(std::filesystem::file_size(path)) / frames / 1e3;
    state.counters["contacts"] = static_cast<double>(sim.contact_count());
    std::filesystem::remove(path);
}

BENCHMARK(BM_TrajectoryFrame)->Arg(1000)->Unit(benchmark::kMillisecond)->Iterations(60);

}  // namespace
