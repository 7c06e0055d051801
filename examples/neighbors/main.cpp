// lubdyn-neighbors: generate a bidisperse configuration and print its pair statistics.
//   lubdyn-neighbors [--dim 3] [--n 1000] [--phi 0.56] [--seed 1] [--out neighbors.conf]
#include <lubdyn/lubdyn.hpp>

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <string>

namespace {

template <int D>
int run(std::size_t n, double phi, std::uint64_t seed, const std::string& out) {
    using namespace lubdyn;
    const auto t0 = std::chrono::steady_clock::now();
    auto config = init::random_bidisperse<D>({.n = n, .phi = phi, .seed = seed});
    const auto t1 = std::chrono::steady_clock::now();
    PairList<D> list({.max_gap = 0.5, .skin = 0.4});
    list.build(config.box, config.particles.position, config.particles.radius);
    const auto& p = config.particles;
    std::size_t lubricated = 0, touching = 0;
    double min_gap = 1e300;
    for (const Pair& pr : list.pairs()) {
        const double r = config.box.separation(p.position[pr.i], p.position[pr.j]).norm();
        const double h = r - p.radius[pr.i] - p.radius[pr.j];
        const double xi = 2.0 * h / (p.radius[pr.i] + p.radius[pr.j]);
        if (xi < 0.5) ++lubricated;
        if (xi <= 0.0) ++touching;
        min_gap = std::min(min_gap, h);
    }
    std::printf("%dD, N = %zu, phi = %.4f, box %.3f x %.3f x %.3f (units of a)\n", D, p.size(),
                config.packing_fraction(), config.box.lengths().x(), config.box.lengths().y(),
                config.box.lengths().z());
    std::printf("generated in %.3f s\n", std::chrono::duration<double>(t1 - t0).count());
    std::printf("pairs in list (cut-off + skin): %zu, %.2f per particle\n", list.pairs().size(),
                2.0 * list.pairs().size() / p.size());
    std::printf("pairs with reduced gap < 0.5:   %zu, %.2f per particle\n", lubricated, 2.0 * lubricated / p.size());
    std::printf("touching pairs (gap <= 0):      %zu; smallest gap %.3g a\n", touching, min_gap);
    io::write_config(out, io::to_record(config));
    std::printf("configuration written to %s\n", out.c_str());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    int dim = 3;
    std::size_t n = 1000;
    double phi = 0.56;
    std::uint64_t seed = 1;
    std::string out = "neighbors.conf";
    CLI::App app{"lubdyn-neighbors: generate a bidisperse configuration and print its pair statistics"};
    app.option_defaults()->always_capture_default();
    app.add_option("--dim", dim, "2 (monolayer) or 3")->check(CLI::IsMember({2, 3}));
    app.add_option("--n", n, "number of particles");
    app.add_option("--phi", phi, "volume (3D) or area (2D) fraction");
    app.add_option("--seed", seed, "random seed");
    app.add_option("--out", out, "configuration file to write");
    CLI11_PARSE(app, argc, argv);
    try {
        return dim == 2 ? run<2>(n, phi, seed, out) : run<3>(n, phi, seed, out);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "lubdyn-neighbors: %s\n", e.what());
    }
    return 1;
}
