// For ctest trajectory (check_trajectory.py): runs a short dense frictional simulation through a
// wrap of the Lees–Edwards tilt, writes its trajectory with io::GsdTrajectory (the observer
// passed to run_to_strain) and, for the same frames, the simulation's own values as JSON, so
// that the test can read the GSD file with python3-gsd and compare.
//   trajectory_probe DIM OUT.gsd OUT.json
#include <lubdyn/init/random_bidisperse.hpp>
#include <lubdyn/io/gsd_trajectory.hpp>
#include <lubdyn/simulation/simulation.hpp>
#include <lubdyn/solver/cholmod_solver.hpp>

#include <cstdio>
#include <fstream>
#include <string>

using namespace lubdyn;

template <int D>
int probe(const char* gsd, const char* json) {
    auto c0 = init::random_bidisperse<D>({.n = 60, .phi = D == 3 ? 0.55 : 0.75, .seed = 4});
    // The box is square, so the tilt offset/L_y passes +1/2 (and wraps to -1/2) at strain 1/2.
    Configuration<D> c{LeesEdwardsBox<D>(c0.box.lengths(), 0.49), c0.particles};
    Simulation sim(c, Lubrication<SqueezeTangential>{}, Coulomb{.kn = 1e4, .kt = 5e3, .mu = 1.0}, Euler{},
                   MaxDisplacement{.d_max = 1e-3}, CholmodSolver{});
    io::GsdTrajectory trajectory(gsd);
    std::ofstream out(json);
    out.precision(17);
    out << "[";
    bool first = true;
    auto record = [&](const auto& s) {
        out << (first ? "" : ",") << "\n{\"strain\": " << s.strain() << ", \"steps\": " << s.steps()
            << ", \"offset\": " << s.box().offset() << ", \"lengths\": [" << s.box().lengths().x() << ", "
            << s.box().lengths().y() << ", " << s.box().lengths().z() << "], \"particles\": [";
        for (std::size_t i = 0; i < s.positions().size(); ++i) {
            const Vec3 r = s.positions()[i];
            const Vec3 u = s.box().affine_velocity(r) + translational_part<D>(s.velocity(), i);
            const Vec3 w = shear_angular_velocity() + angular_part<D>(s.velocity(), i);
            out << (i ? ", " : "") << "[" << r.x() << ", " << r.y() << ", " << r.z() << ", " << s.radii()[i] << ", " << u.x()
                << ", " << u.y() << ", " << u.z() << ", " << w.x() << ", " << w.y() << ", " << w.z() << "]";
        }
        out << "], \"contacts\": [";
        bool any = false;
        s.for_each_contact([&](const Pair& p, const PairGeometry& g, const auto&) {
            out << (any ? ", " : "") << "[" << p.i << ", " << p.j << ", " << g.r.x() << ", " << g.r.y() << ", " << g.r.z() << "]";
            any = true;
        });
        out << "]}";
        first = false;
    };
    trajectory.write(sim);
    record(sim);
    auto frames = trajectory.every(0.004);
    sim.run_to_strain(0.51, [&](const auto& s) {
        const auto before = trajectory.frames();
        frames(s);
        if (trajectory.frames() > before) record(s);
    });
    out << "\n]\n";
    std::printf("trajectory_probe: %dD, %llu frames, strain %.4f\n", D, static_cast<unsigned long long>(trajectory.frames()),
                sim.strain());
    return 0;
}

int main(int argc, char** argv) {
    if (argc != 4) {
        std::fprintf(stderr, "usage: trajectory_probe DIM OUT.gsd OUT.json\n");
        return 2;
    }
    return std::string(argv[1]) == "2" ? probe<2>(argv[2], argv[3]) : probe<3>(argv[2], argv[3]);
}
