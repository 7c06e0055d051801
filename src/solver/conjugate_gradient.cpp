#include <lubdyn/core/parallel.hpp>
#include <lubdyn/solver/conjugate_gradient.hpp>
#include <lubdyn/solver/pcg.hpp>

#include <Eigen/Cholesky>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>

#include <omp.h>

#include <algorithm>
#include <numeric>
#include <sstream>
#include <vector>

namespace lubdyn {
namespace {

constexpr int max_block = 6;  // a particle's dofs in 3D
using SmallMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, max_block, max_block>;

// Reverse Cuthill–McKee on the graph of the block rows (`neighbours`, both directions, without
// the row itself): breadth first from rows of least degree, each row's neighbours by degree,
// reversed. Rows that touch get nearby numbers, so that a product's reads of x and writes of y
// stay in cache (particles come in the generator's order, not in space).
std::vector<int> locality_order(const std::vector<std::vector<int>>& neighbours) {
    const auto n = neighbours.size();
    const auto degree = [&](int r) { return neighbours[static_cast<std::size_t>(r)].size(); };
    std::vector<int> by_degree(n);
    std::iota(by_degree.begin(), by_degree.end(), 0);
    std::stable_sort(by_degree.begin(), by_degree.end(), [&](int x, int y) { return degree(x) < degree(y); });
    std::vector<int> order;
    order.reserve(n);
    std::vector<char> seen(n, 0);
    std::vector<int> next;
    for (const int root : by_degree) {
        if (seen[static_cast<std::size_t>(root)]) continue;
        seen[static_cast<std::size_t>(root)] = 1;
        order.push_back(root);
        for (std::size_t head = order.size() - 1; head < order.size(); ++head) {
            next.clear();
            for (const int c : neighbours[static_cast<std::size_t>(order[head])]) {
                if (!seen[static_cast<std::size_t>(c)]) {
                    seen[static_cast<std::size_t>(c)] = 1;
                    next.push_back(c);
                }
            }
            std::stable_sort(next.begin(), next.end(), [&](int x, int y) { return degree(x) < degree(y); });
            order.insert(order.end(), next.begin(), next.end());
        }
    }
    std::reverse(order.begin(), order.end());
    return order;
}

// The upper block triangle of a symmetric matrix in block rows of b × b dense blocks, each
// stored column by column, a row's diagonal block first, the rows renumbered by
// `locality_order` (`order`: the original block row of each row; products take and give
// vectors in that numbering, `gather` and `scatter` convert). A product reads each block once
// and applies it and, off the diagonal, its transpose: half the values that both triangles
// would take, and memory bandwidth is what bounds a product at large N. 1/b² of the index
// storage of a compressed matrix. Threads take contiguous ranges of rows holding equal shares
// of the blocks; a transpose lands in a row at or after the range of its block's thread, so
// each thread after the first sums into a vector of its own, added into y at the end.
struct BlockRows {
    int b = 1, rows = 0;
    std::vector<int> start, column;  // per block row: its first block (the diagonal); per block: its column
    std::vector<double> values;
    std::vector<int> first, second;  // per entry of the upper triangle: where its value goes, and its mirror (-1: none)
    std::vector<int> order;          // per block row: the block row of the original numbering
    std::vector<int> share;          // per thread, and one more: the block row its range begins at
    mutable std::vector<Eigen::VectorXd> partial;  // per thread after the first: its sums

    int find(int row, int col) const {
        const auto begin = column.begin() + start[static_cast<std::size_t>(row)];
        const auto end = column.begin() + start[static_cast<std::size_t>(row) + 1];
        return static_cast<int>(std::lower_bound(begin, end, col) - column.begin());
    }

    const double* block(int k) const { return values.data() + static_cast<std::size_t>(k) * static_cast<std::size_t>(b * b); }

    // Only diagonal blocks (the preconditioner): a product has no transposes to scatter.
    bool block_diagonal() const { return column.size() == static_cast<std::size_t>(rows); }

