// lubdyn-shear --protocol: a sequence of rates and stresses, each for a strain, from a TOML file.
#pragma once

#include "shear.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace shear {

/// Reads a protocol file: `[[segment]]` tables, each with `rate` (F₀/(6πη₀a²)) or `stress`
/// (F₀/a²), > 0, and `strain` (accumulated) or `time` (6πη₀a²/F₀), > 0.
/// \throws std::runtime_error naming the file, the segment and the key.
std::vector<ProtocolSegment> read_protocol(const std::filesystem::path& file);

/// The segments as one word for a checkpoint's parameters: "rate:0.1:strain:2,stress:10:time:5".
std::string protocol_text(const std::vector<ProtocolSegment>& segments);

}  // namespace shear
