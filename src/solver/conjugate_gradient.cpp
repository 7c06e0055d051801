#include <lubdyn/solver/conjugate_gradient.hpp>
#include <lubdyn/solver/pcg.hpp>

#include <Eigen/Cholesky>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>

#include <algorithm>
#include <sstream>
#include <vector>

namespace lubdyn {
namespace {

constexpr int max_block = 6;  // a particle's dofs in 3D
using SmallMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, max_block, max_block>;

// The full matrix (both triangles) in block rows of b × b dense blocks, each stored column by
// column: a product reads every block once, block rows in parallel, with no scatter and 1/b² of
// the index storage of a compressed matrix (the upper triangle alone would need a scatter).
struct BlockRows {
    int b = 1, rows = 0;
    std::vector<int> start, column, diagonal;  // per block row: first block, its diagonal block
    std::vector<double> values;
    std::vector<int> first, second;  // per entry of the upper triangle: where its value goes (-1: nowhere)

    int find(int row, int col) const {
        const auto begin = column.begin() + start[static_cast<std::size_t>(row)];
        const auto end = column.begin() + start[static_cast<std::size_t>(row) + 1];
        return static_cast<int>(std::lower_bound(begin, end, col) - column.begin());
    }

    void map(const SymmetricCsc& a) {
        b = a.block;
        rows = a.n / b;
        std::vector<std::vector<int>> cols(static_cast<std::size_t>(rows));
        for (int c = 0; c < a.n; ++c) {
            for (int k = a.colptr[c]; k < a.colptr[c + 1]; ++k) {
                const int row = a.rowind[k] / b, col = c / b;
                cols[static_cast<std::size_t>(row)].push_back(col);
                cols[static_cast<std::size_t>(col)].push_back(row);
            }
        }
        start.assign(static_cast<std::size_t>(rows) + 1, 0);
        column.clear();
        for (int r = 0; r < rows; ++r) {
            auto& c = cols[static_cast<std::size_t>(r)];
            std::sort(c.begin(), c.end());
            c.erase(std::unique(c.begin(), c.end()), c.end());
            column.insert(column.end(), c.begin(), c.end());
            start[static_cast<std::size_t>(r) + 1] = static_cast<int>(column.size());
        }
        diagonal.resize(static_cast<std::size_t>(rows));
        for (int r = 0; r < rows; ++r) diagonal[static_cast<std::size_t>(r)] = find(r, r);
        values.assign(column.size() * static_cast<std::size_t>(b * b), 0.0);
        first.assign(a.values.size(), -1);
        second.assign(a.values.size(), -1);
        for (int c = 0; c < a.n; ++c) {
            for (int k = a.colptr[c]; k < a.colptr[c + 1]; ++k) {
                const int r = a.rowind[k], br = r / b, bc = c / b, ir = r % b, ic = c % b;
                const auto e = static_cast<std::size_t>(k);
                first[e] = find(br, bc) * b * b + ic * b + ir;
                if (br != bc) second[e] = find(bc, br) * b * b + ir * b + ic;
                else if (ir != ic) second[e] = find(br, bc) * b * b + ir * b + ic;
            }
        }
    }

    void fill(const SymmetricCsc& a) {
        for (std::size_t e = 0; e < first.size(); ++e) {
            values[static_cast<std::size_t>(first[e])] = a.values[e];
            if (second[e] >= 0) values[static_cast<std::size_t>(second[e])] = a.values[e];
        }
    }

    template <int B>
    void multiply_blocks(const double* x, double* y, int threads) const {
        constexpr int most = B == Eigen::Dynamic ? max_block : B;
        using Block = Eigen::Matrix<double, B, B, 0, most, most>;
        using Segment = Eigen::Matrix<double, B, 1, 0, most, 1>;
#pragma omp parallel for num_threads(threads) schedule(static)
        for (int r = 0; r < rows; ++r) {
            Segment sum = Segment::Zero(b);
            for (int k = start[static_cast<std::size_t>(r)]; k < start[static_cast<std::size_t>(r) + 1]; ++k) {
                sum.noalias() += Eigen::Map<const Block>(values.data() + static_cast<std::size_t>(k) * b * b, b, b) *
                                 Eigen::Map<const Segment>(x + static_cast<std::ptrdiff_t>(column[static_cast<std::size_t>(k)]) * b, b);
            }
            Eigen::Map<Segment>(y + static_cast<std::ptrdiff_t>(r) * b, b) = sum;
        }
    }

