/// \file
/// \brief Contact laws as policies: frictionless springs and Coulomb friction, with or without
/// a critical load (MODEL.md sections 4 and 9), with the contract stated as a concept.
#pragma once

#include <lubdyn/contact/contact_stiffness.hpp>
#include <lubdyn/core/error.hpp>
#include <lubdyn/neighbors/pair_geometry.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <concepts>

namespace lubdyn {

/// \brief Force on particle i from a contact with j (the force on j is its negative).
struct ContactForce {
    Vec3 normal = Vec3::Zero();      ///< along n, repulsive: −k_n ā δ_n n (units F₀)
    Vec3 tangential = Vec3::Zero();  ///< in the tangent plane (units F₀)

    Vec3 total() const { return normal + tangential; }
};

/// \brief A contact law: a per-contact state type, the force for a geometry and state, the
/// springs that resist the contact's motion in that state (for linearly implicit contacts),
/// and the next state after a step (given the tangential sliding displacement at the contact
/// point over that step, and the geometry at its end). `tracks_history` says whether the
/// state carries anything; a law without history keeps no per-contact storage.
/// `has_tangential_spring()` says whether sliding moves the state, and so whether the sliding
/// velocities count in the step (MODEL.md section 6).
template <class L>
concept ContactLaw = std::regular<typename L::State> &&
    requires(const L law, const PairGeometry& g, const typename L::State& s, const Vec3& slide) {
        { law.force(g, s) } -> std::same_as<ContactForce>;
        { law.stiffness(g, s) } -> std::same_as<ContactStiffness>;
        { law.has_tangential_spring() } -> std::convertible_to<bool>;
        { law.next_state(g, s, slide) } -> std::same_as<typename L::State>;
        { L::tracks_history } -> std::convertible_to<bool>;
        law.validate();
    };

/// \brief Normal springs only: F_n = k_n ā δ_n with ā = (a_i + a_j)/2, no tangential state.
struct Frictionless {
    struct State {
        friend constexpr bool operator==(const State&, const State&) = default;
    };
    static constexpr bool tracks_history = false;

    double kn = 1e5;  ///< normal stiffness, units k₀ = 6πη₀aγ̇

    void validate() const { require_positive("kn", kn); }
    static constexpr bool has_tangential_spring() { return false; }

    ContactForce force(const PairGeometry& g, const State&) const {
        return {-kn * 0.5 * (g.ai + g.aj) * (-g.gap) * g.n, Vec3::Zero()};
    }
    ContactStiffness stiffness(const PairGeometry& g, const State&) const { return {kn * 0.5 * (g.ai + g.aj), 0.0}; }
    State next_state(const PairGeometry&, const State&, const Vec3&) const { return {}; }
};

/// \brief Normal spring plus a tangential spring k_t ā ξ_t on the tangential displacement at
/// the contact point, bounded by |F_t| ≤ μ (F_n − F_CL) (the contact slides and ξ_t is rescaled
/// onto the bound). ξ_t is the displacement of j's contact point relative to i's; the spring
/// pulls i along it.
///
/// With a critical load F_CL > 0 (MODEL.md section 9) a contact whose normal spring force F_n is
/// at most F_CL is frictionless and its stretch is reset; F_CL = 0 is plain Coulomb friction.
/// Forces and F_CL share one unit: F₀ = 6πη₀a²γ̇ in a rate-independent run, the force scale
/// otherwise (stiffnesses in F₀/a).
struct Coulomb {
    struct State {
        Vec3 xi = Vec3::Zero();  ///< tangential spring stretch ξ_t (units a)
        friend bool operator==(const State&, const State&) = default;
    };
    static constexpr bool tracks_history = true;

    double kn = 1e5;  ///< normal stiffness, units k₀ = F₀/a
    double kt = 5e4;  ///< tangential stiffness, units k₀
    double mu = 1.0;  ///< friction coefficient
    double critical_load = 0.0;  ///< F_CL, units F₀; friction acts only above it