    void map(const SymmetricCsc& a, int threads) {
        b = a.block;
        rows = a.n / b;
        const auto n = static_cast<std::size_t>(rows);
        std::vector<std::vector<int>> cols(n);
        for (int c = 0; c < a.n; ++c) {
            for (int k = a.colptr[c]; k < a.colptr[c + 1]; ++k) {
                const int br = a.rowind[k] / b, bc = c / b;
                if (br == bc) continue;
                cols[static_cast<std::size_t>(br)].push_back(bc);
                cols[static_cast<std::size_t>(bc)].push_back(br);
            }
        }
        for (auto& c : cols) {
            std::sort(c.begin(), c.end());
            c.erase(std::unique(c.begin(), c.end()), c.end());
        }
        order = locality_order(cols);
        std::vector<int> rank(n);
        for (int r = 0; r < rows; ++r) rank[static_cast<std::size_t>(order[static_cast<std::size_t>(r)])] = r;
        // The upper triangle in the new numbering: each row its diagonal and its later neighbours.
        start.assign(n + 1, 0);
        column.clear();
        for (int r = 0; r < rows; ++r) {
            column.push_back(r);
            for (const int c : cols[static_cast<std::size_t>(order[static_cast<std::size_t>(r)])]) {
                if (rank[static_cast<std::size_t>(c)] > r) column.push_back(rank[static_cast<std::size_t>(c)]);
            }
            std::sort(column.begin() + start[static_cast<std::size_t>(r)], column.end());
            start[static_cast<std::size_t>(r) + 1] = static_cast<int>(column.size());
        }
        values.assign(column.size() * static_cast<std::size_t>(b * b), 0.0);
        first.assign(a.values.size(), -1);
        second.assign(a.values.size(), -1);
        for (int c = 0; c < a.n; ++c) {
            const int nc = rank[static_cast<std::size_t>(c / b)], ic = c % b;
            int block_row = -1, nr = 0, at = 0;  // a column's rows come sorted, a block's b at a time
            for (int k = a.colptr[c]; k < a.colptr[c + 1]; ++k) {
                const int r = a.rowind[k], ir = r % b;
                if (r / b != block_row) {
                    block_row = r / b;
                    nr = rank[static_cast<std::size_t>(block_row)];
                    at = (nr <= nc ? find(nr, nc) : find(nc, nr)) * b * b;
                }
                const auto e = static_cast<std::size_t>(k);
                if (nr <= nc) {
                    first[e] = at + ic * b + ir;
                    if (nr == nc && ir != ic) second[e] = at + ir * b + ic;
                } else {  // renumbered below the diagonal: the transpose's place
                    first[e] = at + ir * b + ic;
                }
            }
        }
        divide(threads);
    }

    // y in this numbering from x in the original one, and back.
    void gather(const double* x, double* y) const {
        for (int r = 0; r < rows; ++r) std::copy_n(x + static_cast<std::ptrdiff_t>(order[static_cast<std::size_t>(r)]) * b, b, y + static_cast<std::ptrdiff_t>(r) * b);
    }
    void scatter(const double* y, double* x) const {
        for (int r = 0; r < rows; ++r) std::copy_n(y + static_cast<std::ptrdiff_t>(r) * b, b, x + static_cast<std::ptrdiff_t>(order[static_cast<std::size_t>(r)]) * b);
    }

    // A block-diagonal matrix of `count` blocks of b × b (values to be written).
    void map_diagonal(int count, int size, int threads) {
        b = size;
        rows = count;
        start.resize(static_cast<std::size_t>(rows) + 1);
        column.resize(static_cast<std::size_t>(rows));
        for (int r = 0; r <= rows; ++r) start[static_cast<std::size_t>(r)] = r;
        for (int r = 0; r < rows; ++r) column[static_cast<std::size_t>(r)] = r;
        values.resize(static_cast<std::size_t>(rows) * static_cast<std::size_t>(b * b));
        divide(threads);
    }

    void divide(int threads) {
        share.assign(static_cast<std::size_t>(threads) + 1, rows);
        share[0] = 0;
        const auto blocks = static_cast<long>(column.size());
        for (int t = 1; t < threads; ++t) {
            const long target = blocks * t / threads;
            share[static_cast<std::size_t>(t)] = static_cast<int>(std::lower_bound(start.begin(), start.end() - 1, target) - start.begin());
        }
        partial.assign(block_diagonal() ? 0 : static_cast<std::size_t>(threads - 1), Eigen::VectorXd::Zero(static_cast<Eigen::Index>(rows) * b));
    }

    // Every entry has places of its own: the threads' writes never meet.
    void fill(const SymmetricCsc& a, int threads) {
        const auto entries = static_cast<std::ptrdiff_t>(first.size());
#pragma omp parallel for num_threads(threads) schedule(static)
        for (std::ptrdiff_t e = 0; e < entries; ++e) {
            const auto k = static_cast<std::size_t>(e);
            values[static_cast<std::size_t>(first[k])] = a.values[k];
            if (second[k] >= 0) values[static_cast<std::size_t>(second[k])] = a.values[k];
        }
    }

