// Test helpers: random unit vectors, rotations and traceless symmetric tensors.
#pragma once

#include <lubdyn/core/types.hpp>

#include <Eigen/Geometry>

#include <random>

namespace lubdyn::test {

inline Vec3 random_unit(std::mt19937_64& rng) {
    std::normal_distribution<double> g;
    Vec3 v(g(rng), g(rng), g(rng));
    return v.normalized();
}

inline Vec3 random_vector(std::mt19937_64& rng) {
    std::normal_distribution<double> g;
    return {g(rng), g(rng), g(rng)};
}

inline Mat3 random_rotation(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> angle(0.0, 6.283185307179586);
    return Eigen::AngleAxisd(angle(rng), random_unit(rng)).toRotationMatrix();
}

inline Mat3 random_traceless_symmetric(std::mt19937_64& rng) {
    std::normal_distribution<double> g;
    Mat3 e;
    for (int a = 0; a < 3; ++a) for (int b = 0; b < 3; ++b) e(a, b) = g(rng);
    e = 0.5 * (e + e.transpose()).eval();
    e -= e.trace() / 3.0 * Mat3::Identity();
    return e;
}

}  // namespace lubdyn::test
