/// \file
/// \brief Vector types and the compile-time dimension tag shared by every module.
#pragma once

#include <Eigen/Core>

#include <cstdint>

namespace lubdyn {

/// \brief A position, velocity or force: always three components; z is 0 in a 2D monolayer.
using Vec3 = Eigen::Vector3d;
/// \brief A 3×3 tensor (rate of strain, stress, a pair block).
using Mat3 = Eigen::Matrix3d;

/// \brief Spatial dimension as a tag type: `Dim<3>` (bulk) or `Dim<2>` (monolayer in x–y).
///
/// A 2D monolayer holds spheres whose centres lie in the x–y plane; they translate in it and
/// rotate about z only, so it carries 3 unknowns per particle instead of 6.
template <int D>
struct Dim {
    static_assert(D == 2 || D == 3, "lubdyn simulates 2D monolayers or 3D suspensions");
    static constexpr int value = D;
    /// Velocity unknowns per particle: (Ux, Uy, Uz, Ωx, Ωy, Ωz) in 3D, (Ux, Uy, Ωz) in 2D.
    static constexpr int dofs = D == 3 ? 6 : 3;
};

/// \brief True for the spatial dimensions lubdyn supports.
template <int D>
concept SpatialDimension = D == 2 || D == 3;

}  // namespace lubdyn
