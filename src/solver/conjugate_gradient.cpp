#include <lubdyn/solver/conjugate_gradient.hpp>
#include <lubdyn/solver/pcg.hpp>

#include <Eigen/Cholesky>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>

#include <omp.h>

#include <algorithm>
#include <sstream>
#include <vector>

namespace lubdyn {
namespace {

// y = A x with A symmetric by its upper triangle, on `threads` OpenMP threads, without a second
// copy of the matrix: column ranges of about equal non-zeros, one per thread, each scattering
// into its own vector of `partial` (the upper triangle writes rows above its columns); the
// vectors are then summed.
void multiply_threaded(const SymmetricCsc& a, Eigen::Ref<const Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> y,
                       int threads, std::vector<Eigen::VectorXd>& partial) {
    if (threads <= 1) {
        multiply(a, x, y);
        return;
    }
    partial.resize(static_cast<std::size_t>(threads));
    const auto nnz = static_cast<double>(a.colptr[static_cast<std::size_t>(a.n)]);
#pragma omp parallel num_threads(threads)
    {
        const int t = omp_get_thread_num(), nt = omp_get_num_threads();
        Eigen::VectorXd& yt = partial[static_cast<std::size_t>(t)];
        yt.setZero(a.n);
        auto first_column = [&](int k) {
            const auto target = static_cast<int>(nnz * k / nt);
            return static_cast<int>(std::lower_bound(a.colptr.begin(), a.colptr.end() - 1, target) - a.colptr.begin());
        };
        const int c0 = first_column(t), c1 = t + 1 == nt ? a.n : first_column(t + 1);
        for (int c = c0; c < c1; ++c) {
            double yc = 0.0;
            const double xc = x[c];
            for (int k = a.colptr[c]; k < a.colptr[c + 1]; ++k) {
                const int r = a.rowind[k];
                yt[r] += a.values[k] * xc;
                if (r != c) yc += a.values[k] * x[r];
            }
            yt[c] += yc;
        }
#pragma omp barrier
#pragma omp for schedule(static)
        for (int i = 0; i < a.n; ++i) {
            double s = 0.0;
            for (int k = 0; k < nt; ++k) s += partial[static_cast<std::size_t>(k)][i];
            y[i] = s;
        }
    }
}

constexpr int max_block = 6;  // a particle's dofs in 3D
using SmallMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, max_block, max_block>;

}  // namespace

struct ConjugateGradient::Impl {
    Options options;
    const SymmetricCsc* a = nullptr;
    int block = 1;
    std::vector<double> inverse_blocks;  // block × block inverse of each diagonal block, column-major
    Eigen::SparseMatrix<double> upper;    // a copy for Eigen's incomplete Cholesky
    Eigen::IncompleteCholesky<double, Eigen::Upper> incomplete;
    WarmStart warm;
    PcgWorkspace work;
    Eigen::MatrixXd x;
    std::vector<Eigen::VectorXd> partial;  // per-thread products
    std::size_t iterations = 0, solves = 0;

    void invert_blocks() {
        const int n = a->n, b = block;
        inverse_blocks.resize(static_cast<std::size_t>(n) * static_cast<std::size_t>(b));
        int failed = -1;
#pragma omp parallel for num_threads(options.threads) schedule(static)
        for (int first = 0; first < n; first += b) {
            SmallMatrix d = SmallMatrix::Zero(b, b);
            for (int q = 0; q < b; ++q) {
                const int c = first + q;
                for (int k = a->colptr[c + 1] - 1; k >= a->colptr[c] && a->rowind[k] >= first; --k) {
                    d(a->rowind[k] - first, q) = a->values[k];
                }
            }
            const Eigen::LLT<SmallMatrix, Eigen::Upper> llt(d);
            if (llt.info() != Eigen::Success) {
#pragma omp critical
                if (failed < 0 || first < failed) failed = first;
                continue;
            }
            Eigen::Map<Eigen::MatrixXd>(inverse_blocks.data() + static_cast<std::size_t>(first) * b, b, b) =
                llt.solve(SmallMatrix::Identity(b, b));
        }
        if (failed >= 0) {
            throw NotPositiveDefinite("matrix is not positive definite: the diagonal block at column " +
                                          std::to_string(failed) + " is not",
                                      static_cast<std::size_t>(failed));
        }
    }

