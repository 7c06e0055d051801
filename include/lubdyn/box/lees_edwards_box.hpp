/// \file
/// \brief The sheared periodic box: the one place that owns wrapping, minimum image and the
/// affine velocity difference across Lees–Edwards boundaries.
#pragma once

#include <lubdyn/core/error.hpp>
#include <lubdyn/core/flow.hpp>
#include <lubdyn/core/types.hpp>

#include <cmath>

namespace lubdyn {

/// \brief Periodic box under simple shear u∞ = γ̇ y e_x with Lees–Edwards boundaries.
///
/// Axes: x flow, y gradient, z vorticity. Lengths in units of a (smallest radius); the shear
/// rate is the unit of inverse time, so velocities are in units of aγ̇. The box spans
/// [0, L) in each periodic direction. An image one box above (y + L_y) is shifted by the
/// offset γ L_y (kept modulo L_x) in x and moves faster by γ̇ L_y. The affine flow is
/// u∞ = (y − L_y/2) e_x, zero at the box centre. For `D == 2` the box is the x–y plane of a
/// monolayer: L_z is 0 and z is neither wrapped nor periodic.
///
/// The flow may reverse (`reverse`): its direction s = ±1 multiplies u∞, E∞ and Ω∞, and the
/// offset follows the signed strain γ_s = ∫ s dγ, while `strain` stays the accumulated strain
/// ∫ |dγ|, the clock of a run. Until a reversal the two are one.
template <int D>
    requires SpatialDimension<D>
class LeesEdwardsBox {
public:
    /// \param lengths L_x, L_y and (3D) L_z, each finite and > 0; L_z is ignored in 2D.
    /// \param strain accumulated shear strain γ; sets the image offset.
    explicit LeesEdwardsBox(const Vec3& lengths, double strain = 0.0) : lengths_(lengths) {
        require_positive("box Lx", lengths.x());
        require_positive("box Ly", lengths.y());
        if constexpr (D == 3) {
            require_positive("box Lz", lengths.z());
        } else {
            lengths_.z() = 0.0;
        }
        set_strain(strain);
    }

    /// \brief Box lengths (L_z = 0 in 2D).
    const Vec3& lengths() const { return lengths_; }
    /// \brief Volume, or area of the monolayer in 2D (units a³ or a²).
    double volume() const {
        return D == 3 ? lengths_.x() * lengths_.y() * lengths_.z() : lengths_.x() * lengths_.y();
    }
    /// \brief Accumulated strain γ = ∫ |dγ|, which only grows.
    double strain() const { return strain_; }
    /// \brief Signed strain γ_s = ∫ s dγ, which sets the offset.
    double signed_strain() const { return signed_strain_; }
    /// \brief The flow's direction s: +1 for u∞ = γ̇ y e_x, −1 reversed.
    int direction() const { return direction_; }
    /// \brief x-shift of the image above the box, γ_s L_y modulo L_x, in [0, L_x).
    double offset() const { return offset_; }

    /// \brief Sets the strain (accumulated and signed alike, the flow forward) and recomputes
    /// the offset from it.
    void set_strain(double strain) {
        require_parameter(std::isfinite(strain), "strain", strain, "a finite value");
        strain_ = signed_strain_ = strain;
        direction_ = 1;
        offset_ = reduce_offset(std::fmod(strain * lengths_.y(), lengths_.x()));
    }

    /// \brief Reverses the flow: from here on the signed strain runs the other way.
    void reverse() { direction_ = -direction_; }

    /// \brief Sets the accumulated strain and the direction of a restart whose signed strain
    /// (the configuration's) is set already.
    /// \throws InvalidParameter for a non-finite strain or a direction other than ±1.
    void restore_flow(double accumulated_strain, int direction) {
        require_parameter(std::isfinite(accumulated_strain), "accumulated strain", accumulated_strain, "a finite value");
        require_parameter(direction == 1 || direction == -1, "direction", direction, "1 or -1");
        strain_ = accumulated_strain;
        direction_ = direction;
    }

