#include <lubdyn/solver/pcg.hpp>
#include <lubdyn/solver/petsc_amg.hpp>

#include <petscksp.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <vector>

namespace lubdyn {
namespace {

void check(PetscErrorCode code, const char* what) {
    if (code == 0) return;
    const char* text = nullptr;
    PetscErrorMessage(code, &text, nullptr);
    throw NumericalError(std::string("PETSc: ") + what + " failed: " + (text ? text : "error " + std::to_string(code)));
}

// PETSc (and MPI as a singleton) once per process, before the first solver; errors are returned
// to us, not printed, and PETSc installs no signal handler (the driver has its own).
void initialize_petsc() {
    PetscBool done = PETSC_FALSE;
    check(PetscInitialized(&done), "PetscInitialized");
    if (done) return;
    check(PetscOptionsSetValue(nullptr, "-no_signal_handler", nullptr), "PetscOptionsSetValue");
    check(PetscInitializeNoArguments(), "PetscInitialize");
    check(PetscPushErrorHandler(PetscReturnErrorHandler, nullptr), "PetscPushErrorHandler");
}

using Clock = std::chrono::steady_clock;

}  // namespace

struct PetscAmg::Impl {
    Options options;
    Mat A = nullptr;
    KSP ksp = nullptr;
    Vec x = nullptr, b = nullptr;
    // The full matrix in CSR (PETSc's AIJ keeps both triangles): row pointers, columns, and for
    // each entry the entry of the upper-triangle CSC it copies.
    std::vector<PetscInt> row_start, column;
    std::vector<int> source;
    int n = -1;
    bool stale = true;   // no hierarchy for this pattern yet
    bool fresh = false;  // the hierarchy was built for the current values
    double setup_seconds = 0.0, solve_seconds = 0.0;
    std::size_t iterations = 0, setups = 0;
    WarmStart warm;

    ~Impl() { release(); }

    void release() {
        if (ksp) KSPDestroy(&ksp);
        if (A) MatDestroy(&A);
        if (x) VecDestroy(&x);
        if (b) VecDestroy(&b);
    }

    void map_pattern(const SymmetricCsc& a) {
        n = a.n;
        std::vector<PetscInt> count(static_cast<std::size_t>(n) + 1, 0);
        for (int c = 0; c < n; ++c) {
            for (int k = a.colptr[c]; k < a.colptr[c + 1]; ++k) {
                ++count[static_cast<std::size_t>(a.rowind[k])];
                if (a.rowind[k] != c) ++count[static_cast<std::size_t>(c)];
            }
        }
        row_start.assign(static_cast<std::size_t>(n) + 1, 0);
        for (int r = 0; r < n; ++r) row_start[static_cast<std::size_t>(r) + 1] = row_start[static_cast<std::size_t>(r)] + count[static_cast<std::size_t>(r)];
        column.resize(static_cast<std::size_t>(row_start.back()));
        source.resize(column.size());
        std::vector<PetscInt> next(row_start.begin(), row_start.end() - 1);
        // Column by column: row r of column c gives (r, c) and (c, r); in this order every row's
        // columns come out sorted (its lower part at column r itself, then the later columns).
        for (int c = 0; c < n; ++c) {
            for (int k = a.colptr[c]; k < a.colptr[c + 1]; ++k) {
                const int r = a.rowind[k];
                if (r != c) {
                    const auto slot = static_cast<std::size_t>(next[static_cast<std::size_t>(c)]++);
                    column[slot] = r;
                    source[slot] = k;
                }
                const auto slot = static_cast<std::size_t>(next[static_cast<std::size_t>(r)]++);
                column[slot] = c;
                source[slot] = k;
            }
        }
    }

    void create(const SymmetricCsc& a) {
        release();
        map_pattern(a);
        std::vector<PetscScalar> values(column.size(), 0.0);
        check(MatCreate(PETSC_COMM_SELF, &A), "MatCreate");
        check(MatSetSizes(A, n, n, n, n), "MatSetSizes");
        check(MatSetType(A, MATSEQAIJ), "MatSetType");
        check(MatSetBlockSize(A, a.block), "MatSetBlockSize");  // GAMG's near-null space: per-block constants
        check(MatSeqAIJSetPreallocationCSR(A, row_start.data(), column.data(), values.data()), "MatSeqAIJSetPreallocationCSR");
        check(MatSetOption(A, MAT_SPD, PETSC_TRUE), "MatSetOption");
        check(MatCreateVecs(A, &x, &b), "MatCreateVecs");
        check(KSPCreate(PETSC_COMM_SELF, &ksp), "KSPCreate");
        check(KSPSetType(ksp, KSPCG), "KSPSetType");
        check(KSPSetNormType(ksp, KSP_NORM_UNPRECONDITIONED), "KSPSetNormType");
        check(KSPSetTolerances(ksp, options.tolerance, 0.0, PETSC_DEFAULT, options.max_iterations), "KSPSetTolerances");
        check(KSPSetInitialGuessNonzero(ksp, PETSC_TRUE), "KSPSetInitialGuessNonzero");
        PC pc = nullptr;
        check(KSPGetPC(ksp, &pc), "KSPGetPC");
        if (options.method == Method::boomeramg) {
            check(PCSetType(pc, PCHYPRE), "PCSetType");
            check(PCHYPRESetType(pc, "boomeramg"), "PCHYPRESetType");
        } else {
            check(PCSetType(pc, PCGAMG), "PCSetType");
        }
        // Options under the prefix lubdyn_ (PETSC_OPTIONS="-lubdyn_pc_hypre_boomeramg_strong_threshold
        // 0.6", -lubdyn_ksp_view, ...) tune or inspect the solver without a rebuild.
        check(KSPSetOptionsPrefix(ksp, "lubdyn_"), "KSPSetOptionsPrefix");
        check(KSPSetFromOptions(ksp), "KSPSetFromOptions");
        stale = true;
        fresh = false;
        setup_seconds = solve_seconds = 0.0;
        warm.clear();
    }

