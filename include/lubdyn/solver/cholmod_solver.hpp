/// \file
/// \brief CHOLMOD sparse Cholesky (SuiteSparse), compiled in `lubdyn::cholmod`.
#pragma once

#include <lubdyn/solver/linear_solver.hpp>

#include <memory>

namespace lubdyn {

/// \brief Supernodal Cholesky from CHOLMOD with the symbolic analysis kept for a pattern and
/// the factor reused for any number of right-hand sides.
class CholmodSolver {
public:
    struct Options {
        /// Threads for CHOLMOD's OpenMP regions and OpenBLAS: OpenBLAS's for the whole
        /// process, OpenMP's only during this solver's calls (dynamic adjustment on; one
        /// thread turns CHOLMOD's regions serial). 0 leaves the libraries' own settings.
        int threads = 1;
        bool supernodal = true;  ///< supernodal (BLAS-3) or simplicial factorization
    };

    CholmodSolver();
    explicit CholmodSolver(Options options);
    ~CholmodSolver();
    /// \brief A solver with the same options and no analysis or factor yet.
    CholmodSolver(const CholmodSolver& other);
    CholmodSolver& operator=(const CholmodSolver&) = delete;
    CholmodSolver(CholmodSolver&&) noexcept;
    CholmodSolver& operator=(CholmodSolver&&) noexcept;

    /// \brief Symbolic analysis (fill-reducing ordering) of the pattern.
    void analyze(const SymmetricCsc& a);
    /// \brief Numeric factorization. \throws NotPositiveDefinite naming the column.
    void factorize(const SymmetricCsc& a);
    /// \brief Overwrites each column of b with R⁻¹ b.
    void solve(Eigen::MatrixXd& b) const;

    /// \brief Non-zeros of the factor L (after factorize; 0 before).
    double factor_nonzeros() const;
    /// \brief Floating-point operations of the last factorization, as CHOLMOD counts them (0 before).
    double factor_flops() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

static_assert(LinearSolver<CholmodSolver>);

}  // namespace lubdyn
