/// \file
/// \brief Particle storage and a configuration (box plus particles).
#pragma once

#include <lubdyn/box/lees_edwards_box.hpp>

#include <numbers>
#include <vector>

namespace lubdyn {

/// \brief Positions and radii, structure of arrays (units of a, the smallest radius).
struct Particles {
    std::vector<Vec3> position;
    std::vector<double> radius;

    std::size_t size() const { return position.size(); }
};

/// \brief Volume (3D) or cross-section area (2D monolayer) of a sphere of radius a.
template <int D>
constexpr double particle_measure(double a) {
    return D == 3 ? 4.0 / 3.0 * std::numbers::pi * a * a * a : std::numbers::pi * a * a;
}

/// \brief A box with the particles in it.
template <int D>
struct Configuration {
    LeesEdwardsBox<D> box;
    Particles particles;

    /// \brief Volume fraction (3D) or area fraction (2D).
    double packing_fraction() const {
        double sum = 0.0;
        for (double a : particles.radius) sum += particle_measure<D>(a);
        return sum / box.volume();
    }
};

}  // namespace lubdyn
