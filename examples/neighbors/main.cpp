// lubdyn-neighbors: generate a bidisperse configuration and print its pair statistics.
//   lubdyn-neighbors [dim=3] [n=1000] [phi=0.56] [seed=1] [out=neighbors.conf]
#include <lubdyn/lubdyn.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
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
    try {
        const int dim = argc > 1 ? std::atoi(argv[1]) : 3;
        const std::size_t n = argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 1000;
        const double phi = argc > 3 ? std::atof(argv[3]) : 0.56;
        const std::uint64_t seed = argc > 4 ? std::strtoull(argv[4], nullptr, 10) : 1;
        const std::string out = argc > 5 ? argv[5] : "neighbors.conf";
        if (dim == 2) return run<2>(n, phi, seed, out);
        if (dim == 3) return run<3>(n, phi, seed, out);
        std::fprintf(stderr, "lubdyn-neighbors: invalid parameter 'dim' = %d: allowed 2 or 3\n", dim);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "lubdyn-neighbors: %s\n", e.what());
    }
    return 1;
}
