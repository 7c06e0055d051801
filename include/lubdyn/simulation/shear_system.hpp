/// \file
/// \brief The system a scheme integrates: a state of the sheared suspension, and the one type
/// that owns the pair list, the velocity solver and the forces and answers "velocities and
/// forces of this state, with implicit step τ" (MODEL.md sections 2, 4, 6 and 9).
#pragma once

#include <lubdyn/contact/contact_history.hpp>
#include <lubdyn/contact/contact_law.hpp>
#include <lubdyn/contact/contact_stiffness.hpp>
#include <lubdyn/core/timing.hpp>
#include <lubdyn/forces/pair_force.hpp>
#include <lubdyn/init/particles.hpp>
#include <lubdyn/neighbors/pair_list.hpp>
#include <lubdyn/simulation/shear_flow.hpp>
#include <lubdyn/solver/velocity_solver.hpp>
#include <lubdyn/stress/stress.hpp>

#include <algorithm>
#include <array>
#include <numeric>
#include <string>
#include <vector>

namespace lubdyn {

/// \brief Parameters of a simulation that are not the physics.
struct SimulationOptions {
    double skin = 0.3;  ///< neighbour-list skin, units a
    ShearFlow flow{};   ///< the controlled quantity; by default rate 1, the rate-independent model
    /// Threads of the assembly's pass over the pairs (`VelocitySolver::set_assembly_threads`);
    /// the linear solver's threads are its own options.
    int threads = 1;
};

/// \brief What a step changes: the configuration (positions wrapped into the box, the box's
/// strain and Lees–Edwards offset) and the contact states. A scheme steps into a copy and the
/// simulation commits it when the step succeeds.
template <int D, class ContactState>
struct ShearState {
    Configuration<D> config;
    ContactHistory<ContactState> contacts;
};

/// \brief The velocities of a state, its rate and the particle forces they balance.
///
/// In section 1's units (strain for time, forces in 6πη₀a²γ̇, so that the laws' forces F in F₀
/// read F/γ̇; ShearFlow), V = U − U∞ (`dofs` per particle) solves
/// (R_FU + τ K_C/γ̇) V = R_FE:E∞ + (F_C(x) + F_P(x))/γ̇ − τ K_C U∞/γ̇, F_P the pair forces beside
/// the contacts: with τ = 0 the springs are explicit; with τ > 0 they are linearly implicit over
/// a step τ of strain (MODEL.md section 6), and `f_contact` holds the springs' force at the end
/// of that step, F_C(x) − τ K_C U, with F_P, which R_FU V_C balances. `springs` holds each
/// touching pair's spring part of it (the force on i), for the stress; empty with τ = 0, where
/// the law's force is used.
struct ShearSolution {
    Eigen::VectorXd v;
    Eigen::VectorXd f_contact;
    ContactHistory<ContactForce> springs;
    double tau = 0.0;       ///< the implicit step of the springs in strain, τ_t γ̇; 0: explicit
    double tau_time = 0.0;  ///< the same step in time, τ_t (units 1/γ̇ without a force scale)
    double rate = 1.0;      ///< γ̇ (units F₀/(6πη₀a²); 1 without a force scale)
    bool rate_held = false; ///< stress control: the rate is ShearFlow's held rate (σ_xy above the imposed stress)
    std::uint64_t assembly = 0;  ///< which assembly of the system's R_FU it was solved with
    /// V_H = R_FU⁻¹ (R_FE : E∞) where a measurement solved it with V (`ShearSystem::solve`);
    /// empty otherwise (`ShearSystem::velocity_hydro` solves it).
    Eigen::VectorXd v_hydro;
};

/// \brief Velocities to move with and contact sliding velocities, at one instant.
struct ShearMotion {
    std::vector<Vec3> velocity;                // full U = U∞ + V of each particle
    std::vector<std::pair<Pair, Vec3>> slide;  // touching pairs (sorted) and sliding velocity
    double max_speed = 0.0;                    // largest |U − U∞| and sliding speed

