/// \file
/// \brief Trajectories in GSD's HOOMD schema (OVITO, freud, HOOMD's tools and `gsd.hoomd`
/// read them): a writer of frames and an observer for `Simulation::run_to_strain`.
#pragma once

#include <lubdyn/core/error.hpp>
#include <lubdyn/io/gsd_file.hpp>
#include <lubdyn/stress/observables.hpp>
#include <lubdyn/stress/pair_views.hpp>
#include <lubdyn/stress/stress.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace lubdyn::io {

/// \brief A simulation's trajectory as a GSD file in the HOOMD schema (version 1.4), one frame
/// per `write`. Each frame holds (units: lengths a, time 1/γ̇, velocities aγ̇, forces F₀,
/// stresses η₀γ̇; docs/output.md lists every chunk):
///
/// - `configuration/step`, `configuration/dimensions`, and `configuration/box`: the sheared
///   cell (L_x, L_y, L_z, xy, 0, 0) with tilt xy = offset/L_y (the Lees–Edwards offset taken
///   into [−L_x/2, L_x/2)), so that the image across y is displaced by the offset; a 2D
///   monolayer has dimensions 2 and L_z = 1;
/// - `particles/position` (centred on the box and wrapped into the tilted cell, as HOOMD's
///   boxes are), `diameter`, `typeid` and `types` (one type per radius, "r1", "r1.4", …),
///   `velocity` (U = U∞ + V); `log/particles/angular_velocity` (Ω);
///   `log/particles/stress_hydro` and `log/particles/stress_contact` (each particle's part of
///   σ_H − 2η₀E∞ and of σ_C, `particle_stresses_of`, times the volume: xx, yy, zz, xy, xz, yz
///   in η₀γ̇ a³);
/// - `bonds/*`: the contacts (type "contact"), with `log/bonds/normal_force` (the spring's
///   normal force, > 0 repulsive) and `log/bonds/sliding` (1 on the Coulomb bound);
/// - `pairs/*`: every pair in lubrication range or touching (type "pair"), with
///   `log/pairs/normal_force` (F̄, the normal part of the total pair force, > 0 repulsive)
///   and `log/pairs/N1` (its Ñ₁ contribution), the data of the paper's force-network figures;
/// - `log/lubdyn/strain`, `log/lubdyn/time` and the observables `log/lubdyn/eta_r`,
///   `log/lubdyn/N1`, `log/lubdyn/N1_reduced`, `log/lubdyn/pressure` (doubles).
///
/// Positions, velocities and forces are single precision, as HOOMD's are; the scalars are
/// double. A frame asks the simulation for its stress, so it solves the split V_H, V_C if the
/// step did not.
class GsdTrajectory {
public:
    /// \brief Creates `path` anew. \throws GsdError
    explicit GsdTrajectory(const std::filesystem::path& path)
        : file_(std::make_shared<GsdFile>(GsdFile::create(path, "lubdyn", "hoomd", (1u << 16) | 4))) {}

    /// \brief Continues the trajectory at `path` from strain `strain`: its frames at or after
    /// that strain (a run stopped after them and resumed from an earlier checkpoint) are
    /// dropped, so that the resumed run's frames follow the ones before. \throws GsdError
    static GsdTrajectory resume(const std::filesystem::path& path, double strain) {
        GsdTrajectory t(std::make_shared<GsdFile>(GsdFile::open(path)));
        std::uint64_t keep = 0;
        while (keep < t.file_->frames() && t.file_->read_chunk<double>(keep, "log/lubdyn/strain")[0] < strain - 1e-12) ++keep;
        t.file_->truncate_frames(keep);
        return t;
    }

    /// \brief Frames written so far (with those kept from a resumed file).
    std::uint64_t frames() const { return file_->frames(); }

