/// \file
/// \brief Conjugate gradients preconditioned with the Cholesky factor of an earlier matrix:
/// a step changes R_FU little, so one factorization serves many steps.
#pragma once

#include <lubdyn/solver/linear_solver.hpp>
#include <lubdyn/solver/velocity_solver.hpp>

#include <chrono>
#include <vector>

namespace lubdyn {

/// \brief A solver policy that keeps the factor of an earlier matrix of the same pattern and
/// solves the current one by preconditioned conjugate gradients (PCG) to a relative residual
/// ‖b − A x‖ ≤ tolerance ‖b‖, starting from the previous solution of the same column.
///
/// It refactorizes when the pattern changes, when PCG needs more than `max_iterations`, when
/// the time spent in PCG since the last factorization exceeds `refactor_ratio` times that
/// factorization's time (so the extra iterations never cost more than refactorizing would),
/// or when PCG meets a direction of non-positive curvature (then the direct factorization
/// reports the failing column). Right after a factorization the solve is direct.
template <LinearSolver Direct = DefaultLinearSolver>
class ReusedFactorization {
public:
    struct Options {
        double tolerance = 1e-10;   ///< relative residual of the PCG solves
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
        guesses_.clear();
    }

    void factorize(const SymmetricCsc& a) {
        current_ = &a;
        if (stale_ || pcg_seconds_ > options_.refactor_ratio * factor_seconds_) refactor();
        else exact_ = false;
    }

    void solve(Eigen::MatrixXd& b) {
        if (!current_) throw NumericalError("ReusedFactorization::solve called before factorize");
        if (exact_ || !pcg(b)) {
            if (!exact_) refactor();
            direct_.solve(b);
        }
        guesses_.assign(b.colwise().begin(), b.colwise().end());
    }

    std::size_t factorizations() const { return factorizations_; }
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

    // PCG on every column; false if any column fails (b is then left as it was, and the
    // caller solves directly).
    bool pcg(Eigen::MatrixXd& b) {
        const auto t0 = Clock::now();
        Eigen::MatrixXd solution(b.rows(), b.cols());
        bool ok = true;
        for (Eigen::Index c = 0; c < b.cols() && ok; ++c) {
            const Eigen::VectorXd rhs = b.col(c);
            const double target = options_.tolerance * rhs.norm();
            Eigen::VectorXd x = static_cast<std::size_t>(c) < guesses_.size() && guesses_[c].size() == rhs.size()
                                    ? guesses_[c]
                                    : Eigen::VectorXd::Zero(rhs.size());
            Eigen::VectorXd r = rhs - multiply(*current_, x);
            Eigen::MatrixXd z = r;
            direct_.solve(z);
            Eigen::VectorXd p = z.col(0);
            double rz = r.dot(z.col(0));
            int it = 0;
            while (r.norm() > target) {
                if (++it > options_.max_iterations) {
                    ok = false;
                    break;
                }
                const Eigen::VectorXd q = multiply(*current_, p);
                const double curvature = p.dot(q);
                if (!(curvature > 0.0)) {
                    ok = false;
                    break;
                }
                const double alpha = rz / curvature;
                x += alpha * p;
                r -= alpha * q;
                z = r;
                direct_.solve(z);
                const double rz_next = r.dot(z.col(0));
                p = z.col(0) + (rz_next / rz) * p;
                rz = rz_next;
            }
            iterations_ += static_cast<std::size_t>(it);
            solution.col(c) = x;
        }
        if (ok) b = solution;
        ++pcg_solves_;
        pcg_seconds_ += std::chrono::duration<double>(Clock::now() - t0).count();
        return ok;
    }

    Options options_;
    Direct direct_;
    const SymmetricCsc* current_ = nullptr;
    std::vector<Eigen::VectorXd> guesses_;
    bool stale_ = true, exact_ = false;
    double factor_seconds_ = 0.0, pcg_seconds_ = 0.0;
    std::size_t factorizations_ = 0, iterations_ = 0, pcg_solves_ = 0;
};

}  // namespace lubdyn
