/// \file
/// \brief Time-step control and integration schemes (MODEL.md section 6).
#pragma once

#include <lubdyn/core/error.hpp>

#include <algorithm>
#include <concepts>
#include <limits>

namespace lubdyn {

/// \brief The step a scheme takes, and the step h it solves the next velocities for (used only
/// by schemes with linearly implicit springs). Units 1/γ̇.
struct StepPlan {
    double dt;
    double next_solved_dt;
};

/// \brief What the schemes with explicit springs share: they take the step the control asks for.
struct ExplicitSprings {
    static constexpr bool implicit_contacts = false;
    static StepPlan plan(double dt, double /*solved_with*/) { return {dt, dt}; }
};

/// \brief Explicit Euler: one velocity solve per step (the reference code's choice for
/// non-Brownian runs); first order.
struct Euler : ExplicitSprings {
    static constexpr int stages = 1;
};

/// \brief Two-stage explicit mid-point predictor–corrector: predict half a step with the
/// velocities at the start, solve there, take the whole step with the mid-point velocities;
/// second order, two velocity solves per step.
struct PredictorCorrector : ExplicitSprings {
    static constexpr int stages = 2;
};

/// \brief Euler with linearly implicit contact springs (MODEL.md section 6): the springs are
/// evaluated at the end of the step to first order, so the velocities solve
/// (R_FU + h K_C) V = R_FE:E∞ + F_C − h K_C U∞ for the step h they are taken with. This
/// removes the springs' stability bound on Δt; first order, one factorization of R_FU + h K_C
/// and one of R_FU (for the hydrodynamic/contact split) per step.
///
/// The velocities of a state are solved before the step control has seen them, for the step
/// h planned at the previous state. The step then taken is the control's but never longer
/// than h, so a stiff mode relaxes without overshooting (by the factor 1 − Δt/(τ + h) ≥ 0);
/// the next h is the control's step too, grown at most `max_growth` times per step.
struct LinearlyImplicitEuler {
    static constexpr int stages = 1;
    static constexpr bool implicit_contacts = true;
    double max_growth = 1.5;  ///< largest growth of h per step, > 1

    void validate() const { require_parameter(max_growth > 1.0 && max_growth <= 10.0, "max_growth", max_growth, "in (1, 10]"); }
    StepPlan plan(double dt, double solved_with) const {
        return {std::min(dt, solved_with), std::min(dt, max_growth * solved_with)};
    }
};

/// \brief An integration scheme: its number of velocity solves per step (`stages`), whether
/// its contact springs are linearly implicit, and its step plan for the control's step and the
/// step h the current velocities were solved for.
template <class S>
concept IntegrationScheme = requires(const S s, double dt) {
    { S::stages } -> std::convertible_to<int>;
    { S::implicit_contacts } -> std::convertible_to<bool>;
    { s.plan(dt, dt) } -> std::same_as<StepPlan>;
} && (S::stages == 1 || S::stages == 2) && (!S::implicit_contacts || S::stages == 1);

/// \brief Adaptive step Δt = d_max / max(max_i |U_i − U∞_i|, max contact sliding speed),
/// never more than d_max/γ̇. Units: d_max in a, Δt in 1/γ̇.
struct MaxDisplacement {
    double d_max = 5e-4;

    void validate() const { require_in_range("dmax", d_max, 0.0, 0.1); }
    double time_step(double max_speed) const { return d_max / std::max(max_speed, 1.0); }
};

/// \brief A constant step Δt (units 1/γ̇).
struct FixedStep {
    double dt = 1e-4;

    void validate() const { require_in_range("dt", dt, 0.0, 1.0); }
    double time_step(double) const { return dt; }
};

/// \brief A step control: validates itself and maps the largest speed to a step.
template <class C>
concept StepControl = requires(const C c, double speed) {
    { c.time_step(speed) } -> std::convertible_to<double>;
    c.validate();
};

}  // namespace lubdyn
