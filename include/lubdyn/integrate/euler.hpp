/// \file
/// \brief Explicit Euler (MODEL.md section 6): the reference code's scheme for non-Brownian runs.
#pragma once

#include <lubdyn/integrate/scheme.hpp>

namespace lubdyn {

/// \brief One velocity solve per step with explicit springs: move by the state's velocities for
/// the step the control gives; first order. Stable for the springs' fastest relaxation only
/// while Δt < 2τ_t (MODEL.md section 6).
struct Euler : ExplicitSprings {
    static constexpr int order = 1;

    template <class System, StepControl Control>
    StepOutcome<System> step(System& sys, const Control& control, const typename System::State& start,
                             const typename System::Solution& at_start, double max_dt) const {
        const auto motion = sys.motion(start, at_start);
        const double dt = step_length(control, motion, max_dt);
        StepOutcome<System> out{start, {}, dt};
        sys.advance(out.state, motion, dt, start.contacts);
        out.solution = sys.solve(out.state, 0.0, at_start.rate);
        return out;
    }
};

static_assert(IntegrationScheme<Euler>);

}  // namespace lubdyn
