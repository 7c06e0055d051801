#include "protocol.hpp"

#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#ifdef LUBDYN_SHEAR_TOML
#include <toml++/toml.h>
#endif

namespace shear {

std::vector<ProtocolSegment> read_protocol(const std::filesystem::path& file) {
#ifdef LUBDYN_SHEAR_TOML
    toml::table doc;
    try {
        doc = toml::parse_file(file.string());
    } catch (const toml::parse_error& e) {
        throw std::runtime_error("--protocol " + file.string() + ":" + std::to_string(e.source().begin.line) + ": " +
                                 std::string(e.description()));
    }
    auto fail = [&](const std::string& what) { return std::runtime_error("--protocol " + file.string() + ": " + what); };
    for (const auto& [k, v] : doc) {
        if (k != "segment") throw fail("unknown key '" + std::string(k.str()) + "'; a protocol has [[segment]] tables");
    }
    const auto* list = doc["segment"].as_array();
    if (!list || list->empty() || !list->is_array_of_tables()) throw fail("no [[segment]] tables");
    std::vector<ProtocolSegment> segments;
    for (std::size_t n = 0; n < list->size(); ++n) {
        const auto& t = *list->at(n).as_table();
        const std::string where = "segment " + std::to_string(n + 1);
        for (const auto& [k, v] : t) {
            if (k != "rate" && k != "stress" && k != "strain" && k != "time") {
                throw fail(where + ": unknown key '" + std::string(k.str()) + "' (rate or stress, and strain or time)");
            }
        }
        auto number = [&](const char* key) -> std::optional<double> {
            const auto node = t[key];
            if (!node) return std::nullopt;
            const auto v = node.value<double>();
            if (!v || !(*v > 0.0) || !std::isfinite(*v)) throw fail(where + ": " + key + " must be a finite number > 0");
            return v;
        };
        const auto rate = number("rate"), stress = number("stress"), strain = number("strain"), time = number("time");
        if (rate.has_value() == stress.has_value()) throw fail(where + ": give rate or stress, one of them");
        if (strain.has_value() == time.has_value()) {
            throw fail(where + ": give strain (its length in accumulated strain) or time (in 6 pi eta0 a^2/F0), one of them");
        }
        segments.push_back({.stress = stress.has_value(), .value = stress ? *stress : *rate, .strain = strain.value_or(0.0),
                            .time = time.value_or(0.0)});
    }
    return segments;
#else
    throw std::runtime_error("--protocol " + file.string() + ": this lubdyn-shear was built without toml++ "
                             "(scripts/install-deps installs libtomlplusplus-dev)");
#endif
}

std::string protocol_text(const std::vector<ProtocolSegment>& segments) {
    std::ostringstream s;
    s.precision(std::numeric_limits<double>::max_digits10);
    for (std::size_t k = 0; k < segments.size(); ++k) {
        const auto& g = segments[k];
        s << (k > 0 ? "," : "") << (g.stress ? "stress:" : "rate:") << g.value << (g.time > 0.0 ? ":time:" : ":strain:")
          << (g.time > 0.0 ? g.time : g.strain);
    }
    return segments.empty() ? "none" : s.str();
}

}  // namespace shear
