/// \file
/// \brief Cell list over a Lees–Edwards box: candidate pairs within a cut-off.
#pragma once

#include <lubdyn/box/lees_edwards_box.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

namespace lubdyn {

/// \brief Bins particles in cells at least `cell_size` wide and enumerates every pair i < j
/// whose nearest image may lie within that distance.
///
/// Across the sheared y boundary the neighbouring row of cells is shifted in x by the current
/// offset, so the stencil there spans the cells that the shifted row overlaps. Small boxes
/// (fewer than three cells along a direction) are handled by removing repeated cells from a
/// stencil, so no pair is visited twice.
template <int D>
class CellList {
public:
    /// \brief Bins `positions` (already wrapped into `box`).
    void build(const LeesEdwardsBox<D>& box, std::span<const Vec3> positions, double cell_size) {
        const Vec3& L = box.lengths();
        for (int k = 0; k < 3; ++k) {
            count_[k] = k < D ? std::max(1, static_cast<int>(std::floor(L[k] / cell_size))) : 1;
            width_[k] = k < D ? L[k] / count_[k] : 1.0;
        }
        const std::size_t ncells = static_cast<std::size_t>(count_[0]) * count_[1] * count_[2];
        start_.assign(ncells + 1, 0);
        cell_of_.resize(positions.size());
        for (std::size_t p = 0; p < positions.size(); ++p) {
            cell_of_[p] = cell_index(positions[p]);
            ++start_[cell_of_[p] + 1];
        }
        for (std::size_t c = 0; c < ncells; ++c) start_[c + 1] += start_[c];
        members_.resize(positions.size());
        std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
        for (std::size_t p = 0; p < positions.size(); ++p) {
            members_[fill[cell_of_[p]]++] = static_cast<std::uint32_t>(p);
        }
        build_stencils(box);
    }

    /// \brief Calls `f(i, j)` once for every candidate pair i < j, in increasing i.
    template <class F>
    void for_each_candidate(F&& f) const {
        for (std::uint32_t i = 0; i < cell_of_.size(); ++i) {
            const std::uint32_t c = cell_of_[i];
            for (std::uint32_t s = stencil_start_[c]; s < stencil_start_[c + 1]; ++s) {
                const std::uint32_t cj = stencil_[s];
                for (std::uint32_t m = start_[cj]; m < start_[cj + 1]; ++m) {
                    if (members_[m] > i) f(i, members_[m]);
                }
            }
        }
    }

private:
    int wrap_index(int k, int axis) const {
        const int n = count_[axis];
        return ((k % n) + n) % n;
    }

    std::uint32_t cell_index(const Vec3& r) const {
        int idx[3] = {0, 0, 0};
        for (int k = 0; k < D; ++k) {
            idx[k] = std::min(count_[k] - 1, static_cast<int>(r[k] / width_[k]));
        }
        return flat(idx[0], idx[1], idx[2]);
    }

    std::uint32_t flat(int ix, int iy, int iz) const {
        return static_cast<std::uint32_t>((iz * count_[1] + iy) * count_[0] + ix);
    }

    // For every cell, the distinct cells that can hold a neighbour within one cell width.
    void build_stencils(const LeesEdwardsBox<D>& box) {
        const std::size_t ncells = start_.size() - 1;
        stencil_start_.assign(ncells + 1, 0);
        stencil_.clear();
        std::vector<std::uint32_t> cells;
        const int zrange = D == 3 ? 1 : 0;
        for (int iz = 0; iz < count_[2]; ++iz) {
            for (int iy = 0; iy < count_[1]; ++iy) {
                for (int ix = 0; ix < count_[0]; ++ix) {
                    cells.clear();
                    for (int dy = -1; dy <= 1; ++dy) {
                        const int jy = iy + dy;
                        // Crossing the top (bottom) boundary reaches a row shifted by +(−) offset.
                        const int crossing = jy >= count_[1] ? 1 : (jy < 0 ? -1 : 0);
                        const double shift = crossing * box.offset() / width_[0];
                        const int xlo = static_cast<int>(std::floor(ix - 1 - shift));
                        const int xhi = static_cast<int>(std::floor(ix + 2 - shift));
                        for (int jx = xlo; jx <= xhi; ++jx) {
                            if (crossing == 0 && (jx < ix - 1 || jx > ix + 1)) continue;
                            for (int dz = -zrange; dz <= zrange; ++dz) {
                                cells.push_back(flat(wrap_index(jx, 0), wrap_index(jy, 1),
                                                     wrap_index(iz + dz, 2)));
                            }
                        }
                    }
                    std::sort(cells.begin(), cells.end());
                    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
                    stencil_.insert(stencil_.end(), cells.begin(), cells.end());
                    stencil_start_[flat(ix, iy, iz) + 1] = static_cast<std::uint32_t>(stencil_.size());
                }
            }
        }
    }

    int count_[3] = {1, 1, 1};
    double width_[3] = {1.0, 1.0, 1.0};
    std::vector<std::uint32_t> start_;    // first member of each cell, CSR style
    std::vector<std::uint32_t> members_;  // particle indices grouped by cell
    std::vector<std::uint32_t> cell_of_;
    std::vector<std::uint32_t> stencil_start_;
    std::vector<std::uint32_t> stencil_;
};

}  // namespace lubdyn
