/// \file
/// \brief Geometry of a pair through the box's nearest image.
#pragma once

#include <lubdyn/box/lees_edwards_box.hpp>
#include <lubdyn/neighbors/pair.hpp>

namespace lubdyn {

/// \brief Separation r = r_j − r_i (nearest image), unit normal n = r/|r| from i to j, gap
/// h = |r| − a_i − a_j and reduced gap ξ = 2h/(a_i + a_j). Lengths in units of a.
struct PairGeometry {
    Vec3 r;
    Vec3 n;
    double distance;
    double gap;
    double reduced_gap;
    double ai;
    double aj;

    /// \brief Touching or overlapping (ξ ≤ 0).
    bool in_contact() const { return reduced_gap <= 0.0; }
};

/// \brief The geometry of pair (i, j) of `positions`/`radii` in `box`.
template <int D, class Positions, class Radii>
PairGeometry pair_geometry(const LeesEdwardsBox<D>& box, const Positions& positions, const Radii& radii,
                           const Pair& p) {
    const Vec3 r = box.separation(positions[p.i], positions[p.j]);
    const double d = r.norm();
    const double ai = radii[p.i], aj = radii[p.j];
    const double h = d - ai - aj;
    return {r, r / d, d, h, 2.0 * h / (ai + aj), ai, aj};
}

}  // namespace lubdyn
