// libFuzzer target: the configuration reader (see round_trip.hpp).
#include "round_trip.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using lubdyn::io::ConfigRecord;
    return fuzz::round_trip(
        data, size, [](std::istream& in, const std::string& source) { return lubdyn::io::parse_config(in, source); },
        [](std::ostream& out, const ConfigRecord& r) { lubdyn::io::write_config(out, r); },
        [](const ConfigRecord& a, const ConfigRecord& b) {
            return a.particles.position == b.particles.position && a.particles.radius == b.particles.radius &&
                   a.box_lengths == b.box_lengths && a.strain == b.strain;
        });
}
