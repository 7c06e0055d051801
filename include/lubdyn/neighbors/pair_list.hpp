/// \file
/// \brief Verlet pair list with a skin over a Lees–Edwards box.
#pragma once

#include <lubdyn/box/lees_edwards_box.hpp>
#include <lubdyn/neighbors/cell_list.hpp>
#include <lubdyn/neighbors/pair.hpp>

#include <algorithm>
#include <cmath>
#include <span>
#include <sstream>
#include <vector>

namespace lubdyn {

/// \brief Parameters of the pair list (lengths in units of a).
struct PairListParams {
    /// Interaction range as a reduced gap: a pair interacts while ξ = 2h/(a_i + a_j) < max_gap.
    double max_gap = 0.5;
    /// Extra distance kept in the list so that it survives several steps.
    double skin = 0.3;
};

/// \brief Pairs i < j whose nearest images lie within (a_i + a_j)(1 + ξ_max/2) + skin.
///
/// The list is rebuilt only when the motion since the last build could have brought a new
/// pair into range. Under shear a pair's separation changes by the affine part Δγ r_y plus
/// the non-affine displacements n_i = d_i − Δγ (y_i − L_y/2) e_x of both particles. A pair
/// that was outside cut-off + skin at the build and is inside the cut-off now moved by at
/// least the skin, which needs 2 max|n| (1 + |Δγ|) + |Δγ| r_max ≥ skin (r_max the largest
/// cut-off), so the list is rebuilt when that bound reaches the skin, and not before.
/// Pairs are sorted by (i, j).
template <int D>
class PairList {
public:
    explicit PairList(PairListParams params = {}) : params_(params) {
        require_non_negative("max_gap", params.max_gap);
        require_positive("skin", params.skin);
    }

    /// \brief Distance below which pair (a_i, a_j) interacts, without the skin.
    double cutoff(double ai, double aj) const { return (ai + aj) * (1.0 + 0.5 * params_.max_gap); }

    /// \brief Builds the list from scratch. Positions must be wrapped into `box`.
    /// \throws InvalidParameter if a box length is not larger than twice the largest
    /// cut-off plus skin, where the nearest image would not be unique.
    void build(const LeesEdwardsBox<D>& box, std::span<const Vec3> positions,
               std::span<const double> radii) {
        const double amax = radii.empty() ? 0.0 : *std::max_element(radii.begin(), radii.end());
        max_cutoff_ = cutoff(amax, amax);
        const double reach = max_cutoff_ + params_.skin;
        for (int k = 0; k < D; ++k) {
            if (box.lengths()[k] <= 2.0 * reach) {
                std::ostringstream allowed;
                allowed << "> 2 × (largest cut-off + skin) = " << 2.0 * reach;
                const char* names[] = {"box Lx", "box Ly", "box Lz"};
                require_parameter(false, names[k], box.lengths()[k], allowed.str());
            }
        }
        cells_.build(box, positions, reach);
        pairs_.clear();
        cells_.for_each_candidate([&](std::uint32_t i, std::uint32_t j) {
            const double r = box.separation(positions[i], positions[j]).norm();
            if (r < cutoff(radii[i], radii[j]) + params_.skin) pairs_.push_back({i, j});
        });
        // Candidates come in increasing i; sorting each run of equal i orders the whole list.
        for (auto first = pairs_.begin(); first != pairs_.end();) {
            auto last = std::find_if(first, pairs_.end(), [&](const Pair& p) { return p.i != first->i; });
            std::sort(first, last);
            first = last;
        }
        reference_.assign(positions.begin(), positions.end());
        reference_strain_ = box.signed_strain();
        ++builds_;
    }

    /// \brief Whether motion since the last build may have brought a new pair into range.
    bool needs_rebuild(const LeesEdwardsBox<D>& box, std::span<const Vec3> positions) const {
        if (reference_.size() != positions.size()) return true;
        const double dgamma = box.signed_strain() - reference_strain_;  // the net affine map's, also through reversals
        const double dstrain = std::abs(dgamma);
        double max_nonaffine2 = 0.0;
        for (std::size_t p = 0; p < positions.size(); ++p) {
            Vec3 d = box.separation(reference_[p], positions[p]);
            d.x() -= dgamma * (reference_[p].y() - 0.5 * box.lengths().y());
            max_nonaffine2 = std::max(max_nonaffine2, d.squaredNorm());
        }
        const double bound = 2.0 * std::sqrt(max_nonaffine2) * (1.0 + dstrain) + dstrain * max_cutoff_;
        return bound >= params_.skin;
    }

    /// \brief Rebuilds if needed; returns whether it did.
    bool update(const LeesEdwardsBox<D>& box, std::span<const Vec3> positions,
                std::span<const double> radii) {
        if (!needs_rebuild(box, positions)) return false;
        build(box, positions, radii);
        return true;
    }

    /// \brief The pairs, sorted by (i, j); valid until the next rebuild.
    std::span<const Pair> pairs() const { return pairs_; }
    /// \brief How many times the list was built.
    std::size_t builds() const { return builds_; }
    /// \brief The parameters.
    const PairListParams& params() const { return params_; }

private:
    PairListParams params_;
    CellList<D> cells_;
    std::vector<Pair> pairs_;
    std::vector<Vec3> reference_;
    double reference_strain_ = 0.0;
    double max_cutoff_ = 0.0;
    std::size_t builds_ = 0;
};

}  // namespace lubdyn
