/// \file
/// \brief Assembly of R_FU = R_drag + Σ R_pair and of the strain forcing R_FE : E∞.
#pragma once

#include <lubdyn/core/error.hpp>
#include <lubdyn/core/parallel.hpp>
#include <lubdyn/hydro/pair_operators.hpp>
#include <lubdyn/hydro/resistance_matrix.hpp>
#include <lubdyn/neighbors/pair_geometry.hpp>

#include <algorithm>
#include <span>
#include <vector>

namespace lubdyn {

/// \brief The lubrication of a pair in range (`lub.active(g.reduced_gap)`).
template <LubricationModel M>
PairLubrication<M> pair_lubrication(const Lubrication<M>& lub, const PairGeometry& g) {
    return PairLubrication<M>(g.n, PairScalars<M>(g.ai, g.aj, lub.gap_functions(g.reduced_gap)));
}

/// \brief Calls `f(pair_index, geometry, lubrication)` for every pair in lubrication range
/// (ξ < ξ_max, contacts included): the loop that forces and stress share (the assembly has its
/// own, which also overwrites the blocks of the pairs out of range).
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

/// \brief The threads of the assembly's pass over the pairs, and the sums of the diagonal
/// blocks and of R_FE : E∞ of each thread after the first (two particles' pairs share a
/// diagonal block, not a pair block), kept between assemblies so that one of the same size
/// allocates nothing. One thread keeps nothing.
template <int D>
class AssemblyThreads {
public:
    /// Fewer pairs than this per thread do not pay for starting one (docs/benchmarks.md).
    static constexpr std::size_t min_pairs_per_thread = 1024;

    /// \throws InvalidParameter unless threads ≥ 1.
    explicit AssemblyThreads(int threads = 1) : threads_(threads) {
        require_parameter(threads >= 1, "threads", threads, ">= 1");
    }
    int threads() const { return threads_; }

    /// The assembly's: a thread's sums, dofs² per particle (column-major) and dofs per particle,
    /// from particle `first` on.
    struct Sums {
        Eigen::VectorXd diagonal, strain_force;
        std::size_t first = 0;
    };
    std::vector<Sums> sums;  ///< per thread after the first

private:
    int threads_;
};

/// \brief Writes R_FU for the configuration into `R` (pattern from `pairs`, kept when they are
/// unchanged) and R_FE : E into `strain_force` (dofs per particle), and hands each lubricated
/// pair to `visit(pair_index, geometry, lubrication)`, so that what else needs the pairs'
/// lubrication of this configuration takes it from the same pass.
///
/// With `threads.threads()` > 1 the pairs are shared out in contiguous ranges and `visit` is called
/// from all threads at once, once per pair: it may write only what belongs to its pair. Each
/// thread writes its pairs' blocks of R; the diagonal blocks, which particles' pairs share, go
/// into R from the first thread and into the others' own sums, added after the pass, so R
/// differs from one thread's in the last bits of the diagonal (and does not change from run to
/// run at a given count).
template <int D, LubricationModel M, class Visit>
void assemble_resistance(const Lubrication<M>& lub, const LeesEdwardsBox<D>& box,
                         std::span<const Vec3> positions, std::span<const double> radii,
                         std::span<const Pair> pairs, const Mat3& E, ResistanceMatrix<D>& R,
                         Eigen::VectorXd& strain_force, Visit&& visit, AssemblyThreads<D>& threads) {
    constexpr int dofs = Dim<D>::dofs;
    using Block = typename ResistanceMatrix<D>::Block;
    const std::size_t n = positions.size();
    R.set_pattern(n, pairs);
    strain_force.setZero(static_cast<Eigen::Index>(n * dofs));
    if constexpr (!Lubrication<M>::lubricated) {  // R_FU is the drag, R_FE : E∞ = 0
        R.set_zero();
        for (std::size_t i = 0; i < n; ++i) R.add_diagonal(i, drag_block<D>(radii[i]));
        return;
    }
    const int count = threads_for(pairs.size(), AssemblyThreads<D>::min_pairs_per_thread, threads.threads());
    threads.sums.resize(static_cast<std::size_t>(count - 1));
    // Every block is written once, not zeroed first: a pass over R's memory instead of three.
    parallel_ranges(pairs.size(), count, [&](std::size_t begin, std::size_t end, int thread) {
        double* diagonal = nullptr;
        double* force = strain_force.data();
        if (thread == 0) {
            for (std::size_t i = 0; i < n; ++i) R.set_diagonal(i, drag_block<D>(radii[i]));
        } else {  // pairs are sorted by i, and i < j: the range touches particles from its first i on
            auto& sums = threads.sums[static_cast<std::size_t>(thread - 1)];
            sums.first = pairs[begin].i;
            sums.diagonal.resize(static_cast<Eigen::Index>(n * dofs * dofs));
            sums.strain_force.resize(static_cast<Eigen::Index>(n * dofs));
            sums.diagonal.tail(static_cast<Eigen::Index>((n - sums.first) * dofs * dofs)).setZero();
            sums.strain_force.tail(static_cast<Eigen::Index>((n - sums.first) * dofs)).setZero();
            diagonal = sums.diagonal.data();
            force = sums.strain_force.data();
        }
        auto add_diagonal = [&](std::size_t i, const Block& b) {
            if (diagonal) Eigen::Map<Block>(diagonal + i * dofs * dofs) += b;
            else R.add_diagonal(i, b);
        };
        for (std::size_t k = begin; k < end; ++k) {
            const Pair& p = pairs[k];
            const PairGeometry g = pair_geometry(box, positions, radii, p);
            if (!lub.active(g.reduced_gap)) {
                R.set_pair(k, Block::Zero());
                continue;
            }
            const PairLubrication<M> op = pair_lubrication(lub, g);
            add_diagonal(p.i, restrict_block<D>(op.block(0, 0)));
            add_diagonal(p.j, restrict_block<D>(op.block(1, 1)));
            R.set_pair(k, restrict_block<D>(op.block(0, 1)));
            const std::size_t idx[2] = {p.i, p.j};
            for (int alpha = 0; alpha < 2; ++alpha) {
                const Vec6 fe = op.strain_force(alpha, E);
                for (int c = 0; c < dofs; ++c) force[idx[alpha] * dofs + c] += fe[dof_component<D>(c)];
            }
            visit(k, g, op);
        }
    });
    for (const auto& sums : threads.sums) {
        for (std::size_t i = sums.first; i < n; ++i) R.add_diagonal(i, Eigen::Map<const Block>(sums.diagonal.data() + i * dofs * dofs));
        const auto tail = static_cast<Eigen::Index>((n - sums.first) * dofs);
        strain_force.tail(tail) += sums.strain_force.tail(tail);
    }
}

/// \brief The same on one thread.
template <int D, LubricationModel M, class Visit = NoPairVisit>
void assemble_resistance(const Lubrication<M>& lub, const LeesEdwardsBox<D>& box,
                         std::span<const Vec3> positions, std::span<const double> radii,
                         std::span<const Pair> pairs, const Mat3& E, ResistanceMatrix<D>& R,
                         Eigen::VectorXd& strain_force, Visit&& visit = {}) {
    AssemblyThreads<D> one;
    assemble_resistance(lub, box, positions, radii, pairs, E, R, strain_force, visit, one);
}

}  // namespace lubdyn
