/// \file
/// \brief Lubrication models, parameters, regularization and the resistance scalars of a pair
/// of unequal spheres (MODEL.md section 3).
#pragma once

#include <lubdyn/core/error.hpp>

#include <cmath>
#include <concepts>
#include <type_traits>

namespace lubdyn {

/// \brief Squeeze (normal) lubrication only: X^A, X^G, X^M with the 1/(ξ + δ) term.
struct SqueezeOnly {};
/// \brief Squeeze plus tangential lubrication: also Y^A, Y^B, Y^C, Y^G, Y^H, Y^M with the
/// logarithmic term (the reference code's default).
struct SqueezeTangential {};
/// \brief No lubrication: the one-body Stokes drag is the only hydrodynamics, as in
/// overdamped soft-sphere models. R_FU is diagonal, R_FE : E∞ = 0, and the contacts have no
/// dashpot (the drag is the only dissipation).
struct NoLubrication {};

/// \brief A lubrication model tag.
template <class M>
concept LubricationModel =
    std::same_as<M, SqueezeOnly> || std::same_as<M, SqueezeTangential> || std::same_as<M, NoLubrication>;

/// \brief The two gap functions of the regularized lubrication: c₁ multiplies X terms,
/// c_L the Y terms.
struct GapFunctions {
    double c1 = 0.0;
    double cL = 0.0;
};

/// \brief Lubrication parameters for model `M`.
///
/// A pair lubricates while its reduced gap ξ = 2h/(a_i + a_j) is below `max_gap`. For ξ > 0,
/// c₁ = 1/(ξ + δ) and c_L = ln c₁ (0 when c₁ ≤ 1); in contact (ξ ≤ 0) both take the contact
/// value c₁ = 1/δ, c_L = ln(1/δ), which acts as the contact's dashpot.
template <LubricationModel M>
struct Lubrication {
    using model = M;
    /// Whether the tangential (Y) terms are kept, at compile time.
    static constexpr bool tangential = std::same_as<M, SqueezeTangential>;
    /// Whether pairs lubricate at all; without, R_FU is the diagonal drag.
    static constexpr bool lubricated = !std::same_as<M, NoLubrication>;

    double delta = 1e-3;  ///< regularization δ, added to the reduced gap ξ in c₁ = 1/(ξ + δ)
    double max_gap = 0.5; ///< interaction range ξ_max (reduced gap)

    /// \throws InvalidParameter for δ outside (0, 1] or ξ_max outside (0, 10].
    void validate() const {
        require_in_range("delta", delta, 0.0, 1.0);
        require_in_range("max_gap", max_gap, 0.0, 10.0);
    }

    /// \brief Whether a pair at reduced gap ξ lubricates; without lubrication, the pairs the
    /// pair loops visit are the contacts (ξ ≤ 0), whose lubrication is zero.
    bool active(double xi) const { return lubricated ? xi < max_gap : xi <= 0.0; }

    /// \brief The reduced gap up to which pairs interact: ξ_max, or 0 (contacts only) without
    /// lubrication. The pair list's range.
    double range() const { return lubricated ? max_gap : 0.0; }

