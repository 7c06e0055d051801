/// \file
/// \brief The contract of a sparse symmetric positive definite solver policy.
#pragma once

#include <lubdyn/core/error.hpp>
#include <lubdyn/hydro/resistance_matrix.hpp>

#include <Eigen/Core>

#include <concepts>
#include <span>
#include <string>

namespace lubdyn {

/// \brief The matrix is not positive definite; `column` is the first failing column (in
/// the original, unpermuted numbering).
class NotPositiveDefinite : public NumericalError {
public:
    NotPositiveDefinite(const std::string& what, std::size_t failing_column)
        : NumericalError(what), column(failing_column) {}
    std::size_t column;
};

/// \brief A solver policy: a symbolic `analyze` for a pattern, a numeric `factorize` for its
/// values (throws NotPositiveDefinite), and `solve`, which overwrites the right-hand sides (one
/// per column) with the solutions and may be called many times per factorization. A copy is
/// a solver with the same options for another matrix (it need not carry the factor along).
template <class S>
concept LinearSolver = std::copy_constructible<S> && requires(S s, const SymmetricCsc& a, Eigen::MatrixXd& b) {
    s.analyze(a);
    s.factorize(a);
    s.solve(b);
};

/// \brief A solver policy whose `solve(b, relaxation)` may solve column c of b only to
/// relaxation[c] (≥ 1) times its tolerance: an iterative solver, for a column whose error the
/// caller multiplies by a small number (stress control's forces column, ShearSystem::solve).
template <class S>
concept RelaxableSolver = LinearSolver<S> && requires(S s, Eigen::MatrixXd& b, std::span<const double> relaxation) {
    s.solve(b, relaxation);
};

/// \brief `s.solve(b, relaxation)` where S can relax its tolerance per column; a direct
/// solver, exact to round-off, solves every column alike.
template <LinearSolver S>
void solve_relaxed(S& s, Eigen::MatrixXd& b, std::span<const double> relaxation) {
    if constexpr (RelaxableSolver<S>) s.solve(b, relaxation);
    else s.solve(b);
}

}  // namespace lubdyn