    template <int B>
    void multiply_blocks(const double* x, double* y) const {
        constexpr int most = B == Eigen::Dynamic ? max_block : B;
        using Block = Eigen::Matrix<double, B, B, 0, most, most>;
        using Segment = Eigen::Matrix<double, B, 1, 0, most, 1>;
        const auto block_at = [&](int k) { return Eigen::Map<const Block>(block(k), b, b); };
        const auto segment = [&](const double* v, int r) { return Eigen::Map<const Segment>(v + static_cast<std::ptrdiff_t>(r) * b, b); };
        const int parts = static_cast<int>(share.size()) - 1;
        if (block_diagonal()) {
#pragma omp parallel for num_threads(parts) schedule(static)
            for (int r = 0; r < rows; ++r) Eigen::Map<Segment>(y + static_cast<std::ptrdiff_t>(r) * b, b).noalias() = block_at(r) * segment(x, r);
            return;
        }
        const auto n = static_cast<std::ptrdiff_t>(rows) * b;
#pragma omp parallel num_threads(parts)
        {
            // Each part once, also where OpenMP gives fewer threads than asked for.
            for (int t = omp_get_thread_num(); t < parts; t += omp_get_num_threads()) {
                double* out = t == 0 ? y : partial[static_cast<std::size_t>(t) - 1].data();
                const int from = share[static_cast<std::size_t>(t)], to = share[static_cast<std::size_t>(t) + 1];
                std::fill(out + static_cast<std::ptrdiff_t>(from) * b, out + n, 0.0);
                for (int r = from; r < to; ++r) {
                    const Segment xr = segment(x, r);
                    Segment sum = block_at(start[static_cast<std::size_t>(r)]) * xr;
                    for (int k = start[static_cast<std::size_t>(r)] + 1; k < start[static_cast<std::size_t>(r) + 1]; ++k) {
                        const int c = column[static_cast<std::size_t>(k)];
                        sum.noalias() += block_at(k) * segment(x, c);
                        Eigen::Map<Segment>(out + static_cast<std::ptrdiff_t>(c) * b, b).noalias() += block_at(k).transpose() * xr;
                    }
                    Eigen::Map<Segment>(out + static_cast<std::ptrdiff_t>(r) * b, b) += sum;
                }
            }
#pragma omp barrier
#pragma omp for schedule(static)
            for (std::ptrdiff_t i = 0; i < n; ++i) {
                for (int t = 1; t < parts && static_cast<std::ptrdiff_t>(share[static_cast<std::size_t>(t)]) * b <= i; ++t) {
                    y[i] += partial[static_cast<std::size_t>(t) - 1][i];
                }
            }
        }
    }

    // y = A x on the threads `divide` was given; fixed-size blocks for a particle's 6 and 3 dofs.
    void multiply(const double* x, double* y) const {
        switch (b) {
        case 6: multiply_blocks<6>(x, y); break;
        case 3: multiply_blocks<3>(x, y); break;
        default: multiply_blocks<Eigen::Dynamic>(x, y);
        }
    }
};

// PCG's vector operations on the solver's threads where a vector is long enough to pay for a
// parallel region (one per operation), on one otherwise.
struct ThreadedVectorOps {
    int threads = 1;
    std::size_t min_per_thread = 1;  // entries

    int team(Eigen::Index n) const { return threads_for(static_cast<std::size_t>(n), min_per_thread, threads); }

    double dot(Eigen::Ref<const Eigen::VectorXd> a, Eigen::Ref<const Eigen::VectorXd> b) const {
        const Eigen::Index n = a.size();
        const int t = team(n);
        if (t == 1) return SerialVectorOps::dot(a, b);
        const double *x = a.data(), *y = b.data();
        double s = 0.0;
#pragma omp parallel for simd num_threads(t) schedule(static) reduction(+ : s)
        for (Eigen::Index k = 0; k < n; ++k) s += x[k] * y[k];
        return s;
    }

    double step(Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> r, Eigen::Ref<const Eigen::VectorXd> p,
                Eigen::Ref<const Eigen::VectorXd> q, double alpha) const {
        const Eigen::Index n = x.size();
        const int t = team(n);
        if (t == 1) return SerialVectorOps::step(x, r, p, q, alpha);
        double *xs = x.data(), *rs = r.data();
        const double *ps = p.data(), *qs = q.data();
        double rr = 0.0;
#pragma omp parallel for simd num_threads(t) schedule(static) reduction(+ : rr)
        for (Eigen::Index k = 0; k < n; ++k) {
            xs[k] += alpha * ps[k];
            rs[k] -= alpha * qs[k];
            rr += rs[k] * rs[k];
        }
        return rr;
    }

    void direction(Eigen::Ref<Eigen::VectorXd> p, Eigen::Ref<const Eigen::VectorXd> z, double beta) const {
        const Eigen::Index n = p.size();
        const int t = team(n);
        if (t == 1) return SerialVectorOps::direction(p, z, beta);
        double* ps = p.data();
        const double* zs = z.data();
#pragma omp parallel for simd num_threads(t) schedule(static)
        for (Eigen::Index k = 0; k < n; ++k) ps[k] = zs[k] + beta * ps[k];
    }
};

}  // namespace

struct ConjugateGradient::Impl {
    Options options;
    bool ready = false;  // a matrix is factorized
    BlockRows inverse;   // block Jacobi: the inverse of each diagonal block, a block-diagonal matrix
    Eigen::SparseMatrix<double> upper;    // a copy for Eigen's incomplete Cholesky
    Eigen::IncompleteCholesky<double, Eigen::Upper> incomplete;
    WarmStart warm;  // in the original numbering, so that a new pattern keeps it
    PcgWorkspace work;
    Eigen::MatrixXd x, rhs;      // in the products' numbering
    Eigen::VectorXd original, solved;  // a column in the original numbering
    BlockRows full;  // the matrix the products use
    std::size_t iterations = 0, solves = 0;