    /// \brief c₁ and c_L at reduced gap ξ (only meaningful while `active(xi)`); 0 without
    /// lubrication.
    GapFunctions gap_functions(double xi) const {
        if (!lubricated) return {};
        if (xi <= 0.0) return {1.0 / delta, std::log(1.0 / delta)};
        const double c1 = 1.0 / (xi + delta);
        return {c1, c1 > 1.0 ? std::log(c1) : 0.0};
    }
};

/// \brief Leading coefficients of the singular resistance functions for particle 1 of a pair
/// with size ratio λ = a₂/a₁ (Jeffrey & Onishi 1984; Jeffrey 1992), in Kim & Karrila scaling:
/// A by 6πη₀a₁, B and G by 4πη₀a₁², C and H by 8πη₀a₁³, M by (20/3)πη₀a₁³. The 11 and 12
/// entries; 22 and 21 follow from swapping the particles (see `PairScalars`).
struct LeadingCoefficients {
    double XA11, XA12, XG11, XG12, XM11, XM12;
    double YA11, YA12, YB11, YB12, YC11, YC12, YG11, YG12, YH11, YH12, YM11, YM12;
};

/// \brief The table of MODEL.md section 3 at size ratio λ.
inline LeadingCoefficients leading_coefficients(double l) {
    const double p1 = 1.0 + l, p2 = p1 * p1, p3 = p2 * p1;
    LeadingCoefficients c{};
    c.XA11 = 2.0 * l * l / p3;
    c.XA12 = -c.XA11;
    c.XG11 = 3.0 * l * l / p3;
    c.XG12 = -c.XG11;
    c.XM11 = 6.0 * l * l / (5.0 * p3);
    c.XM12 = 6.0 * l * l * l / (5.0 * p3);
    c.YA11 = 4.0 * l * (2.0 + l + 2.0 * l * l) / (15.0 * p3);
    c.YA12 = -c.YA11;
    c.YB11 = -l * (4.0 + l) / (5.0 * p2);
    c.YB12 = -c.YB11;
    c.YC11 = 2.0 * l / (5.0 * p1);
    c.YC12 = l * l / (10.0 * p1);
    c.YG11 = l * (4.0 - l + 7.0 * l * l) / (10.0 * p3);
    c.YG12 = -c.YG11;
    c.YH11 = l * (2.0 - l) / (10.0 * p2);
    c.YH12 = l * l * (1.0 + 7.0 * l) / (20.0 * p2);
    c.YM11 = 6.0 * l * (1.0 - l + 4.0 * l * l) / (25.0 * p3);
    c.YM12 = 3.0 * l * l * (7.0 - 10.0 * l + 7.0 * l * l) / (50.0 * p3);
    return c;
}

/// \brief Every resistance scalar of one pair, already multiplied by its gap function and by
/// its dimensional scale, in lubdyn's units (force 6πη₀aγ̇, so 6πη₀ = 1 with lengths in a):
/// A × a_α, B and G × (2/3)a_α², C and H × (4/3)a_α³, M × (10/9)a_α³.
///
/// Index [α][β] with 0 = particle i, 1 = particle j. The [0][·] entries use λ = a_j/a_i and
/// a_i; the [1][1] and [1][0] entries are the swapped pair's 11 and 12 (λ → 1/λ, scaled with
/// a_j), with a minus sign for B and G, which are odd in n. For `SqueezeOnly` the Y entries
/// are never computed and stay 0; for `NoLubrication` none is.
template <LubricationModel M>
struct PairScalars {
    double XA[2][2]{}, XG[2][2]{}, XM[2][2]{};
    double YA[2][2]{}, YB[2][2]{}, YC[2][2]{}, YG[2][2]{}, YH[2][2]{}, YM[2][2]{};

    PairScalars() = default;

    PairScalars(double ai, double aj, GapFunctions g) {
        if constexpr (!Lubrication<M>::lubricated) return;
        const LeadingCoefficients ci = leading_coefficients(aj / ai);
        const LeadingCoefficients cj = leading_coefficients(ai / aj);
        const double a[2] = {ai, aj};
        const LeadingCoefficients* c[2] = {&ci, &cj};
        for (int alpha = 0; alpha < 2; ++alpha) {
            const int other = 1 - alpha;
            const double s = alpha == 0 ? 1.0 : -1.0;  // odd-in-n sign for B and G
            const double a1 = a[alpha], a2 = a1 * a1, a3 = a2 * a1;
            const LeadingCoefficients& k = *c[alpha];
            XA[alpha][alpha] = g.c1 * a1 * k.XA11;
            XA[alpha][other] = g.c1 * a1 * k.XA12;
            XG[alpha][alpha] = s * g.c1 * (2.0 / 3.0) * a2 * k.XG11;
            XG[alpha][other] = s * g.c1 * (2.0 / 3.0) * a2 * k.XG12;
            XM[alpha][alpha] = g.c1 * (10.0 / 9.0) * a3 * k.XM11;
            XM[alpha][other] = g.c1 * (10.0 / 9.0) * a3 * k.XM12;
            if constexpr (std::same_as<M, SqueezeTangential>) {
                YA[alpha][alpha] = g.cL * a1 * k.YA11;
                YA[alpha][other] = g.cL * a1 * k.YA12;
                YB[alpha][alpha] = s * g.cL * (2.0 / 3.0) * a2 * k.YB11;
                YB[alpha][other] = s * g.cL * (2.0 / 3.0) * a2 * k.YB12;
                YC[alpha][alpha] = g.cL * (4.0 / 3.0) * a3 * k.YC11;
                YC[alpha][other] = g.cL * (4.0 / 3.0) * a3 * k.YC12;
                YG[alpha][alpha] = s * g.cL * (2.0 / 3.0) * a2 * k.YG11;
                YG[alpha][other] = s * g.cL * (2.0 / 3.0) * a2 * k.YG12;
                YH[alpha][alpha] = g.cL * (4.0 / 3.0) * a3 * k.YH11;
                YH[alpha][other] = g.cL * (4.0 / 3.0) * a3 * k.YH12;
                YM[alpha][alpha] = g.cL * (10.0 / 9.0) * a3 * k.YM11;
                YM[alpha][other] = g.cL * (10.0 / 9.0) * a3 * k.YM12;
            }
        }
    }
};

}  // namespace lubdyn
