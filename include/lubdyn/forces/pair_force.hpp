/// \file
/// \brief Pair forces beside the contact law (MODEL.md section 9): forces of a pair's geometry
/// alone, with a range of their own, such as the electrostatic double-layer repulsion.
#pragma once

#include <lubdyn/core/error.hpp>
#include <lubdyn/neighbors/pair_geometry.hpp>

#include <cmath>
#include <concepts>

namespace lubdyn {

/// \brief A normal pair force: `range()`, the reduced gap ξ below which it acts (the pair list
/// covers it), and `magnitude(g)`, its size along the line of centres, > 0 repulsive (units
/// F₀), so that the force on i is −magnitude n. `present` is false for a scene without one,
/// which the system and the stress then leave out at compile time.
template <class P>
concept PairForce = requires(const P f, const PairGeometry& g) {
    { P::present } -> std::convertible_to<bool>;
    { f.range() } -> std::convertible_to<double>;
    { f.magnitude(g) } -> std::convertible_to<double>;
    f.validate();
};

/// \brief No force beside the contacts.
struct NoPairForce {
    static constexpr bool present = false;
    static constexpr double range() { return 0.0; }
    static constexpr double magnitude(const PairGeometry&) { return 0.0; }
    static constexpr void validate() {}
};

/// \brief The exponential double-layer repulsion F_R = F_R⁰ (a_i a_j/(a_i + a_j)) exp(−h/λ)
/// for h > 0 and its contact value F_R⁰ a_i a_j/(a_i + a_j) for h ≤ 0, with h = |r| − a_i − a_j
/// the surface gap (units a): λ is a length of the electrolyte, the same for every pair size,
/// as in the reference code (MODEL.md section 9 writes the reduced gap ξ, equal to h only for
/// two spheres of radius a). Cut off (not shifted) at ξ = `cutoff` λ, h = ā `cutoff` λ, as the
/// reference code cuts it. With F_R⁰ = 0 it acts on no pair. Treated explicitly by every scheme:
/// its stiffness F_R/λ is far below k_n, and a step moving a pair by less than λ resolves it.
struct ExponentialRepulsion {
    static constexpr bool present = true;
    double amplitude = 1.0;      ///< F_R⁰, units F₀/a
    double debye_length = 0.02;  ///< λ, units a (the small radius)
    double cutoff = 10.0;        ///< range as a reduced gap, in λ (the force there: exp(−10 ā) ≤ 4.5×10⁻⁵ of contact)

    void validate() const {
        require_non_negative("repulsion", amplitude);
        require_in_range("debye_length", debye_length, 0.0, 1.0);
        require_in_range("repulsion_cutoff", cutoff, 0.0, 50.0);
    }
    double range() const { return amplitude > 0.0 ? cutoff * debye_length : 0.0; }
    double magnitude(const PairGeometry& g) const {
        if (!(g.reduced_gap < range())) return 0.0;
        const double contact_value = amplitude * g.ai * g.aj / (g.ai + g.aj);
        return g.reduced_gap <= 0.0 ? contact_value : contact_value * std::exp(-g.gap / debye_length);
    }
};

static_assert(PairForce<NoPairForce>);
static_assert(PairForce<ExponentialRepulsion>);

}  // namespace lubdyn
