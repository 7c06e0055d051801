/// \file
/// \brief A rate-controlled simple-shear simulation composed from its modules at compile
/// time: box, pair list, lubrication model, contact law, solver, scheme and step control.
#pragma once

#include <lubdyn/contact/contact_history.hpp>
#include <lubdyn/contact/contact_law.hpp>
#include <lubdyn/init/particles.hpp>
#include <lubdyn/integrate/step_control.hpp>
#include <lubdyn/neighbors/pair_list.hpp>
#include <lubdyn/solver/velocity_solver.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace lubdyn {

/// \brief Parameters of a simulation that are not the physics.
struct SimulationOptions {
    double skin = 0.3;  ///< neighbour-list skin, units a
};

/// \brief Where a simulation stands in time, for restarts: its time (units 1/γ̇), the steps
/// taken, the last step's Δt, and the step h its velocities are solved for.
struct RunClock {
    double time = 0.0;
    std::size_t steps = 0;
    double last_dt = 0.0;
    double solved_dt = 0.0;
};

/// \brief Inertialess particle dynamics under simple shear (MODEL.md sections 2, 4 and 6).
///
/// The state is always consistent: positions, contact states, spring forces and the
/// velocities solved for them belong to the same instant. The velocity relative to the
/// imposed flow is split by what drives it, V = V_H + V_C, with V_H = R_FU⁻¹ (R_FE : E∞) and
/// V_C = R_FU⁻¹ F_C (MODEL.md section 7). A step needs V only, which it solves for in one
/// system: R_FU V = R_FE:E∞ + F_C with explicit springs, where F_C is the springs' force, and
/// (R_FU + h K_C) V = R_FE:E∞ + F_C − h K_C U∞ with linearly implicit springs (MODEL.md section
/// 6), where F_C is the springs' force at the end of the step, F_C(x) − h K_C U, which R_FU V_C
/// balances. The split is solved for when asked (`velocity_hydro`, `velocity_contact`: the
/// stress asks, on the steps it is written), so the other steps solve one right-hand side, and
/// with implicit springs do not factorize R_FU at all. A step takes Δt from the step
/// control (and the scheme), moves the particles and the Lees–Edwards offset, commits the
/// contact states, then solves at the new positions. Observers (any callables taking the
/// simulation) run after each step; the simulation itself does no I/O.
///
/// Units: lengths a, time 1/γ̇ (so time and strain coincide), velocities aγ̇, forces
/// F₀ = 6πη₀a²γ̇. Velocity vectors have `dofs` entries per particle: (U, Ω) − (U∞, Ω∞) in 3D,
/// (U_x, U_y, Ω_z − Ω∞_z) − U∞ in 2D.
template <int D, LubricationModel M, ContactLaw C, IntegrationScheme Scheme, StepControl Control,
          LinearSolver S = DefaultLinearSolver>
class Simulation {
public:
    static constexpr int dim = D;
    static constexpr int dofs = Dim<D>::dofs;
    using Model = M;
    using ContactLawType = C;
    using ContactState = typename C::State;

    /// \throws InvalidParameter for a bad parameter or particle (non-finite position,
    /// non-positive radius), naming it.
    Simulation(Configuration<D> config, Lubrication<M> lubrication, C contact, Scheme scheme, Control control,
               S solver = S{}, SimulationOptions options = {})
        : config_(std::move(config)), contact_(contact), scheme_(scheme), control_(control),
          pairs_({.max_gap = lubrication.range(), .skin = options.skin}),
          solver_(lubrication, std::move(solver)) {
        contact_.validate();
        if constexpr (requires(const Scheme& sc) { sc.validate(); }) scheme_.validate();
        control_.validate();
        solved_dt_ = control_.time_step(0.0);  // the longest step the control allows
        const auto& p = config_.particles;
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
        for (auto& r : config_.particles.position) r = config_.box.wrap(r);
        pairs_.build(config_.box, positions(), radii());
        // Two centres at one point have no line of centres: no normal, no lubrication.
        for (const Pair& pr : pairs_.pairs()) {
            const double d = config_.box.separation(positions()[pr.i], positions()[pr.j]).norm();
            require_parameter(d > 1e-9 * std::min(radii()[pr.i], radii()[pr.j]),
                              "positions of particles " + std::to_string(pr.i) + " and " + std::to_string(pr.j),
                              d, "distinct centres (distance > 1e-9 a)");
        }
        if constexpr (C::tracks_history) {
            for_each_touching([&](const Pair& pr, const PairGeometry&) { history_.push_back(pr, ContactState{}); });
        }
        solve();
    }

