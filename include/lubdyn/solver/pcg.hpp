/// \file
/// \brief Preconditioned conjugate gradients on several right-hand sides in lockstep, the one
/// loop behind `ReusedFactorization` (an earlier factor as preconditioner) and
/// `ConjugateGradient` (block Jacobi or incomplete Cholesky, no factor).
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

namespace lubdyn {

/// \brief The last two solutions of each right-hand side column, and the start they give the
/// next solve: the linear extrapolation 2x₁ − x₂ (velocities of consecutive steps change
/// smoothly), the last solution when there is one, zero otherwise.
class WarmStart {
public:
    void clear() {
        last_.clear();
        before_last_.clear();
    }

    /// \brief Writes the start of `column` into x.
    void guess(std::size_t column, Eigen::Ref<Eigen::VectorXd> x) const {
        const auto n = x.size();
        const bool one = column < last_.size() && last_[column].size() == n;
        const bool two = one && column < before_last_.size() && before_last_[column].size() == n;
        if (two) x = 2.0 * last_[column] - before_last_[column];
        else if (one) x = last_[column];
        else x.setZero();
    }

    /// \brief Remembers the solutions (one per column) of a solve.
    void remember(const Eigen::MatrixXd& x) {
        const auto m = static_cast<std::size_t>(x.cols());
        last_.resize(m);
        before_last_.resize(m);
        for (std::size_t c = 0; c < m; ++c) {
            before_last_[c].swap(last_[c]);  // reuses the storage: no allocation from step to step
            last_[c] = x.col(static_cast<Eigen::Index>(c));
        }
    }

private:
    std::vector<Eigen::VectorXd> last_, before_last_;
};

/// \brief The vectors of a lockstep PCG solve, kept by its owner so that a solve of the same
/// size allocates nothing.
struct PcgWorkspace {
    Eigen::MatrixXd r, p, q, z;
    std::vector<double> rz, target;
    std::vector<Eigen::Index> active, still;
};

/// \brief The vector operations of a PCG iteration, on one thread. A solver whose products
/// run on threads passes its own with the same three members (`ConjugateGradient`), so that
/// what is left of an iteration does not run on one.
struct SerialVectorOps {
    static double dot(Eigen::Ref<const Eigen::VectorXd> a, Eigen::Ref<const Eigen::VectorXd> b) { return a.dot(b); }
    /// x += α p, r −= α q; returns ‖r‖², in one pass.
    static double step(Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<const Eigen::VectorXd> p,
                       Eigen::Ref<const Eigen::VectorXd> q, double alpha) {
        double rr = 0.0;
        for (Eigen::Index k = 0; k < x.size(); ++k) {
            x[k] += alpha * p[k];
            r[k] -= alpha * q[k];
            rr += r[k] * r[k];
        }
        return rr;
    }
    /// p = z + β p.
    static void direction(Eigen::Ref<Eigen::VectorXd> p, Eigen::Ref<const Eigen::VectorXd> z, double beta) { p = z + beta * p; }
};

/// \brief How a PCG solve ended.
struct PcgResult {
    std::size_t iterations = 0;  ///< summed over right-hand sides
    bool converged = false;
    bool indefinite = false;     ///< met a direction of non-positive curvature
    double relative_residual = 0.0;  ///< the largest ‖r‖/‖b‖ over the columns at the end
};

/// \brief Solves A x = b column by column to ‖b − A x‖ ≤ tolerance ‖b‖, from the start held in
/// x, by preconditioned conjugate gradients; where `relaxation` is given, column c only to
/// relaxation[c] × tolerance ‖b‖ (a column whose error the caller scales down, `solve_relaxed`).
/// All unconverged columns advance together, so that each iteration hands `precondition` every
/// one of them at once (a triangular solve with an earlier factor costs little more for a
/// second column).
///
/// `multiply(p, q)` writes q = A p for one column; `precondition(r, active, z)` writes, for each
/// column c listed in `active`, z.col(c) = M⁻¹ r.col(c). Stops after `max_iterations`
/// iterations or at a non-positive curvature pᵀA p, with x holding the last iterate.
template <class Multiply, class Precondition, class VectorOps = SerialVectorOps>
PcgResult pcg(Multiply&& multiply, Precondition&& precondition, const Eigen::MatrixXd& b, Eigen::MatrixXd& x,
              double tolerance, int max_iterations, PcgWorkspace& w, std::span<const double> relaxation = {},
              const VectorOps& ops = {}) {
    const Eigen::Index n = b.rows(), m = b.cols();
    w.r.resize(n, m);
    w.p.resize(n, m);
    w.q.resize(n, m);
    w.z.resize(n, m);
    w.rz.assign(static_cast<std::size_t>(m), 0.0);
    w.target.assign(static_cast<std::size_t>(m), 0.0);
    w.active.clear();
    for (Eigen::Index c = 0; c < m; ++c) {
        multiply(x.col(c), w.q.col(c));
        w.r.col(c) = b.col(c) - w.q.col(c);
        const double relaxed = static_cast<std::size_t>(c) < relaxation.size() ? relaxation[static_cast<std::size_t>(c)] : 1.0;
        w.target[static_cast<std::size_t>(c)] = relaxed * tolerance * b.col(c).norm();
        if (w.r.col(c).norm() > w.target[static_cast<std::size_t>(c)]) w.active.push_back(c);
    }
    PcgResult result;
    if (!w.active.empty()) {
        precondition(w.r, w.active, w.z);
        for (Eigen::Index c : w.active) {
            w.p.col(c) = w.z.col(c);
            w.rz[static_cast<std::size_t>(c)] = w.r.col(c).dot(w.p.col(c));
        }
    }
    for (int it = 1; !w.active.empty() && it <= max_iterations; ++it) {
        w.still.clear();
        for (Eigen::Index c : w.active) {
            multiply(w.p.col(c), w.q.col(c));
            const double curvature = ops.dot(w.p.col(c), w.q.col(c));
            if (!(curvature > 0.0)) {
                result.indefinite = true;
                break;
            }
            const double alpha = w.rz[static_cast<std::size_t>(c)] / curvature;
            const double rr = ops.step(x.col(c), w.r.col(c), w.p.col(c), w.q.col(c), alpha);
            if (std::sqrt(rr) > w.target[static_cast<std::size_t>(c)]) w.still.push_back(c);
        }
        result.iterations += w.active.size();
        if (result.indefinite) break;
        w.active.swap(w.still);
        if (w.active.empty()) break;
        precondition(w.r, w.active, w.z);
        for (Eigen::Index c : w.active) {
            const double rz_next = ops.dot(w.r.col(c), w.z.col(c));
            ops.direction(w.p.col(c), w.z.col(c), rz_next / w.rz[static_cast<std::size_t>(c)]);
            w.rz[static_cast<std::size_t>(c)] = rz_next;
        }
    }
    result.converged = !result.indefinite && w.active.empty();
    for (Eigen::Index c = 0; c < m; ++c) {
        const double bn = b.col(c).norm();
        if (bn > 0.0) result.relative_residual = std::max(result.relative_residual, w.r.col(c).norm() / bn);
    }
    return result;
}

}  // namespace lubdyn
