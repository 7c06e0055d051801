// lubdyn-shear's command line, apart from the run so that a fuzzer can drive it alone.
#pragma once

#include "shear.hpp"

#include <optional>
#include <ostream>

namespace shear {

/// Parses the command line into `p`. Returns nothing when the run should go ahead, else the
/// exit code (0 after --help, non-zero for a bad option), with the message written to `out`
/// (help) or `err` (errors).
std::optional<int> parse_options(int argc, const char* const* argv, Params& p, std::ostream& out, std::ostream& err);

}  // namespace shear