    // --- the state -------------------------------------------------------------------------
    const Configuration<D>& configuration() const { return config_; }
    const LeesEdwardsBox<D>& box() const { return config_.box; }
    std::span<const Vec3> positions() const { return config_.particles.position; }
    std::span<const double> radii() const { return config_.particles.radius; }
    /// \brief Pairs in the neighbour list (within lubrication range plus skin).
    std::span<const Pair> pairs() const { return pairs_.pairs(); }
    /// \brief Contact states (empty for a law without history).
    const ContactHistory<ContactState>& contact_history() const { return history_; }
    /// \brief V_H = R_FU⁻¹ (R_FE : E∞), the motion driven by the imposed flow; solved for at
    /// the first call after a step.
    /// \throws NumericalError if it is not finite.
    const Eigen::VectorXd& velocity_hydro() const {
        split_velocity();
        return v_hydro_;
    }
    /// \brief V_C = V − V_H = R_FU⁻¹ F_C, the motion driven by the contact springs.
    const Eigen::VectorXd& velocity_contact() const {
        split_velocity();
        return v_contact_;
    }
    /// \brief V = U − U∞ = V_H + V_C.
    const Eigen::VectorXd& velocity() const { return v_; }
    /// \brief Spring forces and torques F_C on each particle that the velocities balance,
    /// R_FU V_C = F_C (dofs per particle, units F₀): with implicit springs, at the end of the step.
    const Eigen::VectorXd& contact_force() const { return f_contact_; }
    /// \brief The step h the current velocities were solved for (linearly implicit springs),
    /// the step planned from the previous state (units 1/γ̇).
    double solved_dt() const { return solved_dt_; }

    double strain() const { return config_.box.strain(); }
    double time() const { return time_; }
    std::size_t steps() const { return steps_; }
    /// \brief The last step's Δt (0 before the first step).
    double last_dt() const { return last_dt_; }
    /// \brief Pair-list rebuilds so far.
    std::size_t neighbor_builds() const { return pairs_.builds(); }
    /// \brief Where the steps so far spent their time (solver phases from the velocity solver).
    PhaseTimes times() const {
        PhaseTimes t = solver_.times();
        t.neighbors = neighbor_time_;
        t.contacts = contact_time_;
        return t;
    }

    const Lubrication<M>& lubrication() const { return solver_.lubrication(); }
    const C& contact_law() const { return contact_; }
    const Control& step_control() const { return control_; }
    const VelocitySolver<D, M, S, TorqueFreeContactLaw<C>>& velocity_solver() const { return solver_; }

    /// \brief Calls `f(pair, geometry, state)` for every touching pair (ξ ≤ 0).
    template <class F>
    void for_each_contact(F&& f) const {
        for_each_touching([&](const Pair& p, const PairGeometry& g) { f(p, g, state_of(p)); });
    }

    /// \brief The contact's force on i for a state (spring only; the dashpot is the lubrication).
    ContactForce contact_force(const PairGeometry& g, const ContactState& s) const { return contact_.force(g, s); }

    /// \brief The spring force on i of a touching pair that the current velocities balance:
    /// the law's force in the pair's state, and with linearly implicit springs its change over
    /// the step, −h K_C U (the force at the end of the step, to first order).
    ContactForce spring_force(const Pair& p, const PairGeometry& g) const {
        if constexpr (Scheme::implicit_contacts) {
            if (const ContactForce* f = end_of_step_forces_.find(p)) return *f;  // from the solve
        }
        return contact_.force(g, state_of(p));
    }

    /// \brief Number of touching pairs.
    std::size_t contact_count() const {
        std::size_t n = 0;
        for_each_touching([&](const Pair&, const PairGeometry&) { ++n; });
        return n;
    }

