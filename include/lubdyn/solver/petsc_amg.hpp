/// \file
/// \brief Conjugate gradients preconditioned with algebraic multigrid from PETSc (hypre's
/// BoomerAMG or PETSc's GAMG), compiled in the optional `lubdyn::petsc` (LUBDYN_HAVE_PETSC).
#pragma once

#include <lubdyn/solver/conjugate_gradient.hpp>

#include <memory>

namespace lubdyn {

/// \brief A solver policy: PETSc's KSPCG to a relative residual ‖b − A x‖ ≤ tolerance ‖b‖ (the
/// unpreconditioned norm, as `ConjugateGradient` counts it), warm-started from the
/// extrapolation of the last two solutions of each column, preconditioned with one AMG V-cycle.
///
/// The hierarchy is built for one matrix and kept over the next ones of the same pattern, as
/// `ReusedFactorization` keeps its factor: it is rebuilt when the time spent iterating since
/// the last setup exceeds `rebuild_ratio` times that setup's time (the extra iterations never
/// cost more than a new setup would), when the pattern changes, or when a solve misses its
/// tolerance with an old hierarchy (then it is rebuilt and the solve repeated).
///
/// PETSc (and MPI, as a singleton) is initialized on the first construction with its signal
/// handler off and its errors returned, not printed; a PETSc error becomes a NumericalError.
/// \throws NotConverged from `solve` when a fresh hierarchy still misses the tolerance within
/// `max_iterations`; b is then left as it was (`WithFallback` turns this into a direct solve).
class PetscAmg {
public:
    enum class Method {
        boomeramg,  ///< hypre's classical AMG (needs no near-null space)
        gamg,       ///< PETSc's smoothed aggregation, the block's constant vectors as near-null space
    };

    struct Options {
        double tolerance = 1e-6;  ///< relative residual, in (0, 1e-3]
        int max_iterations = 500;
        Method method = Method::boomeramg;
        double rebuild_ratio = 1.0;
    };

    PetscAmg();
    explicit PetscAmg(Options options);
    ~PetscAmg();
    /// \brief A solver with the same options and no matrix, hierarchy or warm start.
    PetscAmg(const PetscAmg& other);
    PetscAmg& operator=(const PetscAmg&) = delete;
    PetscAmg(PetscAmg&&) noexcept;
    PetscAmg& operator=(PetscAmg&&) noexcept;

    void analyze(const SymmetricCsc& a);
    /// \brief Copies the values of `a`; rebuilds the hierarchy when the rule above says so.
    void factorize(const SymmetricCsc& a);
    void solve(Eigen::MatrixXd& b);

    /// \brief Krylov iterations so far, summed over right-hand sides.
    std::size_t iterations() const;
    /// \brief Hierarchies built so far.
    std::size_t setups() const;
    const Options& options() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

static_assert(LinearSolver<PetscAmg>);

}  // namespace lubdyn
