/// \file
/// \brief The explicit mid-point predictor–corrector (MODEL.md section 6).
#pragma once

#include <lubdyn/core/types.hpp>
#include <lubdyn/integrate/scheme.hpp>

namespace lubdyn {

/// \brief Two velocity solves per step with explicit springs: predict half a step with the
/// velocities at the start, solve there, take the whole step from the start with the mid-point
/// velocities; second order.
struct PredictorCorrector : ExplicitSprings {
    static constexpr int order = 2;

    template <class System, StepControl Control>
    StepOutcome<System> step(System& sys, const Control& control, const typename System::State& start,
                             const typename System::Solution& at_start, double max_dt) const {
        const auto motion = sys.motion(start, at_start);
        const double dt = step_length(control, motion, max_dt);
        StepOutcome<System> out{start, {}, dt};
        sys.advance(out.state, motion, 0.5 * dt, start.contacts);
        auto mid = sys.motion(out.state, sys.solve(out.state, 0.0, at_start.rate));
        // Move from x₀ with the mid-point velocities; the affine part is u∞ at the unwrapped
        // mid-point, u∞(x₀) + s (y½ − y₀) e_x for the flow's direction s.
        const auto& box = start.config.box;
        for (std::size_t k = 0; k < mid.velocity.size(); ++k) {
            const Vec3 v_mid = mid.velocity[k] - box.affine_velocity(out.state.config.particles.position[k]);
            mid.velocity[k] = box.affine_velocity(start.config.particles.position[k]) +
                              Vec3(box.direction() * (0.5 * dt * motion.velocity[k].y()), 0.0, 0.0) + v_mid;
        }
        out.state = start;
        sys.advance(out.state, mid, dt, start.contacts, &motion);
        out.solution = sys.solve(out.state, 0.0, at_start.rate);
        return out;
    }
};

static_assert(IntegrationScheme<PredictorCorrector>);

}  // namespace lubdyn