    /// \brief Largest overlap −h over touching pairs (units a), 0 without contacts.
    double max_overlap() const {
        double worst = 0.0;
        for_each_touching([&](const Pair&, const PairGeometry& g) { worst = std::max(worst, -g.gap); });
        return worst;
    }

    /// \brief The largest non-affine particle speed and contact sliding speed, which set Δt.
    double max_speed() const { return current_motion().max_speed; }

    /// \brief Replaces the contact states, for a restart from a checkpoint: each touching pair
    /// takes its state from `states` or starts unstretched, and the velocities are solved again.
    /// \throws InvalidParameter for a state of a pair that is not touching.
    void restore_contact_states(const ContactHistory<ContactState>& states)
        requires(C::tracks_history)
    {
        ContactHistory<ContactState> next;
        std::size_t used = 0;
        for_each_touching([&](const Pair& p, const PairGeometry&) {
            const ContactState* s = states.find(p);
            used += s != nullptr;
            next.push_back(p, s ? *s : ContactState{});
        });
        if (used != states.size()) {
            for (const auto& e : states.entries()) {
                require_parameter(next.find(e.pair) != nullptr,
                                  "contact state of pair (" + std::to_string(e.pair.i) + ", " + std::to_string(e.pair.j) + ")",
                                  "given", "only for touching pairs");
            }
        }
        history_ = std::move(next);
        solve();
    }

    /// \brief The clock, to store with a checkpoint.
    RunClock clock() const { return {time_, steps_, last_dt_, solved_dt_}; }

    /// \brief Sets the clock of a restart and solves the velocities again (for linearly
    /// implicit springs they depend on h).
    /// \throws InvalidParameter for a negative or non-finite time or Δt, or h ≤ 0.
    void restore_clock(const RunClock& c) {
        require_parameter(std::isfinite(c.time) && c.time >= 0.0, "time", c.time, "finite and >= 0");
        require_parameter(std::isfinite(c.last_dt) && c.last_dt >= 0.0, "last_dt", c.last_dt, "finite and >= 0");
        require_parameter(std::isfinite(c.solved_dt) && c.solved_dt > 0.0, "solved_dt", c.solved_dt, "finite and > 0");
        time_ = c.time;
        steps_ = c.steps;
        last_dt_ = c.last_dt;
        solved_dt_ = c.solved_dt;
        solve();
    }

    /// \brief Rebuilds the pair list from the current positions and solves again. The state
    /// after it depends only on what a checkpoint stores, so a run that calls this where it
    /// writes a checkpoint and a run resumed from that checkpoint continue alike, bit for bit
    /// with a direct solver.
    void rebuild_neighbors() {
        {
            ScopedTimer t(neighbor_time_);
            pairs_.build(config_.box, positions(), radii());
        }
        solve();
    }

    // --- stepping --------------------------------------------------------------------------
    /// \brief One step of at most `max_dt`; returns Δt.
    /// \throws NumericalError if the velocities stop being finite.
    double step(double max_dt = std::numeric_limits<double>::infinity()) {
        const Motion start = current_motion();
        const StepPlan plan = scheme_.plan(control_.time_step(start.max_speed), solved_dt_);
        const double dt = std::min(plan.dt, max_dt);
        if (!(dt > 0.0) || !std::isfinite(dt)) {
            throw NumericalError("time step is not a positive finite number (dt = " + std::to_string(dt) + ")");
        }
        // A failed step leaves the state as it was before the step.
        const Configuration<D> start_config = config_;
        const ContactHistory<ContactState> start_history = history_;
        const Eigen::VectorXd start_v = v_, start_vh = v_hydro_, start_vc = v_contact_, start_fc = f_contact_;
        const bool start_split = split_;
        const double start_solved_dt = solved_dt_;
        const ContactHistory<ContactForce> start_end_of_step_forces = end_of_step_forces_;
        try {
            if constexpr (Scheme::stages == 2) {
                advance(start, 0.5 * dt, start_history);
                solve();
                Motion mid = current_motion();
                // Move from x₀ with the mid-point velocities; the affine part is u∞ at the
                // unwrapped mid-point, u∞(x₀) + (y½ − y₀) e_x.
                for (std::size_t k = 0; k < mid.velocity.size(); ++k) {
                    const Vec3 v_mid = mid.velocity[k] - config_.box.affine_velocity(config_.particles.position[k]);
                    mid.velocity[k] = config_.box.affine_velocity(start_config.particles.position[k]) +
                                      Vec3(0.5 * dt * start.velocity[k].y(), 0.0, 0.0) + v_mid;
                }
                config_ = start_config;
                advance(mid, dt, start_history, &start);
            } else {
                advance(start, dt, start_history);
            }
            solved_dt_ = plan.next_solved_dt;
            solve();
        } catch (...) {
            config_ = start_config;
            history_ = start_history;
            solved_dt_ = start_solved_dt;
            end_of_step_forces_ = start_end_of_step_forces;
            v_ = start_v;
            v_hydro_ = start_vh;
            v_contact_ = start_vc;
            split_ = start_split;
            f_contact_ = start_fc;
            pairs_.build(config_.box, positions(), radii());
            throw;
        }
        time_ += dt;
        last_dt_ = dt;
        ++steps_;
        return dt;
    }

