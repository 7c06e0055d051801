// lubdyn-sweep: one task's folder, its state, and running lubdyn-shear in it.
#include "sweep.hpp"

#include <lubdyn/io/config_file.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <spawn.h>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace sweep {

namespace {

volatile std::sig_atomic_t received = 0;
volatile pid_t child = 0;

void forward(int sig) {
    received = sig;
    if (child > 0) kill(child, sig);  // the run checkpoints and stops after its current step
}

std::string first_line(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::string line;
    std::getline(in, line);
    return line;
}

// The last line lubdyn-shear wrote in its own name other than its closing summary: its reason.
std::string reason_in_log(const std::filesystem::path& log) {
    std::ifstream in(log);
    std::string line, reason;
    while (std::getline(in, line)) {
        if (line.rfind("lubdyn-shear: ", 0) == 0 && line.find(" steps in ") == std::string::npos) reason = line.substr(14);
    }
    return reason;
}

// The options of an argument list in a canonical order: the order a sweep file lists them in
// does not change the run.
std::vector<std::string> canonical(const std::string& args) {
    std::vector<std::string> options;
    std::istringstream in(args);
    for (std::string word; in >> word;) {
        if (word.rfind("--", 0) == 0 || options.empty()) options.push_back(word);
        else options.back() += ' ' + word;
    }
    std::sort(options.begin(), options.end());
    return options;
}

std::string joined(const std::vector<std::string>& args) {
    std::string s;
    for (const auto& a : args) s += (s.empty() ? "" : " ") + a;
    return s;
}

}  // namespace

void install_signal_forwarding() {
    struct sigaction sa {};
    sa.sa_handler = forward;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
}

int stop_signal() { return received; }

std::string task_state(const Sweep& s, const Task& t) {
    const auto folder = s.root / t.name;
    const std::string status = first_line(folder / "task.status");
    if (status.empty()) return std::filesystem::exists(folder / "checkpoint.lubdyn") ? "interrupted" : "pending";
    return status.rfind("running", 0) == 0 ? "interrupted (was running)" : status;
}

Report run_task(const Sweep& s, const Task& t, const std::filesystem::path& shear) {
    const auto start = std::chrono::steady_clock::now();
    const auto folder = s.root / t.name;
    Report r;
    auto finish = [&](Outcome o, std::string detail) {
        r.outcome = o;
        r.detail = std::move(detail);
        r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        return r;
    };
    try {
        std::filesystem::create_directories(folder);
        // The folder belongs to this task's options; one made by other options is left alone.
        const std::string args = joined(t.arguments());
        const auto args_file = folder / "task.args";
        if (std::filesystem::exists(args_file)) {
            if (canonical(first_line(args_file)) != canonical(args)) {
                return finish(Outcome::failed, folder.string() + " holds a run of other options (see its task.args); "
                                               "move it away or restore the sweep file");
            }
        } else {
            lubdyn::io::write_file(args_file, args + '\n');
        }
        const std::string state = first_line(folder / "task.status");
        if (state == "completed") return finish(Outcome::skipped, "");

        Options overrides = {{"out", folder.string()}};
        const auto checkpoint = folder / "checkpoint.lubdyn";
        double resumed_at = 0.0;
        if (std::filesystem::exists(checkpoint) && std::filesystem::exists(folder / "rheology.csv")) {
            // The accumulated strain (not the clock's time: with a force scale the time is in
            // 6πη₀a²/F₀ and the strain is the rate times it; nor the signed strain of a reversed flow).
            resumed_at = lubdyn::io::read_checkpoint(checkpoint).accumulated_strain();
            const double left = t.params.strain - resumed_at;
            if (left <= 1e-9 * std::max(1.0, t.params.strain)) {
                lubdyn::io::write_file(folder / "task.status", "completed\n");
                return finish(Outcome::completed, "had reached its strain");
            }
            char b[2][32];
            std::snprintf(b[0], sizeof b[0], "%.17g", left);
            std::snprintf(b[1], sizeof b[1], "%.17g", std::max(0.0, t.steady_from() - resumed_at));
            overrides.insert(overrides.end(), {{"checkpoint", checkpoint.string()},
                                               {"append", "true"},
                                               {"strain", b[0]},
                                               {"steady-from", b[1]},
                                               // what is left is the strain, not --oscillate's cycles
                                               {"cycles", "false"}});
        }
        std::vector<std::string> argv_s = {shear.string()};
        for (auto& a : t.arguments(overrides)) argv_s.push_back(std::move(a));
        std::vector<char*> argv;
        for (auto& a : argv_s) argv.push_back(a.data());
        argv.push_back(nullptr);

        lubdyn::io::write_file(folder / "task.status", "running\n");
        const auto log = folder / "lubdyn-shear.log";
        {
            std::ofstream l(log, std::ios::app);
            l << "lubdyn-sweep: " << (resumed_at > 0 ? "resuming at strain " + std::to_string(resumed_at) + ": " : "")
              << joined(argv_s) << '\n';
        }
        posix_spawn_file_actions_t actions;
        posix_spawn_file_actions_init(&actions);
        posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_APPEND | O_CREAT, 0644);
        posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
        pid_t pid = 0;
        const int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
        posix_spawn_file_actions_destroy(&actions);
        if (spawned != 0) {
            lubdyn::io::write_file(folder / "task.status", "failed: cannot start " + shear.string() + "\n");
            return finish(Outcome::failed, "cannot start " + shear.string() + " (" + std::strerror(spawned) + ")");
        }
        child = pid;
        if (received) kill(pid, received);  // a signal that came while it started
        int status = 0;
        while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
        }
        child = 0;
        const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        if (code == 0) {
            lubdyn::io::write_file(folder / "task.status", "completed\n");
            return finish(Outcome::completed, resumed_at > 0 ? "resumed at strain " + std::to_string(resumed_at) : "");
        }
        if ((code == 130 || code == 143) && WIFEXITED(status)) {
            const std::string at = "interrupted at strain " + std::to_string(lubdyn::io::read_checkpoint(checkpoint).accumulated_strain());
            lubdyn::io::write_file(folder / "task.status", at + "\n");
            return finish(Outcome::interrupted, at);
        }
        std::string why = WIFEXITED(status) ? reason_in_log(log) : "killed by signal " + std::to_string(WTERMSIG(status));
        if (why.empty()) why = "exit code " + std::to_string(code);
        lubdyn::io::write_file(folder / "task.status", "failed: " + why + "\n");
        return finish(Outcome::failed, why + " (" + log.string() + ")");
    } catch (const std::exception& e) {
        return finish(Outcome::failed, e.what());
    }
}

}  // namespace sweep
