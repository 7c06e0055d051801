/// \file
/// \brief Per-pair normal forces and their N₁ contributions, and their angular
/// distributions (MODEL.md section 7; the reference paper's snapshot and angular figures).
#pragma once

#include <lubdyn/stress/stress.hpp>

#include <algorithm>
#include <numbers>
#include <span>
#include <string>
#include <vector>

namespace lubdyn {

/// \brief One interacting pair's normal force and its contribution to Ñ₁.
struct PairNormalForce {
    Pair pair;
    Vec3 r;               ///< r_j − r_i through the nearest image (units a)
    double normal_force;  ///< F̄_ij: normal part of the total pair force, > 0 repulsive (units F₀)
    double n1;            ///< Ñ₁^(ij) = −V⁻¹ r F̄ (n_x² − n_y²), units η₀γ̇
    double theta;         ///< angle of the flow-plane projection of n from the compression axis, [0, π)
};

/// \brief Angle in [0, π) between the flow-plane projection of n and the compression axis
/// of simple shear, (1, −1)/√2; 0 means along the compression axis.
inline double compression_angle(const Vec3& n) {
    double t = std::atan2(n.y(), n.x()) + 0.25 * std::numbers::pi;
    t = std::fmod(t, std::numbers::pi);
    return t < 0.0 ? t + std::numbers::pi : t;
}

/// \brief F̄ and Ñ₁ of every lubricated or touching pair of a state, with the total pair force
/// (lubrication for V_H + V_C and E∞, plus the contact spring and the pair force beside the
/// contacts, `pair_force(pair, geometry)`, none by default) as in the reduced stress σ̃; a pair
/// beyond lubrication range counts where its pair force acts.
template <int D, LubricationModel M, class ContactForceOf, class PairForceOf = NoPairForces>
std::vector<PairNormalForce> pair_normal_forces(const Lubrication<M>& lub, const LeesEdwardsBox<D>& box,
                                                std::span<const Vec3> positions, std::span<const double> radii,
                                                std::span<const Pair> pairs, const Eigen::VectorXd& velocity,
                                                ContactForceOf&& contact_force, PairForceOf&& pair_force = {}) {
    const Mat3 E = box.rate_of_strain();
    const double scale = 6.0 * std::numbers::pi / box.volume();
    std::vector<PairNormalForce> out;
    auto add = [&](const Pair& p, const PairGeometry& g, const Vec3& f) {
        const double fbar = -f.dot(g.n);
        const double n1 = -scale * g.distance * fbar * (g.n.x() * g.n.x() - g.n.y() * g.n.y());
        // The angle in the flow's frame: mirrored in x while the flow is reversed.
        out.push_back({p, g.r, fbar, n1, compression_angle(Vec3(box.direction() * g.n.x(), g.n.y(), g.n.z()))});
    };
    for_each_lubricated_pair(lub, box, positions, radii, pairs,
                             [&](std::size_t k, const PairGeometry& g, const PairLubrication<M>& op) {
        Vec3 f = op.force(0, pair_motion<D>(velocity, pairs[k]), E).template head<3>() + pair_force(pairs[k], g);
        if (g.in_contact()) f += contact_force(pairs[k], g).total();
        add(pairs[k], g, f);
    });
    if constexpr (!std::is_same_v<std::decay_t<PairForceOf>, NoPairForces>) {
        for (const Pair& p : pairs) {
            const PairGeometry g = pair_geometry(box, positions, radii, p);
            if (lub.active(g.reduced_gap)) continue;
            if (const Vec3 f = pair_force(p, g); f != Vec3::Zero()) add(p, g, f);
        }
        std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.pair.key() < b.pair.key(); });
    }
    return out;
}

/// \brief `pair_normal_forces` of a simulation's current state.
template <class Sim>
std::vector<PairNormalForce> pair_normal_forces_of(const Sim& sim) {
    return pair_normal_forces(sim.lubrication(), sim.box(), sim.positions(), sim.radii(), sim.pairs(), sim.velocity(),
                              contact_forces_of(sim), pair_forces_of(sim));
}

/// \brief Time-averaged angular distributions over θ ∈ [0, π) in equal bins: the mean normal
/// force ⟨F̄(θ)⟩ of the pairs in a bin, and the bin's share of Ñ₁ relative to σ_xy,
/// Ñ₁(θ)/σ = ⟨Σ_bin Ñ₁^(ij)⟩ / ⟨σ_xy⟩.
class AngularDistribution {
public:
    explicit AngularDistribution(int bins = 36)
        : force_(static_cast<std::size_t>(bins), 0.0), count_(force_.size(), 0.0), n1_(force_.size(), 0.0) {
        require_parameter(bins > 0, "bins", bins, "> 0");
    }

    /// \brief Adds a state's pairs with weight dt (its step length) and its shear stress σ_xy.
    void add(const std::vector<PairNormalForce>& pairs, double sigma_xy, double dt) {
        for (const auto& p : pairs) {
            const auto b = std::min(force_.size() - 1, static_cast<std::size_t>(p.theta / std::numbers::pi * force_.size()));
            force_[b] += p.normal_force * dt;
            count_[b] += dt;
            n1_[b] += p.n1 * dt;
        }
        sigma_ += sigma_xy * dt;
        weight_ += dt;
    }

    int bins() const { return static_cast<int>(force_.size()); }
    /// \brief Centre of bin b (radians).
    double theta(int b) const { return (b + 0.5) * std::numbers::pi / bins(); }
    /// \brief ⟨F̄⟩ of the pairs in bin b (units F₀); 0 for an empty bin.
    double mean_normal_force(int b) const { return count_[b] > 0 ? force_[b] / count_[b] : 0.0; }
    /// \brief Time-averaged number of pairs in bin b.
    double mean_pairs(int b) const { return weight_ > 0 ? count_[b] / weight_ : 0.0; }
    /// \brief Ñ₁(θ)/σ of bin b.
    double n1_over_sigma(int b) const { return sigma_ != 0.0 ? n1_[b] / sigma_ : 0.0; }
    double weight() const { return weight_; }

    /// \brief Everything the distributions hold, as numbers (for a checkpoint).
    std::vector<double> state() const {
        std::vector<double> s = {static_cast<double>(bins()), sigma_, weight_};
        for (const auto* v : {&force_, &count_, &n1_}) s.insert(s.end(), v->begin(), v->end());
        return s;
    }

    /// \brief Continues from a `state()` with the same number of bins.
    /// \throws InvalidParameter if it is not one.
    void restore(std::span<const double> s) {
        const auto b = force_.size();
        require_parameter(s.size() == 3 + 3 * b && s[0] == static_cast<double>(b), "angular distribution state", s.size(),
                          "the state of a distribution over " + std::to_string(b) + " bins");
        sigma_ = s[1];
        weight_ = s[2];
        auto at = s.begin() + 3;
        for (auto* v : {&force_, &count_, &n1_}) {
            std::copy(at, at + static_cast<std::ptrdiff_t>(b), v->begin());
            at += static_cast<std::ptrdiff_t>(b);
        }
    }

private:
    std::vector<double> force_, count_, n1_;
    double sigma_ = 0.0, weight_ = 0.0;
};

}  // namespace lubdyn
