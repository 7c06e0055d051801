/// \file
/// \brief A solver policy chosen at run time among the direct factor, the reused factor,
/// conjugate gradients and (with `lubdyn::petsc`) PETSc's AMG, or by the size of the matrix
/// (needs `lubdyn::cholmod` and `lubdyn::iterative`).
#pragma once

#include <lubdyn/solver/cholmod_solver.hpp>
#include <lubdyn/solver/conjugate_gradient.hpp>
#include <lubdyn/solver/reused_factorization.hpp>
#ifdef LUBDYN_HAVE_PETSC
#include <lubdyn/solver/petsc_amg.hpp>
#endif

#include <string_view>
#include <variant>

namespace lubdyn {

/// \brief One solver policy for all of lubdyn's solvers, so that a driver that offers them
/// compiles its simulation once, not once per solver. `automatic` takes the reused factor for
/// a matrix of fewer than `crossover_unknowns` unknowns and conjugate gradients (falling back to
/// a factorization when they do not converge) from there on; the crossover is measured in
/// docs/benchmarks.md ("Iterative solves").
class SelectedSolver {
public:
    /// `amg` needs `lubdyn::petsc` (LUBDYN_HAVE_PETSC); without it the constructor refuses it.
    enum class Kind { direct, reuse, cg, amg, automatic };

    struct Options {
        Kind kind = Kind::automatic;
        /// Relative residual of the reused factor's PCG and of conjugate gradients.
        double tolerance = 1e-6;
        int threads = 1;  ///< CHOLMOD/OpenBLAS threads, and those of conjugate gradients
        /// The reused factor below, conjugate gradients from here on (unknowns: 6 per particle
        /// for R_FU in 3D, 3 for squeeze-only lubrication's translations). From steady states at
        /// φ = 0.56, μ = 1, conjugate gradients take 0.35 (1000 particles), 0.51 (500) and 1.04
        /// (150) times the reused factor's time a step with the linearly implicit springs, and
        /// 0.64, 0.87 and 1.24 times with Euler at d_max 5×10⁻⁴ (docs/benchmarks.md).
        int crossover_unknowns = 6 * 500;
        ConjugateGradient::Preconditioner preconditioner = ConjugateGradient::Preconditioner::block_jacobi;
        int max_iterations = 1000;  ///< of conjugate gradients (500 with AMG)
    };

    using Iterative = WithFallback<ConjugateGradient, CholmodSolver>;
#ifdef LUBDYN_HAVE_PETSC
    using Multigrid = WithFallback<PetscAmg, CholmodSolver>;
#endif

    SelectedSolver() : SelectedSolver(Options{}) {}
    explicit SelectedSolver(Options options) : options_(options) {
        // Validates the options of the solvers it may choose, before any matrix.
        (void)make(Kind::reuse);
        (void)make(Kind::cg);
        if (options.kind == Kind::amg) (void)make(Kind::amg);
    }
    /// \brief A solver with the same options and no matrix yet.
    SelectedSolver(const SelectedSolver& other) : SelectedSolver(other.options_) {}

    /// \brief The kind of solver a matrix of `unknowns` unknowns gets.
    Kind kind_for(int unknowns) const {
        if (options_.kind != Kind::automatic) return options_.kind;
        return unknowns < options_.crossover_unknowns ? Kind::reuse : Kind::cg;
    }

    void analyze(const SymmetricCsc& a) {
        const Kind k = kind_for(a.n);
        if (k != active_) {  // active_ starts as automatic, which no matrix gets
            solver_ = make(k);
            active_ = k;
        }
        visit([&](auto& s) { s.analyze(a); });
    }
    void factorize(const SymmetricCsc& a) {
        visit([&](auto& s) { s.factorize(a); });
        if (active_ == Kind::direct) ++direct_factorizations_;
    }
    void solve(Eigen::MatrixXd& b, std::span<const double> relaxation = {}) {
        visit([&](auto& s) { solve_relaxed(s, b, relaxation); });
    }

