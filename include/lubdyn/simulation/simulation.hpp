/// \file
/// \brief A rate-controlled simple-shear simulation composed from its modules at compile
/// time: box, pair list, lubrication model, contact law, solver, scheme and step control.
#pragma once

#include <lubdyn/integrate/euler.hpp>
#include <lubdyn/integrate/linearly_implicit_euler.hpp>
#include <lubdyn/integrate/predictor_corrector.hpp>
#include <lubdyn/integrate/scheme.hpp>
#include <lubdyn/integrate/step_control.hpp>
#include <lubdyn/simulation/shear_system.hpp>

#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>

namespace lubdyn {

/// \brief Where a simulation stands in time, for restarts: its time (units 1/γ̇, or
/// 6πη₀a²/F₀ with a force scale), the steps taken, the last step's Δt (strain), and the step h
/// its velocities are solved for (in time: τ/γ̇ of linearly implicit springs).
struct RunClock {
    double time = 0.0;
    std::size_t steps = 0;
    double last_dt = 0.0;
    double solved_dt = 0.0;
};

/// \brief Inertialess particle dynamics under simple shear (MODEL.md sections 2, 4 and 6).
///
/// It keeps the clock, the committed state and its solution (`ShearSystem` owns the pair
/// list, the velocity solver and the forces; the scheme, one header each under
/// lubdyn/integrate/, owns its stages). A step asks the scheme for a trial state with its own
/// solution and commits it when the step succeeds; a failed step leaves the state as it was.
/// The state is always consistent: positions, contact states, spring forces and the
/// velocities solved for them belong to the same instant. What the simulation reports of a
/// state (`velocity`, its split, the spring and pair forces, `contact_force` and `rate`, and so
/// every stress, snapshot and frame computed from them) is the state's own: the model of
/// MODEL.md evaluated at it, with the springs' forces of the state (`model_solution`). A scheme
/// with linearly implicit springs moves with velocities solved for its next step
/// (`solution`), which are not the state's; for it the state's are solved when first asked
/// after a step, at the cost of one more solve; for the other schemes they are the same. The
/// velocity relative to the imposed flow is split by what drives it, V = V_H + V_C, with V_H =
/// R_FU⁻¹ (R_FE : E∞) and V_C = R_FU⁻¹ F_C (MODEL.md section 7); a step needs V only, and the
/// split is solved for when asked (`velocity_hydro`, `velocity_contact`: the stress asks, on the
/// steps it is written).
/// Observers (any callables taking the simulation) run after each step; the simulation itself
/// does no I/O.
///
/// Units: lengths a, velocities aγ̇, forces 6πη₀a²γ̇ and stresses η₀γ̇ at the state's rate γ̇;
/// Δt and the steps in strain. Without a force scale γ̇ = 1 and time is strain; with one (a
/// pair force P or a critical load; the flow control of the options, ShearFlow) the rate is a
/// variable of each state, in F₀/(6πη₀a²), and time is in 6πη₀a²/F₀. Velocity vectors have
/// `dofs` entries per particle: (U, Ω) − (U∞, Ω∞) in 3D, (U_x, U_y, Ω_z − Ω∞_z) − U∞ in 2D.
template <int D, LubricationModel M, ContactLaw C, IntegrationScheme Scheme, StepControl Control,
          LinearSolver S = DefaultLinearSolver, PairForce P = NoPairForce>
class Simulation {
public:
    using System = ShearSystem<D, M, C, S, P>;
    static constexpr int dim = D;
    static constexpr int dofs = System::dofs;
    using Model = M;
    using ContactLawType = C;
    using ContactState = typename C::State;
    using PairForceType = P;

    /// \throws InvalidParameter for a bad parameter or particle (non-finite position,
    /// non-positive radius), naming it.
    Simulation(Configuration<D> config, Lubrication<M> lubrication, C contact, Scheme scheme, Control control,
               S solver = S{}, SimulationOptions options = {}, P pair_force = {})
        : system_(lubrication, contact, std::move(solver), options, pair_force), scheme_(validated(scheme)),
          control_(validated(control)), state_(system_.prepare(std::move(config))) {
        require_forward_under_stress(options.flow);
        // Under stress control the first step is planned at rate 1; the next follow the rate.
        solve(Scheme::first_tau(control_), options.flow.stress_controlled() ? 1.0 : options.flow.imposed_rate());
    }

