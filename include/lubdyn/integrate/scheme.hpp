/// \file
/// \brief What an integration scheme is: an algorithm that takes one step of a system from a
/// state and its solution into a trial state, solved for its own velocities.
#pragma once

#include <lubdyn/integrate/step_control.hpp>

#include <algorithm>
#include <concepts>
#include <limits>

namespace lubdyn {

/// \brief A trial step: the state it reaches, that state's solution, and the step taken
/// (units 1/γ̇). The simulation commits it if the step succeeds.
template <class System>
struct StepOutcome {
    typename System::State state;
    typename System::Solution solution;
    double dt;
};

/// \brief What the schemes with explicit springs share: their velocities never depend on a
/// step τ, and their step is the control's for the largest speed, never longer than `max_dt`.
struct ExplicitSprings {
    static constexpr bool implicit_springs = false;

    template <StepControl Control>
    static double first_tau(const Control&) { return 0.0; }

    template <StepControl Control, class Motion>
    static double step_length(const Control& control, const Motion& motion, double max_dt) {
        return std::min(control.time_step(motion.max_speed), max_dt);
    }
};

/// \brief An integration scheme: its order, whether its springs are linearly implicit (so a
/// state's velocities depend on the step τ they are solved for, `Solution::tau`), the τ of a
/// state's first solve, and `step(system, control, start, solution, max_dt)`, which returns
/// a `StepOutcome` of at most `max_dt` from `start` without changing it. Each scheme has a
/// header of its own in this folder.
template <class S>
concept IntegrationScheme = requires(const S s, const MaxDisplacement control) {
    { S::order } -> std::convertible_to<int>;
    { S::implicit_springs } -> std::convertible_to<bool>;
    { s.first_tau(control) } -> std::convertible_to<double>;
};

}  // namespace lubdyn