    const Vec3* slide_of(const Pair& p) const {
        auto it = std::lower_bound(slide.begin(), slide.end(), p.key(),
                                   [](const auto& e, std::uint64_t k) { return e.first.key() < k; });
        return it != slide.end() && it->first == p ? &it->second : nullptr;
    }
};

/// \brief A sheared suspension of spheres: lubrication model M, contact law C, linear solver S,
/// pair force P beside the contacts (none by default), under the flow control of its options.
///
/// It owns what is a function of a state but not part of it: the pair list (kept for the state
/// last attached or advanced; it covers the larger of the lubrication and the pair-force
/// ranges), the assembled and factorized R_FU, the forces and the flow control. Schemes ask it
/// to `solve` a state for its velocities with an implicit step τ, to turn a solution into a
/// `motion`, and to `advance` a state by a motion; they never touch its members. Units: lengths
/// a, strain for time, velocities aγ̇, forces 6πη₀a²γ̇; the laws' parameters in F₀ (ShearFlow).
template <int D, LubricationModel M, ContactLaw C, LinearSolver S = DefaultLinearSolver, PairForce P = NoPairForce>
class ShearSystem {
public:
    static constexpr int dim = D;
    static constexpr int dofs = Dim<D>::dofs;
    using Model = M;
    using ContactLawType = C;
    using ContactState = typename C::State;
    using State = ShearState<D, ContactState>;
    using Solution = ShearSolution;
    using Motion = ShearMotion;
    using Solver = VelocitySolver<D, M, S, TorqueFreeContactLaw<C>>;
    using PairForceType = P;

    ShearSystem(Lubrication<M> lubrication, C contact, S solver = S{}, SimulationOptions options = {}, P pair_force = {})
        : contact_(contact), pair_force_(pair_force), flow_(options.flow),
          pairs_({.max_gap = std::max(lubrication.range(), pair_force.range()), .skin = options.skin}),
          solver_(lubrication, std::move(solver)) {
        contact_.validate();
        pair_force_.validate();
        solver_.set_assembly_threads(options.threads);
    }

    /// \brief Wraps a configuration into its box, checks it and builds its pair list; every
    /// touching pair starts unstretched.
    /// \throws InvalidParameter for a non-finite position, a non-positive radius, a 2D particle
    /// off the plane or two coincident centres, naming them.
    State prepare(Configuration<D> config) {
        const auto& p = config.particles;
        require_parameter(p.position.size() == p.radius.size() && p.size() > 0, "particles", p.size(),
                          "at least one, with as many radii as positions");
        for (std::size_t k = 0; k < p.size(); ++k) {
            require_parameter(std::isfinite(p.radius[k]) && p.radius[k] > 0.0, "radius[" + std::to_string(k) + "]",
                              p.radius[k], "a finite value > 0");
            require_parameter(p.position[k].allFinite(), "position[" + std::to_string(k) + "]",
                              p.position[k].transpose(), "finite coordinates");
            if constexpr (D == 2) {
                require_parameter(p.position[k].z() == 0.0, "position[" + std::to_string(k) + "].z",
                                  p.position[k].z(), "0 in a 2D monolayer");
            }
        }
        for (auto& r : config.particles.position) r = config.box.wrap(r);
        State s{std::move(config), {}};
        attach(s);
        // Two centres at one point have no line of centres: no normal, no lubrication.
        for (const Pair& pr : pairs_.pairs()) {
            const double d = s.config.box.separation(s.config.particles.position[pr.i], s.config.particles.position[pr.j]).norm();
            require_parameter(d > 1e-9 * std::min(s.config.particles.radius[pr.i], s.config.particles.radius[pr.j]),
                              "positions of particles " + std::to_string(pr.i) + " and " + std::to_string(pr.j), d,
                              "distinct centres (distance > 1e-9 a)");
        }
        s.contacts = restored_contacts(s, {});
        return s;
    }

