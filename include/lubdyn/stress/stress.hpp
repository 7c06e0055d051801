/// \file
/// \brief Stress and its decomposition by what drives the motion (MODEL.md section 7).
#pragma once

#include <lubdyn/contact/contact_law.hpp>
#include <lubdyn/hydro/assembly.hpp>

#include <numbers>
#include <span>
#include <type_traits>
#include <vector>

namespace lubdyn {

/// \brief The stress split into parts that sum to the total exactly, each a symmetric tensor
/// in units of η₀γ̇. Axes x flow, y gradient, z vorticity.
///
/// - `solvent`: 2η₀E∞.
/// - `hydro_lubrication`: stresslets of the pairs not in contact, for E∞ and V_H.
/// - `contact_lubrication`: stresslets of the pairs not in contact, for V_C.
/// - `contact_normal`, `contact_tangential`: virial (r_j − r_i) F of the whole force between
///   touching pairs (spring + lubrication dashpot, actual velocities), normal and tangential
///   parts. The tangential virial is symmetrized; its antisymmetric part is balanced by the
///   particles' torques.
/// - `reduced_hydro`, `reduced_contact_lubrication`: the normal-only virial of the pairs not
///   in contact, for (E∞, V_H) and for V_C. With `contact_normal` they make the reduced stress
///   σ̃ = V⁻¹ Σ (r_j − r_i) F̄ of the normal part of every pair force.
/// - `repulsion`: virial of a pair force beside the contacts (the repulsion of MODEL.md
///   section 9) over every pair it acts on, touching or not; part of σ_C and, being normal, of σ̃.
///
/// The particle stresses carry the factor 6π that converts F₀a/a³ to η₀γ̇.
struct StressComponents {
    Mat3 solvent = Mat3::Zero();
    Mat3 hydro_lubrication = Mat3::Zero();
    Mat3 contact_lubrication = Mat3::Zero();
    Mat3 contact_normal = Mat3::Zero();
    Mat3 contact_tangential = Mat3::Zero();
    Mat3 reduced_hydro = Mat3::Zero();
    Mat3 reduced_contact_lubrication = Mat3::Zero();
    Mat3 repulsion = Mat3::Zero();