    void validate() const {
        require_positive("kn", kn);
        require_positive("kt", kt);
        require_non_negative("mu", mu);
        require_non_negative("critical_load", critical_load);
    }
    /// With μ = 0 the stretch is held at zero: the contact is frictionless.
    bool has_tangential_spring() const { return mu > 0.0; }

    ContactForce force(const PairGeometry& g, const State& s) const {
        const double abar = 0.5 * (g.ai + g.aj);
        return {-kn * abar * (-g.gap) * g.n, kt * abar * s.xi};
    }

    /// A contact sticks while its stretch is inside the Coulomb bound; one on the bound
    /// slides freely along its stretch, keeping |F_t| = μ (F_n − F_CL), while sliding across it
    /// turns the force with stiffness k_t ā. A contact at or below the critical load has no
    /// tangential spring.
    ContactStiffness stiffness(const PairGeometry& g, const State& s) const {
        const double abar = 0.5 * (g.ai + g.aj);
        if (!frictional(g)) return {kn * abar, 0.0};
        return {kn * abar, kt * abar, slides(g, s) ? Vec3(s.xi.normalized()) : Vec3(Vec3::Zero())};
    }

    /// Whether the contact carries friction: μ > 0 and F_n above the critical load.
    bool frictional(const PairGeometry& g) const {
        return has_tangential_spring() && kn * 0.5 * (g.ai + g.aj) * (-g.gap) > critical_load;
    }

    /// Whether the contact's tangential force is on the Coulomb bound (it slides); a stretch of
    /// zero length does not slide.
    bool slides(const PairGeometry& g, const State& s) const {
        const double length = s.xi.norm();
        return frictional(g) && length > 0.0 && length >= (1.0 - 1e-9) * sliding_stretch(g);
    }

    State next_state(const PairGeometry& g, const State& s, const Vec3& slide) const {
        if (!frictional(g)) return {};  // below the critical load the stretch is reset
        // Keep the stretch in the new tangent plane with its length (the pair rotates).
        Vec3 xi = s.xi + slide;
        const double length = xi.norm();
        xi -= xi.dot(g.n) * g.n;
        if (const double in_plane = xi.norm(); in_plane > 0.0) xi *= length / in_plane;
        // Coulomb bound: slide onto |k_t ā ξ| = μ (k_n ā δ_n − F_CL).
        const double bound = sliding_stretch(g);
        if (const double l = xi.norm(); l > bound) xi *= bound / l;
        return {xi};
    }

    /// The stretch |ξ_t| at the Coulomb bound, μ (k_n ā δ_n − F_CL) / (k_t ā) (units a), 0 at
    /// or below the critical load.
    double sliding_stretch(const PairGeometry& g) const {
        return std::max(0.0, mu * kn * (-g.gap) / kt - mu * critical_load / (kt * 0.5 * (g.ai + g.aj)));
    }
};

static_assert(ContactLaw<Frictionless>);
static_assert(ContactLaw<Coulomb>);

/// \brief A law whose springs exert no torque, known at compile time (its
/// `has_tangential_spring()` is a constant `false`): its stiffness K_C couples no rotation.
template <class L>
concept TorqueFreeContactLaw = ContactLaw<L> && requires { requires !L::has_tangential_spring(); };

static_assert(TorqueFreeContactLaw<Frictionless>);
static_assert(!TorqueFreeContactLaw<Coulomb>);

/// \brief Tangential velocity of j's contact point relative to i's, for the relative
/// velocity du = U_j − U_i (the image's, with its affine part) and angular velocities;
/// lever arms a_i n and −a_j n.
inline Vec3 sliding_velocity(const PairGeometry& g, const Vec3& du, const Vec3& omega_i, const Vec3& omega_j) {
    const Vec3 v = du - (g.aj * omega_j + g.ai * omega_i).cross(g.n);
    return v - v.dot(g.n) * g.n;
}

}  // namespace lubdyn
