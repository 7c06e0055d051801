/// \file
/// \brief Time averages with a statistical error that accounts for correlation.
#pragma once

#include <lubdyn/core/error.hpp>

#include <cmath>
#include <span>
#include <vector>

namespace lubdyn {

/// \brief A mean, its standard error and the blocks behind the error.
struct MeanWithError {
    double mean = 0.0;
    double error = 0.0;       ///< standard error of the mean; NaN when it cannot be estimated
    std::size_t samples = 0;  ///< length of the series
    std::size_t blocks = 0;   ///< number of blocks at the level the error was taken from

    /// \brief Standard error of `error` itself, error/√(2(blocks − 1)).
    double error_of_error() const {
        return blocks > 1 ? error / std::sqrt(2.0 * static_cast<double>(blocks - 1)) : std::nan("");
    }
};

/// \brief Mean and standard error of a correlated series by blocking (Flyvbjerg & Petersen
/// 1989): neighbours are averaged pairwise level by level until the estimate reaches its
/// plateau. The level is the first whose block length B satisfies B³ > 2N (e_B/e_1)⁴ (Lee,
/// Kent & Needs 2011), with e_B the naive error at block length B; if no level with at least
/// 8 blocks qualifies, the series is too short for its correlation time and the largest
/// estimate with at least 8 blocks is returned. Fewer than 8 samples: error NaN.
inline MeanWithError blocking_mean(std::span<const double> series) {
    MeanWithError r;
    r.samples = series.size();
    if (series.empty()) return r;
    std::vector<double> x(series.begin(), series.end());
    double sum = 0.0;
    for (double v : x) sum += v;
    r.mean = sum / static_cast<double>(x.size());
    r.error = std::nan("");
    const double n0 = static_cast<double>(x.size());
    double e1 = -1.0, fallback = -1.0;
    std::size_t fallback_blocks = 0;
    for (double block = 1.0; x.size() >= 8; block *= 2.0) {
        double var = 0.0;
        for (double v : x) var += (v - r.mean) * (v - r.mean);
        const double n = static_cast<double>(x.size());
        const double e = std::sqrt(var / (n * (n - 1.0)));
        if (e1 < 0.0) e1 = e;
        if (e > fallback) {
            fallback = e;
            fallback_blocks = x.size();
        }
        const double ratio = e1 > 0.0 ? e / e1 : 0.0;
        if (block * block * block > 2.0 * n0 * ratio * ratio * ratio * ratio) {
            r.error = e;
            r.blocks = x.size();
            return r;
        }
        std::vector<double> half(x.size() / 2);
        for (std::size_t k = 0; k < half.size(); ++k) half[k] = 0.5 * (x[2 * k] + x[2 * k + 1]);
        x = std::move(half);
    }
    if (fallback >= 0.0) {
        r.error = fallback;
        r.blocks = fallback_blocks;
    }
    return r;
}

/// \brief Time averages of several quantities over a steady window, weighted by the step
/// length, with batch means of fixed strain width that feed the blocking error.
///
/// Call `add(strain, dt, values)` with the strain at the start of a step of length dt and the
/// values of the state at that start; steps before `start` are ignored.
class SteadyAverager {
public:
    SteadyAverager(std::size_t quantities, double start, double batch_width)
        : start_(start), width_(batch_width), sum_(quantities, 0.0), batch_(quantities, 0.0),
          batches_(quantities) {
        require_non_negative("steady-state start strain", start);
        require_positive("batch width", batch_width);
    }

    void add(double strain, double dt, std::span<const double> values) {
        if (strain + 1e-12 < start_) return;
        for (std::size_t q = 0; q < sum_.size(); ++q) {
            sum_[q] += values[q] * dt;
            batch_[q] += values[q] * dt;
        }
        weight_ += dt;
        batch_weight_ += dt;
        if (batch_weight_ >= width_ * (1.0 - 1e-9)) {
            for (std::size_t q = 0; q < sum_.size(); ++q) {
                batches_[q].push_back(batch_[q] / batch_weight_);
                batch_[q] = 0.0;
            }
            batch_weight_ = 0.0;
        }
    }

    /// \brief Strain (time) covered by the window so far.
    double covered() const { return weight_; }
    /// \brief Where the window starts and the width of its batches (strain).
    double start() const { return start_; }
    double batch_width() const { return width_; }

    /// \brief Everything the averages hold, as numbers (for a checkpoint): start, width,
    /// quantities, batches so far, the weights, the sums, the open batch and the batch means.
    std::vector<double> state() const {
        std::vector<double> s = {start_, width_, static_cast<double>(sum_.size()), static_cast<double>(batches_[0].size()),
                                 weight_, batch_weight_};
        s.insert(s.end(), sum_.begin(), sum_.end());
        s.insert(s.end(), batch_.begin(), batch_.end());
        for (const auto& b : batches_) s.insert(s.end(), b.begin(), b.end());
        return s;
    }

    /// \brief Continues from a `state()` of averages over the same quantities, window and batches.
    /// \throws InvalidParameter if it is not one.
    void restore(std::span<const double> s) {
        const std::size_t q = sum_.size();
        const bool header = s.size() >= 6 && s[0] == start_ && s[1] == width_ && s[2] == static_cast<double>(q) && s[3] >= 0.0;
        const auto batches = header ? static_cast<std::size_t>(s[3]) : 0;
        require_parameter(header && s.size() == 6 + 2 * q + q * batches, "averager state", s.size(),
                          "the state of averages over " + std::to_string(q) + " quantities from the same window start and batch width");
        weight_ = s[4];
        batch_weight_ = s[5];
        auto at = s.begin() + 6;
        for (std::size_t k = 0; k < q; ++k) sum_[k] = *at++;
        for (std::size_t k = 0; k < q; ++k) batch_[k] = *at++;
        for (auto& b : batches_) {
            b.assign(at, at + static_cast<std::ptrdiff_t>(batches));
            at += static_cast<std::ptrdiff_t>(batches);
        }
    }

    /// \brief Mean over the whole window; error by blocking over the complete batches.
    MeanWithError result(std::size_t q) const {
        MeanWithError r = blocking_mean(batches_[q]);
        r.mean = weight_ > 0.0 ? sum_[q] / weight_ : std::nan("");
        return r;
    }

private:
    double start_, width_;
    std::vector<double> sum_, batch_;
    std::vector<std::vector<double>> batches_;
    double weight_ = 0.0, batch_weight_ = 0.0;
};

}  // namespace lubdyn
