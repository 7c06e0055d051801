// libFuzzer target: the checkpoint reader (formats 1 and 2). Any input either parses or is
// refused with a ConfigFileError; a parsed checkpoint writes and reads back to the same record.
#include <lubdyn/io/config_file.hpp>

#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    std::istringstream in(text);
    lubdyn::io::CheckpointRecord record;
    try {
        record = lubdyn::io::parse_checkpoint(in, "fuzz.lubdyn");
    } catch (const lubdyn::io::ConfigFileError&) {
        return 0;
    }
    std::stringstream again;
    lubdyn::io::write_checkpoint(again, record);
    const lubdyn::io::CheckpointRecord back = lubdyn::io::parse_checkpoint(again, "fuzz.lubdyn (written)");
    bool same = back.config.particles.position == record.config.particles.position &&
                back.contacts.size() == record.contacts.size() && back.parameters == record.parameters;
    for (std::size_t k = 0; same && k < back.contacts.size(); ++k) {
        same = back.contacts[k].i == record.contacts[k].i && back.contacts[k].j == record.contacts[k].j &&
               back.contacts[k].xi == record.contacts[k].xi;
    }
    if (!same) std::abort();  // the round trip must be exact
    return 0;
}
