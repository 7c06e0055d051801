// lubdyn-sweep: a sweep file (TOML) into tasks, each checked by lubdyn-shear's own parser.
#include "sweep.hpp"

#include <options.hpp>

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>
#include <stdexcept>

namespace sweep {

namespace {

using Axis = std::pair<std::string, std::vector<std::string>>;  // key → its values

std::string format_number(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.12g", v);
    return b;
}

std::string where(const toml::node& n) {
    const auto& b = n.source().begin;
    return "line " + std::to_string(b.line);
}

// A scalar value as lubdyn-shear's command line spells it.
std::string scalar(const toml::node& n, const std::string& key) {
    if (auto v = n.as_integer()) return std::to_string(v->get());
    if (auto v = n.as_floating_point()) return format_number(v->get());
    if (auto v = n.as_string()) return v->get();
    if (auto v = n.as_boolean()) return v->get() ? "true" : "false";
    throw std::runtime_error(key + " (" + where(n) + "): a number, string or boolean, a list of them, or a range "
                             "{from, to, step}");
}

// A value, a list of values, or an inclusive range {from = a, to = b, step = h} (step 1 for integers).
std::vector<std::string> values(const toml::node& n, const std::string& key) {
    std::vector<std::string> out;
    if (auto a = n.as_array()) {
        for (const auto& e : *a) out.push_back(scalar(e, key));
        if (out.empty()) throw std::runtime_error(key + " (" + where(n) + "): an empty list");
        return out;
    }
    if (auto t = n.as_table()) {
        for (const auto& [k, v] : *t) {
            if (k != "from" && k != "to" && k != "step") {
                throw std::runtime_error(key + " (" + where(v) + "): a range has from, to and step, not '" +
                                         std::string(k.str()) + "'");
            }
        }
        const auto from = (*t)["from"], to = (*t)["to"], step = (*t)["step"];
        const bool integers = from.is_integer() && to.is_integer() && (!step || step.is_integer());
        if (!from.is_number() || !to.is_number() || (!integers && !step.is_number())) {
            throw std::runtime_error(key + " (" + where(n) + "): a range needs numbers from and to, and step unless "
                                     "both are integers");
        }
        const double a = from.value<double>().value(), b = to.value<double>().value();
        const double h = step ? step.value<double>().value() : 1.0;
        if (!(h > 0.0) || b < a) {
            throw std::runtime_error(key + " (" + where(n) + "): range from " + format_number(a) + " to " +
                                     format_number(b) + " step " + format_number(h) + ": needs step > 0 and to >= from");
        }
        const auto count = static_cast<std::size_t>(std::floor((b - a) / h + 1e-9)) + 1;
        if (count > 100000) throw std::runtime_error(key + " (" + where(n) + "): a range of " + std::to_string(count) + " values");
        for (std::size_t k = 0; k < count; ++k) {
            const double v = a + static_cast<double>(k) * h;
            out.push_back(integers ? std::to_string(std::llround(v)) : format_number(v));
        }
        return out;
    }
    return {scalar(n, key)};
}

void require_option_key(const std::string& key, const toml::node& n) {
    for (const char* reserved : {"out", "checkpoint", "append", "quiet"}) {
        if (key == reserved) {
            throw std::runtime_error(key + " (" + where(n) + "): set by lubdyn-sweep for each task (the task's folder "
                                     "under root, its checkpoint), not in a sweep file");
        }
    }
}

std::vector<Axis> axes_of(const toml::table& t) {
    std::vector<Axis> axes;
    for (const auto& [k, v] : t) {
        const std::string key(k.str());
        require_option_key(key, v);
        axes.emplace_back(key, values(v, key));
    }
    return axes;
}

// Every combination of the axes, the first axis slowest.
std::vector<Options> cross(const std::vector<Axis>& axes) {
    std::vector<Options> out{{}};
    for (const auto& [key, vals] : axes) {
        std::vector<Options> next;
        for (const auto& o : out) {
            for (const auto& v : vals) {
                Options e = o;
                e.emplace_back(key, v);
                next.push_back(std::move(e));
            }
        }
        out = std::move(next);
    }
    return out;
}

// "phi0.56_mu1_kn100000_seed3", with the other keys that name the point between kn and seed:
// a name that does not change when other tables are added to the file.
std::string folder_name(const shear::Params& p, const Options& point) {
    std::string name = "phi" + format_number(p.phi) + "_mu" + format_number(p.mu) + "_kn" + format_number(p.kn);
    for (std::size_t k = 3; k < point.size(); ++k) name += "_" + point[k].first + point[k].second;
    name += "_seed" + std::to_string(p.seed);
    for (char& c : name) {
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-' && c != '+' && c != '_') c = '-';
    }
    return name;
}

}  // namespace

const std::string* find_option(const Options& o, const std::string& key) {
    auto it = std::find_if(o.begin(), o.end(), [&](const auto& kv) { return kv.first == key; });
    return it == o.end() ? nullptr : &it->second;
}

std::vector<std::string> Task::arguments(const Options& overrides) const {
    Options all = options;
    for (const auto& [k, v] : overrides) {
        auto it = std::find_if(all.begin(), all.end(), [&](const auto& kv) { return kv.first == k; });
        if (it != all.end()) it->second = v;
        else all.emplace_back(k, v);
    }
    std::vector<std::string> args;
    for (const auto& [k, v] : all) {
        if (v == "false") continue;  // a flag left off
        args.push_back("--" + k);
        if (v != "true" && !v.empty()) args.push_back(v);
    }
    return args;
}

double estimated_cost_hours(const shear::Params& p) {
    // Calibrated at N = 1000, phi = 0.56, mu = 1, Euler, d_max 5e-4 (0.2 h per strain on one core,
    // docs/benchmarks.md, 62550 steps per strain); steps go as 1/d_max (or 1/dt for a fixed step),
    // a step as N^1.5; a rough ranking, not a promise.
    const double steps = p.dt > 0.0 ? 1.0 / (62550.0 * p.dt) : 5e-4 / p.dmax;
    // An implicit step costs more the longer it is (its matrix changes more between steps, so the
    // reused factor is refreshed more often): 2.8 Euler steps at d_max 2e-3, 5 at 4e-3 (N = 1000).
    const double scheme = p.integrator == "implicit" ? 2.8 * std::pow(std::max(p.dmax, 2e-3) / 2e-3, 0.8)
                          : p.integrator == "pc"     ? 2.0
                                                     : 1.0;
    const double friction = p.mu > 0.0 ? 1.0 : 0.5;
    const double dim = p.dim == 3 ? 1.0 : 0.2;
    const double lubrication = p.lubrication == "none" ? 0.02 : p.lubrication == "squeeze" ? 0.3 : 1.0;
    return 0.2 * p.strain * std::pow(static_cast<double>(p.n) / 1000.0, 1.5) * steps * scheme * friction * dim *
           lubrication;
}

Sweep read_sweep(const std::filesystem::path& file) {
    toml::table doc;
    try {
        doc = toml::parse_file(file.string());
    } catch (const toml::parse_error& e) {
        std::ostringstream m;
        m << file.string() << ":" << e.source().begin.line << ": " << e.description();
        throw std::runtime_error(m.str());
    }
    auto fail = [&](const std::string& what) { return std::runtime_error(file.string() + ": " + what); };
    Sweep s;
    s.file = file;
    for (const auto& [k, v] : doc) {
        if (k != "root" && k != "base" && k != "sweep" && k != "fit") {
            throw fail("unknown key '" + std::string(k.str()) + "' (" + where(v) + "); a sweep file has root, [base], "
                       "[[sweep]] and [fit]");
        }
    }
    s.root = doc["root"].value_or(file.stem().string() + "-runs");  // relative to where lubdyn-sweep runs

    std::vector<Axis> base;
    try {
        if (auto b = doc["base"]) {
            if (!b.is_table()) throw std::runtime_error("base: a table of lubdyn-shear options");
            base = axes_of(*b.as_table());
        }
        std::vector<std::vector<Axis>> sets;
        if (auto sw = doc["sweep"]) {
            if (!sw.is_array_of_tables()) throw std::runtime_error("sweep: [[sweep]] tables of axes");
            for (const auto& t : *sw.as_array()) sets.push_back(axes_of(*t.as_table()));
        }
        if (sets.empty()) sets.emplace_back();
        if (auto f = doc["fit"]) {
            const auto* t = f.as_table();
            const auto* m = t ? (*t)["max-phi"].as_table() : nullptr;
            if (!t || !m || t->size() != 1) throw std::runtime_error("fit: a table with max-phi = {\"<mu>\" = phi, ...}");
            for (const auto& [mu, phi] : *m) {
                const std::string key(mu.str());
                char* end = nullptr;
                const double m_value = std::strtod(key.c_str(), &end);
                if (!phi.is_number() || end == key.c_str() || *end != '\0') {
                    throw std::runtime_error("fit.max-phi: \"" + key + "\": the keys are values of mu (\"0\", \"1\"), "
                                             "the values numbers (the largest phi of the fit)");
                }
                s.fit_max_phi[format_number(m_value)] = phi.value<double>().value();
            }
        }

        // A task's point (what its seeds are averaged over): phi, mu, kn and the other keys its
        // [[sweep]] table sets or [base] sweeps over several values.
        std::vector<std::pair<Options, std::vector<std::string>>> all;
        for (const auto& set : sets) {
            // [base] axes cross every [[sweep]] table's, but those the table sets itself.
            std::vector<Axis> axes;
            std::vector<std::string> named;
            for (const auto& b : base) {
                if (std::any_of(set.begin(), set.end(), [&](const Axis& a) { return a.first == b.first; })) continue;
                axes.push_back(b);
                if (b.second.size() > 1) named.push_back(b.first);
            }
            for (const auto& a : set) named.push_back(a.first);
            axes.insert(axes.end(), set.begin(), set.end());
            for (auto& o : cross(axes)) all.emplace_back(std::move(o), named);
        }
        std::set<std::string> names;
        for (auto& [options, named] : all) {
            Task t;
            t.index = s.tasks.size();
            t.options = std::move(options);
            std::vector<std::string> args = {"lubdyn-shear"};
            for (auto& a : t.arguments()) args.push_back(std::move(a));
            std::vector<const char*> argv;
            for (const auto& a : args) argv.push_back(a.c_str());
            std::ostringstream out, err;
            if (shear::parse_options(static_cast<int>(argv.size()), argv.data(), t.params, out, err)) {
                std::string m = err.str();
                while (!m.empty() && m.back() == '\n') m.pop_back();
                throw std::runtime_error("task " + std::to_string(t.index) + ": lubdyn-shear refuses its options: " + m);
            }
            t.point = {{"phi", format_number(t.params.phi)}, {"mu", format_number(t.params.mu)},
                       {"kn", format_number(t.params.kn)}};
            for (const auto& k : named) {
                if (k != "seed" && k != "phi" && k != "mu" && k != "kn") t.point.emplace_back(k, *find_option(t.options, k));
            }
            t.name = folder_name(t.params, t.point);
            if (!names.insert(t.name).second) throw std::runtime_error("two tasks would share the folder " + t.name);
            t.cost_hours = estimated_cost_hours(t.params);
            s.tasks.push_back(std::move(t));
        }
    } catch (const std::runtime_error& e) {
        throw fail(e.what());
    }
    return s;
}

}  // namespace sweep
