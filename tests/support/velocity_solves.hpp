// Test helpers: the velocities of a configuration under a solver policy, and relative errors.
#pragma once

#include <lubdyn/solver/velocity_solver.hpp>

namespace lubdyn::test {

/// V = R_FU⁻¹ (R_FE : E∞ + external) for the configuration's pairs, solved by `solver`.
template <int D, LubricationModel M, LinearSolver S>
Eigen::VectorXd velocities(const Configuration<D>& c, const Eigen::VectorXd& external, S solver) {
    PairList<D> list;
    list.build(c.box, c.particles.position, c.particles.radius);
    VelocitySolver<D, M, S> vs(Lubrication<M>{}, std::move(solver));
    vs.update(c.box, c.particles.position, c.particles.radius, list.pairs());
    return vs.velocities(external);
}

inline double relative(const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return (a - b).norm() / b.norm(); }

}  // namespace lubdyn::test
