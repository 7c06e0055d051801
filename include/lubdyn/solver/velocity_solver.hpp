/// \file
/// \brief The velocity solve R_FU·(U − U∞) = R_FE:E∞ + F_ext (MODEL.md section 2).
#pragma once

#include <lubdyn/core/timing.hpp>
#include <lubdyn/hydro/assembly.hpp>
#include <lubdyn/solver/eigen_solver.hpp>
#include <lubdyn/solver/linear_solver.hpp>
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

/// \brief Assembles and factorizes R_FU for a configuration, then returns velocities
/// V = U − U∞ (dofs per particle: (U, Ω − Ω∞), or (U_x, U_y, Ω_z − Ω∞_z) in 2D) for the
/// imposed shear plus any external forces and torques, with one factorization for any number
/// of right-hand sides. The symbolic analysis is redone only when the pair pattern changes.
template <int D, LubricationModel M, LinearSolver S = DefaultLinearSolver>
class VelocitySolver {
public:
    static constexpr int dofs = Dim<D>::dofs;

    explicit VelocitySolver(Lubrication<M> lubrication = {}, S solver = S{})
        : lub_(lubrication), solver_(std::move(solver)) {
        lub_.validate();
    }

    /// \brief Assembles R_FU and R_FE : E∞ and factorizes.
    /// \throws NumericalError naming the particle (and its pairs) where R_FU is not positive
    /// definite, for example at non-finite positions.
    void update(const LeesEdwardsBox<D>& box, std::span<const Vec3> positions, std::span<const double> radii,
                std::span<const Pair> pairs) {
        {
            ScopedTimer t(times_.assembly);
            assemble_resistance(lub_, box, positions, radii, pairs, shear_rate_of_strain(), R_, strain_force_);
        }
        if (R_.pattern_version() != analysed_version_) {
            ScopedTimer t(times_.analysis);
            solver_.analyze(R_.csc());
            analysed_version_ = R_.pattern_version();
            ++analyses_;
        }
        try {
            ScopedTimer t(times_.factorization);
            solver_.factorize(R_.csc());
        } catch (const NotPositiveDefinite& e) {
            throw NumericalError(describe_failure(e.column / dofs, box, positions, radii, pairs));
        }
        ++factorizations_;
    }

    /// \brief Overwrites each column of `rhs` with R_FU⁻¹ rhs.
    void solve(Eigen::MatrixXd& rhs) const {
        ScopedTimer t(times_.solve);
        solver_.solve(rhs);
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
    const Lubrication<M>& lubrication() const { return lub_; }
    const S& linear_solver() const { return solver_; }
    std::size_t analyses() const { return analyses_; }
    std::size_t factorizations() const { return factorizations_; }
    /// \brief Time spent in assembly, analysis, factorization and solves so far.
    const PhaseTimes& times() const { return times_; }

private:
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
    mutable S solver_;  // solving updates a solver's caches
    ResistanceMatrix<D> R_;
    Eigen::VectorXd strain_force_;
    std::uint64_t analysed_version_ = 0;
    std::size_t analyses_ = 0;
    std::size_t factorizations_ = 0;
    mutable PhaseTimes times_;
};

}  // namespace lubdyn