    void invert_blocks() {
        const int b = full.b;
        if (inverse.rows != full.rows || inverse.b != b) inverse.map_diagonal(full.rows, b, options.threads);
        int failed = -1;
#pragma omp parallel for num_threads(options.threads) schedule(static)
        for (int r = 0; r < full.rows; ++r) {
            const auto d = Eigen::Map<const SmallMatrix>(
                full.block(full.start[static_cast<std::size_t>(r)]), b, b);
            const Eigen::LLT<SmallMatrix> llt(d);
            if (llt.info() != Eigen::Success) {
#pragma omp critical
                if (const int column = full.order[static_cast<std::size_t>(r)] * b; failed < 0 || column < failed) failed = column;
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
        if (options.preconditioner == Preconditioner::incomplete_cholesky) {  // factorized in the original numbering
            for (Eigen::Index c : cols) {
                full.scatter(r.col(c).data(), original.data());
                solved = incomplete.solve(original);
                full.gather(solved.data(), z.col(c).data());
            }
            return;
        }
        for (Eigen::Index c : cols) inverse.multiply(r.col(c).data(), z.col(c).data());
    }
};

ConjugateGradient::ConjugateGradient() : ConjugateGradient(Options{}) {}

ConjugateGradient::ConjugateGradient(Options options) : impl_(std::make_unique<Impl>()) {
    require_in_range("tolerance", options.tolerance, 0.0, 1e-3);
    require_parameter(options.max_iterations >= 1, "max_iterations", options.max_iterations, ">= 1");
    require_parameter(options.threads >= 1, "threads", options.threads, ">= 1");
    require_parameter(options.min_entries_per_thread >= 1, "min_entries_per_thread", options.min_entries_per_thread, ">= 1");
    impl_->options = options;
}

ConjugateGradient::~ConjugateGradient() = default;
ConjugateGradient::ConjugateGradient(const ConjugateGradient& other) : ConjugateGradient(other.impl_->options) {}
ConjugateGradient::ConjugateGradient(ConjugateGradient&&) noexcept = default;
ConjugateGradient& ConjugateGradient::operator=(ConjugateGradient&&) noexcept = default;

void ConjugateGradient::analyze(const SymmetricCsc& a) {
    require_parameter(a.block >= 1 && a.block <= max_block && a.n % a.block == 0, "block", a.block,
                      "in [1, " + std::to_string(max_block) + "] and a divisor of the matrix size " + std::to_string(a.n));
    impl_->full.map(a, impl_->options.threads);
    impl_->ready = false;
}

void ConjugateGradient::factorize(const SymmetricCsc& a) {
    Impl& m = *impl_;
    if (a.block != m.full.b || a.values.size() != m.full.first.size()) analyze(a);
    m.full.fill(a, m.options.threads);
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
    m.rhs.resize(b.rows(), b.cols());
    m.original.resize(b.rows());
    for (Eigen::Index c = 0; c < b.cols(); ++c) {
        m.warm.guess(static_cast<std::size_t>(c), m.original);
        m.full.gather(m.original.data(), m.x.col(c).data());
        m.full.gather(b.col(c).data(), m.rhs.col(c).data());
    }
    auto multiply_by = [&](Eigen::Ref<const Eigen::VectorXd> p, Eigen::Ref<Eigen::VectorXd> q) {
        m.full.multiply(p.data(), q.data());
    };
    auto precondition = [&](const Eigen::MatrixXd& r, const std::vector<Eigen::Index>& cols, Eigen::MatrixXd& z) {
        m.precondition(r, cols, z);
    };
    const PcgResult result = pcg(multiply_by, precondition, m.rhs, m.x, m.options.tolerance, m.options.max_iterations, m.work,
                                  relaxation, ThreadedVectorOps{.threads = m.options.threads, .min_per_thread = m.options.min_entries_per_thread});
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
    for (Eigen::Index c = 0; c < b.cols(); ++c) m.full.scatter(m.x.col(c).data(), b.col(c).data());
    m.warm.remember(b);
}

std::size_t ConjugateGradient::iterations() const { return impl_->iterations; }
std::size_t ConjugateGradient::solves() const { return impl_->solves; }
const ConjugateGradient::Options& ConjugateGradient::options() const { return impl_->options; }

}  // namespace lubdyn
