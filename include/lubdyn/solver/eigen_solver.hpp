/// \file
/// \brief Sparse Cholesky (LDLᵀ, AMD ordering) from Eigen: the solver for builds without
/// SuiteSparse, and an independent check of CHOLMOD.
#pragma once

#include <lubdyn/solver/linear_solver.hpp>

#include <Eigen/SparseCholesky>

#include <memory>
#include <string>

namespace lubdyn {

/// \brief Eigen's simplicial LDLᵀ on the upper triangle. Positive definiteness is checked
/// on the pivots D, so a failure names its column.
class EigenCholesky {
public:
    EigenCholesky() = default;
    /// \brief A solver with no analysis or factor yet.
    EigenCholesky(const EigenCholesky&) {}
    EigenCholesky& operator=(const EigenCholesky&) = delete;
    EigenCholesky(EigenCholesky&&) noexcept = default;
    EigenCholesky& operator=(EigenCholesky&&) noexcept = default;

    void analyze(const SymmetricCsc& a) { ldlt_->analyzePattern(view(a)); }

    void factorize(const SymmetricCsc& a) {
        ldlt_->factorize(view(a));
        const auto& d = ldlt_->vectorD();
        for (Eigen::Index k = 0; k < d.size(); ++k) {
            if (ldlt_->info() != Eigen::Success || !(d[k] > 0.0)) {
                const auto column = static_cast<std::size_t>(ldlt_->permutationPinv().indices()[k]);
                throw NotPositiveDefinite("matrix is not positive definite at column " + std::to_string(column), column);
            }
        }
    }

    void solve(Eigen::MatrixXd& b) const { b = ldlt_->solve(b); }

private:
    using Sparse = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
    static Sparse view(const SymmetricCsc& a) {
        return Eigen::Map<const Sparse>(a.n, a.n, static_cast<Eigen::Index>(a.values.size()), a.colptr.data(),
                                        a.rowind.data(), a.values.data());
    }
    using Factor = Eigen::SimplicialLDLT<Sparse, Eigen::Upper, Eigen::AMDOrdering<int>>;
    std::unique_ptr<Factor> ldlt_ = std::make_unique<Factor>();  // Eigen's solvers do not move
};

static_assert(LinearSolver<EigenCholesky>);

}  // namespace lubdyn
