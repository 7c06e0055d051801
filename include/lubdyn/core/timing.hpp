/// \file
/// \brief Wall-clock accounting of where a step spends its time.
#pragma once

#include <chrono>

namespace lubdyn {

/// \brief Seconds spent in each phase of the steps so far.
struct PhaseTimes {
    double neighbors = 0.0;      ///< pair-list checks and rebuilds
    double contacts = 0.0;       ///< contact forces, sliding velocities and history updates
    double assembly = 0.0;       ///< R_FU and R_FE : E∞
    double analysis = 0.0;       ///< symbolic analysis (only when the pattern changes)
    double factorization = 0.0;  ///< numeric Cholesky factorization
    double solve = 0.0;          ///< triangular solves

    double total() const { return neighbors + contacts + assembly + analysis + factorization + solve; }
};

/// \brief Adds the time from construction to destruction to a counter.
class ScopedTimer {
public:
    explicit ScopedTimer(double& counter) : counter_(counter), start_(std::chrono::steady_clock::now()) {}
    ~ScopedTimer() { counter_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
    ScopedTimer(const ScopedTimer&) = delete;
    ScopedTimer& operator=(const ScopedTimer&) = delete;

private:
    double& counter_;
    std::chrono::steady_clock::time_point start_;
};

}  // namespace lubdyn