    /// \brief Rebuilds the pair list from a state's positions (the state a failed trial
    /// returns to, or one restored from a checkpoint).
    void attach(const State& s) {
        ScopedTimer t(neighbor_time_);
        pairs_.build(s.config.box, positions(s), radii(s));
        ++assemblies_;  // R_FU no longer belongs to the list
    }

    /// \brief The contact states of `s`'s touching pairs taken from `states`, a touching pair
    /// without one starting unstretched.
    /// \throws InvalidParameter for a state of a pair that is not touching.
    ContactHistory<ContactState> restored_contacts(const State& s, const ContactHistory<ContactState>& states) const {
        ContactHistory<ContactState> next;
        if constexpr (C::tracks_history) {
            std::size_t used = 0;
            for_each_touching(s, [&](std::size_t, const Pair& p, const PairGeometry&) {
                const ContactState* c = states.find(p);
                used += c != nullptr;
                next.push_back(p, c ? *c : ContactState{});
            });
            if (used != states.size()) {
                for (const auto& e : states.entries()) {
                    require_parameter(next.find(e.pair) != nullptr,
                                      "contact state of pair (" + std::to_string(e.pair.i) + ", " + std::to_string(e.pair.j) +
                                          ")",
                                      "given", "only for touching pairs");
                }
            }
        }
        return next;
    }

    /// \brief The velocities of state `s` (whose pair list is the system's) with the springs
    /// linearly implicit over a step of strain `tau` (0: explicit), planned at rate
    /// `planned_rate`: the step in time, τ/planned_rate, is the one solved for, so that under
    /// stress control the velocities stay linear in the rate (MODEL.md section 9). Under rate
    /// control pass the rate, or 1 with the step in time (a restart). Where the forces alone
    /// carry an imposed stress the rate is ShearFlow's held rate (`rate_held`).
    /// \throws NumericalError if R_FU (+ τ K_C) is not positive definite, V is not finite, or
    /// the stress split has no positive s_H.
    Solution solve(const State& s, double tau, double planned_rate) { return solve(s, tau, planned_rate, nullptr); }

    /// \brief The state's own solution (explicit springs) for `s`, whose scheme's solution is
    /// `scheme`: V_H is solved with V, as a column of the same solve; R_FU is not assembled
    /// again where `scheme`'s solve left it for `s`; and nothing the steps use changes (stress
    /// control's record of the rate, the solver of R_FU + τ K_C).
    /// \throws NumericalError as `solve`.
    Solution measure(const State& s, const Solution& scheme) { return solve(s, 0.0, scheme.rate, &scheme); }

