/// \file
/// \brief Random bidisperse configurations at a target volume (3D) or area (2D) fraction.
#pragma once

#include <lubdyn/init/particles.hpp>
#include <lubdyn/neighbors/pair_list.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>

namespace lubdyn::init {

/// \brief What to generate. Lengths in units of a, the small radius.
struct BidisperseParams {
    std::size_t n = 1000;        ///< number of particles, small and large together
    double phi = 0.5;            ///< volume fraction (3D) or area fraction (2D)
    double size_ratio = 1.4;     ///< large radius / small radius, ≥ 1
    double volume_ratio = 1.0;   ///< total volume (area in 2D) of large / of small, ≥ 0
    std::uint64_t seed = 1;      ///< random seed; the same seed gives the same configuration
    double max_overlap = 1e-4;   ///< largest overlap −h left after relaxation, in (0, 1e-3]
    double strain = 0.0;         ///< strain of the returned box
};

/// \brief Highest packing fraction the generator accepts: 0.62 in 3D, 0.80 in 2D.
template <int D>
constexpr double max_packing_fraction() { return D == 3 ? 0.62 : 0.80; }

/// \brief Number of small particles for a mixture: N_large/N_small = volume_ratio/size_ratio^D.
template <int D>
std::size_t small_count(const BidisperseParams& p) {
    const double large_per_small = p.volume_ratio / std::pow(p.size_ratio, D);
    return static_cast<std::size_t>(std::llround(static_cast<double>(p.n) / (1.0 + large_per_small)));
}

/// \brief Removes overlaps larger than `tolerance` by minimizing the harmonic overlap energy
/// Σ (a_i + a_j − r_ij)²/2 with FIRE (Bitzek et al. 2006). Returns the largest overlap left.
/// \throws NumericalError if it does not converge within `max_iterations`.
template <int D>
double relax_overlaps(Configuration<D>& config, double tolerance, std::size_t max_iterations = 2'000'000) {
    auto& x = config.particles.position;
    const auto& a = config.particles.radius;
    const std::size_t n = x.size();
    PairList<D> pairs({.max_gap = 0.0, .skin = 0.3});
    std::vector<Vec3> v(n, Vec3::Zero()), f(n);
    constexpr double dt_max = 0.2, f_inc = 1.1, f_dec = 0.5, alpha_start = 0.1, f_alpha = 0.99;
    constexpr double max_step = 0.05;  // keeps a step well inside the skin
    constexpr int n_min = 5;
    double dt = 0.05, alpha = alpha_start;
    int since_negative = 0;
    for (auto& r : x) r = config.box.wrap(r);
    for (std::size_t it = 0; it < max_iterations; ++it) {
        pairs.update(config.box, x, a);
        std::fill(f.begin(), f.end(), Vec3::Zero());
        double worst = 0.0;
        for (const Pair& p : pairs.pairs()) {
            const Vec3 dr = config.box.separation(x[p.i], x[p.j]);
            const double r = dr.norm();
            const double overlap = a[p.i] + a[p.j] - r;
            if (overlap <= 0.0) continue;
            worst = std::max(worst, overlap);
            const Vec3 push = overlap / r * dr;
            f[p.i] -= push;
            f[p.j] += push;
        }
        if (worst <= tolerance) return worst;
        double power = 0.0, vnorm2 = 0.0, fnorm2 = 0.0;
        for (std::size_t k = 0; k < n; ++k) {
            v[k] += dt * f[k];
            power += f[k].dot(v[k]);
            vnorm2 += v[k].squaredNorm();
            fnorm2 += f[k].squaredNorm();
        }
        if (power > 0.0) {
            const double mix = alpha * std::sqrt(vnorm2 / fnorm2);
            for (std::size_t k = 0; k < n; ++k) v[k] = (1.0 - alpha) * v[k] + mix * f[k];
            if (++since_negative > n_min) {
                dt = std::min(dt * f_inc, dt_max);
                alpha *= f_alpha;
            }
        } else {
            for (auto& vk : v) vk.setZero();
            dt *= f_dec;
            alpha = alpha_start;
            since_negative = 0;
        }
        for (std::size_t k = 0; k < n; ++k) {
            Vec3 step = dt * v[k];
            const double len = step.norm();
            if (len > max_step) step *= max_step / len;
            x[k] = config.box.wrap(x[k] + step);
        }
    }
    throw NumericalError("relax_overlaps: overlaps did not fall below the tolerance");
}

/// \brief Random bidisperse spheres (3D) or a monolayer of spheres (2D, centres in the x–y
/// plane) in a cubic (square) box at packing fraction `phi`, overlaps relaxed below
/// `max_overlap`: random positions at a dilute fraction, compressed to `phi` in stages with the
/// overlaps relaxed after each, at a cost linear in n. Small particles have radius 1 and come
/// first, then the large ones.
/// \throws InvalidParameter naming the parameter that is out of range.
template <int D>
Configuration<D> random_bidisperse(const BidisperseParams& p) {
    require_parameter(p.n >= 2, "n", p.n, ">= 2");
    std::ostringstream phi_range;
    phi_range << "(0, " << max_packing_fraction<D>() << "]";
    require_parameter(std::isfinite(p.phi) && p.phi > 0.0 && p.phi <= max_packing_fraction<D>(),
                      "phi", p.phi, phi_range.str());
    require_in_range("size_ratio", p.size_ratio, 1.0, 10.0, true);
    require_non_negative("volume_ratio", p.volume_ratio);
    require_in_range("max_overlap", p.max_overlap, 0.0, 1e-3);

    const std::size_t n_small = small_count<D>(p);
    if (p.size_ratio > 1.0 && p.volume_ratio > 0.0) {  // a mixture asked for must have both kinds
        std::ostringstream mix;
        mix << "large enough for a particle of each size (N_large/N_small = volume_ratio/size_ratio^" << D << " = "
            << p.volume_ratio / std::pow(p.size_ratio, D) << ")";
        require_parameter(n_small >= 1 && n_small < p.n, "n", p.n, mix.str());
    }
    Particles particles;
    particles.radius.assign(p.n, p.size_ratio);
    std::fill_n(particles.radius.begin(), n_small, 1.0);
    double measure = 0.0;
    for (double a : particles.radius) measure += particle_measure<D>(a);
    const double side = std::pow(measure / p.phi, 1.0 / D);
    const double a_max = n_small < p.n ? p.size_ratio : 1.0;
    std::ostringstream n_range;
    n_range << "large enough for a box side > " << 2.0 * (2.0 * a_max + 0.3) << " at phi = " << p.phi
            << " (this n gives " << side << ")";
    require_parameter(side > 2.0 * (2.0 * a_max + 0.3), "n", p.n, n_range.str());

    // Random positions at a dilute packing fraction, then compressed affinely to phi in steps
    // of 5 % in volume, the overlaps relaxed after each (to 5 % of a radius, and to
    // max_overlap at the end): every relaxation starts from small overlaps that it removes
    // locally, so its iterations do not grow with n as those of one relaxation from random
    // positions at phi do.
    constexpr double stage_overlap = 0.05, compression = 0.95;
    double phi_now = std::min(p.phi, 0.35 * max_packing_fraction<D>());
    auto box_at = [&](double fraction) {
        const double l = side * std::pow(p.phi / fraction, 1.0 / D);
        return LeesEdwardsBox<D>(Vec3(l, l, D == 3 ? l : 0.0), p.strain);
    };
    std::mt19937_64 rng(p.seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    particles.position.resize(p.n);
    const Vec3 start = box_at(phi_now).lengths();
    for (auto& r : particles.position) {
        r = Vec3(unit(rng) * start.x(), unit(rng) * start.y(), D == 3 ? unit(rng) * start.z() : 0.0);
    }
    Configuration<D> config{box_at(phi_now), std::move(particles)};
    for (;;) {
        const bool last = phi_now >= p.phi;
        relax_overlaps(config, last ? p.max_overlap : stage_overlap);
        if (last) return config;
        const double next = std::min(p.phi, phi_now / compression);
        const double shrink = std::pow(phi_now / next, 1.0 / D);
        for (auto& r : config.particles.position) r *= shrink;
        config.box = box_at(next);
        phi_now = next;
    }
}

}  // namespace lubdyn::init
