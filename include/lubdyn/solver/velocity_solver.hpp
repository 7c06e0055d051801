/// \file
/// \brief The velocity solve R_FU·(U − U∞) = R_FE:E∞ + F_ext (MODEL.md section 2).
#pragma once

#include <lubdyn/core/timing.hpp>
#include <lubdyn/hydro/assembly.hpp>
#include <lubdyn/solver/eigen_solver.hpp>
#include <lubdyn/solver/linear_solver.hpp>
#include <lubdyn/solver/translational_solver.hpp>
#ifdef LUBDYN_HAVE_CHOLMOD
#include <lubdyn/solver/cholmod_solver.hpp>
#endif

#include <sstream>

namespace lubdyn {

/// \brief CHOLMOD when lubdyn::cholmod is linked, Eigen's sparse Cholesky otherwise.
#ifdef LUBDYN_HAVE_CHOLMOD
using DefaultLinearSolver = CholmodSolver;
#else
using DefaultLinearSolver = EigenCholesky;
#endif

/// \brief The policy that solves R_FU of model M with S. Squeeze-only lubrication leaves the
/// rotations to the one-body drag, so only the translations are factorized.
template <int D, LubricationModel M, LinearSolver S>
using ResistanceSolver = std::conditional_t<std::same_as<M, SqueezeOnly>, TranslationalSolver<D, S>, S>;

/// \brief Assembles and factorizes R_FU for a configuration, then returns velocities
/// V = U − U∞ (dofs per particle: (U, Ω − Ω∞), or (U_x, U_y, Ω_z − Ω∞_z) in 2D) for the
/// imposed shear plus any external forces and torques, with one factorization for any number
/// of right-hand sides. The symbolic analysis is redone only when the pair pattern changes.
/// Without lubrication R_FU is the diagonal drag and is inverted directly, no factorization;
/// with squeeze-only lubrication only its translational part is factorized. `TorqueFreeSprings`
/// says that the blocks `update_augmented` adds couple no rotation (springs without a
/// tangential part), so that R_FU + h K_C keeps R_FU's decoupled rotations.
template <int D, LubricationModel M, LinearSolver S = DefaultLinearSolver, bool TorqueFreeSprings = false>
class VelocitySolver {
public:
    static constexpr int dofs = Dim<D>::dofs;
    /// Whether the rotations of R_FU feel only the one-body drag.
    static constexpr bool rotations_decoupled = !std::same_as<M, SqueezeTangential>;
    using Solver = ResistanceSolver<D, M, S>;
    using AugmentedSolver = std::conditional_t<rotations_decoupled && TorqueFreeSprings, TranslationalSolver<D, S>, S>;

    explicit VelocitySolver(Lubrication<M> lubrication = {}, S solver = S{})
        : lub_(lubrication), solver_(solver), augmented_solver_(solver) {
        lub_.validate();
    }

    /// \brief Assembles R_FU and R_FE : E∞ and factorizes; `visit` sees each lubricated pair
    /// of the assembly (`assemble_resistance`).
    /// \throws NumericalError naming the particle (and its pairs) where R_FU is not positive
    /// definite, for example at non-finite positions.
    template <class Visit = NoPairVisit>
    void update(const LeesEdwardsBox<D>& box, std::span<const Vec3> positions, std::span<const double> radii,
                std::span<const Pair> pairs, Visit&& visit = {}) {
        assemble(box, positions, radii, pairs, visit);
        factorize(box, positions, radii, pairs);
    }

    /// \brief Assembles R_FU and R_FE : E∞ without factorizing: for a step that solves only
    /// R_FU + A (`update_augmented`), R_FU's factorization can wait until it is needed.
    template <class Visit = NoPairVisit>
    void assemble(const LeesEdwardsBox<D>& box, std::span<const Vec3> positions, std::span<const double> radii,
                  std::span<const Pair> pairs, Visit&& visit = {}) {
        ScopedTimer t(times_.assembly);
        assemble_resistance(lub_, box, positions, radii, pairs, box.rate_of_strain(), R_, strain_force_, visit, assembly_);
        factorized_ = false;
    }

    /// \brief Threads of the assembly's pass over the pairs (1 by default; the linear solver's
    /// threads are its own options). With more than one, `visit` runs on all of them at once
    /// (`assemble_resistance`).
    /// \throws InvalidParameter unless threads ≥ 1.
    void set_assembly_threads(int threads) { assembly_ = AssemblyThreads<D>(threads); }
    int assembly_threads() const { return assembly_.threads(); }

    /// \brief Factorizes R_FU of the last `assemble`, for the same configuration.
    /// \throws NumericalError naming the particle where R_FU is not positive definite.
    void factorize(const LeesEdwardsBox<D>& box, std::span<const Vec3> positions, std::span<const double> radii,
                   std::span<const Pair> pairs) {
        if constexpr (diagonal) {
            inverse_drag_.resize(static_cast<Eigen::Index>(radii.size() * dofs));
            for (std::size_t i = 0; i < radii.size(); ++i) {
                inverse_drag_.segment<dofs>(static_cast<Eigen::Index>(i * dofs)) = drag_block<D>(radii[i]).diagonal().cwiseInverse();
            }
        } else {
            factorize_with(solver_, R_, analysed_version_, box, positions, radii, pairs);
        }
        factorized_ = true;
    }

    /// \brief Whether R_FU of the last `assemble` is factorized.
    bool factorized() const { return factorized_; }

