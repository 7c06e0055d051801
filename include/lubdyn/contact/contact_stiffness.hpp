/// \file
/// \brief The stiffness K_C of a touching pair's springs in the pair's rigid-body motion, for
/// linearly implicit contacts (MODEL.md section 6).
#pragma once

#include <lubdyn/core/flow.hpp>
#include <lubdyn/neighbors/pair_geometry.hpp>

#include <Eigen/Core>

namespace lubdyn {

/// \brief The springs that resist a contact's motion over a step (units k₀ = F₀/a): the
/// normal spring k_n ā on the overlap, and the tangential spring k_t ā on the contact-point
/// stretch (0 for a contact without one, a frictionless contact). A sliding contact keeps its
/// force at the Coulomb bound: it slides freely along its force, `sliding_direction`, and
/// sliding across it turns the force, with the same stiffness k_t ā as a stretch
/// (d(μF_n ξ̂) = k_t ā (I − ξ̂ξ̂ᵀ) dξ at |ξ| = μF_n / (k_t ā)); zero while it sticks.
struct ContactStiffness {
    double normal = 0.0;
    double tangential = 0.0;
    Vec3 sliding_direction = Vec3::Zero();  ///< unit, in the tangent plane, or zero
};

/// \brief Rigid-body velocities of a pair, u = (U_i, Ω_i, U_j, Ω_j), or the generalized
/// forces (F_i, T_i, F_j, T_j) on it.
using PairVector = Eigen::Matrix<double, 12, 1>;
/// \brief A pair's 12 × 12 stiffness on u; block (α, β) is the 6 × 6 block at (6α, 6β).
using PairMatrix = Eigen::Matrix<double, 12, 12>;

/// \brief K_C of a touching pair: over a short time t the spring forces and torques change by
/// −t K_C u (to first order; the geometric term of the normal spring, O(δ_n), is left out).
///
/// K_C = k_n ā J_nᵀ J_n + k_t ā J_tᵀ (I − ŝŝᵀ) J_t, with the overlap rate −J_n u = −n·(U_j − U_i),
/// the contact-point sliding velocity J_t u = P (U_j − U_i) + a_i n × Ω_i + a_j n × Ω_j (lever
/// arms a_i n and −a_j n, P = I − nnᵀ; the same velocity `sliding_velocity` gives) and ŝ the
/// sliding direction (zero while sticking). It is symmetric positive semi-definite and gives
/// no force for a common translation of the pair.
inline PairMatrix contact_stiffness_matrix(const PairGeometry& g, const ContactStiffness& k) {
    const Vec3& n = g.n;
    Eigen::Matrix<double, 1, 12> jn = Eigen::Matrix<double, 1, 12>::Zero();
    jn.segment<3>(0) = -n.transpose();
    jn.segment<3>(6) = n.transpose();
    PairMatrix K = k.normal * jn.transpose() * jn;
    if (k.tangential > 0.0) {
        const Mat3 P = Mat3::Identity() - n * n.transpose();
        Mat3 ncross;  // ncross · v = n × v
        ncross << 0.0, -n.z(), n.y(), n.z(), 0.0, -n.x(), -n.y(), n.x(), 0.0;
        Eigen::Matrix<double, 3, 12> jt;
        jt << -P, g.ai * ncross, P, g.aj * ncross;
        const Mat3 resisted = Mat3::Identity() - k.sliding_direction * k.sliding_direction.transpose();
        K += k.tangential * jt.transpose() * resisted * jt;
    }
    return K;
}

/// \brief The imposed flow's rigid-body motion of a pair, relative to u∞(r_i) (K_C ignores a
/// common translation): s γ̇ r_y e_x for j through the nearest image, and s Ω∞ on both, for the
/// flow's direction s = ±1 (`LeesEdwardsBox::direction`).
template <int D>
PairVector imposed_pair_velocity(const PairGeometry& g, int direction) {
    const Vec3 omega = static_cast<double>(direction) * shear_angular_velocity();
    PairVector u;
    u << Vec3::Zero(), omega, Vec3(direction * g.r.y(), 0.0, 0.0), omega;
    return u;
}

/// \brief The part of a pair's rigid-body velocities from V, the velocities relative to the
/// imposed flow (`dofs` per particle, as the velocity solve returns them).
template <int D>
PairVector pair_velocity_relative_to_flow(const Eigen::VectorXd& v, std::size_t i, std::size_t j) {
    PairVector u;
    u << translational_part<D>(v, i), angular_part<D>(v, i), translational_part<D>(v, j), angular_part<D>(v, j);
    return u;
}

}  // namespace lubdyn
