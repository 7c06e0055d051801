#include "output.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

namespace shear {

const std::vector<Component>& components() {
    using lubdyn::Mat3;
    using S = lubdyn::StressComponents;
    static const std::vector<Component> list = {
        {"", [](const S& s) -> Mat3 { return s.total(); }},
        {"_hydro", [](const S& s) -> Mat3 { return s.hydro(); }},
        {"_contact", [](const S& s) -> Mat3 { return s.contact(); }},
        {"_contact_normal", [](const S& s) -> Mat3 { return s.contact_normal; }},
        {"_contact_tangential", [](const S& s) -> Mat3 { return s.contact_tangential; }},
        {"_contact_lubrication", [](const S& s) -> Mat3 { return s.contact_lubrication; }},
        {"_reduced", [](const S& s) -> Mat3 { return s.reduced(); }},
        {"_reduced_hydro", [](const S& s) -> Mat3 { return s.reduced_hydro; }},
        {"_reduced_contact", [](const S& s) -> Mat3 { return s.reduced_contact(); }},
    };
    return list;
}

const std::vector<std::string>& observable_names() {
    static const std::vector<std::string> names = {"eta_r", "N1", "N2", "N0", "pressure",
                                                   "sigma_over_pi", "N1_over_sigma", "N0_over_pi", "theta_s"};
    return names;
}

std::vector<double> observable_values(const lubdyn::Rheology& r) {
    return {r.eta_r, r.N1, r.N2, r.N0, r.pressure, r.sigma_over_pi, r.N1_over_sigma, r.N0_over_pi, r.theta_s};
}

std::vector<std::string> column_names() {
    std::vector<std::string> names = {"dt",      "steps", "contacts",    "max_overlap", "sliding_fraction",
                                      "frictional_fraction", "rate",  "shear_stress"};
    for (const auto& c : components()) {
        for (const auto& o : observable_names()) names.push_back(o + c.suffix);
    }
    return names;
}

std::string json_number(double v) {
    if (!std::isfinite(v)) return "null";
    std::ostringstream s;
    s.precision(std::numeric_limits<double>::max_digits10);
    s << v;
    return s.str();
}

std::string json_string(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') out += '\\';
        if (c == '\n') {
            out += "\\n";
            continue;
        }
        out += c;
    }
    return out + "\"";
}

std::string phase_seconds_json(const lubdyn::PhaseTimes& before, const lubdyn::PhaseTimes& after, double wall) {
    const double phases[] = {after.neighbors - before.neighbors,         after.contacts - before.contacts,
                             after.assembly - before.assembly,           after.analysis - before.analysis,
                             after.factorization - before.factorization, after.solve - before.solve};
    const char* names[] = {"neighbors", "contacts", "assembly", "analysis", "factorization", "solve"};
    std::string j = "{";
    double total = 0.0;
    for (std::size_t k = 0; k < std::size(phases); ++k) {
        j += json_string(names[k]) + ": " + json_number(phases[k]) + ", ";
        total += phases[k];
    }
    return j + "\"other\": " + json_number(wall - total) + "}";
}

Progress::Progress(double target_strain, bool quiet)
    : target_(target_strain), quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()), last_(start_) {}

void Progress::update(double strain, std::size_t steps, bool force) {
    if (quiet_) return;
    const auto now = std::chrono::steady_clock::now();
    if (start_strain_ < 0.0) {
        start_strain_ = strain;
        start_steps_ = steps;
    }
    const double since_last = std::chrono::duration<double>(now - last_).count();
    if (!force && since_last < (tty_ ? 1.0 : 10.0)) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0 ? static_cast<double>(steps - start_steps_) / elapsed : 0.0;
    const double strain_rate = elapsed > 0 ? (strain - start_strain_) / elapsed : 0.0;
    const double left = strain_rate > 0 ? (target_ - strain) / strain_rate : 0.0;
    const long s = std::lround(left);
    std::fprintf(stderr, "%sstrain %.4f / %.4f  steps %zu  %.1f steps/s  %.3g strain/h  time left %ld:%02ld:%02ld%s",
                 tty_ ? "\r" : "", strain, target_, steps, rate, strain_rate * 3600.0, s / 3600, (s / 60) % 60, s % 60,
                 tty_ ? "   " : "\n");
    std::fflush(stderr);
}

void Progress::finish(double strain, std::size_t steps) {
    update(strain, steps, true);
    if (!quiet_ && tty_) std::fprintf(stderr, "\n");
}

}  // namespace shear
