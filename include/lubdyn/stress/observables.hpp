/// \file
/// \brief Rheological observables of a stress tensor (MODEL.md section 7).
#pragma once

#include <lubdyn/core/types.hpp>

#include <cmath>

namespace lubdyn {

/// \brief Observables of one stress tensor σ (units η₀γ̇, so η_r = σ_xy at γ̇ = 1).
struct Rheology {
    double eta_r = 0.0;         ///< σ_xy/(η₀γ̇)
    double N1 = 0.0;            ///< σ_xx − σ_yy
    double N2 = 0.0;            ///< σ_yy − σ_zz
    double N0 = 0.0;            ///< (σ_xx + σ_yy)/2 − σ_zz = N₂ + N₁/2
    double pressure = 0.0;      ///< Π = −tr σ/3 (3D); −(σ_xx + σ_yy)/2 in a 2D monolayer
    double sigma_over_pi = 0.0; ///< σ_xy/Π (0 where Π vanishes, see `rheology`)
    double N1_over_sigma = 0.0; ///< N₁/σ_xy (0 where σ_xy vanishes)
    double N0_over_pi = 0.0;    ///< N₀/Π (0 where Π vanishes)
    double theta_s = 0.0;       ///< stress-rotation angle (radians)
};

/// \brief θ_s = atan((−N₁/σ)/(2 + √(4 + (N₁/σ)²))): the angle from the principal axes of E∞
/// to those of the flow-plane stress.
inline double stress_rotation_angle(double n1_over_sigma) {
    return std::atan(-n1_over_sigma / (2.0 + std::sqrt(4.0 + n1_over_sigma * n1_over_sigma)));
}

/// \brief Observables of σ; `dim` chooses the pressure's definition. A ratio whose denominator
/// is no larger than `rounding_level` times σ's largest entry is 0: such a denominator is zero
/// to rounding (the tangential contact virial Σ r ⊗ F_t is traceless, F_t ⊥ r, and its Π comes
/// out ~10⁻¹⁶ of its entries), and dividing by it would give ~10¹⁵.
///
/// `direction` is the flow's (`LeesEdwardsBox::direction`): the observables are those of the
/// flow's own frame, so that with the flow reversed (−1), σ mirrored in x, η_r = −σ_xy is the
/// viscosity σ_xy/(η₀γ̇) of the signed rate and θ_s is measured from the flow direction.
inline Rheology rheology(const Mat3& s, int dim = 3, int direction = 1) {
    constexpr double rounding_level = 1e-12;
    Rheology r;
    r.eta_r = direction * (0.5 * (s(0, 1) + s(1, 0)));
    r.N1 = s(0, 0) - s(1, 1);
    r.N2 = s(1, 1) - s(2, 2);
    r.N0 = 0.5 * (s(0, 0) + s(1, 1)) - s(2, 2);
    r.pressure = dim == 3 ? -s.trace() / 3.0 : -0.5 * (s(0, 0) + s(1, 1));
    const double zero = rounding_level * s.cwiseAbs().maxCoeff();
    auto ratio = [zero](double a, double b) { return std::abs(b) > zero ? a / b : 0.0; };
    r.sigma_over_pi = ratio(r.eta_r, r.pressure);
    r.N1_over_sigma = ratio(r.N1, r.eta_r);
    r.N0_over_pi = ratio(r.N0, r.pressure);
    r.theta_s = stress_rotation_angle(r.N1_over_sigma);
    return r;
}

}  // namespace lubdyn
