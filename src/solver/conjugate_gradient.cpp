#include <lubdyn/core/parallel.hpp>
#include <lubdyn/solver/conjugate_gradient.hpp>
#include <lubdyn/solver/pcg.hpp>

#include <Eigen/Cholesky>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <sstream>
#include <tuple>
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
    // A particle's 6 dofs (U, Ω): the pair blocks of the form [[A, [b]×], [[c]×, D]], A and D
    // symmetric, in 18 numbers instead of 36 (`pack_pair`); per row its diagonal block, then
    // its pair blocks, each in 18 numbers, those without the structure (a sliding contact's
    // springs) read whole from `values` instead.
    bool packs = false;
    std::vector<double> packed;
    std::vector<char> whole;  // per block: it does not have the structure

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

    // Where row r's blocks begin in `packed`: 36 numbers for each row before it, 18 for each
    // of their pair blocks.
    std::size_t packed_row(int r) const {
        const auto rr = static_cast<std::size_t>(r);
        return 18 * (rr + static_cast<std::size_t>(start[rr]));
    }

    // Packs the pair blocks that have the structure (b = 6), so that a product reads about
    // half the bytes: at large N it waits on memory more than on arithmetic.
    void pack(int threads) {
        packs = b == 6 && !block_diagonal();
        if (!packs) return;
        whole.resize(column.size());
        packed.resize(packed_row(rows));
#pragma omp parallel for num_threads(threads) schedule(static)
        for (int r = 0; r < rows; ++r) {
            const int diagonal = start[static_cast<std::size_t>(r)];
            double* out = std::copy_n(block(diagonal), 36, packed.data() + packed_row(r));
            for (int k = diagonal + 1; k < start[static_cast<std::size_t>(r) + 1]; ++k, out += 18) {
                whole[static_cast<std::size_t>(k)] = pack_pair(block(k), out) ? 0 : 1;
            }
        }
    }

    // A pair block of R_FU (and of h K_C) couples force to translation by A = X nn + Y (I − nn)
    // and to rotation by Y ε·n, torque to translation by Y ε·n and to rotation by a symmetric
    // D (MODEL.md sections 3 and 6): M = [[A, [b]×], [[c]×, D]] with [v]× w = v × w. Writes A's
    // and D's upper triangles, then (b_k, −c_k) for k = 0, 1, 2 (18 numbers) from the
    // column-major block m, and says whether m has that structure to 10⁻¹² of its largest entry.
    static bool pack_pair(const double* m, double* s) {
        const auto at = [m](int i, int j) { return m[i + 6 * j]; };
        double scale = 0.0, off = 0.0;
        for (int e = 0; e < 36; ++e) scale = std::max(scale, std::abs(m[e]));
        for (const int d : {0, 3}) {  // A, then D
            for (int i = 0; i < 3; ++i) {
                for (int j = i; j < 3; ++j) {
                    *s++ = 0.5 * (at(d + i, d + j) + at(d + j, d + i));
                    off = std::max(off, std::abs(at(d + i, d + j) - at(d + j, d + i)));
                }
            }
        }
        for (int i = 0; i < 3; ++i) {
            const int j = (i + 1) % 3, k = (i + 2) % 3;  // [v]×: (k, j) = v_i = −(j, k)
            for (const auto& [r, c, sign] : {std::tuple{0, 3, 1.0}, std::tuple{3, 0, -1.0}}) {  // b_i, −c_i
                *s++ = sign * 0.5 * (at(r + k, c + j) - at(r + j, c + k));
                off = std::max({off, std::abs(at(r + k, c + j) + at(r + j, c + k)), std::abs(at(r + i, c + i))});
            }
        }
        return off <= 1e-12 * scale;
    }

    // Two lanes of a product: row r's sum (M x_c) and column c's output (Mᵀ x_r), which take
    // the same coefficients of M: one vector operation serves both (SSE2, NEON).
    using Lanes = double __attribute__((vector_size(16)));
    static Lanes lanes(const double* p) {
        Lanes v;
        std::memcpy(&v, p, sizeof v);
        return v;
    }
    static Lanes swapped(Lanes v) { return __builtin_shufflevector(v, v, 1, 0); }

    // o_i = (sum_i, z_i) += ((M x)_i, (Mᵀ w)_i) for a packed pair block s, with
    // Mᵀ = [[A, −[c]×], [−[b]×, D]]; the first lanes of o carry the row's sums from block to block.
    static void multiply_pair(const double* s, const double* x, const double* w, Lanes* o, double* z) {
        Lanes v[6], a[6], d[6];
        for (int i = 0; i < 6; ++i) {
            v[i] = Lanes{x[i], w[i]};
            a[i] = Lanes{s[i], s[i]};
            d[i] = Lanes{s[6 + i], s[6 + i]};
            o[i][1] = z[i];
        }
        const Lanes u0 = lanes(s + 12), u1 = lanes(s + 14), u2 = lanes(s + 16);  // (b_k, −c_k)
        const Lanes t0 = swapped(u0), t1 = swapped(u1), t2 = swapped(u2);        // (−c_k, b_k)
        o[0] += a[0] * v[0] + a[1] * v[1] + a[2] * v[2] + u1 * v[5] - u2 * v[4];
        o[1] += a[1] * v[0] + a[3] * v[1] + a[4] * v[2] + u2 * v[3] - u0 * v[5];
        o[2] += a[2] * v[0] + a[4] * v[1] + a[5] * v[2] + u0 * v[4] - u1 * v[3];
        o[3] += t2 * v[1] - t1 * v[2] + d[0] * v[3] + d[1] * v[4] + d[2] * v[5];
        o[4] += t0 * v[2] - t2 * v[0] + d[1] * v[3] + d[3] * v[4] + d[4] * v[5];
        o[5] += t1 * v[0] - t0 * v[1] + d[2] * v[3] + d[4] * v[4] + d[5] * v[5];
        for (int i = 0; i < 6; ++i) z[i] = o[i][1];
    }

    // The rows of each thread's range, and the sums of the threads after the first added into y.
    template <class Rows>
    void multiply_rows(double* y, Rows&& rows_of) const {
        const int parts = static_cast<int>(share.size()) - 1;
        const auto n = static_cast<std::ptrdiff_t>(rows) * b;
#pragma omp parallel num_threads(parts)
        {
            // Each part once, also where OpenMP gives fewer threads than asked for.
            for (int t = omp_get_thread_num(); t < parts; t += omp_get_num_threads()) {
                double* out = t == 0 ? y : partial[static_cast<std::size_t>(t) - 1].data();
                const int from = share[static_cast<std::size_t>(t)], to = share[static_cast<std::size_t>(t) + 1];
                std::fill(out + static_cast<std::ptrdiff_t>(from) * b, out + n, 0.0);
                rows_of(from, to, out);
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

    void multiply_packed(const double* x, double* y) const {
        using Vec6 = Eigen::Matrix<double, 6, 1>;
        using Mat6 = Eigen::Matrix<double, 6, 6>;
        multiply_rows(y, [&](int from, int to, double* out) {
            for (int r = from; r < to; ++r) {
                const double* s = packed.data() + packed_row(r);
                const double* xr = x + static_cast<std::ptrdiff_t>(r) * 6;
                Vec6 sum = Eigen::Map<const Mat6>(s) * Eigen::Map<const Vec6>(xr);
                s += 36;
                Lanes o[6];
                for (int i = 0; i < 6; ++i) o[i] = Lanes{0.0, 0.0};
                for (int k = start[static_cast<std::size_t>(r)] + 1; k < start[static_cast<std::size_t>(r) + 1]; ++k, s += 18) {
                    const auto c = static_cast<std::ptrdiff_t>(column[static_cast<std::size_t>(k)]) * 6;
                    if (!whole[static_cast<std::size_t>(k)]) {
                        multiply_pair(s, x + c, xr, o, out + c);
                        continue;
                    }
                    const Eigen::Map<const Mat6> m(block(k));
                    sum.noalias() += m * Eigen::Map<const Vec6>(x + c);
                    Eigen::Map<Vec6>(out + c).noalias() += m.transpose() * Eigen::Map<const Vec6>(xr);
                }
                for (int i = 0; i < 6; ++i) out[static_cast<std::ptrdiff_t>(r) * 6 + i] += sum[i] + o[i][0];
            }
        });
    }

    template <int B>
    void multiply_blocks(const double* x, double* y) const {
        constexpr int most = B == Eigen::Dynamic ? max_block : B;
        using Block = Eigen::Matrix<double, B, B, 0, most, most>;
        using Segment = Eigen::Matrix<double, B, 1, 0, most, 1>;
        const auto block_at = [&](int k) { return Eigen::Map<const Block>(block(k), b, b); };
        const auto segment = [&](const double* v, int r) { return Eigen::Map<const Segment>(v + static_cast<std::ptrdiff_t>(r) * b, b); };
        if (block_diagonal()) {
#pragma omp parallel for num_threads(static_cast<int>(share.size()) - 1) schedule(static)
            for (int r = 0; r < rows; ++r) Eigen::Map<Segment>(y + static_cast<std::ptrdiff_t>(r) * b, b).noalias() = block_at(r) * segment(x, r);
            return;
        }
        multiply_rows(y, [&](int from, int to, double* out) {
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
        });
    }

    // y = A x on the threads `divide` was given: a particle's 6 dofs as `pack` left them,
    // fixed-size blocks of 3 dofs, or any other size.
    void multiply(const double* x, double* y) const {
        if (packs) return multiply_packed(x, y);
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
    m.full.pack(m.options.threads);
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
ConjugateGradient::PairBlocks ConjugateGradient::pair_blocks() const {
    const BlockRows& m = impl_->full;
    const std::size_t pairs = m.column.size() - static_cast<std::size_t>(m.rows);
    const auto whole = m.packs ? static_cast<std::size_t>(std::count(m.whole.begin(), m.whole.end(), 1)) : pairs;
    return {.packed = pairs - whole, .whole = whole};
}

}  // namespace lubdyn