    /// \brief Sets the offset as a run that advanced its strain step by step has it (for an
    /// exact restart: that offset differs from γ L_y mod L_x by rounding).
    /// \throws InvalidParameter for an offset outside [0, L_x) or more than 10⁻⁶ L_x away from
    /// γ L_y mod L_x.
    void restore_offset(double offset) {
        require_parameter(std::isfinite(offset) && offset >= 0.0 && offset < lengths_.x(), "offset", offset,
                          "in [0, L_x)");
        const double from_strain = reduce_offset(std::fmod(signed_strain_ * lengths_.y(), lengths_.x()));
        const double apart = std::abs(offset - from_strain);
        require_parameter(std::min(apart, lengths_.x() - apart) <= 1e-6 * lengths_.x(), "offset", offset,
                          "within 1e-6 L_x of signed strain × L_y mod L_x");
        offset_ = offset;
    }

    /// \brief Adds a strain increment dγ ≥ 0 in the flow's direction; the offset is advanced
    /// incrementally so that it stays accurate at large strains.
    void advance_strain(double dstrain) {
        const double signed_step = direction_ * dstrain;
        strain_ += dstrain;
        signed_strain_ += signed_step;
        offset_ = reduce_offset(std::fmod(offset_ + signed_step * lengths_.y(), lengths_.x()));
    }

    /// \brief Maps a position into the primary box; crossing y shifts x by the offset.
    Vec3 wrap(Vec3 r) const {
        const double ny = std::floor(r.y() / lengths_.y());
        r.y() -= ny * lengths_.y();
        r.x() -= ny * offset_;
        r.x() -= std::floor(r.x() / lengths_.x()) * lengths_.x();
        if constexpr (D == 3) r.z() -= std::floor(r.z() / lengths_.z()) * lengths_.z();
        // Rounding can leave a coordinate exactly at L; keep the half-open interval.
        for (int k = 0; k < D; ++k) {
            if (r[k] >= lengths_[k]) r[k] = 0.0;
        }
        return r;
    }

    /// \brief Nearest-image separation for a raw difference r_j − r_i.
    ///
    /// Exact for separations shorter than half of every box length, which the neighbour
    /// list guarantees for every pair it hands out.
    Vec3 minimum_image(Vec3 dr) const {
        const double ny = std::round(dr.y() / lengths_.y());
        dr.y() -= ny * lengths_.y();
        dr.x() -= ny * offset_;
        dr.x() -= std::round(dr.x() / lengths_.x()) * lengths_.x();
        if constexpr (D == 3) dr.z() -= std::round(dr.z() / lengths_.z()) * lengths_.z();
        return dr;
    }

    /// \brief Separation r_j − r_i of the nearest image of j as seen from i.
    Vec3 separation(const Vec3& ri, const Vec3& rj) const { return minimum_image(rj - ri); }

    /// \brief Affine velocity u∞(r) = s (y − L_y/2) e_x of a point in the primary box (units aγ̇).
    Vec3 affine_velocity(const Vec3& r) const { return {direction_ * (r.y() - 0.5 * lengths_.y()), 0.0, 0.0}; }

    /// \brief u∞ at the image of j minus u∞ at i for their separation r_ij (from
    /// `separation`): s γ̇ r_y e_x, whichever boundary the image lies across.
    Vec3 affine_velocity_difference(const Vec3& separation) const { return {direction_ * separation.y(), 0.0, 0.0}; }

    /// \brief The imposed rate of strain s E∞ and fluid angular velocity s Ω∞ (units γ̇).
    Mat3 rate_of_strain() const { return static_cast<double>(direction_) * shear_rate_of_strain(); }
    Vec3 angular_velocity() const { return static_cast<double>(direction_) * shear_angular_velocity(); }

private:
    double reduce_offset(double offset) const {
        if (offset < 0.0) offset += lengths_.x();
        return offset >= lengths_.x() ? 0.0 : offset;
    }

    Vec3 lengths_;
    double strain_ = 0.0, signed_strain_ = 0.0;
    int direction_ = 1;
    double offset_ = 0.0;
};

}  // namespace lubdyn
