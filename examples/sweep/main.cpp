// lubdyn-sweep: ensembles of lubdyn-shear runs from a sweep file (TOML), one after another,
// one task of a scheduler's job array, or handed out by MPI rank 0; restartable; --collect
// gathers the finished tasks into ensemble.csv and the jamming fits. See docs/cluster.md.
#include "sweep.hpp"

#include <CLI/CLI.hpp>

#ifdef LUBDYN_SWEEP_MPI
#include <mpi.h>
#endif

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <unistd.h>

namespace {

// lubdyn-shear next to this program (installed) or in the build tree's examples/shear.
std::filesystem::path default_shear() {
    std::error_code ec;
    const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
    for (const auto& p : {self.parent_path() / "lubdyn-shear", self.parent_path() / "../shear/lubdyn-shear"}) {
        if (!ec && std::filesystem::exists(p)) return std::filesystem::weakly_canonical(p);
    }
    return "lubdyn-shear";
}

const char* outcome_name(sweep::Outcome o) {
    switch (o) {
        case sweep::Outcome::completed: return "completed";
        case sweep::Outcome::skipped: return "skipped (completed before)";
        case sweep::Outcome::interrupted: return "interrupted";
        case sweep::Outcome::failed: return "FAILED";
    }
    return "";
}

// Counts what happened and prints a line per task and a running total.
struct Tally {
    std::size_t total = 0, done = 0, failed = 0, interrupted = 0;
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();

    void add(const sweep::Task& t, const sweep::Report& r) {
        ++done;
        failed += r.outcome == sweep::Outcome::failed;
        interrupted += r.outcome == sweep::Outcome::interrupted;
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::printf("[%zu/%zu] task %zu %s: %s%s%s in %.1f s; elapsed %.0f s\n", done, total, t.index, t.name.c_str(),
                    outcome_name(r.outcome), r.detail.empty() ? "" : ": ", r.detail.c_str(), r.wall_s, elapsed);
        std::fflush(stdout);
    }
    int exit_code() const {
        if (sweep::stop_signal()) return 128 + sweep::stop_signal();
        return failed > 0 ? 1 : 0;
    }
};

int list(const sweep::Sweep& s) {
    double hours = 0.0;
    std::printf("%5s %10s  %-28s %s\n", "task", "core-h", "state", "folder");
    for (const auto& t : s.tasks) {
        hours += t.cost_hours;
        std::printf("%5zu %10.3g  %-28s %s\n", t.index, t.cost_hours, sweep::task_state(s, t).c_str(),
                    (s.root / t.name).c_str());
    }
    std::printf("%zu tasks, about %.3g core-hours in all (a rough estimate, docs/cluster.md)\n", s.tasks.size(), hours);
    return 0;
}

int serial(const sweep::Sweep& s, const std::vector<std::size_t>& order, const std::filesystem::path& shear) {
    Tally tally{order.size()};
    for (std::size_t k : order) {
        if (sweep::stop_signal()) break;
        tally.add(s.tasks[k], sweep::run_task(s, s.tasks[k], shear));
    }
    return tally.exit_code();
}

#ifdef LUBDYN_SWEEP_MPI
// Rank 0 hands out the tasks longest first to whichever rank asks; each rank runs its task and
// asks again with the outcome. A stop (signal, or a task interrupted) ends the handing out.
int dispatch(const sweep::Sweep& s, std::vector<std::size_t> order, const std::filesystem::path& shear, int rank,
             int size) {
    enum { ask = 1, work = 2 };
    if (rank != 0) {
        double msg[3] = {-1, 0, 0};  // the task just run, its outcome and its wall time
        for (;;) {
            MPI_Send(msg, 3, MPI_DOUBLE, 0, ask, MPI_COMM_WORLD);
            long task = -1;
            MPI_Recv(&task, 1, MPI_LONG, 0, work, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            if (task < 0) return 0;
            const auto r = sweep::run_task(s, s.tasks[static_cast<std::size_t>(task)], shear);
            msg[0] = static_cast<double>(task);
            msg[1] = static_cast<double>(r.outcome);
            msg[2] = r.wall_s;
        }
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return s.tasks[a].cost_hours > s.tasks[b].cost_hours; });
    Tally tally{order.size()};
    std::size_t next = 0;
    bool stop = false;
    for (int working = size - 1; working > 0;) {
        double msg[3];
        MPI_Status st;
        MPI_Recv(msg, 3, MPI_DOUBLE, MPI_ANY_SOURCE, ask, MPI_COMM_WORLD, &st);
        if (msg[0] >= 0) {
            const auto outcome = static_cast<sweep::Outcome>(msg[1]);
            const auto& t = s.tasks[static_cast<std::size_t>(msg[0])];
            // The reason of a failure or interruption is in the task's folder (a shared file system).
            const bool plain = outcome == sweep::Outcome::completed || outcome == sweep::Outcome::skipped;
            tally.add(t, {outcome, plain ? "" : sweep::task_state(s, t), msg[2]});
            stop = stop || outcome == sweep::Outcome::interrupted;
        }
        stop = stop || sweep::stop_signal() != 0;
        long task = (!stop && next < order.size()) ? static_cast<long>(order[next++]) : -1;
        MPI_Send(&task, 1, MPI_LONG, st.MPI_SOURCE, work, MPI_COMM_WORLD);
        if (task < 0) --working;
    }
    if (tally.interrupted > 0 && tally.exit_code() == 0) return 130;
    return tally.exit_code();
}
#endif

}  // namespace