    // `measured`: the scheme's solution of `s` when this is a measurement (`measure`).
    Solution solve(const State& s, double tau, double planned_rate, const Solution* measured) {
        const bool measurement = measured != nullptr;
        Solution sol;
        sol.tau_time = tau / planned_rate;
        const std::size_t n = s.config.particles.size();
        // The springs' forces in the state and the pair forces, units F₀ (γ̇ scales them).
        Eigen::VectorXd forces = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n * dofs));
        // The touching pairs and the pair forces are kept where the springs or the split visit
        // them again.
        const bool split = flow_.stress_controlled();
        Springs springs;
        springs.direction = s.config.box.direction();
        std::vector<PairForceOn> pair_forces;
        {
            ScopedTimer t(contact_time_);
            for_each_touching(s, [&](std::size_t k, const Pair& p, const PairGeometry& g) {
                const ContactState c = state_of(s, p);
                const ContactForce f = contact_.force(g, c);
                add_pair_force(forces, p, g, f);
                if (sol.tau_time > 0.0) springs.tauK.push_back(sol.tau_time * contact_stiffness_matrix(g, contact_.stiffness(g, c)));
                if (sol.tau_time > 0.0 || split) springs.touching.push_back({k, g, f});
            });
            for_each_pair_force(s, [&](const Pair& p, const PairGeometry& g, const Vec3& f) {
                add(forces, p.i, f, Vec3::Zero());
                add(forces, p.j, -f, Vec3::Zero());
                if (split) pair_forces.push_back({g, f});
            });
        }
        // Rate control: one right-hand side. Stress control: two, b_A = b_flow + u₀ b_forces at
        // u₀ = 1/planned_rate and b_forces, so that V = x_A + (u − u₀) x_F with u = 1/γ̇: the
        // forces' solution enters scaled by the change of 1/γ̇ over the step, and an iterative
        // solver solves it only as far as that needs (`forces_relaxation`). The assembly's pass
        // sums the pairs' stresslets at rest for the split.
        const double u0 = split ? 1.0 / planned_rate : 0.0;
        // R_FU and the stresslets at rest are the state's already where the scheme's solve of a
        // measured state left them.
        const bool assembled = measurement && !(sol.tau_time > 0.0) && measured->assembly == assemblies_;
        // The visit runs on the assembly's threads: each pair writes its own stresslet, summed
        // after the pass in the pairs' order.
        if (split && !assembled) pair_stresslets_.assign(pairs_.pairs().size(), 0.0);
        auto visit = [&](std::size_t k, const PairGeometry& g, const PairLubrication<M>& op) {
            if (split) pair_stresslets_[k] = strain_stresslet_xy(g, op);
        };
        if (sol.tau_time > 0.0) {
            assemble_implicit(s, springs, visit);
        } else if (assembled) {
            solver_.factorize(s.config.box, positions(s), radii(s), pairs_.pairs());
        } else {
            solver_.update(s.config.box, positions(s), radii(s), pairs_.pairs(), visit);
        }
        // A measurement solves V_H as a column of its own, after the others.
        const bool hydro_column = measurement && !(sol.tau_time > 0.0);
        const Eigen::Index hydro = split ? 2 : 1;
        Eigen::MatrixXd x(forces.size(), (split ? 2 : 1) + (hydro_column ? 1 : 0));
        {
            Eigen::VectorXd driven = split ? Eigen::VectorXd(u0 * forces) : Eigen::VectorXd(forces / flow_.imposed_rate());
            for (std::size_t c = 0; c < springs.tauK.size(); ++c) {
                const Touching& t = springs.touching[c];
                add_pair_vector(driven, pairs_.pairs()[t.k], -springs.tauK[c] * imposed_pair_velocity<D>(t.g, springs.direction));
            }
            x.col(0) = solver_.strain_force() + driven;
            if (split) x.col(1) = forces;
            if (hydro_column) x.col(hydro) = solver_.strain_force();
        }
        // A measurement's rate may differ from the steps' record of it: its forces' column is
        // solved to the tolerance.
        const std::array<double, 3> relaxation{1.0, split && !measurement ? forces_relaxation(x, u0) : 1.0, 1.0};
        if (sol.tau_time > 0.0) {
            solver_.solve_augmented(x, relaxation);
        } else {
            solver_.solve(x, relaxation);
        }
        if (split) x.col(0) -= u0 * x.col(1);  // the flow's motion, at 1/γ̇ = 0
        const ShearStressSplit stress =
            split ? shear_stress_split_of(s, x, springs, pair_forces, std::accumulate(pair_stresslets_.begin(), pair_stresslets_.end(), 0.0))
                  : ShearStressSplit{};
        sol.rate = flow_.rate(stress.s_H, stress.s_C);
        sol.rate_held = flow_.held(sol.rate, stress.s_H);
        sol.v = split ? Eigen::VectorXd(x.col(0) + x.col(1) / sol.rate) : Eigen::VectorXd(x.col(0));
        if (hydro_column) sol.v_hydro = x.col(hydro);
        if (split && !measurement) remember_inverse_rate(1.0 / sol.rate);
        sol.tau = sol.tau_time * sol.rate;
        sol.f_contact = forces / sol.rate;
        sol.springs = end_of_step_springs(springs, sol.v, 1.0 / sol.rate, sol.f_contact);
        sol.assembly = ++assemblies_;
        require_finite(s, sol.v, "velocities");
        if (sol.v_hydro.size() > 0) require_finite(s, sol.v_hydro, "velocities V_H");
        return sol;
    }

    /// \brief V_H = R_FU⁻¹ (R_FE : E∞), the motion the imposed flow drives, for a solution of
    /// `s` (V_C = V − V_H); R_FU is factorized now if the solve did not need it.
    /// \throws NumericalError if it is not finite.
    Eigen::VectorXd velocity_hydro(const State& s, const Solution& sol) const {
        if (sol.assembly != assemblies_) {  // R_FU is another state's
            solver_.update(s.config.box, positions(s), radii(s), pairs_.pairs());
        } else if (!solver_.factorized()) {
            solver_.factorize(s.config.box, positions(s), radii(s), pairs_.pairs());
        }
        Eigen::MatrixXd vh = solver_.strain_force();
        solver_.solve(vh);
        require_finite(s, vh.col(0), "velocities V_H");
        return vh.col(0);
    }

    /// \brief The full velocities U = U∞ + V of a solution and the sliding velocities of its
    /// contacts; only a tangential spring has a state that sliding moves, so only then are
    /// they computed, and only then do they count in the largest speed (MODEL.md section 6).
    Motion motion(const State& s, const Solution& sol) const {
        ScopedTimer t(contact_time_);
        Motion m;
        const std::size_t n = s.config.particles.size();
        m.velocity.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            const Vec3 u = translational_part<D>(sol.v, i);
            m.velocity[i] = s.config.box.affine_velocity(s.config.particles.position[i]) + u;
            m.max_speed = std::max(m.max_speed, u.norm());
        }
        if (contact_.has_tangential_spring()) {
            const Vec3 omega_flow = s.config.box.angular_velocity();
            for_each_touching(s, [&](std::size_t, const Pair& p, const PairGeometry& g) {
                const Vec3 du = translational_part<D>(sol.v, p.j) - translational_part<D>(sol.v, p.i) +
                                s.config.box.affine_velocity_difference(g.r);
                const Vec3 v = sliding_velocity(g, du, omega_flow + angular_part<D>(sol.v, p.i),
                                                omega_flow + angular_part<D>(sol.v, p.j));
                m.slide.emplace_back(p, v);
                m.max_speed = std::max(m.max_speed, v.norm());
            });
        }
        return m;
    }

    /// \brief Moves `s` by `m` over dt from its positions, advances the strain, and sets its
    /// contact states: those of `from` slid by m's (or, where m lacks a contact, `fallback`'s)
    /// sliding velocity × dt, evaluated at the new geometry; a new contact starts unstretched.
    void advance(State& s, const Motion& m, double dt, const ContactHistory<ContactState>& from,
                 const Motion* fallback = nullptr) {
        auto& x = s.config.particles.position;
        for (std::size_t i = 0; i < x.size(); ++i) x[i] += dt * m.velocity[i];
        s.config.box.advance_strain(dt);
        for (auto& r : x) r = s.config.box.wrap(r);
        {
            ScopedTimer t(neighbor_time_);
            if (pairs_.update(s.config.box, positions(s), radii(s))) ++assemblies_;
        }
        ScopedTimer t(contact_time_);
        s.contacts.clear();
        if constexpr (C::tracks_history) {
            for_each_touching(s, [&](std::size_t, const Pair& p, const PairGeometry& g) {
                const ContactState* old = from.find(p);
                if (!old) {
                    s.contacts.push_back(p, ContactState{});
                    return;
                }
                const Vec3* v = m.slide_of(p);
                if (!v && fallback) v = fallback->slide_of(p);
                s.contacts.push_back(p, contact_.next_state(g, *old, v ? Vec3(*v * dt) : Vec3(Vec3::Zero())));
            });
        }
    }

    /// \brief Calls `f(index, pair, geometry)` for every touching pair (ξ ≤ 0) of `s`; the
    /// index is the pair's in the pair list and in R_FU's pattern.
    template <class F>
    void for_each_touching(const State& s, F&& f) const {
        const auto pairs = pairs_.pairs();
        for (std::size_t k = 0; k < pairs.size(); ++k) {
            const PairGeometry g = pair_geometry(s.config.box, positions(s), radii(s), pairs[k]);
            if (g.in_contact()) f(k, pairs[k], g);
        }
    }

    /// \brief A touching pair's contact state (unstretched for a law without history).
    ContactState state_of(const State& s, const Pair& p) const {
        if constexpr (C::tracks_history) {
            if (const ContactState* c = s.contacts.find(p)) return *c;
        }
        return ContactState{};
    }

    /// \brief The spring force on i of a touching pair that a solution's velocities balance
    /// (units 6πη₀a²γ̇): the law's force in the pair's state, and with implicit springs its
    /// change over the step.
    ContactForce spring_force(const State& s, const Solution& sol, const Pair& p, const PairGeometry& g) const {
        if (const ContactForce* f = sol.springs.find(p)) return *f;
        return scaled(contact_.force(g, state_of(s, p)), 1.0 / sol.rate);
    }

    /// \brief The pair force beside the contacts on i of a pair, at a solution's rate (units
    /// 6πη₀a²γ̇).
    Vec3 pair_force(const Solution& sol, const PairGeometry& g) const {
        return -pair_force_.magnitude(g) / sol.rate * g.n;
    }

    std::span<const Pair> pairs() const { return pairs_.pairs(); }
    std::size_t neighbor_builds() const { return pairs_.builds(); }
    const Lubrication<M>& lubrication() const { return solver_.lubrication(); }
    const C& contact_law() const { return contact_; }
    const P& pair_force_law() const { return pair_force_; }
    const ShearFlow& flow() const { return flow_; }
    /// \brief Another controlled quantity from the next solve on (a protocol's next segment);
    /// stress control's record of the rate's changes starts again.
    void set_flow(const ShearFlow& flow) {
        flow_ = flow;
        inverse_rate_ = 0.0;
        rate_changes_ = 0;
    }
    const Solver& velocity_solver() const { return solver_; }
    /// \brief Where the solves so far spent their time.
    PhaseTimes times() const {
        PhaseTimes t = solver_.times();
        t.neighbors = neighbor_time_;
        t.contacts = contact_time_;
        return t;
    }