    // y = A x, on `threads` OpenMP threads; fixed-size blocks for a particle's 6 and 3 dofs.
    void multiply(const double* x, double* y, int threads) const {
        switch (b) {
        case 6: multiply_blocks<6>(x, y, threads); break;
        case 3: multiply_blocks<3>(x, y, threads); break;
        default: multiply_blocks<Eigen::Dynamic>(x, y, threads);
        }
    }
};

}  // namespace

struct ConjugateGradient::Impl {
    Options options;
    bool ready = false;  // a matrix is factorized
    BlockRows inverse;   // block Jacobi: the inverse of each diagonal block, a block-diagonal matrix
    Eigen::SparseMatrix<double> upper;    // a copy for Eigen's incomplete Cholesky
    Eigen::IncompleteCholesky<double, Eigen::Upper> incomplete;
    WarmStart warm;
    PcgWorkspace work;
    Eigen::MatrixXd x;
    BlockRows full;  // the matrix the products use
    std::size_t iterations = 0, solves = 0;

    void invert_blocks() {
        const int b = full.b;
        if (inverse.rows != full.rows || inverse.b != b) {
            inverse.b = b;
            inverse.rows = full.rows;
            inverse.start.resize(static_cast<std::size_t>(full.rows) + 1);
            inverse.column.resize(static_cast<std::size_t>(full.rows));
            for (int r = 0; r <= full.rows; ++r) inverse.start[static_cast<std::size_t>(r)] = r;
            for (int r = 0; r < full.rows; ++r) inverse.column[static_cast<std::size_t>(r)] = r;
            inverse.values.resize(static_cast<std::size_t>(full.rows) * static_cast<std::size_t>(b * b));
        }
        int failed = -1;
#pragma omp parallel for num_threads(options.threads) schedule(static)
        for (int r = 0; r < full.rows; ++r) {
            const auto d = Eigen::Map<const SmallMatrix>(
                full.values.data() + static_cast<std::size_t>(full.diagonal[static_cast<std::size_t>(r)]) * b * b, b, b);
            const Eigen::LLT<SmallMatrix> llt(d);
            if (llt.info() != Eigen::Success) {
#pragma omp critical
                if (failed < 0 || r * b < failed) failed = r * b;
                continue;
            }
            Eigen::Map<Eigen::MatrixXd>(inverse.values.data() + static_cast<std::size_t>(r) * b * b, b, b) =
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
        for (Eigen::Index c : cols) inverse.multiply(r.col(c).data(), z.col(c).data(), options.threads);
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
    impl_->full.map(a);
    impl_->ready = false;
    impl_->warm.clear();
}

void ConjugateGradient::factorize(const SymmetricCsc& a) {
    Impl& m = *impl_;
    if (a.block != m.full.b || a.values.size() != m.full.first.size()) analyze(a);
    m.full.fill(a);
    m.ready = true;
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

void ConjugateGradient::solve(Eigen::MatrixXd& b, std::span<const double> relaxation) {
    Impl& m = *impl_;
    if (!m.ready) throw NumericalError("ConjugateGradient::solve called before factorize");
    m.x.resize(b.rows(), b.cols());
    for (Eigen::Index c = 0; c < b.cols(); ++c) m.warm.guess(static_cast<std::size_t>(c), m.x.col(c));
    auto multiply_by = [&](Eigen::Ref<const Eigen::VectorXd> p, Eigen::Ref<Eigen::VectorXd> q) {
        m.full.multiply(p.data(), q.data(), m.options.threads);
    };
    auto precondition = [&](const Eigen::MatrixXd& r, const std::vector<Eigen::Index>& cols, Eigen::MatrixXd& z) {
        m.precondition(r, cols, z);
    };
    const PcgResult result = pcg(multiply_by, precondition, b, m.x, m.options.tolerance, m.options.max_iterations, m.work,
                                  relaxation);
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
