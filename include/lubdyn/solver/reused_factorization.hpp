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
/// ‖b − A x‖ ≤ tolerance ‖b‖, starting from the linear extrapolation 2x₁ − x₂ of the last two
/// solutions of the same column (the velocities of consecutive steps change smoothly).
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
        last_.clear();
        before_last_.clear();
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
        before_last_ = std::move(last_);
        last_.assign(b.colwise().begin(), b.colwise().end());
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

    Eigen::VectorXd guess(std::size_t column, Eigen::Index n) const {
        const bool one = column < last_.size() && last_[column].size() == n;
        const bool two = one && column < before_last_.size() && before_last_[column].size() == n;
        if (two) return 2.0 * last_[column] - before_last_[column];
        return one ? last_[column] : Eigen::VectorXd::Zero(n);
    }

    // PCG on all columns in lockstep, so that each iteration applies the preconditioner to
    // every unconverged column in one triangular solve (it is memory bound: a second column
    // costs little). False if a column fails; b is then left as it was.
    bool pcg(Eigen::MatrixXd& b) {
        const auto t0 = Clock::now();
        const Eigen::Index n = b.rows(), m = b.cols();
        Eigen::MatrixXd x(n, m), r(n, m), p(n, m);
        std::vector<double> rz(static_cast<std::size_t>(m)), target(static_cast<std::size_t>(m));
        std::vector<Eigen::Index> active;
        for (Eigen::Index c = 0; c < m; ++c) {
            const auto k = static_cast<std::size_t>(c);
            x.col(c) = guess(k, n);
            r.col(c) = b.col(c) - multiply(*current_, x.col(c));
            target[k] = options_.tolerance * b.col(c).norm();
            if (r.col(c).norm() > target[k]) active.push_back(c);
        }
        auto precondition = [&](const std::vector<Eigen::Index>& cols) {
            Eigen::MatrixXd z(n, static_cast<Eigen::Index>(cols.size()));
            for (std::size_t k = 0; k < cols.size(); ++k) z.col(static_cast<Eigen::Index>(k)) = r.col(cols[k]);
            direct_.solve(z);
            return z;
        };
        bool ok = true;
        if (!active.empty()) {
            const Eigen::MatrixXd z = precondition(active);
            for (std::size_t k = 0; k < active.size(); ++k) {
                p.col(active[k]) = z.col(static_cast<Eigen::Index>(k));
                rz[static_cast<std::size_t>(active[k])] = r.col(active[k]).dot(p.col(active[k]));
            }
        }
        for (int it = 1; !active.empty(); ++it) {
            if (it > options_.max_iterations) {
                ok = false;
                break;
            }
            std::vector<Eigen::Index> still;
            for (Eigen::Index c : active) {
                const Eigen::VectorXd q = multiply(*current_, p.col(c));
                const double curvature = p.col(c).dot(q);
                if (!(curvature > 0.0)) {
                    ok = false;
                    break;
                }
                const double alpha = rz[static_cast<std::size_t>(c)] / curvature;
                x.col(c) += alpha * p.col(c);
                r.col(c) -= alpha * q;
                if (r.col(c).norm() > target[static_cast<std::size_t>(c)]) still.push_back(c);
            }
            iterations_ += active.size();
            if (!ok) break;
            active = std::move(still);
            if (active.empty()) break;
            const Eigen::MatrixXd z = precondition(active);
            for (std::size_t k = 0; k < active.size(); ++k) {
                const Eigen::Index c = active[k];
                const double rz_next = r.col(c).dot(z.col(static_cast<Eigen::Index>(k)));
                p.col(c) = z.col(static_cast<Eigen::Index>(k)) + (rz_next / rz[static_cast<std::size_t>(c)]) * p.col(c);
                rz[static_cast<std::size_t>(c)] = rz_next;
            }
        }
        if (ok) b = x;
        ++pcg_solves_;
        pcg_seconds_ += std::chrono::duration<double>(Clock::now() - t0).count();
        return ok;
    }

    Options options_;
    Direct direct_;
    const SymmetricCsc* current_ = nullptr;
    std::vector<Eigen::VectorXd> last_, before_last_;  // the last two solutions, per column
    bool stale_ = true, exact_ = false;
    double factor_seconds_ = 0.0, pcg_seconds_ = 0.0;
    std::size_t factorizations_ = 0, iterations_ = 0, pcg_solves_ = 0;
};

}  // namespace lubdyn
