// lubdyn-shear: the run loop for one dimension and lubrication model (instantiated in the
// run_*.cpp files), with the contact law and integrator chosen from the parameters.
#pragma once

#include "driver.hpp"
#include "output.hpp"
#include "protocol.hpp"
#include "shear.hpp"

#include <lubdyn/init/random_bidisperse.hpp>
#include <lubdyn/io/config_file.hpp>
#include <lubdyn/io/force_network_svg.hpp>
#include <lubdyn/io/gsd_trajectory.hpp>
#include <lubdyn/stress/oscillation.hpp>
#include <lubdyn/stress/pair_views.hpp>
#include <lubdyn/simulation/simulation.hpp>
#include <lubdyn/solver/selected_solver.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace shear {

// The parameters that decide the dynamics, as a checkpoint stores them; the physics ones must
// match when a run resumes (unless --force), the numerical ones may change.
inline bool is_physics_parameter(const std::string& name) {
    for (const char* q : {"dim", "lubrication", "delta", "max_gap", "contact_law", "mu", "kn", "kt", "repulsion", "debye",
                          "critical_load", "rate", "stress", "scale_stiffness", "protocol"}) {
        if (name == q) return true;
    }
    return false;
}

// The reversal strains as one word: "1,2.5" or "none".
inline std::string reversal_list(const Params& p) {
    std::string s;
    for (double g : p.reverse_at) {
        if (!s.empty()) s += ',';
        s += json_number(g);
    }
    return s.empty() ? "none" : s;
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
            {"reverse_at", reversal_list(p)},     {"reverse_every", json_number(p.reverse_every)},
            {"oscillate", json_number(p.oscillate)},   {"protocol", protocol_text(p.segments)},
            {"solver", p.solver},                 {"tolerance", json_number(p.tolerance)},
            {"skin", json_number(p.skin)},        {"threads", std::to_string(p.threads)}};
}

// Where a run is in its protocol: the segment its state has, where that segment began
// (accumulated strain and time), and the accumulated strain at which each earlier one ended.
struct ProtocolPosition {
    std::size_t segment = 0;
    double from_strain = 0.0, from_time = 0.0;
    std::vector<double> ends;

    std::vector<double> state() const {
        std::vector<double> s = {static_cast<double>(segment), from_strain, from_time};
        s.insert(s.end(), ends.begin(), ends.end());
        return s;
    }
};

// The position of a run that starts from `start` at accumulated strain `clock`: its
// checkpoint's (the "protocol" series), else at strain 0 the first segment, else, for segments
// of strain, the one the clock is in (at a boundary the one that ends there: its row is that
// segment's state, and the next one begins with the next step).
// \throws InvalidParameter where these segments cannot say (a checkpoint of another protocol,
// a segment of time begun before a checkpoint that did not record it)
inline ProtocolPosition protocol_position(const std::vector<ProtocolSegment>& segments,
                                          const lubdyn::io::CheckpointRecord& start, double clock) {
    if (const auto* stored = start.find_series("protocol"); stored && stored->values.size() >= 3) {
        const auto& v = stored->values;
        ProtocolPosition q{static_cast<std::size_t>(v[0]), v[1], v[2], {v.begin() + 3, v.end()}};
        lubdyn::require_parameter(q.segment < segments.size() && q.ends.size() == q.segment, "protocol checkpoint segment", v[0],
                                  "a segment of this protocol (the checkpoint's run had another)");
        return q;
    }
    ProtocolPosition q;
    q.from_time = start.clock ? start.clock->time : 0.0;
    const double tolerance = 1e-12 * std::max(1.0, clock);
    if (!(clock > tolerance)) return q;
    double end = 0.0;
    for (std::size_t k = 0; k + 1 < segments.size() && segments[k].time == 0.0; ++k) {
        end += segments[k].strain;
        if (clock <= end + tolerance) break;
        q.ends.push_back(end);
        q.segment = k + 1;
        q.from_strain = end;
    }
    lubdyn::require_parameter(segments[q.segment].time == 0.0 && (q.segment + 1 == segments.size() || clock <= end + tolerance),
                              "protocol", "segments of time",
                              "a start at strain 0 or from this protocol's own checkpoints (they hold when each segment began)");
    return q;
}