    /// \brief Factorizes R_FU + A for the configuration of the last `assemble` (or `update`),
    /// where `add(A)` adds blocks to A, which holds R_FU on entry (the same pattern): the matrix
    /// of a linearly implicit step, R_FU + h K_C. It has a solver of its own (a copy of the one
    /// given), so R_FU keeps its factor.
    template <class AddBlocks>
    void update_augmented(const LeesEdwardsBox<D>& box, std::span<const Vec3> positions,
                          std::span<const double> radii, std::span<const Pair> pairs, AddBlocks&& add) {
        {
            ScopedTimer t(times_.assembly);
            // augmented_ is only ever R_'s copy: the same version is the same pattern.
            if (augmented_.pattern_version() == R_.pattern_version()) augmented_.copy_values(R_, assembly_.threads());
            else augmented_ = R_;
            add(augmented_);
        }
        factorize_with(augmented_solver_, augmented_, augmented_analysed_version_, box, positions, radii, pairs);
    }

    /// \brief Overwrites each column of `rhs` with R_FU⁻¹ rhs; an iterative solver solves
    /// column c only to relaxation[c] × its tolerance where `relaxation` is given (`solve_relaxed`).
    /// \throws NumericalError if R_FU is assembled but not factorized.
    void solve(Eigen::MatrixXd& rhs, std::span<const double> relaxation = {}) const {
        if (!factorized_) throw NumericalError("VelocitySolver::solve called before R_FU was factorized");
        ScopedTimer t(times_.solve);
        if constexpr (diagonal) rhs = inverse_drag_.asDiagonal() * rhs;
        else solve_relaxed(solver_, rhs, relaxation);
    }

    /// \brief Overwrites each column of `rhs` with (R_FU + A)⁻¹ rhs, A from `update_augmented`;
    /// `relaxation` as in `solve`.
    void solve_augmented(Eigen::MatrixXd& rhs, std::span<const double> relaxation = {}) const {
        ScopedTimer t(times_.solve);
        solve_relaxed(augmented_solver_, rhs, relaxation);
    }

    /// \brief V = R_FU⁻¹ (R_FE : E∞ + external); `external` may be empty (no external forces).
    Eigen::VectorXd velocities(const Eigen::VectorXd& external = {}) const {
        Eigen::MatrixXd rhs = strain_force_;
        if (external.size() > 0) rhs += external;
        solve(rhs);
        return rhs;
    }

    const Eigen::VectorXd& strain_force() const { return strain_force_; }
    const ResistanceMatrix<D>& resistance() const { return R_; }
    /// \brief R_FU + A of the last `update_augmented`.
    const ResistanceMatrix<D>& augmented_resistance() const { return augmented_; }
    const Lubrication<M>& lubrication() const { return lub_; }
    const Solver& linear_solver() const { return solver_; }
    /// \brief The solver of R_FU + A (`update_augmented`).
    const AugmentedSolver& augmented_linear_solver() const { return augmented_solver_; }
    std::size_t analyses() const { return analyses_; }
    std::size_t factorizations() const { return factorizations_; }
    /// \brief Time spent in assembly, analysis, factorization and solves so far.
    const PhaseTimes& times() const { return times_; }

private:
    static constexpr bool diagonal = !Lubrication<M>::lubricated;

    // Symbolic analysis when the pattern changed since the last one, then the numeric factor.
    template <LinearSolver L>
    void factorize_with(L& solver, const ResistanceMatrix<D>& A, std::uint64_t& analysed_version,
                        const LeesEdwardsBox<D>& box, std::span<const Vec3> positions, std::span<const double> radii,
                        std::span<const Pair> pairs) {
        if (A.pattern_version() != analysed_version) {
            ScopedTimer t(times_.analysis);
            solver.analyze(A.csc());
            analysed_version = A.pattern_version();
            ++analyses_;
        }
        try {
            ScopedTimer t(times_.factorization);
            solver.factorize(A.csc());
        } catch (const NotPositiveDefinite& e) {
            throw NumericalError(describe_failure(e.column / dofs, box, positions, radii, pairs));
        }
        ++factorizations_;
    }

    std::string describe_failure(std::size_t particle, const LeesEdwardsBox<D>& box, std::span<const Vec3> x,
                                 std::span<const double> a, std::span<const Pair> pairs) const {
        std::ostringstream msg;
        msg << "resistance matrix R_FU is not positive definite at particle " << particle << " (radius "
            << a[particle] << ", position " << x[particle].transpose() << "); its pairs:";
        int listed = 0;
        for (const Pair& p : pairs) {
            if (p.i != particle && p.j != particle) continue;
            const PairGeometry g = pair_geometry(box, x, a, p);
            msg << " " << (p.i == particle ? p.j : p.i) << " (gap " << g.gap << ")";
            if (++listed == 20) { msg << " ..."; break; }
        }
        if (listed == 0) msg << " none";
        return msg.str();
    }

    Lubrication<M> lub_;
    mutable Solver solver_;  // solving updates a solver's caches
    mutable AugmentedSolver augmented_solver_;
    ResistanceMatrix<D> R_, augmented_;
    AssemblyThreads<D> assembly_;
    Eigen::VectorXd strain_force_;
    Eigen::VectorXd inverse_drag_;  // R_FU⁻¹ without lubrication
    bool factorized_ = false;
    std::uint64_t analysed_version_ = 0, augmented_analysed_version_ = 0;
    std::size_t analyses_ = 0;
    std::size_t factorizations_ = 0;
    mutable PhaseTimes times_;
};

}  // namespace lubdyn