int main(int argc, char** argv) {
    std::filesystem::path file, root, shear = default_shear();
    bool list_only = false, collect_only = false;
    long task = -1;
    CLI::App app{"lubdyn-sweep: ensembles of lubdyn-shear runs from a sweep file (TOML); restartable.\n"
                 "Without --task it runs every task (with MPI: rank 0 hands them out to the other ranks)."};
    app.add_option("sweep", file, "sweep file (TOML; docs/cluster.md)")->required()->check(CLI::ExistingFile);
    auto* l = app.add_flag("--list", list_only, "print the tasks: index, estimated core-hours, state, folder");
    auto* c = app.add_flag("--collect", collect_only, "gather the completed tasks into ROOT/ensemble.csv and ROOT/jamming.csv")
                  ->excludes(l);
    app.add_option("--task", task, "run only task K (0-based, as --list prints; for job arrays)")->excludes(l, c);
    app.add_option("--root", root, "output root instead of the sweep file's");
    app.add_option("--shear", shear, "the lubdyn-shear program")->capture_default_str();
    CLI11_PARSE(app, argc, argv);

    int rank = 0, size = 1;
#ifdef LUBDYN_SWEEP_MPI
    // MPI only under an MPI launcher (mpirun, srun): a job-array task or a run by hand starts
    // no MPI at all.
    const bool mpi = std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK");
    if (mpi) {
        MPI_Init(&argc, &argv);
        MPI_Comm_rank(MPI_COMM_WORLD, &rank);
        MPI_Comm_size(MPI_COMM_WORLD, &size);
    }
#endif
    int code = 0;
    try {
        sweep::Sweep s = sweep::read_sweep(file);
        if (!root.empty()) s.root = root;
        if (list_only) {
            code = rank == 0 ? list(s) : 0;
        } else if (collect_only) {
            code = rank == 0 && sweep::collect(s, stdout) > 0 ? 1 : 0;
        } else {
            sweep::install_signal_forwarding();
            std::vector<std::size_t> order(s.tasks.size());
            std::iota(order.begin(), order.end(), 0);
            if (task >= 0) {
                if (static_cast<std::size_t>(task) >= s.tasks.size()) {
                    throw std::runtime_error("--task " + std::to_string(task) + ": the sweep has tasks 0 to " +
                                             std::to_string(s.tasks.size() - 1));
                }
                order = {static_cast<std::size_t>(task)};
            }
            if (size > 1 && task < 0) {
#ifdef LUBDYN_SWEEP_MPI
                code = dispatch(s, order, shear, rank, size);
#endif
            } else if (rank == 0) {
                code = serial(s, order, shear);
            }
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "lubdyn-sweep: %s\n", e.what());
        code = 2;
    }
#ifdef LUBDYN_SWEEP_MPI
    if (mpi) MPI_Finalize();
#endif
    return code;
}