private:
    static std::span<const Vec3> positions(const State& s) { return s.config.particles.position; }
    static std::span<const double> radii(const State& s) { return s.config.particles.radius; }

    void require_finite(const State& s, const Eigen::VectorXd& v, const char* what) const {
        if (!v.allFinite()) {
            throw NumericalError(std::string(what) + " are not finite at strain " + std::to_string(s.config.box.strain()));
        }
    }

    // A touching pair of a solve: its index in the pair list and R_FU's pattern, its geometry
    // and the law's force in its state (units F₀).
    struct Touching {
        std::size_t k;
        PairGeometry g;
        ContactForce f;
    };
    // The touching pairs of a solve, where it keeps them, and with linearly implicit springs
    // each one's τ_t K_C (tauK[c] is touching[c]'s; empty with explicit springs).
    struct Springs {
        std::vector<Touching> touching;
        std::vector<PairMatrix> tauK;
        int direction = 1;  // the flow's, for the imposed motion the springs resist
    };
    // A pair force beside the contacts: the pair's geometry and the force on i (units F₀).
    struct PairForceOn {
        PairGeometry g;
        Vec3 f;
    };

    // Calls `f(pair, force on i)` for every pair the pair force acts on (units F₀).
    template <class F>
    void for_each_pair_force(const State& s, F&& f) const {
        if constexpr (P::present) {
            if (!(pair_force_.range() > 0.0)) return;
            for (const Pair& p : pairs_.pairs()) {
                const PairGeometry g = pair_geometry(s.config.box, positions(s), radii(s), p);
                if (const double m = pair_force_.magnitude(g); m != 0.0) f(p, g, Vec3(-m * g.n));
            }
        }
    }

    // R_FU + τ_t K_C: the springs' stiffness joins R_FU's blocks (MODEL.md section 6); R_FU's
    // own factorization waits for the split.
    template <class Visit>
    void assemble_implicit(const State& s, const Springs& springs, Visit&& visit) {
        const auto pairs = pairs_.pairs();
        solver_.assemble(s.config.box, positions(s), radii(s), pairs, visit);
        solver_.update_augmented(s.config.box, positions(s), radii(s), pairs, [&](ResistanceMatrix<D>& A) {
            for (std::size_t c = 0; c < springs.tauK.size(); ++c) {
                const std::size_t k = springs.touching[c].k;
                const PairMatrix& tauK = springs.tauK[c];
                A.add_diagonal(pairs[k].i, restrict_block<D>(tauK.template topLeftCorner<6, 6>()));
                A.add_diagonal(pairs[k].j, restrict_block<D>(tauK.template bottomRightCorner<6, 6>()));
                A.add_pair(k, restrict_block<D>(tauK.template topRightCorner<6, 6>()));
            }
        });
    }

    // Implicit spring c's force on i at the end of the step for velocities v, its law's force
    // scaled by `scale` (1/γ̇): φF − τ_t K_C U; `df` receives −τ_t K_C U on both particles.
    ContactForce end_of_step_force(const Springs& springs, std::size_t c, const Eigen::VectorXd& v, double scale,
                                   PairVector& df) const {
        const Touching& t = springs.touching[c];
        const Pair& p = pairs_.pairs()[t.k];
        df = -springs.tauK[c] * (imposed_pair_velocity<D>(t.g, springs.direction) + pair_velocity_relative_to_flow<D>(v, p.i, p.j));
        const Vec3 dfn = df.head<3>().dot(t.g.n) * t.g.n;
        const ContactForce f = scaled(t.f, scale);
        return {f.normal + dfn, f.tangential + df.head<3>() - dfn};
    }

    // The implicit springs' forces at the end of the step (`end_of_step_force`), their
    // generalized forces added to `total`.
    ContactHistory<ContactForce> end_of_step_springs(const Springs& springs, const Eigen::VectorXd& v, double scale,
                                                     Eigen::VectorXd& total) const {
        ScopedTimer t(contact_time_);
        ContactHistory<ContactForce> out;
        PairVector df;
        for (std::size_t c = 0; c < springs.tauK.size(); ++c) {
            const ContactForce f = end_of_step_force(springs, c, v, scale, df);
            const Pair& p = pairs_.pairs()[springs.touching[c].k];
            add_pair_vector(total, p, df);
            out.push_back(p, f);
        }
        return out;
    }

    // Stress control: the shear stress of the solution is affine in 1/γ̇, s_H + s_C/γ̇ (units
    // η₀γ̇), with the flow's solution x.col(0) and the forces' x.col(1): the non-contacting
    // pairs' stresslets through R_FE : E∞ and the assembly's `strain_stresslet`, the contacts
    // and pair forces the solve kept (`shear_stress_split`); ShearFlow takes from it the rate
    // that carries the imposed stress. With implicit springs a spring's end-of-step force is
    // affine in 1/γ̇ as well: its flow part is its value at 1/γ̇ = 0.
    ShearStressSplit shear_stress_split_of(const State& s, const Eigen::MatrixXd& x, const Springs& springs,
                                           const std::vector<PairForceOn>& pair_forces, double strain_stresslet) const {
        const Eigen::VectorXd v_flow = x.col(0), v_forces = x.col(1), v_unit = v_flow + v_forces;
        const auto pairs = pairs_.pairs();
        auto contacts = [&](auto&& visit) {
            PairVector df;
            for (std::size_t c = 0; c < springs.touching.size(); ++c) {
                const Touching& t = springs.touching[c];
                if (springs.tauK.empty()) {
                    visit(pairs[t.k], t.g, ContactForce{}, t.f);
                    continue;
                }
                const ContactForce flow = end_of_step_force(springs, c, v_flow, 0.0, df);
                const ContactForce unit = end_of_step_force(springs, c, v_unit, 1.0, df);
                visit(pairs[t.k], t.g, flow, ContactForce{unit.normal - flow.normal, unit.tangential - flow.tangential});
            }
        };
        auto forces = [&](auto&& visit) {
            for (const PairForceOn& p : pair_forces) visit(p.g, p.f);
        };
        return shear_stress_split(solver_.lubrication(), s.config.box, solver_.strain_force(), strain_stresslet, v_flow,
                                  v_forces, contacts, forces);
    }

    // Stress control: how far the forces' column b.col(1) may be relaxed. Its residual enters
    // V's scaled by |u − u₀|, expected below |u_last − u₀| + max |Δu| (the last solve's 1/γ̇
    // and the largest change between the last solves), so with `relaxation_margin` to spare V
    // keeps the solver's tolerance relative to ‖b_A‖; at most `max_relaxation`, none before
    // the changes are known.
    double forces_relaxation(const Eigen::MatrixXd& b, double u0) const {
        if (rate_changes_ < inverse_rate_changes_.size()) return 1.0;
        const double change = relaxation_margin * (std::abs(inverse_rate_ - u0) +
                                                   *std::max_element(inverse_rate_changes_.begin(), inverse_rate_changes_.end()));
        const double forces = change * b.col(1).norm();
        return forces > 0.0 ? std::clamp(b.col(0).norm() / forces, 1.0, max_relaxation) : 1.0;
    }

    void remember_inverse_rate(double u) {
        if (inverse_rate_ > 0.0) inverse_rate_changes_[rate_changes_++ % inverse_rate_changes_.size()] = std::abs(u - inverse_rate_);
        inverse_rate_ = u;
    }

    static ContactForce scaled(const ContactForce& f, double scale) { return {scale * f.normal, scale * f.tangential}; }

    // A contact force on i (and its reaction on j) with its torques about both centres.
    static void add_pair_force(Eigen::VectorXd& f, const Pair& p, const PairGeometry& g, const ContactForce& c) {
        const Vec3 fi = c.total();
        add(f, p.i, fi, (g.ai * g.n).cross(c.tangential));
        add(f, p.j, -fi, (-g.aj * g.n).cross(-c.tangential));
    }

    // Adds a pair's generalized forces (F_i, T_i, F_j, T_j) to a dofs-per-particle vector.
    static void add_pair_vector(Eigen::VectorXd& f, const Pair& p, const PairVector& ft) {
        add(f, p.i, ft.head<3>(), ft.segment<3>(3));
        add(f, p.j, ft.segment<3>(6), ft.tail<3>());
    }

    static void add(Eigen::VectorXd& f, std::size_t i, const Vec3& force, const Vec3& torque) {
        for (int c = 0; c < dofs; ++c) {
            const int k = dof_component<D>(c);
            f[static_cast<Eigen::Index>(i * dofs + c)] += k < 3 ? force[k] : torque[k - 3];
        }
    }

    C contact_;
    P pair_force_;
    ShearFlow flow_;
    PairList<D> pairs_;
    mutable Solver solver_;  // the split V_H solves on demand
    std::uint64_t assemblies_ = 0;  // counts pair-list rebuilds and solves, so a solution knows its R_FU
    std::vector<double> pair_stresslets_;  // stress control: each pair's strain stresslet of the last assembly
    // Stress control: 1/γ̇ of the last solve (0: none yet) and its last changes between solves,
    // for `forces_relaxation` only: a direct solver's V does not depend on them.
    double inverse_rate_ = 0.0;
    std::array<double, 8> inverse_rate_changes_{};
    std::size_t rate_changes_ = 0;  // changes recorded so far
    static constexpr double relaxation_margin = 4.0, max_relaxation = 1e4;
    mutable double neighbor_time_ = 0.0, contact_time_ = 0.0;
};

}  // namespace lubdyn
