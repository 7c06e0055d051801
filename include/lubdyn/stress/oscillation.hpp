/// \file
/// \brief Oscillatory shear γ(t) = γ₀ sin ωt in the rate-independent model, and the Fourier
/// analysis of a cycle's stress (docs/histories.md).
#pragma once

#include <lubdyn/core/error.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <span>
#include <vector>

namespace lubdyn {

/// \brief The strain history γ(t) = γ₀ sin θ, θ = ωt, as a function of the accumulated strain
/// γ_a = ∫|dγ|, the integrator's clock. Without a force scale every force scales with |γ̇|, so a
/// state depends on the strain's path only, not on how fast it is run: the oscillation is the
/// cyclic reversal at ±γ₀ (at γ_a = γ₀, 3γ₀, 5γ₀, …), and time enters only through θ(γ_a),
/// which weights each state's stress by the rate γ̇ = γ₀ω cos θ. One cycle is 4γ₀ of γ_a.
struct OscillatoryShear {
    double amplitude = 0.0;  ///< γ₀ (strain)

    void validate() const {
        require_parameter(std::isfinite(amplitude) && amplitude > 0.0, "oscillation amplitude", amplitude, "a finite value > 0");
    }
    /// \brief The accumulated strain of one cycle, 4γ₀.
    double period() const { return 4.0 * amplitude; }
    /// \brief θ ∈ [0, 2π] at accumulated strain `a` ∈ [0, 4γ₀] since the cycle's start: the
    /// quarters go up to +γ₀, back through 0 to −γ₀, and up to 0 again.
    double phase(double a) const {
        const double pi = std::numbers::pi;
        auto asin = [&](double g) { return std::asin(std::clamp(g / amplitude, -1.0, 1.0)); };
        if (a <= amplitude) return asin(a);
        if (a <= 3.0 * amplitude) return pi - asin(2.0 * amplitude - a);
        return 2.0 * pi + asin(a - period());
    }
    /// \brief The inverse of `phase`: the accumulated strain since the cycle's start at θ.
    double cycle_strain(double theta) const {
        const double pi = std::numbers::pi, g = amplitude * std::sin(theta);
        if (theta <= 0.5 * pi) return g;
        if (theta <= 1.5 * pi) return 2.0 * amplitude - g;
        return period() + g;
    }
    /// \brief The phase ωt at accumulated strain `a` since strain 0 (2π per cycle); a cycle's
    /// end within `tolerance` is the next one's start.
    double elapsed_phase(double a, double tolerance) const {
        const double cycles = std::floor((a + tolerance) / period());
        return 2.0 * std::numbers::pi * cycles + phase(std::max(0.0, a - cycles * period()));
    }
    /// \brief The flow's direction ±1 at accumulated strain `a` (any number of cycles): forward
    /// up to +γ₀, back to −γ₀, forward again. At a turning point (within `tolerance`) the
    /// direction is the one that arrives there: the flow turns after it.
    int direction(double a, double tolerance) const {
        const double in_cycle = a - period() * std::floor((a + tolerance) / period());
        return in_cycle <= amplitude + tolerance || in_cycle > 3.0 * amplitude + tolerance ? 1 : -1;
    }
    /// \brief Whether accumulated strain `a` is a turning point, an odd multiple of γ₀.
    bool turns_at(double a, double tolerance) const {
        const double k = std::round(a / amplitude);
        return k >= 1.0 && std::fmod(k, 2.0) == 1.0 && std::abs(a - k * amplitude) <= tolerance;
    }
};

/// \brief The first harmonics of one cycle of oscillatory shear from the states sampled along
/// it. Each sample is the state's values in the flow's frame (rheology() with its direction;
/// units η₀|γ̇|): "shear" quantities (η_r and its parts), whose lab value is the value times
/// γ̇ = γ₀ω cos θ, and "normal" ones (N₁, N₂, Π), whose lab value is the value times |γ̇|.
///
/// Between samples a value is taken linear in the accumulated strain (the state's clock), and
/// the Fourier integrals are Gauss–Legendre sums in θ on each interval: the rate's weight
/// cos θ and the map θ(γ_a), whose slope is infinite at the turning points, are exact there.
/// At a turning point two samples share a strain: the state arriving and the state after the
/// flow turned (its contact stress has dropped), so that neither side borrows the other's.
class CycleHarmonics {
public:
    /// \brief Units η₀ω for the moduli (G′/ω = η″, G″/ω = η′ in η₀), η₀γ₀ω for the normal
    /// stresses: σ_xy(θ)/(η₀γ₀ω) = Σ_n (G′_n sin nθ + G″_n cos nθ)/(η₀ω) over odd n.
    struct Result {
        std::vector<std::array<double, 6>> shear;   ///< per shear quantity: G′₁, G″₁, G′₃, G″₃, G′₅, G″₅
        std::vector<std::array<double, 3>> normal;  ///< per normal quantity: mean, cos 2θ and sin 2θ coefficients
        std::size_t samples = 0;
    };

