/// \file
/// \brief The controlled quantity of simple shear (MODEL.md section 9): the shear rate, or the
/// shear stress with the rate solved for at every state.
#pragma once

#include <lubdyn/core/error.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace lubdyn {

/// \brief Rate or stress control.
///
/// Units. Without a force scale (the rate-independent model of sections 1–8) the rate is 1 and
/// every unit is section 1's. With one, F₀ (a repulsion's F_R⁰ or the critical load F_CL) is the
/// unit of force, the rate γ̇ is in F₀/(6πη₀a²), the shear stress σ_xy in F₀/a², and the springs'
/// and pair forces' parameters are in F₀ (stiffnesses F₀/a). The system still integrates in
/// strain, with forces in section 1's unit 6πη₀a²γ̇: a force F reads F/γ̇ there (MODEL.md
/// section 9), so a rate-controlled run is a run at γ̇ = 1 with forces divided by the rate.
///
/// Stress control by linearity: a state's shear stress at rate γ̇ is
/// σ_xy = (γ̇ s_H + s_C)/(6π), with s_H the shear stress (units η₀γ̇) of its motion at unit
/// rate without the particle forces and s_C that of the motion the forces drive at zero rate
/// (units F₀/a² × 6π); `rate` solves it for the imposed σ_xy.
class ShearFlow {
public:
    /// \brief A rate-controlled flow at rate γ̇ (1: the rate-independent model).
    static ShearFlow imposed_rate(double rate) {
        require_parameter(std::isfinite(rate) && rate > 0.0, "rate", rate, "a finite value > 0");
        return ShearFlow(false, rate);
    }
    /// \brief A stress-controlled flow at shear stress σ_xy (units F₀/a²).
    static ShearFlow imposed_stress(double sigma) {
        require_parameter(std::isfinite(sigma) && sigma > 0.0, "stress", sigma, "a finite value > 0");
        return ShearFlow(true, sigma);
    }

    ShearFlow() = default;

    bool stress_controlled() const { return stress_; }
    /// \brief The imposed rate (rate control).
    double imposed_rate() const { return stress_ ? std::nan("") : value_; }
    /// \brief The imposed shear stress, units F₀/a² (stress control).
    double imposed_stress() const { return stress_ ? value_ : std::nan(""); }

    /// \brief The rate of a state whose split is (s_H, s_C): the imposed rate, or under stress
    /// control (6πσ_xy − s_C)/s_H, held at `held_rate` where that is smaller.
    /// \throws NumericalError if s_H is not positive or the rate is not finite.
    double rate(double s_hydro, double s_contact) const {
        if (!stress_) return value_;
        const double rate = (6.0 * std::numbers::pi * value_ - s_contact) / s_hydro;
        if (!(s_hydro > 0.0) || !std::isfinite(rate)) {
            throw NumericalError("stress control: no rate carries the imposed stress " + std::to_string(value_) +
                                 " F0/a^2 (the state's stress split: s_H = " + std::to_string(s_hydro) +
                                 ", s_C = " + std::to_string(s_contact) + ")");
        }
        return std::max(rate, held_rate(s_hydro));
    }

    /// \brief Where the forces alone carry the imposed stress or nearly (the rate that holds it
    /// would be zero or negative: the network recoils), the strain, the integrator's clock,
    /// cannot run backwards: the rate is held at `held_fraction` of the rate the state's
    /// hydrodynamics alone would give, 6πσ_xy/s_H. The forces relax at that nearly vanishing
    /// rate (in time, V ≈ V_F) and σ_xy exceeds the imposed stress until the state flows again.
    double held_rate(double s_hydro) const { return held_fraction * 6.0 * std::numbers::pi * value_ / s_hydro; }
    /// \brief Whether a rate is the held one (stress control only).
    bool held(double rate, double s_hydro) const { return stress_ && rate <= held_rate(s_hydro); }

    static constexpr double held_fraction = 1e-3;

    /// \brief The shear stress (units F₀/a²) of a state at rate γ̇ whose η_r is `eta_r`.
    static double stress_of(double eta_r, double rate) { return eta_r * rate / (6.0 * std::numbers::pi); }

private:
    ShearFlow(bool stress, double value) : stress_(stress), value_(value) {}
    bool stress_ = false;
    double value_ = 1.0;  // γ̇ or σ_xy
};

}  // namespace lubdyn
