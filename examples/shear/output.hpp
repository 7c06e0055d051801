// lubdyn-shear output: the rheology columns, a small JSON writer and the progress line.
#pragma once

#include <lubdyn/core/timing.hpp>
#include <lubdyn/stress/averaging.hpp>
#include <lubdyn/stress/observables.hpp>
#include <lubdyn/stress/stress.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace shear {

/// The stress components written to rheology.csv, each with the suffix of its columns.
struct Component {
    const char* suffix;
    lubdyn::Mat3 (*of)(const lubdyn::StressComponents&);
};
const std::vector<Component>& components();

/// The observables of one component, in column order.
const std::vector<std::string>& observable_names();
std::vector<double> observable_values(const lubdyn::Rheology& r);

/// Column names of rheology.csv after `strain,time`.
std::vector<std::string> column_names();

/// Minimal JSON text building (numbers with full precision, NaN as null).
std::string json_number(double v);
std::string json_string(const std::string& s);

/// Where a run's wall time went: the phases from `before` to `after` and the rest (stress, step
/// control, output), in seconds, as a JSON object.
std::string phase_seconds_json(const lubdyn::PhaseTimes& before, const lubdyn::PhaseTimes& after, double wall);

/// A progress line on stderr at most every `interval` seconds.
class Progress {
public:
    Progress(double target_strain, bool quiet);
    void update(double strain, std::size_t steps, bool force = false);
    void finish(double strain, std::size_t steps);

private:
    double target_;
    bool quiet_, tty_;
    std::chrono::steady_clock::time_point start_, last_;
    double start_strain_ = -1.0;
    std::size_t start_steps_ = 0;
};

}  // namespace shear