    // --- the state -------------------------------------------------------------------------
    const Configuration<D>& configuration() const { return state_.config; }
    const LeesEdwardsBox<D>& box() const { return state_.config.box; }
    std::span<const Vec3> positions() const { return state_.config.particles.position; }
    std::span<const double> radii() const { return state_.config.particles.radius; }
    /// \brief Pairs in the neighbour list (within lubrication range plus skin).
    std::span<const Pair> pairs() const { return system_.pairs(); }
    /// \brief Contact states (empty for a law without history).
    const ContactHistory<ContactState>& contact_history() const { return state_.contacts; }
    /// \brief V_H = R_FU⁻¹ (R_FE : E∞), the motion driven by the imposed flow; solved for at
    /// the first call after a step.
    /// \throws NumericalError if it is not finite.
    const Eigen::VectorXd& velocity_hydro() const {
        split();
        return v_hydro_;
    }
    /// \brief V_C = V − V_H = R_FU⁻¹ F_C, the motion driven by the contact springs.
    const Eigen::VectorXd& velocity_contact() const {
        split();
        return v_contact_;
    }
    /// \brief V = U − U∞ = V_H + V_C of the state (`model_solution`).
    const Eigen::VectorXd& velocity() const { return model_solution().v; }
    /// \brief Spring forces and torques F_C on each particle in the state, which its
    /// velocities balance, R_FU V_C = F_C (dofs per particle, units 6πη₀a²γ̇).
    const Eigen::VectorXd& contact_force() const { return model_solution().f_contact; }
    /// \brief The scheme's solution: the velocities it moves with, the forces they balance and
    /// the implicit step τ they belong to (with linearly implicit springs, F_C at the end of
    /// that step, F_C(x) − τ K_C U; otherwise the state's own).
    const ShearSolution& solution() const { return solution_; }
    /// \brief The state's own solution: the model of MODEL.md at this state, R_FU V = R_FE : E∞
    /// + F_C(x) with the springs' forces in the state (explicit), and its rate. It is the
    /// scheme's solution for schemes with explicit springs; with linearly implicit springs it is
    /// solved at the first call after a step (V_H with it, in one solve), and changes nothing
    /// that the steps use.
    /// \throws NumericalError as a step's solve.
    const ShearSolution& model_solution() const {
        if constexpr (!Scheme::implicit_springs) {
            return solution_;
        } else {
            if (!model_valid_) {
                model_ = system_.measure(state_, solution_);
                model_valid_ = true;
            }
            return model_;
        }
    }
    /// \brief The step h the current velocities were solved for: τ/γ̇ of linearly implicit
    /// springs (in time); with explicit springs the last step (or, before one, the longest the
    /// control allows).
    double solved_dt() const {
        if (solution_.tau_time > 0.0) return solution_.tau_time;
        return last_dt_ > 0.0 ? last_dt_ : control_.time_step(0.0);
    }

    double strain() const { return state_.config.box.strain(); }
    /// \brief Signed strain ∫ s dγ, which sets the Lees–Edwards offset; `strain` until the flow
    /// reverses.
    double signed_strain() const { return state_.config.box.signed_strain(); }
    /// \brief The flow's direction s = ±1 (`reverse`).
    int direction() const { return state_.config.box.direction(); }
    /// \brief The shear rate of the current state: the imposed one, or under stress control the
    /// one that carries the imposed stress in the state (`model_solution`; units F₀/(6πη₀a²), 1
    /// without a force scale). The next step moves at `solution().rate`.
    double rate() const { return model_solution().rate; }
    /// \brief Stress control: whether the rate the next step moves at is held
    /// (ShearFlow::held_rate), the forces alone carrying the imposed stress or more; σ_xy is
    /// then above the imposed stress.
    bool rate_held() const { return solution_.rate_held; }
    /// \brief The controlled quantity.
    const ShearFlow& flow() const { return system_.flow(); }
    double time() const { return time_; }
    std::size_t steps() const { return steps_; }
    /// \brief The last step's Δt (0 before the first step).
    double last_dt() const { return last_dt_; }
    /// \brief Pair-list rebuilds so far.
    std::size_t neighbor_builds() const { return system_.neighbor_builds(); }
    /// \brief Where the steps so far spent their time (solver phases from the velocity solver).
    PhaseTimes times() const { return system_.times(); }

    const Lubrication<M>& lubrication() const { return system_.lubrication(); }
    const C& contact_law() const { return system_.contact_law(); }
    const P& pair_force_law() const { return system_.pair_force_law(); }
    const Control& step_control() const { return control_; }
    const Scheme& scheme() const { return scheme_; }
    const typename System::Solver& velocity_solver() const { return system_.velocity_solver(); }
    const System& system() const { return system_; }

