/// \file
/// \brief Stress and its decomposition by what drives the motion (MODEL.md section 7).
#pragma once

#include <lubdyn/contact/contact_law.hpp>
#include <lubdyn/hydro/assembly.hpp>

#include <numbers>
#include <span>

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

    /// \brief σ_H: solvent plus the stresslets driven by E∞ and V_H.
    Mat3 hydro() const { return solvent + hydro_lubrication; }
    /// \brief σ_C: contact virial plus the stresslets driven by V_C.
    Mat3 contact() const { return contact_lubrication + contact_normal + contact_tangential; }
    /// \brief σ = σ_H + σ_C.
    Mat3 total() const { return hydro() + contact(); }
    /// \brief Contact part of σ̃: normal contact virial plus normal lubrication virial for V_C.
    Mat3 reduced_contact() const { return contact_normal + reduced_contact_lubrication; }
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

/// \brief The stress of a state: positions, pairs, V_H, V_C and a callable giving the
/// contact (spring) force on i for a touching pair, `contact_force(pair, geometry)`.
template <int D, LubricationModel M, class ContactForceOf>
StressComponents compute_stress(const Lubrication<M>& lub, const LeesEdwardsBox<D>& box,
                                std::span<const Vec3> positions, std::span<const double> radii,
                                std::span<const Pair> pairs, const Eigen::VectorXd& v_hydro,
                                const Eigen::VectorXd& v_contact, ContactForceOf&& contact_force) {
    const Mat3 E = shear_rate_of_strain();
    const Mat3 zero = Mat3::Zero();
    StressComponents s;
    auto sym = [](const Vec3& a, const Vec3& b) -> Mat3 { return 0.5 * (a * b.transpose() + b * a.transpose()); };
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
            const Vec3 f = op.force(0, m, E).template head<3>() + contact_force(p, g).total();
            const Vec3 fn = f.dot(g.n) * g.n;
            s.contact_normal += sym(g.r, fn);
            s.contact_tangential += sym(g.r, f - fn);
        } else {
            s.hydro_lubrication += op.stresslet(0, mh, E, Trace::keep) + op.stresslet(1, mh, E, Trace::keep);
            s.contact_lubrication += op.stresslet(0, mc, zero, Trace::keep) + op.stresslet(1, mc, zero, Trace::keep);
            const Vec3 fh = op.force(0, mh, E).template head<3>(), fc = op.force(0, mc, zero).template head<3>();
            s.reduced_hydro += fh.dot(g.n) * g.distance * g.n * g.n.transpose();
            s.reduced_contact_lubrication += fc.dot(g.n) * g.distance * g.n * g.n.transpose();
        }
    });
    const double scale = 6.0 * std::numbers::pi / box.volume();
    for (Mat3* part : {&s.hydro_lubrication, &s.contact_lubrication, &s.contact_normal, &s.contact_tangential,
                       &s.reduced_hydro, &s.reduced_contact_lubrication}) {
        *part *= scale;
    }
    s.solvent = 2.0 * E;
    return s;
}

/// \brief The spring force on i of a touching pair that a simulation's velocities balance,
/// as a callable `(pair, geometry) -> ContactForce` (any type with `Simulation::spring_force`).
template <class Sim>
auto contact_forces_of(const Sim& sim) {
    return [&sim](const Pair& p, const PairGeometry& g) { return sim.spring_force(p, g); };
}

/// \brief The stress of a simulation's current state.
template <class Sim>
StressComponents stress_of(const Sim& sim) {
    return compute_stress(sim.lubrication(), sim.box(), sim.positions(), sim.radii(), sim.pairs(),
                          sim.velocity_hydro(), sim.velocity_contact(), contact_forces_of(sim));
}

}  // namespace lubdyn