    /// \brief Steps until the strain reaches `target` exactly (the last step is shortened),
    /// calling every observer with the simulation after each step.
    template <class... Observers>
    void run_to_strain(double target, Observers&&... observers) {
        require_parameter(std::isfinite(target) && target >= strain(), "target strain", target,
                          "finite and not below the current strain");
        const double tolerance = 1e-12 * std::max(1.0, std::abs(target));
        while (target - strain() > tolerance) {
            step(target - strain());
            (observers(*this), ...);
        }
    }

private:
    // Velocities to move with and contact sliding velocities, at one instant.
    struct Motion {
        std::vector<Vec3> velocity;               // full U = U∞ + V of each particle
        std::vector<std::pair<Pair, Vec3>> slide; // touching pairs (sorted) and sliding velocity
        double max_speed = 0.0;

        const Vec3* slide_of(const Pair& p) const {
            auto it = std::lower_bound(slide.begin(), slide.end(), p.key(),
                                       [](const auto& e, std::uint64_t k) { return e.first.key() < k; });
            return it != slide.end() && it->first == p ? &it->second : nullptr;
        }
    };

    template <class F>
    void for_each_touching(F&& f) const {
        for_each_touching_indexed([&](std::size_t, const Pair& p, const PairGeometry& g) { f(p, g); });
    }

    // Also passes the pair's index in the pair list (and so in R_FU's pattern).
    template <class F>
    void for_each_touching_indexed(F&& f) const {
        const auto pairs = pairs_.pairs();
        for (std::size_t k = 0; k < pairs.size(); ++k) {
            const PairGeometry g = pair_geometry(config_.box, positions(), radii(), pairs[k]);
            if (g.in_contact()) f(k, pairs[k], g);
        }
    }

    ContactState state_of(const Pair& p) const {
        if constexpr (C::tracks_history) {
            if (const ContactState* s = history_.find(p)) return *s;
        }
        return ContactState{};
    }

