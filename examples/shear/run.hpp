// lubdyn-shear: the run loop for one dimension and lubrication model (instantiated in the
// run_*.cpp files), with the contact law and integrator chosen from the parameters.
#pragma once

#include "output.hpp"
#include "shear.hpp"

#include <lubdyn/init/random_bidisperse.hpp>
#include <lubdyn/io/config_file.hpp>
#include <lubdyn/io/force_network_svg.hpp>
#include <lubdyn/io/gsd_trajectory.hpp>
#include <lubdyn/stress/pair_views.hpp>
#include <lubdyn/simulation/simulation.hpp>
#include <lubdyn/solver/selected_solver.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <utility>

namespace shear {

/// SIGINT/SIGTERM set these: the run stops after the current step, writes its files and exits
/// with 128 + the signal's number (130, 143).
int stop_signal();
bool stop_requested();
void install_signal_handlers();

// The parameters that decide the dynamics, as a checkpoint stores them; the physics ones must
// match when a run resumes (unless --force), the numerical ones may change.
inline bool is_physics_parameter(const std::string& name) {
    for (const char* q : {"dim", "lubrication", "delta", "max_gap", "contact_law", "mu", "kn", "kt", "repulsion", "debye",
                          "critical_load", "rate", "stress", "scale_stiffness"}) {
        if (name == q) return true;
    }
    return false;
}

inline std::vector<lubdyn::io::ParameterRecord> run_parameters(const Params& p, double kt, const std::string& contact_law) {
    return {{"dim", std::to_string(p.dim)},       {"lubrication", p.lubrication},
            {"delta", json_number(p.delta)},      {"max_gap", json_number(p.max_gap)},
            {"contact_law", contact_law},         {"mu", json_number(p.mu)},
            {"kn", json_number(p.kn)},            {"kt", json_number(contact_law == "coulomb" ? kt : 0.0)},
            {"repulsion", json_number(p.repulsion)}, {"debye", json_number(p.debye)},
            {"critical_load", json_number(p.critical_load)}, {"rate", json_number(p.rate)},
            {"stress", json_number(p.stress)},    {"scale_stiffness", p.scale_stiffness ? "1" : "0"},
            {"integrator", p.integrator},         {"dmax", json_number(p.dmax)},
            {"dt", json_number(p.dt)},
            {"solver", p.solver},                 {"tolerance", json_number(p.tolerance)},
            {"skin", json_number(p.skin)},        {"threads", std::to_string(p.threads)}};
}

inline lubdyn::SelectedSolver::Options solver_options(const Params& p) {
    return {.kind = lubdyn::kind_named(p.solver), .tolerance = p.tolerance, .threads = p.threads};
}

// Refuses to resume with other physics than the checkpoint's run had (unless forced) and
// notes what else changed. Checkpoints of format 1 carry no parameters and are not checked.
inline void check_resume(const Params& p, const std::vector<lubdyn::io::ParameterRecord>& stored,
                         const std::vector<lubdyn::io::ParameterRecord>& now) {
    for (const auto& q : now) {
        auto it = std::find_if(stored.begin(), stored.end(), [&](const auto& s) { return s.name == q.name; });
        if (it == stored.end() || it->value == q.value) continue;
        const std::string what = q.name + " " + q.value + " (the checkpoint's run had " + it->value + ")";
        if (is_physics_parameter(q.name) && !p.force) {
            throw std::runtime_error(p.checkpoint + ": resuming with " + what +
                                     " changes the physics; pass --force to start from this state anyway");
        }
        std::fprintf(stderr, "lubdyn-shear: note: resuming with %s\n", what.c_str());
    }
}

// The starting point: a checkpoint (configuration and contact states), a configuration
// file, or a generated configuration.
template <int D>
lubdyn::io::CheckpointRecord starting_point(const Params& p) {
    if (!p.checkpoint.empty()) return lubdyn::io::read_checkpoint(p.checkpoint);
    if (!p.config.empty()) return {lubdyn::io::read_config(p.config), {}};
    return {lubdyn::io::to_record(lubdyn::init::random_bidisperse<D>(
                {.n = p.n, .phi = p.phi, .size_ratio = p.size_ratio, .volume_ratio = p.volume_ratio, .seed = p.seed})),
            {}};
}

// Positions outside the box are wrapped into it; say so, since a file from elsewhere may
// mean something else by them.
inline void note_wrapped_positions(const lubdyn::io::ConfigRecord& c, const std::string& source) {
    std::size_t outside = 0;
    for (const auto& r : c.particles.position) {
        for (int k = 0; k < c.dimension(); ++k) outside += (r[k] < 0.0 || r[k] >= c.box_lengths[k]) ? 1 : 0;
    }
    if (outside > 0) {
        std::fprintf(stderr, "lubdyn-shear: note: %s: %zu coordinates lie outside the box [0, L) and are wrapped into it\n",
                     source.c_str(), outside);
    }
}

// Contact laws whose state is a tangential stretch go into and out of checkpoints.
template <class State>
concept StretchState = requires(State s) {
    { s.xi } -> std::convertible_to<lubdyn::Vec3>;
};

template <class Sim>
void restore_contacts(Sim& sim, const std::vector<lubdyn::io::ContactRecord>& contacts) {
    if constexpr (Sim::ContactLawType::tracks_history && StretchState<typename Sim::ContactState>) {
        lubdyn::ContactHistory<typename Sim::ContactState> states;
        for (const auto& c : contacts) states.push_back({c.i, c.j}, {c.xi});
        sim.restore_contact_states(states);
    }
}

// The checkpoint of a run: the simulation's state and clock, the run's parameters, and its
// running averages (so that a resumed run's summary and angular distributions are whole).
template <class Sim>
lubdyn::io::CheckpointRecord checkpoint_of(const Sim& sim, const std::vector<lubdyn::io::ParameterRecord>& parameters,
                                           const lubdyn::SteadyAverager& averages, const lubdyn::AngularDistribution& angular) {
    const lubdyn::RunClock k = sim.clock();
    lubdyn::io::CheckpointRecord c{lubdyn::io::to_record(sim.configuration()), {},
                                   lubdyn::io::ClockRecord{k.time, k.steps, k.last_dt, k.solved_dt, sim.box().offset()},
                                   parameters, {{"averages", averages.state()}, {"angular", angular.state()}}};
    if constexpr (Sim::ContactLawType::tracks_history && StretchState<typename Sim::ContactState>) {
        for (const auto& e : sim.contact_history().entries()) c.contacts.push_back({e.pair.i, e.pair.j, e.state.xi});
    }
    return c;
}

// --dmax's rule, or a fixed step where --dt is given: one control type, so that each scheme's
// run loop is compiled once.
struct DriverStepControl {
    lubdyn::MaxDisplacement adaptive;
    double fixed_dt = 0.0;  // > 0: every step this long (units 1/γ̇)

