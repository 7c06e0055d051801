// CHOLMOD wrapper: the matrix is handed over without copying (a cholmod_sparse header over
// lubdyn's CSC arrays); the factor and the analysis live as long as the solver.
#include <lubdyn/solver/cholmod_solver.hpp>

#include <cholmod.h>
#include <dlfcn.h>
#include <omp.h>

#include <algorithm>
#include <string>

namespace lubdyn {

namespace {

// OpenBLAS exports openblas_set_num_threads; the reference BLAS does not, so look it up.
void set_blas_threads(int threads) {
    using SetThreads = void (*)(int);
    if (auto f = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) f(threads);
}

// CHOLMOD's OpenMP settings for the length of one call, the caller's restored after it: they
// are per thread, and left set they would also size every later parallel region of the
// process (with dynamic adjustment libgomp subtracts the load average from the cores, so a
// process that keeps one core busy got one thread in ConjugateGradient's products). Debian's
// CHOLMOD asks for 4 threads in each region; dynamic adjustment caps that, and a single
// thread makes the regions serial.
class OpenMpScope {
public:
    explicit OpenMpScope(int threads)
        : active_(threads > 0), dynamic_(omp_get_dynamic()), max_threads_(omp_get_max_threads()),
          levels_(omp_get_max_active_levels()) {
        if (!active_) return;
        omp_set_dynamic(1);
        omp_set_num_threads(threads);
        omp_set_max_active_levels(threads == 1 ? 0 : 1);
    }
    ~OpenMpScope() {
        if (!active_) return;
        omp_set_dynamic(dynamic_);
        omp_set_num_threads(max_threads_);
        omp_set_max_active_levels(levels_);
    }
    OpenMpScope(const OpenMpScope&) = delete;
    OpenMpScope& operator=(const OpenMpScope&) = delete;

private:
    bool active_;
    int dynamic_, max_threads_, levels_;
};

cholmod_sparse header(const SymmetricCsc& a) {
    cholmod_sparse s{};
    s.nrow = s.ncol = static_cast<std::size_t>(a.n);
    s.nzmax = a.values.size();
    s.p = const_cast<int*>(a.colptr.data());
    s.i = const_cast<int*>(a.rowind.data());
    s.x = const_cast<double*>(a.values.data());
    s.stype = 1;  // upper triangle stored
    s.itype = CHOLMOD_INT;
    s.xtype = CHOLMOD_REAL;
    s.dtype = CHOLMOD_DOUBLE;
    s.sorted = 1;
    s.packed = 1;
    return s;
}

}  // namespace

struct CholmodSolver::Impl {
    Options options;
    cholmod_common common{};
    cholmod_factor* factor = nullptr;

    explicit Impl(Options opts) : options(opts) {
        cholmod_start(&common);
        common.supernodal = options.supernodal ? CHOLMOD_SUPERNODAL : CHOLMOD_SIMPLICIAL;
        common.final_ll = 1;
        common.quick_return_if_not_posdef = 1;
        if (options.threads > 0) set_blas_threads(options.threads);
    }
    ~Impl() {
        if (factor) cholmod_free_factor(&factor, &common);
        cholmod_finish(&common);
    }
    Impl(const Impl&) = delete;
    Impl& operator=(const Impl&) = delete;
};

CholmodSolver::CholmodSolver() : CholmodSolver(Options{}) {}
CholmodSolver::CholmodSolver(Options options) : impl_(std::make_unique<Impl>(options)) {}
CholmodSolver::CholmodSolver(const CholmodSolver& other) : CholmodSolver(other.impl_->options) {}
CholmodSolver::~CholmodSolver() = default;
CholmodSolver::CholmodSolver(CholmodSolver&&) noexcept = default;
CholmodSolver& CholmodSolver::operator=(CholmodSolver&&) noexcept = default;

void CholmodSolver::analyze(const SymmetricCsc& a) {
    auto& c = impl_->common;
    const OpenMpScope threads(impl_->options.threads);
    if (impl_->factor) cholmod_free_factor(&impl_->factor, &c);
    cholmod_sparse s = header(a);
    impl_->factor = cholmod_analyze(&s, &c);
    if (!impl_->factor || c.status < CHOLMOD_OK) throw NumericalError("CHOLMOD analysis failed");
}

void CholmodSolver::factorize(const SymmetricCsc& a) {
    auto& c = impl_->common;
    if (!impl_->factor) analyze(a);
    const OpenMpScope threads(impl_->options.threads);
    cholmod_sparse s = header(a);
    cholmod_factorize(&s, impl_->factor, &c);
    if (c.status == CHOLMOD_NOT_POSDEF) {
        const std::size_t k = impl_->factor->minor;
        const auto* perm = static_cast<const int*>(impl_->factor->Perm);
        const std::size_t column = perm ? static_cast<std::size_t>(perm[k]) : k;
        throw NotPositiveDefinite("matrix is not positive definite at column " + std::to_string(column), column);
    }
    if (c.status < CHOLMOD_OK) throw NumericalError("CHOLMOD factorization failed (status " + std::to_string(c.status) + ")");
}

void CholmodSolver::solve(Eigen::MatrixXd& b) const {
    auto& c = impl_->common;
    if (!impl_->factor) throw NumericalError("CholmodSolver::solve called before factorize");
    const OpenMpScope threads(impl_->options.threads);
    // Column by column: for the one or two right-hand sides of a step the supernodal solve's
    // level-2 kernels beat its level-3 path with its packing (docs/thickening.md: a
    // stress-controlled run at N = 150, two columns a step, took 12 % less time this way).
    for (Eigen::Index col = 0; col < b.cols(); ++col) {
        cholmod_dense rhs{};
        rhs.nrow = static_cast<std::size_t>(b.rows());
        rhs.ncol = 1;
        rhs.nzmax = rhs.nrow;
        rhs.d = rhs.nrow;
        rhs.x = b.col(col).data();
        rhs.xtype = CHOLMOD_REAL;
        rhs.dtype = CHOLMOD_DOUBLE;
        cholmod_dense* x = cholmod_solve(CHOLMOD_A, impl_->factor, &rhs, &c);
        if (!x) throw NumericalError("CHOLMOD solve failed");
        std::copy_n(static_cast<const double*>(x->x), b.rows(), b.col(col).data());
        cholmod_free_dense(&x, &c);
    }
}

// CHOLMOD leaves both at EMPTY (−1) until a factorization.
double CholmodSolver::factor_nonzeros() const { return impl_->factor ? std::max(0.0, impl_->common.lnz) : 0.0; }
double CholmodSolver::factor_flops() const { return impl_->factor ? std::max(0.0, impl_->common.fl) : 0.0; }

}  // namespace lubdyn