    /// \brief σ_H: solvent plus the stresslets driven by E∞ and V_H.
    Mat3 hydro() const { return solvent + hydro_lubrication; }
    /// \brief σ_C: contact virial plus the stresslets driven by V_C.
    Mat3 contact() const { return contact_lubrication + contact_normal + contact_tangential + repulsion; }
    /// \brief σ = σ_H + σ_C.
    Mat3 total() const { return hydro() + contact(); }
    /// \brief Contact part of σ̃: normal contact virial, normal lubrication virial for V_C and
    /// the repulsion.
    Mat3 reduced_contact() const { return contact_normal + reduced_contact_lubrication + repulsion; }
    /// \brief σ̃ (the solvent is not a pair force and is left out).
    Mat3 reduced() const { return reduced_hydro + reduced_contact(); }
};

/// \brief The pair's motion relative to the imposed flow for a velocity vector V (ΔU = −V).
template <int D>
PairMotion pair_motion(const Eigen::VectorXd& v, const Pair& p) {
    PairMotion m;
    const std::size_t idx[2] = {p.i, p.j};
    for (int a = 0; a < 2; ++a) {
        m.dU[a] = -translational_part<D>(v, idx[a]);
        m.dOmega[a] = -angular_part<D>(v, idx[a]);
    }
    return m;
}

/// \brief The parts of `StressComponents` a pair contributes to.
enum class StressPart {
    hydro_lubrication,
    contact_lubrication,
    contact_normal,
    contact_tangential,
    reduced_hydro,
    reduced_contact_lubrication,
    repulsion,
};

/// \brief The pair-force callable of a scene without a force beside the contacts: the stress
/// loops leave the pair-force terms out at compile time.
struct NoPairForces {
    Vec3 operator()(const Pair&, const PairGeometry&) const { return Vec3::Zero(); }
};

/// \brief Calls `f(part, pair, S_i, S_j)` for every term a pair adds to the stress of a state
/// (positions, pairs, V_H, V_C, `contact_force(pair, geometry)`, the contact's spring force on
/// i, and `pair_force(pair, geometry)`, the force on i of a pair force beside the contacts),
/// with the shares of particles i and j: a stresslet is its particle's, a pair virial (of a
/// contact, of the pair force, or the normal-only virial of σ̃) is shared equally. Units F₀a;
/// times 6π/V they are η₀γ̇. The one loop behind the stress and its per-particle parts.
template <int D, LubricationModel M, class ContactForceOf, class PairForceOf, class F>
void for_each_stress_term(const Lubrication<M>& lub, const LeesEdwardsBox<D>& box, std::span<const Vec3> positions,
                          std::span<const double> radii, std::span<const Pair> pairs, const Eigen::VectorXd& v_hydro,
                          const Eigen::VectorXd& v_contact, ContactForceOf&& contact_force, PairForceOf&& pair_force,
                          F&& f) {
    const Mat3 E = box.rate_of_strain();
    const Mat3 zero = Mat3::Zero();
    auto sym = [](const Vec3& a, const Vec3& b) -> Mat3 { return 0.5 * (a * b.transpose() + b * a.transpose()); };
    auto shared = [&](StressPart part, const Pair& p, const Mat3& virial) { f(part, p, 0.5 * virial, 0.5 * virial); };
    for_each_lubricated_pair(lub, box, positions, radii, pairs,
                             [&](std::size_t k, const PairGeometry& g, const PairLubrication<M>& op) {
        const Pair& p = pairs[k];
        const PairMotion mh = pair_motion<D>(v_hydro, p), mc = pair_motion<D>(v_contact, p);
        if (g.in_contact()) {
            PairMotion m;
            for (int a = 0; a < 2; ++a) {
                m.dU[a] = mh.dU[a] + mc.dU[a];
                m.dOmega[a] = mh.dOmega[a] + mc.dOmega[a];
            }
            const Vec3 force = op.force(0, m, E).template head<3>() + contact_force(p, g).total();
            const Vec3 fn = force.dot(g.n) * g.n;
            shared(StressPart::contact_normal, p, sym(g.r, fn));
            shared(StressPart::contact_tangential, p, sym(g.r, force - fn));
        } else {
            f(StressPart::hydro_lubrication, p, op.stresslet(0, mh, E, Trace::keep), op.stresslet(1, mh, E, Trace::keep));
            f(StressPart::contact_lubrication, p, op.stresslet(0, mc, zero, Trace::keep),
              op.stresslet(1, mc, zero, Trace::keep));
            const Vec3 fh = op.force(0, mh, E).template head<3>(), fc = op.force(0, mc, zero).template head<3>();
            shared(StressPart::reduced_hydro, p, fh.dot(g.n) * g.distance * g.n * g.n.transpose());
            shared(StressPart::reduced_contact_lubrication, p, fc.dot(g.n) * g.distance * g.n * g.n.transpose());
        }
    });
    if constexpr (!std::is_same_v<std::decay_t<PairForceOf>, NoPairForces>) {
        for (const Pair& p : pairs) {
            const PairGeometry g = pair_geometry(box, positions, radii, p);
            const Vec3 force = pair_force(p, g);
            if (force != Vec3::Zero()) shared(StressPart::repulsion, p, sym(g.r, force));
        }
    }
}

/// \brief The stress of a state: positions, pairs, V_H, V_C, a callable giving the contact
/// (spring) force on i for a touching pair, `contact_force(pair, geometry)`, and one giving the
/// force on i of a pair force beside the contacts, `pair_force(pair, geometry)` (none by default).
template <int D, LubricationModel M, class ContactForceOf, class PairForceOf = NoPairForces>
StressComponents compute_stress(const Lubrication<M>& lub, const LeesEdwardsBox<D>& box,
                                std::span<const Vec3> positions, std::span<const double> radii,
                                std::span<const Pair> pairs, const Eigen::VectorXd& v_hydro,
                                const Eigen::VectorXd& v_contact, ContactForceOf&& contact_force,
                                PairForceOf&& pair_force = {}) {
    StressComponents s;
    Mat3* parts[] = {&s.hydro_lubrication, &s.contact_lubrication, &s.contact_normal,     &s.contact_tangential,
                     &s.reduced_hydro,     &s.reduced_contact_lubrication, &s.repulsion};
    for_each_stress_term(lub, box, positions, radii, pairs, v_hydro, v_contact, contact_force, pair_force,
                         [&](StressPart part, const Pair&, const Mat3& si, const Mat3& sj) {
                             *parts[static_cast<int>(part)] += si + sj;
                         });
    const double scale = 6.0 * std::numbers::pi / box.volume();
    for (Mat3* part : parts) *part *= scale;
    s.solvent = 2.0 * box.rate_of_strain();
    return s;
}

/// \brief The spring force on i of a touching pair that a simulation's velocities balance,
/// as a callable `(pair, geometry) -> ContactForce` (any type with `Simulation::spring_force`).
template <class Sim>
auto contact_forces_of(const Sim& sim) {
    return [&sim](const Pair& p, const PairGeometry& g) { return sim.spring_force(p, g); };
}

/// \brief The force on i of a simulation's pair force beside the contacts, as a callable
/// `(pair, geometry) -> Vec3`; `NoPairForces` for a scene without one.
template <class Sim>
auto pair_forces_of(const Sim& sim) {
    if constexpr (Sim::PairForceType::present) {
        return [&sim](const Pair&, const PairGeometry& g) { return sim.pair_force(g); };
    } else {
        return NoPairForces{};
    }
}

/// \brief σ_xy of the solutions of a stress-controlled solve, V = V_H¹ + V_F/γ̇ (MODEL.md
/// section 9): `s_H`, that of V_H¹ with E∞ at unit rate, the solvent and the springs' share that
/// the flow drives; `s_C`, that of V_F with the forces at their F₀ values. σ_xy = s_H + s_C/γ̇
/// in η₀γ̇.
struct ShearStressSplit {
    double s_H = 0.0, s_C = 0.0;
};

/// \brief E : (S_i + S_j) of a pair's stresslets for the imposed strain alone (E∞ at unit
/// rate, so the xy part), units F₀a: its share of σ_xy at rest; 0 for a contacting pair, whose
/// stress is the virial of its force. `shear_stress_split` takes their sum.
template <LubricationModel M>
double strain_stresslet_xy(const PairGeometry& g, const PairLubrication<M>& op) {
    return g.in_contact() ? 0.0 : op.rest_stresslet_contraction(shear_rate_of_strain());
}

/// \brief The split of σ_xy: velocities `v_flow` (V_H¹) and `v_forces` (V_F), the contacting
/// pairs, `contacts(visit)` calling `visit(pair, geometry, flow force, forces force)` with the
/// contact (spring) force on i of each part, and the pair forces beside the contacts at their F₀
/// values, `pair_forces(visit)` calling `visit(geometry, force on i)` for each pair one acts on.
/// The terms are those of `compute_stress`, only their xy components. The non-contacting pairs
/// need no pass here: by reciprocity (MODEL.md section 3: the stresslet from U and the force
/// from E∞ share G and H, transposed) E∞ : S of a pair's motion is −(R_FE : E∞)·V over its two
/// particles, so their velocity part is −(R_FE : E∞)·V less that of the contacting pairs, with
/// `strain_force` the solve's R_FE : E∞ at unit rate; `strain_stresslet` is their stresslets'
/// part at rest, the sum of `strain_stresslet_xy` over the pairs (taken in the assembly's pass).
/// Only the contacting pairs, whose stress is the virial of their force, are visited.
template <int D, LubricationModel M, class Contacts, class PairForces>
ShearStressSplit shear_stress_split(const Lubrication<M>& lub, const LeesEdwardsBox<D>& box, const Eigen::VectorXd& strain_force,
                                    double strain_stresslet, const Eigen::VectorXd& v_flow, const Eigen::VectorXd& v_forces,
                                    Contacts&& contacts, PairForces&& pair_forces) {
    const Mat3 E = box.rate_of_strain();
    const Mat3 zero = Mat3::Zero();
    auto virial_xy = [](const Vec3& r, const Vec3& f) { return 0.5 * (r.x() * f.y() + r.y() * f.x()); };
    // (R_FE : E∞)·V over a contacting pair's particles: its share of −(R_FE : E∞)·V to take back.
    auto strain_work = [](const Vec6 (&fe)[2], const PairMotion& m) {
        double w = 0.0;
        for (int a = 0; a < 2; ++a) w -= fe[a].template head<3>().dot(m.dU[a]) + fe[a].template tail<3>().dot(m.dOmega[a]);
        return w;
    };
    ShearStressSplit sum{strain_stresslet - strain_force.dot(v_flow), -strain_force.dot(v_forces)};
    contacts([&](const Pair& p, const PairGeometry& g, const ContactForce& flow_force, const ContactForce& forces_force) {
        const PairLubrication<M> op = pair_lubrication(lub, g);
        const Vec6 fe[2] = {op.strain_force(0, E), op.strain_force(1, E)};
        const PairMotion mh = pair_motion<D>(v_flow, p), mf = pair_motion<D>(v_forces, p);
        sum.s_H += virial_xy(g.r, op.force(0, mh, E).template head<3>() + flow_force.total()) + strain_work(fe, mh);
        sum.s_C += virial_xy(g.r, op.force(0, mf, zero).template head<3>() + forces_force.total()) + strain_work(fe, mf);
    });
    pair_forces([&](const PairGeometry& g, const Vec3& f) { sum.s_C += virial_xy(g.r, f); });
    const double scale = 6.0 * std::numbers::pi / box.volume();
    return {2.0 * E(0, 1) + scale * sum.s_H, scale * sum.s_C};
}

/// \brief Each particle's part of the particle stress, split as σ_H and σ_C are: `hydro`, the
/// stresslets of its lubricated pairs for E∞ and V_H; `contact`, those for V_C and half the
/// virial of each of its contacts (spring and dashpot) and of its pair forces. Units η₀γ̇ a³: summed over the
/// particles and divided by the volume they give σ_H − 2η₀E∞ and σ_C.
struct ParticleStresses {
    std::vector<Mat3> hydro, contact;
};

/// \brief The per-particle parts of the stress of a simulation's current state.
template <class Sim>
ParticleStresses particle_stresses_of(const Sim& sim) {
    const std::size_t n = sim.positions().size();
    ParticleStresses out{std::vector<Mat3>(n, Mat3::Zero()), std::vector<Mat3>(n, Mat3::Zero())};
    for_each_stress_term(sim.lubrication(), sim.box(), sim.positions(), sim.radii(), sim.pairs(), sim.velocity_hydro(),
                         sim.velocity_contact(), contact_forces_of(sim), pair_forces_of(sim),
                         [&](StressPart part, const Pair& p, const Mat3& si, const Mat3& sj) {
                             if (part == StressPart::reduced_hydro || part == StressPart::reduced_contact_lubrication) return;
                             auto& to = part == StressPart::hydro_lubrication ? out.hydro : out.contact;
                             to[p.i] += si;
                             to[p.j] += sj;
                         });
    const double scale = 6.0 * std::numbers::pi;
    for (auto* parts : {&out.hydro, &out.contact}) {
        for (Mat3& m : *parts) m *= scale;
    }
    return out;
}

/// \brief The stress of a simulation's current state.
template <class Sim>
StressComponents stress_of(const Sim& sim) {
    return compute_stress(sim.lubrication(), sim.box(), sim.positions(), sim.radii(), sim.pairs(),
                          sim.velocity_hydro(), sim.velocity_contact(), contact_forces_of(sim), pair_forces_of(sim));
}

}  // namespace lubdyn