    void validate() const {
        adaptive.validate();
        if (fixed_dt != 0.0) lubdyn::FixedStep{.dt = fixed_dt}.validate();
    }
    double time_step(double max_speed) const { return fixed_dt > 0.0 ? fixed_dt : adaptive.time_step(max_speed); }
};

// Strain between samples of the steady averages: every/10 unless given.
inline double sample_interval(const Params& p) { return p.sample < 0.0 ? 0.1 * p.every : p.sample; }

// dt, steps, contacts, max_overlap, sliding_fraction, frictional_fraction, rate, shear_stress,
// then every component's observables.
template <class Sim>
std::vector<double> state_values(const Sim& sim) {
    const lubdyn::StressComponents s = lubdyn::stress_of(sim);
    const auto contacts = static_cast<double>(sim.contact_count());
    auto fraction = [&](std::size_t k) { return contacts > 0 ? static_cast<double>(k) / contacts : 0.0; };
    std::vector<double> v = {sim.last_dt(), static_cast<double>(sim.steps()), contacts, sim.max_overlap(),
                             fraction(sim.sliding_count()), fraction(sim.frictional_count()), sim.rate(),
                             lubdyn::ShearFlow::stress_of(lubdyn::rheology(s.total(), Sim::dim).eta_r, sim.rate())};
    for (const auto& c : components()) {
        const auto o = observable_values(lubdyn::rheology(c.of(s), Sim::dim));
        v.insert(v.end(), o.begin(), o.end());
    }
    return v;
}

inline void write_row(std::ofstream& csv, double strain, double time, const std::vector<double>& values) {
    csv << json_number(strain) << ',' << json_number(time);
    for (double v : values) csv << ',' << json_number(v);
    csv << '\n';
    csv.flush();
    if (!csv) throw std::runtime_error("rheology.csv: write failed (" + std::string(std::strerror(errno)) + ")");
}

// The output folder exists and takes files, checked before the run starts.
inline void require_writable(const std::filesystem::path& out) {
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    bool ok = !ec && std::filesystem::is_directory(out);
    if (ok) {
        const std::filesystem::path probe = out / ".lubdyn-write-test";
        {
            std::ofstream f(probe);
            f << "ok\n";
            f.flush();
            ok = static_cast<bool>(f);
        }
        std::error_code ignored;
        std::filesystem::remove(probe, ignored);
    }
    if (!ok) throw std::runtime_error("--out " + out.string() + ": cannot write there" + (ec ? " (" + ec.message() + ")" : ""));
}

// The rows of an earlier run's rheology.csv whose strain lies below `before`, for a run that
// continues it in place (--append); `count` is their number.
inline std::string rows_before(const std::filesystem::path& path, const std::string& header, double before,
                               std::size_t& count) {
    std::ifstream in(path);
    std::string line;
    if (!in || !std::getline(in, line)) throw std::runtime_error("--append: " + path.string() + ": cannot read");
    if (line != header) throw std::runtime_error("--append: " + path.string() + ": its columns are not this version's");
    std::string rows;
    count = 0;
    while (std::getline(in, line)) {
        const double strain = std::strtod(line.c_str(), nullptr);
        if (line.empty() || !(strain < before)) break;  // rows after the checkpoint are written again
        rows += line + '\n';
        ++count;
    }
    return rows;
}

inline void write_pairs(const std::filesystem::path& path, const std::vector<lubdyn::PairNormalForce>& pairs) {
    std::ostringstream t;
    t << "i,j,rx,ry,rz,normal_force,N1,theta_deg\n";
    for (const auto& p : pairs) {
        t << p.pair.i << ',' << p.pair.j << ',' << json_number(p.r.x()) << ',' << json_number(p.r.y()) << ','
          << json_number(p.r.z()) << ',' << json_number(p.normal_force) << ',' << json_number(p.n1) << ','
          << json_number(p.theta * 180.0 / std::numbers::pi) << '\n';
    }
    lubdyn::io::write_file(path, t.str());
}

inline void write_angular(const std::filesystem::path& path, const lubdyn::AngularDistribution& a) {
    double fmax = 0.0;
    for (int b = 0; b < a.bins(); ++b) fmax = std::max(fmax, std::abs(a.mean_normal_force(b)));
    std::ostringstream t;
    t << "theta_deg,mean_normal_force,mean_normal_force_over_max,mean_pairs,N1_over_sigma\n";
    for (int b = 0; b < a.bins(); ++b) {
        t << json_number(a.theta(b) * 180.0 / std::numbers::pi) << ',' << json_number(a.mean_normal_force(b)) << ','
          << json_number(fmax > 0 ? a.mean_normal_force(b) / fmax : 0.0) << ',' << json_number(a.mean_pairs(b)) << ','
          << json_number(a.n1_over_sigma(b)) << '\n';
    }
    lubdyn::io::write_file(path, t.str());
}

// The factorizations and PCG or CG iterations of a linear solver, summed over its right-hand
// sides; {0, 0} for one that keeps no counts (a squeeze-only system's).
template <class L>
std::pair<std::size_t, std::size_t> solver_counts(const L& s) {
    if constexpr (requires { s.translational(); }) return solver_counts(s.translational());
    else if constexpr (requires { s.factorizations(); s.iterations(); }) return {s.factorizations(), s.iterations()};
    else return {0, 0};
}

template <class Sim>
std::string summary_json(const Sim& sim, const Params& p, double kt, const std::string& contact_law,
                         const std::string& status, double wall, const lubdyn::PhaseTimes& phases_before,
                         double steady_from, const lubdyn::SteadyAverager& avg, std::size_t n_particles, double phi,
                         std::size_t run_steps, std::size_t held_steps) {
    const auto [f_plain, i_plain] = solver_counts(sim.velocity_solver().linear_solver());
    const auto [f_implicit, i_implicit] = solver_counts(sim.velocity_solver().augmented_linear_solver());
    const std::size_t factorizations = f_plain + f_implicit, iterations = i_plain + i_implicit;
    std::ostringstream j;
    auto param = [&](const char* name, const std::string& value, const char* unit, bool last = false) {
        j << "    " << json_string(name) << ": {\"value\": " << value << ", \"unit\": " << json_string(unit) << "}"
          << (last ? "\n" : ",\n");
    };
    j << "{\n  \"program\": \"lubdyn-shear\",\n  \"status\": " << json_string(status) << ",\n  \"parameters\": {\n";
    param("dim", std::to_string(Sim::dim), "-");
    param("n", std::to_string(n_particles), "particles");
    param("phi", json_number(phi), Sim::dim == 3 ? "volume fraction" : "area fraction");
    param("size_ratio", json_number(p.size_ratio), "-");
    param("volume_ratio", json_number(p.volume_ratio), "-");
    param("contact_law", json_string(contact_law), "-");
    param("mu", json_number(p.mu), "-");
    param("kn", json_number(p.kn), "k0 = 6 pi eta0 a gammadot");
    param("kt", json_number(contact_law == "coulomb" ? kt : std::nan("")), "k0");
    param("repulsion", json_number(p.repulsion), "F0/a");
    param("debye", json_number(p.debye), "a");
    param("critical_load", json_number(p.critical_load), "F0");
    param("rate", json_number(p.rate > 0.0 ? p.rate : std::nan("")), "F0/(6 pi eta0 a^2)");
    param("stress", json_number(p.stress > 0.0 ? p.stress : std::nan("")), "F0/a^2");
    param("scale_stiffness", p.scale_stiffness ? "true" : "false", "-");
    param("delta", json_number(p.delta), "reduced gap");
    param("max_gap", json_number(p.max_gap), "reduced gap");
    param("lubrication", json_string(p.lubrication), "-");
    param("integrator", json_string(p.integrator), "-");
    param("dmax", json_number(p.dmax), "a");
    param("dt", json_number(p.dt > 0.0 ? p.dt : std::nan("")), "1/gammadot");
    param("strain", json_number(p.strain), "-");
    param("every", json_number(p.every), "strain");
    param("steady_from", json_number(steady_from), "strain");
    param("sample", json_number(sample_interval(p)), "strain");
    param("dump", json_number(p.dump), "strain");
    param("seed", std::to_string(p.seed), "-");
    param("config", json_string(p.config), "-");
    param("checkpoint", json_string(p.checkpoint), "-");
    param("threads", std::to_string(p.threads), "-");
    param("solver", json_string(p.solver), "-");
    param("tolerance", json_number(p.solver == "direct" ? std::nan("") : p.tolerance), "relative residual");
    param("skin", json_number(p.skin), "a", true);
    if (has_force_scale(p)) {
        j << "  },\n  \"units\": {\"length\": \"a (small radius)\", \"time\": \"6 pi eta0 a^2/F0\", \"strain\": \"-\", "
             "\"stress\": \"eta0 gammadot (eta_r, N1, ...); shear_stress in F0/a^2\", \"rate\": \"F0/(6 pi eta0 a^2)\", "
             "\"force\": \"F0 (the repulsion's F_R0 a or the critical load)\"},\n";
    } else {
        j << "  },\n  \"units\": {\"length\": \"a (small radius)\", \"time\": \"1/gammadot\", \"stress\": \"eta0 gammadot\", "
             "\"force\": \"F0 = 6 pi eta0 a^2 gammadot\"},\n";
    }
    j << "  \"wall_time_s\": " << json_number(wall) << ",\n  \"steps\": " << run_steps << ",\n  \"total_steps\": " << sim.steps()
      << ",\n  \"final_strain\": " << json_number(sim.strain()) << ",\n  \"time\": " << json_number(sim.time())
      << ",\n  \"neighbor_builds\": " << sim.neighbor_builds() << ",\n  \"held_rate_steps\": " << held_steps
      << ",\n  \"factorizations\": " << factorizations << ",\n  \"solver_iterations\": " << iterations
      << ",\n  \"phase_seconds\": " << phase_seconds_json(phases_before, sim.times(), wall)
      << ",\n  \"steps_per_second\": " << json_number(wall > 0 ? static_cast<double>(run_steps) / wall : std::nan(""))
      << ",\n  \"steady_state\": {\"from_strain\": " << json_number(steady_from)
      << ", \"strain_covered\": " << json_number(avg.covered()) << ", \"batch_width\": " << json_number(p.every)
      << ", \"error\": \"standard error of the mean by blocking over batch means\"},\n  \"means\": {\n";
    const auto names = column_names();
    for (std::size_t q = 2; q < names.size(); ++q) {
        const auto r = avg.result(q - 2);
        j << "    " << json_string(names[q]) << ": {\"mean\": " << json_number(r.mean) << ", \"error\": " << json_number(r.error)
          << ", \"batches\": " << r.samples << ", \"blocks\": " << r.blocks << "}" << (q + 1 < names.size() ? ",\n" : "\n");
    }
    j << "  }\n}\n";
    return j.str();
}

template <class Sim>
int drive(Sim& sim, const Params& p, double kt, const std::string& contact_law, const lubdyn::io::CheckpointRecord& resumed) {
    const auto wall_start = std::chrono::steady_clock::now();
    const lubdyn::PhaseTimes phases_before = sim.times();
    const double start = sim.strain(), target = start + p.strain;
    double steady_from = start + (p.steady_from >= 0.0 ? p.steady_from : 0.5 * p.strain);
    const double tolerance = 1e-12 * std::max(1.0, std::abs(target));
    const std::size_t n = sim.configuration().particles.size();
    const double phi = sim.configuration().packing_fraction();
    const std::size_t steps_before = sim.steps();
    const auto parameters = run_parameters(p, kt, contact_law);
    const auto out = [&](const char* name) { return p.out / name; };
    require_writable(p.out);

    std::string header = "strain,time";
    for (const auto& c : column_names()) header += ',' + c;
    // The file starts as its header and, for --append, the rows before this start; it is
    // replaced whole, so that an interrupted rewrite loses nothing.
    std::size_t rows_kept = 0;
    const std::string kept = p.append ? rows_before(out("rheology.csv"), header, start - tolerance, rows_kept) : "";
    lubdyn::io::write_file(out("rheology.csv"), header + '\n' + kept);
    std::ofstream csv(out("rheology.csv"), std::ios::app);
    if (!csv) throw std::runtime_error(out("rheology.csv").string() + ": cannot open for writing");
    std::vector<double> now = state_values(sim);
    // Rows lie on the grid k × every; a run continued from a checkpoint off it (one stopped by a
    // signal) adds no row for its start.
    const bool start_row = !p.append || std::abs(start / p.every - std::round(start / p.every)) * p.every <= tolerance;
    if (start_row) write_row(csv, sim.strain(), sim.time(), now);
    const std::size_t overlap_column = 3, eta_r_column = 8;  // after the state_values columns before it
    // The model assumes small overlaps; say so once when one passes 10 % of a radius.
    bool overlap_warned = false;
    auto check_overlap = [&] {
        if (overlap_warned || !(now[overlap_column] > 0.1)) return;
        overlap_warned = true;
        std::fprintf(stderr, "%slubdyn-shear: warning: overlap %.3g a, beyond 10 %% of a radius, at strain %.6g (stiffer "
                     "contacts, a larger --kn, keep overlaps small)\n", p.quiet ? "" : "\n", now[overlap_column], sim.strain());
    };
    check_overlap();

    // With --append the averages go on from the checkpoint's when its window is this run's: it
    // starts where this one does, or both start at or before the resumed strain.
    const auto* stored = p.append ? resumed.find_series("averages") : nullptr;
    const auto* stored_angular = p.append ? resumed.find_series("angular") : nullptr;
    bool continued = false;
    if (stored && stored_angular && stored->values.size() >= 2 && stored->values[1] == p.every) {
        const double from = stored->values[0];
        continued = std::abs(from - steady_from) <= tolerance || (from <= start + tolerance && steady_from <= start + tolerance);
        if (continued) steady_from = from;
        else {
            std::fprintf(stderr, "lubdyn-shear: note: the checkpoint's averages (window from strain %g) are not continued: "
                         "this run's window starts at %g\n", from, steady_from);
        }
    }
    lubdyn::SteadyAverager avg(now.size() - 2, steady_from, p.every);
    const double sample = sample_interval(p);
    double sampled_at = sim.strain();  // the strain of `now`
    lubdyn::AngularDistribution angular;
    if (continued) {
        avg.restore(stored->values);
        angular.restore(stored_angular->values);
    }
    auto in_window = [&] { return sim.strain() >= steady_from - tolerance; };
    std::vector<lubdyn::PairNormalForce> pairs_now;
    if (in_window() || p.pair_snapshots) pairs_now = lubdyn::pair_normal_forces_of(sim);
    std::size_t snapshot = rows_kept;  // snapshot k belongs to row k
    auto snapshot_pairs = [&] {
        if (!p.pair_snapshots) return;
        char name[32];
        std::snprintf(name, sizeof name, "pairs_%06zu.csv", snapshot++);
        write_pairs(p.out / name, pairs_now);
    };
    if (start_row) snapshot_pairs();
    // The trajectory's frames lie on the output rows k × every that are multiples of --dump.
    std::optional<lubdyn::io::GsdTrajectory> trajectory;
    if (p.dump > 0.0) {
        const auto file = out("trajectory.gsd");
        trajectory = p.append && std::filesystem::exists(file) ? lubdyn::io::GsdTrajectory::resume(file, start)
                                                               : lubdyn::io::GsdTrajectory(file);
    }
    auto dump_frame = [&] {
        const double k = sim.strain() / p.dump;
        if (trajectory && std::abs(k - std::round(k)) * p.dump <= tolerance) trajectory->write(sim);
    };
    if (start_row) dump_frame();
    Progress progress(target, p.quiet);
    std::string status = "completed";
    int code = 0;
    // Stress control: steps at the held rate, all and in a row (a run of them stops the run).
    std::size_t held_steps = 0, held_in_a_row = 0;
    struct ShearJammed {};
    install_signal_handlers();
    // Outputs on the grid k × every from strain 0, so that a resumed run writes its rows at the
    // same strains as the run it continues.
    double first_output = std::ceil((start + tolerance) / p.every);
    if (first_output * p.every <= start + tolerance) first_output += 1.0;
    try {
        for (double k = first_output; target - sim.strain() > tolerance; k += 1.0) {
            const double stop = std::min(k * p.every, target);
            while (stop - sim.strain() > tolerance && !stop_requested()) {
                sim.step(stop - sim.strain());
                held_in_a_row = sim.rate_held() ? held_in_a_row + 1 : 0;
                held_steps += sim.rate_held();
                if (held_in_a_row >= p.jammed_after) throw ShearJammed{};
                const bool at_output = stop - sim.strain() <= tolerance;
                // The stress of the last sample stands for the strain up to this one; between
                // samples no stress is computed (nor the split V_H, V_C it needs).
                if (at_output || sim.strain() - sampled_at >= sample - tolerance) {
                    const bool was_in_window = sampled_at >= steady_from - tolerance;
                    const double weight = sim.strain() - sampled_at;
                    avg.add(sampled_at, weight, std::span<const double>(now).subspan(2));
                    if (was_in_window) angular.add(pairs_now, now[eta_r_column], weight);
                    now = state_values(sim);
                    sampled_at = sim.strain();
                    check_overlap();
                    if (in_window() || (p.pair_snapshots && at_output)) pairs_now = lubdyn::pair_normal_forces_of(sim);
                }
                progress.update(sim.strain(), sim.steps() - steps_before);
            }
            if (stop_requested()) {
                status = "interrupted at strain " + std::to_string(sim.strain());
                code = 128 + stop_signal();
                break;
            }
            // The state from here on is what the checkpoint restores (fresh pair list, solve).
            sim.rebuild_neighbors();
            now = state_values(sim);
            if (in_window() || p.pair_snapshots) pairs_now = lubdyn::pair_normal_forces_of(sim);
            write_row(csv, sim.strain(), sim.time(), now);
            snapshot_pairs();
            dump_frame();
            // A run killed outright loses at most one output interval.
            lubdyn::io::write_checkpoint(out("checkpoint.lubdyn"), checkpoint_of(sim, parameters, avg, angular));
        }
    } catch (const ShearJammed&) {
        char why[200];
        std::snprintf(why, sizeof why,
                      "shear-jammed at strain %.6g: the forces alone carried the imposed stress for %zu steps in a row "
                      "(the rate held at %.3g F0/(6 pi eta0 a^2))",
                      sim.strain(), held_in_a_row, sim.solution().rate);
        status = why;
        code = 4;
        std::fprintf(stderr, "\nlubdyn-shear: %s\n", status.c_str());
    } catch (const lubdyn::NumericalError& e) {
        status = std::string("failed: ") + e.what();
        code = 2;
        std::fprintf(stderr, "\nlubdyn-shear: %s\n", e.what());
    } catch (const std::exception& e) {  // an output that cannot be written
        status = std::string("failed: ") + e.what();
        code = 3;
        std::fprintf(stderr, "\nlubdyn-shear: %s; the last checkpoint written is intact\n", e.what());
    }
    progress.finish(sim.strain(), sim.steps() - steps_before);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    // The closing files, each on its own: one that fails does not keep the others from being written.
    auto attempt = [&](const char* what, auto&& write) {
        try {
            write();
        } catch (const std::exception& e) {
            std::fprintf(stderr, "lubdyn-shear: %s not written: %s\n", what, e.what());
            if (code == 0) code = 3;
        }
    };
    // A run stopped between samples counts the last sample up to where it stopped.
    if (sim.strain() - sampled_at > tolerance) {
        const double weight = sim.strain() - sampled_at;
        if (sampled_at >= steady_from - tolerance) angular.add(pairs_now, now[eta_r_column], weight);
        avg.add(sampled_at, weight, std::span<const double>(now).subspan(2));
        sampled_at = sim.strain();
    }
    if (code != 3) {  // after a write error the checkpoint of the last output stays as it is
        attempt("checkpoint.lubdyn", [&] {
            lubdyn::io::write_checkpoint(out("checkpoint.lubdyn"), checkpoint_of(sim, parameters, avg, angular));
        });
    }
    attempt("final.conf", [&] { lubdyn::io::write_config(out("final.conf"), lubdyn::io::to_record(sim.configuration())); });
    attempt("angular.csv", [&] { write_angular(out("angular.csv"), angular); });
    if constexpr (Sim::dim == 2) {
        attempt("network.svg", [&] {
            lubdyn::io::write_file(out("network.svg"), lubdyn::io::force_network_svg(sim.box(), sim.positions(), sim.radii(),
                                                                                lubdyn::pair_normal_forces_of(sim)));
        });
    }
    attempt("summary.json", [&] {
        lubdyn::io::write_file(out("summary.json"), summary_json(sim, p, kt, contact_law, status, wall, phases_before, steady_from, avg, n, phi,
                                                           sim.steps() - steps_before, held_steps));
    });
    std::printf("lubdyn-shear: %s; %zu steps in %.1f s; results in %s/ (rheology.csv, summary.json, angular.csv, final.conf, "
                "checkpoint.lubdyn%s)\n",
                status.c_str(), sim.steps() - steps_before, wall, p.out.string().c_str(), trajectory ? ", trajectory.gsd" : "");
    return code;
}

template <int D, class Model>
int run(const Params& p) {
    using namespace lubdyn;
    require_non_negative("mu", p.mu);
    require_in_range("every", p.every, 0.0, 1e6);
    if (p.sample >= 0.0) require_parameter(p.sample <= p.every, "sample", p.sample, "in [0, every] (0: each step)");
    require_non_negative("dump", p.dump);
    if (p.dump > 0.0) {
        require_parameter(std::abs(p.dump / p.every - std::round(p.dump / p.every)) < 1e-9 && p.dump >= p.every, "dump", p.dump,
                          "0 or a multiple of --every (" + json_number(p.every) + ")");
    }
    require_positive("strain", p.strain);
    require_parameter(p.threads >= 1, "threads", p.threads, ">= 1");
    require_parameter(p.jammed_after >= 1, "jammed-after", p.jammed_after, ">= 1 (steps)");
    const double kt = p.kt < 0.0 ? 0.5 * p.kn : p.kt;
    require_non_negative("repulsion", p.repulsion);
    require_non_negative("critical-load", p.critical_load);
    require_non_negative("rate", p.rate);
    require_non_negative("stress", p.stress);
    if (has_force_scale(p)) {
        require_parameter(p.rate > 0.0 || p.stress > 0.0, "rate", p.rate,
                          "> 0, or --stress > 0, with --repulsion or --critical-load (the rate is a variable)");
    } else {
        require_parameter(p.rate == 0.0 && p.stress == 0.0, p.stress > 0.0 ? "stress" : "rate", std::max(p.rate, p.stress),
                          "unset without --repulsion or --critical-load (without a force scale the rheology does not "
                          "depend on the rate)");
        require_parameter(!p.scale_stiffness, "scale-stiffness", "given", "only with --repulsion or --critical-load");
    }
    if (p.critical_load > 0.0) require_parameter(p.mu > 0.0, "critical-load", p.critical_load, "0 with --mu 0 (no friction to switch)");
    // --scale-stiffness: k in units of 6πη₀aγ̇ (rate) or σ_xy a (stress), in F₀/a for the laws.
    const double stiffness_unit = p.scale_stiffness ? (p.stress > 0.0 ? p.stress : p.rate) : 1.0;
    const ShearFlow flow = p.stress > 0.0 ? ShearFlow::imposed_stress(p.stress) : ShearFlow::imposed_rate(p.rate > 0.0 ? p.rate : 1.0);
    const ExponentialRepulsion repulsion{.amplitude = p.repulsion, .debye_length = p.debye};
    const Lubrication<Model> lub{.delta = p.delta, .max_gap = p.max_gap};
    const DriverStepControl control{.adaptive = {.d_max = p.dmax}, .fixed_dt = p.dt};
    const std::string source = !p.checkpoint.empty() ? p.checkpoint : (!p.config.empty() ? p.config : "generated");
    auto go = [&](auto contact, auto scheme, const char* name) {
        // Everything is validated here, before the output folder is touched.
        io::CheckpointRecord start = starting_point<D>(p);
        check_resume(p, start.parameters, run_parameters(p, kt, name));
        note_wrapped_positions(start.config, source);
        auto config = io::from_record<D>(std::move(start.config), source);
        if (start.clock) config.box.restore_offset(start.clock->offset);
        auto continue_run = [&](auto& sim) {
            if (const auto& c = start.clock) sim.restore_clock({c->time, c->steps, c->last_dt, c->solved_dt});
            restore_contacts(sim, start.contacts);
            return drive(sim, p, kt, name, start);
        };
        Simulation sim(std::move(config), lub, contact, scheme, control, SelectedSolver(solver_options(p)),
                       SimulationOptions{.skin = p.skin, .flow = flow, .threads = p.threads}, repulsion);
        return continue_run(sim);
    };
    auto with_scheme = [&](auto contact, const char* name) {
        if (p.integrator == "pc") return go(contact, PredictorCorrector{}, name);
        if (p.integrator == "implicit") return go(contact, LinearlyImplicitEuler{}, name);
        return go(contact, Euler{}, name);
    };
    const double kn = stiffness_unit * p.kn;
    if (p.mu > 0.0) {
        return with_scheme(Coulomb{.kn = kn, .kt = stiffness_unit * kt, .mu = p.mu, .critical_load = p.critical_load}, "coulomb");
    }
    return with_scheme(Frictionless{.kn = kn}, "frictionless");
}

}  // namespace shear