    /// \brief Calls `f(pair, geometry, state)` for every touching pair (ξ ≤ 0).
    template <class F>
    void for_each_contact(F&& f) const {
        system_.for_each_touching(state_, [&](std::size_t, const Pair& p, const PairGeometry& g) {
            f(p, g, system_.state_of(state_, p));
        });
    }

    /// \brief The contact's force on i for a state (spring only; the dashpot is the lubrication).
    ContactForce contact_force(const PairGeometry& g, const ContactState& s) const { return contact_law().force(g, s); }

    /// \brief The spring force on i of a touching pair in the state, which its velocities
    /// balance: the law's force in the pair's state (units 6πη₀a²γ̇ at the state's rate).
    ContactForce spring_force(const Pair& p, const PairGeometry& g) const {
        return system_.spring_force(state_, model_solution(), p, g);
    }

    /// \brief The pair force beside the contacts on i of a pair (units 6πη₀a²γ̇ at the state's rate).
    Vec3 pair_force(const PairGeometry& g) const { return system_.pair_force(model_solution(), g); }

    /// \brief Number of touching pairs.
    std::size_t contact_count() const {
        std::size_t n = 0;
        for_each_contact([&](const Pair&, const PairGeometry&, const ContactState&) { ++n; });
        return n;
    }

    /// \brief Number of touching pairs whose tangential force is on the Coulomb bound (0 for a
    /// law that does not say, such as the frictionless one).
    std::size_t sliding_count() const {
        std::size_t n = 0;
        if constexpr (requires(const C& law, const PairGeometry& g, const ContactState& s) { law.slides(g, s); }) {
            for_each_contact([&](const Pair&, const PairGeometry& g, const ContactState& s) { n += contact_law().slides(g, s); });
        }
        return n;
    }

    /// \brief Number of touching pairs that carry friction (all of them for a law that does not
    /// say; with a critical load those above it).
    std::size_t frictional_count() const {
        if constexpr (requires(const C& law, const PairGeometry& g) { law.frictional(g); }) {
            std::size_t n = 0;
            for_each_contact([&](const Pair&, const PairGeometry& g, const ContactState&) { n += contact_law().frictional(g); });
            return n;
        } else {
            return C::has_tangential_spring() ? contact_count() : 0;
        }
    }

    /// \brief Largest overlap −h over touching pairs (units a), 0 without contacts.
    double max_overlap() const {
        double worst = 0.0;
        for_each_contact([&](const Pair&, const PairGeometry& g, const ContactState&) { worst = std::max(worst, -g.gap); });
        return worst;
    }

    /// \brief The largest non-affine particle speed and contact sliding speed, which set Δt.
    double max_speed() const { return system_.motion(state_, solution_).max_speed; }

    /// \brief Replaces the contact states, for a restart from a checkpoint: each touching pair
    /// takes its state from `states` or starts unstretched, and the velocities are solved again.
    /// \throws InvalidParameter for a state of a pair that is not touching.
    void restore_contact_states(const ContactHistory<ContactState>& states)
        requires(C::tracks_history)
    {
        state_.contacts = system_.restored_contacts(state_, states);
        solve(solution_.tau_time, 1.0);
    }

    /// \brief The clock, to store with a checkpoint.
    RunClock clock() const { return {time_, steps_, last_dt_, solved_dt()}; }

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
        solve(Scheme::implicit_springs ? c.solved_dt : 0.0, 1.0);
    }

    /// \brief Rebuilds the pair list from the current positions and solves again. The state
    /// after it depends only on what a checkpoint stores, so a run that calls this where it
    /// writes a checkpoint and a run resumed from that checkpoint continue alike, bit for bit
    /// with a direct solver.
    void rebuild_neighbors() {
        system_.attach(state_);
        solve(solution_.tau_time, 1.0);
    }

    /// \brief Reverses the flow (rate control): u∞, E∞ and Ω∞ change sign, the configuration and
    /// contact states stay, and the velocities are solved again. The strain, the clock, goes on
    /// growing; the signed strain turns back.
    /// \throws InvalidParameter under stress control (a reversal of the stress is not one of the
    /// rate).
    void reverse() {
        require_parameter(!system_.flow().stress_controlled(), "reversal", "under stress control", "rate control only");
        state_.config.box.reverse();
        solve(solution_.tau_time, 1.0);
    }

