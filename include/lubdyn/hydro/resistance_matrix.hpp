/// \file
/// \brief The sparse symmetric resistance matrix R_FU in upper-triangle block storage.
#pragma once

#include <lubdyn/core/flow.hpp>
#include <lubdyn/core/parallel.hpp>
#include <lubdyn/neighbors/pair.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

namespace lubdyn {

/// \brief A symmetric matrix by its upper triangle in compressed sparse columns (0-based,
/// sorted row indices), the layout CHOLMOD (stype = 1) and Eigen (`Upper`) read directly.
struct SymmetricCsc {
    int n = 0;
    /// Size of the dense diagonal blocks the unknowns come in (a particle's dofs), for block
    /// preconditioners; n is a multiple of it.
    int block = 1;
    std::vector<int> colptr;
    std::vector<int> rowind;
    std::vector<double> values;
};

/// \brief y = A x for a symmetric matrix stored by its upper triangle, into y (not aliasing x).
inline void multiply(const SymmetricCsc& a, Eigen::Ref<const Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> y) {
    y.setZero();
    for (int c = 0; c < a.n; ++c) {
        double yc = 0.0;
        const double xc = x[c];
        for (int k = a.colptr[c]; k < a.colptr[c + 1]; ++k) {
            const int r = a.rowind[k];
            y[r] += a.values[k] * xc;
            if (r != c) yc += a.values[k] * x[r];
        }
        y[c] += yc;
    }
}

/// \brief y = A x for a symmetric matrix stored by its upper triangle.
inline Eigen::VectorXd multiply(const SymmetricCsc& a, const Eigen::VectorXd& x) {
    Eigen::VectorXd y(a.n);
    multiply(a, x, y);
    return y;
}

/// \brief R_FU for D dimensions: a dofs × dofs block per particle (6 in 3D, 3 in 2D) and one
/// per pair, upper triangle only.
///
/// The pattern follows the pair list: when the pairs are unchanged only values are rewritten,
/// and `pattern_version()` stays the same, so a solver keeps its symbolic analysis.
template <int D>
class ResistanceMatrix {
public:
    static constexpr int dofs = Dim<D>::dofs;
    using Block = Eigen::Matrix<double, dofs, dofs>;

    /// \brief Sets the pattern for `n_particles` and these pairs (sorted by (i, j));
    /// returns whether it changed.
    bool set_pattern(std::size_t n_particles, std::span<const Pair> pairs) {
        if (version_ > 0 && n_particles == n_particles_ && pairs.size() == pairs_.size() &&
            std::equal(pairs.begin(), pairs.end(), pairs_.begin())) {
            return false;
        }
        n_particles_ = n_particles;
        pairs_.assign(pairs.begin(), pairs.end());
        std::vector<int> upper(n_particles, 0);  // pair blocks above the diagonal, per column block
        slot_.resize(pairs.size());
        for (std::size_t k = 0; k < pairs.size(); ++k) slot_[k] = upper[pairs[k].j]++;
        upper_ = upper;

        auto& m = csc_;
        m.n = static_cast<int>(n_particles * dofs);
        m.block = dofs;
        m.colptr.assign(m.n + 1, 0);
        for (std::size_t j = 0; j < n_particles; ++j) {
            for (int q = 0; q < dofs; ++q) {
                const std::size_t c = j * dofs + q;
                m.colptr[c + 1] = m.colptr[c] + dofs * upper[j] + q + 1;
            }
        }
        m.rowind.resize(m.colptr.back());
        // Row indices: the pair blocks in increasing i, then the diagonal block's upper part.
        std::vector<int> filled(n_particles, 0);
        for (const Pair& p : pairs) {
            for (int q = 0; q < dofs; ++q) {
                const int base = m.colptr[p.j * dofs + q] + dofs * filled[p.j];
                for (int r = 0; r < dofs; ++r) m.rowind[base + r] = static_cast<int>(p.i * dofs + r);
            }
            ++filled[p.j];
        }
        for (std::size_t j = 0; j < n_particles; ++j) {
            for (int q = 0; q < dofs; ++q) {
                const int base = m.colptr[j * dofs + q] + dofs * upper[j];
                for (int r = 0; r <= q; ++r) m.rowind[base + r] = static_cast<int>(j * dofs + r);
            }
        }
        m.values.assign(m.rowind.size(), 0.0);
        ++version_;
        return true;
    }

