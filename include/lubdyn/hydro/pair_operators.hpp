/// \file
/// \brief The lubrication operators of one pair: its resistance blocks, its force and torque
/// from the imposed strain, and its stresslets (MODEL.md section 3). Written once; the
/// assembly, the force computation and the stress all use them.
#pragma once

#include <lubdyn/core/flow.hpp>
#include <lubdyn/hydro/lubrication.hpp>

#include <Eigen/Geometry>  // cross products

namespace lubdyn {

/// \brief Motion of both particles of a pair relative to the imposed flow at their centres
/// (the image centre for j): ΔU_α = U∞_α − U_α and ΔΩ_α = Ω∞ − Ω_α, α = 0 (i), 1 (j).
struct PairMotion {
    Vec3 dU[2] = {Vec3::Zero(), Vec3::Zero()};
    Vec3 dOmega[2] = {Vec3::Zero(), Vec3::Zero()};
};

/// \brief Whether a stresslet keeps the trace of its squeeze (X^G, X^M) parts. The stress
/// keeps it, so that the particle pressure has its hydrodynamic part; the traceless form is
/// the one that is reciprocal to the force from E∞.
enum class Trace { keep, drop };

/// \brief Lubrication of one pair along unit normal n (from i to j), for model M.
///
/// With B̃^{αβ} = (B^{βα})ᵀ, G̃^{αβ}_{ijk} = G^{βα}_{jki}, H̃^{αβ}_{ijk} = H^{βα}_{jki}:
///
///     F_α = Σ_β A^{αβ}·ΔU_β + B̃^{αβ}·ΔΩ_β + G̃^{αβ}:E
///     T_α = Σ_β B^{αβ}·ΔU_β + C^{αβ}·ΔΩ_β + H̃^{αβ}:E
///     S_α = Σ_β G^{αβ}·ΔU_β + H^{αβ}·ΔΩ_β + M^{αβ}:E
///
/// Units: forces F₀ = 6πη₀aγ̇, torques and stresslets F₀a, velocities aγ̇, E in γ̇.
template <LubricationModel M>
class PairLubrication {
public:
    PairLubrication(const Vec3& n, const PairScalars<M>& s) : n_(n), nn_(n * n.transpose()), s_(s) {}

    /// \brief The 6×6 block (α, β) of R_FU: (F_α, T_α) = block · (ΔU_β, ΔΩ_β).
    Mat6 block(int alpha, int beta) const {
        Mat6 b = Mat6::Zero();
        b.topLeftCorner<3, 3>() = s_.XA[alpha][beta] * nn_;
        if constexpr (Lubrication<M>::tangential) {
            const Mat3 perp = Mat3::Identity() - nn_;
            const Mat3 cross = skew();  // (ε·n)_ij = ε_ijk n_k = −[n×]_ij
            b.topLeftCorner<3, 3>() += s_.YA[alpha][beta] * perp;
            b.topRightCorner<3, 3>() = s_.YB[beta][alpha] * cross;     // B̃^{αβ} = (B^{βα})ᵀ
            b.bottomLeftCorner<3, 3>() = -s_.YB[alpha][beta] * cross;  // B^{αβ}
            b.bottomRightCorner<3, 3>() = s_.YC[alpha][beta] * perp;
        }
        return b;
    }

    /// \brief Force and torque on particle α from the imposed strain, (R_FE : E)_α.
    Vec6 strain_force(int alpha, const Mat3& E) const {
        const Vec3 En = E * n_;
        const double nEn = n_.dot(En);
        Vec6 ft = Vec6::Zero();
        const double xg = s_.XG[0][alpha] + s_.XG[1][alpha];
        ft.head<3>() = xg * nEn * n_;
        if constexpr (Lubrication<M>::tangential) {
            const double yg = s_.YG[0][alpha] + s_.YG[1][alpha];
            const double yh = s_.YH[0][alpha] + s_.YH[1][alpha];
            ft.head<3>() += 2.0 * yg * (En - nEn * n_);
            ft.tail<3>() = 2.0 * yh * n_.cross(En);
        }
        return ft;
    }

    /// \brief Force and torque on α for the pair's motion and strain E.
    Vec6 force(int alpha, const PairMotion& m, const Mat3& E) const {
        Vec6 ft = strain_force(alpha, E);
        for (int beta = 0; beta < 2; ++beta) {
            Vec6 dv;
            dv << m.dU[beta], m.dOmega[beta];
            ft += block(alpha, beta) * dv;
        }
        return ft;
    }

    /// \brief Stresslet on α from the pair's motion and strain E (units F₀a).
    Mat3 stresslet(int alpha, const PairMotion& m, const Mat3& E, Trace trace) const {
        const Mat3 iso = trace == Trace::keep ? Mat3::Zero() : Mat3(Mat3::Identity() / 3.0);
        const Vec3 En = E * n_;
        const double nEn = n_.dot(En);
        Mat3 s = Mat3::Zero();
        for (int beta = 0; beta < 2; ++beta) {
            const Vec3& u = m.dU[beta];
            const double nu = n_.dot(u);
            s += s_.XG[alpha][beta] * nu * (nn_ - iso) + 1.5 * s_.XM[alpha][beta] * nEn * (nn_ - iso);
            if constexpr (Lubrication<M>::tangential) {
                const Vec3 wn = m.dOmega[beta].cross(n_);
                s += s_.YG[alpha][beta] * (n_ * u.transpose() + u * n_.transpose() - 2.0 * nu * nn_);
                s += s_.YH[alpha][beta] * (n_ * wn.transpose() + wn * n_.transpose());
                s += s_.YM[alpha][beta] * (n_ * En.transpose() + En * n_.transpose() - 2.0 * nEn * nn_);
            }
        }
        return s;
    }

    /// \brief E : (S_1 + S_2) for the strain E alone (no motion), E traceless: the contraction of
    /// `stresslet` at rest in closed form, Σ_αβ (3/2) X^M (n·E·n)² + 2 Y^M (|E n|² − (n·E·n)²).
    double rest_stresslet_contraction(const Mat3& E) const {
        const Vec3 En = E * n_;
        const double nEn = n_.dot(En);
        double xm = 0.0, ym = 0.0;
        for (int alpha = 0; alpha < 2; ++alpha) {
            for (int beta = 0; beta < 2; ++beta) {
                xm += s_.XM[alpha][beta];
                if constexpr (Lubrication<M>::tangential) ym += s_.YM[alpha][beta];
            }
        }
        return 1.5 * xm * nEn * nEn + 2.0 * ym * (En.squaredNorm() - nEn * nEn);
    }

    const Vec3& normal() const { return n_; }
    const PairScalars<M>& scalars() const { return s_; }

private:
    Mat3 skew() const {
        Mat3 k;
        k << 0.0, -n_.z(), n_.y(), n_.z(), 0.0, -n_.x(), -n_.y(), n_.x(), 0.0;
        return k;
    }

    Vec3 n_;
    Mat3 nn_;
    PairScalars<M> s_;
};

}  // namespace lubdyn