inline lubdyn::ShearFlow flow_of(const ProtocolSegment& g) {
    return g.stress ? lubdyn::ShearFlow::imposed_stress(g.value) : lubdyn::ShearFlow::imposed_rate(g.value);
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
// running averages (so that a resumed run's summary and angular distributions are whole) and
// any other series the run keeps (`more`).
template <class Sim>
lubdyn::io::CheckpointRecord checkpoint_of(const Sim& sim, const std::vector<lubdyn::io::ParameterRecord>& parameters,
                                           const lubdyn::SteadyAverager& averages, const lubdyn::AngularDistribution& angular,
                                           std::vector<lubdyn::io::SeriesRecord> more = {}) {
    const lubdyn::RunClock k = sim.clock();
    lubdyn::io::CheckpointRecord c{lubdyn::io::to_record(sim.configuration()), {},
                                   lubdyn::io::ClockRecord{k.time, k.steps, k.last_dt, k.solved_dt, sim.box().offset(),
                                                           sim.strain(), sim.direction()},
                                   parameters, {{"averages", averages.state()}, {"angular", angular.state()}}};
    c.series.insert(c.series.end(), more.begin(), more.end());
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
    const int direction = sim.direction();  // the observables in the flow's frame
    const auto contacts = static_cast<double>(sim.contact_count());
    auto fraction = [&](std::size_t k) { return contacts > 0 ? static_cast<double>(k) / contacts : 0.0; };
    std::vector<double> v = {sim.last_dt(), static_cast<double>(sim.steps()), contacts, sim.max_overlap(),
                             fraction(sim.sliding_count()), fraction(sim.frictional_count()), sim.rate(),
                             lubdyn::ShearFlow::stress_of(lubdyn::rheology(s.total(), Sim::dim, direction).eta_r, sim.rate())};
    for (const auto& c : components()) {
        const auto o = observable_values(lubdyn::rheology(c.of(s), Sim::dim, direction));
        v.insert(v.end(), o.begin(), o.end());
    }
    return v;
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
                         std::size_t run_steps, std::size_t held_steps, const std::string& more = "") {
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
    param("reverse_at", "[" + (p.reverse_at.empty() ? std::string() : reversal_list(p)) + "]", "strain");
    param("reverse_every", json_number(p.reverse_every), "strain");
    param("oscillate", json_number(p.oscillate), "strain amplitude");
    param("protocol", json_string(p.protocol), "-");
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
    j << "  }" << more << "\n}\n";
    return j.str();
}

// lubdyn-shear's run of one simulation type: the output rows on the grid k × every, the
// samples of the steady averages between them, the checkpoints, snapshots and frames.
template <class Sim>
class Driver final : public Run {
public:
    template <class... SimArguments>
    Driver(const Params& p, double kt, std::string contact_law, lubdyn::io::CheckpointRecord resumed, SimArguments&&... args)
        : p_(p), kt_(kt), contact_law_(std::move(contact_law)), sim_(std::forward<SimArguments>(args)...),
          parameters_(run_parameters(p, kt_, contact_law_)), avg_(1, 0.0, 1.0), progress_(0.0, true) {  // both set in start()
        if (const auto& c = resumed.clock) sim_.restore_clock({c->time, c->steps, c->last_dt, c->solved_dt});
        restore_contacts(sim_, resumed.contacts);
        start(resumed);
    }

    bool done() const override { return !(target_ - sim_.strain() > tolerance_); }

    bool step() override {
        if (finished_) throw std::logic_error("the run is finished");
        if (write_failed_) throw std::logic_error("the run stopped at a file it could not write; finish it");
        if (done()) throw std::logic_error("the run is at its target strain " + json_number(target_));
        // A reversal strain's row is the state before it; the flow turns before the next step.
        if (reversal_due() && !(std::abs(reversed_at_ - sim_.strain()) <= tolerance_)) {
            sim_.reverse();
            reversed_at_ = sim_.strain();
            measure_state();
        }
        // A protocol's segment that is over gives way to the next one before the next step (a
        // boundary on the output grid has its row: the state under the segment that ended).
        if (segment_over()) {
            protocol_.ends.push_back(sim_.strain());
            ++protocol_.segment;
            protocol_.from_strain = sim_.strain();
            protocol_.from_time = sim_.time();
            sim_.set_flow(flow_of(p_.segments[protocol_.segment]));
            held_in_a_row_ = 0;  // a jam is the new stress's to show
            measure_state();
        }
        const double stop = std::min(next_output_ * p_.every, target_);
        sim_.step(std::min(stop, segment_end()) - sim_.strain());
        ++state_id_;
        held_in_a_row_ = sim_.rate_held() ? held_in_a_row_ + 1 : 0;
        held_steps_ += sim_.rate_held();
        if (held_in_a_row_ >= p_.jammed_after) {
            char why[200];
            std::snprintf(why, sizeof why,
                          "shear-jammed at strain %.6g: the forces alone carried the imposed stress for %zu steps in a row "
                          "(the rate held at %.3g F0/(6 pi eta0 a^2))",
                          sim_.strain(), held_in_a_row_, sim_.solution().rate);
            throw ShearJammed(why);
        }
        const bool at_output = stop - sim_.strain() <= tolerance_;
        // The stress of the last sample stands for the strain up to this one; between samples no
        // stress is computed (nor the split V_H, V_C it needs).
        if (at_output || sim_.strain() - sampled_at_ >= sample_ - tolerance_) {
            const bool was_in_window = sampled_at_ >= steady_from_ - tolerance_;
            const double weight = sim_.strain() - sampled_at_;
            avg_.add(sampled_at_, weight, std::span<const double>(now_).subspan(2));
            if (was_in_window) angular_.add(pairs_now_, now_[eta_r_column], weight);
            now_ = state_values(sim_);
            sampled_at_ = sim_.strain();
            record_cycle_sample();
            check_overlap();
            if (in_window() || (p_.pair_snapshots && at_output)) pairs_now_ = lubdyn::pair_normal_forces_of(sim_);
        }
        progress_.update(sim_.strain(), sim_.steps() - steps_before_);
        if (!at_output) return false;
        // The state from here on is what the checkpoint restores (fresh pair list, solve).
        sim_.rebuild_neighbors();
        measure_state();
        next_output_ += 1.0;
        try {
            write_row();
            write_cycles();
            snapshot_pairs();
            dump_frame();
            // A run killed outright loses at most one output interval.
            write_checkpoint(out("checkpoint.lubdyn"));
        } catch (...) {
            write_failed_ = true;  // the last checkpoint written stays the one to resume from
            throw;
        }
        return true;
    }

    int finish(const std::string& status, int code, bool say) override {
        if (finished_) throw std::logic_error("the run is finished");
        finished_ = true;
        if (write_failed_ && code == 0) code = 3;
        progress_.finish(sim_.strain(), sim_.steps() - steps_before_);
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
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
        if (sim_.strain() - sampled_at_ > tolerance_) {
            const double weight = sim_.strain() - sampled_at_;
            if (sampled_at_ >= steady_from_ - tolerance_) angular_.add(pairs_now_, now_[eta_r_column], weight);
            avg_.add(sampled_at_, weight, std::span<const double>(now_).subspan(2));
            sampled_at_ = sim_.strain();
        }
        if (code != 3) {  // after a write error the checkpoint of the last output stays as it is
            attempt("checkpoint.lubdyn", [&] { write_checkpoint(out("checkpoint.lubdyn")); });
        }
        attempt("final.conf", [&] { write_config(out("final.conf")); });
        attempt("angular.csv", [&] { write_angular(out("angular.csv"), angular_); });
        if constexpr (Sim::dim == 2) {
            attempt("network.svg", [&] {
                lubdyn::io::write_file(out("network.svg"), lubdyn::io::force_network_svg(sim_.box(), sim_.positions(), sim_.radii(),
                                                                                      lubdyn::pair_normal_forces_of(sim_)));
            });
        }
        attempt("summary.json", [&] {
            lubdyn::io::write_file(out("summary.json"),
                                   summary_json(sim_, p_, kt_, contact_law_, status, wall, phases_before_, steady_from_, avg_,
                                                n_, phi_, sim_.steps() - steps_before_, held_steps_,
                                                oscillation_summary() + protocol_summary()));
        });
        if (say) {
            std::printf("lubdyn-shear: %s; %zu steps in %.1f s; results in %s/ (rheology.csv, summary.json, angular.csv, "
                        "final.conf, checkpoint.lubdyn%s)\n",
                        status.c_str(), sim_.steps() - steps_before_, wall, p_.out.string().c_str(),
                        trajectory_ ? ", trajectory.gsd" : "");
        }
        return code;
    }
    bool finished() const override { return finished_; }

    const Params& params() const override { return p_; }
    double strain() const override { return sim_.strain(); }
    double target_strain() const override { return target_; }
    double time() const override { return sim_.time(); }
    std::size_t steps() const override { return sim_.steps(); }
    std::uint64_t state_id() const override { return state_id_; }
    lubdyn::Vec3 box_lengths() const override { return sim_.box().lengths(); }
    double box_offset() const override { return sim_.box().offset(); }
    std::span<const lubdyn::Vec3> positions() const override { return sim_.positions(); }
    std::span<const double> radii() const override { return sim_.radii(); }
    int dofs() const override { return Sim::dofs; }
    const Eigen::VectorXd& velocity() const override { return sim_.velocity(); }
    std::vector<ContactView> contacts() const override {
        std::vector<ContactView> out;
        const auto& law = sim_.contact_law();
        sim_.for_each_contact([&](const lubdyn::Pair& pair, const lubdyn::PairGeometry& g, const typename Sim::ContactState& s) {
            const lubdyn::ContactForce f = sim_.spring_force(pair, g);
            ContactView c{.i = pair.i, .j = pair.j, .gap = g.gap, .normal_force = f.normal, .tangential_force = f.tangential};
            if constexpr (StretchState<typename Sim::ContactState>) c.stretch = s.xi;
            if constexpr (requires { law.slides(g, s); }) c.sliding = law.slides(g, s);
            out.push_back(c);
        });
        return out;
    }
    void particle_stresses(std::span<double> hydro, std::span<double> contact) const override {
        const lubdyn::ParticleStresses s = lubdyn::particle_stresses_of(sim_);
        lubdyn::require_parameter(hydro.size() == 9 * s.hydro.size() && contact.size() == 9 * s.contact.size(), "particle stress arrays",
                          hydro.size(), "9 entries per particle");
        for (std::size_t q = 0; q < s.hydro.size(); ++q) {
            for (int a = 0; a < 3; ++a) {
                for (int b = 0; b < 3; ++b) {
                    hydro[9 * q + 3 * a + b] = s.hydro[q](a, b);
                    contact[9 * q + 3 * a + b] = s.contact[q](a, b);
                }
            }
        }
    }
    std::vector<double> rheology() const override { return state_values(sim_); }
    std::vector<lubdyn::MeanWithError> averages() const override {
        std::vector<lubdyn::MeanWithError> r;
        for (std::size_t q = 0; q + 2 < now_.size(); ++q) r.push_back(avg_.result(q));
        return r;
    }
    double steady_from() const override { return steady_from_; }
    const std::vector<std::vector<double>>& rows() const override { return rows_; }
    std::vector<std::string> row_names() const override {
        std::vector<std::string> names = {"strain", "time"};
        for (const auto& c : column_names()) names.push_back(c);
        if (reverses()) names.insert(names.end(), {"signed_strain", "direction"});
        if (oscillation_) names.insert(names.end(), {"phase", "scaled_rate"});
        if (!p_.segments.empty()) names.push_back("segment");
        return names;
    }

    void write_checkpoint(const std::filesystem::path& path) const override {
        std::vector<lubdyn::io::SeriesRecord> more;
        if (cycle_) {  // the cycle in progress: its start, its amplitude, then its samples
            std::vector<double> c = {cycle_start_, oscillation_->amplitude};
            const std::vector<double> samples = cycle_->state();
            c.insert(c.end(), samples.begin(), samples.end());
            more.push_back({"cycle", std::move(c)});
        }
        if (!p_.segments.empty()) more.push_back({"protocol", protocol_.state()});
        lubdyn::io::write_checkpoint(path, checkpoint_of(sim_, parameters_, avg_, angular_, std::move(more)));
    }
    void write_config(const std::filesystem::path& path) const override {
        lubdyn::io::write_config(path, lubdyn::io::to_record(sim_.configuration()));
    }
    void write_frame(lubdyn::io::GsdTrajectory& trajectory) const override { trajectory.write(sim_); }

private:
    static constexpr std::size_t overlap_column = 3, eta_r_column = 8;  // of state_values

    std::filesystem::path out(const char* name) const { return p_.out / name; }
    bool reverses() const { return !p_.reverse_at.empty() || p_.reverse_every > 0.0 || p_.oscillate > 0.0; }
    bool reversal_due() const {
        const double g = sim_.strain();
        if (oscillation_ && oscillation_->turns_at(g, tolerance_)) return true;
        if (p_.reverse_every > 0.0) {
            const double k = std::round(g / p_.reverse_every);
            if (k >= 1.0 && std::abs(g - k * p_.reverse_every) <= tolerance_) return true;
        }
        return std::any_of(p_.reverse_at.begin(), p_.reverse_at.end(), [&](double r) { return std::abs(g - r) <= tolerance_; });
    }
    bool in_window() const { return sim_.strain() >= steady_from_ - tolerance_; }

    // The output folder, the start's row and the averages, as the run begins.
    void start(const lubdyn::io::CheckpointRecord& resumed) {
        wall_start_ = std::chrono::steady_clock::now();
        phases_before_ = sim_.times();
        const double start = sim_.strain();
        target_ = start + p_.strain;
        const double rounding = 1e-12 * std::max(1.0, start);
        if (p_.cycles > 0) {  // N whole cycles from the first one that starts here or after
            const double period = 4.0 * p_.oscillate;
            target_ = period * (std::ceil((start - rounding) / period) + p_.cycles);
        }
        if (p_.to_protocol_end) {  // --strain not given: the protocol's total from strain 0
            target_ = p_.strain;
            lubdyn::require_parameter(target_ > start + rounding, "protocol", p_.protocol,
                                      "a protocol that ends after the start's strain " + json_number(start) +
                                          " (it ends at " + json_number(target_) + "; give --strain to run on in its last segment)");
        }
        steady_from_ = start + (p_.steady_from >= 0.0 ? p_.steady_from : 0.5 * (target_ - start));
        tolerance_ = 1e-12 * std::max(1.0, std::abs(target_));
        if (!p_.segments.empty()) protocol_ = protocol_position(p_.segments, resumed, start);
        // A target on the output grid within rounding is the grid's strain (6 × 0.025, not 0.15),
        // so that a run stopped there and continued reaches the rows at the same strains.
        const double on_grid = std::round(target_ / p_.every) * p_.every;
        if (std::abs(target_ - on_grid) <= tolerance_) target_ = on_grid;
        n_ = sim_.configuration().particles.size();
        phi_ = sim_.configuration().packing_fraction();
        steps_before_ = sim_.steps();
        require_writable(p_.out);
        if (p_.oscillate > 0.0) {
            oscillation_ = lubdyn::OscillatoryShear{.amplitude = p_.oscillate};
            // At a turning point a state may have turned already (a run that stopped in the
            // first step back): it does not turn again.
            const bool turned = oscillation_->turns_at(start, tolerance_) && sim_.direction() == -oscillation_->direction(start, tolerance_);
            if (turned) reversed_at_ = start;
            lubdyn::require_parameter(turned || sim_.direction() == oscillation_->direction(start, tolerance_), "oscillate", p_.oscillate,
                                      "an amplitude whose flow direction at the start's accumulated strain " + json_number(start) +
                                          " is the start's (" + std::to_string(sim_.direction()) +
                                          "): forward over [0, g0] and [3 g0, 4 g0] of each cycle 4 g0 from strain 0");
        }

        const std::string header = csv_header(row_names());
        // The file starts as its header and, for --append, the rows before this start; it is
        // replaced whole, so that an interrupted rewrite loses nothing.
        std::size_t rows_kept = 0;
        const std::string kept = p_.append ? rows_before(out("rheology.csv"), header, start - tolerance_, rows_kept) : "";
        lubdyn::io::write_file(out("rheology.csv"), header + '\n' + kept);
        csv_.open(out("rheology.csv"), std::ios::app);
        if (!csv_) throw std::runtime_error(out("rheology.csv").string() + ": cannot open for writing");
        now_ = state_values(sim_);
        // Rows lie on the grid k × every; a run continued from a checkpoint off it (one stopped by
        // a signal) adds no row for its start.
        const bool start_row = !p_.append || std::abs(start / p_.every - std::round(start / p_.every)) * p_.every <= tolerance_;
        if (start_row) write_row();
        check_overlap();

        // With --append the averages go on from the checkpoint's when its window is this run's: it
        // starts where this one does, or both start at or before the resumed strain.
        const auto* stored = p_.append ? resumed.find_series("averages") : nullptr;
        const auto* stored_angular = p_.append ? resumed.find_series("angular") : nullptr;
        bool continued = false;
        if (stored && stored_angular && stored->values.size() >= 2 && stored->values[1] == p_.every) {
            const double from = stored->values[0];
            continued = std::abs(from - steady_from_) <= tolerance_ ||
                        (from <= start + tolerance_ && steady_from_ <= start + tolerance_);
            if (continued) steady_from_ = from;
            else {
                std::fprintf(stderr, "lubdyn-shear: note: the checkpoint's averages (window from strain %g) are not continued: "
                             "this run's window starts at %g\n", from, steady_from_);
            }
        }
        avg_ = lubdyn::SteadyAverager(now_.size() - 2, steady_from_, p_.every);
        sample_ = sample_interval(p_);
        sampled_at_ = sim_.strain();
        if (continued) {
            avg_.restore(stored->values);
            angular_.restore(stored_angular->values);
        }
        if (in_window() || p_.pair_snapshots) pairs_now_ = lubdyn::pair_normal_forces_of(sim_);
        if (oscillation_) start_cycles(resumed);
        snapshot_ = rows_kept;
        if (start_row) snapshot_pairs();
        // The trajectory's frames lie on the output rows k × every that are multiples of --dump.
        if (p_.dump > 0.0) {
            const auto file = out("trajectory.gsd");
            trajectory_ = p_.append && std::filesystem::exists(file) ? lubdyn::io::GsdTrajectory::resume(file, start)
                                                                     : lubdyn::io::GsdTrajectory(file);
        }
        if (start_row) dump_frame();
        progress_ = Progress(target_, p_.quiet);
        // Outputs on the grid k × every from strain 0, so that a resumed run writes its rows at
        // the same strains as the run it continues.
        next_output_ = std::ceil((start + tolerance_) / p_.every);
        if (next_output_ * p_.every <= start + tolerance_) next_output_ += 1.0;
    }

    // A new state at the same strain (solved again after a rebuild or a reversal): its values
    // and pair forces replace the last sample's.
    void measure_state() {
        ++state_id_;
        now_ = state_values(sim_);
        if (in_window() || p_.pair_snapshots) pairs_now_ = lubdyn::pair_normal_forces_of(sim_);
        record_cycle_sample();
    }

    void write_row() {
        std::vector<double> row = {sim_.strain(), sim_.time()};
        row.insert(row.end(), now_.begin(), now_.end());
        if (reverses()) row.insert(row.end(), {sim_.signed_strain(), static_cast<double>(sim_.direction())});
        if (oscillation_) {
            const double phase = oscillation_->elapsed_phase(sim_.strain(), tolerance_);
            row.insert(row.end(), {phase, std::cos(phase)});
        }
        if (!p_.segments.empty()) row.push_back(static_cast<double>(protocol_.segment));
        for (std::size_t k = 0; k < row.size(); ++k) csv_ << (k > 0 ? "," : "") << json_number(row[k]);
        csv_ << '\n';
        csv_.flush();
        if (!csv_) throw std::runtime_error("rheology.csv: write failed (" + std::string(std::strerror(errno)) + ")");
        rows_.push_back(std::move(row));
    }

    // The model assumes small overlaps; say so once when one passes 10 % of a radius.
    void check_overlap() {
        if (overlap_warned_ || !(now_[overlap_column] > 0.1)) return;
        overlap_warned_ = true;
        std::fprintf(stderr, "%slubdyn-shear: warning: overlap %.3g a, beyond 10 %% of a radius, at strain %.6g (stiffer "
                     "contacts, a larger --kn, keep overlaps small)\n", p_.quiet ? "" : "\n", now_[overlap_column], sim_.strain());
    }

    // Snapshot k belongs to row k.
    void snapshot_pairs() {
        if (!p_.pair_snapshots) return;
        char name[32];
        std::snprintf(name, sizeof name, "pairs_%06zu.csv", snapshot_++);
        write_pairs(p_.out / name, pairs_now_);
    }

    void dump_frame() {
        const double k = sim_.strain() / p_.dump;
        if (trajectory_ && std::abs(k - std::round(k)) * p_.dump <= tolerance_) trajectory_->write(sim_);
    }

    // --- oscillatory shear (--oscillate) --------------------------------------------------------
    // A cycle's quantities from state_values: η_r and its hydrodynamic and contact parts (the
    // moduli), then N₁, N₂ and Π.
    static std::vector<double> cycle_values(const std::vector<double>& v) {
        const std::size_t per = observable_names().size();  // observables per component
        auto at = [&](std::size_t component, std::size_t observable) { return v[eta_r_column + per * component + observable]; };
        return {at(0, 0), at(1, 0), at(2, 0), at(0, 1), at(0, 2), at(0, 4)};
    }
    static const std::vector<std::string>& cycle_columns() {
        static const std::vector<std::string> names = {
            "strain",           "cycle",          "G_storage",         "G_loss",           "eta_star",  "loss_angle",
            "I3_over_I1",       "I5_over_I1",     "G_storage_hydro",   "G_loss_hydro",     "G_storage_contact",
            "G_loss_contact",   "N1_mean",        "N1_cos2",           "N1_sin2",          "N2_mean",   "pressure_mean",
            "samples"};
        return names;
    }
    // The rows of a CSV text without its header, as numbers (null: NaN).
    static std::vector<std::vector<double>> csv_numbers(const std::string& text) {
        std::vector<std::vector<double>> rows;
        std::istringstream lines(text);
        for (std::string line; std::getline(lines, line);) {
            std::vector<double> row;
            for (std::istringstream cells(line); cells.good();) {
                std::string cell;
                std::getline(cells, cell, ',');
                row.push_back(cell == "null" ? std::nan("") : std::strtod(cell.c_str(), nullptr));
            }
            rows.push_back(std::move(row));
        }
        return rows;
    }
    static std::string csv_header(const std::vector<std::string>& names) {
        std::string header;
        for (const auto& c : names) header += (header.empty() ? "" : ",") + c;
        return header;
    }

    // The cycles from the first whole one at or after the start; with --append, the cycles
    // oscillation.csv has up to the start and the checkpoint's cycle in progress.
    void start_cycles(const lubdyn::io::CheckpointRecord& resumed) {
        const double start = sim_.strain(), period = oscillation_->period();
        cycle_.emplace(*oscillation_, 3, 3);
        cycle_start_ = period * std::max(0.0, std::ceil((start - tolerance_) / period));
        const std::string header = csv_header(cycle_columns());
        std::size_t count = 0;
        const bool kept = p_.append && std::filesystem::exists(out("oscillation.csv"));
        const std::string rows = kept ? rows_before(out("oscillation.csv"), header, start + tolerance_, count) : "";
        cycles_ = csv_numbers(rows);
        lubdyn::io::write_file(out("oscillation.csv"), header + '\n' + rows);
        cycles_csv_.open(out("oscillation.csv"), std::ios::app);
        if (!cycles_csv_) throw std::runtime_error(out("oscillation.csv").string() + ": cannot open for writing");
        const auto* stored = p_.append ? resumed.find_series("cycle") : nullptr;
        if (stored && stored->values.size() >= 2 && stored->values[1] != oscillation_->amplitude) {
            std::fprintf(stderr, "lubdyn-shear: note: the checkpoint's cycle in progress (amplitude %g) is not continued: this "
                         "run's amplitude is %g; its cycles start at strain %g\n", stored->values[1], oscillation_->amplitude,
                         cycle_start_);
        } else if (stored && stored->values.size() >= 2 && stored->values[0] <= start + tolerance_ &&
                   start - stored->values[0] < period) {
            cycle_start_ = stored->values[0];
            cycle_->restore(std::span<const double>(stored->values).subspan(2));
            // The checkpoint's state is its cycle's last sample already.
            if (!cycle_->empty() && std::abs(cycle_->last_strain() - (start - cycle_start_)) <= tolerance_) return;
        }
        record_cycle_sample();
    }

    // The state just measured (now_) as a sample of the cycle in progress; the sample at a
    // cycle's end closes it (a row of oscillation.csv, written with the output row) and opens
    // the next.
    void record_cycle_sample() {
        if (!cycle_) return;
        const double g = sim_.strain(), period = oscillation_->period();
        if (g < cycle_start_ - tolerance_) return;  // before the first whole cycle
        const std::vector<double> values = cycle_values(now_);
        if (g - cycle_start_ < period - tolerance_) {
            cycle_->add(g - cycle_start_ <= tolerance_ ? 0.0 : g - cycle_start_, values);  // the start's strain may be an ulp off
            return;
        }
        cycle_->add(period, values);
        const auto r = cycle_->result();
        const auto& total = r.shear[0];
        const double i1 = std::hypot(total[0], total[1]);
        cycles_.push_back({g, std::round(cycle_start_ / period), total[0], total[1], i1, std::atan2(total[1], total[0]),
                           std::hypot(total[2], total[3]) / i1, std::hypot(total[4], total[5]) / i1, r.shear[1][0],
                           r.shear[1][1], r.shear[2][0], r.shear[2][1], r.normal[0][0], r.normal[0][1], r.normal[0][2],
                           r.normal[1][0], r.normal[2][0], static_cast<double>(r.samples)});
        ++cycles_pending_;
        cycle_start_ += period;
        cycle_->clear();
        cycle_->add(0.0, values);
    }

    void write_cycles() {
        for (; cycles_pending_ > 0; --cycles_pending_) {
            const auto& row = cycles_[cycles_.size() - cycles_pending_];
            for (std::size_t k = 0; k < row.size(); ++k) cycles_csv_ << (k > 0 ? "," : "") << json_number(row[k]);
            cycles_csv_ << '\n';
        }
        cycles_csv_.flush();
        if (!cycles_csv_) throw std::runtime_error("oscillation.csv: write failed (" + std::string(std::strerror(errno)) + ")");
    }

    // summary.json's "oscillation": the cycles that start in the steady window, each column's
    // mean and its standard error over them.
    std::string oscillation_summary() const {
        if (!oscillation_) return "";
        const double period = oscillation_->period();
        std::vector<const std::vector<double>*> steady;
        for (const auto& c : cycles_) {
            if (c[0] - period >= steady_from_ - tolerance_) steady.push_back(&c);
        }
        std::ostringstream j;
        j << ",\n  \"oscillation\": {\"amplitude\": " << json_number(p_.oscillate) << ", \"cycles\": " << steady.size()
          << ", \"from_strain\": " << json_number(steady_from_)
          << ", \"units\": \"G in eta0 omega (G''/omega = eta', G'/omega = eta'' in eta0), loss_angle in rad, N1, N2, pressure "
             "in eta0 gamma0 omega\", \"error\": \"standard error over the cycles\", \"means\": {\n";
        const auto& names = cycle_columns();
        for (std::size_t q = 2; q + 1 < names.size(); ++q) {
            double sum = 0.0, sq = 0.0;
            for (const auto* c : steady) sum += (*c)[q];
            const double n = static_cast<double>(steady.size()), mean = n > 0 ? sum / n : std::nan("");
            for (const auto* c : steady) sq += ((*c)[q] - mean) * ((*c)[q] - mean);
            j << "    " << json_string(names[q]) << ": {\"mean\": " << json_number(mean)
              << ", \"error\": " << json_number(n > 1 ? std::sqrt(sq / (n - 1) / n) : std::nan("")) << "}"
              << (q + 2 < names.size() ? ",\n" : "\n");
        }
        j << "  }}";
        return j.str();
    }

    // --- flow protocols (--protocol) ---------------------------------------------------------
    // Whether the protocol's current segment is over (its strain or its time run; the last one
    // never is: it holds).
    bool segment_over() const {
        if (protocol_.segment + 1 >= p_.segments.size()) return false;
        const auto& g = p_.segments[protocol_.segment];
        if (g.time == 0.0) return sim_.strain() >= protocol_.from_strain + g.strain - tolerance_;
        const double end = protocol_.from_time + g.time;
        return sim_.time() >= end - 1e-12 * std::max(1.0, std::abs(end));
    }
    // The accumulated strain where the current segment ends on the next step's path: its strain,
    // or its time at the rate the step moves with (infinite for the last segment).
    double segment_end() const {
        if (protocol_.segment + 1 >= p_.segments.size()) return std::numeric_limits<double>::infinity();
        const auto& g = p_.segments[protocol_.segment];
        if (g.time == 0.0) return protocol_.from_strain + g.strain;
        return sim_.strain() + std::max(0.0, protocol_.from_time + g.time - sim_.time()) * sim_.solution().rate;
    }

    // summary.json's "protocol": per segment its flow, span and, over its second half, the
    // means of the rows' eta_r, shear stress and rate with blocking errors (rheology.csv as
    // written, the rows of runs it continues included).
    std::string protocol_summary() const {
        if (p_.segments.empty()) return "";
        std::ifstream in(out("rheology.csv"));
        std::string header;
        std::getline(in, header);
        const auto rows = csv_numbers(std::string(std::istreambuf_iterator<char>(in), {}));
        const auto names = row_names();
        auto column = [&](const char* name) { return std::find(names.begin(), names.end(), name) - names.begin(); };
        std::ostringstream j;
        j << ",\n  \"protocol\": {\"file\": " << json_string(p_.protocol)
          << ", \"error\": \"standard error by blocking over the rows of each segment's second half\", \"segments\": [\n";
        for (std::size_t k = 0; k < p_.segments.size(); ++k) {
            const auto& g = p_.segments[k];
            // The span the segment ran over (so far; none for one not reached).
            const bool reached = k <= protocol_.segment;
            const double from = !reached ? std::nan("") : k == 0 ? 0.0 : protocol_.ends[k - 1];
            const double to = !reached ? std::nan("") : k < protocol_.segment ? protocol_.ends[k] : sim_.strain();
            const double half = 0.5 * (from + to);
            j << "    {\"control\": " << json_string(g.stress ? "stress" : "rate") << ", \"value\": " << json_number(g.value)
              << ", " << json_string(g.time > 0.0 ? "time" : "strain") << ": " << json_number(g.time > 0.0 ? g.time : g.strain)
              << ", \"from_strain\": " << json_number(from) << ", \"to_strain\": " << json_number(to);
            for (const char* q : {"eta_r", "shear_stress", "rate"}) {
                std::vector<double> series;
                for (const auto& r : rows) {
                    if (r.size() == names.size() && r[0] > half + tolerance_ && r[0] <= to + tolerance_) series.push_back(r[column(q)]);
                }
                const auto m = lubdyn::blocking_mean(series);
                j << ", " << json_string(q) << ": {\"mean\": " << json_number(series.empty() ? std::nan("") : m.mean)
                  << ", \"error\": " << json_number(m.error) << ", \"rows\": " << series.size() << "}";
            }
            j << "}" << (k + 1 < p_.segments.size() ? ",\n" : "\n");
        }
        j << "  ]}";
        return j.str();
    }

    Params p_;
    double kt_;
    std::string contact_law_;
    Sim sim_;
    std::vector<lubdyn::io::ParameterRecord> parameters_;
    std::chrono::steady_clock::time_point wall_start_;
    lubdyn::PhaseTimes phases_before_;
    double target_ = 0.0, steady_from_ = 0.0, tolerance_ = 0.0, phi_ = 0.0, sample_ = 0.0;
    double sampled_at_ = 0.0;  // the strain of now_
    double next_output_ = 0.0;  // the next row is at next_output_ × every
    double reversed_at_ = std::nan("");  // the strain of the last reversal
    std::size_t n_ = 0, steps_before_ = 0, snapshot_ = 0;
    std::ofstream csv_;
    std::vector<double> now_;  // the state_values of the last sample
    std::vector<std::vector<double>> rows_;
    lubdyn::SteadyAverager avg_;
    lubdyn::AngularDistribution angular_;
    std::vector<lubdyn::PairNormalForce> pairs_now_;
    std::optional<lubdyn::io::GsdTrajectory> trajectory_;
    // Oscillatory shear: the cycle in progress, from accumulated strain cycle_start_, and the
    // finished cycles (oscillation.csv's rows; the last cycles_pending_ not yet written).
    std::optional<lubdyn::OscillatoryShear> oscillation_;
    std::optional<lubdyn::CycleHarmonics> cycle_;
    double cycle_start_ = 0.0;
    std::vector<std::vector<double>> cycles_;
    std::size_t cycles_pending_ = 0;
    ProtocolPosition protocol_;  // where the current state is in the protocol
    std::ofstream cycles_csv_;
    Progress progress_;
    // Stress control: steps at the held rate, all and in a row (a run of them stops the run).
    std::size_t held_steps_ = 0, held_in_a_row_ = 0;
    std::uint64_t state_id_ = 0;
    bool overlap_warned_ = false, finished_ = false, write_failed_ = false;
};

// The run's schedule: every strain that must lie on the output grid k × every does, to 1e-9 of
// every, and the flow's history is one the driver runs. `snapped_to_grid` then makes those
// strains the grid's own, so that the run's rounding (1e-12 of the strain) finds them.
inline void check_schedule(const Params& p) {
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
    // The grid's rounding (1e-12 of the strain) must stay far below its spacing.
    require_parameter(p.every >= 1e-9 * std::max(1.0, p.strain), "every", p.every,
                      ">= 1e-9 x the strain (" + json_number(p.strain) + "), so that rows and turning points are told apart");
    auto on_grid = [&](double g) { return std::abs(g / p.every - std::round(g / p.every)) < 1e-9; };
    for (double g : p.reverse_at) {
        require_parameter(std::isfinite(g) && g > 0.0 && on_grid(g), "reverse-at", g,
                          "> 0 and a multiple of --every (" + json_number(p.every) + ")");
    }
    require_parameter(std::isfinite(p.reverse_every) && p.reverse_every >= 0.0 && on_grid(p.reverse_every), "reverse-every",
                      p.reverse_every, "0 or a multiple of --every (" + json_number(p.every) + ")");
    if (!p.reverse_at.empty() || p.reverse_every > 0.0) {
        require_parameter(p.stress == 0.0, "stress", p.stress, "unset with --reverse-at or --reverse-every (rate control only)");
    }
    require_parameter(std::isfinite(p.oscillate) && p.oscillate >= 0.0 && on_grid(p.oscillate), "oscillate", p.oscillate,
                      "0 or a multiple of --every (" + json_number(p.every) + ")");
    if (p.oscillate > 0.0) {
        require_parameter(p.reverse_at.empty() && p.reverse_every == 0.0, "oscillate", p.oscillate,
                          "0 with --reverse-at or --reverse-every (the oscillation turns the flow itself)");
        require_parameter(p.stress == 0.0 && !has_force_scale(p), "oscillate", p.oscillate,
                          "0 with --stress, --repulsion or --critical-load: oscillation runs the rate-independent model, where "
                          "a state depends on the strain's path only");
    }
    require_parameter(p.cycles == 0 || p.oscillate > 0.0, "cycles", p.cycles, "0 without --oscillate");
    if (!p.segments.empty()) {
        require_parameter(has_force_scale(p), "protocol", p.protocol,
                          "a file with --repulsion or --critical-load (its rates and stresses are in the force scale's units)");
        require_parameter(!p.scale_stiffness, "scale-stiffness", "given", "off with --protocol (the stiffness stays in F0/a)");
        require_parameter(p.oscillate == 0.0 && p.reverse_at.empty() && p.reverse_every == 0.0, "protocol", p.protocol,
                          "a file without --oscillate, --reverse-at or --reverse-every");
    }
}

inline Params snapped_to_grid(Params p) {
    auto snap = [&](double& g) { g = std::round(g / p.every) * p.every; };
    snap(p.dump);
    snap(p.reverse_every);
    snap(p.oscillate);
    for (double& g : p.reverse_at) snap(g);
    for (auto& g : p.segments) {  // a boundary on the grid to 1e-9 of --every is a row's
        if (std::abs(g.strain / p.every - std::round(g.strain / p.every)) < 1e-9) snap(g.strain);
    }
    return p;  // --cycles' target follows from the snapped amplitude where the run starts
}

template <int D, class Model>
std::unique_ptr<Run> make_run_of(const Params& given) {
    using namespace lubdyn;
    check_schedule(given);
    const Params p = snapped_to_grid(given);
    require_parameter(p.threads >= 1, "threads", p.threads, ">= 1");
    require_parameter(p.jammed_after >= 1, "jammed-after", p.jammed_after, ">= 1 (steps)");
    const double kt = p.kt < 0.0 ? 0.5 * p.kn : p.kt;
    require_non_negative("repulsion", p.repulsion);
    require_non_negative("critical-load", p.critical_load);
    require_non_negative("rate", p.rate);
    require_non_negative("stress", p.stress);
    if (has_force_scale(p)) {
        require_parameter(p.rate > 0.0 || p.stress > 0.0 || !p.segments.empty(), "rate", p.rate,
                          "> 0, or --stress > 0 or --protocol, with --repulsion or --critical-load (the rate is a variable)");
    } else {
        require_parameter(p.rate == 0.0 && p.stress == 0.0, p.stress > 0.0 ? "stress" : "rate", std::max(p.rate, p.stress),
                          "unset without --repulsion or --critical-load (without a force scale the rheology does not "
                          "depend on the rate)");
        require_parameter(!p.scale_stiffness, "scale-stiffness", "given", "only with --repulsion or --critical-load");
    }
    if (p.critical_load > 0.0) require_parameter(p.mu > 0.0, "critical-load", p.critical_load, "0 with --mu 0 (no friction to switch)");
    // --scale-stiffness: k in units of 6πη₀aγ̇ (rate) or σ_xy a (stress), in F₀/a for the laws.
    const double stiffness_unit = p.scale_stiffness ? (p.stress > 0.0 ? p.stress : p.rate) : 1.0;
    const ShearFlow steady_flow = p.stress > 0.0 ? ShearFlow::imposed_stress(p.stress) : ShearFlow::imposed_rate(p.rate > 0.0 ? p.rate : 1.0);
    const ExponentialRepulsion repulsion{.amplitude = p.repulsion, .debye_length = p.debye};
    const Lubrication<Model> lub{.delta = p.delta, .max_gap = p.max_gap};
    const DriverStepControl control{.adaptive = {.d_max = p.dmax}, .fixed_dt = p.dt};
    const std::string source = !p.checkpoint.empty() ? p.checkpoint : (!p.config.empty() ? p.config : "generated");
    auto go = [&](auto contact, auto scheme, const char* name) -> std::unique_ptr<Run> {
        // Everything is validated here, before the output folder is touched.
        io::CheckpointRecord start = starting_point<D>(p);
        check_resume(p, start.parameters, run_parameters(p, kt, name));
        note_wrapped_positions(start.config, source);
        auto config = io::from_record<D>(std::move(start.config), source);
        if (const auto& c = start.clock) {
            config.box.restore_flow(start.accumulated_strain(), c->direction);
            config.box.restore_offset(c->offset);
        } else {
            // A configuration has no clock or direction: the flow goes forward, its clock from |γ_s|.
            config.box.restore_flow(std::abs(config.box.signed_strain()), 1);
        }
        // A protocol's flow at the start is that of the segment its clock is in.
        const ShearFlow flow =
            p.segments.empty() ? steady_flow : flow_of(p.segments[protocol_position(p.segments, start, config.box.strain()).segment]);
        const SimulationOptions options{.skin = p.skin, .flow = flow, .threads = p.threads};
        using Sim = decltype(Simulation(std::move(config), lub, contact, scheme, control, SelectedSolver(solver_options(p)),
                                        options, repulsion));
        return std::make_unique<Driver<Sim>>(p, kt, name, std::move(start), std::move(config), lub, contact, scheme, control,
                                             SelectedSolver(solver_options(p)), options, repulsion);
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
