// lubdyn-sweep: a sweep file's tasks, running one, and gathering the finished ones.
#pragma once

#include <shear.hpp>

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace sweep {

using Options = std::vector<std::pair<std::string, std::string>>;  // lubdyn-shear option (no dashes) → value

/// The value of `key` in `o`, or nullptr.
const std::string* find_option(const Options& o, const std::string& key);

/// One point of the sweep with one seed: a lubdyn-shear run in its own folder.
struct Task {
    std::size_t index = 0;
    std::string name;      // folder under the root: the point and the seed
    Options options;       // as the sweep file gives them; "true"/"false" for flags
    Options point;         // phi, mu, kn and the other keys its table sets or [base] sweeps, but seed:
                           // what seeds are averaged over
    shear::Params params;  // the options as lubdyn-shear reads them
    double cost_hours = 0.0;

    /// Strain where the steady window begins, from the start (lubdyn-shear's rule: strain/2 unless given).
    double steady_from() const { return params.steady_from >= 0.0 ? params.steady_from : 0.5 * params.strain; }
    /// lubdyn-shear's arguments, with `overrides` replacing or adding options.
    std::vector<std::string> arguments(const Options& overrides = {}) const;
};

struct Sweep {
    std::filesystem::path file;
    std::filesystem::path root;            // output root; one folder per task below it
    std::vector<Task> tasks;
    std::map<std::string, double> fit_max_phi;  // jamming fit: largest phi used, by mu as written
};

/// Reads and checks a sweep file: every task's options must be ones lubdyn-shear accepts.
/// \throws std::runtime_error naming the file, the key or task and what is allowed
Sweep read_sweep(const std::filesystem::path& file);

/// The rough cost of a task in core-hours, for longest-first dispatch and --list (docs/cluster.md).
double estimated_cost_hours(const shear::Params& p);

enum class Outcome { completed, skipped, interrupted, failed };

struct Report {
    Outcome outcome = Outcome::failed;
    std::string detail;  // the reason of a failure, the strain of an interruption
    double wall_s = 0.0;
};

/// What the task's folder says: "pending", "completed", "interrupted at strain X", "failed: …".
std::string task_state(const Sweep& s, const Task& t);

/// Runs (or resumes, or skips) one task with the lubdyn-shear program at `shear`; a signal
/// received meanwhile is passed on to it. Never throws for the task's own failure.
Report run_task(const Sweep& s, const Task& t, const std::filesystem::path& shear);

/// Sets SIGINT/SIGTERM to stop after the running task (which checkpoints); 0 when none came.
void install_signal_forwarding();
int stop_signal();

/// Gathers every completed task into root/ensemble.csv and root/jamming.csv; returns the
/// number of tasks left out (not completed). Writes a short table to `out`.
std::size_t collect(const Sweep& s, std::FILE* out);

}  // namespace sweep