    /// \brief Zeroes every value, keeping the pattern.
    void set_zero() { std::fill(csc_.values.begin(), csc_.values.end(), 0.0); }

    /// \brief Adds the upper triangle of a diagonal block of particle i.
    void add_diagonal(std::size_t i, const Block& b) { diagonal<true>(i, b); }
    /// \brief Overwrites the upper triangle of the diagonal block of particle i.
    void set_diagonal(std::size_t i, const Block& b) { diagonal<false>(i, b); }

    /// \brief Adds the block (i, j) of the pair at `pair_index` in the pattern's pair list.
    void add_pair(std::size_t pair_index, const Block& b) { pair<true>(pair_index, b); }
    /// \brief Overwrites the block (i, j) of the pair at `pair_index`.
    void set_pair(std::size_t pair_index, const Block& b) { pair<false>(pair_index, b); }

    /// \brief Copies the values of a matrix of the same pattern, on up to `threads` threads (one
    /// per 2¹⁸ values, 2 MB, which copy in far longer than a thread takes to start).
    void copy_values(const ResistanceMatrix& other, int threads = 1) {
        const double* from = other.csc_.values.data();
        double* to = csc_.values.data();
        const std::size_t n = csc_.values.size();
        parallel_ranges(n, threads_for(n, std::size_t{1} << 18, threads), [&](std::size_t begin, std::size_t end, int) {
            std::copy(from + begin, from + end, to + begin);
        });
    }

    /// \brief y = R x, using the symmetry of the stored upper triangle.
    Eigen::VectorXd multiply(const Eigen::VectorXd& x) const { return lubdyn::multiply(csc_, x); }

    /// \brief The full matrix, dense (for tests and small systems).
    Eigen::MatrixXd dense() const {
        Eigen::MatrixXd a = Eigen::MatrixXd::Zero(csc_.n, csc_.n);
        for (int c = 0; c < csc_.n; ++c) {
            for (int k = csc_.colptr[c]; k < csc_.colptr[c + 1]; ++k) {
                a(csc_.rowind[k], c) = a(c, csc_.rowind[k]) = csc_.values[k];
            }
        }
        return a;
    }

    const SymmetricCsc& csc() const { return csc_; }
    std::size_t particles() const { return n_particles_; }
    std::span<const Pair> pairs() const { return pairs_; }
    /// \brief Incremented whenever the pattern changes.
    std::uint64_t pattern_version() const { return version_; }

private:
    template <bool Add>
    void diagonal(std::size_t i, const Block& b) {
        for (int q = 0; q < dofs; ++q) {
            const int base = csc_.colptr[i * dofs + q] + dofs * upper_[i];
            for (int r = 0; r <= q; ++r) write<Add>(csc_.values[base + r], b(r, q));
        }
    }

    template <bool Add>
    void pair(std::size_t pair_index, const Block& b) {
        const Pair& p = pairs_[pair_index];
        for (int q = 0; q < dofs; ++q) {
            const int base = csc_.colptr[p.j * dofs + q] + dofs * slot_[pair_index];
            for (int r = 0; r < dofs; ++r) write<Add>(csc_.values[base + r], b(r, q));
        }
    }

    template <bool Add>
    static void write(double& to, double value) {
        if constexpr (Add) to += value;
        else to = value;
    }

    std::size_t n_particles_ = 0;
    std::vector<Pair> pairs_;
    std::vector<int> slot_;   // position of each pair among its column block's pair blocks
    std::vector<int> upper_;  // number of pair blocks above the diagonal in each column block
    SymmetricCsc csc_;
    std::uint64_t version_ = 0;
};

}  // namespace lubdyn
