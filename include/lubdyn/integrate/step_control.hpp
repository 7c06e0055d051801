/// \file
/// \brief Time-step control (MODEL.md section 6): the step a scheme may take for the largest speed.
#pragma once

#include <lubdyn/core/error.hpp>

#include <algorithm>
#include <concepts>
#include <limits>

namespace lubdyn {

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
