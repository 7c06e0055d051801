// libFuzzer target: the configuration reader. Any input either parses or is refused with a
// ConfigFileError; a parsed configuration writes and reads back to the same record.
#include <lubdyn/io/config_file.hpp>

#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    std::istringstream in(text);
    lubdyn::io::ConfigRecord record;
    try {
        record = lubdyn::io::parse_config(in, "fuzz.conf");
    } catch (const lubdyn::io::ConfigFileError&) {
        return 0;
    }
    std::stringstream again;
    lubdyn::io::write_config(again, record);
    const lubdyn::io::ConfigRecord back = lubdyn::io::parse_config(again, "fuzz.conf (written)");
    if (back.particles.position != record.particles.position || back.particles.radius != record.particles.radius ||
        back.box_lengths != record.box_lengths || back.strain != record.strain) {
        std::abort();  // the round trip must be exact
    }
    return 0;
}
