/// \file
/// \brief The imposed simple shear flow u∞ = γ̇ y e_x, in units where γ̇ = 1.
#pragma once

#include <lubdyn/core/types.hpp>

#include <Eigen/Core>

#include <cstddef>

namespace lubdyn {

/// \brief Six-component force/torque or velocity/angular-velocity vector of one particle.
using Vec6 = Eigen::Matrix<double, 6, 1>;
/// \brief A 6×6 resistance block.
using Mat6 = Eigen::Matrix<double, 6, 6>;

/// \brief Rate of strain E∞ = (γ̇/2)(e_x e_y + e_y e_x), in units of γ̇.
inline Mat3 shear_rate_of_strain() {
    Mat3 e = Mat3::Zero();
    e(0, 1) = e(1, 0) = 0.5;
    return e;
}

/// \brief Fluid angular velocity Ω∞ = −(γ̇/2) e_z, in units of γ̇.
inline Vec3 shear_angular_velocity() { return {0.0, 0.0, -0.5}; }

/// \brief Which of the six rigid-body components a particle carries: all six in 3D,
/// (U_x, U_y, Ω_z) in a 2D monolayer.
template <int D>
constexpr int dof_component(int k) {
    constexpr int planar[3] = {0, 1, 5};
    return D == 3 ? k : planar[k];
}

/// \brief Translational part of particle i in a dofs-per-particle velocity (or force) vector.
template <int D>
Vec3 translational_part(const Eigen::VectorXd& v, std::size_t i) {
    return D == 3 ? Vec3(v.segment<3>(6 * i)) : Vec3(v[3 * i], v[3 * i + 1], 0.0);
}

/// \brief Rotational part of particle i (Ω_z only in 2D).
template <int D>
Vec3 angular_part(const Eigen::VectorXd& v, std::size_t i) {
    return D == 3 ? Vec3(v.segment<3>(6 * i + 3)) : Vec3(0.0, 0.0, v[3 * i + 2]);
}

}  // namespace lubdyn
