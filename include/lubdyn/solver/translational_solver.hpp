/// \file
/// \brief A solver for resistance matrices whose rotations feel only a diagonal resistance:
/// it factorizes the translations alone (MODEL.md section 2 with squeeze-only lubrication).
#pragma once

#include <lubdyn/core/types.hpp>
#include <lubdyn/solver/linear_solver.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace lubdyn {

/// \brief A solver policy for a matrix in dofs-per-particle layout (Dim<D>::dofs) in which
/// each rotation couples to nothing but itself: R_FU with squeeze-only lubrication, whose
/// only rotational resistance is the one-body drag, and R_FU + h K_C with springs that exert
/// no torque. It factorizes the translational part with `S` (D unknowns per particle instead
/// of Dim<D>::dofs: 3 × 3 blocks in 3D, a quarter of the entries) and divides the rotations by
/// their diagonal. The answer is the full solve's, not an approximation.
///
/// \throws NumericalError from `factorize` when an off-diagonal rotational entry is not zero
/// (the matrix couples a rotation), so a wrong use fails loudly.
template <int D, LinearSolver S>
class TranslationalSolver {
public:
    static constexpr int dofs = Dim<D>::dofs;
    static constexpr int kept = D;  ///< translational unknowns per particle

    TranslationalSolver() = default;
    explicit TranslationalSolver(S solver) : solver_(std::move(solver)) {}

    void analyze(const SymmetricCsc& a) {
        map_pattern(a);
        solver_.analyze(part_);
    }

    void factorize(const SymmetricCsc& a) {
        if (a.n != n_) analyze(a);
        for (std::size_t k = 0; k < source_.size(); ++k) part_.values[k] = a.values[static_cast<std::size_t>(source_[k])];
        for (const int e : coupling_) {
            if (a.values[static_cast<std::size_t>(e)] != 0.0) {
                throw NumericalError("TranslationalSolver: the matrix couples a rotation (entry " + std::to_string(e) +
                                     " is not zero); it needs the full solve");
            }
        }
        for (std::size_t k = 0; k < rotation_.size(); ++k) {
            rotation_diagonal_[k] = a.values[static_cast<std::size_t>(rotation_[k])];
            if (!(rotation_diagonal_[k] > 0.0)) {
                const std::size_t per = dofs - kept, column = k / per * dofs + kept + k % per;
                throw NotPositiveDefinite("matrix is not positive definite at column " + std::to_string(column), column);
            }
        }
        in_full_numbering([&] { solver_.factorize(part_); });
    }

    void solve(Eigen::MatrixXd& b, std::span<const double> relaxation = {}) {
        const Eigen::Index particles = b.rows() / dofs;
        Eigen::MatrixXd& t = translations_;
        t.resize(particles * kept, b.cols());  // no allocation from step to step
        for (Eigen::Index i = 0; i < particles; ++i) t.middleRows<kept>(i * kept) = b.middleRows<kept>(i * dofs);
        in_full_numbering([&] { solve_relaxed(solver_, t, relaxation); });  // a reusing solver may refactorize here
        for (Eigen::Index i = 0; i < particles; ++i) {
            b.middleRows<kept>(i * dofs) = t.middleRows<kept>(i * kept);
            for (int r = kept; r < dofs; ++r) {
                b.row(i * dofs + r) /= rotation_diagonal_[static_cast<std::size_t>(i * (dofs - kept) + r - kept)];
            }
        }
    }

    /// \brief The solver of the translational part.
    const S& translational() const { return solver_; }
    /// \brief The translational part of the last matrix factorized.
    const SymmetricCsc& part() const { return part_; }

private:
    // A failing column of the translational part, reported as the full matrix's column.
    template <class F>
    static void in_full_numbering(F&& f) {
        try {
            f();
        } catch (const NotPositiveDefinite& e) {
            const std::size_t column = e.column / kept * dofs + e.column % kept;
            throw NotPositiveDefinite("matrix is not positive definite at column " + std::to_string(column), column);
        }
    }

    static bool is_translation(int unknown) { return unknown % dofs < kept; }
    static int reduced(int unknown) { return unknown / dofs * kept + unknown % dofs; }

    // Which entries of the full upper triangle belong to the translational part (in order),
    // which are a rotation's diagonal, and which couple a rotation and must be zero.
    void map_pattern(const SymmetricCsc& a) {
        n_ = a.n;
        part_.n = a.n / dofs * kept;
        part_.block = kept;
        part_.colptr.assign(static_cast<std::size_t>(part_.n) + 1, 0);
        part_.rowind.clear();
        source_.clear();
        rotation_.clear();
        coupling_.clear();
        for (int c = 0; c < a.n; ++c) {
            for (int e = a.colptr[c]; e < a.colptr[c + 1]; ++e) {
                const int r = a.rowind[e];
                if (is_translation(c) && is_translation(r)) {
                    part_.rowind.push_back(reduced(r));
                    source_.push_back(e);
                } else if (r == c) {
                    rotation_.push_back(e);
                } else {
                    coupling_.push_back(e);
                }
            }
            if (is_translation(c)) part_.colptr[static_cast<std::size_t>(reduced(c)) + 1] = static_cast<int>(part_.rowind.size());
        }
        part_.values.assign(source_.size(), 0.0);
        rotation_diagonal_.assign(rotation_.size(), 0.0);
    }

    S solver_;
    SymmetricCsc part_;
    std::vector<int> source_;    // entry of the full matrix for each entry of part_
    std::vector<int> rotation_;  // entries of the rotations' diagonal, particle by particle
    std::vector<int> coupling_;  // entries that couple a rotation
    std::vector<double> rotation_diagonal_;
    Eigen::MatrixXd translations_;  // the right-hand sides' translational rows
    int n_ = -1;
};

}  // namespace lubdyn
