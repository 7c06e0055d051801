// lubdyn-sweep --collect: every completed task's steady window, averaged over seeds, and the
// jamming fit of eta_r = c (phi_J - phi)^(-lambda) for each friction coefficient.
#include "sweep.hpp"

#include <lubdyn/io/config_file.hpp>
#include <lubdyn/stress/averaging.hpp>
#include <lubdyn/stress/jamming_fit.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace sweep {

namespace {

// A task's rows in its steady window, one series per quantity column.
struct Window {
    std::vector<std::string> names;
    std::vector<std::vector<double>> series;
    double from = 0.0, to = 0.0;
    double steps_from = 0.0, steps_to = 0.0;  // the step counter at both ends

    double steps_per_strain() const { return to > from ? (steps_to - steps_from) / (to - from) : std::nan(""); }
};

std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    for (std::string c; std::getline(s, c, ',');) cells.push_back(c);
    return cells;
}

// rheology.csv's columns but strain, time and the step count (a counter, not an observable).
Window steady_window(const std::filesystem::path& csv, double from) {
    std::ifstream in(csv);
    std::string line;
    if (!in || !std::getline(in, line)) throw std::runtime_error(csv.string() + ": cannot read");
    const auto header = split(line);
    std::vector<std::size_t> columns;
    std::size_t steps_column = 0;
    Window w;
    for (std::size_t k = 2; k < header.size(); ++k) {
        if (header[k] == "steps") {
            steps_column = k;
            continue;
        }
        columns.push_back(k);
        w.names.push_back(header[k]);
    }
    w.series.resize(columns.size());
    w.from = std::nan("");
    while (std::getline(in, line)) {
        const auto cells = split(line);
        if (cells.size() != header.size()) throw std::runtime_error(csv.string() + ": a row of " + std::to_string(cells.size()) + " cells");
        const double strain = std::stod(cells[0]);
        if (strain < from - 1e-9) continue;
        const double steps = steps_column > 0 ? std::stod(cells[steps_column]) : std::nan("");
        if (std::isnan(w.from)) {
            w.from = strain;
            w.steps_from = steps;
        }
        w.to = strain;
        w.steps_to = steps;
        for (std::size_t q = 0; q < columns.size(); ++q) {
            const std::string& c = cells[columns[q]];
            w.series[q].push_back(c == "null" ? std::nan("") : std::stod(c));
        }
    }
    return w;
}

double mean_of(const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return v.empty() ? std::nan("") : s / static_cast<double>(v.size());
}

std::string number(double v) {
    if (!std::isfinite(v)) return "";
    char b[32];
    std::snprintf(b, sizeof b, "%.10g", v);
    return b;
}

struct Group {
    Options point;
    const Task* task;  // one of its seeds
    std::vector<Window> seeds;
};

}  // namespace

