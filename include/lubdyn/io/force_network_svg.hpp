/// \file
/// \brief A 2D force-network picture as SVG: normal forces F̄ (left) and N₁ contributions
/// (right) drawn as segments between particle centres, like the reference paper's snapshot.
#pragma once

#include <lubdyn/box/lees_edwards_box.hpp>
#include <lubdyn/stress/pair_views.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace lubdyn::io {

/// \brief Two panels of the monolayer in the x–y plane (x to the right, y up): particles as
/// grey discs; in the left panel each pair's F̄ as a segment of width ∝ |F̄| (red repulsive,
/// blue attractive); in the right panel its Ñ₁^(ij) (red positive, blue negative). Pairs
/// across a boundary are drawn at both ends. Segments below `threshold` × the largest value
/// are left out.
inline std::string force_network_svg(const LeesEdwardsBox<2>& box, std::span<const Vec3> positions,
                                     std::span<const double> radii, const std::vector<PairNormalForce>& pairs,
                                     double threshold = 0.02) {
    const double lx = box.lengths().x(), ly = box.lengths().y();
    const double scale = 600.0 / std::max(lx, ly), gap = 40.0;
    const double w = lx * scale, h = ly * scale;
    std::ostringstream svg;
    svg.precision(5);
    svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << 2 * w + 3 * gap << "\" height=\"" << h + 2 * gap
        << "\" viewBox=\"0 0 " << 2 * w + 3 * gap << ' ' << h + 2 * gap << "\">\n"
        << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    double fmax = 0.0, nmax = 0.0;
    for (const auto& p : pairs) {
        fmax = std::max(fmax, std::abs(p.normal_force));
        nmax = std::max(nmax, std::abs(p.n1));
    }
    const char* titles[2] = {"normal force F (red repulsive, blue attractive)", "N1 contribution (red positive, blue negative)"};
    for (int panel = 0; panel < 2; ++panel) {
        const double ox = gap + panel * (w + gap), oy = gap;
        auto X = [&](double x) { return ox + x * scale; };
        auto Y = [&](double y) { return oy + h - y * scale; };
        svg << "<text x=\"" << ox << "\" y=\"" << gap * 0.6 << "\" font-family=\"sans-serif\" font-size=\"14\">"
            << titles[panel] << "</text>\n"
            << "<svg x=\"" << ox << "\" y=\"" << oy << "\" width=\"" << w << "\" height=\"" << h
            << "\" overflow=\"hidden\"><g transform=\"translate(" << -ox << ',' << -oy << ")\">\n"
            << "<rect x=\"" << ox << "\" y=\"" << oy << "\" width=\"" << w << "\" height=\"" << h
            << "\" fill=\"none\" stroke=\"black\"/>\n";
        for (std::size_t k = 0; k < positions.size(); ++k) {
            svg << "<circle cx=\"" << X(positions[k].x()) << "\" cy=\"" << Y(positions[k].y()) << "\" r=\""
                << radii[k] * scale << "\" fill=\"#e4e4e4\" stroke=\"#b0b0b0\" stroke-width=\"0.5\"/>\n";
        }
        const double vmax = panel == 0 ? fmax : nmax;
        for (const auto& p : pairs) {
            const double v = panel == 0 ? p.normal_force : p.n1;
            if (vmax <= 0.0 || std::abs(v) < threshold * vmax) continue;
            const double width = 0.5 + 5.0 * std::abs(v) / vmax;
            const char* colour = v > 0 ? "#d62728" : "#1f77b4";
            const Vec3& a = positions[p.pair.i];
            const Vec3& b = positions[p.pair.j];
            // From each end along the nearest-image vector: both halves show when the pair
            // crosses a boundary, and a pair inside the box draws the same segment twice.
            for (const auto& [start, d] : {std::pair{a, p.r}, std::pair{b, Vec3(-p.r)}}) {
                svg << "<line x1=\"" << X(start.x()) << "\" y1=\"" << Y(start.y()) << "\" x2=\"" << X(start.x() + d.x())
                    << "\" y2=\"" << Y(start.y() + d.y()) << "\" stroke=\"" << colour << "\" stroke-width=\"" << width
                    << "\" stroke-linecap=\"round\"/>\n";
            }
        }
        svg << "</g></svg>\n";
    }
    svg << "</svg>\n";
    return svg.str();
}

}  // namespace lubdyn::io
