/// \file
/// \brief Euler with linearly implicit contact springs (MODEL.md section 6).
#pragma once

#include <lubdyn/core/error.hpp>
#include <lubdyn/integrate/scheme.hpp>

#include <algorithm>

namespace lubdyn {

/// \brief The springs are evaluated at the end of the step to first order, so the velocities
/// solve (R_FU + h K_C) V = R_FE:E∞ + F_C − h K_C U∞ for a step h. This removes the springs'
/// stability bound on Δt; first order, one factorization of R_FU + h K_C per step (and one of
/// R_FU where the hydrodynamic/contact split is asked for).
///
/// The velocities of a state are solved before the step control has seen them, for the step
/// h planned at the previous state. The step then taken is the control's but never longer
/// than h, so a stiff mode relaxes without overshooting (by the factor 1 − Δt/(τ + h) ≥ 0);
/// the next h is the control's step too, grown at most `max_growth` times per step.
struct LinearlyImplicitEuler {
    static constexpr int order = 1;
    static constexpr bool implicit_springs = true;
    double max_growth = 1.5;  ///< largest growth of h per step, > 1

    void validate() const { require_parameter(max_growth > 1.0 && max_growth <= 10.0, "max_growth", max_growth, "in (1, 10]"); }

    /// The first state is solved for the longest step the control allows.
    template <StepControl Control>
    static double first_tau(const Control& control) { return control.time_step(0.0); }

    template <class System, StepControl Control>
    StepOutcome<System> step(System& sys, const Control& control, const typename System::State& start,
                             const typename System::Solution& at_start, double max_dt) const {
        const auto motion = sys.motion(start, at_start);
        const double wanted = control.time_step(motion.max_speed), h = at_start.tau;
        const double dt = std::min({wanted, h, max_dt});
        StepOutcome<System> out{start, {}, dt};
        sys.advance(out.state, motion, dt, start.contacts);
        out.solution = sys.solve(out.state, std::min(wanted, max_growth * h), at_start.rate);
        return out;
    }
};

static_assert(IntegrationScheme<LinearlyImplicitEuler>);

}  // namespace lubdyn
