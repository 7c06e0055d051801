/// \file
/// \brief Conjugate gradients without a factorization, compiled in `lubdyn::iterative`: a solve
/// whose cost grows linearly with N, because the one-body drag bounds R_FU's smallest
/// eigenvalue and the regularized lubrication its largest, whatever N is.
#pragma once

#include <lubdyn/solver/linear_solver.hpp>

#include <memory>

namespace lubdyn {

/// \brief Conjugate gradients ran into its iteration cap (or met a direction of non-positive
/// curvature, a matrix that is not positive definite) before reaching its tolerance.
class NotConverged : public NumericalError {
public:
    NotConverged(const std::string& what, std::size_t iterations_done, double residual)
        : NumericalError(what), iterations(iterations_done), relative_residual(residual) {}
    std::size_t iterations;
    double relative_residual;  ///< the largest ‖b − A x‖/‖b‖ over the right-hand sides
};

/// \brief A solver policy that solves by preconditioned conjugate gradients to a relative
/// residual ‖b − A x‖ ≤ tolerance ‖b‖, warm-started from the extrapolation of the last two
/// solutions of each column (the previous steps' velocities). `factorize` builds only the
/// preconditioner and copies the upper triangle into block rows of SymmetricCsc::block × block
/// dense blocks (1/block² of its indices), so that a product reads each block once and applies
/// it and its transpose, rows in parallel on `threads` in ranges of equal shares of the blocks;
/// with a particle's 6 dofs, a pair block of lubrication's structure is kept in 18 numbers
/// instead of 36 (`pair_blocks`).
/// The products run in a numbering of their own, reverse Cuthill–McKee on the pairs, which
/// keeps a row's neighbours' entries in cache; `solve` takes and gives the original one.
///
/// Preconditioners: block Jacobi, the inverse of each diagonal block of SymmetricCsc::block
/// unknowns (a particle's 6 × 6 resistance in 3D), threaded like the products; or Eigen's
/// incomplete Cholesky with threshold fill (fewer iterations, applied serially). Neither
/// allocates from solve to solve of the same size, except Eigen's triangular solves.
///
/// \throws NotPositiveDefinite from `factorize` when a diagonal block is not positive definite.
/// \throws NotConverged from `solve` when a column misses the tolerance within
/// `max_iterations`; b is then left as it was (`WithFallback` turns this into a direct solve).
class ConjugateGradient {
public:
    enum class Preconditioner { block_jacobi, incomplete_cholesky };

    struct Options {
        /// Relative residual, in (0, 1e-3]; 10⁻⁶ is the reused factor's default (docs/precision.md).
        double tolerance = 1e-6;
        int max_iterations = 1000;  ///< per solve; at N = 1000, φ = 0.56 a cold start needs ~300
        Preconditioner preconditioner = Preconditioner::block_jacobi;
        /// OpenMP threads of the matrix–vector products, the block-Jacobi preconditioner and the
        /// vector operations (a `num_threads` of their own: the process-wide setting is left alone).
        int threads = 1;
        /// Entries of a vector a thread of the vector operations takes at least (fewer: one
        /// thread), so that a parallel region is not started for less work than it costs.
        std::size_t min_entries_per_thread = 8192;
    };

    ConjugateGradient();
    explicit ConjugateGradient(Options options);
    ~ConjugateGradient();
    /// \brief A solver with the same options and no matrix, preconditioner or warm start.
    ConjugateGradient(const ConjugateGradient& other);
    ConjugateGradient& operator=(const ConjugateGradient&) = delete;
    ConjugateGradient(ConjugateGradient&&) noexcept;
    ConjugateGradient& operator=(ConjugateGradient&&) noexcept;

    /// \brief Prepares for a pattern: the numbering of the products and the preconditioner's
    /// storage. The warm starts carry over to a new pattern of the same size (the unknowns are
    /// still the particles' velocities).
    void analyze(const SymmetricCsc& a);
    /// \brief Builds the preconditioner for the values of `a` and keeps a reference to it.
    void factorize(const SymmetricCsc& a);
    /// \brief Overwrites each column of b with A⁻¹ b, to the tolerance (column c, where
    /// `relaxation` is given, to relaxation[c] × the tolerance).
    void solve(Eigen::MatrixXd& b, std::span<const double> relaxation = {});

    /// \brief Iterations so far, summed over right-hand sides.
    std::size_t iterations() const;
    /// \brief Calls of `solve` so far.
    std::size_t solves() const;
    const Options& options() const;
    /// \brief How the products of the last factorized matrix read its pair (off-diagonal)
    /// blocks: with 6 dofs per particle, a block [[A, [b]×], [[c]×, D]] (A, D symmetric,
    /// [v]× w = v × w: the structure of lubrication and of a sticking contact's springs) packed
    /// in 18 numbers instead of 36, which halves the bytes a product reads; any other block
    /// (a sliding contact's springs, other block sizes) whole.
    struct PairBlocks {
        std::size_t packed = 0, whole = 0;
    };
    PairBlocks pair_blocks() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

static_assert(LinearSolver<ConjugateGradient>);

/// \brief A solver policy that solves with `Iterative` and, when that throws NotConverged,
/// factorizes the same matrix with `Direct` and solves directly: never a silent wrong answer,
/// and never a stop where a factorization can still answer. Counts how often it fell back.
template <LinearSolver Iterative, LinearSolver Direct>
class WithFallback {
public:
    WithFallback() = default;
    WithFallback(Iterative iterative, Direct direct) : iterative_(std::move(iterative)), direct_(std::move(direct)) {}

    void analyze(const SymmetricCsc& a) {
        iterative_.analyze(a);
        direct_analyzed_ = false;
    }

    void factorize(const SymmetricCsc& a) {
        iterative_.factorize(a);
        current_ = &a;
        direct_factorized_ = false;
    }

    void solve(Eigen::MatrixXd& b, std::span<const double> relaxation = {}) {
        if (!current_) throw NumericalError("WithFallback::solve called before factorize");
        try {
            solve_relaxed(iterative_, b, relaxation);
        } catch (const NotConverged&) {
            if (!direct_analyzed_) direct_.analyze(*current_);
            direct_analyzed_ = true;
            if (!direct_factorized_) direct_.factorize(*current_);  // names a failing column
            direct_factorized_ = true;
            direct_.solve(b);
            ++fallbacks_;
        }
    }

    /// \brief Solves that the direct solver answered.
    std::size_t fallbacks() const { return fallbacks_; }
    const Iterative& iterative() const { return iterative_; }
    const Direct& direct() const { return direct_; }

private:
    Iterative iterative_;
    Direct direct_;
    const SymmetricCsc* current_ = nullptr;
    bool direct_analyzed_ = false, direct_factorized_ = false;
    std::size_t fallbacks_ = 0;
};

}  // namespace lubdyn
