// Test helpers: random (overlapping) bidisperse particles and a brute-force nearest image
// that tries every image explicitly, independent of LeesEdwardsBox::minimum_image.
#pragma once

#include <lubdyn/box/lees_edwards_box.hpp>
#include <lubdyn/init/particles.hpp>

#include <limits>
#include <random>

namespace lubdyn::test {

template <int D>
Particles random_particles(const LeesEdwardsBox<D>& box, std::size_t n, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    Particles p;
    for (std::size_t k = 0; k < n; ++k) {
        const Vec3& L = box.lengths();
        p.position.push_back(Vec3(unit(rng) * L.x(), unit(rng) * L.y(), D == 3 ? unit(rng) * L.z() : 0.0));
        p.radius.push_back(k % 3 == 0 ? 1.4 : 1.0);
    }
    return p;
}

// Shortest r_j − r_i over the 27 (9 in 2D) images, built from the box lengths and offset.
template <int D>
Vec3 brute_force_image(const LeesEdwardsBox<D>& box, const Vec3& ri, const Vec3& rj) {
    const Vec3& L = box.lengths();
    Vec3 best = Vec3::Constant(std::numeric_limits<double>::infinity());
    const int zr = D == 3 ? 1 : 0;
    for (int ny = -1; ny <= 1; ++ny) {
        for (int nx = -2; nx <= 2; ++nx) {
            for (int nz = -zr; nz <= zr; ++nz) {
                const Vec3 image = rj + Vec3(nx * L.x() + ny * box.offset(), ny * L.y(), nz * L.z());
                if ((image - ri).norm() < best.norm()) best = image - ri;
            }
        }
    }
    return best;
}

}  // namespace lubdyn::test
