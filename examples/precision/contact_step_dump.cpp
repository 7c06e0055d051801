// lubdyn-contact-step-dump: a state's dense mobility R_FU⁻¹, its free velocities V_H and the
// pairs near contact, for lubdyn-contact-step-existence (issue 36: does a contact step that is
// consistent at its end exist for a step set by d_max alone?).
//
//     lubdyn-contact-step-dump CHECKPOINT PREFIX [--max-gap 0.05]
//
// Writes PREFIX.mobility (dofs × dofs doubles, R_FU⁻¹ in units 1/(6πη₀a)), PREFIX.velocity
// (V_H = R_FU⁻¹ R_FE:E∞, dofs doubles, units aγ̇) and PREFIX.pairs (one line per pair whose gap
// is below --max-gap a: i j r_x r_y r_z a_i a_j ξ_x ξ_y ξ_z, r the minimum-image separation
// r_j − r_i and ξ the checkpoint's tangential stretch, zero for a pair without one; units a).
// 3D, normal + tangential lubrication at δ = 10⁻³; dense, so for N of order 100.
#include <lubdyn/io/config_file.hpp>
#include <lubdyn/simulation/simulation.hpp>
#include <lubdyn/solver/cholmod_solver.hpp>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

using namespace lubdyn;

namespace {

void write_doubles(const std::string& path, const double* data, Eigen::Index count) {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(sizeof(double) * count));
    if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace

int main(int argc, char** argv) {
    std::string checkpoint, prefix;
    double max_gap = 0.05;
    CLI::App app{"lubdyn-contact-step-dump: a state's mobility, free velocities and near pairs"};
    app.add_option("checkpoint", checkpoint, "a state (lubdyn-shear's checkpoint.lubdyn), 3D")->required();
    app.add_option("prefix", prefix, "output files PREFIX.mobility, PREFIX.velocity, PREFIX.pairs")->required();
    app.add_option("--max-gap", max_gap, "largest gap of a pair written, units a")->capture_default_str()->check(CLI::PositiveNumber);
    CLI11_PARSE(app, argc, argv);
    try {
        const io::CheckpointRecord start = io::read_checkpoint(checkpoint);
        auto config = io::from_record<3>(start.config, checkpoint);
        if (start.clock) config.box.restore_offset(start.clock->offset);
        const Lubrication<SqueezeTangential> lub{};
        // The law only sets the pair list's range; the dump holds no contact force.
        Simulation sim(std::move(config), lub, Coulomb{}, Euler{}, MaxDisplacement{}, CholmodSolver{});
        VelocitySolver<3, SqueezeTangential, CholmodSolver> solver(lub);
        solver.update(sim.box(), sim.positions(), sim.radii(), sim.pairs());
        const Eigen::VectorXd vh = solver.velocities();
        Eigen::MatrixXd mobility = Eigen::MatrixXd::Identity(vh.size(), vh.size());
        solver.solve(mobility);
        write_doubles(prefix + ".mobility", mobility.data(), mobility.size());
        write_doubles(prefix + ".velocity", vh.data(), vh.size());

        std::map<std::pair<std::size_t, std::size_t>, Vec3> stretch;  // by (i, j)
        for (const auto& c : start.contacts) stretch[{c.i, c.j}] = c.xi;
        std::FILE* pairs = std::fopen((prefix + ".pairs").c_str(), "w");
        if (!pairs) throw std::runtime_error("cannot write " + prefix + ".pairs");
        std::size_t written = 0;
        for (const Pair& p : sim.pairs()) {
            const Vec3 r = sim.box().separation(sim.positions()[p.i], sim.positions()[p.j]);
            if (r.norm() - sim.radii()[p.i] - sim.radii()[p.j] > max_gap) continue;
            const auto found = stretch.find({p.i, p.j});
            const Vec3 xi = found == stretch.end() ? Vec3(Vec3::Zero()) : found->second;
            std::fprintf(pairs, "%u %u %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", unsigned{p.i}, unsigned{p.j}, r.x(), r.y(), r.z(),
                         sim.radii()[p.i], sim.radii()[p.j], xi.x(), xi.y(), xi.z());
            ++written;
        }
        if (std::fclose(pairs) != 0) throw std::runtime_error("cannot write " + prefix + ".pairs");
        std::printf("%ld dofs, %zu pairs within %g a, %zu contacts\n", static_cast<long>(vh.size()), written, max_gap,
                    start.contacts.size());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "lubdyn-contact-step-dump: %s\n", e.what());
        return 1;
    }
}