    /// \brief The kind in use (after the first `analyze`).
    Kind active() const { return active_; }
    const Options& options() const { return options_; }
    /// \brief Numeric factorizations by the solver in use (the reused factor's, the fallbacks'
    /// of conjugate gradients).
    std::size_t factorizations() const {
        if (const auto* r = std::get_if<ReusedFactorization<CholmodSolver>>(&solver_)) return r->factorizations();
        if (const auto* c = std::get_if<Iterative>(&solver_)) return c->fallbacks();
#ifdef LUBDYN_HAVE_PETSC
        if (const auto* g = std::get_if<Multigrid>(&solver_)) return g->fallbacks();
#endif
        return direct_factorizations_;
    }
    /// \brief PCG or conjugate-gradient iterations by the solver in use, summed over right-hand sides.
    std::size_t iterations() const {
        if (const auto* r = std::get_if<ReusedFactorization<CholmodSolver>>(&solver_)) return r->iterations();
        if (const auto* c = std::get_if<Iterative>(&solver_)) return c->iterative().iterations();
#ifdef LUBDYN_HAVE_PETSC
        if (const auto* g = std::get_if<Multigrid>(&solver_)) return g->iterative().iterations();
#endif
        return 0;
    }
    /// \brief Non-zeros of the factor in use (0 for conjugate gradients that never fell back).
    double factor_nonzeros() const {
        if (const auto* d = std::get_if<CholmodSolver>(&solver_)) return d->factor_nonzeros();
        if (const auto* r = std::get_if<ReusedFactorization<CholmodSolver>>(&solver_)) return r->direct().factor_nonzeros();
        if (const auto* c = std::get_if<Iterative>(&solver_)) return c->direct().factor_nonzeros();
        return 0.0;
    }

private:
#ifdef LUBDYN_HAVE_PETSC
    using Variant = std::variant<std::monostate, CholmodSolver, ReusedFactorization<CholmodSolver>, Iterative, Multigrid>;
#else
    using Variant = std::variant<std::monostate, CholmodSolver, ReusedFactorization<CholmodSolver>, Iterative>;
#endif

    Variant make(Kind k) const {
        const CholmodSolver direct({.threads = options_.threads});
        switch (k) {
        case Kind::direct: return Variant(std::in_place_type<CholmodSolver>, direct);
        case Kind::reuse:
            return Variant(std::in_place_type<ReusedFactorization<CholmodSolver>>,
                           ReusedFactorization<CholmodSolver>::Options{.tolerance = options_.tolerance}, direct);
        case Kind::amg:
#ifdef LUBDYN_HAVE_PETSC
            return Variant(std::in_place_type<Multigrid>,
                           PetscAmg({.tolerance = options_.tolerance, .max_iterations = std::min(options_.max_iterations, 500)}),
                           direct);
#else
            require_parameter(false, "solver", "amg", "direct, reuse, cg or auto: this build has no PETSc (lubdyn::petsc)");
            return Variant{};
#endif
        default:
            return Variant(std::in_place_type<Iterative>,
                           ConjugateGradient({.tolerance = options_.tolerance,
                                              .max_iterations = options_.max_iterations,
                                              .preconditioner = options_.preconditioner,
                                              .threads = options_.threads}),
                           direct);
        }
    }

    template <class F>
    void visit(F&& f) {
        std::visit(
            [&](auto& s) {
                if constexpr (std::is_same_v<std::decay_t<decltype(s)>, std::monostate>) {
                    throw NumericalError("SelectedSolver used before analyze");
                } else {
                    f(s);
                }
            },
            solver_);
    }

    Options options_;
    Variant solver_;
    Kind active_ = Kind::automatic;
    std::size_t direct_factorizations_ = 0;
};

/// \brief The name of a kind, as lubdyn-shear's --solver spells it.
constexpr std::string_view name_of(SelectedSolver::Kind k) {
    switch (k) {
    case SelectedSolver::Kind::direct: return "direct";
    case SelectedSolver::Kind::reuse: return "reuse";
    case SelectedSolver::Kind::cg: return "cg";
    case SelectedSolver::Kind::amg: return "amg";
    default: return "auto";
    }
}

/// \brief The kind `name_of` spells `name`; InvalidParameter naming `parameter` for any other.
inline SelectedSolver::Kind kind_named(std::string_view name, std::string_view parameter = "solver") {
    using Kind = SelectedSolver::Kind;
    for (const Kind k : {Kind::direct, Kind::reuse, Kind::cg, Kind::amg, Kind::automatic}) {
        if (name_of(k) == name) return k;
    }
    require_parameter(false, parameter, name, "auto, reuse, cg, amg or direct");
    return Kind::automatic;
}

}  // namespace lubdyn