    /// \brief Appends a frame of the simulation's current state. \throws GsdError
    template <class Sim>
    void write(const Sim& sim) {
        constexpr int D = Sim::dim;
        const auto& box = sim.box();
        const Vec3 L = box.lengths();
        const std::size_t n = sim.positions().size();
        GsdFile& f = *file_;
        f.write_scalar<std::uint64_t>("configuration/step", sim.steps());
        f.write_scalar<std::uint8_t>("configuration/dimensions", static_cast<std::uint8_t>(D));
        double offset = std::fmod(box.offset(), L.x());
        if (offset >= 0.5 * L.x()) offset -= L.x();
        const float cell[6] = {static_cast<float>(L.x()), static_cast<float>(L.y()), static_cast<float>(D == 3 ? L.z() : 1.0),
                               static_cast<float>(offset / L.y()), 0.0f, 0.0f};
        f.write_chunk<float>("configuration/box", cell);

        f.write_scalar<std::uint32_t>("particles/N", static_cast<std::uint32_t>(n));
        std::vector<double> kinds;  // one type per radius, in order of first appearance
        std::vector<std::uint32_t> typeid_(n);
        for (std::size_t i = 0; i < n; ++i) {
            const double a = sim.radii()[i];
            auto it = std::find(kinds.begin(), kinds.end(), a);
            if (it == kinds.end()) it = kinds.insert(kinds.end(), a);
            typeid_[i] = static_cast<std::uint32_t>(it - kinds.begin());
        }
        std::vector<std::string> names;
        std::size_t width = 1;
        for (double a : kinds) {
            char b[32];
            std::snprintf(b, sizeof b, "r%g", a);
            names.emplace_back(b);
            width = std::max(width, names.back().size() + 1);
        }
        std::vector<std::int8_t> types(names.size() * width, 0);
        for (std::size_t t = 0; t < names.size(); ++t) {
            for (std::size_t c = 0; c < names[t].size(); ++c) types[t * width + c] = static_cast<std::int8_t>(names[t][c]);
        }
        f.write_chunk<std::int8_t>("particles/types", types, static_cast<std::uint32_t>(width));
        f.write_chunk<std::uint32_t>("particles/typeid", typeid_);

        std::vector<float> position(3 * n), velocity(3 * n), omega(3 * n), diameter(n);
        const Eigen::VectorXd& v = sim.velocity();
        const double tilt = offset / L.y();
        for (std::size_t i = 0; i < n; ++i) {
            // HOOMD's box is centred on the origin and its cell tilted by xy: wrap x into it.
            Vec3 r = sim.positions()[i] - 0.5 * L;
            if constexpr (D == 2) r.z() = 0.0;
            r.x() -= L.x() * std::floor((r.x() - tilt * r.y()) / L.x() + 0.5);
            const Vec3 u = box.affine_velocity(sim.positions()[i]) + translational_part<D>(v, i);
            const Vec3 w = box.angular_velocity() + angular_part<D>(v, i);
            for (int c = 0; c < 3; ++c) {
                position[3 * i + c] = static_cast<float>(r[c]);
                velocity[3 * i + c] = static_cast<float>(u[c]);
                omega[3 * i + c] = static_cast<float>(w[c]);
            }
            diameter[i] = static_cast<float>(2.0 * sim.radii()[i]);
        }
        f.write_chunk<float>("particles/position", position, 3);
        f.write_chunk<float>("particles/velocity", velocity, 3);
        f.write_chunk<float>("particles/diameter", diameter);
        f.write_chunk<float>("log/particles/angular_velocity", omega, 3);
        const ParticleStresses stress = particle_stresses_of(sim);
        auto six = [&](const std::vector<Mat3>& m) {
            std::vector<float> out(6 * n);
            for (std::size_t i = 0; i < n; ++i) {
                const double c[6] = {m[i](0, 0), m[i](1, 1), m[i](2, 2), m[i](0, 1), m[i](0, 2), m[i](1, 2)};
                for (int k = 0; k < 6; ++k) out[6 * i + k] = static_cast<float>(c[k]);
            }
            return out;
        };
        f.write_chunk<float>("log/particles/stress_hydro", six(stress.hydro), 6);
        f.write_chunk<float>("log/particles/stress_contact", six(stress.contact), 6);

        // Contacts as bonds.
        std::vector<std::uint32_t> bond_pairs;
        std::vector<float> bond_force;
        std::vector<std::uint8_t> sliding;
        sim.for_each_contact([&](const Pair& p, const PairGeometry& g, const auto& state) {
            bond_pairs.insert(bond_pairs.end(), {p.i, p.j});
            bond_force.push_back(static_cast<float>(-sim.spring_force(p, g).normal.dot(g.n)));
            bool slides = false;
            if constexpr (requires { sim.contact_law().slides(g, state); }) slides = sim.contact_law().slides(g, state);
            sliding.push_back(slides ? 1 : 0);
        });
        write_group("bonds", "contact", bond_pairs);
        if (!bond_force.empty()) {
            f.write_chunk<float>("log/bonds/normal_force", bond_force);
            f.write_chunk<std::uint8_t>("log/bonds/sliding", sliding);
        }
        // Every interacting pair, with the normal force of the paper's network figures.
        std::vector<std::uint32_t> pair_ids;
        std::vector<float> pair_force, pair_n1;
        for (const PairNormalForce& p : pair_normal_forces_of(sim)) {
            pair_ids.insert(pair_ids.end(), {p.pair.i, p.pair.j});
            pair_force.push_back(static_cast<float>(p.normal_force));
            pair_n1.push_back(static_cast<float>(p.n1));
        }
        write_group("pairs", "pair", pair_ids);
        if (!pair_force.empty()) {
            f.write_chunk<float>("log/pairs/normal_force", pair_force);
            f.write_chunk<float>("log/pairs/N1", pair_n1);
        }

        const StressComponents s = stress_of(sim);
        const Rheology total = rheology(s.total(), D, box.direction()), reduced = rheology(s.reduced(), D, box.direction());
        f.write_scalar<double>("log/lubdyn/strain", sim.strain());
        f.write_scalar<double>("log/lubdyn/time", sim.time());
        f.write_scalar<double>("log/lubdyn/eta_r", total.eta_r);
        f.write_scalar<double>("log/lubdyn/N1", total.N1);
        f.write_scalar<double>("log/lubdyn/N1_reduced", reduced.N1);
        f.write_scalar<double>("log/lubdyn/pressure", total.pressure);
        f.end_frame();
    }

