// Test helper: two spheres passing each other in shear, squeeze lubrication in range
// throughout (with ξ_max = 8, so the interaction never switches on or off) and no contact: a
// smooth problem, and Stokes flow, so reversible.
#pragma once

#include <lubdyn/simulation/simulation.hpp>

namespace lubdyn::test {

inline Configuration<3> passing_pair() {
    Configuration<3> c{LeesEdwardsBox<3>(Vec3(30, 30, 30)), {}};
    c.particles.position = {Vec3(16.5, 14.2, 15), Vec3(13.5, 15.8, 15.3)};
    c.particles.radius = {1.0, 1.4};
    return c;
}

}  // namespace lubdyn::test