    // z.col(c) = M⁻¹ r.col(c) for the listed columns.
    void precondition(const Eigen::MatrixXd& r, const std::vector<Eigen::Index>& cols, Eigen::MatrixXd& z) {
        if (options.preconditioner == Preconditioner::incomplete_cholesky) {
            for (Eigen::Index c : cols) z.col(c) = incomplete.solve(r.col(c));
            return;
        }
        const int n = a->n, b = block;
        for (Eigen::Index c : cols) {
            const double* rc = r.col(c).data();
            double* zc = z.col(c).data();
#pragma omp parallel for num_threads(options.threads) schedule(static)
            for (int first = 0; first < n; first += b) {
                Eigen::Map<Eigen::VectorXd>(zc + first, b).noalias() =
                    Eigen::Map<const Eigen::MatrixXd>(inverse_blocks.data() + static_cast<std::size_t>(first) * b, b, b) *
                    Eigen::Map<const Eigen::VectorXd>(rc + first, b);
            }
        }
    }
};

ConjugateGradient::ConjugateGradient() : ConjugateGradient(Options{}) {}

ConjugateGradient::ConjugateGradient(Options options) : impl_(std::make_unique<Impl>()) {
    require_in_range("tolerance", options.tolerance, 0.0, 1e-3);
    require_parameter(options.max_iterations >= 1, "max_iterations", options.max_iterations, ">= 1");
    require_parameter(options.threads >= 1, "threads", options.threads, ">= 1");
    impl_->options = options;
}

ConjugateGradient::~ConjugateGradient() = default;
ConjugateGradient::ConjugateGradient(const ConjugateGradient& other) : ConjugateGradient(other.impl_->options) {}
ConjugateGradient::ConjugateGradient(ConjugateGradient&&) noexcept = default;
ConjugateGradient& ConjugateGradient::operator=(ConjugateGradient&&) noexcept = default;

void ConjugateGradient::analyze(const SymmetricCsc& a) {
    require_parameter(a.block >= 1 && a.block <= max_block && a.n % a.block == 0, "block", a.block,
                      "in [1, " + std::to_string(max_block) + "] and a divisor of the matrix size " + std::to_string(a.n));
    impl_->block = a.block;
    impl_->a = nullptr;
    impl_->warm.clear();
}

void ConjugateGradient::factorize(const SymmetricCsc& a) {
    Impl& m = *impl_;
    if (a.block != m.block) analyze(a);
    m.a = &a;
    if (m.options.preconditioner == Preconditioner::block_jacobi) {
        m.invert_blocks();
        return;
    }
    m.upper = Eigen::Map<const Eigen::SparseMatrix<double>>(a.n, a.n, a.colptr.back(), a.colptr.data(), a.rowind.data(),
                                                            a.values.data());
    m.incomplete.compute(m.upper);
    if (m.incomplete.info() != Eigen::Success) {
        throw NotPositiveDefinite("incomplete Cholesky failed: the matrix is not positive definite", 0);
    }
}

void ConjugateGradient::solve(Eigen::MatrixXd& b) {
    Impl& m = *impl_;
    if (!m.a) throw NumericalError("ConjugateGradient::solve called before factorize");
    m.x.resize(b.rows(), b.cols());
    for (Eigen::Index c = 0; c < b.cols(); ++c) m.warm.guess(static_cast<std::size_t>(c), m.x.col(c));
    auto multiply_by = [&](Eigen::Ref<const Eigen::VectorXd> p, Eigen::Ref<Eigen::VectorXd> q) {
        multiply_threaded(*m.a, p, q, m.options.threads, m.partial);
    };
    auto precondition = [&](const Eigen::MatrixXd& r, const std::vector<Eigen::Index>& cols, Eigen::MatrixXd& z) {
        m.precondition(r, cols, z);
    };
    const PcgResult result = pcg(multiply_by, precondition, b, m.x, m.options.tolerance, m.options.max_iterations, m.work);
    m.iterations += result.iterations;
    ++m.solves;
    if (!result.converged) {
        std::ostringstream msg;
        msg << "conjugate gradients did not converge: relative residual " << result.relative_residual << " after "
            << result.iterations << " iterations (tolerance " << m.options.tolerance << ", max_iterations "
            << m.options.max_iterations << ")"
            << (result.indefinite ? ": a direction of non-positive curvature, the matrix is not positive definite" : "");
        throw NotConverged(msg.str(), result.iterations, result.relative_residual);
    }
    b = m.x;
    m.warm.remember(b);
}

std::size_t ConjugateGradient::iterations() const { return impl_->iterations; }
std::size_t ConjugateGradient::solves() const { return impl_->solves; }
const ConjugateGradient::Options& ConjugateGradient::options() const { return impl_->options; }

}  // namespace lubdyn