    Motion current_motion() const {
        ScopedTimer t(contact_time_);
        Motion m;
        const Eigen::VectorXd& v = v_;
        const std::size_t n = config_.particles.size();
        m.velocity.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            const Vec3 u = translational_part<D>(v, i);
            m.velocity[i] = config_.box.affine_velocity(config_.particles.position[i]) + u;
            m.max_speed = std::max(m.max_speed, u.norm());
        }
        // Only a tangential spring has a state that sliding moves, so only it needs the sliding
        // velocities, and only then do they count in Δt (MODEL.md section 6).
        if (contact_.has_tangential_spring()) {
            const Vec3 omega_flow = shear_angular_velocity();
            for_each_touching([&](const Pair& p, const PairGeometry& g) {
                const Vec3 du = translational_part<D>(v, p.j) - translational_part<D>(v, p.i) +
                                LeesEdwardsBox<D>::affine_velocity_difference(g.r);
                const Vec3 s = sliding_velocity(g, du, omega_flow + angular_part<D>(v, p.i), omega_flow + angular_part<D>(v, p.j));
                m.slide.emplace_back(p, s);
                m.max_speed = std::max(m.max_speed, s.norm());
            });
        }
        return m;
    }

    // Moves by `m` over dt from the current positions, then commits contact states that
    // start from `from` and slide by m's (or, where m lacks a contact, `fallback`'s) sliding
    // velocity × dt, evaluated at the new geometry.
    void advance(const Motion& m, double dt, const ContactHistory<ContactState>& from, const Motion* fallback = nullptr) {
        auto& x = config_.particles.position;
        for (std::size_t i = 0; i < x.size(); ++i) x[i] += dt * m.velocity[i];
        config_.box.advance_strain(dt);
        for (auto& r : x) r = config_.box.wrap(r);
        {
            ScopedTimer t(neighbor_time_);
            pairs_.update(config_.box, positions(), radii());
        }
        ScopedTimer t(contact_time_);
        if constexpr (C::tracks_history) {
            ContactHistory<ContactState> next;
            for_each_touching([&](const Pair& p, const PairGeometry& g) {
                const ContactState* old = from.find(p);
                if (!old) {
                    next.push_back(p, ContactState{});  // a new contact starts unstretched
                    return;
                }
                const Vec3* s = m.slide_of(p);
                if (!s && fallback) s = fallback->slide_of(p);
                next.push_back(p, contact_.next_state(g, *old, s ? Vec3(*s * dt) : Vec3(Vec3::Zero())));
            });
            history_ = std::move(next);
        }
    }

    // Spring forces at the current state, then V_H and V_C.
    void solve() {
        const std::size_t n = config_.particles.size();
        {
            ScopedTimer t(contact_time_);
            f_contact_.setZero(static_cast<Eigen::Index>(n * dofs));
            for_each_contact([&](const Pair& p, const PairGeometry& g, const ContactState& s) {
                const ContactForce f = contact_.force(g, s);
                const Vec3 fi = f.total();
                const Vec3 ti = (g.ai * g.n).cross(f.tangential);
                const Vec3 tj = (-g.aj * g.n).cross(-f.tangential);
                add(f_contact_, p.i, fi, ti);
                add(f_contact_, p.j, -fi, tj);
            });
        }
        split_ = false;
        if constexpr (Scheme::implicit_contacts) {
            solver_.assemble(config_.box, positions(), radii(), pairs_.pairs());  // R_FU waits for the split
            solve_implicit();
        } else {
            solver_.update(config_.box, positions(), radii(), pairs_.pairs());
            Eigen::MatrixXd rhs = solver_.strain_force() + f_contact_;
            solver_.solve(rhs);
            v_ = rhs.col(0);
        }
        require_finite(v_, "velocities");
    }

    // V_H from R_FU (factorized now if the step did not need it), and V_C = V − V_H.
    void split_velocity() const {
        if (split_) return;
        if (!solver_.factorized()) solver_.factorize(config_.box, positions(), radii(), pairs_.pairs());
        Eigen::MatrixXd vh = solver_.strain_force();
        solver_.solve(vh);
        require_finite(vh.col(0), "velocities V_H");
        v_hydro_ = vh.col(0);
        v_contact_ = v_ - v_hydro_;
        split_ = true;
    }

    void require_finite(const Eigen::VectorXd& v, const char* what) const {
        if (!v.allFinite()) {
            throw NumericalError(std::string(what) + " are not finite at strain " + std::to_string(strain()) + " after " +
                                 std::to_string(steps_) + " steps");
        }
    }

    // Linearly implicit springs over the step h = solved_dt_: V from R_FU + h K_C, and F_C
    // becomes the spring force at the end of the step, F_C(x) − h K_C U, so that R_FU V_C = F_C
    // with V_C = V − V_H (the implicit term is a contact force). Each pair's part of it is kept
    // for the stress.
    void solve_implicit() {
        struct Spring {
            std::size_t k;  // index in the pair list and R_FU's pattern
            PairGeometry g;
            ContactForce f;  // the law's force in the pair's state
            PairMatrix hK;
        };
        std::vector<Spring> springs;
        Eigen::VectorXd rhs_contact = f_contact_;  // F_C − h K_C U∞
        {
            ScopedTimer t(contact_time_);
            for_each_touching_indexed([&](std::size_t k, const Pair& p, const PairGeometry& g) {
                const ContactState s = state_of(p);
                const PairMatrix hK = solved_dt_ * contact_stiffness_matrix(g, contact_.stiffness(g, s));
                add(rhs_contact, p, -hK * imposed_pair_velocity<D>(g));
                springs.push_back({k, g, contact_.force(g, s), hK});
            });
        }
        const auto pairs = pairs_.pairs();
        solver_.update_augmented(config_.box, positions(), radii(), pairs, [&](ResistanceMatrix<D>& A) {
            for (const Spring& sp : springs) {
                A.add_diagonal(pairs[sp.k].i, restrict_block<D>(sp.hK.template topLeftCorner<6, 6>()));
                A.add_diagonal(pairs[sp.k].j, restrict_block<D>(sp.hK.template bottomRightCorner<6, 6>()));
                A.add_pair(sp.k, restrict_block<D>(sp.hK.template topRightCorner<6, 6>()));
            }
        });
        Eigen::MatrixXd v = solver_.strain_force() + rhs_contact;
        solver_.solve_augmented(v);
        v_ = v.col(0);
        ScopedTimer t(contact_time_);
        end_of_step_forces_.clear();
        for (const Spring& sp : springs) {
            const Pair& p = pairs[sp.k];
            const PairVector df = -sp.hK * (imposed_pair_velocity<D>(sp.g) + pair_velocity_relative_to_flow<D>(v_, p.i, p.j));
            add(f_contact_, p, df);
            const Vec3 dfn = df.head<3>().dot(sp.g.n) * sp.g.n;
            end_of_step_forces_.push_back(p, {sp.f.normal + dfn, sp.f.tangential + df.head<3>() - dfn});
        }
    }

    // Adds a pair's generalized forces (F_i, T_i, F_j, T_j) to a dofs-per-particle vector.
    static void add(Eigen::VectorXd& f, const Pair& p, const PairVector& ft) {
        add(f, p.i, ft.head<3>(), ft.segment<3>(3));
        add(f, p.j, ft.segment<3>(6), ft.tail<3>());
    }

    static void add(Eigen::VectorXd& f, std::size_t i, const Vec3& force, const Vec3& torque) {
        for (int c = 0; c < dofs; ++c) {
            const int k = dof_component<D>(c);
            f[static_cast<Eigen::Index>(i * dofs + c)] += k < 3 ? force[k] : torque[k - 3];
        }
    }

    Configuration<D> config_;
    C contact_;
    Scheme scheme_;
    Control control_;
    PairList<D> pairs_;
    mutable VelocitySolver<D, M, S, TorqueFreeContactLaw<C>> solver_;  // the split solves on demand
    ContactHistory<ContactState> history_;
    Eigen::VectorXd v_, f_contact_;
    mutable Eigen::VectorXd v_hydro_, v_contact_;
    mutable bool split_ = false;  // whether v_hydro_ and v_contact_ belong to v_
    double solved_dt_ = 0.0;                            // h of linearly implicit springs
    ContactHistory<ContactForce> end_of_step_forces_;  // their F_C − h K_C U, pair by pair
    double time_ = 0.0;
    double last_dt_ = 0.0;
    mutable double neighbor_time_ = 0.0, contact_time_ = 0.0;
    std::size_t steps_ = 0;
};

template <int D, LubricationModel M, ContactLaw C, IntegrationScheme Scheme, StepControl Control>
Simulation(Configuration<D>, Lubrication<M>, C, Scheme, Control) -> Simulation<D, M, C, Scheme, Control>;
template <int D, LubricationModel M, ContactLaw C, IntegrationScheme Scheme, StepControl Control, LinearSolver S>
Simulation(Configuration<D>, Lubrication<M>, C, Scheme, Control, S) -> Simulation<D, M, C, Scheme, Control, S>;
template <int D, LubricationModel M, ContactLaw C, IntegrationScheme Scheme, StepControl Control, LinearSolver S>
Simulation(Configuration<D>, Lubrication<M>, C, Scheme, Control, S, SimulationOptions)
    -> Simulation<D, M, C, Scheme, Control, S>;

}  // namespace lubdyn