    void set_values(const SymmetricCsc& a) {
        PetscScalar* v = nullptr;
        check(MatSeqAIJGetArray(A, &v), "MatSeqAIJGetArray");
        for (std::size_t k = 0; k < source.size(); ++k) v[k] = a.values[static_cast<std::size_t>(source[k])];
        check(MatSeqAIJRestoreArray(A, &v), "MatSeqAIJRestoreArray");  // marks the matrix changed
    }

    void rebuild() {
        const auto t0 = Clock::now();
        check(KSPSetReusePreconditioner(ksp, PETSC_FALSE), "KSPSetReusePreconditioner");
        check(KSPSetOperators(ksp, A, A), "KSPSetOperators");
        check(KSPSetUp(ksp), "KSPSetUp");
        check(KSPSetReusePreconditioner(ksp, PETSC_TRUE), "KSPSetReusePreconditioner");
        setup_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        solve_seconds = 0.0;
        stale = false;
        fresh = true;
        ++setups;
    }

    // Solves column c of rhs into out from the warm start; the reason PETSc gives.
    KSPConvergedReason solve_column(const Eigen::MatrixXd& rhs, Eigen::Index c, Eigen::MatrixXd& out) {
        warm.guess(static_cast<std::size_t>(c), out.col(c));
        check(VecPlaceArray(b, rhs.col(c).data()), "VecPlaceArray");
        check(VecPlaceArray(x, out.col(c).data()), "VecPlaceArray");
        const PetscErrorCode code = KSPSolve(ksp, b, x);
        VecResetArray(b);
        VecResetArray(x);
        check(code, "KSPSolve");
        PetscInt its = 0;
        check(KSPGetIterationNumber(ksp, &its), "KSPGetIterationNumber");
        iterations += static_cast<std::size_t>(its);
        KSPConvergedReason reason = KSP_CONVERGED_ITERATING;
        check(KSPGetConvergedReason(ksp, &reason), "KSPGetConvergedReason");
        return reason;
    }
};

PetscAmg::PetscAmg() : PetscAmg(Options{}) {}

PetscAmg::PetscAmg(Options options) : impl_(std::make_unique<Impl>()) {
    require_in_range("tolerance", options.tolerance, 0.0, 1e-3);
    require_parameter(options.max_iterations >= 1, "max_iterations", options.max_iterations, ">= 1");
    require_positive("rebuild_ratio", options.rebuild_ratio);
    impl_->options = options;
    initialize_petsc();
}

PetscAmg::~PetscAmg() = default;
PetscAmg::PetscAmg(const PetscAmg& other) : PetscAmg(other.impl_->options) {}
PetscAmg::PetscAmg(PetscAmg&&) noexcept = default;
PetscAmg& PetscAmg::operator=(PetscAmg&&) noexcept = default;

void PetscAmg::analyze(const SymmetricCsc& a) { impl_->create(a); }

void PetscAmg::factorize(const SymmetricCsc& a) {
    Impl& m = *impl_;
    if (a.n != m.n || !m.A) analyze(a);
    m.set_values(a);
    if (m.stale || m.solve_seconds > m.options.rebuild_ratio * m.setup_seconds) {
        m.rebuild();
    } else {
        check(KSPSetOperators(m.ksp, m.A, m.A), "KSPSetOperators");  // the old hierarchy, the new values
        m.fresh = false;
    }
}

void PetscAmg::solve(Eigen::MatrixXd& b) {
    Impl& m = *impl_;
    if (!m.ksp) throw NumericalError("PetscAmg::solve called before factorize");
    Eigen::MatrixXd x(b.rows(), b.cols());
    const auto t0 = Clock::now();
    for (Eigen::Index c = 0; c < b.cols(); ++c) {
        KSPConvergedReason reason = m.solve_column(b, c, x);
        if (reason < 0 && !m.fresh) {  // an old hierarchy: build one for these values and retry
            m.rebuild();
            reason = m.solve_column(b, c, x);
        }
        if (reason < 0) {
            std::ostringstream msg;
            msg << "PETSc conjugate gradients with AMG did not converge (KSPConvergedReason " << static_cast<int>(reason)
                << ", tolerance " << m.options.tolerance << ", max_iterations " << m.options.max_iterations << ")";
            throw NotConverged(msg.str(), m.iterations, std::nan(""));
        }
    }
    m.solve_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    b = x;
    m.warm.remember(b);
}

std::size_t PetscAmg::iterations() const { return impl_->iterations; }
std::size_t PetscAmg::setups() const { return impl_->setups; }
const PetscAmg::Options& PetscAmg::options() const { return impl_->options; }

}  // namespace lubdyn