    /// \brief Imposes another rate or stress from here on (a flow protocol's next segment) and
    /// solves the same state again: the same configuration and contact states, the velocities of
    /// the new flow. With linearly implicit springs the step they are solved for stays the same
    /// in time. The units are the force scale's (ShearFlow), so a run with one changes its rate
    /// or stress this way; a reversed flow cannot go under stress control.
    /// \throws InvalidParameter for stress control of a reversed flow.
    void set_flow(const ShearFlow& flow) {
        require_forward_under_stress(flow);
        const double planned = flow.stress_controlled() ? solution_.rate : flow.imposed_rate();
        system_.set_flow(flow);
        solve(solution_.tau_time * planned, planned);
    }

    // --- stepping --------------------------------------------------------------------------
    /// \brief One step of at most `max_dt`; returns Δt.
    /// \throws NumericalError if the velocities stop being finite; the state is then as it
    /// was before the step.
    double step(double max_dt = std::numeric_limits<double>::infinity()) {
        std::optional<StepOutcome<System>> trial;
        try {
            trial.emplace(scheme_.step(system_, control_, state_, solution_, max_dt));
            if (!(trial->dt > 0.0) || !std::isfinite(trial->dt)) {
                throw NumericalError("time step is not a positive finite number (dt = " + std::to_string(trial->dt) + ")");
            }
        } catch (...) {
            system_.attach(state_);  // the pair list may have followed the trial
            throw;
        }
        time_ += trial->dt / solution_.rate;  // the step's strain at the rate it started with
        state_ = std::move(trial->state);
        solution_ = std::move(trial->solution);
        forget_measurements();
        last_dt_ = trial->dt;
        ++steps_;
        return trial->dt;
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
    template <class Policy>
    static const Policy& validated(const Policy& policy) {
        if constexpr (requires { policy.validate(); }) policy.validate();
        return policy;
    }

    // V_H and V_C of the committed state, solved for at the first call after a step.
    void split() const {
        if (split_) return;
        const ShearSolution& m = model_solution();
        v_hydro_ = m.v_hydro.size() > 0 ? m.v_hydro : system_.velocity_hydro(state_, m);
        v_contact_ = m.v - v_hydro_;
        split_ = true;
    }

    // The stress-control split takes the strain's stresslets of the forward flow.
    void require_forward_under_stress(const ShearFlow& flow) const {
        require_parameter(!(flow.stress_controlled() && state_.config.box.direction() < 0), "direction",
                          state_.config.box.direction(), "1 under stress control (a reversed flow is rate-controlled)");
    }

    // Solves the committed state again (after a restart or a rebuild), with implicit step tau
    // planned at rate planned_rate.
    void solve(double tau, double planned_rate) {
        solution_ = system_.solve(state_, tau, planned_rate);
        forget_measurements();
    }

    // The state's solution and its split belong to the state before a step or a new solve.
    void forget_measurements() {
        split_ = false;
        model_valid_ = false;
    }

    mutable System system_;  // a measurement solves the state's velocities (`model_solution`)
    Scheme scheme_;
    Control control_;
    typename System::State state_;
    ShearSolution solution_;
    mutable Eigen::VectorXd v_hydro_, v_contact_;
    mutable bool split_ = false;  // whether v_hydro_ and v_contact_ belong to the state
    mutable ShearSolution model_;  // the state's own solution, with implicit springs
    mutable bool model_valid_ = false;  // whether model_ belongs to the state
    double time_ = 0.0;
    double last_dt_ = 0.0;
    std::size_t steps_ = 0;
};

template <int D, LubricationModel M, ContactLaw C, IntegrationScheme Scheme, StepControl Control>
Simulation(Configuration<D>, Lubrication<M>, C, Scheme, Control) -> Simulation<D, M, C, Scheme, Control>;
template <int D, LubricationModel M, ContactLaw C, IntegrationScheme Scheme, StepControl Control, LinearSolver S>
Simulation(Configuration<D>, Lubrication<M>, C, Scheme, Control, S) -> Simulation<D, M, C, Scheme, Control, S>;
template <int D, LubricationModel M, ContactLaw C, IntegrationScheme Scheme, StepControl Control, LinearSolver S>
Simulation(Configuration<D>, Lubrication<M>, C, Scheme, Control, S, SimulationOptions)
    -> Simulation<D, M, C, Scheme, Control, S>;
template <int D, LubricationModel M, ContactLaw C, IntegrationScheme Scheme, StepControl Control, LinearSolver S,
          PairForce P>
Simulation(Configuration<D>, Lubrication<M>, C, Scheme, Control, S, SimulationOptions, P)
    -> Simulation<D, M, C, Scheme, Control, S, P>;

}  // namespace lubdyn
