// What the reader targets share: any input either parses or is refused with a
// ConfigFileError, and a parsed record writes and reads back to the same record.
#pragma once

#include <lubdyn/io/config_file.hpp>

#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

namespace fuzz {

template <class Parse, class Write, class Same>
int round_trip(const std::uint8_t* data, std::size_t size, Parse parse, Write write, Same same) {
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    decltype(parse(in, std::string())) record;
    try {
        record = parse(in, "fuzz input");
    } catch (const lubdyn::io::ConfigFileError&) {
        return 0;
    }
    std::stringstream again;
    write(again, record);
    if (!same(parse(again, "fuzz input, written again"), record)) std::abort();
    return 0;
}

}  // namespace fuzz
