/// \file
/// \brief Assembly of R_FU = R_drag + Σ R_pair and of the strain forcing R_FE : E∞.
#pragma once

#include <lubdyn/hydro/pair_operators.hpp>
#include <lubdyn/hydro/resistance_matrix.hpp>
#include <lubdyn/neighbors/pair_geometry.hpp>

#include <span>

namespace lubdyn {

/// \brief The lubrication of a pair in range (`lub.active(g.reduced_gap)`).
template <LubricationModel M>
PairLubrication<M> pair_lubrication(const Lubrication<M>& lub, const PairGeometry& g) {
    return PairLubrication<M>(g.n, PairScalars<M>(g.ai, g.aj, lub.gap_functions(g.reduced_gap)));
}

/// \brief Calls `f(pair_index, geometry, lubrication)` for every pair in lubrication range
/// (ξ < ξ_max, contacts included). The one loop that assembly, forces and stress share.
template <int D, LubricationModel M, class F>
void for_each_lubricated_pair(const Lubrication<M>& lub, const LeesEdwardsBox<D>& box,
                              std::span<const Vec3> positions, std::span<const double> radii,
                              std::span<const Pair> pairs, F&& f) {
    for (std::size_t k = 0; k < pairs.size(); ++k) {
        const PairGeometry g = pair_geometry(box, positions, radii, pairs[k]);
        if (!lub.active(g.reduced_gap)) continue;
        f(k, g, pair_lubrication(lub, g));
    }
}

/// \brief The dofs × dofs part of a 6×6 block that a D-dimensional particle carries.
template <int D>
typename ResistanceMatrix<D>::Block restrict_block(const Mat6& b) {
    typename ResistanceMatrix<D>::Block r;
    for (int p = 0; p < Dim<D>::dofs; ++p) {
        for (int q = 0; q < Dim<D>::dofs; ++q) r(p, q) = b(dof_component<D>(p), dof_component<D>(q));
    }
    return r;
}

/// \brief One-body Stokes drag of a sphere of radius a: a for translation, (4/3)a³ for
/// rotation, in units of 6πη₀ (MODEL.md section 2).
template <int D>
typename ResistanceMatrix<D>::Block drag_block(double a) {
    Vec6 d;
    d << a, a, a, 4.0 / 3.0 * a * a * a, 4.0 / 3.0 * a * a * a, 4.0 / 3.0 * a * a * a;
    return restrict_block<D>(Mat6(d.asDiagonal()));
}

/// \brief A visitor of the assembly's lubricated pairs that does nothing.
struct NoPairVisit {
    template <class... A>
    constexpr void operator()(const A&...) const {}
};

/// \brief Writes R_FU for the configuration into `R` (pattern from `pairs`, kept when they are
/// unchanged) and R_FE : E into `strain_force` (dofs per particle), and hands each lubricated
/// pair to `visit(pair_index, geometry, lubrication)`, so that what else needs the pairs'
/// lubrication of this configuration takes it from the same pass.
template <int D, LubricationModel M, class Visit = NoPairVisit>
void assemble_resistance(const Lubrication<M>& lub, const LeesEdwardsBox<D>& box,
                         std::span<const Vec3> positions, std::span<const double> radii,
                         std::span<const Pair> pairs, const Mat3& E, ResistanceMatrix<D>& R,
                         Eigen::VectorXd& strain_force, Visit&& visit = {}) {
    constexpr int dofs = Dim<D>::dofs;
    R.set_pattern(positions.size(), pairs);
    R.set_zero();
    strain_force.setZero(static_cast<Eigen::Index>(positions.size() * dofs));
    for (std::size_t i = 0; i < positions.size(); ++i) R.add_diagonal(i, drag_block<D>(radii[i]));
    if constexpr (!Lubrication<M>::lubricated) return;  // R_FU is the drag, R_FE : E∞ = 0
    for_each_lubricated_pair(lub, box, positions, radii, pairs,
                             [&](std::size_t k, const PairGeometry& g, const PairLubrication<M>& op) {
        const Pair& p = pairs[k];
        R.add_diagonal(p.i, restrict_block<D>(op.block(0, 0)));
        R.add_diagonal(p.j, restrict_block<D>(op.block(1, 1)));
        R.add_pair(k, restrict_block<D>(op.block(0, 1)));
        const std::size_t idx[2] = {p.i, p.j};
        for (int alpha = 0; alpha < 2; ++alpha) {
            const Vec6 fe = op.strain_force(alpha, E);
            for (int c = 0; c < dofs; ++c) strain_force[idx[alpha] * dofs + c] += fe[dof_component<D>(c)];
        }
        visit(k, g, op);
    });
}

}  // namespace lubdyn