std::size_t collect(const Sweep& s, std::FILE* out) {
    std::vector<Group> groups;
    std::vector<std::string> left_out;
    for (const auto& t : s.tasks) {
        if (task_state(s, t) != "completed") {
            left_out.push_back(t.name + " (" + task_state(s, t) + ")");
            continue;
        }
        Window w = steady_window(s.root / t.name / "rheology.csv", t.steady_from());
        if (w.series.empty() || w.series[0].empty()) {
            left_out.push_back(t.name + " (no rows in its steady window)");
            continue;
        }
        auto g = std::find_if(groups.begin(), groups.end(), [&](const Group& x) { return x.point == t.point; });
        if (g == groups.end()) g = groups.insert(groups.end(), Group{t.point, &t, {}});
        if (!g->seeds.empty() && g->seeds[0].names != w.names) {
            throw std::runtime_error(t.name + ": rheology.csv columns differ from the other seeds'");
        }
        g->seeds.push_back(std::move(w));
    }
    for (const auto& l : left_out) std::fprintf(stderr, "lubdyn-sweep: collect: left out %s\n", l.c_str());
    if (groups.empty()) throw std::runtime_error("collect: no completed task under " + s.root.string());
    // Every group gets every point key: where its table does not set one, the task's own value
    // ([base]'s) or lubdyn-shear's default.
    std::vector<std::string> keys;
    for (const auto& g : groups) {
        for (const auto& [k, v] : g.point) {
            if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
        }
    }
    for (auto& g : groups) {
        Options full;
        for (const auto& k : keys) {
            const auto* v = find_option(g.point, k);
            if (!v) v = find_option(g.task->options, k);
            full.emplace_back(k, v ? *v : "default");
        }
        g.point = std::move(full);
    }

    // Mean over seeds of each seed's window mean, and its standard error two ways: from the
    // spread of the seeds' means, and from their blocking errors combined, √(Σ e_k²)/K. A few
    // seeds can agree by chance far better than their windows allow, so `_sem` is the larger.
    const auto& names = groups[0].seeds[0].names;
    std::ostringstream csv;
    for (const auto& [k, v] : groups[0].point) csv << k << ',';
    csv << "seeds,samples,window_from,window_to,steps_per_strain";
    for (const auto& n : names) csv << ',' << n << "_mean," << n << "_sem," << n << "_spread," << n << "_blocking";
    csv << '\n';
    std::vector<std::vector<double>> eta(groups.size(), std::vector<double>(2));
    const auto eta_column = std::find(names.begin(), names.end(), "eta_r") - names.begin();
    for (std::size_t gi = 0; gi < groups.size(); ++gi) {
        const auto& g = groups[gi];
        std::size_t samples = 0;
        double from = g.seeds[0].from, to = g.seeds[0].to;
        for (const auto& w : g.seeds) {
            samples += w.series[0].size();
            from = std::min(from, w.from);
            to = std::max(to, w.to);
        }
        std::vector<double> steps;
        for (const auto& w : g.seeds) steps.push_back(w.steps_per_strain());
        for (const auto& [k, v] : g.point) csv << v << ',';
        csv << g.seeds.size() << ',' << samples << ',' << number(from) << ',' << number(to) << ',' << number(mean_of(steps));
        const auto seeds = static_cast<double>(g.seeds.size());
        for (std::size_t q = 0; q < names.size(); ++q) {
            std::vector<double> means;
            double blocking2 = 0.0;
            for (const auto& w : g.seeds) {
                means.push_back(mean_of(w.series[q]));
                const double e = lubdyn::blocking_mean(w.series[q]).error;
                blocking2 += e * e;
            }
            const double m = mean_of(means);
            double spread = std::nan("");
            if (means.size() > 1) {
                double var = 0.0;
                for (double x : means) var += (x - m) * (x - m);
                spread = std::sqrt(var / (seeds - 1.0) / seeds);
            }
            const double blocking = std::sqrt(blocking2) / seeds;
            const double sem = std::isnan(spread) ? blocking : std::isnan(blocking) ? spread : std::max(spread, blocking);
            csv << ',' << number(m) << ',' << number(sem) << ',' << number(spread) << ',' << number(blocking);
            if (static_cast<std::ptrdiff_t>(q) == eta_column) eta[gi] = {m, sem};
        }
        csv << '\n';
    }
    lubdyn::io::write_file(s.root / "ensemble.csv", csv.str());

    // The fit, per friction coefficient (and per any other swept key but phi).
    std::ostringstream fits;
    for (std::size_t k = 1; k < groups[0].point.size(); ++k) fits << groups[0].point[k].first << ',';
    fits << "points,max_phi,c,c_error,phi_J,phi_J_error,lambda,lambda_error,reduced_chi2\n";
    std::vector<std::string> labels;
    int width = 5;
    for (const auto& g : groups) {
        std::string label;
        for (const auto& [k, v] : g.point) label += k + "=" + v + " ";
        labels.push_back(label);
        width = std::max(width, static_cast<int>(label.size()));
    }
    std::fprintf(out, "%-*s %5s %22s\n", width, "point", "seeds", "eta_r");
    for (std::size_t gi = 0; gi < groups.size(); ++gi) {
        std::fprintf(out, "%-*s %5zu %12.5g +- %-8.2g\n", width, labels[gi].c_str(), groups[gi].seeds.size(), eta[gi][0],
                     eta[gi][1]);
    }
    std::vector<bool> done(groups.size(), false);
    for (std::size_t gi = 0; gi < groups.size(); ++gi) {
        if (done[gi]) continue;
        Options rest(groups[gi].point.begin() + 1, groups[gi].point.end());  // all but phi
        const auto limit = s.fit_max_phi.count(rest[0].second) ? s.fit_max_phi.at(rest[0].second) : 1.0;
        std::vector<double> phi, e, err;
        for (std::size_t gj = gi; gj < groups.size(); ++gj) {
            if (Options(groups[gj].point.begin() + 1, groups[gj].point.end()) != rest) continue;
            done[gj] = true;
            const double p = std::stod(groups[gj].point[0].second);
            if (p > limit + 1e-12 || !std::isfinite(eta[gj][0])) continue;
            phi.push_back(p);
            e.push_back(eta[gj][0]);
            err.push_back(eta[gj][1]);
        }
        const bool weighted = std::all_of(err.begin(), err.end(), [](double x) { return std::isfinite(x) && x > 0.0; });
        std::string label;
        for (const auto& [k, v] : rest) label += k + "=" + v + " ";
        if (phi.size() < 4) {
            std::fprintf(out, "jamming fit %s: none (%zu phi up to %g; the fit needs 4)\n", label.c_str(), phi.size(), limit);
            continue;
        }
        try {
            const auto f = lubdyn::fit_jamming(phi, e, weighted ? std::span<const double>(err) : std::span<const double>());
            for (const auto& [k, v] : rest) fits << v << ',';
            fits << phi.size() << ',' << number(limit) << ','
                 << number(f.c) << ',' << number(f.c_error) << ',' << number(f.phi_j) << ',' << number(f.phi_j_error)
                 << ',' << number(f.lambda) << ',' << number(f.lambda_error) << ',' << number(f.reduced_chi2) << '\n';
            std::fprintf(out, "jamming fit %s(%zu points, phi <= %g): phi_J = %.4f +- %.2g, lambda = %.3g +- %.2g, c = %.3g\n",
                         label.c_str(), phi.size(), limit, f.phi_j, f.phi_j_error, f.lambda, f.lambda_error, f.c);
        } catch (const std::exception& ex) {
            std::fprintf(out, "jamming fit %s: none (%s)\n", label.c_str(), ex.what());
        }
    }
    lubdyn::io::write_file(s.root / "jamming.csv", fits.str());
    std::fprintf(out, "lubdyn-sweep: wrote %s and %s\n", (s.root / "ensemble.csv").c_str(), (s.root / "jamming.csv").c_str());
    return left_out.size();
}

}  // namespace sweep
