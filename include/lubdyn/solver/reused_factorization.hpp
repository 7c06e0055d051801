/// \file
/// \brief Conjugate gradients preconditioned with the Cholesky factor of an earlier matrix:
/// a step changes R_FU little, so one factorization serves many steps.
#pragma once

#include <lubdyn/solver/linear_solver.hpp>
#include <lubdyn/solver/pcg.hpp>
#include <lubdyn/solver/velocity_solver.hpp>

#include <chrono>
#include <vector>

namespace lubdyn {

/// \brief A solver policy that keeps the factor of an earlier matrix of the same pattern and
/// solves the current one by preconditioned conjugate gradients (PCG) to a relative residual
/// ‖b − A x‖ ≤ tolerance ‖b‖, starting from the linear extrapolation 2x₁ − x₂ of the last two
/// solutions of the same column (the velocities of consecutive steps change smoothly).
///
/// It refactorizes when the pattern changes, when PCG needs more than `max_iterations`, when
/// the time spent in PCG since the last factorization exceeds `refactor_ratio` times that
/// factorization's time (so the extra iterations never cost more than refactorizing would),
/// or when PCG meets a direction of non-positive curvature (then the direct factorization
/// reports the failing column). Right after a factorization the solve is direct. `solve(b,
/// relaxation)` takes column c only to relaxation[c] × the tolerance (`solve_relaxed`).
template <LinearSolver Direct = DefaultLinearSolver>
class ReusedFactorization {
public:
    struct Options {
        /// Relative residual of the PCG solves. 10⁻⁶ leaves velocity errors ~10⁻⁷ and stress
        /// errors ~10⁻⁸ (docs/precision.md); 10⁻¹⁰ reproduces a direct solver's trajectories.
        double tolerance = 1e-6;
        int max_iterations = 30;    ///< beyond this, refactorize and solve directly
        double refactor_ratio = 1.0;
    };

    ReusedFactorization() : ReusedFactorization(Options{}) {}
    explicit ReusedFactorization(Options options, Direct direct = Direct{})
        : options_(options), direct_(std::move(direct)) {
        require_in_range("tolerance", options.tolerance, 0.0, 1e-3);
        require_parameter(options.max_iterations >= 1, "max_iterations", options.max_iterations, ">= 1");
        require_positive("refactor_ratio", options.refactor_ratio);
    }

    void analyze(const SymmetricCsc& a) {
        direct_.analyze(a);
        stale_ = true;
        warm_.clear();
    }

    void factorize(const SymmetricCsc& a) {
        current_ = &a;
        if (stale_ || pcg_seconds_ > options_.refactor_ratio * factor_seconds_) refactor();
        else exact_ = false;
    }

    void solve(Eigen::MatrixXd& b, std::span<const double> relaxation = {}) {
        if (!current_) throw NumericalError("ReusedFactorization::solve called before factorize");
        if (exact_ || !iterate(b, relaxation)) {
            if (!exact_) refactor();
            direct_.solve(b);
        }
        warm_.remember(b);
    }

    std::size_t factorizations() const { return factorizations_; }
    /// \brief PCG iterations so far, summed over right-hand sides.
    std::size_t iterations() const { return iterations_; }
    std::size_t pcg_solves() const { return pcg_solves_; }
    const Direct& direct() const { return direct_; }

private:
    using Clock = std::chrono::steady_clock;

    void refactor() {
        const auto t0 = Clock::now();
        direct_.factorize(*current_);
        factor_seconds_ = std::chrono::duration<double>(Clock::now() - t0).count();
        pcg_seconds_ = 0.0;
        stale_ = false;
        exact_ = true;
        ++factorizations_;
    }

    // PCG with the earlier factor as preconditioner: one triangular solve per iteration for all
    // unconverged columns. False if a column fails; b is then left as it was.
    bool iterate(Eigen::MatrixXd& b, std::span<const double> relaxation) {
        const auto t0 = Clock::now();
        x_.resize(b.rows(), b.cols());
        for (Eigen::Index c = 0; c < b.cols(); ++c) warm_.guess(static_cast<std::size_t>(c), x_.col(c));
        auto multiply_by = [&](Eigen::Ref<const Eigen::VectorXd> p, Eigen::Ref<Eigen::VectorXd> q) {
            multiply(*current_, p, q);
        };
        auto precondition = [&](const Eigen::MatrixXd& r, const std::vector<Eigen::Index>& cols, Eigen::MatrixXd& z) {
            gathered_.resize(r.rows(), static_cast<Eigen::Index>(cols.size()));
            for (std::size_t k = 0; k < cols.size(); ++k) gathered_.col(static_cast<Eigen::Index>(k)) = r.col(cols[k]);
            direct_.solve(gathered_);
            for (std::size_t k = 0; k < cols.size(); ++k) z.col(cols[k]) = gathered_.col(static_cast<Eigen::Index>(k));
        };
        const PcgResult result = pcg(multiply_by, precondition, b, x_, options_.tolerance, options_.max_iterations, work_, relaxation);
        iterations_ += result.iterations;
        if (result.converged) b = x_;
        ++pcg_solves_;
        pcg_seconds_ += std::chrono::duration<double>(Clock::now() - t0).count();
        return result.converged;
    }

    Options options_;
    Direct direct_;
    const SymmetricCsc* current_ = nullptr;
    WarmStart warm_;
    PcgWorkspace work_;
    Eigen::MatrixXd x_, gathered_;
    bool stale_ = true, exact_ = false;
    double factor_seconds_ = 0.0, pcg_seconds_ = 0.0;
    std::size_t factorizations_ = 0, iterations_ = 0, pcg_solves_ = 0;
};

}  // namespace lubdyn