    /// \brief As an observer of `run_to_strain`: a frame at the first step at or past each
    /// multiple of `every` (strain), including the start if it lies on one.
    struct Every {
        GsdTrajectory& trajectory;
        double every;
        double next = -1.0;

        template <class Sim>
        void operator()(const Sim& sim) {
            if (next < 0.0) next = std::ceil(sim.strain() / every - 1e-9) * every;
            if (sim.strain() < next - 1e-12 * std::max(1.0, next)) return;
            trajectory.write(sim);
            next = (std::floor(sim.strain() / every + 1e-9) + 1.0) * every;
        }
    };
    /// \brief The observer that writes a frame every `every` strain units.
    Every every(double strain_interval) {
        require_positive("trajectory interval", strain_interval);
        return {*this, strain_interval};
    }

private:
    explicit GsdTrajectory(std::shared_ptr<GsdFile> file) : file_(std::move(file)) {}

    // bonds/* or pairs/* (a topology group of particle pairs of one type); N = 0 writes only N.
    void write_group(const std::string& group, const std::string& type, const std::vector<std::uint32_t>& ids) {
        file_->write_scalar<std::uint32_t>(group + "/N", static_cast<std::uint32_t>(ids.size() / 2));
        if (ids.empty()) return;
        std::vector<std::int8_t> name(type.begin(), type.end());
        name.push_back(0);
        file_->write_chunk<std::int8_t>(group + "/types", name, static_cast<std::uint32_t>(name.size()));
        file_->write_chunk<std::uint32_t>(group + "/typeid", std::vector<std::uint32_t>(ids.size() / 2, 0));
        file_->write_chunk<std::uint32_t>(group + "/group", ids, 2);
    }

    std::shared_ptr<GsdFile> file_;
};

}  // namespace lubdyn::io