    CycleHarmonics(OscillatoryShear flow, std::size_t shear_quantities, std::size_t normal_quantities)
        : flow_(flow), shear_(shear_quantities), normal_(normal_quantities) {
        flow_.validate();
    }

    std::size_t quantities() const { return shear_ + normal_; }
    std::size_t samples() const { return a_.size(); }
    bool empty() const { return a_.empty(); }
    /// \brief The last sample's strain since the cycle's start (0 without samples).
    double last_strain() const { return a_.empty() ? 0.0 : a_.back(); }

    /// \brief A sample at accumulated strain `a` since the cycle's start (non-decreasing),
    /// `values` the shear quantities, then the normal ones.
    void add(double a, std::span<const double> values) {
        require_parameter(values.size() == quantities(), "cycle sample values", values.size(),
                          "the cycle's number of quantities");
        require_parameter(a >= 0.0 && a <= flow_.period() * (1.0 + 1e-12) && (a_.empty() || a >= a_.back()),
                          "cycle sample strain", a, "in [the last sample's, 4 gamma0]");
        a_.push_back(a);
        values_.insert(values_.end(), values.begin(), values.end());
    }

    void clear() {
        a_.clear();
        values_.clear();
    }

    /// \brief The harmonics of the samples, which span the cycle from a = 0 to 4γ₀.
    Result result() const {
        require_parameter(!a_.empty() && a_.front() == 0.0 && std::abs(a_.back() - flow_.period()) <= 1e-9 * flow_.period(),
                          "cycle samples", a_.size(), "from the cycle's start to its end");
        const std::size_t q = quantities();
        std::vector<std::array<double, 6>> shear(shear_, std::array<double, 6>{});
        std::vector<std::array<double, 3>> normal(normal_, std::array<double, 3>{});
        for (std::size_t k = 0; k + 1 < a_.size(); ++k) {
            const double a0 = a_[k], a1 = a_[k + 1];
            if (!(a1 > a0)) continue;  // a turning point's two states
            const double t0 = flow_.phase(a0), t1 = flow_.phase(a1), half = 0.5 * (t1 - t0);
            for (std::size_t g = 0; g < nodes.size(); ++g) {
                const double theta = t0 + half * (1.0 + nodes[g]), w = half * weights[g];
                const double u = std::clamp((flow_.cycle_strain(theta) - a0) / (a1 - a0), 0.0, 1.0);
                const double c = std::cos(theta), s1 = std::sin(theta);
                const double harmonic[6] = {s1, c, std::sin(3 * theta), std::cos(3 * theta), std::sin(5 * theta), std::cos(5 * theta)};
                for (std::size_t i = 0; i < q; ++i) {
                    const double v = (1.0 - u) * values_[k * q + i] + u * values_[(k + 1) * q + i];
                    if (i < shear_) {
                        for (int n = 0; n < 6; ++n) shear[i][n] += w * v * c * harmonic[n] / std::numbers::pi;
                    } else {
                        auto& r = normal[i - shear_];
                        const double lab = w * v * std::abs(c);
                        r[0] += lab / (2.0 * std::numbers::pi);
                        r[1] += lab * std::cos(2 * theta) / std::numbers::pi;
                        r[2] += lab * std::sin(2 * theta) / std::numbers::pi;
                    }
                }
            }
        }
        return {shear, normal, a_.size()};
    }

    /// \brief The samples as numbers (for a checkpoint): count, then each strain and its values.
    std::vector<double> state() const {
        std::vector<double> s = {static_cast<double>(a_.size())};
        for (std::size_t k = 0; k < a_.size(); ++k) {
            s.push_back(a_[k]);
            s.insert(s.end(), values_.begin() + static_cast<std::ptrdiff_t>(k * quantities()),
                     values_.begin() + static_cast<std::ptrdiff_t>((k + 1) * quantities()));
        }
        return s;
    }
    /// \brief Continues from a `state()` over the same quantities.
    void restore(std::span<const double> s) {
        const std::size_t q = quantities();
        require_parameter(!s.empty() && s.size() == 1 + static_cast<std::size_t>(s[0]) * (q + 1), "cycle state size", s.size(),
                          "1 + samples x (1 + quantities)");
        clear();
        for (std::size_t k = 0; k < static_cast<std::size_t>(s[0]); ++k) add(s[1 + k * (q + 1)], s.subspan(2 + k * (q + 1), q));
    }

private:
    // Eight-point Gauss–Legendre on [−1, 1].
    static constexpr std::array<double, 8> nodes = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                                                    -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                                                    0.7966664774136267,  0.9602898564975363};
    static constexpr std::array<double, 8> weights = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                                                      0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                                                      0.2223810344533745, 0.1012285362903763};
    OscillatoryShear flow_;
    std::size_t shear_, normal_;
    std::vector<double> a_, values_;  // values_: quantities() per sample
};

}  // namespace lubdyn
